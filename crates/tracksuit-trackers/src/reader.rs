//! Streaming reader for tracker log files.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use tracksuit_fs::encoding::{sniff, strip_utf8_bom};

use crate::TrackerSample;
use crate::error::{HeaderError, RowError, TrackerLogError, shorten_bytes};
use crate::limits::{MAX_LINE_BYTES, MAX_SKIPPED_LINE_BYTES};
use crate::row::parse_row;
use crate::timeline::{Timeline, consensus_time};
use crate::units::{LogUnits, check_column_header, check_format_line, units_payload};

/// How many skip reasons a lenient reader keeps for its summary.
pub const MAX_SKIP_REASONS: usize = 8;

/// How many parsed rows a lenient reader looks at before it trusts the first time, so that one
/// wild first timestamp is dropped instead of every row after it.
const ANCHOR_ROWS: usize = 8;

const READ_BUFFER_BYTES: usize = 64 * 1024;

/// How a [`TrackerLogReader`] treats malformed data rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadMode {
    /// The first malformed row is returned as an error and ends iteration.
    Strict,
    /// Malformed, implausible and out-of-order rows are skipped and counted; see
    /// [`TrackerLogReader::skipped_rows`].
    Lenient,
}

/// Outcome of reading one physical line.
enum Line {
    /// A line is in the buffer.
    Text,
    /// The line exceeded [`MAX_LINE_BYTES`]; its start is in the buffer, the rest unread.
    TooLong,
    /// End of input.
    End,
}

/// A parsed row with its line number, waiting for the lenient reader's time anchor.
struct Pending {
    sample: TrackerSample,
    line: usize,
}

/// Streaming, constant-memory reader of a tracker log; yields one sample per row.
///
/// The header is checked on construction. Header problems and I/O errors are always fatal;
/// malformed rows, and rows beyond the bounds of `crate::limits` (absolute time, the gap to the
/// previous accepted row, the whole span, position magnitude), and rows whose time is before
/// the latest accepted row of the same role (time going backwards; equal times are fine), are
/// fatal in [`ReadMode::Strict`] and skipped and counted in [`ReadMode::Lenient`], so each
/// role's samples come out in time order. After an error has been yielded the iterator returns `None`.
pub struct TrackerLogReader<R> {
    input: R,
    source_name: String,
    mode: ReadMode,
    line_no: usize,
    buf: Vec<u8>,
    units: LogUnits,
    timeline: Timeline,
    /// Lenient mode: parsed rows before the time anchor is chosen.
    pending: Vec<Pending>,
    /// Lenient mode: rows accepted against the anchor, not yet yielded.
    ready: VecDeque<TrackerSample>,
    accepted_rows: u64,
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
            timeline: Timeline::default(),
            pending: Vec::new(),
            ready: VecDeque::new(),
            accepted_rows: 0,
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

    /// Number of malformed, implausible or out-of-order rows skipped so far (lenient mode only).
    pub fn skipped_rows(&self) -> u64 {
        self.skipped_rows
    }

    /// Number of rows accepted so far (returned, or about to be returned, as samples).
    pub fn accepted_rows(&self) -> u64 {
        self.accepted_rows
    }

    /// Earliest and latest time of the rows accepted so far, seconds; `None` when no row was
    /// accepted (after the whole log has been read: the log has no valid rows).
    pub fn time_range_secs(&self) -> Option<(f64, f64)> {
        self.timeline.range_secs()
    }

    /// The first [`MAX_SKIP_REASONS`] skipped-row errors, in file order.
    pub fn skip_reasons(&self) -> &[TrackerLogError] {
        &self.skip_reasons
    }

