//! An [`Animation`] as BVH, through `tracksuit-bvh`, and BVH of the character back.
//!
//! The layout is the one `tracksuit retarget` writes: centimetres, the root with
//! `Xposition Yposition Zposition Zrotation Xrotation Yrotation`, every other joint with
//! `Zrotation Xrotation Yrotation`, each leaf joint with a zero `End Site` (so Blender gives it a
//! bone). Joint frames are world-aligned in the rest pose, so channel values are the local
//! rotations as they are.

use glam::Vec3;
use tracksuit_bvh::{Bvh, CM_PER_M};
use tracksuit_math::{Pose, Skeleton};

use crate::{Animation, ExportError};

/// `animation` as a [`Bvh`] (centimetres).
pub fn animation_to_bvh(animation: &Animation) -> Result<Bvh, ExportError> {
    if animation.is_empty() {
        return Err(ExportError::EmptyAnimation);
    }
    let poses: Vec<Pose> = (0..animation.len())
        .filter_map(|k| animation.pose(k))
        .collect();
    Ok(Bvh::from_skeleton_poses(
        animation.skeleton(),
        1.0 / animation.fps(),
        &poses,
    )?)
}

/// The BVH text of `animation`.
pub fn bvh_string(animation: &Animation) -> Result<String, ExportError> {
    let bvh = animation_to_bvh(animation)?;
    bvh.validate()?;
    Ok(tracksuit_bvh::to_string(&bvh))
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
        animation.push(&Pose {
            rot_local,
            root_pos_world,
        })?;
    }
    Ok(animation)
}
