//! Streaming reader for tracker log files.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use crate::TrackerSample;
use crate::error::{HeaderError, RowError, TrackerLogError};
use crate::row::parse_row;
use crate::units::{LogUnits, check_column_header, check_format_line, units_payload};

/// Longest accepted line in bytes (without the line ending).
pub const MAX_LINE_BYTES: usize = 4096;
/// How many skip reasons a lenient reader keeps for its summary.
pub const MAX_SKIP_REASONS: usize = 8;

const READ_BUFFER_BYTES: usize = 64 * 1024;

/// How a [`TrackerLogReader`] treats malformed data rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadMode {
    /// The first malformed row is returned as an error and ends iteration.
    Strict,
    /// Malformed rows are skipped and counted; see [`TrackerLogReader::skipped_rows`].
    Lenient,
}

/// Outcome of reading one physical line.
enum Line {
    /// A line is in the buffer.
    Text,
    /// The line exceeded [`MAX_LINE_BYTES`]; the rest of it was consumed.
    TooLong,
    /// End of input.
    End,
}

/// Streaming, constant-memory reader of a tracker log; yields one sample per row.
///
/// The header is checked on construction. Header problems and I/O errors are
/// always fatal; malformed data rows are fatal in [`ReadMode::Strict`] and
/// skipped in [`ReadMode::Lenient`]. Timestamps are never checked for order.
/// After an error has been yielded the iterator returns `None`.
pub struct TrackerLogReader<R> {
    input: R,
    source_name: String,
    mode: ReadMode,
    line_no: usize,
    buf: Vec<u8>,
    units: LogUnits,
    skipped_rows: u64,
    skip_reasons: Vec<TrackerLogError>,
    done: bool,
}

impl TrackerLogReader<BufReader<File>> {
    /// Opens the log at `path` and checks its header; the path is the source name.
    pub fn open(path: impl AsRef<Path>, mode: ReadMode) -> Result<Self, TrackerLogError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let file = File::open(path).map_err(|err| TrackerLogError::Open {
            path: name.clone(),
            err,
        })?;
        Self::from_reader(
            BufReader::with_capacity(READ_BUFFER_BYTES, file),
            name,
            mode,
        )
    }
}

impl<R: BufRead> TrackerLogReader<R> {
    /// Wraps `reader`, naming it `source_name` in errors, and checks the header.
    pub fn from_reader(
        reader: R,
        source_name: impl Into<String>,
        mode: ReadMode,
    ) -> Result<Self, TrackerLogError> {
        let mut this = Self {
            input: reader,
            source_name: source_name.into(),
            mode,
            line_no: 0,
            buf: Vec::with_capacity(256),
            units: LogUnits { position_to_m: 1.0 },
            skipped_rows: 0,
            skip_reasons: Vec::new(),
            done: false,
        };
        this.read_header()?;
        Ok(this)
    }

    /// The name used in error messages.
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    /// The read mode.
    pub fn mode(&self) -> ReadMode {
        self.mode
    }

    /// Number of the last line read (1-based; 0 before any line).
    pub fn line_number(&self) -> usize {
        self.line_no
    }

    /// Factor converting file positions to metres, from the units line.
    pub fn position_to_m(&self) -> f32 {
        self.units.position_to_m
    }

    /// Number of malformed rows skipped so far (lenient mode only).
    pub fn skipped_rows(&self) -> u64 {
        self.skipped_rows
    }

    /// The first [`MAX_SKIP_REASONS`] skipped-row errors, in file order.
    pub fn skip_reasons(&self) -> &[TrackerLogError] {
        &self.skip_reasons
    }

    /// One-line summary of skipped rows, e.g. for a log message; `None` if none skipped.
    pub fn skip_summary(&self) -> Option<String> {
        let first = self.skip_reasons.first()?;
        Some(format!(
            "{}: skipped {} malformed row(s); first: {first}",
            self.source_name, self.skipped_rows
        ))
    }

    /// Checks the format line, optional comments, units line and column header.
    fn read_header(&mut self) -> Result<(), TrackerLogError> {
        let first = self.next_header_line()?;
        check_format_line(&first).map_err(|kind| self.header_error(kind))?;
        let mut units = None;
        loop {
            let line = self.next_header_line()?;
            if line.is_empty() {
                continue;
            }
            if let Some(payload) = units_payload(&line) {
                if units.is_some() {
                    return Err(self.header_error(HeaderError::DuplicateUnits));
                }
                units = Some(LogUnits::parse(payload).map_err(|kind| self.header_error(kind))?);
            } else if !line.starts_with('#') {
                check_column_header(&line).map_err(|kind| self.header_error(kind))?;
                self.units = units.ok_or_else(|| self.header_error(HeaderError::MissingUnits))?;
                return Ok(());
            }
        }
    }

