//! BVH files in and out: [`load_clip`] retargets any known rig, [`save_clip`] writes ours.

use std::path::Path;

use glam::{Quat, Vec3};

use tracksuit_bvh::{Bvh, BvhJoint, Channel};

use crate::{Clip, MocapError, Retargeter, SourceRig};

/// Centimetres per metre: tracksuit's own BVH files are in centimetres, like most mocap.
const CM_PER_M: f32 = 100.0;

/// Reads a BVH file of a known rig and retargets it onto the character skeleton.
pub fn load_clip(path: &Path) -> Result<Clip, MocapError> {
    let bvh = tracksuit_bvh::read_file(path)?;
    clip_from_bvh(&bvh, &path.display().to_string())
}

/// Retargets a parsed BVH of a known rig onto the character skeleton.
pub fn clip_from_bvh(bvh: &Bvh, source_name: &str) -> Result<Clip, MocapError> {
    let rig = SourceRig::detect(bvh).ok_or_else(|| MocapError::UnknownRig {
        source_name: source_name.to_string(),
        root: bvh.joints.first().map(|j| j.name.clone()).unwrap_or_default(),
    })?;
    if bvh.frame_count == 0 {
        return Err(MocapError::NoFrames(source_name.to_string()));
    }
    let clip = Retargeter::new(&rig, bvh, source_name)?.retarget(bvh);
    Ok(clip)
}

/// The clip as BVH on the character skeleton (centimetres; root with 6 channels, every other
/// joint with `Zrotation Xrotation Yrotation`; end joints keep zero rotations).
pub fn clip_to_bvh(clip: &Clip) -> Result<Bvh, MocapError> {
    let rot = vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    let skeleton = &clip.skeleton;
    let joints: Vec<BvhJoint> = (0..skeleton.len())
        .map(|j| {
            let parent = skeleton.parents()[j];
            let channels = match parent {
                None => [vec![Channel::Xposition, Channel::Yposition, Channel::Zposition], rot.clone()].concat(),
                Some(_) => rot.clone(),
            };
            let offset = skeleton.offsets_in_parent()[j] * CM_PER_M;
            let mut joint = BvhJoint::new(skeleton.names()[j].clone(), parent, offset, channels);
            if skeleton.children(j).next().is_none() {
                joint.end_site = Some(Vec3::ZERO);
            }
            joint
        })
        .collect();
    let frames: Vec<Vec<(Vec3, Quat)>> = clip
        .poses
        .iter()
        .map(|pose| {
            (0..skeleton.len())
                .map(|j| {
                    let rot = pose.rot_local.get(j).copied().unwrap_or(Quat::IDENTITY);
                    let t = if j == 0 { pose.root_pos_world * CM_PER_M } else { skeleton.offsets_in_parent()[j] * CM_PER_M };
                    (t, rot)
                })
                .collect()
        })
        .collect();
    let frame_time_secs = 1.0 / clip.fps;
    Ok(Bvh::from_local_transforms(joints, frame_time_secs, frames.iter().map(|f| f.as_slice()))?)
}

/// Writes the clip as a BVH file (atomically: a temporary file renamed into place).
pub fn save_clip(clip: &Clip, path: &Path) -> Result<(), MocapError> {
    let bvh = clip_to_bvh(clip)?;
    tracksuit_bvh::write_file(&bvh, path)?;
    Ok(())
}
