//! [`TrackerGuard`]: keeps every tracker usable whatever arrives.

use tracksuit_trackers::{TrackerFrame, TrackerPose, TrackerRole};

use crate::{EngineStats, TrackerStatus};

/// Per-role memory of the last good reading.
#[derive(Debug, Clone, Copy)]
struct RoleState {
    /// Last accepted pose in the world.
    last_world: Option<TrackerPose>,
    /// Last accepted pose relative to the pelvis (for holding a tracker with the body).
    last_in_pelvis: TrackerPose,
    /// Seconds since the last accepted reading.
    since_good_secs: f32,
    /// The next usable reading is accepted without the jump test (the joint it maps to moved
    /// with a new calibration, so the last pose is no reference for it).
    skip_jump_test: bool,
}

/// Turns resampled tracker frames into six usable poses and a status per tracker.
///
/// A reading is rejected when missing, non-finite, or farther than `max_jump_m` from the last
/// accepted one; the tracker is then held at its last pose relative to the pelvis (the pelvis
/// itself holds still in the world). After `hold_secs` without an accepted reading the tracker
/// is `Lost` (still posed from the hold), and a tracker that reappears somewhere else is
/// accepted there (a relock). Trackers never seen are posed from `rest_in_pelvis`.
#[derive(Debug, Clone)]
pub struct TrackerGuard {
    roles: [RoleState; TrackerRole::COUNT],
    max_jump_m: f32,
    hold_secs: f32,
}

fn in_pelvis(pelvis: &TrackerPose, pose: &TrackerPose) -> TrackerPose {
    let inv = pelvis.rot_world.inverse();
    TrackerPose::new(
        inv * (pose.pos_world - pelvis.pos_world),
        (inv * pose.rot_world).normalize(),
    )
}

fn from_pelvis(pelvis: &TrackerPose, local: &TrackerPose) -> TrackerPose {
    TrackerPose::new(
        pelvis.pos_world + pelvis.rot_world * local.pos_world,
        (pelvis.rot_world * local.rot_world).normalize(),
    )
}

impl TrackerGuard {
    /// A guard with the trackers' rest poses relative to the pelvis (from the skeleton).
    pub fn new(
        rest_in_pelvis: [TrackerPose; TrackerRole::COUNT],
        max_jump_m: f32,
        hold_secs: f32,
    ) -> Self {
        let roles = rest_in_pelvis.map(|rest| RoleState {
            last_world: None,
            last_in_pelvis: rest,
            since_good_secs: f32::INFINITY,
            skip_jump_test: false,
        });
        Self {
            roles,
            max_jump_m,
            hold_secs,
        }
    }

    /// New limits for the jump test and the hold (checked by `EngineConfig::validate`).
    pub fn set_limits(&mut self, max_jump_m: f32, hold_secs: f32) {
        self.max_jump_m = max_jump_m;
        self.hold_secs = hold_secs;
    }

    /// A new calibration maps the trackers to other joint poses: trackers never seen take the
    /// new rest poses, and every tracker's next reading is accepted without the jump test
    /// (held poses keep their last place until then).
    pub fn recalibrate(&mut self, rest_in_pelvis: [TrackerPose; TrackerRole::COUNT]) {
        for (state, rest) in self.roles.iter_mut().zip(rest_in_pelvis) {
            if state.last_world.is_none() {
                state.last_in_pelvis = rest;
            }
            state.skip_jump_test = true;
        }
    }

