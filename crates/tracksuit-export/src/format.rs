//! [`OutputFormat`]: which file an animation becomes, chosen by extension.

use std::path::Path;

/// An output file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OutputFormat {
    /// Binary glTF 2.0: one `.glb` file (JSON and buffer in one).
    Glb,
    /// glTF 2.0 JSON, `.gltf`, with the buffer embedded as a base64 data URI (one file).
    Gltf,
    /// Biovision hierarchy, `.bvh` (centimetres, `Zrotation Xrotation Yrotation`).
    Bvh,
}

impl OutputFormat {
    /// Every format, in the order of [`OutputFormat::extension`]s users see in help texts.
    pub const ALL: [OutputFormat; 3] = [OutputFormat::Glb, OutputFormat::Gltf, OutputFormat::Bvh];

    /// The format for `path`'s extension (case-insensitive), if it is one of ours.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::ALL.into_iter().find(|f| f.extension() == ext)
    }

    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            OutputFormat::Glb => "glb",
            OutputFormat::Gltf => "gltf",
            OutputFormat::Bvh => "bvh",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_path_reads_extensions() {
        assert_eq!(
            OutputFormat::from_path(Path::new("a/b.GLB")),
            Some(OutputFormat::Glb)
        );
        assert_eq!(
            OutputFormat::from_path(Path::new("b.gltf")),
            Some(OutputFormat::Gltf)
        );
        assert_eq!(
            OutputFormat::from_path(Path::new("b.bvh")),
            Some(OutputFormat::Bvh)
        );
        assert_eq!(OutputFormat::from_path(Path::new("b.fbx")), None);
        assert_eq!(OutputFormat::from_path(Path::new("glb")), None);
        for f in OutputFormat::ALL {
            assert_eq!(
                OutputFormat::from_path(Path::new(&format!("x.{}", f.extension()))),
                Some(f)
            );
        }
    }
}
