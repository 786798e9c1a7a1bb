//! Output is all or nothing: a failing write leaves no file and no temporary behind, and an
//! existing file stays intact; bad input is refused with a typed error before anything is
//! written (issue 5, items 5 and 7).

mod common;

use std::io::{self, Write};
use std::path::Path;

use glam::{Quat, Vec3};
use tracksuit_export::{
    Animation, ExportError, GltfWriter, OutputFormat, mannequin, read_animation_file,
    read_glb_animation, write_animation,
};
use tracksuit_math::{Pose, character};

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn missing_folder_gives_an_io_error_and_no_file() {
    let work = tempfile::tempdir().unwrap();
    let animation = common::synthetic_animation();
    for format in OutputFormat::ALL {
        let path = work
            .path()
            .join("missing")
            .join(format!("a.{}", format.extension()));
        let err = write_animation(&path, &animation, format).unwrap_err();
        assert!(
            matches!(err, ExportError::Io { ref path, .. } if path.ends_with(format!("a.{}", format.extension()))),
            "{err}"
        );
    }
    assert!(entries(work.path()).is_empty());
}

#[test]
fn a_failed_rename_leaves_no_temporary() {
    let work = tempfile::tempdir().unwrap();
    let animation = common::synthetic_animation();
    for format in OutputFormat::ALL {
        // A folder where the file should go: the data is written, the final rename fails.
        let path = work.path().join(format!("taken.{}", format.extension()));
        std::fs::create_dir(&path).unwrap();
        let err = write_animation(&path, &animation, format).unwrap_err();
        assert!(matches!(err, ExportError::Io { .. }), "{err}");
    }
    assert_eq!(
        entries(work.path()),
        ["taken.bvh", "taken.glb", "taken.gltf"],
        "only the folders, no .partial files"
    );
}

#[test]
fn refused_input_keeps_an_existing_file() {
    let work = tempfile::tempdir().unwrap();
    let path = work.path().join("keep.glb");
    std::fs::write(&path, b"previous").unwrap();
    let empty = Animation::new(character::skeleton(), 30.0).unwrap();
    for format in OutputFormat::ALL {
        let err = write_animation(&path, &empty, format).unwrap_err();
        assert!(matches!(err, ExportError::EmptyAnimation), "{err}");
    }
    assert_eq!(std::fs::read(&path).unwrap(), b"previous");
    assert_eq!(entries(work.path()), ["keep.glb"]);
}

/// A writer that fails after `left` bytes, like a full disk.
struct FailingWriter {
    left: usize,
}

impl Write for FailingWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.left == 0 {
            return Err(io::Error::other("disk full"));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn write_errors_mid_stream_are_reported() {
    let animation = common::synthetic_animation();
    let mesh = mannequin(animation.skeleton());
    let writer = GltfWriter::new(&animation, &mesh).unwrap();
    let total = writer.glb_len().unwrap() as usize;
    for left in [0, 100, total / 2, total - 1] {
        assert!(
            writer.write_glb(&mut FailingWriter { left }).is_err(),
            "failure after {left} bytes is seen"
        );
        assert!(
            writer
                .write_gltf_embedded(&mut FailingWriter { left })
                .is_err()
        );
    }
    let mut exact = Vec::new();
    writer.write_glb(&mut exact).unwrap();
    assert_eq!(exact.len(), total, "glb_len is the written size");
    assert_eq!(
        u32::from_le_bytes(exact[8..12].try_into().unwrap()) as usize,
        total,
        "GLB header length"
    );
}

#[test]
fn non_finite_and_mis_sized_poses_are_refused() {
    let skeleton = character::skeleton();
    let n = skeleton.len();
    let finger = skeleton.index_of("right_pinky_2").unwrap();
    let mut animation = Animation::new(skeleton, 30.0).unwrap();
    animation
        .push(&Pose::rest(n, Vec3::new(0.0, 0.95, 0.0)))
        .unwrap();
    let mut nan = Pose::rest(n, Vec3::ZERO);
    nan.rot_local[finger] = Quat::from_xyzw(0.0, f32::NAN, 0.0, 1.0);
    let err = animation.push(&nan).unwrap_err();
    assert!(
        matches!(err, ExportError::NonFinitePose { frame: 1, ref what } if what == "right_pinky_2"),
        "{err}"
    );
    let far = Pose::rest(n, Vec3::new(f32::INFINITY, 0.0, 0.0));
    assert!(
        matches!(animation.push(&far), Err(ExportError::NonFinitePose { ref what, .. }) if what == "root position")
    );
    let zero = Pose {
        rot_local: vec![Quat::from_xyzw(0.0, 0.0, 0.0, 0.0); n],
        root_pos_world: Vec3::ZERO,
    };
    assert!(matches!(
        animation.push(&zero),
        Err(ExportError::NonFinitePose { .. })
    ));
    let body_only = Pose::rest(character::BODY_JOINTS.len(), Vec3::ZERO);
    assert!(matches!(
        animation.push(&body_only),
        Err(ExportError::JointCountMismatch {
            expected: 64,
            found: 21,
            ..
        })
    ));
    assert_eq!(animation.len(), 1);
    for fps in [0.0, -30.0, f32::NAN, f32::INFINITY] {
        assert!(
            matches!(
                Animation::new(character::skeleton(), fps),
                Err(ExportError::BadFps(_))
            ),
            "{fps}"
        );
    }
    assert!(matches!(
        read_glb_animation(b"not a glTF"),
        Err(ExportError::Gltf(_))
    ));
    assert!(matches!(
        read_animation_file(Path::new("walk.fbx")),
        Err(ExportError::UnknownFormat(_))
    ));
}
