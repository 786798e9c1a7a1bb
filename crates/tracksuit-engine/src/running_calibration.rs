//! [`RunningCalibration`]: the motion fit kept up to date from a live stream.
//!
//! Offline, `tracksuit convert` fits a whole log at once. Live, the body is learnt while the
//! user moves: a `RunningCalibration` keeps the most recent tracker frames at the model rate
//! (a bounded window), and when enough new motion has come in since the last fit it refits on
//! that window with [`fit_calibration`] on an engine of its own (so the live engine's stream
//! and delay line are never disturbed), for the caller to hand the result to the live engine
//! ([`Engine::set_calibration`] takes effect at once, without reloading the models). Each
//! fit sees only the window, so an early estimate made from little motion does not hold the
//! later ones back; memory stays bounded however long the session runs.

use std::collections::VecDeque;

use tracksuit_trackers::TrackerFrame;

use crate::motion_fit::{BodyPoser, CalibrationFit, FitOptions, fit_calibration_with};
use crate::{CalibrationError, Engine, fit_calibration};

/// Model frames a second (the fit's rate, METHOD.md).
const MODEL_RATE_HZ: f32 = 30.0;
/// The longest window kept (10 min: 18,000 frames, a few MB), whatever is asked.
const MAX_WINDOW_SECS: f32 = 600.0;

/// The recent motion and the latest estimate of a live calibration.
#[derive(Debug, Clone)]
pub struct RunningCalibration {
    frames: VecDeque<TrackerFrame>,
    capacity: usize,
    refit_every: usize,
    min_frames: usize,
    since_fit: usize,
    options: FitOptions,
    latest: Option<CalibrationFit>,
}

impl RunningCalibration {
    /// Keeps the last `window_secs` of frames (at 30 fps), refits every `refit_every_secs` of
    /// new motion once at least `min_secs` are in, each fit with `options`. Times are clamped
    /// to 0..=10 min (a non-finite one counts as 0).
    pub fn new(
        window_secs: f32,
        refit_every_secs: f32,
        min_secs: f32,
        options: FitOptions,
    ) -> Self {
        let frames_of = |secs: f32| {
            let secs = if secs.is_finite() { secs } else { 0.0 };
            (secs.clamp(0.0, MAX_WINDOW_SECS) * MODEL_RATE_HZ).round() as usize
        };
        let capacity = frames_of(window_secs).max(1);
        Self {
            frames: VecDeque::with_capacity(capacity),
            capacity,
            refit_every: frames_of(refit_every_secs).max(1),
            min_frames: frames_of(min_secs).clamp(1, capacity),
            since_fit: 0,
            options,
            latest: None,
        }
    }

    /// One resampled tracker frame at the model rate (e.g. from a
    /// [`Resampler`](tracksuit_trackers::Resampler) at 30 Hz); the oldest falls out of a full
    /// window.
    pub fn observe(&mut self, frame: TrackerFrame) {
        if self.frames.len() == self.capacity {
            self.frames.pop_front();
        }
        self.frames.push_back(frame);
        self.since_fit += 1;
    }

    /// Frames in the window now.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True before the first frame.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Whether the window holds the motion a fit needs and some of it is new since the last
    /// [`take_window`](Self::take_window) (e.g. for a last fit at the end of a stream).
    pub fn has_new_motion(&self) -> bool {
        self.frames.len() >= self.min_frames && self.since_fit > 0
    }

    /// Whether enough motion is in, and enough of it new, for another fit.
    pub fn is_due(&self) -> bool {
        self.frames.len() >= self.min_frames && self.since_fit >= self.refit_every
    }

    /// Refits on the window with `fitter`'s network (an engine of its own: [`fit_calibration`]
    /// leaves it reset with the fit; its base skeleton should be the live engine's). On an
    /// error the previous estimate stays.
    pub fn refit(&mut self, fitter: &mut Engine) -> Result<&CalibrationFit, CalibrationError> {
        self.fit_by(|frames, options| fit_calibration(fitter, frames, options))
    }

    /// [`refit`](Self::refit) with any [`BodyPoser`] on `base`.
    pub fn refit_with(
        &mut self,
        poser: &mut impl BodyPoser,
        base: &tracksuit_math::Skeleton,
    ) -> Result<&CalibrationFit, CalibrationError> {
        self.fit_by(|frames, options| fit_calibration_with(poser, base, frames, options))
    }

    /// The latest estimate, if a fit has run.
    pub fn latest(&self) -> Option<&CalibrationFit> {
        self.latest.as_ref()
    }

    /// The window for a fit run elsewhere (e.g. on a thread of its own, so the live engine
    /// never waits for it); the count of new motion starts again. Hand the fit back with
    /// [`accept`](Self::accept).
    pub fn take_window(&mut self) -> Vec<TrackerFrame> {
        self.since_fit = 0;
        self.frames.iter().copied().collect()
    }

    /// Keeps `fit`, made from a [`take_window`](Self::take_window), as the latest estimate.
    pub fn accept(&mut self, fit: CalibrationFit) -> &CalibrationFit {
        self.latest.insert(fit)
    }

    fn fit_by(
        &mut self,
        fit: impl FnOnce(&[TrackerFrame], &FitOptions) -> Result<CalibrationFit, CalibrationError>,
    ) -> Result<&CalibrationFit, CalibrationError> {
        let frames = self.take_window();
        let fitted = fit(&frames, &self.options)?;
        Ok(self.accept(fitted))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_times_give_a_bounded_window() {
        for secs in [f32::NAN, f32::INFINITY, -5.0, 1e30] {
            let running = RunningCalibration::new(secs, secs, secs, FitOptions::default());
            assert!(
                running.capacity >= 1 && running.capacity <= 18_000,
                "{secs}"
            );
            assert!(running.min_frames >= 1 && running.min_frames <= running.capacity);
            assert!(running.refit_every >= 1 && !running.is_due() && running.is_empty());
        }
    }
}
