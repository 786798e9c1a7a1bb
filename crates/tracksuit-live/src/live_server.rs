//! [`LiveServer`]: the engine on its own thread between a live source and the sinks. Each
//! arrival's readings go into the engine; every frame they make due goes to every sink at once,
//! and its latency (arrival to the last sink's send) is counted; when the trackers go silent the
//! clock still brings frames (held, then lost), so the output never stops. Each round takes
//! every arrival waiting, so a fast sender costs one poll of the engine per round, not per
//! packet. A recorder, when given, writes every arrival to a tracker log; a
//! [`LiveCalibration`], when given, learns the user's body from the readings on a thread of its
//! own, and each body it fits is given to the engine as it comes.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tracksuit_engine::{Calibration, Engine, EngineFrame, EngineStats, TrackerStatus};
use tracksuit_trackers::TrackerRole;

use crate::{
    Arrival, FrameSink, LatencyHistogram, LiveBodyStatus, LiveCalibration, LiveError, Recorder,
    SourceStats, TrackerSource,
};

/// How long the engine thread waits for readings before it looks at the clock (frames keep
/// coming while the trackers are silent).
const WAIT_FOR_READINGS: Duration = Duration::from_millis(5);

/// Arrivals taken from the source at once at most (the rest wait for the next round).
const MAX_ARRIVALS_PER_ROUND: usize = 64;

/// How often the status is published.
const STATUS_PERIOD: Duration = Duration::from_secs(1);

/// Where the server stands, published once a second (and at the end).
#[derive(Debug, Clone, Default)]
pub struct LiveStatus {
    /// What the source received and dropped.
    pub source: SourceStats,
    /// Frames sent to the sinks.
    pub frames_out: u64,
    /// Sends a sink failed.
    pub sink_errors: u64,
    /// How each tracker was used in the newest frame.
    pub trackers: [TrackerStatus; TrackerRole::COUNT],
    /// Latency from a packet's arrival to its frame leaving, over the last status period.
    pub latency_last_period: LatencyHistogram,
    /// The same since the start.
    pub latency_total: LatencyHistogram,
    /// The engine's own time per frame (its part of the latency), since the start.
    pub engine_frame_total: LatencyHistogram,
    /// The engine's repair counts.
    pub engine: EngineStats,
    /// Rows written to the recording.
    pub recorded_rows: u64,
    /// Why the recording stopped, if writing it failed (serving went on without it).
    pub recording_error: Option<String>,
    /// How the body is being learnt from the motion (`None`: it is not: a calibration file or
    /// the character's own body).
    pub body: Option<LiveBodyStatus>,
    /// The newest body learnt and given to the engine, if any (e.g. to save at the end).
    pub learned_calibration: Option<Calibration>,
    /// Whether the server has stopped (the source finished, or asked to stop).
    pub finished: bool,
}

/// The engine between a source and its sinks.
pub struct LiveServer {
    engine: Engine,
    source: Box<dyn TrackerSource>,
    sinks: Vec<Box<dyn FrameSink>>,
    recorder: Option<Recorder>,
    status: LiveStatus,
    this_period: LatencyHistogram,
    busy_wait: bool,
    calibration: Option<LiveCalibration>,
}

/// A server running on its thread.
pub struct LiveServerHandle {
    stop: Arc<AtomicBool>,
    status: Arc<Mutex<LiveStatus>>,
    thread: Option<JoinHandle<Result<LiveStatus, LiveError>>>,
}

impl LiveServer {
    /// A server feeding `engine` from `source`, sending to `sinks`, recording to `recorder`.
    pub fn new(
        engine: Engine,
        source: Box<dyn TrackerSource>,
        sinks: Vec<Box<dyn FrameSink>>,
        recorder: Option<Recorder>,
    ) -> Self {
        Self {
            engine,
            source,
            sinks,
            recorder,
            status: LiveStatus::default(),
            this_period: LatencyHistogram::default(),
            busy_wait: false,
            calibration: None,
        }
    }