    /// Reads one trimmed header line as an owned string (headers are short).
    fn next_header_line(&mut self) -> Result<String, TrackerLogError> {
        match self.read_line()? {
            Line::End => Err(self.header_error(HeaderError::UnexpectedEnd)),
            Line::TooLong => Err(self.header_error(HeaderError::BadColumnHeader {
                found: format!("<line longer than {MAX_LINE_BYTES} bytes>"),
            })),
            Line::Text => match std::str::from_utf8(&self.buf) {
                Ok(text) => Ok(text.trim().to_owned()),
                Err(_) => Err(self.header_error(HeaderError::MissingFormatLine {
                    found: "<not UTF-8>".to_owned(),
                })),
            },
        }
    }

    fn header_error(&self, kind: HeaderError) -> TrackerLogError {
        TrackerLogError::Header {
            source_name: self.source_name.clone(),
            line: self.line_no.max(1),
            kind,
        }
    }

    /// Reads one physical line into `buf` (without its line ending), bounded in length.
    fn read_line(&mut self) -> Result<Line, TrackerLogError> {
        self.buf.clear();
        let limit = MAX_LINE_BYTES as u64 + 2;
        let result = (&mut self.input)
            .take(limit)
            .read_until(b'\n', &mut self.buf);
        let n = result.map_err(|err| self.read_error(err))?;
        if n == 0 {
            return Ok(Line::End);
        }
        self.line_no += 1;
        let complete = self.buf.last() == Some(&b'\n');
        if !complete && n as u64 == limit {
            self.discard_rest_of_line()?;
            return Ok(Line::TooLong);
        }
        strip_line_ending(&mut self.buf);
        if self.buf.len() > MAX_LINE_BYTES {
            return Ok(Line::TooLong);
        }
        Ok(Line::Text)
    }

    /// Consumes input up to and including the next newline, in bounded chunks.
    fn discard_rest_of_line(&mut self) -> Result<(), TrackerLogError> {
        loop {
            self.buf.clear();
            let chunk = READ_BUFFER_BYTES as u64;
            let result = (&mut self.input)
                .take(chunk)
                .read_until(b'\n', &mut self.buf);
            let n = result.map_err(|err| self.read_error(err))?;
            if n == 0 || self.buf.last() == Some(&b'\n') {
                return Ok(());
            }
        }
    }

    fn read_error(&self, err: std::io::Error) -> TrackerLogError {
        TrackerLogError::Read {
            source_name: self.source_name.clone(),
            line: self.line_no + 1,
            err,
        }
    }

    /// Reads lines until a data row parses, a fatal error, or the end.
    fn next_sample(&mut self) -> Option<Result<TrackerSample, TrackerLogError>> {
        loop {
            let row = match self.read_line() {
                Err(err) => return Some(Err(err)),
                Ok(Line::End) => return None,
                Ok(Line::TooLong) => Err(RowError::LineTooLong {
                    limit: MAX_LINE_BYTES,
                }),
                Ok(Line::Text) => match std::str::from_utf8(&self.buf) {
                    Err(_) => Err(RowError::NotUtf8),
                    Ok(text) => {
                        let text = text.trim();
                        if text.is_empty() || text.starts_with('#') {
                            continue;
                        }
                        parse_row(text, self.units.position_to_m)
                    }
                },
            };
            match row {
                Ok(sample) => return Some(Ok(sample)),
                Err(kind) => {
                    let err = TrackerLogError::Row {
                        source_name: self.source_name.clone(),
                        line: self.line_no,
                        kind,
                    };
                    if self.mode == ReadMode::Strict {
                        return Some(Err(err));
                    }
                    self.record_skip(err);
                }
            }
        }
    }

    fn record_skip(&mut self, err: TrackerLogError) {
        self.skipped_rows += 1;
        if self.skip_reasons.len() < MAX_SKIP_REASONS {
            self.skip_reasons.push(err);
        }
    }
}

impl<R: BufRead> Iterator for TrackerLogReader<R> {
    type Item = Result<TrackerSample, TrackerLogError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let item = self.next_sample();
        if !matches!(item, Some(Ok(_))) {
            self.done = true;
        }
        item
    }
}

/// Removes a trailing `\n` or `\r\n`.
fn strip_line_ending(buf: &mut Vec<u8>) {
    if buf.last() == Some(&b'\n') {
        buf.pop();
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    }
}
