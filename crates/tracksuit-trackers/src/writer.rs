//! Tracker log writer with atomic file replacement.

use std::io::{self, BufWriter, Write};
use std::path::Path;

use tracksuit_fs::AtomicFile;

use crate::TrackerSample;
use crate::error::TrackerLogError;
use crate::row::format_row;
use crate::units::{COLUMN_HEADER, FORMAT_LINE, UNITS_LINE};

const WRITE_BUFFER_BYTES: usize = 64 * 1024;
const WRITER_TARGET_NAME: &str = "<writer>";

/// Where the rows go.
enum Sink<'w> {
    /// A temporary file renamed onto `target` by [`TrackerLogWriter::finish`].
    Atomic(AtomicFile),
    /// Any caller-supplied writer.
    Stream(BufWriter<Box<dyn Write + Send + 'w>>),
}

/// Writes tracker logs in the v1 format (metres, seconds, xyzw quaternions).
///
/// [`TrackerLogWriter::create`] writes to a temporary file in the target's
/// directory; only [`TrackerLogWriter::finish`] moves it into place, so a
/// writer dropped early leaves no file at the target path (an existing file
/// there is untouched until `finish`, which replaces it).
///
/// ```
/// # use tracksuit_trackers::*;
/// let mut bytes = Vec::new();
/// let mut writer = TrackerLogWriter::from_writer(&mut bytes)?;
/// writer.write_sample(&TrackerSample::new(0.0, TrackerRole::Head, TrackerPose::IDENTITY))?;
/// writer.finish()?;
/// assert!(String::from_utf8_lossy(&bytes).ends_with("0.000000,head,0.000000,0.000000,0.000000,0.0000000,0.0000000,0.0000000,1.0000000\n"));
/// # Ok::<(), TrackerLogError>(())
/// ```
pub struct TrackerLogWriter<'w> {
    sink: Sink<'w>,
    target_name: String,
    line: String,
    rows_written: u64,
}

impl TrackerLogWriter<'static> {
    /// Starts a log that will atomically replace `path` on [`finish`](Self::finish).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, TrackerLogError> {
        let target = path.as_ref().to_path_buf();
        let target_name = target.display().to_string();
        let file = AtomicFile::create(&target).map_err(|err| TrackerLogError::Write {
            target: target_name.clone(),
            err,
        })?;
        Self::start(Sink::Atomic(file), target_name)
    }
}

impl<'w> TrackerLogWriter<'w> {
    /// Writes a log to `writer` (e.g. `&mut Vec<u8>`; `Send`, so a recording can run on a
    /// thread of its own); [`finish`](Self::finish) flushes it.
    pub fn from_writer(writer: impl Write + Send + 'w) -> Result<Self, TrackerLogError> {
        let boxed: Box<dyn Write + Send + 'w> = Box::new(writer);
        let sink = Sink::Stream(BufWriter::with_capacity(WRITE_BUFFER_BYTES, boxed));
        Self::start(sink, WRITER_TARGET_NAME.to_owned())
    }

    /// Appends one row. Rejects samples with NaN or infinite values.
    pub fn write_sample(&mut self, sample: &TrackerSample) -> Result<(), TrackerLogError> {
        if !sample.is_finite() {
            return Err(TrackerLogError::NonFiniteSample {
                target: self.target_name.clone(),
                role: sample.role,
                time_secs: sample.time_secs,
            });
        }
        self.line.clear();
        format_row(sample, &mut self.line);
        self.write_line_buffer()?;
        self.rows_written += 1;
        Ok(())
    }

    /// Number of data rows written so far.
    pub fn rows_written(&self) -> u64 {
        self.rows_written
    }

    /// Flushes; for files also fsyncs, renames into place and syncs the directory.
    pub fn finish(self) -> Result<(), TrackerLogError> {
        let target_name = self.target_name;
        let to_err = |err: io::Error| TrackerLogError::Write {
            target: target_name.clone(),
            err,
        };
        match self.sink {
            Sink::Stream(mut out) => out.flush().map_err(to_err),
            Sink::Atomic(file) => file.commit().map_err(to_err),
        }
    }

    fn start(sink: Sink<'w>, target_name: String) -> Result<Self, TrackerLogError> {
        let mut this = Self {
            sink,
            target_name,
            line: String::with_capacity(128),
            rows_written: 0,
        };
        this.line = format!("{FORMAT_LINE}\n{UNITS_LINE}\n{COLUMN_HEADER}\n");
        this.write_line_buffer()?;
        Ok(this)
    }

    fn write_line_buffer(&mut self) -> Result<(), TrackerLogError> {
        let bytes = self.line.as_bytes();
        let result = match &mut self.sink {
            Sink::Atomic(file) => file.write_all(bytes),
            Sink::Stream(out) => out.write_all(bytes),
        };
        result.map_err(|err| TrackerLogError::Write {
            target: self.target_name.clone(),
            err,
        })
    }
}
