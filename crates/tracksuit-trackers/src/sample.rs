//! A timestamped reading of one tracker.

use crate::{TrackerPose, TrackerRole};

/// One timestamped reading of one tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerSample {
    /// Capture time, seconds (arbitrary epoch shared by all trackers of a session).
    pub time_secs: f64,
    /// Which tracker produced the reading.
    pub role: TrackerRole,
    /// The tracker's world pose.
    pub pose: TrackerPose,
}

impl TrackerSample {
    /// Builds a sample.
    pub fn new(time_secs: f64, role: TrackerRole, pose: TrackerPose) -> Self {
        Self {
            time_secs,
            role,
            pose,
        }
    }

    /// True when the time and every pose component are finite.
    pub fn is_finite(&self) -> bool {
        self.time_secs.is_finite() && self.pose.is_finite()
    }
}
