//! [`Engine`]: tracker samples in, a posed character out, one frame per model frame.

use tracksuit_features::{
    BodyMeasurements, FeatureWindow, PoseEncoding, RootPose, WINDOW_FEATURES, WINDOW_FRAMES,
    frame_features,
};
use tracksuit_infer::{
    BODY_OUTPUT_SIZE, BODY_POSE_6D, BODY_ROOT_OUTPUT_SIZE, BODY_ROOT_POSE, BodyModel,
    HAND_OUTPUT_SIZE, HandModel,
};
use tracksuit_math::character::tracked_rest_positions;
use tracksuit_math::{Pose, Skeleton, forward_kinematics};
use tracksuit_trackers::{
    Resampler, ResamplerConfig, TrackerFilter, TrackerFrame, TrackerPose, TrackerRole,
    TrackerSample,
};

use std::any::Any;
use std::time::Instant;

use tracksuit_ik::{IkOnly, JointTarget, LimbTargets};

use crate::guard::TrackerGuard;
use crate::history::PoseHistory;
use crate::limbs::Limbs;
use crate::pose_model::PoseModel;
use crate::recovery::Recovery;
use crate::{
    Calibration, EngineConfig, EngineError, EngineFrame, EngineStats, FootLock, SmoothDelay,
    StageTimes, TrackerStatus, TrackerTarget,
};

/// The networks the engine runs.
pub struct Models {
    /// The body autoencoder.
    pub body: BodyModel,
    /// The hand model, if fingers are wanted.
    pub hand: Option<HandModel>,
}

/// The networks an engine runs: any body pose model, and the hand model if fingers are wanted.
struct Networks {
    body: Box<dyn PoseModel>,
    hand: Option<HandModel>,
}

/// How the body is posed.
enum Solver {
    /// The paper's networks (body autoencoder, hand model), then IK.
    Network(Networks),
    /// The IK-only baseline of the paper's Table 1.
    IkOnly(Box<IkOnly>),
}

/// The per-frame pipeline of the paper.
pub struct Engine {
    solver: Solver,
    /// The skeleton the calibration is applied to.
    base: Skeleton,
    calibration: Calibration,
    limbs: Limbs,
    foot_lock: FootLock,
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
    /// The last tracker frame taken from the stream (the tail after `finish` repeats it).
    last_frame: Option<TrackerFrame>,
    /// After `finish`: frames held past the last frame of readings (`delay - 1`), so the
    /// delayed output reaches the stream's end.
    tail_frames: usize,
    /// Time of the last frame made from readings (the tail counts from it).
    last_reading_frame_secs: Option<f64>,
    /// Samples dropped by resamplers replaced when the clock skipped ahead (out of order,
    /// invalid).
    dropped_before_skip: (u64, u64),
    recovery: Recovery,
    stats: EngineStats,
    /// Batch rows of window features, body outputs and hand inputs/outputs (grown to the
    /// largest batch seen, reused every frame).
    window_input: Vec<f32>,
    body_output: Vec<f32>,
    /// Frames in the last batch the body model ran on.
    last_batch: usize,
    /// The body model's root output per batch row; `None` for models without one.
    root_output: Option<Vec<f32>>,
    hand_input: Vec<f32>,
    hand_output: Vec<f32>,
}

/// Longest gap the resampler bridges by interpolation: longer dropouts are the guard's to
/// hold and flag, so a frame's status says whether its readings are fresh.
const RESAMPLER_MAX_GAP_SECS: f64 = 0.1;

/// The clock may run at most this far ahead of the last frame taken; beyond it the backlog
/// is dropped and frames start again at the clock (a viewer that fell behind, a clock on
/// another time base), so no call yields frames without end.
const MAX_CLOCK_BACKLOG_SECS: f64 = 1.0;

/// Frame times this close are the same frame (far below any model period).
const TIME_EPSILON_SECS: f64 = 1e-9;

fn rest_trackers_in_pelvis(
    skeleton: &Skeleton,
) -> Result<[TrackerPose; TrackerRole::COUNT], EngineError> {
    let rest = tracked_rest_positions(skeleton)?;
    let pelvis = rest[TrackerRole::Pelvis.index()];
    Ok(rest.map(|p| TrackerPose::new(p - pelvis, glam::Quat::IDENTITY)))
}

