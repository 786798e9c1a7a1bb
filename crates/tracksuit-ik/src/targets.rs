//! [`LimbTargets`]: the six world targets the IK-only solver poses the character from.

use glam::{Quat, Vec3};

/// A joint's goal in the world: where it is and how it is turned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTarget {
    /// Goal position of the joint (metres).
    pub pos_world: Vec3,
    /// Goal world rotation of the joint (the joint frame, not the tracker's: a calibrated
    /// tracker-to-joint offset is removed before this crate).
    pub rot_world: Quat,
}

impl JointTarget {
    /// A target from a position and a rotation.
    pub fn new(pos_world: Vec3, rot_world: Quat) -> Self {
        Self {
            pos_world,
            rot_world,
        }
    }
}

/// One target per tracker role; each is the matching joint of the character
/// (`docs/skeleton.md`): head, pelvis, the hands and the feet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbTargets {
    /// `head` joint.
    pub head: JointTarget,
    /// `pelvis` joint (the root).
    pub pelvis: JointTarget,
    /// `left_hand` joint.
    pub left_wrist: JointTarget,
    /// `right_hand` joint.
    pub right_wrist: JointTarget,
    /// `left_foot` joint.
    pub left_ankle: JointTarget,
    /// `right_foot` joint.
    pub right_ankle: JointTarget,
}
