//! [`TrackerFilter`]: One Euro filtering (Casiez, Roussel, Vogel 2012) of tracker frames.
//!
//! Each tracker's position and rotation are smoothed by a low-pass filter whose cutoff rises
//! with the speed: still trackers are steadied (jitter), fast ones follow with little lag.

use glam::{Quat, Vec3};

use crate::{TrackerFrame, TrackerPose, TrackerRole};

/// Parameters of the One Euro filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneEuroParams {
    /// Cutoff frequency at rest, Hz (lower: smoother when still, more lag).
    pub min_cutoff_hz: f32,
    /// Increase of the cutoff per unit of speed (m/s for positions, rad/s for rotations).
    pub beta: f32,
    /// Cutoff of the speed estimate, Hz.
    pub derivative_cutoff_hz: f32,
}

/// Default filter of positions. Chosen on a subset of the Bandai Namco *train* clips with the
/// `noisy` tracker condition (`tracksuit eval --filter --filter-cutoff-hz C --filter-beta B`):
/// 5 Hz / 10 halved the jitter without costing accuracy; 3 Hz / 5 smoothed more but lagged
/// (MPJPE +0.1 cm), 8 Hz / 20 smoothed less.
pub const POSITION_FILTER: OneEuroParams = OneEuroParams {
    min_cutoff_hz: 5.0,
    beta: 10.0,
    derivative_cutoff_hz: 1.0,
};
/// Default filter of rotations (the same cutoff, a quarter of the speed coefficient per rad/s).
pub const ROTATION_FILTER: OneEuroParams = OneEuroParams {
    min_cutoff_hz: 5.0,
    beta: 2.5,
    derivative_cutoff_hz: 1.0,
};

/// Smoothing factor of a first-order low-pass at `cutoff_hz` for a step of `dt_secs`.
fn alpha(cutoff_hz: f32, dt_secs: f32) -> f32 {
    let tau = 1.0 / (std::f32::consts::TAU * cutoff_hz.max(1e-3));
    1.0 / (1.0 + tau / dt_secs.max(1e-6))
}

/// Filter state of one tracker.
#[derive(Debug, Clone, Copy)]
struct RoleFilter {
    pose: TrackerPose,
    speed_m_per_s: f32,
    speed_rad_per_s: f32,
}

/// One Euro filters for the six trackers; a missing reading passes through and resets nothing.
#[derive(Debug, Clone)]
pub struct TrackerFilter {
    position: OneEuroParams,
    rotation: OneEuroParams,
    roles: [Option<RoleFilter>; TrackerRole::COUNT],
}

impl Default for TrackerFilter {
    fn default() -> Self {
        Self::new(POSITION_FILTER, ROTATION_FILTER)
    }
}

impl TrackerFilter {
    /// A filter with the given position and rotation parameters.
    pub fn new(position: OneEuroParams, rotation: OneEuroParams) -> Self {
        Self {
            position,
            rotation,
            roles: [None; TrackerRole::COUNT],
        }
    }

    /// Forgets every tracker's history.
    pub fn reset(&mut self) {
        self.roles = [None; TrackerRole::COUNT];
    }

    /// The filtered frame, `dt_secs` after the previous one.
    pub fn apply(&mut self, frame: &TrackerFrame, dt_secs: f32) -> TrackerFrame {
        let mut out = *frame;
        for (slot, state) in out.poses.iter_mut().zip(self.roles.iter_mut()) {
            let Some(pose) = slot.filter(|p| p.is_finite()) else {
                continue;
            };
            let next = match state {
                None => RoleFilter {
                    pose,
                    speed_m_per_s: 0.0,
                    speed_rad_per_s: 0.0,
                },
                Some(prev) => step(prev, &pose, dt_secs, &self.position, &self.rotation),
            };
            *state = Some(next);
            *slot = Some(next.pose);
        }
        out
    }
}