impl Engine {
    /// An engine posing `skeleton` with trackers at the joints (no calibration).
    pub fn new(
        models: Models,
        skeleton: Skeleton,
        config: EngineConfig,
    ) -> Result<Self, EngineError> {
        Self::with_calibration(models, &skeleton, Calibration::default(), config)
    }

    /// An engine posing `base` scaled by the calibration, mapping each tracker to its joint.
    pub fn with_calibration(
        models: Models,
        base: &Skeleton,
        calibration: Calibration,
        config: EngineConfig,
    ) -> Result<Self, EngineError> {
        Self::with_pose_model(
            Box::new(models.body),
            models.hand,
            base,
            calibration,
            config,
        )
    }

    /// As [`Engine::with_calibration`] with any body pose model (e.g. one that needs no ONNX
    /// Runtime) and an optional hand model.
    pub fn with_pose_model(
        body: Box<dyn PoseModel>,
        hand: Option<HandModel>,
        base: &Skeleton,
        calibration: Calibration,
        config: EngineConfig,
    ) -> Result<Self, EngineError> {
        let networks = Networks { body, hand };
        Self::build(Solver::Network(networks), base, calibration, config)
    }

    /// The IK-only baseline behind the same API: every frame posed from `neutral` (e.g. the
    /// training set's mean pose) by IK alone, at delay 1 (it has no window to look into).
    pub fn ik_only(
        neutral: Pose,
        base: &Skeleton,
        calibration: Calibration,
        config: EngineConfig,
    ) -> Result<Self, EngineError> {
        let skeleton = calibration.skeleton(base);
        let ik = IkOnly::new(skeleton, neutral)?;
        Self::build(Solver::IkOnly(Box::new(ik)), base, calibration, config)
    }

    fn build(
        mut solver: Solver,
        base: &Skeleton,
        calibration: Calibration,
        config: EngineConfig,
    ) -> Result<Self, EngineError> {
        config.validate()?;
        let parts = BodyParts::of(calibration.skeleton(base))?;
        if let Solver::Network(models) = &mut solver {
            models
                .body
                .set_body_measurements(parts.measurements.values());
        }
        let resampler = resampler_for(&config)?;
        let guard = TrackerGuard::new(parts.rest_in_pelvis, config.max_jump_m, config.hold_secs);
        let root_output = matches!(&solver, Solver::Network(m) if m.body.has_root())
            .then(|| vec![0.0; BODY_ROOT_OUTPUT_SIZE]);
        Ok(Self {
            solver,
            base: base.clone(),
            calibration,
            limbs: parts.limbs,
            foot_lock: FootLock::default(),
            skeleton: parts.skeleton,
            delay: SmoothDelay::new(config.delay),
            config,
            body: parts.body,
            fingers: parts.fingers,
            resampler,
            guard,
            filter: TrackerFilter::default(),
            window: FeatureWindow::new(),
            history: PoseHistory::default(),
            previous: None,
            last_frame: None,
            tail_frames: 0,
            last_reading_frame_secs: None,
            dropped_before_skip: (0, 0),
            recovery: Recovery::default(),
            stats: EngineStats::default(),
            window_input: vec![0.0; WINDOW_FEATURES],
            body_output: vec![0.0; BODY_OUTPUT_SIZE],
            last_batch: 0,
            root_output,
            hand_input: vec![0.0; HAND_INPUT_SIZE],
            hand_output: vec![0.0; HAND_OUTPUT_SIZE],
        })
    }

    /// Takes a new calibration live, without reloading the models: the skeleton posed, its IK
    /// chains and pose encodings, the trackers' rest poses and the body measurements the model
    /// is told all follow it. The stream goes on (window, filter, delay); each tracker's next
    /// reading is accepted without the jump test, the joint under it having moved, and the
    /// foot lock starts again. On an error nothing changes.
    pub fn set_calibration(&mut self, calibration: Calibration) -> Result<(), EngineError> {
        let parts = BodyParts::of(calibration.skeleton(&self.base))?;
        match &mut self.solver {
            Solver::Network(models) => {
                models
                    .body
                    .set_body_measurements(parts.measurements.values());
            }
            Solver::IkOnly(ik) => {
                let rebuilt = IkOnly::with_options(
                    parts.skeleton.clone(),
                    ik.neutral_pose().clone(),
                    *ik.options(),
                )?;
                **ik = rebuilt;
            }
        }
        self.guard.recalibrate(parts.rest_in_pelvis);
        self.foot_lock.reset();
        self.limbs = parts.limbs;
        self.body = parts.body;
        self.fingers = parts.fingers;
        self.skeleton = parts.skeleton;
        self.calibration = calibration;
        Ok(())
    }

