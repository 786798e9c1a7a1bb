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
        Self { rot_local: vec![Quat::IDENTITY; joint_count], root_pos_world }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.root_pos_world.is_finite() && self.rot_local.iter().all(|q| q.is_finite())
    }
}
