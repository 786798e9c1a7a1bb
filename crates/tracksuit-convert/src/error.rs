//! [`ConvertError`]: why one log could not be converted. Paths are quoted with their control
//! characters escaped.

use std::path::{Path, PathBuf};

use tracksuit_fs::escape::escaped;

/// `path` for a message, control characters escaped.
fn shown(path: &Path) -> String {
    escaped(&path.display().to_string())
}

/// Why one log could not be converted. Nothing is written when any of these happens.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// The log could not be opened.
    #[error("cannot open {}: {source}", shown(path))]
    Open {
        /// The log.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The log is malformed (the message names the file and line).
    #[error(transparent)]
    Log(#[from] tracksuit_trackers::TrackerLogError),
    /// The log holds no tracker readings.
    #[error("{} has no tracker readings", shown(.0))]
    Empty(PathBuf),
    /// The engine failed (a model could not run).
    #[error(transparent)]
    Engine(#[from] tracksuit_engine::EngineError),
    /// A pose could not join the animation (non-finite numbers from a broken model).
    #[error("building the animation: {0}")]
    Animation(#[source] tracksuit_export::ExportError),
    /// The animation could not be written.
    #[error("writing {}: {source}", shown(path))]
    Export {
        /// The output file.
        path: PathBuf,
        /// The cause.
        source: tracksuit_export::ExportError,
    },
    /// The file is a BVH motion, not a tracker log.
    #[error("{} is a BVH motion, not a tracker log: write its virtual trackers with `tracksuit trackers {} -o LOG.csv`, then convert LOG.csv", shown(.0), shown(.0))]
    MotionNotLog(PathBuf),
    /// The animation would be longer than [`crate::MAX_OUTPUT_FRAMES`].
    #[error(
        "the animation would have more than {frames} frames; is a timestamp in the log wild? (`tracksuit info LOG.csv` shows the time span)"
    )]
    TooLong {
        /// The limit.
        frames: usize,
    },
    /// The caller asked to stop (Ctrl-C): the file was abandoned.
    #[error("interrupted")]
    Interrupted,
}