    /// Takes new settings live, without reloading the models (cheap: nothing is allocated
    /// unless the model rate changes). A new delay is moved to smoothly, as by
    /// [`Engine::set_delay`]; the filter starts afresh when turned on and the foot lock when
    /// foot IK or the lock is turned on; jump and hold limits apply from the next frame. A
    /// new model rate restarts the stream as [`Engine::reset`] does (the resampler's frame
    /// times change). Invalid settings are refused and nothing changes.
    pub fn set_config(&mut self, config: EngineConfig) -> Result<(), EngineError> {
        config.validate()?;
        let old = std::mem::replace(&mut self.config, config);
        self.delay.set(self.config.delay);
        self.guard
            .set_limits(self.config.max_jump_m, self.config.hold_secs);
        if self.config.filter && !old.filter {
            self.filter.reset();
        }
        let locking = |c: &EngineConfig| c.foot_ik && c.foot_lock;
        if locking(&self.config) && !locking(&old) {
            self.foot_lock.release();
        }
        if self.config.model_rate_hz != old.model_rate_hz {
            self.reset()?;
        }
        Ok(())
    }

    /// The networks back, to build another engine on them without reloading them (an
    /// evaluation builds one engine per clip and body); `None` for the IK-only baseline and
    /// for an engine on another [`PoseModel`] than the ONNX `BodyModel`.
    pub fn into_models(self) -> Option<Models> {
        let Solver::Network(Networks { body, hand }) = self.solver else {
            return None;
        };
        let body: Box<dyn Any> = body;
        let body = body.downcast::<BodyModel>().ok()?;
        Some(Models { body: *body, hand })
    }

    /// The calibration in use.
    pub fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// The skeleton the calibration is applied to ([`Engine::skeleton`] is the result).
    pub fn base_skeleton(&self) -> &Skeleton {
        &self.base
    }

    /// The skeleton being posed.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The settings in use (`delay` is the delay asked for; the one in effect moves to it
    /// smoothly and is each frame's [`EngineFrame::delay`]).
    pub fn config(&self) -> &EngineConfig {
        &self.config
    }

    /// Asks for a new delay (clamped to 1..=10); it takes effect smoothly over the next frames.
    pub fn set_delay(&mut self, delay: usize) {
        self.delay.set(delay);
        self.config.delay = self.delay.target();
    }

    /// The delay asked for.
    pub fn delay(&self) -> usize {
        self.delay.target()
    }

    /// Turns the hand model on or off (it only runs when loaded).
    pub fn set_hands(&mut self, on: bool) {
        self.config.hands = on;
    }

    /// The body network's raw output (`BODY_OUTPUT_SIZE` numbers a frame: ten 6D poses) for
    /// each frame of the last batch it ran on, in order: one frame after [`Engine::poll`] or
    /// [`Engine::process`], the whole batch after [`Engine::poll_batch`]. For checks that every
    /// path gives the same numbers for the same window; empty for the IK-only baseline.
    pub fn last_body_output(&self) -> &[f32] {
        self.body_output
            .get(..self.last_batch * BODY_OUTPUT_SIZE)
            .unwrap_or(&[])
    }

    /// Repair counts so far.
    pub fn stats(&self) -> EngineStats {
        EngineStats {
            out_of_order_samples: self.resampler.dropped_out_of_order()
                + self.dropped_before_skip.0,
            invalid_samples: self.resampler.dropped_invalid() + self.dropped_before_skip.1,
            ..self.stats
        }
    }

    /// Feeds one tracker reading (any rate, any order of roles). Bad readings are counted
    /// and dropped; nothing here can fail. A reading after [`Engine::finish`] continues the
    /// stream (the tail not yet polled is dropped).
    pub fn push(&mut self, sample: &TrackerSample) {
        self.tail_frames = 0;
        self.resampler.push(sample);
    }

