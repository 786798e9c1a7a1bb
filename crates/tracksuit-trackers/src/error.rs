//! Errors produced while reading or writing tracker logs.

use std::io;

use thiserror::Error;
use tracksuit_fs::encoding::TextEncodingProblem;
use tracksuit_fs::escape::Escaped;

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
    /// A header line exceeds [`crate::MAX_LINE_BYTES`].
    #[error("line is longer than {limit} bytes: not a tracker log")]
    LineTooLong {
        /// The limit in bytes.
        limit: usize,
    },
    /// A header line is not valid UTF-8.
    #[error("line is not valid UTF-8: '{found}'")]
    NotUtf8 {
        /// The offending line (shortened, invalid bytes as `\xNN`).
        found: String,
    },
    /// The first line is UTF-16, binary or has CR-only line endings (see
    /// [`tracksuit_fs::encoding::sniff`]).
    #[error("{0}")]
    Encoding(TextEncodingProblem),
}

/// Something wrong with one data row of a tracker log.
#[derive(Debug, Clone, PartialEq, Error)]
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
    #[error("line is longer than {limit} bytes")]
    LineTooLong {
        /// The limit in bytes.
        limit: usize,
    },
    /// The time is finite but outside [`crate::MAX_ABS_TIME_SECS`].
    #[error(
        "column 'time_s': {} s is outside the accepted range of -{} .. {} s (is the unit seconds?)",
        Number(*.time_secs), Number(*.limit_secs), Number(*.limit_secs)
    )]
    TimeOutOfRange {
        /// The time read.
        time_secs: f64,
        /// The limit, seconds.
        limit_secs: f64,
    },
    /// The time is too far from the previous accepted row's ([`crate::MAX_TIME_GAP_SECS`]).
    #[error(
        "time {} s is {} s away from the previous row's {} s; rows more than {} s apart are refused (split the log at the gap)",
        Number(*.time_secs), Number((.time_secs - .previous_secs).abs()), Number(*.previous_secs), Number(*.limit_secs)
    )]
    TimeGap {
        /// The time read.
        time_secs: f64,
        /// The time of the previous accepted row.
        previous_secs: f64,
        /// The limit, seconds.
        limit_secs: f64,
    },
    /// The time is before the latest accepted row of the same role: each tracker's rows must be
    /// in time order (equal times are fine; rows of different roles may interleave).
    #[error(
        "time {} s is before the previous {role} row's {} s: each tracker's rows must be in time order",
        Number(*.time_secs), Number(*.previous_secs)
    )]
    TimeBackwards {
        /// The row's role.
        role: TrackerRole,
        /// The time read.
        time_secs: f64,
        /// The latest accepted time of that role.
        previous_secs: f64,
    },
    /// The row would make the log span more than [`crate::MAX_TIME_SPAN_SECS`].
    #[error(
        "time {} s makes the log span more than {} s (from {} s); split the log",
        Number(*.time_secs), Number(*.limit_secs), Number(*.first_secs)
    )]
    TimeSpan {
        /// The time read.
        time_secs: f64,
        /// The earliest accepted time.
        first_secs: f64,
        /// The limit, seconds.
        limit_secs: f64,
    },
    /// A position component (in metres) beyond [`crate::MAX_POSITION_M`].
    #[error("column '{column}': position {} m is beyond the accepted ±{} m", Number::of_f32(*.position_m), Number::of_f32(*.limit_m))]
    PositionOutOfRange {
        /// Column name from the header.
        column: &'static str,
        /// The value in metres.
        position_m: f32,
        /// The limit in metres.
        limit_m: f32,
    },
}

