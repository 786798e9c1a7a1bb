//! Forward kinematics: local rotations to world transforms, in one parents-first loop.

use glam::{Quat, Vec3};

use crate::{Pose, Skeleton};

/// A joint's transform in the world: `world_from_joint`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTransform {
    /// Joint position in the world (metres).
    pub pos_world: Vec3,
    /// Joint rotation in the world.
    pub rot_world: Quat,
}

impl JointTransform {
    /// The identity transform at the origin.
    pub const IDENTITY: Self = Self {
        pos_world: Vec3::ZERO,
        rot_world: Quat::IDENTITY,
    };

    /// Maps a point in the joint's frame to the world.
    pub fn transform_point(&self, point_in_joint: Vec3) -> Vec3 {
        self.pos_world + self.rot_world * point_in_joint
    }
}

/// World transforms of every joint of `skeleton` in `pose`.
///
/// Joints beyond `pose.rot_local.len()` keep their rest rotation.
pub fn forward_kinematics(skeleton: &Skeleton, pose: &Pose) -> Vec<JointTransform> {
    let mut out = Vec::with_capacity(skeleton.len());
    forward_kinematics_into(skeleton, pose, &mut out);
    out
}

/// As [`forward_kinematics`], reusing `out`'s allocation.
pub fn forward_kinematics_into(skeleton: &Skeleton, pose: &Pose, out: &mut Vec<JointTransform>) {
    out.clear();
    let offsets = skeleton.offsets_in_parent();
    for (i, parent) in skeleton.parents().iter().enumerate() {
        let rot_local = pose.rot_local.get(i).copied().unwrap_or(Quat::IDENTITY);
        let joint = match parent {
            None => JointTransform {
                pos_world: pose.root_pos_world,
                rot_world: rot_local,
            },
            Some(p) => {
                let parent = out[*p];
                JointTransform {
                    pos_world: parent.transform_point(offsets[i]),
                    rot_world: parent.rot_world * rot_local,
                }
            }
        };
        out.push(joint);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    fn chain() -> Skeleton {
        Skeleton::new(
            vec!["root".into(), "upper".into(), "lower".into(), "tip".into()],
            vec![None, Some(0), Some(1), Some(2)],
            vec![
                Vec3::ZERO,
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
            ],
        )
        .unwrap()
    }

    fn assert_near(a: Vec3, b: Vec3) {
        assert!((a - b).length() < 1e-6, "{a:?} != {b:?}");
    }

    #[test]
    fn rest_pose_matches_rest_positions() {
        let s = chain();
        let fk = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        for (t, p) in fk.iter().zip(s.rest_positions_world()) {
            assert_near(t.pos_world, p);
        }
    }

    /// Hand-computed: root turned 90 degrees about +Y (x -> -z), `lower` bent 90 degrees about +Z.
    #[test]
    fn bent_chain_matches_hand_computation() {
        let s = chain();
        let mut pose = Pose::rest(s.len(), Vec3::new(2.0, 0.0, 0.0));
        pose.rot_local[0] = Quat::from_rotation_y(FRAC_PI_2);
        pose.rot_local[2] = Quat::from_rotation_z(FRAC_PI_2);
        let fk = forward_kinematics(&s, &pose);
        // upper: root + (0,1,0) (rotation about Y leaves it).
        assert_near(fk[1].pos_world, Vec3::new(2.0, 1.0, 0.0));
        // lower: upper + Ry(90)*(1,0,0) = upper + (0,0,-1).
        assert_near(fk[2].pos_world, Vec3::new(2.0, 1.0, -1.0));
        // tip: lower + Ry(90)*Rz(90)*(1,0,0) = lower + Ry(90)*(0,1,0) = lower + (0,1,0).
        assert_near(fk[3].pos_world, Vec3::new(2.0, 2.0, -1.0));
        assert!(
            fk[3]
                .rot_world
                .angle_between(Quat::from_rotation_y(FRAC_PI_2) * Quat::from_rotation_z(FRAC_PI_2))
                < 1e-3
        );
    }

    #[test]
    fn short_pose_keeps_rest_rotations() {
        let s = chain();
        let pose = Pose {
            rot_local: vec![Quat::IDENTITY],
            root_pos_world: Vec3::ZERO,
        };
        let fk = forward_kinematics(&s, &pose);
        assert_eq!(fk.len(), 4);
        assert_near(fk[3].pos_world, Vec3::new(2.0, 1.0, 0.0));
    }
}
