//! [`evaluate_body`]: the shipped engine on virtual tracker streams of motion capture, per
//! body condition, method and delay.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use tracksuit_engine::{
    Calibration, CalibrationOptions, Engine, EngineConfig, FitOptions, Models, fit_calibration,
};
use tracksuit_features::WINDOW_FRAMES;
use tracksuit_infer::BodyModel;
use tracksuit_math::{Pose, Skeleton, TrunkShape, character};
use tracksuit_mocap::{Clip, load_clip};
use tracksuit_trackers::TrackerRole;

use crate::clip_stream::clip_seed;
use crate::engine_run::{ShownMotion, run_engine};
use crate::{
    BodyCondition, BodyMotion, CalibrationSource, ClipStream, EvalError, MotionScore,
    TrackerCondition,
};

/// The methods compared, as named in `metrics.json`.
pub const METHODS: [&str; 3] = ["ik_only", "model", "model_ik"];

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct BodyEvalOptions {
    /// Delays to report (1..=10).
    pub delays: Vec<usize>,
    /// Tracker condition.
    pub condition: TrackerCondition,
    /// Body conditions, each evaluated on every clip.
    pub bodies: Vec<BodyCondition>,
    /// Seed of the noisy condition (clip `i` is drawn from [`clip_seed`]`(seed, i)`).
    pub seed: u64,
    /// Model frame rate (the engine's and the ground truth's).
    pub fps: f32,
    /// Rate of the virtual tracker stream (`tracksuit trackers` writes 90 Hz).
    pub tracker_rate_hz: f32,
    /// The engine settings of `model_ik` (filter, foot lock, wrist IK, knee damping); `model`
    /// is the same with foot and wrist IK off, `ik_only` the IK-only engine with them. The
    /// delay and the hand model are set per run.
    pub config: EngineConfig,
    /// The neutral pose of the IK-only baseline (local rotations; the training set's mean);
    /// without it `ik_only` is left out.
    pub neutral: Option<Pose>,
    /// Where to write each clip's `calibrated` calibration (a file `convert --calibration`
    /// reads), if anywhere.
    pub calibrations_dir: Option<PathBuf>,
    /// The trunk shape the `calibrated` body gets (`models/trunk_shape.json`, as `convert`
    /// calibrates), if any.
    pub trunk: Option<TrunkShape>,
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
    /// Mean distance between the true tracked joints at the newest frame and the same joints
    /// of the pose shown then, cm (how far the shown pose trails the trackers).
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

/// One clip's errors for one method at one delay.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct ClipScore {
    /// MPJPE of the body joints, cm.
    pub mpjpe_cm: f64,
    /// Geodesic local rotation error of the body joints, degrees.
    pub mpjre_deg: f64,
}

/// Per body condition, per method, per delay.
pub type ByBody<T> = BTreeMap<String, BTreeMap<String, BTreeMap<usize, T>>>;

/// One clip of an evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct ClipResult {
    /// The motion file.
    pub file: PathBuf,
    /// The seed its trackers were drawn with (`tracksuit trackers --seed`).
    pub seed: u64,
    /// Frames scored (from time 0 at the model rate).
    pub frames: usize,
    /// Its errors, per body condition, method and delay.
    pub scores: ByBody<ClipScore>,
    /// The `calibrated` calibration written for it, if any.
    pub calibration_file: Option<PathBuf>,
    /// The motion fit's residual (RMS tracker distance), cm, and its warnings, when the
    /// `calibrated` body came from the motion.
    pub calibration_fit: Option<FitSummary>,
}

/// What a motion calibration of a clip reported.
#[derive(Debug, Clone, Serialize)]
pub struct FitSummary {
    /// RMS distance between the trackers and the fitted body, cm (NaN, written `null`, when
    /// the fit failed and the character's body was used, as `convert` does).
    pub residual_rms_cm: f32,
    /// The fit's warnings, as sentences.
    pub warnings: Vec<String>,
}

