//! [`DatasetError`]: why a dataset could not be built.

use std::path::PathBuf;

/// Why a dataset could not be built.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// A motion file could not be loaded (the message names the file and line).
    #[error(transparent)]
    Motion(#[from] tracksuit_mocap::MocapError),
    /// A folder could not be read.
    #[error("cannot read {path}: {error}")]
    Read {
        /// The folder or file.
        path: PathBuf,
        /// What failed.
        error: String,
    },
    /// An output file could not be written.
    #[error("cannot write {path}: {error}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What failed.
        error: String,
    },
    /// An output file could not be written or read back (the message names it).
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The options make no sense.
    #[error("invalid option: {0}")]
    Options(String),
    /// There is nothing to build from.
    #[error("no usable motion: {0}")]
    Empty(String),
}
