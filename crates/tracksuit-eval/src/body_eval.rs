//! [`evaluate_body`]: the reconstruction methods on virtual trackers of motion capture, per delay.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::Serialize;

use tracksuit_engine::{EngineConfig, FootLock, Limbs, limb_targets};
use tracksuit_features::{BodyMeasurements, PoseEncoding, WINDOW_FRAMES};
use tracksuit_ik::IkOnly;
use tracksuit_infer::BodyModel;
use tracksuit_math::{JointTransform, Pose, character, forward_kinematics};
use tracksuit_metrics::{foot_skating, jitter, mpjpe_cm, mpjre_deg};
use tracksuit_mocap::virtual_trackers::{tracked_joint_indices, tracker_frames};
use tracksuit_mocap::{Clip, load_clip};
use tracksuit_trackers::{TrackerFilter, TrackerFrame, TrackerPose, TrackerRole};

use crate::windows::{ModelWindows, engine_tracker_frames, model_windows, pose_from_window};
use crate::{EvalError, TrackerCondition};

/// The methods compared, as named in `metrics.json`.
pub const METHODS: [&str; 3] = ["ik_only", "model", "model_ik"];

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
    /// The IK pass of `model_ik` (foot IK always; wrist IK and the knee damping as set).
    pub ik: EngineConfig,
    /// The neutral pose of the IK-only baseline (local rotations; the training set's mean).
    pub neutral: Option<Pose>,
    /// Smooth the trackers with the engine's One Euro filter before every method.
    pub filter: Option<TrackerFilter>,
}

/// Metrics of one method at one delay, means over every evaluated frame.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BodyMetrics {
    /// Mean per-joint position error of the 21 body joints, cm.
    pub mpjpe_cm: f64,
    /// Mean geodesic local rotation error of the 21 body joints, degrees.
    pub mpjre_deg: f64,
    /// Mean jerk of the body joints, 10^2 m/s^3.
    pub jitter: f64,
    /// Foot skating FS1 (eq. 7, H = 25 cm), cm per frame.
    pub fs1: f64,
    /// Foot skating FS2 (contact from the ground truth), cm per frame.
    pub fs2: f64,
    /// Mean distance between the live trackers and the matching joints of the shown pose, cm.
    pub tracker_dist_cm: f64,
}

/// The motion data's own jitter and foot skating over the evaluated frames.
#[derive(Debug, Clone, Default, Serialize)]
pub struct DataMetrics {
    /// Mean jerk of the ground truth, 10^2 m/s^3.
    pub jitter: f64,
    /// FS1 of the ground truth, cm per frame.
    pub fs1: f64,
    /// FS2 of the ground truth, cm per frame.
    pub fs2: f64,
}

/// The evaluation of every method on one folder.
#[derive(Debug, Clone, Serialize)]
pub struct BodyReport {
    /// Tracker condition name.
    pub trackers: &'static str,
    /// Clips evaluated.
    pub clips: usize,
    /// Frames evaluated per delay (the same frames for every delay and method).
    pub frames: usize,
    /// Frame rate of the evaluation.
    pub fps: f32,
    /// Per method (`ik_only`, `model`, `model_ik`), per delay: the metrics. `ik_only` has no
    /// window, so its numbers are the same at every delay.
    pub methods: BTreeMap<String, BTreeMap<usize, BodyMetrics>>,
    /// The data's own jitter and foot skating.
    pub data: DataMetrics,
    /// Files skipped, with the reason.
    pub skipped: Vec<(PathBuf, String)>,
}

/// Frame-weighted running sums of one method at one delay.
#[derive(Default, Clone)]
struct Sums {
    m: BodyMetrics,
    frames: f64,
    jerk_frames: f64,
}

impl Sums {
    fn add(&mut self, m: &BodyMetrics, frames: usize) {
        let (n, nj) = (frames as f64, frames.saturating_sub(3) as f64);
        self.m.mpjpe_cm += m.mpjpe_cm * n;
        self.m.mpjre_deg += m.mpjre_deg * n;
        self.m.fs1 += m.fs1 * n;
        self.m.fs2 += m.fs2 * n;
        self.m.tracker_dist_cm += m.tracker_dist_cm * n;
        self.m.jitter += m.jitter * nj;
        self.frames += n;
        self.jerk_frames += nj;
    }

    fn mean(&self) -> BodyMetrics {
        let (n, nj) = (self.frames.max(1.0), self.jerk_frames.max(1.0));
        BodyMetrics {
            mpjpe_cm: self.m.mpjpe_cm / n,
            mpjre_deg: self.m.mpjre_deg / n,
            jitter: self.m.jitter / nj,
            fs1: self.m.fs1 / n,
            fs2: self.m.fs2 / n,
            tracker_dist_cm: self.m.tracker_dist_cm / n,
        }
    }
}