    /// Ends the stream: [`Engine::poll`] then returns every frame up to the last reading and,
    /// at a delay of `d` frames, `d - 1` frames more that hold the last readings, so the shown
    /// (delayed) pose reaches the stream's last moment (once: finishing again adds nothing).
    pub fn finish(&mut self) {
        self.resampler.finish();
        self.tail_frames = match self.solver {
            Solver::Network(_) => {
                let delay = (self.delay.target() as f32).max(self.delay.effective());
                (delay.ceil() as usize).saturating_sub(1)
            }
            Solver::IkOnly(_) => 0,
        };
    }

    /// The next output frame, once the trackers for it have arrived.
    pub fn poll(&mut self) -> Result<Option<EngineFrame>, EngineError> {
        match self.next_tracker_frame() {
            Some(frame) => self.process(&frame).map(Some),
            None => Ok(None),
        }
    }

    /// The next output frame due by `now_secs`, a time on the trackers' clock (the one their
    /// samples are stamped with): the frames whose readings have arrived, and also, when a
    /// tracker or the whole stream has gone silent, the frames the clock has passed by the
    /// resampler's bridging gap (0.1 s), posed without the silent trackers (held, then lost,
    /// as their [`EngineFrame::trackers`] status says). Call it until it returns `None`.
    /// Before the first reading, frames start at the first `now_secs` (every tracker lost).
    /// A clock more than a second ahead of the last frame drops the backlog
    /// ([`EngineStats::skipped_frames`]) and the frames go on from the clock.
    pub fn poll_until(&mut self, now_secs: f64) -> Result<Option<EngineFrame>, EngineError> {
        self.advance_clock(now_secs);
        self.poll()
    }

    /// Tells the resampler the time, first dropping a backlog the clock has left too far behind.
    fn advance_clock(&mut self, now_secs: f64) {
        if !now_secs.is_finite() {
            return;
        }
        // The newest of the last frame taken and the start of the frames (after a skip, the
        // resampler starts at the clock, ahead of the last frame).
        let behind_since = match (self.last_frame, self.resampler.start_time_secs()) {
            (Some(frame), Some(start)) => Some(frame.time_secs.max(start)),
            (frame, start) => frame.map(|f| f.time_secs).or(start),
        };
        if let Some(since) = behind_since.filter(|t| now_secs - t > MAX_CLOCK_BACKLOG_SECS) {
            self.skip_to(now_secs, since);
        }
        self.resampler.advance_to(now_secs);
    }

    /// A fresh resampler whose frames start at `now_secs`; the frames since `since_secs` are
    /// counted as skipped.
    fn skip_to(&mut self, now_secs: f64, since_secs: f64) {
        let config = ResamplerConfig::new(self.config.model_rate_hz)
            .with_max_gap_secs(RESAMPLER_MAX_GAP_SECS)
            .with_start_time_secs(now_secs);
        let Ok(fresh) = Resampler::with_config(config) else {
            return;
        };
        let old = std::mem::replace(&mut self.resampler, fresh);
        self.dropped_before_skip.0 += old.dropped_out_of_order();
        self.dropped_before_skip.1 += old.dropped_invalid();
        let skipped = ((now_secs - since_secs) * self.config.model_rate_hz).floor();
        self.stats.skipped_frames = self.stats.skipped_frames.saturating_add(skipped as u64);
        self.tail_frames = 0;
    }

    /// The next tracker frame of the stream: the resampler's, then after `finish` the tail
    /// (the last frame held, one model period later each); frames not after the last one taken
    /// (a tail overtaken by readings pushed after `finish`) are skipped.
    fn next_tracker_frame(&mut self) -> Option<TrackerFrame> {
        let last_secs = self.last_frame.map(|f| f.time_secs);
        let read = std::iter::from_fn(|| self.resampler.pop_frame())
            .find(|f| last_secs.is_none_or(|t| f.time_secs > t + TIME_EPSILON_SECS));
        if let Some(frame) = read {
            self.last_reading_frame_secs = Some(frame.time_secs);
        }
        let frame = read.or_else(|| self.tail_frame())?;
        self.last_frame = Some(frame);
        Some(frame)
    }

