//! [`evaluate_body`]: the body model on virtual trackers of motion capture, per delay.

use std::path::PathBuf;

use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::Serialize;

use tracksuit_features::{PoseEncoding, WINDOW_FRAMES};
use tracksuit_infer::BodyModel;
use tracksuit_math::{character, forward_kinematics, JointTransform};
use tracksuit_metrics::{jitter, mpjpe_cm, mpjre_deg};
use tracksuit_mocap::virtual_trackers::tracker_frames;
use tracksuit_mocap::{load_clip, Clip};
use tracksuit_trackers::TrackerRole;

use crate::windows::{model_windows, pose_from_window};
use crate::{EvalError, TrackerCondition};

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct BodyEvalOptions {
    /// Delays to report (1..=10).
    pub delays: Vec<usize>,
    /// Tracker condition.
    pub condition: TrackerCondition,
    /// Seed of the noisy condition (per clip: seed and clip index).
    pub seed: u64,
    /// Model frame rate.
    pub fps: f32,
}

/// Metrics of one delay, means over every evaluated frame and body joint.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BodyMetrics {
    /// Delay in frames.
    pub delay: usize,
    /// Mean per-joint position error of the 21 body joints, cm.
    pub mpjpe_cm: f64,
    /// Mean geodesic local rotation error of the 21 body joints, degrees.
    pub mpjre_deg: f64,
    /// Mean jerk of the reconstructed body joints, 10^2 m/s^3.
    pub jitter: f64,
    /// Mean jerk of the ground truth over the same frames, 10^2 m/s^3.
    pub data_jitter: f64,
}

/// The evaluation of one model on one folder.
#[derive(Debug, Clone, Serialize)]
pub struct BodyReport {
    /// Tracker condition name.
    pub trackers: &'static str,
    /// Clips evaluated.
    pub clips: usize,
    /// Frames evaluated per delay (the same frames for every delay).
    pub frames: usize,
    /// Frame rate of the evaluation.
    pub fps: f32,
    /// One entry per delay.
    pub delays: Vec<BodyMetrics>,
    /// Files skipped, with the reason.
    pub skipped: Vec<(PathBuf, String)>,
}

/// Running frame-weighted sums of one delay.
#[derive(Default, Clone)]
struct Sums {
    mpjpe: f64,
    mpjre: f64,
    jitter: f64,
    data_jitter: f64,
    frames: usize,
    jitter_frames: usize,
}

/// Evaluates `model` on every `.bvh` of `files`, calling `on_file` after each.
pub fn evaluate_body(
    model: &mut BodyModel,
    files: &[PathBuf],
    options: &BodyEvalOptions,
    on_file: &mut dyn FnMut(),
) -> Result<BodyReport, EvalError> {
    if options.delays.is_empty() || options.delays.iter().any(|d| !(1..=WINDOW_FRAMES).contains(d)) {
        return Err(EvalError::Input(format!("delays must be in 1..={WINDOW_FRAMES}")));
    }
    let mut sums = vec![Sums::default(); options.delays.len()];
    let (mut clips, mut skipped) = (0, Vec::new());
    for (index, path) in files.iter().enumerate() {
        match load_clip(path) {
            Ok(clip) => {
                if evaluate_clip(model, &clip.resampled(options.fps), index, options, &mut sums)? {
                    clips += 1;
                } else {
                    skipped.push((path.clone(), "too short for every delay".to_string()));
                }
            }
            Err(e) => skipped.push((path.clone(), e.to_string())),
        }
        on_file();
    }
    let frames = sums.first().map_or(0, |s| s.frames);
    let delays = options.delays.iter().zip(&sums).map(|(d, s)| finish(*d, s)).collect();
    Ok(BodyReport { trackers: options.condition.name(), clips, frames, fps: options.fps, delays, skipped })
}

fn finish(delay: usize, s: &Sums) -> BodyMetrics {
    let n = s.frames.max(1) as f64;
    let nj = s.jitter_frames.max(1) as f64;
    BodyMetrics { delay, mpjpe_cm: s.mpjpe / n, mpjre_deg: s.mpjre / n, jitter: s.jitter / nj, data_jitter: s.data_jitter / nj }
}

/// Adds one clip to the sums; false when it is too short to evaluate.
fn evaluate_clip(model: &mut BodyModel, clip: &Clip, index: usize, options: &BodyEvalOptions, sums: &mut [Sums]) -> Result<bool, EvalError> {
    let mut rng = StdRng::seed_from_u64(options.seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let vt = options.condition.options(&mut rng);
    let trackers = tracker_frames(clip, options.fps, &vt, &mut rng).map_err(|j| EvalError::Input(format!("no tracked joint {j}")))?;
    let max_delay = options.delays.iter().copied().max().unwrap_or(1);
    // Frames every delay can show: a full window ends at the frame, and one ends max_delay - 1 later.
    let first = WINDOW_FRAMES;
    let last = trackers.len().min(clip.len()).saturating_sub(max_delay);
    if last < first + 4 {
        return Ok(false);
    }
    let windows = model_windows(model, &trackers, options.fps)?;
    let body = PoseEncoding::body(&clip.skeleton).map_err(|j| EvalError::Input(format!("no body joint {j}")))?;
    let joints = character::indices_of(&clip.skeleton, &character::BODY_JOINTS).map_err(EvalError::Input)?;
    let truth_poses = &clip.poses[first..last];
    let truth: Vec<Vec<JointTransform>> = truth_poses.iter().map(|p| forward_kinematics(&clip.skeleton, p)).collect();
    let truth_rot: Vec<_> = truth_poses.iter().map(|p| p.rot_local.clone()).collect();
    let pelvis = TrackerRole::Pelvis.index();
    for (delay, sum) in options.delays.iter().zip(sums.iter_mut()) {
        let mut poses = Vec::with_capacity(last - first);
        for f in first..last {
            let out = windows.body_6d(f, *delay).ok_or_else(|| EvalError::Input(format!("no window for frame {f}")))?;
            let pelvis_pose = trackers[f].poses[pelvis].unwrap_or_default();
            poses.push(pose_from_window(&clip.skeleton, &body, out, &pelvis_pose));
        }
        let pred: Vec<Vec<JointTransform>> = poses.iter().map(|p| forward_kinematics(&clip.skeleton, p)).collect();
        let pred_rot: Vec<_> = poses.into_iter().map(|p| p.rot_local).collect();
        let n = truth.len();
        sum.mpjpe += mpjpe_cm(&pred, &truth, &joints) * n as f64;
        sum.mpjre += mpjre_deg(&pred_rot, &truth_rot, &joints) * n as f64;
        let nj = n.saturating_sub(3);
        sum.jitter += jitter(&pred, &joints, f64::from(options.fps)) * nj as f64;
        sum.data_jitter += jitter(&truth, &joints, f64::from(options.fps)) * nj as f64;
        sum.frames += n;
        sum.jitter_frames += nj;
    }
    Ok(true)
}