/// One clip prepared for scoring.
struct Scored<'a> {
    clip: &'a Clip,
    trackers: Vec<TrackerFrame>,
    truth: Vec<Vec<JointTransform>>,
    truth_rot: Vec<Vec<glam::Quat>>,
    first: usize,
    joints: Vec<usize>,
    feet: Vec<usize>,
    tracked: [usize; TrackerRole::COUNT],
    fps: f64,
}

impl Scored<'_> {
    /// Metrics of `poses` (frames `first..`), shown `delay` frames late.
    fn score(&self, poses: &[Pose], delay: usize) -> BodyMetrics {
        let pred: Vec<Vec<JointTransform>> = poses
            .iter()
            .map(|p| forward_kinematics(&self.clip.skeleton, p))
            .collect();
        let rot: Vec<Vec<glam::Quat>> = poses.iter().map(|p| p.rot_local.clone()).collect();
        let fs = foot_skating(&pred, &self.truth, &self.feet);
        BodyMetrics {
            mpjpe_cm: mpjpe_cm(&pred, &self.truth, &self.joints),
            mpjre_deg: mpjre_deg(&rot, &self.truth_rot, &self.joints),
            jitter: jitter(&pred, &self.joints, self.fps),
            fs1: fs.fs1_cm,
            fs2: fs.fs2_cm,
            tracker_dist_cm: self.tracker_distance(&pred, delay),
        }
    }

    /// Mean distance from each live tracker (at the newest frame) to its joint in the shown pose.
    fn tracker_distance(&self, pred: &[Vec<JointTransform>], delay: usize) -> f64 {
        let mut sum = 0.0;
        let mut count = 0usize;
        for (k, joints) in pred.iter().enumerate() {
            let Some(live) = self.trackers.get(self.first + k + delay - 1) else {
                continue;
            };
            for (role, &j) in TrackerRole::ALL.iter().zip(&self.tracked) {
                if let (Some(t), Some(joint)) = (live.poses[role.index()], joints.get(j)) {
                    sum += f64::from((t.pos_world - joint.pos_world).length()) * 100.0;
                    count += 1;
                }
            }
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    fn targets(&self, f: usize) -> [TrackerPose; TrackerRole::COUNT] {
        std::array::from_fn(|k| self.trackers[f].poses[k].unwrap_or_default())
    }
}

/// Evaluates the methods on every `.bvh` of `files`, calling `on_file` after each.
pub fn evaluate_body(
    model: &mut BodyModel,
    files: &[PathBuf],
    options: &BodyEvalOptions,
    on_file: &mut dyn FnMut(),
) -> Result<BodyReport, EvalError> {
    if options.delays.is_empty()
        || options
            .delays
            .iter()
            .any(|d| !(1..=WINDOW_FRAMES).contains(d))
    {
        return Err(EvalError::Input(format!(
            "delays must be in 1..={WINDOW_FRAMES}"
        )));
    }
    let mut sums: BTreeMap<(usize, usize), Sums> = BTreeMap::new();
    let mut data = Sums::default();
    let (mut clips, mut skipped) = (0, Vec::new());
    for (index, path) in files.iter().enumerate() {
        match load_clip(path) {
            Ok(clip) => match evaluate_clip(
                model,
                &clip.resampled(options.fps),
                index,
                options,
                &mut sums,
                &mut data,
            )? {
                true => clips += 1,
                false => skipped.push((path.clone(), "too short for every delay".to_string())),
            },
            Err(e) => skipped.push((path.clone(), e.to_string())),
        }
        on_file();
    }
    let mut methods: BTreeMap<String, BTreeMap<usize, BodyMetrics>> = BTreeMap::new();
    for ((method, delay), s) in &sums {
        methods
            .entry(METHODS[*method].to_string())
            .or_default()
            .insert(*delay, s.mean());
    }
    let d = data.mean();
    let data = DataMetrics {
        jitter: d.jitter,
        fs1: d.fs1,
        fs2: d.fs2,
    };
    Ok(BodyReport {
        trackers: options.condition.name(),
        clips,
        frames: data_frames(&sums),
        fps: options.fps,
        methods,
        data,
        skipped,
    })
}

fn data_frames(sums: &BTreeMap<(usize, usize), Sums>) -> usize {
    sums.values().next().map_or(0, |s| s.frames as usize)
}

/// Adds one clip to the sums; false when it is too short to evaluate.
fn evaluate_clip(
    model: &mut BodyModel,
    clip: &Clip,
    index: usize,
    options: &BodyEvalOptions,
    sums: &mut BTreeMap<(usize, usize), Sums>,
    data: &mut Sums,
) -> Result<bool, EvalError> {
    let mut rng =
        StdRng::seed_from_u64(options.seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let vt = options.condition.options(&mut rng);
    let trackers = engine_tracker_frames(
        &tracker_frames(clip, options.fps, &vt, &mut rng)?,
        options.filter.as_ref(),
        options.fps,
    );
    let max_delay = options.delays.iter().copied().max().unwrap_or(1);
    let first = WINDOW_FRAMES;
    let last = trackers.len().min(clip.len()).saturating_sub(max_delay - 1);
    if last < first + 4 {
        return Ok(false);
    }
    let scored = prepare(clip, trackers, first, last, options.fps)?;
    let n = last - first;
    data.add(&data_metrics(&scored), n);
    let measurements = BodyMeasurements::of_skeleton(&clip.skeleton)?;
    model.set_body_measurements(measurements.values());
    let windows = model_windows(model, &scored.trackers, options.fps)?;
    let body = PoseEncoding::body(&clip.skeleton)?;
    let limbs = Limbs::of(&clip.skeleton).map_err(|e| EvalError::Input(e.to_string()))?;
    let ik_only = match &options.neutral {
        Some(neutral) => {
            let ik = IkOnly::new(clip.skeleton.clone(), neutral.clone())
                .map_err(|e| EvalError::Input(e.to_string()))?;
            let poses: Vec<Pose> = (first..last)
                .map(|f| ik.solve(&limb_targets(&scored.targets(f))))
                .collect();
            Some(poses)
        }
        None => None,
    };
    for &delay in &options.delays {
        let model_poses = model_poses(&scored, &windows, &body, delay, first, last)?;
        let mut ik_config = options.ik.clone();
        ik_config.foot_ik = true;
        let mut lock = ik_config.foot_lock.then(FootLock::default);
        let model_ik: Vec<Pose> = model_poses
            .iter()
            .zip(first..last)
            .map(|(p, f)| {
                let mut pose = p.clone();
                let targets = scored.targets(f);
                let targets = lock
                    .as_mut()
                    .map_or(targets, |l| l.apply(&targets, 1.0 / options.fps));
                limbs.apply(&clip.skeleton, &mut pose, &targets, &ik_config);
                pose
            })
            .collect();
        sums.entry((1, delay))
            .or_default()
            .add(&scored.score(&model_poses, delay), n);
        sums.entry((2, delay))
            .or_default()
            .add(&scored.score(&model_ik, delay), n);
        if let Some(poses) = &ik_only {
            // IK alone poses the live frame: it has no delay, whatever the others show.
            sums.entry((0, delay))
                .or_default()
                .add(&scored.score(poses, 1), n);
        }
    }
    Ok(true)
}

fn prepare(
    clip: &Clip,
    trackers: Vec<TrackerFrame>,
    first: usize,
    last: usize,
    fps: f32,
) -> Result<Scored<'_>, EvalError> {
    let joints = character::indices_of(&clip.skeleton, &character::BODY_JOINTS)?;
    let feet = character::indices_of(&clip.skeleton, &["left_toes", "right_toes"])?;
    let tracked = tracked_joint_indices(&clip.skeleton)?;
    let truth_poses = &clip.poses[first..last];
    Ok(Scored {
        clip,
        trackers,
        truth: truth_poses
            .iter()
            .map(|p| forward_kinematics(&clip.skeleton, p))
            .collect(),
        truth_rot: truth_poses.iter().map(|p| p.rot_local.clone()).collect(),
        first,
        joints,
        feet,
        tracked,
        fps: f64::from(fps),
    })
}

fn data_metrics(s: &Scored<'_>) -> BodyMetrics {
    let fs = foot_skating(&s.truth, &s.truth, &s.feet);
    BodyMetrics {
        jitter: jitter(&s.truth, &s.joints, s.fps),
        fs1: fs.fs1_cm,
        fs2: fs.fs2_cm,
        ..BodyMetrics::default()
    }
}

/// The body model's poses of frames `first..last` at `delay`.
fn model_poses(
    s: &Scored<'_>,
    windows: &ModelWindows,
    body: &PoseEncoding,
    delay: usize,
    first: usize,
    last: usize,
) -> Result<Vec<Pose>, EvalError> {
    (first..last)
        .map(|f| {
            let out = windows
                .body_6d(f, delay)
                .ok_or_else(|| EvalError::Input(format!("no window for frame {f}")))?;
            let pelvis = s.trackers[f].poses[TrackerRole::Pelvis.index()].unwrap_or_default();
            Ok(pose_from_window(
                &s.clip.skeleton,
                body,
                out,
                windows.root(f, delay),
                &pelvis,
            ))
        })
        .collect()
}
