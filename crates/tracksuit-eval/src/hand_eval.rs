//! [`evaluate_hands`]: the hand model against two trivial baselines on motion with fingers.

use std::path::PathBuf;

use serde::Serialize;

use tracksuit_features::PoseEncoding;
use tracksuit_infer::HandModel;
use tracksuit_math::rotation::rot6d_from_quat;
use tracksuit_math::{JointTransform, Pose, character, forward_kinematics};
use tracksuit_metrics::{mpjre_deg, relative_position_error_cm};
use tracksuit_mocap::{Clip, load_clip};

use crate::{EvalError, mean_pose};

/// Errors of one method.
#[derive(Debug, Clone, Default, Serialize)]
pub struct HandMetrics {
    /// Mean geodesic local rotation error of the 30 finger joints, degrees.
    pub finger_rot_deg: f64,
    /// Mean fingertip position error relative to the wrist (in the wrist's frame), cm.
    pub fingertip_cm: f64,
}

/// The hand model and its baselines on one folder.
#[derive(Debug, Clone, Serialize)]
pub struct HandReport {
    /// Clips evaluated.
    pub clips: usize,
    /// Frames evaluated.
    pub frames: usize,
    /// The hand model, fed the true body pose of `t-1, t, t+1` (edge frames reused).
    pub model: HandMetrics,
    /// The training set's mean finger pose on every frame.
    pub mean_pose: HandMetrics,
    /// The flat T-pose hand (zero finger rotations).
    pub flat_hand: HandMetrics,
    /// Files skipped, with the reason.
    pub skipped: Vec<(PathBuf, String)>,
}

fn encodings(clip: &Clip) -> Result<(PoseEncoding, PoseEncoding), EvalError> {
    let body = PoseEncoding::body(&clip.skeleton)?;
    let fingers = PoseEncoding::fingers(&clip.skeleton)?;
    Ok((body, fingers))
}

/// The mean finger pose of `files` (see [`mean_pose`]) as the hand model's 6D output.
pub fn mean_finger_pose(files: &[PathBuf], fps: f32) -> Result<Vec<f32>, EvalError> {
    let pose = mean_pose(files, fps)?;
    let fingers = PoseEncoding::fingers(&tracksuit_math::character::skeleton())?;
    let mut out = vec![0.0; fingers.len()];
    fingers.encode(&pose, &mut out);
    Ok(out)
}

/// Running sums of one method.
#[derive(Default)]
struct Sums {
    rot: f64,
    tip: f64,
}

/// Evaluates `model`, the `mean` finger pose (6D) and the flat hand on every file.
pub fn evaluate_hands(
    model: &mut HandModel,
    files: &[PathBuf],
    mean: &[f32],
    fps: f32,
    on_file: &mut dyn FnMut(),
) -> Result<HandReport, EvalError> {
    let mut sums: [Sums; 3] = Default::default();
    let (mut clips, mut frames, mut skipped) = (0, 0usize, Vec::new());
    for path in files {
        match load_clip(path) {
            Ok(clip) => {
                let clip = clip.resampled(fps);
                let n = evaluate_clip(model, &clip, mean, &mut sums)?;
                clips += 1;
                frames += n;
            }
            Err(e) => skipped.push((path.clone(), e.to_string())),
        }
        on_file();
    }
    let n = frames.max(1) as f64;
    let metrics = |s: &Sums| HandMetrics {
        finger_rot_deg: s.rot / n,
        fingertip_cm: s.tip / n,
    };
    Ok(HandReport {
        clips,
        frames,
        model: metrics(&sums[0]),
        mean_pose: metrics(&sums[1]),
        flat_hand: metrics(&sums[2]),
        skipped,
    })
}

/// The hand model's input for every frame: body 6D of `t-1, t, t+1`, edges reused.
fn contexts(clip: &Clip, body: &PoseEncoding) -> Vec<f32> {
    let rows: Vec<Vec<f32>> = clip
        .poses
        .iter()
        .map(|p| {
            let mut row = vec![0.0; body.len()];
            body.encode(p, &mut row);
            row
        })
        .collect();
    let last = rows.len().saturating_sub(1);
    (0..rows.len())
        .flat_map(|t| [t.saturating_sub(1), t, (t + 1).min(last)])
        .flat_map(|k| rows[k].clone())
        .collect()
}

fn with_fingers(pose: &Pose, fingers: &PoseEncoding, values: &[f32]) -> Pose {
    let mut out = pose.clone();
    fingers.decode(values, &mut out);
    out
}

/// Adds one clip's errors for the three methods; returns its frame count.
fn evaluate_clip(
    model: &mut HandModel,
    clip: &Clip,
    mean: &[f32],
    sums: &mut [Sums; 3],
) -> Result<usize, EvalError> {
    let (body, fingers) = encodings(clip)?;
    let predicted = model.run(&contexts(clip, &body), clip.len())?;
    let finger_joints = fingers.joints().to_vec();
    let tips: Vec<(usize, usize)> = ["left", "right"]
        .iter()
        .flat_map(|side| {
            let wrist = clip.skeleton.index_of(&format!("{side}_hand"));
            character::FINGERS.iter().filter_map(move |f| {
                Some((clip.skeleton.index_of(&format!("{side}_{f}_tip"))?, wrist?))
            })
        })
        .collect();
    let flat = vec![rot6d_from_quat(glam::Quat::IDENTITY); finger_joints.len()].concat();
    let truth_fk: Vec<Vec<JointTransform>> = clip
        .poses
        .iter()
        .map(|p| forward_kinematics(&clip.skeleton, p))
        .collect();
    let truth_rot: Vec<_> = clip.poses.iter().map(|p| p.rot_local.clone()).collect();
    let size = fingers.len();
    for (method, sum) in sums.iter_mut().enumerate() {
        let poses: Vec<Pose> = clip
            .poses
            .iter()
            .enumerate()
            .map(|(t, p)| match method {
                0 => with_fingers(p, &fingers, &predicted[t * size..(t + 1) * size]),
                1 => with_fingers(p, &fingers, mean),
                _ => with_fingers(p, &fingers, &flat),
            })
            .collect();
        let fk: Vec<Vec<JointTransform>> = poses
            .iter()
            .map(|p| forward_kinematics(&clip.skeleton, p))
            .collect();
        let rot: Vec<_> = poses.into_iter().map(|p| p.rot_local).collect();
        let n = clip.len() as f64;
        sum.rot += mpjre_deg(&rot, &truth_rot, &finger_joints) * n;
        let per_side: f64 = ["left", "right"]
            .iter()
            .filter_map(|side| {
                let wrist = clip.skeleton.index_of(&format!("{side}_hand"))?;
                let side_tips: Vec<usize> = tips
                    .iter()
                    .filter(|(_, w)| *w == wrist)
                    .map(|(t, _)| *t)
                    .collect();
                Some(relative_position_error_cm(
                    &fk, &truth_fk, &side_tips, wrist,
                ))
            })
            .sum::<f64>()
            / 2.0;
        sum.tip += per_side * n;
    }
    Ok(clip.len())
}
