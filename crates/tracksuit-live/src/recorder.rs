//! [`Recorder`]: a live source's readings written to a tracker log (the converter's format,
//! docs/tracker-log.md) with their arrival times, so a live session can be converted
//! (`tracksuit convert`) or replayed ([`LogReplay`](crate::LogReplay)) later. The log appears
//! at its path only when [`Recorder::finish`] completes it (an atomic write: a crash leaves
//! no half-written file, and an existing file is replaced only then).

use std::path::Path;

use tracksuit_trackers::TrackerLogWriter;

use crate::{Arrival, LiveError};

/// A recording in progress.
pub struct Recorder {
    writer: TrackerLogWriter<'static>,
}

impl Recorder {
    /// Starts a recording that will be written to `path`.
    pub fn create(path: &Path) -> Result<Self, LiveError> {
        Ok(Self {
            writer: TrackerLogWriter::create(path)?,
        })
    }

    /// Records one arrival's readings (the source has already refused non-finite ones).
    pub fn record(&mut self, arrival: &Arrival) -> Result<(), LiveError> {
        for sample in &arrival.samples {
            self.writer.write_sample(sample)?;
        }
        Ok(())
    }

    /// Rows recorded so far.
    pub fn rows(&self) -> u64 {
        self.writer.rows_written()
    }

    /// Completes the log at its path.
    pub fn finish(self) -> Result<(), LiveError> {
        Ok(self.writer.finish()?)
    }
}
