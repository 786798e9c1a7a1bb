//! [`LiveCalibration`]: the user's body learnt from the live stream while serving, as
//! `tracksuit convert` learns it from a log.
//!
//! The engine thread hands it every reading; it keeps the recent motion at the model rate in a
//! [`RunningCalibration`] window, and whenever a fit is due hands a copy of the window to a
//! thread of its own, which fits the body with a second engine (its own copy of the models) at
//! the lowest scheduling priority, so a fit does not hold up a frame. The engine thread collects
//! each finished fit with [`LiveCalibration::poll`] and gives it to the live engine
//! ([`Engine::set_calibration`]: the stream goes on). Dropping it stops a fit under way within
//! a batch of frames.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TryRecvError};
use std::thread::JoinHandle;
use std::time::Duration;

use tracksuit_engine::{
    CalibrationError, CalibrationFit, Engine, FitOptions, RunningCalibration,
    fit_calibration_unless,
};
use tracksuit_math::Skeleton;
use tracksuit_trackers::{Resampler, TrackerFrame, TrackerSample};

use crate::LiveError;

/// When fits run and on what.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveCalibrationOptions {
    /// Seconds of the most recent motion each fit sees.
    pub window_secs: f32,
    /// Seconds of new motion between fits.
    pub refit_every_secs: f32,
    /// Seconds of motion the first fit waits for.
    pub min_secs: f32,
    /// The fit's settings (the trunk shape among them).
    pub fit: FitOptions,
}

impl LiveCalibrationOptions {
    /// Seconds of motion before the first fit: a fit needs `min_secs` in the window and
    /// `refit_every_secs` of new motion.
    pub fn first_fit_secs(&self) -> f32 {
        self.min_secs.max(self.refit_every_secs)
    }
}

impl Default for LiveCalibrationOptions {
    /// The last two minutes, refitted every 30 s of new motion (so the first fit comes after
    /// 30 s).
    fn default() -> Self {
        Self {
            window_secs: 120.0,
            refit_every_secs: 30.0,
            min_secs: 20.0,
            fit: FitOptions::default(),
        }
    }
}

/// Where the learning stands, for the status line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LiveBodyStatus {
    /// Seconds of motion in the window.
    pub motion_secs: f32,
    /// Seconds of motion the first fit waits for.
    pub first_fit_secs: f32,
    /// Whether a fit is running now.
    pub fitting: bool,
    /// Fits that finished and were taken.
    pub fits: u32,
    /// Seconds of motion the newest fit taken was made from.
    pub fitted_motion_secs: Option<f32>,
    /// The newest fit's body height (top of the head above the soles), metres.
    pub height_m: Option<f32>,
    /// The newest fit's residual, centimetres RMS.
    pub residual_cm: Option<f32>,
    /// The newest fit's warnings.
    pub warnings: Vec<String>,
    /// Why the newest fit failed, if it did (the body stays as it was).
    pub last_error: Option<String>,
}

/// The body learnt from the live stream, fitted on a thread of its own.
pub struct LiveCalibration {
    /// The skeleton the calibrations apply to (the fitter's and the live engine's base).
    base: Skeleton,
    /// The readings resampled at the fitter's model rate.
    resampler: Resampler,
    running: RunningCalibration,
    /// Windows to fit (`None` once stopping).
    requests: Option<SyncSender<Vec<TrackerFrame>>>,
    results: Receiver<Result<CalibrationFit, CalibrationError>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    status: LiveBodyStatus,
    /// Seconds of motion in the window the running fit was handed.
    fitting_motion_secs: f32,
}

impl LiveCalibration {
    /// Starts the fitting thread with `fitter`, an engine of its own on the live engine's
    /// base skeleton and body model.
    pub fn start(fitter: Engine, options: LiveCalibrationOptions) -> Result<Self, LiveError> {
        let first_fit_secs = options.first_fit_secs();
        let resampler = Resampler::new(fitter.config().model_rate_hz)
            .map_err(|e| LiveError::Config(format!("live calibration: {e}")))?;
        let fit_options = options.fit.clone();
        let running = RunningCalibration::new(
            options.window_secs,
            options.refit_every_secs,
            options.min_secs,
            options.fit,
        );
        let (requests, windows) = mpsc::sync_channel::<Vec<TrackerFrame>>(1);
        let (fits, results) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let base = fitter.base_skeleton().clone();
        let thread_stop = Arc::clone(&stop);
        let thread = std::thread::Builder::new()
            .name("tracksuit-live-calibration".into())
            .spawn(move || fit_windows(fitter, &fit_options, &windows, &fits, &thread_stop))
            .map_err(|err| LiveError::Socket {
                what: "starting the live calibration thread".into(),
                err,
            })?;
        Ok(Self {
            base,
            resampler,
            running,
            requests: Some(requests),
            results,
            stop,
            thread: Some(thread),
            status: LiveBodyStatus {
                first_fit_secs,
                ..LiveBodyStatus::default()
            },
            fitting_motion_secs: 0.0,
        })
    }

