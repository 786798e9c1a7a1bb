//! [`ExportError`]: everything that can go wrong building, writing or reading an animation.

use std::path::PathBuf;

/// Error from building, writing or reading an [`crate::Animation`].
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The frame rate is not a finite positive number.
    #[error("frame rate must be finite and positive, got {0}")]
    BadFps(f32),
    /// A pose has a different number of joints than the skeleton.
    #[error("frame {frame}: pose has {found} joint rotations, the skeleton has {expected} joints")]
    JointCountMismatch {
        /// Index the frame would have had.
        frame: usize,
        /// Joints in the skeleton.
        expected: usize,
        /// Rotations in the pose.
        found: usize,
    },
    /// A pose holds NaN or infinite numbers, or a zero-length rotation.
    #[error("frame {frame}: pose holds a non-finite number or a zero rotation ({what})")]
    NonFinitePose {
        /// Index the frame would have had.
        frame: usize,
        /// Which value: `root position` or a joint name.
        what: String,
    },
    /// The animation has no frames; glTF and BVH need at least one.
    #[error("the animation has no frames")]
    EmptyAnimation,
    /// The mesh is not skinned to this skeleton, or its arrays disagree.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// Another skeleton given to an animation is not of the same joints, or cannot stand.
    #[error("skeleton does not fit the animation: {0}")]
    SkeletonMismatch(String),
    /// The output would pass a file-format size limit (a GLB is at most 4 GiB).
    #[error("output too large for {format}: {bytes} bytes")]
    TooLarge {
        /// The format whose limit is passed.
        format: &'static str,
        /// The size it would have.
        bytes: u64,
    },
    /// The output path has no known extension.
    #[error("{}: unknown output format (use .glb, .gltf or .bvh)", .0.display())]
    UnknownFormat(PathBuf),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Building, writing or reading BVH failed.
    #[error(transparent)]
    Bvh(#[from] tracksuit_bvh::BvhError),
    /// A file's joint hierarchy is not a valid skeleton.
    #[error("invalid skeleton: {0}")]
    Skeleton(#[from] tracksuit_math::SkeletonError),
    /// The glTF could not be parsed.
    #[error("cannot read glTF: {0}")]
    Gltf(#[from] gltf::Error),
    /// The glTF parsed but does not hold an animation this crate can read.
    #[error("unsupported glTF animation: {0}")]
    UnsupportedGltf(String),
}
