//! [`PoseHistory`]: the last ten frames' tracker poses, to place the root at the shown delay.

use tracksuit_features::WINDOW_FRAMES;
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::TrackerStatus;

/// One frame of the history: its time, the six joint poses and the trackers' status.
type HeldFrame = (
    f64,
    [TrackerPose; TrackerRole::COUNT],
    [TrackerStatus; TrackerRole::COUNT],
);

/// A ring of the last [`WINDOW_FRAMES`] frames of tracker poses (with their times and status).
#[derive(Debug, Clone, Default)]
pub struct PoseHistory {
    frames: Vec<HeldFrame>,
}

impl PoseHistory {
    /// Adds the newest frame, dropping the oldest beyond ten.
    pub fn push(
        &mut self,
        time_secs: f64,
        poses: [TrackerPose; TrackerRole::COUNT],
        status: [TrackerStatus; TrackerRole::COUNT],
    ) {
        if self.frames.len() == WINDOW_FRAMES {
            self.frames.remove(0);
        }
        self.frames.push((time_secs, poses, status));
    }

    /// Every frame held posed as `poses`, their times kept: after a dropout the held frames
    /// are stale, and the pose shown at a delay must not go back to them.
    pub fn fill_poses(&mut self, poses: [TrackerPose; TrackerRole::COUNT]) {
        for (_, held, _) in &mut self.frames {
            *held = poses;
        }
    }

    /// The poses `frames_back` frames before the newest (fractional: interpolated), clamped
    /// to what is held, with their time and the status of the nearer frame.
    pub fn at(&self, frames_back: f32) -> Option<HeldFrame> {
        let newest = self.frames.len().checked_sub(1)?;
        let back = frames_back.clamp(0.0, newest as f32);
        let lower = back.floor() as usize;
        let t = back - lower as f32;
        let (ta, a, status_a) = &self.frames[newest - lower];
        if t <= 0.0 || lower >= newest {
            return Some((*ta, *a, *status_a));
        }
        let (tb, b, status_b) = &self.frames[newest - lower - 1];
        let poses = std::array::from_fn(|k| a[k].interpolate(&b[k], t));
        let status = if t < 0.5 { *status_a } else { *status_b };
        Some((ta + (tb - ta) * f64::from(t), poses, status))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    #[test]
    fn looks_back_with_interpolation_and_clamps() {
        let mut h = PoseHistory::default();
        for k in 0..15 {
            let status = if k == 11 {
                TrackerStatus::Held
            } else {
                TrackerStatus::Ok
            };
            h.push(
                k as f64,
                [TrackerPose::new(Vec3::splat(k as f32), Quat::IDENTITY); 6],
                [status; 6],
            );
        }
        assert_eq!(h.at(0.0).unwrap().0, 14.0);
        let (t, p, status) = h.at(2.5).unwrap();
        assert_eq!(t, 11.5);
        assert!((p[0].pos_world.x - 11.5).abs() < 1e-6);
        assert_eq!(
            status[0],
            TrackerStatus::Held,
            "the nearer frame's (rounded half down)"
        );
        assert_eq!(h.at(2.4).unwrap().2[0], TrackerStatus::Ok);
        assert_eq!(h.at(30.0).unwrap().0, 5.0, "clamped to the oldest held");
        assert!(PoseHistory::default().at(0.0).is_none());
        h.fill_poses([TrackerPose::new(Vec3::splat(-1.0), Quat::IDENTITY); 6]);
        let (t, p, _) = h.at(3.0).unwrap();
        assert_eq!(
            (t, p[0].pos_world.x),
            (11.0, -1.0),
            "poses replaced, times kept"
        );
    }
}
