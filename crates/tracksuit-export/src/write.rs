//! [`write_animation`]: an [`Animation`] to a file, atomically.

use std::io::Write;
use std::path::Path;

use tracksuit_fs::AtomicFile;

use crate::{Animation, ExportError, GltfWriter, OutputFormat, SkinnedMesh, bvh_string, mannequin};

/// Writes `animation` to `path` as `format`; glTF files carry the [`mannequin`] for the
/// animation's skeleton.
///
/// The file is written to a temporary name in the same folder and renamed over `path` only when
/// complete (`tracksuit-fs`), so a failure or an interruption never leaves a half-written file
/// and an existing file stays intact until then. The folder must exist. An existing regular
/// file (or a symbolic link, which is replaced itself, not followed) is replaced: refusing to
/// overwrite (`--force`) is the caller's decision. A path naming anything else (a device such
/// as `/dev/null`, a named pipe, a folder, or a link to one) is refused with
/// [`ExportError::Io`] carrying [`tracksuit_fs::NotRegularFile`], before anything is written and
/// again just before the rename. A temporary left by a killed run is removed by the next write
/// into the folder.
pub fn write_animation(
    path: &Path,
    animation: &Animation,
    format: OutputFormat,
) -> Result<(), ExportError> {
    match format {
        OutputFormat::Bvh => {
            let text = bvh_string(animation)?;
            write_with(path, |out| out.write_all(text.as_bytes()))
        }
        OutputFormat::Glb | OutputFormat::Gltf => {
            write_animation_with_mesh(path, animation, &mannequin(animation.skeleton()), format)
        }
    }
}

/// As [`write_animation`] for `.glb` or `.gltf`, with a mesh of the caller's (for many files
/// of one skeleton, build the mesh once). `format` `Bvh` writes BVH and ignores the mesh.
pub fn write_animation_with_mesh(
    path: &Path,
    animation: &Animation,
    mesh: &SkinnedMesh,
    format: OutputFormat,
) -> Result<(), ExportError> {
    if format == OutputFormat::Bvh {
        return write_animation(path, animation, format);
    }
    let writer = GltfWriter::new(animation, mesh)?;
    if format == OutputFormat::Glb {
        writer.glb_len()?;
        write_with(path, |out| writer.write_glb(out))
    } else {
        write_with(path, |out| writer.write_gltf_embedded(out))
    }
}

/// Runs `fill` on an [`AtomicFile`] for `path` and commits it; any error drops the temporary.
fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut AtomicFile) -> std::io::Result<()>,
) -> Result<(), ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = AtomicFile::create(path).map_err(io)?;
    fill(&mut file).map_err(io)?;
    file.commit().map_err(io)
}