/// The evaluation of every method on one folder.
#[derive(Debug, Clone, Serialize)]
pub struct BodyReport {
    /// Tracker condition name.
    pub trackers: &'static str,
    /// Clips evaluated.
    pub clips: usize,
    /// Frames evaluated per body condition, method and delay (the same frames for each).
    pub frames: usize,
    /// Frame rate of the engine and the ground truth.
    pub fps: f32,
    /// Rate of the tracker stream fed to the engine.
    pub tracker_rate_hz: f32,
    /// Per body condition (`given`, `calibrated`), per method (`ik_only`, `model`, `model_ik`),
    /// per delay: the metrics. `ik_only` has no window: its numbers are the same at every delay.
    pub bodies: ByBody<BodyMetrics>,
    /// The data's own jitter and foot skating.
    pub data: DataMetrics,
    /// Every evaluated clip.
    pub per_clip: Vec<ClipResult>,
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
    fn add(&mut self, s: &MotionScore, tracker_dist_cm: f64, frames: usize) {
        let (n, nj) = (frames as f64, frames.saturating_sub(3) as f64);
        self.m.mpjpe_cm += s.mpjpe_cm * n;
        self.m.mpjre_deg += s.mpjre_deg * n;
        self.m.fs1 += s.fs1 * n;
        self.m.fs2 += s.fs2 * n;
        self.m.tracker_dist_cm += tracker_dist_cm * n;
        self.m.jitter += s.jitter * nj;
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

/// One engine run of a clip.
struct Run {
    body: &'static str,
    method: &'static str,
    delay: usize,
    shown: ShownMotion,
}

/// The running state of an evaluation: the networks (moved into each engine and taken back),
/// the sums and the per-clip results.
struct Evaluation<'o> {
    options: &'o BodyEvalOptions,
    models: Option<Models>,
    sums: BTreeMap<(&'static str, &'static str, usize), Sums>,
    data: Sums,
    per_clip: Vec<ClipResult>,
    skipped: Vec<(PathBuf, String)>,
}

/// Evaluates the methods on every `.bvh` of `files` through the engine, calling `on_file`
/// after each.
pub fn evaluate_body(
    body: BodyModel,
    files: &[PathBuf],
    options: &BodyEvalOptions,
    on_file: &mut dyn FnMut(),
) -> Result<BodyReport, EvalError> {
    check(options)?;
    let mut eval = Evaluation {
        options,
        models: Some(Models { body, hand: None }),
        sums: BTreeMap::new(),
        data: Sums::default(),
        per_clip: Vec::new(),
        skipped: Vec::new(),
    };
    for (index, path) in files.iter().enumerate() {
        match load_clip(path) {
            Ok(clip) => {
                if let Err(reason) = eval.clip(path, &clip, index)? {
                    eval.skipped.push((path.clone(), reason));
                }
            }
            Err(e) => eval.skipped.push((path.clone(), e.to_string())),
        }
        on_file();
    }
    Ok(eval.report())
}

fn check(options: &BodyEvalOptions) -> Result<(), EvalError> {
    let delays_ok = !options.delays.is_empty()
        && options
            .delays
            .iter()
            .all(|d| (1..=WINDOW_FRAMES).contains(d));
    if !delays_ok {
        return Err(EvalError::Input(format!(
            "delays must be in 1..={WINDOW_FRAMES}"
        )));
    }
    if options.bodies.is_empty() {
        return Err(EvalError::Input("no body condition to evaluate".into()));
    }
    let rates_ok = [options.fps, options.tracker_rate_hz]
        .iter()
        .all(|r| r.is_finite() && *r > 0.0 && *r <= 2000.0);
    if !rates_ok {
        return Err(EvalError::Input(
            "frame and tracker rates must be in (0, 2000] Hz".into(),
        ));
    }
    Ok(())
}

/// A copy of `calibration` for another engine (`Calibration` is `Copy` today; one with
/// per-segment lengths may not be).
#[allow(clippy::clone_on_copy)]
fn fresh(calibration: &Calibration) -> Calibration {
    calibration.clone()
}

impl Evaluation<'_> {
    /// Adds one clip; `Ok(Err(reason))` when it cannot be evaluated.
    fn clip(
        &mut self,
        path: &Path,
        clip: &Clip,
        index: usize,
    ) -> Result<Result<(), String>, EvalError> {
        let o = self.options;
        let seed = clip_seed(o.seed, index);
        let stream = match ClipStream::new(clip, o.condition, seed, o.tracker_rate_hz, o.fps) {
            Ok(stream) => stream,
            Err(e) => return Ok(Err(e.to_string())),
        };
        let mut runs = Vec::new();
        let (mut calibration_file, mut calibration_fit) = (None, None);
        for &body in &o.bodies {
            let (base, calibration, fit) = match self.body_setup(body, clip, &stream) {
                Ok(setup) => setup,
                Err(EvalError::Calibration(e)) => {
                    return Ok(Err(format!("{} calibration: {e}", body.name())));
                }
                Err(e) => return Err(e),
            };
            calibration_fit = calibration_fit.or(fit);
            if let (BodyCondition::Calibrated(_), Some(dir)) = (body, &o.calibrations_dir) {
                calibration_file = Some(save_calibration(dir, path, index, &calibration)?);
            }
            self.run_body(body.name(), &base, &calibration, &stream, &mut runs)?;
        }
        let frames = runs
            .iter()
            .map(|r| r.shown.motion.len())
            .fold(stream.truth.len(), usize::min);
        if frames < 4 {
            return Ok(Err("too short to evaluate".to_string()));
        }
        self.score(path, &stream, &runs, frames, calibration_file);
        if let Some(last) = self.per_clip.last_mut() {
            last.calibration_fit = calibration_fit;
        }
        Ok(Ok(()))
    }

