//! [`Pose`]: one frame of a skeleton's motion.

use glam::{Quat, Vec3};

/// One frame: each joint's rotation in its parent's frame, and the root's world position.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Local rotation of each joint (the root's is its world rotation).
    pub rot_local: Vec<Quat>,
    /// World position of the root joint (metres).
    pub root_pos_world: Vec3,
}

impl Pose {
    /// The rest pose of a skeleton of `joint_count` joints: zero rotations, root at `root_pos_world`.
    pub fn rest(joint_count: usize, root_pos_world: Vec3) -> Self {
        Self {
            rot_local: vec![Quat::IDENTITY; joint_count],
            root_pos_world,
        }
    }

    /// The pose a fraction `t` (0..=1) of the way from `self` to `other`: rotations slerped
    /// the short way round, the root lerped. Joints beyond the shorter pose are left out.
    pub fn interpolate(&self, other: &Pose, t: f32) -> Pose {
        let rot_local = self
            .rot_local
            .iter()
            .zip(&other.rot_local)
            .map(|(a, b)| slerp_shortest(*a, *b, t))
            .collect();
        Pose {
            rot_local,
            root_pos_world: self.root_pos_world.lerp(other.root_pos_world, t),
        }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.root_pos_world.is_finite() && self.rot_local.iter().all(|q| q.is_finite())
    }
}

fn slerp_shortest(a: Quat, b: Quat, t: f32) -> Quat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    a.slerp(b, t).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_rotations_the_short_way_and_the_root_linearly() {
        let a = Pose {
            rot_local: vec![Quat::IDENTITY],
            root_pos_world: Vec3::ZERO,
        };
        let turned = Quat::from_rotation_y(1.0);
        let b = Pose {
            rot_local: vec![-turned],
            root_pos_world: Vec3::new(2.0, 0.0, 0.0),
        };
        let mid = a.interpolate(&b, 0.5);
        assert!(mid.rot_local[0].angle_between(Quat::from_rotation_y(0.5)) < 1e-5);
        assert!((mid.root_pos_world - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-6);
        assert_eq!(a.interpolate(&b, 0.0), a);
    }
}