fn step(
    prev: &RoleFilter,
    raw: &TrackerPose,
    dt: f32,
    pos: &OneEuroParams,
    rot: &OneEuroParams,
) -> RoleFilter {
    let raw_speed = (raw.pos_world - prev.pose.pos_world).length() / dt.max(1e-6);
    let speed_m_per_s =
        prev.speed_m_per_s + alpha(pos.derivative_cutoff_hz, dt) * (raw_speed - prev.speed_m_per_s);
    let a_pos = alpha(pos.min_cutoff_hz + pos.beta * speed_m_per_s, dt);
    let pos_world: Vec3 = prev.pose.pos_world.lerp(raw.pos_world, a_pos);
    let raw_rot = if prev.pose.rot_world.dot(raw.rot_world) < 0.0 {
        -raw.rot_world
    } else {
        raw.rot_world
    };
    let raw_ang = prev.pose.rot_world.angle_between(raw_rot) / dt.max(1e-6);
    let speed_rad_per_s = prev.speed_rad_per_s
        + alpha(rot.derivative_cutoff_hz, dt) * (raw_ang - prev.speed_rad_per_s);
    let a_rot = alpha(rot.min_cutoff_hz + rot.beta * speed_rad_per_s, dt);
    let rot_world: Quat = prev.pose.rot_world.slerp(raw_rot, a_rot).normalize();
    RoleFilter {
        pose: TrackerPose::new(pos_world, rot_world),
        speed_m_per_s,
        speed_rad_per_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn frame(pos: Vec3, rot: Quat) -> TrackerFrame {
        let mut f = TrackerFrame::empty(0.0);
        for role in TrackerRole::ALL {
            f.set_pose(role, Some(TrackerPose::new(pos, rot)));
        }
        f
    }

    #[test]
    fn steadies_a_still_noisy_tracker() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut filter = TrackerFilter::default();
        let (mut raw_err, mut out_err) = (0.0, 0.0);
        for _ in 0..300 {
            let noise = Vec3::new(
                rng.random::<f32>() - 0.5,
                rng.random::<f32>() - 0.5,
                rng.random::<f32>() - 0.5,
            ) * 0.02;
            let out = filter.apply(&frame(Vec3::Y + noise, Quat::IDENTITY), 1.0 / 30.0);
            raw_err += noise.length();
            out_err += (out.poses[0].unwrap().pos_world - Vec3::Y).length();
        }
        assert!(
            out_err < 0.8 * raw_err,
            "filtered {out_err} vs raw {raw_err}"
        );
    }

    #[test]
    fn follows_fast_motion_with_little_lag() {
        let mut filter = TrackerFilter::default();
        let mut last = Vec3::ZERO;
        for k in 0..60 {
            let target = Vec3::new(2.0 * k as f32 / 30.0, 1.0, 0.0);
            last = filter
                .apply(
                    &frame(target, Quat::from_rotation_y(k as f32 * 0.1)),
                    1.0 / 30.0,
                )
                .poses[0]
                .unwrap()
                .pos_world;
        }
        let truth = Vec3::new(2.0 * 59.0 / 30.0, 1.0, 0.0);
        assert!(
            (last - truth).length() < 0.05,
            "lag {}",
            (last - truth).length()
        );
    }

    #[test]
    fn missing_and_bad_readings_pass_through() {
        let mut filter = TrackerFilter::default();
        filter.apply(&frame(Vec3::ONE, Quat::IDENTITY), 1.0 / 30.0);
        let mut f = frame(Vec3::ONE, Quat::IDENTITY);
        f.set_pose(TrackerRole::Head, None);
        f.set_pose(
            TrackerRole::Pelvis,
            Some(TrackerPose::new(Vec3::NAN, Quat::IDENTITY)),
        );
        let out = filter.apply(&f, 1.0 / 30.0);
        assert!(out.poses[0].is_none());
        assert!(
            !out.poses[1].unwrap().is_finite(),
            "left for the guard to reject"
        );
    }
}
