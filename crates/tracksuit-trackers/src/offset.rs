//! Rigid offset between a tracked joint and the tracker strapped to it.

use glam::{Quat, Vec3};
use rand::Rng;

use crate::TrackerPose;
use crate::noise::gaussian_vec3;

/// A rigid offset expressed in the tracked joint's local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerOffset {
    /// Tracker position relative to the joint, in the joint's frame, metres.
    pub pos_local: Vec3,
    /// Tracker rotation relative to the joint.
    pub rot_local: Quat,
}

impl TrackerOffset {
    /// No offset: the tracker sits exactly on the joint.
    pub const IDENTITY: TrackerOffset = TrackerOffset {
        pos_local: Vec3::ZERO,
        rot_local: Quat::IDENTITY,
    };

    /// An offset from a local position (metres) and local rotation.
    pub fn new(pos_local: Vec3, rot_local: Quat) -> Self {
        Self {
            pos_local,
            rot_local,
        }
    }

    /// A random offset: position per axis `N(0, pos_sigma_m)`, rotation by a
    /// scaled-axis vector with per-axis `N(0, rot_sigma_rad)`.
    pub fn random(pos_sigma_m: f32, rot_sigma_rad: f32, rng: &mut impl Rng) -> Self {
        let pos_local = gaussian_vec3(rng, pos_sigma_m);
        let rot_local = Quat::from_scaled_axis(gaussian_vec3(rng, rot_sigma_rad));
        Self {
            pos_local,
            rot_local,
        }
    }

    /// The tracker pose for a joint pose: `tracker = joint * offset`, i.e.
    /// `pos = joint.pos + joint.rot * pos_local`, `rot = joint.rot * rot_local`.
    pub fn apply(&self, joint_pose: TrackerPose) -> TrackerPose {
        TrackerPose {
            pos_world: joint_pose.pos_world + joint_pose.rot_world * self.pos_local,
            rot_world: (joint_pose.rot_world * self.rot_local).normalize(),
        }
    }
}

impl Default for TrackerOffset {
    fn default() -> Self {
        Self::IDENTITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn apply_composes_joint_then_offset() {
        let joint = TrackerPose::new(Vec3::new(1.0, 1.0, 0.0), Quat::from_rotation_y(FRAC_PI_2));
        let offset = TrackerOffset::new(Vec3::new(0.1, 0.0, 0.0), Quat::from_rotation_x(0.3));
        let tracker = offset.apply(joint);
        // Rotating +X by 90 degrees about +Y gives -Z.
        assert!((tracker.pos_world - Vec3::new(1.0, 1.0, -0.1)).length() < 1e-6);
        let expected = Quat::from_rotation_y(FRAC_PI_2) * Quat::from_rotation_x(0.3);
        assert!(tracker.rot_world.dot(expected).abs() > 1.0 - 1e-6);
        let same = TrackerOffset::IDENTITY.apply(joint);
        assert_eq!(same.pos_world, joint.pos_world);
        assert!(same.rot_world.dot(joint.rot_world) > 1.0 - 1e-6);
    }

    #[test]
    fn random_offsets_have_requested_sigma() {
        let mut rng = StdRng::seed_from_u64(42);
        let (pos_sigma, rot_sigma) = (0.02_f32, 0.1_f32);
        let draws = 20_000;
        let (mut pos_sq, mut rot_sq) = (0.0_f64, 0.0_f64);
        for _ in 0..draws {
            let offset = TrackerOffset::random(pos_sigma, rot_sigma, &mut rng);
            pos_sq += f64::from(offset.pos_local.length_squared());
            rot_sq += f64::from(offset.rot_local.to_scaled_axis().length_squared());
        }
        // Each has three N(0, sigma) components: E[|v|^2] = 3 sigma^2.
        let pos_std = (pos_sq / (3.0 * draws as f64)).sqrt();
        let rot_std = (rot_sq / (3.0 * draws as f64)).sqrt();
        assert!(
            (pos_std / f64::from(pos_sigma) - 1.0).abs() < 0.1,
            "pos std {pos_std}"
        );
        assert!(
            (rot_std / f64::from(rot_sigma) - 1.0).abs() < 0.1,
            "rot std {rot_std}"
        );
    }
}
