//! A single tracker pose in world space.

use glam::{Quat, Vec3};

/// One reading of one tracker, in world space (+Y up, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerPose {
    /// Tracker position in world space, metres.
    pub pos_world: Vec3,
    /// Tracker orientation in world space (unit quaternion).
    pub rot_world: Quat,
}

impl TrackerPose {
    /// The pose at the world origin with no rotation.
    pub const IDENTITY: TrackerPose = TrackerPose {
        pos_world: Vec3::ZERO,
        rot_world: Quat::IDENTITY,
    };

    /// Builds a pose from a world position (metres) and world rotation.
    pub fn new(pos_world: Vec3, rot_world: Quat) -> Self {
        Self {
            pos_world,
            rot_world,
        }
    }

    /// True when every component of position and rotation is finite.
    pub fn is_finite(&self) -> bool {
        self.pos_world.is_finite() && self.rot_world.is_finite()
    }

    /// Interpolates towards `other` by `alpha` (0 = self, 1 = other):
    /// linear in position, shortest-path slerp in rotation.
    pub fn interpolate(&self, other: &TrackerPose, alpha: f32) -> TrackerPose {
        let end_rot = if self.rot_world.dot(other.rot_world) < 0.0 {
            -other.rot_world
        } else {
            other.rot_world
        };
        TrackerPose {
            pos_world: self.pos_world.lerp(other.pos_world, alpha),
            rot_world: self.rot_world.slerp(end_rot, alpha).normalize(),
        }
    }
}

impl Default for TrackerPose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolate_takes_shortest_rotation_path() {
        let a = TrackerPose::new(Vec3::ZERO, Quat::from_rotation_y(0.1));
        // Same rotation as 0.3 rad about Y but with flipped sign.
        let b = TrackerPose::new(Vec3::new(2.0, 0.0, 0.0), -Quat::from_rotation_y(0.3));
        let mid = a.interpolate(&b, 0.5);
        assert!((mid.pos_world - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6);
        let expected = Quat::from_rotation_y(0.2);
        assert!(mid.rot_world.dot(expected).abs() > 1.0 - 1e-6);
    }

    #[test]
    fn finiteness_check() {
        assert!(TrackerPose::IDENTITY.is_finite());
        let bad = TrackerPose::new(Vec3::new(f32::NAN, 0.0, 0.0), Quat::IDENTITY);
        assert!(!bad.is_finite());
    }
}