    /// One-line summary of skipped rows, e.g. for a log message; `None` if none skipped.
    pub fn skip_summary(&self) -> Option<String> {
        let first = self.skip_reasons.first()?;
        Some(format!(
            "{}: skipped {} malformed, implausible or out-of-order row(s); first: {first}",
            tracksuit_fs::escape::Escaped(&self.source_name),
            self.skipped_rows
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

    /// Reads one trimmed header line as an owned string (headers are short). The first line
    /// may start with a UTF-8 byte-order mark; UTF-16, binary and CR-only files are named.
    fn next_header_line(&mut self) -> Result<String, TrackerLogError> {
        let line = self.read_line()?;
        let bytes = if self.line_no == 1 {
            let bytes = strip_utf8_bom(&self.buf);
            if let Some(problem) = sniff(bytes) {
                return Err(self.header_error(HeaderError::Encoding(problem)));
            }
            bytes
        } else {
            &self.buf
        };
        match line {
            Line::End => Err(self.header_error(HeaderError::UnexpectedEnd)),
            Line::TooLong => Err(self.header_error(HeaderError::LineTooLong {
                limit: MAX_LINE_BYTES,
            })),
            Line::Text => match std::str::from_utf8(bytes) {
                Ok(text) => Ok(text.trim().to_owned()),
                Err(_) => Err(self.header_error(HeaderError::NotUtf8 {
                    found: shorten_bytes(bytes),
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
            return Ok(Line::TooLong);
        }
        strip_line_ending(&mut self.buf);
        if self.buf.len() > MAX_LINE_BYTES {
            return Ok(Line::TooLong);
        }
        Ok(Line::Text)
    }

    /// Consumes input up to and including the next newline, in bounded chunks; a line longer
    /// than [`MAX_SKIPPED_LINE_BYTES`] in all is a fatal error.
    fn discard_rest_of_line(&mut self) -> Result<(), TrackerLogError> {
        let mut discarded = self.buf.len();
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
            discarded += n;
            if discarded > MAX_SKIPPED_LINE_BYTES {
                return Err(TrackerLogError::RunawayLine {
                    source_name: self.source_name.clone(),
                    line: self.line_no,
                    limit: MAX_SKIPPED_LINE_BYTES,
                });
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

    /// The next accepted sample, a fatal error, or the end.
    fn next_sample(&mut self) -> Option<Result<TrackerSample, TrackerLogError>> {
        loop {
            if let Some(sample) = self.ready.pop_front() {
                return Some(Ok(sample));
            }
            let (sample, line) = match self.next_parsed() {
                Err(err) => return Some(Err(err)),
                Ok(None) if self.pending.is_empty() => return None,
                Ok(None) => {
                    self.accept_pending();
                    continue;
                }
                Ok(Some(parsed)) => parsed,
            };
            if self.mode == ReadMode::Lenient && !self.timeline.is_anchored() {
                self.pending.push(Pending { sample, line });
                if self.pending.len() >= ANCHOR_ROWS {
                    self.accept_pending();
                }
                continue;
            }
            match self.accept(sample, line) {
                Ok(true) => return Some(Ok(sample)),
                Ok(false) => {}
                Err(err) => return Some(Err(err)),
            }
        }
    }

    /// Checks `sample`'s time against the rows accepted before: `Ok(true)` when accepted,
    /// `Ok(false)` when skipped (lenient), an error in strict mode.
    fn accept(&mut self, sample: TrackerSample, line: usize) -> Result<bool, TrackerLogError> {
        match self.timeline.check(sample.role, sample.time_secs) {
            Ok(()) => {
                self.timeline.accept(sample.role, sample.time_secs);
                self.accepted_rows += 1;
                Ok(true)
            }
            Err(kind) => self.reject(kind, line).map(|()| false),
        }
    }

    /// Lenient mode: anchors the timeline on the time most pending rows agree on, then accepts
    /// or skips the pending rows in file order.
    fn accept_pending(&mut self) {
        let pending = std::mem::take(&mut self.pending);
        if let Some(anchor_secs) = consensus_time(pending.iter().map(|p| p.sample.time_secs)) {
            self.timeline.anchor(anchor_secs);
        }
        for Pending { sample, line } in pending {
            // Lenient: `accept` skips instead of failing.
            if let Ok(true) = self.accept(sample, line) {
                self.ready.push_back(sample);
            }
        }
    }

    /// Reads lines until a data row parses (with its line number), a fatal error, or the end;
    /// malformed rows are errors in strict mode and skipped in lenient mode.
    fn next_parsed(&mut self) -> Result<Option<(TrackerSample, usize)>, TrackerLogError> {
        loop {
            let row = match self.read_line()? {
                Line::End => return Ok(None),
                Line::TooLong => Err(RowError::LineTooLong {
                    limit: MAX_LINE_BYTES,
                }),
                Line::Text => match std::str::from_utf8(&self.buf) {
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
                Ok(sample) => return Ok(Some((sample, self.line_no))),
                Err(kind @ RowError::LineTooLong { .. }) => {
                    self.reject(kind, self.line_no)?;
                    self.discard_rest_of_line()?;
                }
                Err(kind) => self.reject(kind, self.line_no)?,
            }
        }
    }

    /// A bad row: the error in strict mode, counted and skipped in lenient mode.
    fn reject(&mut self, kind: RowError, line: usize) -> Result<(), TrackerLogError> {
        let err = TrackerLogError::Row {
            source_name: self.source_name.clone(),
            line,
            kind,
        };
        if self.mode == ReadMode::Strict {
            return Err(err);
        }
        self.skipped_rows += 1;
        if self.skip_reasons.len() < MAX_SKIP_REASONS {
            self.skip_reasons.push(err);
        }
        Ok(())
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
