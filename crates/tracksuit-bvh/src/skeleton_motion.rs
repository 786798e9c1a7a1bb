//! [`Bvh::from_skeleton_poses`]: BVH of poses of a tracksuit skeleton (the layout tracksuit writes).

use glam::{Quat, Vec3};
use tracksuit_math::{Pose, Skeleton};

use crate::{Bvh, BvhError, BvhJoint, Channel};

/// Centimetres per metre: tracksuit's BVH files are in centimetres, like most motion capture.
pub const CM_PER_M: f32 = 100.0;

impl Bvh {
    /// BVH of `poses` of `skeleton` (whose joint frames are world-aligned at rest, as the
    /// character's are): centimetres; the root with `Xposition Yposition Zposition Zrotation
    /// Xrotation Yrotation`, every other joint with `Zrotation Xrotation Yrotation`; each leaf
    /// with a zero `End Site` (so Blender gives it a bone). Missing rotations are identity.
    pub fn from_skeleton_poses<'a>(
        skeleton: &Skeleton,
        frame_time_secs: f32,
        poses: impl IntoIterator<Item = &'a Pose>,
    ) -> Result<Bvh, BvhError> {
        let offsets = skeleton.offsets_in_parent();
        let frames: Vec<Vec<(Vec3, Quat)>> = poses
            .into_iter()
            .map(|pose| {
                (0..skeleton.len())
                    .map(|j| {
                        let rot = pose.rot_local.get(j).copied().unwrap_or(Quat::IDENTITY);
                        let t = if j == 0 {
                            pose.root_pos_world
                        } else {
                            offsets[j]
                        };
                        (t * CM_PER_M, rot)
                    })
                    .collect()
            })
            .collect();
        Bvh::from_local_transforms(
            skeleton_joints(skeleton),
            frame_time_secs,
            frames.iter().map(Vec::as_slice),
        )
    }
}

/// The BVH hierarchy of `skeleton` in the layout of [`Bvh::from_skeleton_poses`].
fn skeleton_joints(skeleton: &Skeleton) -> Vec<BvhJoint> {
    let rot = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    let pos = [Channel::Xposition, Channel::Yposition, Channel::Zposition];
    (0..skeleton.len())
        .map(|j| {
            let parent = skeleton.parents()[j];
            let channels = if parent.is_none() {
                [pos, rot].concat()
            } else {
                rot.to_vec()
            };
            let mut joint = BvhJoint::new(
                skeleton.names()[j].clone(),
                parent,
                skeleton.offsets_in_parent()[j] * CM_PER_M,
                channels,
            );
            if skeleton.children(j).next().is_none() {
                joint.end_site = Some(Vec3::ZERO);
            }
            joint
        })
        .collect()
}