    /// Learns the user's body from the readings with `calibration` (its fits run on their own
    /// thread) and gives the engine each body it fits.
    pub fn with_live_calibration(mut self, calibration: LiveCalibration) -> Self {
        self.calibration = Some(calibration);
        self
    }

    /// Waits for readings by spinning instead of sleeping: the engine's core never idles, so
    /// a frame runs on warm caches and clocks (on the development machine a frame after an
    /// idle wait took twice as long as one after another: docs/live.md, "Latency"), at the
    /// price of one core kept busy.
    pub fn with_busy_wait(mut self, on: bool) -> Self {
        self.busy_wait = on;
        self
    }

    /// Starts the engine thread.
    pub fn start(self) -> Result<LiveServerHandle, LiveError> {
        let stop = Arc::new(AtomicBool::new(false));
        let status = Arc::new(Mutex::new(LiveStatus::default()));
        let (thread_stop, thread_status) = (Arc::clone(&stop), Arc::clone(&status));
        let thread = std::thread::Builder::new()
            .name("tracksuit-live-engine".into())
            .spawn(move || self.run(&thread_stop, &thread_status))
            .map_err(|err| LiveError::Socket {
                what: "starting the engine thread".into(),
                err,
            })?;
        Ok(LiveServerHandle {
            stop,
            status,
            thread: Some(thread),
        })
    }

    /// Runs until `stop` is set or the source finishes (then the delayed tail is flushed);
    /// completes the recording and returns the final status.
    pub fn run(
        mut self,
        stop: &AtomicBool,
        status: &Mutex<LiveStatus>,
    ) -> Result<LiveStatus, LiveError> {
        let mut published = Instant::now();
        let result = self.serve(stop, status, &mut published);
        self.status.finished = true;
        self.publish(status);
        if let Some(recorder) = self.recorder.take() {
            recorder.finish()?;
        }
        result.map(|()| self.status)
    }

    /// The loop: readings in, frames out.
    fn serve(
        &mut self,
        stop: &AtomicBool,
        status: &Mutex<LiveStatus>,
        published: &mut Instant,
    ) -> Result<(), LiveError> {
        while !stop.load(Ordering::Relaxed) {
            let received = self.take_waiting()?;
            if received.is_none() && self.source.is_finished() {
                self.engine.finish();
                self.send_due(None, f64::NEG_INFINITY)?;
                self.finish_calibration(stop);
                return Ok(());
            }
            self.send_due(received, self.source.now_secs())?;
            self.take_fitted_body();
            if published.elapsed() >= STATUS_PERIOD {
                *published = Instant::now();
                self.publish(status);
                self.this_period = LatencyHistogram::default();
            }
        }
        Ok(())
    }

    /// Feeds the engine every arrival waiting (at most [`MAX_ARRIVALS_PER_ROUND`]), waiting
    /// [`WAIT_FOR_READINGS`] for the first; returns when the oldest of them arrived (the
    /// latency of the frames they make due counts from it).
    fn take_waiting(&mut self) -> Result<Option<Instant>, LiveError> {
        let Some(first) = self.wait_for_arrival()? else {
            return Ok(None);
        };
        let oldest = self.take(&first);
        for _ in 1..MAX_ARRIVALS_PER_ROUND {
            match self.source.next(Duration::ZERO)? {
                Some(arrival) => self.take(&arrival),
                None => break,
            };
        }
        Ok(Some(oldest))
    }

    /// The next arrival, waiting at most [`WAIT_FOR_READINGS`] (asleep, or spinning when
    /// busy-waiting).
    fn wait_for_arrival(&mut self) -> Result<Option<Arrival>, LiveError> {
        if !self.busy_wait {
            return self.source.next(WAIT_FOR_READINGS);
        }
        let started = Instant::now();
        loop {
            if let Some(arrival) = self.source.next(Duration::ZERO)? {
                return Ok(Some(arrival));
            }
            if started.elapsed() >= WAIT_FOR_READINGS || self.source.is_finished() {
                return Ok(None);
            }
            std::hint::spin_loop();
        }
    }