    /// The next frame of the tail after `finish`: the last frame's readings held, one model
    /// period later, up to `tail_frames` periods after the last frame of readings.
    fn tail_frame(&self) -> Option<TrackerFrame> {
        let last = self.last_frame?;
        let period_secs = 1.0 / self.config.model_rate_hz;
        let end_secs = self.last_reading_frame_secs? + self.tail_frames as f64 * period_secs;
        let time_secs = last.time_secs + period_secs;
        (time_secs <= end_secs + TIME_EPSILON_SECS).then_some(TrackerFrame { time_secs, ..last })
    }

    /// Runs the whole pipeline for one resampled tracker frame.
    pub fn process(&mut self, frame: &TrackerFrame) -> Result<EngineFrame, EngineError> {
        let mut frames = self.process_batch(std::slice::from_ref(frame))?;
        frames
            .pop()
            .ok_or_else(|| EngineError::Config("no frame was produced".into()))
    }

    /// Up to `max_frames` ready frames, their networks run as one batch (offline conversion:
    /// the same output as [`Engine::poll`] frame by frame, far fewer model calls).
    pub fn poll_batch(&mut self, max_frames: usize) -> Result<Vec<EngineFrame>, EngineError> {
        let frames: Vec<TrackerFrame> = std::iter::from_fn(|| self.next_tracker_frame())
            .take(max_frames)
            .collect();
        self.process_batch(&frames)
    }

    /// Runs the pipeline for consecutive tracker frames, the body and hand networks once each
    /// for the whole batch. Frame for frame the same as calling [`Engine::process`] on each.
    pub fn process_batch(
        &mut self,
        frames: &[TrackerFrame],
    ) -> Result<Vec<EngineFrame>, EngineError> {
        let pending: Vec<PendingFrame> = frames
            .iter()
            .enumerate()
            .map(|(row, f)| self.prepare(f, row))
            .collect();
        let shares = self.run_networks(&pending)?;
        pending
            .into_iter()
            .enumerate()
            .map(|(row, p)| self.complete(row, p, shares))
            .collect()
    }

    /// Forgets the stream (resampler, tracker guard, filter, window, history, counts) but
    /// keeps the models, the calibration and the delay asked for: ready for another log.
    pub fn reset(&mut self) -> Result<(), EngineError> {
        self.resampler = resampler_for(&self.config)?;
        self.guard = TrackerGuard::new(
            rest_trackers_in_pelvis(&self.skeleton)?,
            self.config.max_jump_m,
            self.config.hold_secs,
        );
        self.filter = TrackerFilter::default();
        self.delay = SmoothDelay::new(self.delay.target());
        self.window = FeatureWindow::new();
        self.history = PoseHistory::default();
        self.previous = None;
        self.last_frame = None;
        self.tail_frames = 0;
        self.last_reading_frame_secs = None;
        self.dropped_before_skip = (0, 0);
        self.recovery.reset();
        self.foot_lock.reset();
        self.stats = EngineStats::default();
        Ok(())
    }

    /// The tracker stages of one frame (calibration, guard, filter, features, window, delay),
    /// writing the window into row `row` of the body model's input.
    fn prepare(&mut self, frame: &TrackerFrame, row: usize) -> PendingFrame {
        let started = Instant::now();
        let dt = (1.0 / self.config.model_rate_hz) as f32;
        let joints = self.calibration.joints_from_trackers(frame);
        let (poses, status) = self.guard.apply(&joints, dt, &mut self.stats);
        let returned = self.recovery.observe(&status);
        if returned {
            self.restart_window();
        }
        let poses = if self.config.filter {
            self.smooth(frame.time_secs, poses, dt)
        } else {
            poses
        };
        let previous = self.previous.unwrap_or(poses);
        self.window.push(&frame_features(&previous, &poses, dt));
        self.previous = Some(poses);
        self.history.push(frame.time_secs, poses, status);
        if returned {
            self.history.fill_poses(poses);
        }
        let delay = match self.solver {
            Solver::Network(_) => self.delay.step(),
            Solver::IkOnly(_) => 1.0,
        };
        let (shown_time_secs, targets, shown_status) =
            self.history
                .at(delay - 1.0)
                .unwrap_or((frame.time_secs, poses, status));
        if let Solver::Network(_) = self.solver {
            let (rows, _) = grown(&mut self.window_input, (row + 1) * WINDOW_FEATURES)
                .as_chunks_mut::<WINDOW_FEATURES>();
            if let Some(input) = rows.last_mut() {
                self.window.write_to(input);
            }
        }
        PendingFrame {
            time_secs: frame.time_secs,
            shown_time_secs,
            delay,
            targets,
            shown_status,
            status,
            returned,
            features_us: micros(started),
        }
    }

