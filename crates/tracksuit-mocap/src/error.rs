//! [`MocapError`]: why a motion could not be loaded, retargeted or saved.

use std::path::PathBuf;

/// Why a motion could not be loaded, retargeted or saved.
#[derive(Debug, thiserror::Error)]
pub enum MocapError {
    /// The BVH file itself is malformed or unreadable (names the file and line).
    #[error(transparent)]
    Bvh(#[from] tracksuit_bvh::BvhError),
    /// The skeleton matches none of the known rigs.
    #[error(
        "{source_name}: unknown skeleton (root {root:?}); known rigs: Bandai Namco, Mixamo, tracksuit character"
    )]
    UnknownRig {
        /// The file or stream.
        source_name: String,
        /// Name of its root joint.
        root: String,
    },
    /// A joint the rig needs is missing from the file.
    #[error("{source_name}: the {rig} rig needs a joint the file lacks: {joint}")]
    MissingJoint {
        /// The file or stream.
        source_name: String,
        /// The rig.
        rig: &'static str,
        /// The missing source joint.
        joint: tracksuit_math::MissingJoint,
    },
    /// The clip has no frames.
    #[error("{0}: the motion has no frames")]
    NoFrames(String),
    /// A skeleton built from the file is invalid.
    #[error("{source_name}: {error}")]
    Skeleton {
        /// The file or stream.
        source_name: String,
        /// What was wrong.
        error: tracksuit_math::SkeletonError,
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {error}")]
    Write {
        /// The target path.
        path: PathBuf,
        /// What failed.
        error: String,
    },
}
