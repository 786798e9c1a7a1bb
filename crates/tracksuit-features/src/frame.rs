//! [`frame_features`]: the 90 tracker features of one frame (METHOD.md, eq. 1).

use glam::{Quat, Vec3};

use tracksuit_math::RootFrame;
use tracksuit_math::rotation::{axis_angle_from_quat, rot6d_from_quat};
use tracksuit_trackers::{TrackerPose, TrackerRole};

/// Features per tracker: position (3), 6D rotation (6), linear velocity (3), angular velocity (3).
pub const FEATURES_PER_TRACKER: usize = 15;

/// Features per frame: six trackers in [`TrackerRole::ALL`] order.
pub const FRAME_FEATURES: usize = FEATURES_PER_TRACKER * TrackerRole::COUNT;

/// The features of frame `cur`, with `prev` the frame `dt_secs` before it (pass `cur` again
/// for the first frame: zero velocities).
///
/// Everything is in the root frame of `cur` (the pelvis tracker on the floor, yaw only), so
/// the features do not change when the whole motion is moved or turned about +Y. Per tracker:
/// position, rotation as 6D, linear velocity `(p - p_prev) / dt` and angular velocity
/// `axis_angle(q * q_prev^-1) / dt`, both taken in the world and turned into the root frame.
pub fn frame_features(
    prev: &[TrackerPose; TrackerRole::COUNT],
    cur: &[TrackerPose; TrackerRole::COUNT],
    dt_secs: f32,
) -> [f32; FRAME_FEATURES] {
    let pelvis = cur[TrackerRole::Pelvis.index()];
    let root = RootFrame::from_pelvis(pelvis.pos_world, pelvis.rot_world);
    let inv_dt = if dt_secs > 0.0 { 1.0 / dt_secs } else { 0.0 };
    let mut out = [0.0; FRAME_FEATURES];
    for (k, (p, c)) in prev.iter().zip(cur).enumerate() {
        let chunk = &mut out[k * FEATURES_PER_TRACKER..(k + 1) * FEATURES_PER_TRACKER];
        write_tracker(chunk, &root, p, c, inv_dt);
    }
    out
}

fn write_tracker(
    out: &mut [f32],
    root: &RootFrame,
    prev: &TrackerPose,
    cur: &TrackerPose,
    inv_dt: f32,
) {
    let pos = root.point_from_world(cur.pos_world);
    let rot = rot6d_from_quat(root.rotation_from_world(cur.rot_world));
    let lin_vel = root.vector_from_world((cur.pos_world - prev.pos_world) * inv_dt);
    let ang_vel = root.vector_from_world(angular_velocity(prev.rot_world, cur.rot_world) * inv_dt);
    out[0..3].copy_from_slice(&pos.to_array());
    out[3..9].copy_from_slice(&rot);
    out[9..12].copy_from_slice(&lin_vel.to_array());
    out[12..15].copy_from_slice(&ang_vel.to_array());
}

/// The world rotation vector from `prev` to `cur` (shortest way), radians.
fn angular_velocity(prev: Quat, cur: Quat) -> Vec3 {
    axis_angle_from_quat((cur * prev.inverse()).normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trackers(shift: Vec3, yaw: f32, t: f32) -> [TrackerPose; 6] {
        let turn = Quat::from_rotation_y(yaw);
        let local = [
            (Vec3::new(0.0, 1.6, 0.05), Quat::from_rotation_x(0.1 * t)),
            (Vec3::new(0.0, 0.95, 0.0), Quat::from_rotation_y(0.3 * t)),
            (Vec3::new(0.7, 1.4, 0.1 * t), Quat::from_rotation_z(0.2)),
            (Vec3::new(-0.7, 1.4, 0.0), Quat::from_rotation_z(-0.2 * t)),
            (Vec3::new(0.1, 0.08, 0.3 * t), Quat::IDENTITY),
            (
                Vec3::new(-0.1, 0.08 + 0.1 * t, 0.0),
                Quat::from_rotation_x(t),
            ),
        ];
        local.map(|(p, q)| {
            TrackerPose::new(shift + turn * (p + Vec3::new(0.0, 0.0, 0.5 * t)), turn * q)
        })
    }

    #[test]
    fn invariant_to_translation_and_yaw() {
        let dt = 1.0 / 30.0;
        let base = frame_features(
            &trackers(Vec3::ZERO, 0.0, 0.0),
            &trackers(Vec3::ZERO, 0.0, dt),
            dt,
        );
        for (shift, yaw) in [
            (Vec3::new(3.0, 0.0, -2.0), 1.3),
            (Vec3::new(-10.0, 0.0, 5.0), -2.9),
        ] {
            let moved = frame_features(&trackers(shift, yaw, 0.0), &trackers(shift, yaw, dt), dt);
            for (i, (a, b)) in base.iter().zip(&moved).enumerate() {
                assert!((a - b).abs() < 1e-4, "feature {i}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn velocities_match_finite_differences() {
        let dt = 0.1;
        let f = frame_features(
            &trackers(Vec3::ZERO, 0.0, 0.0),
            &trackers(Vec3::ZERO, 0.0, dt),
            dt,
        );
        // Pelvis: moves +Z at 0.5 m/s and turns about +Y at 0.3 rad/s; its own root frame
        // is turned by 0.03 rad, so compare lengths and the vertical component.
        let pelvis = &f[FEATURES_PER_TRACKER..2 * FEATURES_PER_TRACKER];
        assert!((Vec3::from_slice(&pelvis[9..12]).length() - 0.5).abs() < 1e-4);
        assert!((pelvis[13] - 0.3).abs() < 1e-4, "yaw rate {}", pelvis[13]);
        // Pelvis position in its own root frame: straight above the origin.
        assert!(
            pelvis[0].abs() < 1e-6 && (pelvis[1] - 0.95).abs() < 1e-6 && pelvis[2].abs() < 1e-6
        );
    }

    #[test]
    fn first_frame_has_zero_velocity() {
        let t = trackers(Vec3::ZERO, 0.4, 0.0);
        let f = frame_features(&t, &t, 1.0 / 30.0);
        for k in 0..6 {
            let v = &f[k * FEATURES_PER_TRACKER + 9..(k + 1) * FEATURES_PER_TRACKER];
            assert!(v.iter().all(|x| x.abs() < 1e-6));
        }
    }
}
