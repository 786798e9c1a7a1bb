//! BVH files in and out: [`load_clip`] retargets any known rig, [`save_clip`] writes ours.

use std::path::Path;

use tracksuit_bvh::Bvh;

use crate::{Clip, MocapError, Retargeter, SourceRig};

/// Reads a BVH file of a known rig and retargets it onto the character skeleton.
pub fn load_clip(path: &Path) -> Result<Clip, MocapError> {
    let bvh = tracksuit_bvh::read_file(path)?;
    clip_from_bvh(&bvh, &path.display().to_string())
}

/// Retargets a parsed BVH of a known rig onto the character skeleton.
pub fn clip_from_bvh(bvh: &Bvh, source_name: &str) -> Result<Clip, MocapError> {
    let rig = SourceRig::detect(bvh).ok_or_else(|| MocapError::UnknownRig {
        source_name: source_name.to_string(),
        root: bvh
            .joints
            .first()
            .map(|j| j.name.clone())
            .unwrap_or_default(),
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
    Ok(Bvh::from_skeleton_poses(
        &clip.skeleton,
        1.0 / clip.fps,
        &clip.poses,
    )?)
}

/// Writes the clip as a BVH file (atomically: a temporary file renamed into place).
pub fn save_clip(clip: &Clip, path: &Path) -> Result<(), MocapError> {
    let bvh = clip_to_bvh(clip)?;
    tracksuit_bvh::write_file(&bvh, path)?;
    Ok(())
}
