//! [`HidProfileError`]: why a HID profile file could not be used, naming the file, the line
//! and the field.

use std::io;

/// A HID profile could not be read or is not usable.
#[derive(Debug, thiserror::Error)]
pub enum HidProfileError {
    /// The file could not be read.
    #[error("{path}: {err}")]
    Read {
        /// The file, control characters escaped.
        path: String,
        /// The system's error.
        #[source]
        err: io::Error,
    },
    /// The file is larger than a profile can be.
    #[error("{path}: larger than {limit} bytes: not a HID profile")]
    TooLarge {
        /// The file, control characters escaped.
        path: String,
        /// The largest profile read, bytes.
        limit: u64,
    },
    /// The text is not TOML, or not of the profile's shape (unknown or missing keys, wrong
    /// types); toml's message, which gives the line and column.
    #[error("{0}")]
    Toml(String),
    /// A field's value is not usable.
    #[error("line {line}: {field}: {message}")]
    Field {
        /// The line of the file the value is on (1 for the first).
        line: usize,
        /// The field, e.g. `tracker[2].rotation.w` or `report_length`.
        field: String,
        /// What is wrong, quoted input escaped.
        message: String,
    },
    /// A profile read from a file is not usable.
    #[error("{path}: {err}")]
    InFile {
        /// The file, control characters escaped.
        path: String,
        /// What is wrong with it.
        #[source]
        err: Box<HidProfileError>,
    },
}
