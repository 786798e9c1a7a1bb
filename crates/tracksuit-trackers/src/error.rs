//! Errors produced while reading or writing tracker logs.

use std::io;

use thiserror::Error;

use crate::TrackerRole;

/// Something wrong with the comment header or column header of a tracker log.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum HeaderError {
    /// The log has no lines at all, or ended before the column header.
    #[error("log ended before the column header 'time_s,role,px,py,pz,qx,qy,qz,qw'")]
    UnexpectedEnd,
    /// The first line is not `# tracksuit tracker log v1`.
    #[error("expected format line '# tracksuit tracker log v1', found '{found}'")]
    MissingFormatLine {
        /// The offending line (shortened).
        found: String,
    },
    /// The format line names a version this reader does not understand.
    #[error("unsupported tracker log version '{found}' (this reader understands v1)")]
    UnsupportedVersion {
        /// The version text after `log `.
        found: String,
    },
    /// The column header appeared before any `# units:` line.
    #[error("missing '# units:' line before the column header")]
    MissingUnits,
    /// A second `# units:` line was found.
    #[error("duplicate '# units:' line")]
    DuplicateUnits,
    /// The `# units:` line could not be accepted.
    #[error("bad units line: {reason}")]
    BadUnits {
        /// Why the units were rejected.
        reason: String,
    },
    /// The first non-comment line is not the expected column header.
    #[error("expected column header 'time_s,role,px,py,pz,qx,qy,qz,qw', found '{found}'")]
    BadColumnHeader {
        /// The offending line (shortened).
        found: String,
    },
}

/// Something wrong with one data row of a tracker log.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum RowError {
    /// Wrong number of comma-separated fields.
    #[error("expected 9 columns, found {found}")]
    ColumnCount {
        /// Number of fields in the row.
        found: usize,
    },
    /// A numeric field did not parse.
    #[error("column '{column}': cannot parse '{text}' as a number")]
    BadNumber {
        /// Column name from the header.
        column: &'static str,
        /// The field text (shortened).
        text: String,
    },
    /// A numeric field parsed to NaN or infinity.
    #[error("column '{column}': value '{text}' is not finite")]
    NonFinite {
        /// Column name from the header.
        column: &'static str,
        /// The field text (shortened).
        text: String,
    },
    /// The role field is not one of the six role names.
    #[error("unknown tracker role '{name}'")]
    UnknownRole {
        /// The field text (shortened).
        name: String,
    },
    /// The quaternion has (near-)zero or overflowing length and cannot be normalised.
    #[error("rotation quaternion has zero or non-finite length")]
    BadQuaternion,
    /// The line is not valid UTF-8.
    #[error("line is not valid UTF-8")]
    NotUtf8,
    /// The line exceeds the reader's line length limit.
    #[error("line longer than {limit} bytes")]
    LineTooLong {
        /// The limit in bytes.
        limit: usize,
    },
}

/// Error reading or writing a tracker log; messages start with `source:line:`.
#[derive(Debug, Error)]
pub enum TrackerLogError {
    /// The log file could not be opened.
    #[error("{path}: cannot open tracker log: {err}")]
    Open {
        /// Path as given.
        path: String,
        /// Underlying I/O error.
        #[source]
        err: io::Error,
    },
    /// An I/O error while reading a line.
    #[error("{source_name}:{line}: read error: {err}")]
    Read {
        /// Name of the log (path or caller-supplied name).
        source_name: String,
        /// 1-based line number being read.
        line: usize,
        /// Underlying I/O error.
        #[source]
        err: io::Error,
    },
    /// The header is missing or not understood.
    #[error("{source_name}:{line}: {kind}")]
    Header {
        /// Name of the log.
        source_name: String,
        /// 1-based line number of the problem.
        line: usize,
        /// What was wrong.
        kind: HeaderError,
    },
    /// A data row is malformed.
    #[error("{source_name}:{line}: {kind}")]
    Row {
        /// Name of the log.
        source_name: String,
        /// 1-based line number of the row.
        line: usize,
        /// What was wrong.
        kind: RowError,
    },
    /// An I/O error while writing, flushing, syncing or renaming.
    #[error("{target}: cannot write tracker log: {err}")]
    Write {
        /// Target path or writer name.
        target: String,
        /// Underlying I/O error.
        #[source]
        err: io::Error,
    },
    /// The writer was given a sample with NaN or infinite values.
    #[error("{target}: refusing to write non-finite {role} sample at time {time_secs} s")]
    NonFiniteSample {
        /// Target path or writer name.
        target: String,
        /// Role of the rejected sample.
        role: TrackerRole,
        /// Time of the rejected sample.
        time_secs: f64,
    },
}

impl TrackerLogError {
    /// The 1-based line number the error refers to, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Read { line, .. } | Self::Header { line, .. } | Self::Row { line, .. } => {
                Some(*line)
            }
            _ => None,
        }
    }
}

/// Shortens user text quoted in error messages to at most 60 characters.
pub(crate) fn shorten(text: &str) -> String {
    const MAX_CHARS: usize = 60;
    if text.chars().count() <= MAX_CHARS {
        return text.to_owned();
    }
    let mut out: String = text.chars().take(MAX_CHARS).collect();
    out.push_str("...");
    out
}
