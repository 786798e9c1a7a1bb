//! [`fit_calibration`]: the motion fit through the shipped engine (its body network poses the
//! frames), and the [`BodyPoser`] it uses.

use glam::Quat;
use tracksuit_trackers::TrackerFrame;

use crate::motion_fit::{BodyPoser, CalibrationFit, FitOptions, fit_calibration_with};
use crate::{Calibration, CalibrationError, Engine, EngineConfig, EngineError, TrackerStatus};

/// Frames handed to the engine per batch while posing.
const POSE_BATCH_FRAMES: usize = 256;

/// Calibrates the body and the tracker offsets from ordinary motion: `frames` are the
/// resampled tracker frames at the engine's model rate (30 fps), e.g. a whole log.
///
/// The engine poses the frames with foot, wrist and reach IK, the filter and the hands off and delay
/// 1 (so each pose is the network's own for that frame), and is then left with its own
/// settings, the *fitted* calibration and a fresh stream (`reset`). On an error it keeps its
/// settings and its calibration from before.
pub fn fit_calibration(
    engine: &mut Engine,
    frames: &[TrackerFrame],
    options: &FitOptions,
) -> Result<CalibrationFit, CalibrationError> {
    fit_calibration_unless(engine, frames, options, &|| false)
}

/// [`fit_calibration`] that gives up with [`CalibrationError::Cancelled`] (the engine as
/// after any error) once `cancelled` says so; it is asked before every batch of
/// 256 frames posed, e.g. so a live session stops without waiting for a fit.
pub fn fit_calibration_unless(
    engine: &mut Engine,
    frames: &[TrackerFrame],
    options: &FitOptions,
    cancelled: &dyn Fn() -> bool,
) -> Result<CalibrationFit, CalibrationError> {
    let config = engine.config().clone();
    let calibration = *engine.calibration();
    let base = engine.base_skeleton().clone();
    let fitting = EngineConfig {
        delay: 1,
        hands: false,
        filter: false,
        foot_ik: false,
        foot_lock: false,
        wrist_ik: false,
        reach_ik: false,
        ..config.clone()
    };
    let fit = engine
        .set_config(fitting)
        .map_err(engine_error)
        .and_then(|()| {
            fit_calibration_with(
                &mut EnginePoser { engine, cancelled },
                &base,
                frames,
                options,
            )
        });
    let chosen = fit.as_ref().map_or(calibration, |f| f.calibration);
    engine.set_config(config).map_err(engine_error)?;
    engine.set_calibration(chosen).map_err(engine_error)?;
    engine.reset().map_err(engine_error)?;
    fit
}

/// Poses frames with the engine's network (its settings chosen by [`fit_calibration`]).
struct EnginePoser<'a> {
    engine: &'a mut Engine,
    cancelled: &'a dyn Fn() -> bool,
}

impl BodyPoser for EnginePoser<'_> {
    fn pose(
        &mut self,
        calibration: &Calibration,
        frames: &[TrackerFrame],
    ) -> Result<Vec<Option<Vec<Quat>>>, CalibrationError> {
        self.engine
            .set_calibration(*calibration)
            .and_then(|()| self.engine.reset())
            .map_err(engine_error)?;
        let mut out: Vec<Option<Vec<Quat>>> = vec![None; frames.len()];
        let Some(first) = frames.first() else {
            return Ok(out);
        };
        let rate_hz = self.engine.config().model_rate_hz;
        for batch in frames.chunks(POSE_BATCH_FRAMES) {
            if (self.cancelled)() {
                return Err(CalibrationError::Cancelled);
            }
            let posed = self.engine.process_batch(batch).map_err(engine_error)?;
            for result in posed {
                // The pose shown belongs to the frame `delay - 1` frames back.
                let at = ((result.shown_time_secs - first.time_secs) * rate_hz).round();
                let fresh = result.trackers.iter().all(|s| *s == TrackerStatus::Ok);
                let slot = (at >= 0.0).then(|| out.get_mut(at as usize)).flatten();
                if let (Some(slot), true) = (slot, fresh) {
                    *slot = Some(result.joints_world.iter().map(|t| t.rot_world).collect());
                }
            }
        }
        Ok(out)
    }
}

fn engine_error(error: EngineError) -> CalibrationError {
    CalibrationError::Engine(error.to_string())
}