    /// Feeds an arrival to the engine (and the recording); returns when it arrived.
    fn take(&mut self, arrival: &Arrival) -> Instant {
        if let Some(recorder) = &mut self.recorder
            && let Err(e) = recorder.record(arrival)
        {
            // The live output matters more than the recording: serve on without it.
            tracing::error!("recording stopped: {e}");
            self.status.recorded_rows = recorder.rows();
            self.status.recording_error = Some(e.to_string());
            self.recorder = None;
        }
        for sample in &arrival.samples {
            self.engine.push(sample);
            if let Some(calibration) = &mut self.calibration {
                calibration.observe(sample);
            }
        }
        arrival.received
    }

    /// Gives the engine the body the live calibration fitted since the last round, if any.
    fn take_fitted_body(&mut self) {
        let fit = self.calibration.as_mut().and_then(LiveCalibration::poll);
        self.use_fitted_body(fit);
    }

    /// At the end of a finished source: the live calibration's last fit, on all the motion.
    fn finish_calibration(&mut self, stop: &AtomicBool) {
        let fit = self.calibration.as_mut().and_then(|c| c.finish(stop));
        self.use_fitted_body(fit);
    }

    fn use_fitted_body(&mut self, fit: Option<tracksuit_engine::CalibrationFit>) {
        let Some(fit) = fit else {
            return;
        };
        if self.status.learned_calibration == Some(fit.calibration) {
            return;
        }
        match self.engine.set_calibration(fit.calibration) {
            Ok(()) => self.status.learned_calibration = Some(fit.calibration),
            Err(e) => tracing::warn!("the body fitted from the motion was refused: {e}"),
        }
    }

    /// Sends every frame due by `now_secs` (only the ready ones when not finite), each
    /// latency counted from `received`.
    fn send_due(&mut self, received: Option<Instant>, now_secs: f64) -> Result<(), LiveError> {
        loop {
            let frame = if now_secs.is_finite() {
                self.engine.poll_until(now_secs)?
            } else {
                self.engine.poll()?
            };
            let Some(frame) = frame else {
                return Ok(());
            };
            self.send(&frame);
            if let Some(received) = received {
                let latency = received.elapsed();
                self.this_period.record(latency);
                self.status.latency_total.record(latency);
            }
        }
    }

    /// One frame to every sink.
    fn send(&mut self, frame: &EngineFrame) {
        for sink in &mut self.sinks {
            if let Err(e) = sink.send(frame, self.engine.skeleton()) {
                self.status.sink_errors += 1;
                tracing::trace!("{}: {e}", sink.name());
            }
        }
        self.status.frames_out += 1;
        let engine_us = f64::from(frame.times.frame_us.max(0.0));
        self.status
            .engine_frame_total
            .record(Duration::from_secs_f64(engine_us / 1e6));
        self.status.trackers = frame.trackers;
        self.status.engine = frame.stats;
    }

    /// Publishes the status.
    fn publish(&mut self, status: &Mutex<LiveStatus>) {
        self.status.source = self.source.stats();
        if let Some(recorder) = &self.recorder {
            self.status.recorded_rows = recorder.rows();
        }
        self.status.latency_last_period = self.this_period.clone();
        self.status.body = self.calibration.as_ref().map(|c| c.status().clone());
        if let Ok(mut shared) = status.lock() {
            *shared = self.status.clone();
        }
    }
}

impl LiveServerHandle {
    /// The newest published status.
    pub fn status(&self) -> LiveStatus {
        self.status.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Whether the thread has ended (the source finished, or it failed).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Asks the thread to stop, waits for it (the recording completed) and returns the final
    /// status, or the error that stopped it.
    pub fn stop(mut self) -> Result<LiveStatus, LiveError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(LiveError::Config("the engine thread panicked".into())),
            None => Ok(self.status()),
        }
    }
}

impl Drop for LiveServerHandle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}