    /// The six poses to use for `frame` (`dt_secs` after the previous one) and their status.
    pub fn apply(
        &mut self,
        frame: &TrackerFrame,
        dt_secs: f32,
        stats: &mut EngineStats,
    ) -> (
        [TrackerPose; TrackerRole::COUNT],
        [TrackerStatus; TrackerRole::COUNT],
    ) {
        let mut status = [TrackerStatus::Ok; TrackerRole::COUNT];
        let pelvis_index = TrackerRole::Pelvis.index();
        let pelvis = self.accept(
            pelvis_index,
            frame.poses[pelvis_index],
            dt_secs,
            stats,
            &mut status,
        );
        let pelvis_pose = pelvis
            .or(self.roles[pelvis_index].last_world)
            .unwrap_or(TrackerPose::IDENTITY);
        let mut poses = [pelvis_pose; TrackerRole::COUNT];
        for role in TrackerRole::ALL {
            let k = role.index();
            if k == pelvis_index {
                continue;
            }
            poses[k] = match self.accept(k, frame.poses[k], dt_secs, stats, &mut status) {
                Some(pose) => {
                    self.roles[k].last_in_pelvis = in_pelvis(&pelvis_pose, &pose);
                    pose
                }
                None => from_pelvis(&pelvis_pose, &self.roles[k].last_in_pelvis),
            };
        }
        (poses, status)
    }

