//! [`ConvertError`]: why one log could not be converted.

use std::path::PathBuf;

/// Why one log could not be converted. Nothing is written when any of these happens.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// The log could not be opened.
    #[error("cannot open {path}: {source}")]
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
    #[error("{0} has no tracker readings")]
    Empty(PathBuf),
    /// The engine failed (a model could not run).
    #[error(transparent)]
    Engine(#[from] tracksuit_engine::EngineError),
    /// A pose could not join the animation (non-finite numbers from a broken model).
    #[error("building the animation: {0}")]
    Animation(#[source] tracksuit_export::ExportError),
    /// The animation could not be written.
    #[error("writing {path}: {source}")]
    Export {
        /// The output file.
        path: PathBuf,
        /// The cause.
        source: tracksuit_export::ExportError,
    },
    /// The caller asked to stop (Ctrl-C): the file was abandoned.
    #[error("interrupted")]
    Interrupted,
}