    /// Trackers are back after a dropout: the window, the filter and the velocities start
    /// again from this frame, as at the start of a stream, so the network never sees the held
    /// frames next to the returned ones (`Recovery`).
    fn restart_window(&mut self) {
        self.window.clear();
        self.filter.reset();
        self.previous = None;
    }

    /// The body model on every pending window, then the hand model on the decoded frames
    /// around each shown slot; returns the time per frame of each.
    fn run_networks(&mut self, pending: &[PendingFrame]) -> Result<NetworkShares, EngineError> {
        let batch = pending.len();
        let Solver::Network(models) = &mut self.solver else {
            return Ok(NetworkShares::default());
        };
        if batch == 0 {
            return Ok(NetworkShares::default());
        }
        let body_started = Instant::now();
        let body_output = grown(&mut self.body_output, batch * BODY_OUTPUT_SIZE);
        let input = &self.window_input[..batch * WINDOW_FEATURES];
        let root_output: &mut [f32] = match self.root_output.as_mut() {
            Some(buffer) => grown(buffer, batch * BODY_ROOT_OUTPUT_SIZE),
            None => &mut [],
        };
        models.body.run(input, batch, body_output, root_output)?;
        self.last_batch = batch;
        let body_us = micros(body_started) / batch as f32;
        let hands_started = Instant::now();
        if let (true, Some(hand)) = (self.config.hands, models.hand.as_mut()) {
            let hand_input = grown(&mut self.hand_input, batch * HAND_INPUT_SIZE);
            for (row, p) in pending.iter().enumerate() {
                hand_context(
                    &self.body_output[row * BODY_OUTPUT_SIZE..(row + 1) * BODY_OUTPUT_SIZE],
                    shown_slot(p.delay),
                    &mut hand_input[row * HAND_INPUT_SIZE..(row + 1) * HAND_INPUT_SIZE],
                );
            }
            let hand_output = grown(&mut self.hand_output, batch * HAND_OUTPUT_SIZE);
            hand.run_into(
                &self.hand_input[..batch * HAND_INPUT_SIZE],
                batch,
                hand_output,
            )?;
        }
        Ok(NetworkShares {
            body_us,
            hands_us: micros(hands_started) / batch as f32,
        })
    }

    /// Pose, IK and forward kinematics of pending frame `row`, after the networks ran.
    fn complete(
        &mut self,
        row: usize,
        pending: PendingFrame,
        shares: NetworkShares,
    ) -> Result<EngineFrame, EngineError> {
        let started = Instant::now();
        let mut times = StageTimes {
            features_us: pending.features_us,
            body_us: shares.body_us,
            hands_us: shares.hands_us,
            ..StageTimes::default()
        };
        if pending.returned {
            self.foot_lock.release();
        }
        let (pose, aimed) = self.solve(row, pending.delay, &pending.targets, &mut times);
        let mut pose = self.recovery.ease(pose, pending.returned);
        tracksuit_ik::keep_feet_above_floor(&self.skeleton, &mut pose);
        let fk_started = Instant::now();
        let joints_world = forward_kinematics(&self.skeleton, &pose);
        times.fk_us = micros(fk_started);
        times.frame_us = pending.features_us + shares.body_us + shares.hands_us + micros(started);
        self.stats.frames += 1;
        let PendingFrame {
            time_secs,
            shown_time_secs,
            delay,
            status,
            shown_status,
            ..
        } = pending;
        let targets = std::array::from_fn(|k| TrackerTarget {
            pose_world: aimed[k],
            status: shown_status[k],
        });
        Ok(EngineFrame {
            time_secs,
            shown_time_secs,
            delay,
            pose,
            joints_world,
            trackers: status,
            targets,
            feet_planted: if self.config.foot_ik && self.config.foot_lock {
                self.foot_lock.planted()
            } else {
                [false; 2]
            },
            stats: self.stats(),
            times,
        })
    }

