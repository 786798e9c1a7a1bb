//! [`Engine`]: tracker samples in, a posed character out, one frame per model frame.

use tracksuit_features::{frame_features, FeatureWindow, PoseEncoding, WINDOW_FEATURES, WINDOW_FRAMES};
use tracksuit_infer::{BodyModel, HandModel, BODY_OUTPUT_SIZE, BODY_POSE_6D, HAND_OUTPUT_SIZE};
use tracksuit_math::character::tracked_rest_positions;
use tracksuit_math::{forward_kinematics, Pose, Skeleton};
use tracksuit_trackers::{Resampler, ResamplerConfig, TrackerFilter, TrackerFrame, TrackerPose, TrackerRole, TrackerSample};

use std::time::Instant;

use tracksuit_ik::{IkOnly, JointTarget, LimbTargets};

use crate::guard::TrackerGuard;
use crate::history::PoseHistory;
use crate::limbs::Limbs;
use crate::{Calibration, EngineConfig, EngineError, EngineFrame, EngineStats, SmoothDelay, StageTimes};

/// The networks the engine runs.
pub struct Models {
    /// The body autoencoder.
    pub body: BodyModel,
    /// The hand model, if fingers are wanted.
    pub hand: Option<HandModel>,
}

/// How the body is posed.
enum Solver {
    /// The paper's networks (body autoencoder, hand model), then IK.
    Network(Models),
    /// The IK-only baseline of the paper's Table 1.
    IkOnly(Box<IkOnly>),
}

/// The per-frame pipeline of the paper.
pub struct Engine {
    solver: Solver,
    calibration: Calibration,
    limbs: Limbs,
    skeleton: Skeleton,
    config: EngineConfig,
    body: PoseEncoding,
    fingers: PoseEncoding,
    resampler: Resampler,
    guard: TrackerGuard,
    filter: TrackerFilter,
    delay: SmoothDelay,
    window: FeatureWindow,
    history: PoseHistory,
    previous: Option<[TrackerPose; TrackerRole::COUNT]>,
    stats: EngineStats,
    window_input: Box<[f32; WINDOW_FEATURES]>,
    body_output: Vec<f32>,
    hand_input: Vec<f32>,
    hand_output: Vec<f32>,
}

/// Longest gap the resampler bridges by interpolation: longer dropouts are the guard's to
/// hold and flag, so a frame's status says whether its readings are fresh.
const RESAMPLER_MAX_GAP_SECS: f64 = 0.1;

fn rest_trackers_in_pelvis(skeleton: &Skeleton) -> Result<[TrackerPose; TrackerRole::COUNT], EngineError> {
    let rest = tracked_rest_positions(skeleton).map_err(EngineError::Skeleton)?;
    let pelvis = rest[TrackerRole::Pelvis.index()];
    Ok(rest.map(|p| TrackerPose::new(p - pelvis, glam::Quat::IDENTITY)))
}

impl Engine {
    /// An engine posing `skeleton` with trackers at the joints (no calibration).
    pub fn new(models: Models, skeleton: Skeleton, config: EngineConfig) -> Result<Self, EngineError> {
        Self::with_calibration(models, &skeleton, Calibration::default(), config)
    }

    /// An engine posing `base` scaled by the calibration, mapping each tracker to its joint.
    pub fn with_calibration(models: Models, base: &Skeleton, calibration: Calibration, config: EngineConfig) -> Result<Self, EngineError> {
        Self::build(Solver::Network(models), base, calibration, config)
    }

    /// The IK-only baseline behind the same API: every frame posed from `neutral` (e.g. the
    /// training set's mean pose) by IK alone, at delay 1 (it has no window to look into).
    pub fn ik_only(neutral: Pose, base: &Skeleton, calibration: Calibration, config: EngineConfig) -> Result<Self, EngineError> {
        let skeleton = calibration.skeleton(base);
        let ik = IkOnly::new(skeleton, neutral).map_err(|e| EngineError::Skeleton(e.to_string()))?;
        Self::build(Solver::IkOnly(Box::new(ik)), base, calibration, config)
    }

