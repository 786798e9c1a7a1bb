//! [`mean_pose`]: the mean local pose of a motion folder (the IK-only baseline's neutral pose
//! and the hand baseline's mean hand).

use std::path::PathBuf;

use glam::Vec3;

use tracksuit_math::Pose;
use tracksuit_math::rotation::{quat_from_rot6d, rot6d_from_quat};
use tracksuit_mocap::load_clip;

use crate::EvalError;

/// Per joint, the mean of the 6D local rotations over every frame of `files` (at `fps`),
/// orthonormalised; the root at rest.
pub fn mean_pose(files: &[PathBuf], fps: f32) -> Result<Pose, EvalError> {
    let mut sum: Vec<[f64; 6]> = Vec::new();
    let mut count = 0usize;
    for path in files {
        let clip = load_clip(path)?.resampled(fps);
        sum.resize(clip.skeleton.len(), [0.0; 6]);
        for pose in &clip.poses {
            for (s, q) in sum.iter_mut().zip(&pose.rot_local) {
                for (a, b) in s.iter_mut().zip(rot6d_from_quat(*q)) {
                    *a += f64::from(b);
                }
            }
            count += 1;
        }
    }
    if count == 0 {
        return Err(EvalError::Input("no frames to average a pose over".into()));
    }
    let rot_local = sum
        .iter()
        .map(|s| {
            let mean: [f32; 6] = std::array::from_fn(|k| (s[k] / count as f64) as f32);
            quat_from_rot6d(&mean)
        })
        .collect();
    let mut pose = Pose {
        rot_local,
        root_pos_world: Vec3::ZERO,
    };
    if let Some(root) = pose.rot_local.first_mut() {
        *root = glam::Quat::IDENTITY;
    }
    Ok(pose)
}
