//! [`EngineWorker`]: the engine on its own thread, fed by a tracker source at 90 Hz on a wall
//! clock, so a slow or minimised window never delays tracker processing. The window sends
//! [`Command`]s and reads the newest [`Snapshot`]; neither side waits on the other.

use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tracksuit_engine::{
    Calibration, Engine, EngineConfig, EngineFrame, FitOptions, RunningCalibration, StageTimes,
};
use tracksuit_math::{JointTransform, Pose, Skeleton};
use tracksuit_mocap::virtual_trackers::frames_to_samples;
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::playback::Playback;
use crate::setup::{BodyModelChoice, load_models};
use crate::simulator::SimulatorSettings;
use crate::timeline_source::TimelineSource;

/// Tracker readings a second, as SteamVR's trackers send them.
pub const TRACKER_RATE_HZ: f64 = 90.0;

/// Frame times kept for the latency plot.
const HISTORY_FRAMES: usize = 300;

/// Seconds of recent motion a calibration from the viewer fits.
pub const CALIBRATION_WINDOW_SECS: f32 = 20.0;

/// Fewest seconds of motion a calibration from the viewer needs.
pub const CALIBRATION_MIN_SECS: f32 = 5.0;

/// The engine's skeleton as it stands, and what the last calibration found.
#[derive(Debug, Clone)]
pub struct BodyState {
    /// The skeleton the engine poses (its mannequin is what the window draws).
    pub skeleton: Arc<Skeleton>,
    /// Changes whenever the skeleton does.
    pub version: u64,
    /// The calibration's summary (height, segments, offsets, residual, warnings), or why the
    /// last one failed; empty before any.
    pub lines: Arc<Vec<String>>,
}

/// What the window asks of the engine thread.
#[derive(Debug, Clone)]
pub enum Command {
    /// Play or pause the clip.
    SetPlaying(bool),
    /// Playback speed (1: real time).
    SetSpeed(f32),
    /// Jump to a time in the clip, seconds.
    Seek(f32),
    /// Loop the clip at its end (else hold its last frame).
    SetLooping(bool),
    /// Step the paused clip by this many model frames.
    Step(i32),
    /// The engine's settings (delay, IK, hands, filter), live.
    SetConfig(EngineConfig),
    /// The simulated trackers' noise and offsets.
    SetSimulator(SimulatorSettings),
    /// Drop a tracker's readings for this many seconds.
    DropTracker(TrackerRole, f64),
    /// Calibrate the body from the recent motion (the last [`CALIBRATION_WINDOW_SECS`]).
    CalibrateFromMotion,
    /// Back to the character's own body, trackers on its joints.
    ResetCalibration,
    /// Run the IK-only engine beside the network on the same readings (for its ghost), or stop.
    SetIkOnlyBeside(bool),
    /// Run the network engine on this body model (the calibration and settings kept).
    SetBodyModel(BodyModelChoice),
    /// End the thread.
    Quit,
}

/// The newest state of the engine thread, for drawing.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// The engine's newest frame.
    pub frame: EngineFrame,
    /// The true joints at the frame's shown time (the simulator's ghost), where the source
    /// knows them.
    pub truth: Option<Vec<JointTransform>>,
    /// The IK-only engine's joints on the same readings, while it runs beside the network.
    pub ik_only: Option<Vec<JointTransform>>,
    /// The newest simulated readings (the tracker devices), per role; `None` while dropped.
    pub readings: [Option<TrackerPose>; TrackerRole::COUNT],
    /// Seconds since each tracker's last reading (0 while it reads; infinite if never).
    pub reading_age_secs: [f32; TrackerRole::COUNT],
    /// Where the clip is, seconds, and its length.
    pub clip_secs: f32,
    /// The clip's length, seconds.
    pub clip_duration_secs: f32,
    /// Whether the clip plays.
    pub playing: bool,
    /// Engine frames a wall-clock second, over the last second.
    pub engine_fps: f32,
    /// The engine's stage times of the last 300 frames, oldest first.
    pub stage_history: Vec<StageTimes>,
    /// Why the engine stopped, if it did.
    pub error: Option<String>,
    /// The body the engine poses.
    pub body: BodyState,
    /// Seconds of motion the calibration window holds.
    pub calibration_window_secs: f32,
}

/// The engine thread and its two channels.
pub struct EngineWorker {
    commands: Sender<Command>,
    latest: Arc<Mutex<Option<Snapshot>>>,
    thread: Option<JoinHandle<()>>,
}

impl EngineWorker {
    /// Starts the thread; `on_snapshot` is called after each new snapshot (e.g. to wake the
    /// window).
    /// The engine calibrates with `fit_options` when asked (e.g. the body models' trunk
    /// shape).
    pub fn start(
        engine: Engine,
        source: Box<dyn TimelineSource>,
        fit_options: FitOptions,
        on_snapshot: impl Fn() + Send + 'static,
    ) -> Self {
        let (commands, receiver) = channel();
        let latest = Arc::new(Mutex::new(None));
        let shared = Arc::clone(&latest);
        let thread = std::thread::Builder::new()
            .name("tracksuit-engine".into())
            .spawn(move || {
                Loop::new(engine, source, fit_options, receiver, shared).run(&on_snapshot)
            })
            .ok();
        Self {
            commands,
            latest,
            thread,
        }
    }