    fn build(solver: Solver, base: &Skeleton, calibration: Calibration, config: EngineConfig) -> Result<Self, EngineError> {
        config.validate()?;
        let skeleton = calibration.skeleton(base);
        let limbs = Limbs::of(&skeleton)?;
        let body = PoseEncoding::body(&skeleton).map_err(EngineError::Skeleton)?;
        let fingers = PoseEncoding::fingers(&skeleton).map_err(EngineError::Skeleton)?;
        let resampler_config = ResamplerConfig::new(config.model_rate_hz).with_max_gap_secs(RESAMPLER_MAX_GAP_SECS);
        let resampler = Resampler::with_config(resampler_config).map_err(|e| EngineError::Config(e.to_string()))?;
        let guard = TrackerGuard::new(rest_trackers_in_pelvis(&skeleton)?, config.max_jump_m, config.hold_secs);
        Ok(Self {
            solver,
            calibration,
            limbs,
            skeleton,
            delay: SmoothDelay::new(config.delay),
            config,
            body,
            fingers,
            resampler,
            guard,
            filter: TrackerFilter::default(),
            window: FeatureWindow::new(),
            history: PoseHistory::default(),
            previous: None,
            stats: EngineStats::default(),
            window_input: Box::new([0.0; WINDOW_FEATURES]),
            body_output: vec![0.0; BODY_OUTPUT_SIZE],
            hand_input: vec![0.0; 3 * BODY_POSE_6D],
            hand_output: vec![0.0; HAND_OUTPUT_SIZE],
        })
    }

    /// The skeleton being posed.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Asks for a new delay (1..=10); it takes effect smoothly over the next frames.
    pub fn set_delay(&mut self, delay: usize) {
        self.delay.set(delay);
    }

    /// The delay asked for.
    pub fn delay(&self) -> usize {
        self.delay.target()
    }

    /// Turns the hand model on or off (it only runs when loaded).
    pub fn set_hands(&mut self, on: bool) {
        self.config.hands = on;
    }

    /// Repair counts so far.
    pub fn stats(&self) -> EngineStats {
        EngineStats {
            out_of_order_samples: self.resampler.dropped_out_of_order(),
            invalid_samples: self.resampler.dropped_invalid(),
            ..self.stats
        }
    }

    /// Feeds one tracker reading (any rate, any order of roles). Bad readings are counted
    /// and dropped; nothing here can fail.
    pub fn push(&mut self, sample: &TrackerSample) {
        self.resampler.push(sample);
    }

    /// Flushes the resampler at the end of a stream, so [`Engine::poll`] returns the tail.
    pub fn finish(&mut self) {
        self.resampler.finish();
    }

    /// The next output frame, once the trackers for it have arrived.
    pub fn poll(&mut self) -> Result<Option<EngineFrame>, EngineError> {
        match self.resampler.pop_frame() {
            Some(frame) => self.process(&frame).map(Some),
            None => Ok(None),
        }
    }

    /// Runs the whole pipeline for one resampled tracker frame.
    pub fn process(&mut self, frame: &TrackerFrame) -> Result<EngineFrame, EngineError> {
        let started = Instant::now();
        let dt = (1.0 / self.config.model_rate_hz) as f32;
        let joints = self.calibration.joints_from_trackers(frame);
        let (poses, status) = self.guard.apply(&joints, dt, &mut self.stats);
        let poses = if self.config.filter { self.smooth(frame.time_secs, poses, dt) } else { poses };
        let previous = self.previous.unwrap_or(poses);
        self.window.push(&frame_features(&previous, &poses, dt));
        self.previous = Some(poses);
        self.history.push(frame.time_secs, poses);
        let mut times = StageTimes { features_us: micros(started), ..StageTimes::default() };
        let delay = match self.solver {
            Solver::Network(_) => self.delay.step(),
            Solver::IkOnly(_) => 1.0,
        };
        let (shown_time_secs, targets) = self.history.at(delay - 1.0).unwrap_or((frame.time_secs, poses));
        let pose = self.solve(delay, &targets, &mut times)?;
        let fk_started = Instant::now();
        let joints_world = forward_kinematics(&self.skeleton, &pose);
        times.fk_us = micros(fk_started);
        times.frame_us = micros(started);
        self.stats.frames += 1;
        Ok(EngineFrame { time_secs: frame.time_secs, shown_time_secs, delay, pose, joints_world, trackers: status, stats: self.stats(), times })
    }

    /// The guarded poses through the One Euro filter.
    fn smooth(&mut self, time_secs: f64, poses: [TrackerPose; TrackerRole::COUNT], dt: f32) -> [TrackerPose; TrackerRole::COUNT] {
        let mut frame = TrackerFrame::empty(time_secs);
        frame.poses = poses.map(Some);
        let out = self.filter.apply(&frame, dt);
        std::array::from_fn(|k| out.poses[k].unwrap_or(poses[k]))
    }

