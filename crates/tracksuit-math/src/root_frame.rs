//! [`RootFrame`]: the pelvis projected onto the floor, turned by its heading only.
//!
//! This is the frame tracker features are expressed in (METHOD.md), which makes them
//! invariant to where the user stands and which way they face.

use glam::{Quat, Vec3};

/// A floor-level, yaw-only frame: `world_from_root`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootFrame {
    /// Origin on the floor (y = 0), below the pelvis.
    pub pos_world: Vec3,
    /// Heading: rotation about +Y by `yaw` radians (0 faces +Z).
    pub yaw: f32,
}

impl RootFrame {
    /// The root frame of a pelvis at `pos_world` turned by `rot_world`.
    ///
    /// The heading is the pelvis's forward axis (+Z in the character's convention)
    /// projected onto the floor, blended with its up axis (+Y) as the pelvis pitches:
    /// `forward - up * forward.y`. Upright this is the forward axis; bent over or lying
    /// on the back (forward vertical) the up axis, which then lies along the floor, takes
    /// over smoothly, so the heading is continuous and defined for every pose.
    pub fn from_pelvis(pos_world: Vec3, rot_world: Quat) -> Self {
        let forward = rot_world * Vec3::Z;
        let up = rot_world * Vec3::Y;
        let dir = forward - up * forward.y;
        let dir = if dir.x.hypot(dir.z) > 1e-6 {
            dir
        } else {
            rot_world * Vec3::NEG_X
        };
        Self {
            pos_world: Vec3::new(pos_world.x, 0.0, pos_world.z),
            yaw: dir.x.atan2(dir.z),
        }
    }

    /// Rotation of the frame in the world.
    pub fn rot_world(&self) -> Quat {
        Quat::from_rotation_y(self.yaw)
    }

    /// A world point in this frame.
    pub fn point_from_world(&self, pos_world: Vec3) -> Vec3 {
        self.rot_world().inverse() * (pos_world - self.pos_world)
    }

    /// A world direction (velocity, angular velocity) in this frame.
    pub fn vector_from_world(&self, v_world: Vec3) -> Vec3 {
        self.rot_world().inverse() * v_world
    }

    /// A world rotation in this frame.
    pub fn rotation_from_world(&self, rot_world: Quat) -> Quat {
        self.rot_world().inverse() * rot_world
    }

    /// A point in this frame back in the world.
    pub fn point_to_world(&self, pos_in_root: Vec3) -> Vec3 {
        self.pos_world + self.rot_world() * pos_in_root
    }

    /// A rotation in this frame back in the world.
    pub fn rotation_to_world(&self, rot_in_root: Quat) -> Quat {
        self.rot_world() * rot_in_root
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn projects_to_floor_and_keeps_yaw() {
        let rot = Quat::from_rotation_y(0.8) * Quat::from_rotation_x(0.3);
        let f = RootFrame::from_pelvis(Vec3::new(1.0, 0.9, -2.0), rot);
        assert_eq!(f.pos_world, Vec3::new(1.0, 0.0, -2.0));
        assert!((f.yaw - 0.8).abs() < 1e-5);
        let p = Vec3::new(0.3, 1.2, 0.4);
        assert!((f.point_to_world(f.point_from_world(p)) - p).length() < 1e-6);
        let q = Quat::from_rotation_z(0.4);
        assert!(f.rotation_to_world(f.rotation_from_world(q)).dot(q).abs() > 1.0 - 1e-6);
    }

    #[test]
    fn heading_is_continuous_through_vertical_pitch() {
        // Turned to face +X, then pitched forward and back through +-90 degrees: the
        // heading stays +X (yaw pi/2) the whole way.
        for i in -18..=18 {
            let pitch = i as f32 / 18.0 * FRAC_PI_2;
            let rot = Quat::from_rotation_y(FRAC_PI_2) * Quat::from_rotation_x(pitch);
            let f = RootFrame::from_pelvis(Vec3::ZERO, rot);
            assert!(
                (f.yaw - FRAC_PI_2).abs() < 1e-4,
                "pitch {pitch}: yaw {}",
                f.yaw
            );
        }
    }
}
