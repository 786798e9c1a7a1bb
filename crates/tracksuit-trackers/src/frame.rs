//! All six trackers at one instant.

use crate::{TrackerPose, TrackerRole};

/// All six trackers at one instant; `None` where a tracker had no reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerFrame {
    /// Frame time, seconds.
    pub time_secs: f64,
    /// Poses indexed by [`TrackerRole::index`].
    pub poses: [Option<TrackerPose>; 6],
}

impl TrackerFrame {
    /// A frame at `time_secs` with no tracker readings.
    pub fn empty(time_secs: f64) -> Self {
        Self {
            time_secs,
            poses: [None; TrackerRole::COUNT],
        }
    }

    /// The pose of `role`, if it had a reading.
    pub fn pose(&self, role: TrackerRole) -> Option<&TrackerPose> {
        self.poses.get(role.index()).and_then(Option::as_ref)
    }

    /// Sets (or clears) the pose of `role`.
    pub fn set_pose(&mut self, role: TrackerRole, pose: Option<TrackerPose>) {
        if let Some(slot) = self.poses.get_mut(role.index()) {
            *slot = pose;
        }
    }

    /// Number of roles with a reading.
    pub fn present_count(&self) -> usize {
        self.poses.iter().filter(|p| p.is_some()).count()
    }
}