/// Error reading or writing a tracker log; messages start with `source:line:`.
#[derive(Debug, Error)]
pub enum TrackerLogError {
    /// The log file could not be opened.
    #[error("{}: cannot open tracker log: {err}", Escaped(.path))]
    Open {
        /// Path as given.
        path: String,
        /// Underlying I/O error.
        #[source]
        err: io::Error,
    },
    /// An I/O error while reading a line.
    #[error("{}:{line}: read error: {err}", Escaped(.source_name))]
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
    #[error("{}:{line}: {kind}", Escaped(.source_name))]
    Header {
        /// Name of the log.
        source_name: String,
        /// 1-based line number of the problem.
        line: usize,
        /// What was wrong.
        kind: HeaderError,
    },
    /// A data row is malformed.
    #[error("{}:{line}: {kind}", Escaped(.source_name))]
    Row {
        /// Name of the log.
        source_name: String,
        /// 1-based line number of the row.
        line: usize,
        /// What was wrong.
        kind: RowError,
    },
    /// A line longer than [`crate::MAX_SKIPPED_LINE_BYTES`]: fatal even in lenient mode.
    #[error("{}:{line}: line is longer than {limit} bytes: the rest of the file is not a tracker log", Escaped(.source_name))]
    RunawayLine {
        /// Name of the log.
        source_name: String,
        /// 1-based line number of the line.
        line: usize,
        /// The limit in bytes.
        limit: usize,
    },
    /// An I/O error while writing, flushing, syncing or renaming.
    #[error("{}: cannot write tracker log: {err}", Escaped(.target))]
    Write {
        /// Target path or writer name.
        target: String,
        /// Underlying I/O error.
        #[source]
        err: io::Error,
    },
    /// The writer was given a sample with NaN or infinite values.
    #[error("{}: refusing to write non-finite {role} sample at time {time_secs} s", Escaped(.target))]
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
            Self::Read { line, .. }
            | Self::Header { line, .. }
            | Self::Row { line, .. }
            | Self::RunawayLine { line, .. } => Some(*line),
            _ => None,
        }
    }
}

/// Shortens user text quoted in error messages to at most 60 characters, control characters
/// escaped (so a hostile file cannot send terminal escape sequences through a message).
pub(crate) fn shorten(text: &str) -> String {
    const MAX_CHARS: usize = 60;
    match text.char_indices().nth(MAX_CHARS) {
        None => Escaped(text).to_string(),
        Some((end, _)) => format!("{}...", Escaped(text.get(..end).unwrap_or_default())),
    }
}

/// Shortens bytes that may not be UTF-8 for quoting, as [`shorten`] does for text.
pub(crate) fn shorten_bytes(bytes: &[u8]) -> String {
    const MAX_BYTES: usize = 60;
    let head = bytes.get(..MAX_BYTES).unwrap_or(bytes);
    let mut out = tracksuit_fs::escape::escaped_bytes(head);
    if head.len() < bytes.len() {
        out.push_str("...");
    }
    out
}

/// A number shown so that it is recognisable: plain for everyday magnitudes, `1e300` or
/// `1e-300` style for huge and tiny ones (never a 300-digit number, never `0` for 1e-300).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Number(pub f64);

impl Number {
    /// An `f32` shown as written (`1e30`, not the `1.0000000150474662e30` of its f64 value).
    pub(crate) fn of_f32(value: f32) -> Self {
        Self(value.to_string().parse().unwrap_or(f64::from(value)))
    }
}

impl std::fmt::Display for Number {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let magnitude = self.0.abs();
        if magnitude != 0.0 && !(1e-3..1e9).contains(&magnitude) {
            write!(f, "{:e}", self.0)
        } else {
            // At most 6 decimals, trailing zeros dropped.
            let text = format!("{:.6}", self.0);
            let text = text.trim_end_matches('0').trim_end_matches('.');
            f.write_str(text)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_recognisable() {
        assert_eq!(Number(1e300).to_string(), "1e300");
        assert_eq!(Number(-1e-300).to_string(), "-1e-300");
        assert_eq!(Number(3600.0).to_string(), "3600");
        assert_eq!(Number(0.25).to_string(), "0.25");
        assert_eq!(Number(0.0).to_string(), "0");
        assert_eq!(Number::of_f32(1e30).to_string(), "1e30");
        assert_eq!(Number::of_f32(-10001.0).to_string(), "-10001");
    }

    #[test]
    fn quoted_text_is_escaped_and_short() {
        assert_eq!(shorten("\x1b]0;PWNED\x07"), "\\x1b]0;PWNED\\x07");
        assert_eq!(shorten("\x1b[2J"), "\\x1b[2J");
        assert_eq!(shorten(&"é".repeat(70)), format!("{}...", "é".repeat(60)));
        assert_eq!(shorten_bytes(b"a\xff\x00"), "a\\xff\\0");
    }
}
