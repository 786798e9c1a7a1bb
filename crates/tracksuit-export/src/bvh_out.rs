//! An [`Animation`] as BVH, through `tracksuit-bvh`, and BVH of the character back.
//!
//! The layout is the one `tracksuit retarget` writes: centimetres, the root with
//! `Xposition Yposition Zposition Zrotation Xrotation Yrotation`, every other joint with
//! `Zrotation Xrotation Yrotation`, each leaf joint with a zero `End Site` (so Blender gives it a
//! bone). Joint frames are world-aligned in the rest pose, so channel values are the local
//! rotations as they are.

use glam::{Quat, Vec3};
use tracksuit_bvh::{Bvh, BvhJoint, Channel};
use tracksuit_math::{Pose, Skeleton};

use crate::{Animation, ExportError};

/// Centimetres per metre: BVH files are in centimetres, like most motion capture.
const CM_PER_M: f32 = 100.0;

/// `animation` as a [`Bvh`] (centimetres).
pub fn animation_to_bvh(animation: &Animation) -> Result<Bvh, ExportError> {
    if animation.is_empty() {
        return Err(ExportError::EmptyAnimation);
    }
    let skeleton = animation.skeleton();
    let offsets = skeleton.offsets_in_parent();
    let mut frame: Vec<(Vec3, Quat)> = Vec::with_capacity(skeleton.len());
    let mut frames: Vec<Vec<(Vec3, Quat)>> = Vec::with_capacity(animation.len());
    for k in 0..animation.len() {
        frame.clear();
        let (Some(rotations), Some(root)) = (animation.rotations(k), animation.root_position(k)) else { break };
        for (j, q) in rotations.iter().enumerate() {
            let t = if j == 0 { Vec3::from_array(root) } else { offsets[j] };
            frame.push((t * CM_PER_M, Quat::from_array(*q)));
        }
        frames.push(frame.clone());
    }
    let bvh = Bvh::from_local_transforms(bvh_joints(skeleton), 1.0 / animation.fps(), frames.iter().map(Vec::as_slice))?;
    Ok(bvh)
}

/// The BVH text of `animation`.
pub fn bvh_string(animation: &Animation) -> Result<String, ExportError> {
    let bvh = animation_to_bvh(animation)?;
    bvh.validate()?;
    Ok(tracksuit_bvh::to_string(&bvh))
}

fn bvh_joints(skeleton: &Skeleton) -> Vec<BvhJoint> {
    let rot = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    let pos = [Channel::Xposition, Channel::Yposition, Channel::Zposition];
    (0..skeleton.len())
        .map(|j| {
            let parent = skeleton.parents()[j];
            let channels = if parent.is_none() { [pos, rot].concat() } else { rot.to_vec() };
            let offset = skeleton.offsets_in_parent()[j] * CM_PER_M;
            let mut joint = BvhJoint::new(skeleton.names()[j].clone(), parent, offset, channels);
            if skeleton.children(j).next().is_none() {
                joint.end_site = Some(Vec3::ZERO);
            }
            joint
        })
        .collect()
}

/// Reads BVH written by [`bvh_string`] (or any BVH whose rest frames are world-aligned, in
/// centimetres) back into an [`Animation`] on the file's own hierarchy.
pub fn animation_from_bvh(bvh: &Bvh) -> Result<Animation, ExportError> {
    let names = bvh.joints.iter().map(|j| j.name.clone()).collect();
    let parents = bvh.joints.iter().map(|j| j.parent).collect();
    let offsets = bvh.joints.iter().map(|j| j.offset / CM_PER_M).collect();
    let skeleton = Skeleton::new(names, parents, offsets)?;
    let mut animation = Animation::new(skeleton, 1.0 / bvh.frame_time_secs)?;
    let mut locals = Vec::new();
    for k in 0..bvh.frame_count {
        if !bvh.frame_local_transforms(k, &mut locals) {
            break;
        }
        let rot_local = locals.iter().map(|(_, q)| *q).collect();
        let root_pos_world = locals.first().map_or(Vec3::ZERO, |(t, _)| *t / CM_PER_M);
        animation.push(&Pose { rot_local, root_pos_world })?;
    }
    Ok(animation)
}