    /// Sends a command (ignored once the thread has ended).
    pub fn send(&self, command: Command) {
        let _ = self.commands.send(command);
    }

    /// The newest snapshot, if any frame was made yet.
    pub fn latest(&self) -> Option<Snapshot> {
        self.latest.lock().ok().and_then(|s| s.clone())
    }
}

impl Drop for EngineWorker {
    fn drop(&mut self) {
        self.send(Command::Quit);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The thread's state.
struct Loop {
    engine: Engine,
    source: Box<dyn TimelineSource>,
    commands: Receiver<Command>,
    latest: Arc<Mutex<Option<Snapshot>>>,
    playback: Playback,
    started: Instant,
    stage_history: Vec<StageTimes>,
    frame_times: Vec<f64>,
    calibration: RunningCalibration,
    body: BodyState,
    ticks: u64,
    /// The IK-only baseline on the same readings, while asked for.
    ik_only: Option<Engine>,
    ik_only_joints: Option<Vec<JointTransform>>,
    /// Stream time of each tracker's last reading.
    last_reading_secs: [f64; TrackerRole::COUNT],
}

impl Loop {
    fn new(
        engine: Engine,
        source: Box<dyn TimelineSource>,
        fit_options: FitOptions,
        commands: Receiver<Command>,
        latest: Arc<Mutex<Option<Snapshot>>>,
    ) -> Self {
        let playback = Playback::new(source.duration_secs());
        let body = BodyState {
            skeleton: Arc::new(engine.skeleton().clone()),
            version: 1,
            lines: Arc::new(Vec::new()),
        };
        Self {
            calibration: RunningCalibration::new(
                CALIBRATION_WINDOW_SECS,
                CALIBRATION_WINDOW_SECS,
                CALIBRATION_MIN_SECS,
                fit_options,
            ),
            body,
            ticks: 0,
            ik_only: None,
            ik_only_joints: None,
            last_reading_secs: [f64::NEG_INFINITY; TrackerRole::COUNT],
            engine,
            source,
            commands,
            latest,
            playback,
            started: Instant::now(),
            stage_history: Vec::with_capacity(HISTORY_FRAMES),
            frame_times: Vec::new(),
        }
    }

    fn run(mut self, on_snapshot: &dyn Fn()) {
        let period = Duration::from_secs_f64(1.0 / TRACKER_RATE_HZ);
        let mut next = Instant::now();
        loop {
            if !self.handle_commands() {
                return;
            }
            let now_secs = self.started.elapsed().as_secs_f64();
            let clip_secs = self.playback.clip_secs_at(now_secs);
            let frame = self.source.frame(now_secs, clip_secs);
            let readings = frame.poses;
            for (last, reading) in self.last_reading_secs.iter_mut().zip(&readings) {
                if reading.is_some() {
                    *last = now_secs;
                }
            }
            // Every third reading frame is a 30 fps frame for the calibration window.
            if self.ticks.is_multiple_of(3) {
                self.calibration.observe(frame);
            }
            self.ticks += 1;
            for sample in frames_to_samples(std::slice::from_ref(&frame)) {
                self.engine.push(&sample);
                if let Some(ik) = &mut self.ik_only {
                    ik.push(&sample);
                }
            }
            self.poll_ik_only(now_secs);
            loop {
                match self.engine.poll_until(now_secs) {
                    Ok(Some(out)) => self.publish(out, readings, now_secs),
                    Ok(None) => break,
                    Err(e) => {
                        self.fail(e.to_string());
                        return;
                    }
                }
                on_snapshot();
            }
            next += period;
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else {
                next = now;
            }
        }
    }

    /// Applies every waiting command; false once told to quit (or the window is gone).
    fn handle_commands(&mut self) -> bool {
        loop {
            let command = match self.commands.try_recv() {
                Ok(c) => c,
                Err(TryRecvError::Empty) => return true,
                Err(TryRecvError::Disconnected) => return false,
            };
            let now_secs = self.started.elapsed().as_secs_f64();
            match command {
                Command::SetPlaying(on) => self.playback.set_playing(on, now_secs),
                Command::SetSpeed(speed) => self.playback.set_speed(speed, now_secs),
                Command::SetLooping(on) => self.playback.set_looping(on, now_secs),
                Command::Seek(secs) => self.playback.seek(secs, now_secs),
                Command::Step(frames) => self.playback.step(frames, now_secs),
                Command::SetConfig(config) => {
                    let beside = self.ik_only.iter_mut();
                    for engine in std::iter::once(&mut self.engine).chain(beside) {
                        if let Err(e) = engine.set_config(config.clone()) {
                            tracing::warn!("engine settings refused: {e}");
                        }
                    }
                }
                Command::SetSimulator(settings) => self.source.set_simulator(settings),
                Command::DropTracker(role, secs) => {
                    self.source.dropouts().drop_for(role, now_secs, secs)
                }
                Command::CalibrateFromMotion => self.calibrate(),
                Command::SetIkOnlyBeside(on) => self.set_ik_only_beside(on),
                Command::SetBodyModel(choice) => self.set_body_model(choice),
                Command::ResetCalibration => {
                    let reset = self.engine.set_calibration(Calibration::default());
                    self.body_changed(match reset {
                        Ok(()) => vec!["the character's own body, trackers on its joints".into()],
                        Err(e) => vec![format!("could not reset: {e}")],
                    });
                }
                Command::Quit => return false,
            }
        }
    }

    /// Starts or stops the IK-only engine beside the network (same body, same settings; the
    /// rest pose as its neutral pose).
    fn set_ik_only_beside(&mut self, on: bool) {
        self.ik_only_joints = None;
        self.ik_only = if on {
            let base = self.engine.base_skeleton().clone();
            let neutral = Pose::rest(base.len(), base.offsets_in_parent()[0]);
            let config = self.engine.config().clone();
            Engine::ik_only(neutral, &base, *self.engine.calibration(), config)
                .map_err(|e| tracing::warn!("no IK-only engine: {e}"))
                .ok()
        } else {
            None
        };
    }

    /// A new network engine on `choice`'s body model, on the same base, calibration and
    /// settings (the old one stays when the model does not load).
    fn set_body_model(&mut self, choice: BodyModelChoice) {
        let base = self.engine.base_skeleton().clone();
        let built = load_models(choice).and_then(|models| {
            let engine = Engine::with_calibration(
                models,
                &base,
                *self.engine.calibration(),
                self.engine.config().clone(),
            )?;
            Ok(engine)
        });
        match built {
            Ok(engine) => self.engine = engine,
            Err(e) => self.body_changed(vec![format!("{} did not load: {e:#}", choice.path())]),
        }
    }

    /// The IK-only engine's newest joints.
    fn poll_ik_only(&mut self, now_secs: f64) {
        let Some(ik) = &mut self.ik_only else {
            return;
        };
        while let Ok(Some(frame)) = ik.poll_until(now_secs) {
            self.ik_only_joints = Some(frame.joints_world);
        }
    }

    /// Fits the body to the window's motion and poses it from now on (the engine restarts).
    fn calibrate(&mut self) {
        let have_secs = self.calibration.len() as f32 / 30.0;
        if have_secs < CALIBRATION_MIN_SECS {
            self.body_changed(vec![format!(
                "calibration needs {CALIBRATION_MIN_SECS} s of motion, {have_secs:.1} s so far"
            )]);
            return;
        }
        let base = self.engine.base_skeleton().clone();
        let lines = match self.calibration.refit(&mut self.engine) {
            Ok(fit) => fit.summary_lines(&base),
            Err(e) => vec![format!("calibration failed: {e}")],
        };
        self.body_changed(lines);
    }

    /// A new body (or a message about it) for the window; the IK-only engine beside, if it
    /// runs, starts again on it.
    fn body_changed(&mut self, lines: Vec<String>) {
        let beside = self.ik_only.is_some();
        self.set_ik_only_beside(beside);
        self.body = BodyState {
            skeleton: Arc::new(self.engine.skeleton().clone()),
            version: self.body.version + 1,
            lines: Arc::new(lines),
        };
    }

    fn publish(
        &mut self,
        frame: EngineFrame,
        readings: [Option<TrackerPose>; TrackerRole::COUNT],
        now_secs: f64,
    ) {
        if self.stage_history.len() == HISTORY_FRAMES {
            self.stage_history.remove(0);
        }
        self.stage_history.push(frame.times);
        self.frame_times.push(now_secs);
        self.frame_times.retain(|t| now_secs - t <= 1.0);
        let shown_clip_secs = self.playback.clip_secs_at(frame.shown_time_secs);
        let snapshot = Snapshot {
            truth: self.source.truth_at(shown_clip_secs),
            ik_only: self.ik_only_joints.clone(),
            reading_age_secs: self.last_reading_secs.map(|t| (now_secs - t) as f32),
            readings,
            clip_secs: self.playback.clip_secs_at(now_secs),
            clip_duration_secs: self.source.duration_secs(),
            playing: self.playback.playing(),
            engine_fps: self.frame_times.len() as f32,
            stage_history: self.stage_history.clone(),
            error: None,
            body: self.body.clone(),
            calibration_window_secs: self.calibration.len() as f32 / 30.0,
            frame,
        };
        if let Ok(mut latest) = self.latest.lock() {
            *latest = Some(snapshot);
        }
    }

    fn fail(&mut self, why: String) {
        tracing::error!("the engine stopped: {why}");
        if let Ok(mut latest) = self.latest.lock()
            && let Some(snapshot) = latest.as_mut()
        {
            snapshot.error = Some(why);
        }
    }
}