    /// The accepted reading of role `k` this frame, or `None` (status set to held or lost).
    fn accept(
        &mut self,
        k: usize,
        reading: Option<TrackerPose>,
        dt_secs: f32,
        stats: &mut EngineStats,
        status: &mut [TrackerStatus],
    ) -> Option<TrackerPose> {
        let state = &mut self.roles[k];
        state.since_good_secs += dt_secs;
        let usable = reading.filter(|p| p.is_finite() && p.rot_world.length_squared() > 0.5);
        if usable.is_none() {
            stats.missing_readings += 1;
        }
        let accepted = usable.filter(|p| match state.last_world {
            None => true,
            Some(_) if state.skip_jump_test => true,
            Some(last) if (p.pos_world - last.pos_world).length() <= self.max_jump_m => true,
            Some(_) if state.since_good_secs > self.hold_secs => {
                stats.relocks += 1;
                true
            }
            Some(_) => {
                stats.rejected_jumps += 1;
                false
            }
        });
        match accepted {
            Some(pose) => {
                state.last_world = Some(pose);
                state.since_good_secs = 0.0;
                state.skip_jump_test = false;
                Some(pose)
            }
            None => {
                status[k] = if state.since_good_secs > self.hold_secs {
                    TrackerStatus::Lost
                } else {
                    TrackerStatus::Held
                };
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn frame(pelvis: Vec3, wrist: Option<Vec3>) -> TrackerFrame {
        let mut f = TrackerFrame::empty(0.0);
        for role in TrackerRole::ALL {
            f.set_pose(
                role,
                Some(TrackerPose::new(pelvis + Vec3::Y * 0.5, Quat::IDENTITY)),
            );
        }
        f.set_pose(
            TrackerRole::Pelvis,
            Some(TrackerPose::new(pelvis, Quat::IDENTITY)),
        );
        f.set_pose(
            TrackerRole::LeftWrist,
            wrist.map(|w| TrackerPose::new(w, Quat::IDENTITY)),
        );
        f
    }

    #[test]
    fn missing_wrist_is_carried_with_the_pelvis_then_lost() {
        let mut guard = TrackerGuard::new([TrackerPose::IDENTITY; 6], 0.5, 0.2);
        let mut stats = EngineStats::default();
        let dt = 1.0 / 30.0;
        guard.apply(
            &frame(Vec3::ZERO, Some(Vec3::new(0.7, 0.4, 0.0))),
            dt,
            &mut stats,
        );
        let (poses, status) = guard.apply(&frame(Vec3::new(0.1, 0.0, 0.0), None), dt, &mut stats);
        assert_eq!(status[TrackerRole::LeftWrist.index()], TrackerStatus::Held);
        assert!(
            (poses[TrackerRole::LeftWrist.index()].pos_world - Vec3::new(0.8, 0.4, 0.0)).length()
                < 1e-6
        );
        for _ in 0..10 {
            guard.apply(&frame(Vec3::new(0.1, 0.0, 0.0), None), dt, &mut stats);
        }
        let (_, status) = guard.apply(&frame(Vec3::new(0.1, 0.0, 0.0), None), dt, &mut stats);
        assert_eq!(status[TrackerRole::LeftWrist.index()], TrackerStatus::Lost);
        assert_eq!(stats.missing_readings, 12);
    }

    #[test]
    fn jumps_are_rejected_then_relocked_and_nan_is_held() {
        let mut guard = TrackerGuard::new([TrackerPose::IDENTITY; 6], 0.5, 0.1);
        let mut stats = EngineStats::default();
        let dt = 1.0 / 30.0;
        guard.apply(
            &frame(Vec3::ZERO, Some(Vec3::new(0.7, 0.4, 0.0))),
            dt,
            &mut stats,
        );
        let (poses, status) = guard.apply(
            &frame(Vec3::ZERO, Some(Vec3::new(5.0, 0.4, 0.0))),
            dt,
            &mut stats,
        );
        assert_eq!(status[TrackerRole::LeftWrist.index()], TrackerStatus::Held);
        assert!(poses[TrackerRole::LeftWrist.index()].pos_world.x < 1.0);
        assert_eq!(stats.rejected_jumps, 1);
        for _ in 0..5 {
            guard.apply(
                &frame(Vec3::ZERO, Some(Vec3::new(5.0, 0.4, 0.0))),
                dt,
                &mut stats,
            );
        }
        assert_eq!(
            stats.relocks, 1,
            "accepted at the new place after the hold time"
        );
        let (poses, status) = guard.apply(
            &frame(Vec3::ZERO, Some(Vec3::new(f32::NAN, 0.0, 0.0))),
            dt,
            &mut stats,
        );
        assert_eq!(status[TrackerRole::LeftWrist.index()], TrackerStatus::Held);
        assert!(poses.iter().all(|p| p.is_finite()));
    }

    #[test]
    fn after_a_recalibration_the_next_reading_skips_the_jump_test_once() {
        let mut guard = TrackerGuard::new([TrackerPose::IDENTITY; 6], 0.5, 1.0);
        let mut stats = EngineStats::default();
        let dt = 1.0 / 30.0;
        let wrist = |x: f32| frame(Vec3::ZERO, Some(Vec3::new(x, 0.4, 0.0)));
        guard.apply(&wrist(0.7), dt, &mut stats);
        guard.recalibrate([TrackerPose::IDENTITY; 6]);
        let (_, status) = guard.apply(&wrist(1.5), dt, &mut stats);
        assert_eq!(status[TrackerRole::LeftWrist.index()], TrackerStatus::Ok);
        let (_, status) = guard.apply(&wrist(2.3), dt, &mut stats);
        assert_eq!(
            status[TrackerRole::LeftWrist.index()],
            TrackerStatus::Held,
            "only the first reading after it"
        );
        guard.set_limits(5.0, 1.0);
        let (_, status) = guard.apply(&wrist(2.3), dt, &mut stats);
        assert_eq!(status[TrackerRole::LeftWrist.index()], TrackerStatus::Ok);
    }

    #[test]
    fn never_seen_trackers_use_the_rest_pose() {
        let rest = std::array::from_fn(|k| {
            TrackerPose::new(Vec3::new(0.0, k as f32 * 0.1, 0.0), Quat::IDENTITY)
        });
        let mut guard = TrackerGuard::new(rest, 0.5, 0.1);
        let mut stats = EngineStats::default();
        let mut f = TrackerFrame::empty(0.0);
        f.set_pose(
            TrackerRole::Pelvis,
            Some(TrackerPose::new(Vec3::new(1.0, 1.0, 1.0), Quat::IDENTITY)),
        );
        let (poses, status) = guard.apply(&f, 1.0 / 30.0, &mut stats);
        assert_eq!(status[TrackerRole::Head.index()], TrackerStatus::Lost);
        assert!(
            (poses[TrackerRole::Head.index()].pos_world - Vec3::new(1.0, 1.0, 1.0)).length() < 1e-6
        );
        assert!((poses[TrackerRole::RightAnkle.index()].pos_world.y - 1.5).abs() < 1e-6);
    }
}