    /// The guarded poses through the One Euro filter.
    fn smooth(
        &mut self,
        time_secs: f64,
        poses: [TrackerPose; TrackerRole::COUNT],
        dt: f32,
    ) -> [TrackerPose; TrackerRole::COUNT] {
        let mut frame = TrackerFrame::empty(time_secs);
        frame.poses = poses.map(Some);
        let out = self.filter.apply(&frame, dt);
        std::array::from_fn(|k| out.poses[k].unwrap_or(poses[k]))
    }

    /// The pose of the shown frame of batch row `row`: the networks' output then IK, or IK alone;
    /// with the targets the IK aimed at.
    fn solve(
        &mut self,
        row: usize,
        delay: f32,
        targets: &[TrackerPose; TrackerRole::COUNT],
        times: &mut StageTimes,
    ) -> (Pose, [TrackerPose; TrackerRole::COUNT]) {
        let ik_started = Instant::now();
        if let Solver::IkOnly(ik) = &self.solver {
            let pose = ik.solve(&limb_targets(targets));
            times.ik_us = micros(ik_started);
            return (pose, *targets);
        }
        let mut pose = self.pose_at_delay(row, delay, targets);
        if self.config.hands && matches!(&self.solver, Solver::Network(m) if m.hand.is_some()) {
            self.fingers.decode(
                &self.hand_output[row * HAND_OUTPUT_SIZE..(row + 1) * HAND_OUTPUT_SIZE],
                &mut pose,
            );
        }
        let ik_started = Instant::now();
        let targets = if self.config.foot_ik && self.config.foot_lock {
            self.foot_lock
                .apply(targets, (1.0 / self.config.model_rate_hz) as f32)
        } else {
            *targets
        };
        if self.config.foot_ik {
            let ankles = [TrackerRole::LeftAnkle, TrackerRole::RightAnkle];
            tracksuit_ik::lower_root_to_reach(
                &self.skeleton,
                &mut pose,
                ankles.map(|r| targets[r.index()].pos_world),
            );
        }
        self.limbs
            .apply(&self.skeleton, &mut pose, &targets, &self.config);
        times.ik_us = micros(ik_started);
        (pose, targets)
    }

    /// The body pose of the window slot `delay` frames from its end (fractional: slerped),
    /// with the root from the model's root output seen from that frame's pelvis tracker, or
    /// the pelvis tracker itself for models without one.
    fn pose_at_delay(
        &self,
        row: usize,
        delay: f32,
        targets: &[TrackerPose; TrackerRole::COUNT],
    ) -> Pose {
        let slot = (WINDOW_FRAMES as f32 - delay).clamp(0.0, (WINDOW_FRAMES - 1) as f32);
        let lower = slot.floor() as usize;
        let t = slot - lower as f32;
        let upper = (lower + 1).min(WINDOW_FRAMES - 1);
        let mut pose = Pose::rest(self.skeleton.len(), glam::Vec3::ZERO);
        self.body.decode(self.slot_6d(row, lower), &mut pose);
        if t > 0.0 {
            let mut next = pose.clone();
            self.body.decode(self.slot_6d(row, upper), &mut next);
            for &j in self.body.joints() {
                pose.rot_local[j] = pose.rot_local[j].slerp(next.rot_local[j], t).normalize();
            }
        }
        let root = self.root_at(row, lower, upper, t, &targets[TrackerRole::Pelvis.index()]);
        pose.root_pos_world = root.pos_world;
        pose.rot_local[0] = root.rot_world;
        pose
    }

    /// The root of batch row `row`, slots `lower`..`upper` blended by `t`, seen from `pelvis`;
    /// the tracker itself without a root output or when the output cannot be decoded.
    fn root_at(
        &self,
        row: usize,
        lower: usize,
        upper: usize,
        t: f32,
        pelvis: &TrackerPose,
    ) -> RootPose {
        let tracker = RootPose::from_tracker(pelvis);
        let Some(out) = &self.root_output else {
            return tracker;
        };
        let slot = |s: usize| {
            let start = row * BODY_ROOT_OUTPUT_SIZE + s * BODY_ROOT_POSE;
            out.get(start..start + BODY_ROOT_POSE)
                .and_then(|v| RootPose::decode(v, pelvis))
        };
        match (slot(lower), slot(upper)) {
            (Some(a), Some(b)) if t > 0.0 => RootPose {
                pos_world: a.pos_world.lerp(b.pos_world, t),
                rot_world: a.rot_world.slerp(b.rot_world, t).normalize(),
            },
            (Some(a), _) => a,
            _ => tracker,
        }
    }