    /// The engine's base skeleton and calibration for `body` (and the fit's report when it
    /// came from the motion).
    fn body_setup(
        &mut self,
        body: BodyCondition,
        clip: &Clip,
        stream: &ClipStream,
    ) -> Result<(Skeleton, Calibration, Option<FitSummary>), EvalError> {
        let source = match body {
            BodyCondition::Given => {
                return Ok((clip.skeleton.clone(), Calibration::default(), None));
            }
            BodyCondition::Calibrated(source) => source,
        };
        let base = character::skeleton();
        match source {
            CalibrationSource::TPose => {
                let options = CalibrationOptions {
                    trunk: self.options.trunk,
                    ..CalibrationOptions::default()
                };
                let calibration = Calibration::from_tpose(&stream.tpose, &base, &options)?;
                Ok((base, calibration, None))
            }
            CalibrationSource::Motion => {
                let (calibration, fit) = self.fit_motion(&base, stream)?;
                Ok((base, calibration, Some(fit)))
            }
        }
    }

    /// The calibration `fit_calibration` finds in the clip's stream, on the character.
    fn fit_motion(
        &mut self,
        base: &Skeleton,
        stream: &ClipStream,
    ) -> Result<(Calibration, FitSummary), EvalError> {
        let fps = f64::from(self.options.fps);
        let frames = stream.frames_at(fps)?;
        let config = EngineConfig {
            model_rate_hz: fps,
            hands: false,
            ..self.options.config.clone()
        };
        let models = self.take_models()?;
        let mut engine = Engine::with_calibration(models, base, Calibration::default(), config)?;
        let options = FitOptions {
            trunk: self.options.trunk,
            ..FitOptions::default()
        };
        let fit = fit_calibration(&mut engine, &frames, &options);
        self.models = engine.into_models();
        Ok(match fit {
            Ok(fit) => {
                let summary = FitSummary {
                    residual_rms_cm: fit.residual_rms_cm,
                    warnings: fit.warnings.iter().map(ToString::to_string).collect(),
                };
                (fit.calibration, summary)
            }
            // As `convert` does: a log that cannot be fitted gets the character's own body.
            Err(e) => {
                let summary = FitSummary {
                    residual_rms_cm: f32::NAN,
                    warnings: vec![format!(
                        "no calibration from the motion ({e}): the character's body"
                    )],
                };
                (Calibration::default(), summary)
            }
        })
    }

    fn take_models(&mut self) -> Result<Models, EvalError> {
        self.models
            .take()
            .ok_or_else(|| EvalError::Input("the networks were lost in an earlier failure".into()))
    }

