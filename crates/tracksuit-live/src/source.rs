//! [`TrackerSource`]: where live tracker readings come from (VMC over OSC, a HID device, a
//! tracker log replayed at its recorded timing), each reading stamped on the source's clock,
//! and [`SourceStats`], what every source counts.

use std::time::{Duration, Instant};

use tracksuit_trackers::TrackerSample;

use crate::LiveError;

/// Readings that arrived together (one OSC packet, one HID report, one replayed moment).
#[derive(Debug, Clone, PartialEq)]
pub struct Arrival {
    /// When they arrived (the start of the latency a frame's output is measured from).
    pub received: Instant,
    /// The readings, stamped on the source's clock ([`TrackerSource::now_secs`]).
    pub samples: Vec<TrackerSample>,
}

/// A live stream of tracker readings.
pub trait TrackerSource: Send {
    /// What status lines and the viewer call it, e.g. "VMC on 127.0.0.1:39539".
    fn name(&self) -> &str;

    /// Waits at most `timeout` for the next readings; `Ok(None)` when none came (or the
    /// source has finished: [`TrackerSource::is_finished`]).
    fn next(&mut self, timeout: Duration) -> Result<Option<Arrival>, LiveError>;

    /// The source's clock, seconds: the time base of its samples, always running forward
    /// (wall time since it started for a live source; the log's time for a replay).
    fn now_secs(&self) -> f64;

    /// Whether the source has nothing more to give (a replay at its end); live sources never
    /// finish.
    fn is_finished(&self) -> bool {
        false
    }

    /// What the source received and dropped so far.
    fn stats(&self) -> SourceStats;
}

/// What a source received and dropped, since it started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SourceStats {
    /// Packets (or reports, or replayed rows) received.
    pub packets: u64,
    /// Tracker readings handed on.
    pub readings: u64,
    /// Packets that could not be decoded at all (truncated, garbled, not OSC, short reports).
    pub malformed: u64,
    /// Packets over the size limit.
    pub oversized: u64,
    /// Messages at an address the source does not read.
    pub unknown_address: u64,
    /// Messages with the wrong number or types of arguments.
    pub wrong_arguments: u64,
    /// Readings with NaN, infinite or out-of-range values.
    pub non_finite: u64,
    /// Readings from a tracker no role is assigned to.
    pub unmapped: u64,
    /// Packets from an address the source does not accept (`--allow-from`).
    pub not_allowed: u64,
    /// Arrivals dropped because the engine had fallen behind (the queue keeps the newest).
    pub queue_full: u64,
}

impl SourceStats {
    /// Adds `delta`'s counts to these (e.g. one packet's, counted as it was decoded).
    pub fn add(&mut self, delta: &SourceStats) {
        self.packets += delta.packets;
        self.readings += delta.readings;
        self.malformed += delta.malformed;
        self.oversized += delta.oversized;
        self.unknown_address += delta.unknown_address;
        self.wrong_arguments += delta.wrong_arguments;
        self.non_finite += delta.non_finite;
        self.unmapped += delta.unmapped;
        self.not_allowed += delta.not_allowed;
        self.queue_full += delta.queue_full;
    }

    /// Everything dropped, whatever the reason.
    pub fn dropped(&self) -> u64 {
        self.malformed
            + self.oversized
            + self.unknown_address
            + self.wrong_arguments
            + self.non_finite
            + self.unmapped
            + self.not_allowed
            + self.queue_full
    }
}