    fn slot_6d(&self, row: usize, slot: usize) -> &[f32] {
        let start = row * BODY_OUTPUT_SIZE + slot * BODY_POSE_6D;
        &self.body_output[start..start + BODY_POSE_6D]
    }
}

/// What the engine derives from the skeleton it poses (rebuilt with each calibration).
struct BodyParts {
    skeleton: Skeleton,
    limbs: Limbs,
    body: PoseEncoding,
    fingers: PoseEncoding,
    rest_in_pelvis: [TrackerPose; TrackerRole::COUNT],
    measurements: BodyMeasurements,
}

impl BodyParts {
    fn of(skeleton: Skeleton) -> Result<Self, EngineError> {
        Ok(Self {
            limbs: Limbs::of(&skeleton)?,
            body: PoseEncoding::body(&skeleton)?,
            fingers: PoseEncoding::fingers(&skeleton)?,
            rest_in_pelvis: rest_trackers_in_pelvis(&skeleton)?,
            measurements: BodyMeasurements::of_skeleton(&skeleton)?,
            skeleton,
        })
    }
}

/// A frame whose tracker stages are done and whose networks have yet to run.
struct PendingFrame {
    time_secs: f64,
    shown_time_secs: f64,
    delay: f32,
    /// The joint targets at the shown time, and their trackers' status then.
    targets: [TrackerPose; TrackerRole::COUNT],
    shown_status: [TrackerStatus; TrackerRole::COUNT],
    /// The trackers' status in the newest frame.
    status: [TrackerStatus; TrackerRole::COUNT],
    /// Trackers came back after a dropout this frame.
    returned: bool,
    features_us: f32,
}

/// Each frame's share of a batched network run, microseconds.
#[derive(Debug, Clone, Copy, Default)]
struct NetworkShares {
    body_us: f32,
    hands_us: f32,
}

/// Hand-model input values per frame: the body 6D of frames t-1, t, t+1.
const HAND_INPUT_SIZE: usize = 3 * BODY_POSE_6D;

/// The window slot (0 oldest) shown at `delay`, rounded for the hand model.
fn shown_slot(delay: f32) -> usize {
    (WINDOW_FRAMES as f32 - delay)
        .round()
        .clamp(0.0, (WINDOW_FRAMES - 1) as f32) as usize
}

/// The hand model's input for `slot` of one decoded window: its body 6D and its neighbours'
/// (edge frames reused, METHOD.md).
fn hand_context(window_6d: &[f32], slot: usize, out: &mut [f32]) {
    let frames = [
        slot.saturating_sub(1),
        slot,
        (slot + 1).min(WINDOW_FRAMES - 1),
    ];
    for (k, s) in frames.iter().enumerate() {
        out[k * BODY_POSE_6D..(k + 1) * BODY_POSE_6D]
            .copy_from_slice(&window_6d[s * BODY_POSE_6D..(s + 1) * BODY_POSE_6D]);
    }
}

/// `buffer` grown (never shrunk) to at least `len` values, as a slice of exactly `len`.
fn grown(buffer: &mut Vec<f32>, len: usize) -> &mut [f32] {
    if buffer.len() < len {
        buffer.resize(len, 0.0);
    }
    &mut buffer[..len]
}

fn resampler_for(config: &EngineConfig) -> Result<Resampler, EngineError> {
    let resampler_config =
        ResamplerConfig::new(config.model_rate_hz).with_max_gap_secs(RESAMPLER_MAX_GAP_SECS);
    Resampler::with_config(resampler_config).map_err(|e| EngineError::Config(e.to_string()))
}

fn micros(since: Instant) -> f32 {
    since.elapsed().as_secs_f32() * 1e6
}

/// The six joint poses as IK targets.
pub(crate) fn limb_targets(poses: &[TrackerPose; TrackerRole::COUNT]) -> LimbTargets {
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