    /// The pose of the shown frame: networks then IK, or IK alone.
    fn solve(&mut self, delay: f32, targets: &[TrackerPose; TrackerRole::COUNT], times: &mut StageTimes) -> Result<Pose, EngineError> {
        if let Solver::IkOnly(ik) = &self.solver {
            let ik_started = Instant::now();
            let pose = ik.solve(&limb_targets(targets));
            times.ik_us = micros(ik_started);
            return Ok(pose);
        }
        let body_started = Instant::now();
        self.window.write_to(&mut self.window_input);
        if let Solver::Network(models) = &mut self.solver {
            models.body.run_into(&self.window_input[..], 1, &mut self.body_output)?;
        }
        times.body_us = micros(body_started);
        let mut pose = self.pose_at_delay(delay, targets)?;
        let hands_started = Instant::now();
        if self.config.hands {
            let slot = (WINDOW_FRAMES as f32 - delay).round().clamp(0.0, (WINDOW_FRAMES - 1) as f32) as usize;
            self.add_fingers(slot, &mut pose)?;
        }
        times.hands_us = micros(hands_started);
        let ik_started = Instant::now();
        self.limbs.apply(&self.skeleton, &mut pose, targets, &self.config);
        times.ik_us = micros(ik_started);
        Ok(pose)
    }

    /// The body pose of the window slot `delay` frames from its end (fractional: slerped),
    /// with the root from the pelvis tracker of that frame.
    fn pose_at_delay(&self, delay: f32, targets: &[TrackerPose; TrackerRole::COUNT]) -> Result<Pose, EngineError> {
        let slot = (WINDOW_FRAMES as f32 - delay).clamp(0.0, (WINDOW_FRAMES - 1) as f32);
        let lower = slot.floor() as usize;
        let t = slot - lower as f32;
        let upper = (lower + 1).min(WINDOW_FRAMES - 1);
        let mut pose = Pose::rest(self.skeleton.len(), glam::Vec3::ZERO);
        self.body.decode(self.slot_6d(lower), &mut pose);
        if t > 0.0 {
            let mut next = pose.clone();
            self.body.decode(self.slot_6d(upper), &mut next);
            for &j in self.body.joints() {
                pose.rot_local[j] = pose.rot_local[j].slerp(next.rot_local[j], t).normalize();
            }
        }
        let pelvis = targets[TrackerRole::Pelvis.index()];
        pose.root_pos_world = pelvis.pos_world;
        pose.rot_local[0] = pelvis.rot_world;
        Ok(pose)
    }

    fn slot_6d(&self, slot: usize) -> &[f32] {
        &self.body_output[slot * BODY_POSE_6D..(slot + 1) * BODY_POSE_6D]
    }

    /// Runs the hand model on the decoded window around `slot` (edge frames reused).
    fn add_fingers(&mut self, slot: usize, pose: &mut Pose) -> Result<(), EngineError> {
        let Solver::Network(Models { hand: Some(hand), .. }) = &mut self.solver else { return Ok(()) };
        let frames = [slot.saturating_sub(1), slot, (slot + 1).min(WINDOW_FRAMES - 1)];
        for (k, s) in frames.iter().enumerate() {
            let src = &self.body_output[s * BODY_POSE_6D..(s + 1) * BODY_POSE_6D];
            self.hand_input[k * BODY_POSE_6D..(k + 1) * BODY_POSE_6D].copy_from_slice(src);
        }
        hand.run_into(&self.hand_input, 1, &mut self.hand_output)?;
        self.fingers.decode(&self.hand_output, pose);
        Ok(())
    }
}

fn micros(since: Instant) -> f32 {
    since.elapsed().as_secs_f32() * 1e6
}

/// The six joint poses as IK targets.
pub fn limb_targets(poses: &[TrackerPose; TrackerRole::COUNT]) -> LimbTargets {
    let t = |role: TrackerRole| {
        let p = poses[role.index()];
        JointTarget::new(p.pos_world, p.rot_world)
    };
    LimbTargets {
        head: t(TrackerRole::Head),
        pelvis: t(TrackerRole::Pelvis),
        left_wrist: t(TrackerRole::LeftWrist),
        right_wrist: t(TrackerRole::RightWrist),
        left_ankle: t(TrackerRole::LeftAnkle),
        right_ankle: t(TrackerRole::RightAnkle),
    }
}