    /// One reading; hands the window to the fitting thread when a fit is due and none runs.
    pub fn observe(&mut self, sample: &TrackerSample) {
        self.resampler.push(sample);
        self.observe_ready_frames();
        if !self.status.fitting && self.running.is_due() {
            self.send_window();
        }
    }

    /// A fit that finished since the last call, if one did (kept as the latest estimate).
    pub fn poll(&mut self) -> Option<CalibrationFit> {
        match self.results.try_recv() {
            Ok(result) => self.take(result),
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => None,
        }
    }

    /// At the end of a stream that finished (a replay): waits for the fit under way, then
    /// fits the window once more if motion came in since it was taken, so the last fit sees
    /// the end of the stream; `stop` set meanwhile stops the fit and the waiting. Returns the
    /// newest fit taken by then, if any.
    pub fn finish(&mut self, stop: &AtomicBool) -> Option<CalibrationFit> {
        self.resampler.finish();
        self.observe_ready_frames();
        self.wait_for_fit(stop);
        if !self.status.fitting && self.running.has_new_motion() {
            self.send_window();
            self.wait_for_fit(stop);
        }
        self.running.latest().cloned()
    }

    /// Moves the resampler's finished frames into the window.
    fn observe_ready_frames(&mut self) {
        for frame in self.resampler.drain_frames() {
            self.running.observe(frame);
        }
        self.status.motion_secs = (self.running.len() as f64 / self.resampler.rate_hz()) as f32;
    }

    /// Hands the window to the fitting thread (no fit is under way: its one slot is free).
    fn send_window(&mut self) {
        if let Some(requests) = &self.requests
            && requests.try_send(self.running.take_window()).is_ok()
        {
            self.status.fitting = true;
            self.fitting_motion_secs = self.status.motion_secs;
        }
    }

    /// Takes the result of the fit under way, waiting for it unless `stop` is set (then the
    /// fit is stopped).
    fn wait_for_fit(&mut self, stop: &AtomicBool) {
        while self.status.fitting {
            if stop.load(Ordering::Relaxed) {
                self.stop.store(true, Ordering::Relaxed);
                return;
            }
            match self.results.recv_timeout(Duration::from_millis(20)) {
                Ok(result) => {
                    self.take(result);
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return,
            }
        }
    }

    /// Takes a finished fit's result.
    fn take(&mut self, result: Result<CalibrationFit, CalibrationError>) -> Option<CalibrationFit> {
        self.status.fitting = false;
        match result {
            Ok(fit) => {
                self.status.fits += 1;
                self.status.fitted_motion_secs = Some(self.fitting_motion_secs);
                self.status.height_m = Some(fit.calibration.height_m(&self.base));
                self.status.residual_cm = Some(fit.residual_rms_cm);
                self.status.warnings = fit.warnings.iter().map(ToString::to_string).collect();
                self.status.last_error = None;
                Some(self.running.accept(fit).clone())
            }
            Err(e) => {
                self.status.last_error = Some(e.to_string());
                None
            }
        }
    }

    /// Where the learning stands.
    pub fn status(&self) -> &LiveBodyStatus {
        &self.status
    }
}

impl Drop for LiveCalibration {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        self.requests = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The fitting thread: each window in, its fit out, until the requests end or `stop` is set.
fn fit_windows(
    mut fitter: Engine,
    options: &FitOptions,
    windows: &Receiver<Vec<TrackerFrame>>,
    fits: &mpsc::Sender<Result<CalibrationFit, CalibrationError>>,
    stop: &AtomicBool,
) {
    lowest_priority();
    while let Ok(window) = windows.recv() {
        let fit = fit_calibration_unless(&mut fitter, &window, options, &|| {
            stop.load(Ordering::Relaxed)
        });
        if matches!(fit, Err(CalibrationError::Cancelled)) || fits.send(fit).is_err() {
            return;
        }
    }
}

/// Puts the calling thread at the lowest scheduling priority, so a fit takes only the time the
/// live engine and the receiving thread leave. On Linux: the idle policy (`SCHED_IDLE`: any
/// other thread that wakes takes the core at once), else nice 19; a thread's policy and nice
/// value are its own. Elsewhere the fit runs at the normal priority.
fn lowest_priority() {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: both calls take plain values and a pointer to a live local; `pid` 0 names
        // the calling thread. A failure only leaves the priority as it was.
        let idle = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &raw const param) };
        if idle != 0 && unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, 19) } != 0 {
            tracing::debug!(
                "the live calibration thread keeps its priority: {}",
                std::io::Error::last_os_error()
            );
        }
    }
}