    /// Every method and delay of one body condition through the engine.
    fn run_body(
        &mut self,
        body: &'static str,
        base: &Skeleton,
        calibration: &Calibration,
        stream: &ClipStream,
        runs: &mut Vec<Run>,
    ) -> Result<(), EvalError> {
        let o = self.options;
        let fps = f64::from(o.fps);
        let base_config = EngineConfig {
            model_rate_hz: fps,
            hands: false,
            ..o.config.clone()
        };
        if let Some(neutral) = &o.neutral {
            let config = EngineConfig {
                delay: 1,
                ..base_config.clone()
            };
            let mut engine = Engine::ik_only(neutral.clone(), base, fresh(calibration), config)?;
            let shown = run_engine(&mut engine, &stream.samples, fps)?;
            runs.push(Run {
                body,
                method: "ik_only",
                delay: 0,
                shown,
            });
        }
        for &delay in &o.delays {
            for method in ["model", "model_ik"] {
                let ik = method == "model_ik";
                let config = EngineConfig {
                    delay,
                    foot_ik: ik,
                    wrist_ik: ik && base_config.wrist_ik,
                    ..base_config.clone()
                };
                let models = self.take_models()?;
                let mut engine =
                    Engine::with_calibration(models, base, fresh(calibration), config)?;
                let shown = run_engine(&mut engine, &stream.samples, fps)?;
                self.models = engine.into_models();
                runs.push(Run {
                    body,
                    method,
                    delay,
                    shown,
                });
            }
        }
        Ok(())
    }

    /// Scores frames `0..frames` of every run against the truth.
    fn score(
        &mut self,
        path: &Path,
        stream: &ClipStream,
        runs: &[Run],
        frames: usize,
        calibration_file: Option<PathBuf>,
    ) {
        let fps = f64::from(self.options.fps);
        let truth = stream.truth.slice(0..frames);
        self.data.add(&truth.score(&truth, fps), 0.0, frames);
        let mut scores: ByBody<ClipScore> = BTreeMap::new();
        for run in runs {
            let shown = run.shown.motion.slice(0..frames);
            let score = shown.score(&truth, fps);
            let trailing = trailing_cm(&run.shown, &stream.truth, frames);
            // IK alone poses the live frame: it has no delay, whatever the others show.
            let delays: Vec<usize> = match run.delay {
                0 => self.options.delays.clone(),
                d => vec![d],
            };
            for delay in delays {
                self.sums
                    .entry((run.body, run.method, delay))
                    .or_default()
                    .add(&score, trailing, frames);
                scores
                    .entry(run.body.to_string())
                    .or_default()
                    .entry(run.method.to_string())
                    .or_default()
                    .insert(
                        delay,
                        ClipScore {
                            mpjpe_cm: score.mpjpe_cm,
                            mpjre_deg: score.mpjre_deg,
                        },
                    );
            }
        }
        self.per_clip.push(ClipResult {
            file: path.to_path_buf(),
            seed: stream.seed,
            frames,
            scores,
            calibration_file,
            calibration_fit: None,
        });
    }

    fn report(self) -> BodyReport {
        let mut bodies: ByBody<BodyMetrics> = BTreeMap::new();
        for ((body, method, delay), s) in &self.sums {
            bodies
                .entry(body.to_string())
                .or_default()
                .entry(method.to_string())
                .or_default()
                .insert(*delay, s.mean());
        }
        let d = self.data.mean();
        BodyReport {
            trackers: self.options.condition.name(),
            clips: self.per_clip.len(),
            frames: self.data.frames as usize,
            fps: self.options.fps,
            tracker_rate_hz: self.options.tracker_rate_hz,
            bodies,
            data: DataMetrics {
                jitter: d.jitter,
                fs1: d.fs1,
                fs2: d.fs2,
            },
            per_clip: self.per_clip,
            skipped: self.skipped,
        }
    }
}

/// Writes clip `index`'s calibration into `dir` as `NNNN-STEM.json`.
fn save_calibration(
    dir: &Path,
    clip: &Path,
    index: usize,
    calibration: &Calibration,
) -> Result<PathBuf, EvalError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| EvalError::Input(format!("cannot create {}: {e}", dir.display())))?;
    let stem = clip
        .file_stem()
        .map_or("clip".into(), |s| s.to_string_lossy());
    let file = dir.join(format!("{index:04}-{stem}.json"));
    calibration.save(&file)?;
    Ok(file)
}

/// Mean distance between the true tracked joints at each shown frame's newest frame and the
/// same joints of the shown pose, over shown frames `0..frames`, cm.
fn trailing_cm(shown: &ShownMotion, truth: &BodyMotion, frames: usize) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for (k, &newest) in shown.newest.iter().enumerate().take(frames) {
        for role in TrackerRole::ALL {
            let (Some(a), Some(b)) = (
                shown.motion.tracked_position(k, role),
                truth.tracked_position(newest, role),
            ) else {
                continue;
            };
            sum += f64::from((a - b).length()) * 100.0;
            count += 1;
        }
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}
