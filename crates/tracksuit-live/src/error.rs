//! [`LiveError`]: what can go wrong with a live source or sink.

use std::io;

/// A live source, sink or server failed.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// A socket could not be opened or used.
    #[error("{what}: {err}")]
    Socket {
        /// What the socket was for, e.g. "VMC input on 127.0.0.1:39539".
        what: String,
        /// The system's error.
        #[source]
        err: io::Error,
    },
    /// A setting or file is not usable.
    #[error("{0}")]
    Config(String),
    /// The engine failed.
    #[error(transparent)]
    Engine(#[from] tracksuit_engine::EngineError),
    /// A tracker log could not be read or written.
    #[error(transparent)]
    TrackerLog(#[from] tracksuit_trackers::TrackerLogError),
}
