//! [`AutoCalibration`]: `convert`'s step that fits the user's body (proportions and tracker
//! offsets) to each log before converting it, from a bounded sample of the log (its first
//! minutes, [`CalibrationSample`]), so memory stays flat on a day-long log and the conversion
//! itself still streams. Every log starts from the character: the result never depends on
//! which worker converts it or on the log converted before.

use std::path::Path;

use tracksuit_engine::{Calibration, CalibrationFit, FitOptions, fit_calibration};
use tracksuit_math::Skeleton;

use crate::{CalibrationSample, ConvertError, Converter, SampleOptions};

/// How logs calibrate themselves.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AutoCalibration {
    /// Which part of the log is read (the first [`SampleOptions::motion_secs`]).
    pub sample: SampleOptions,
    /// The motion fit's settings.
    pub fit: FitOptions,
}

/// What the calibration of one log found.
#[derive(Debug, Clone)]
pub enum CalibrationEstimate {
    /// The fit, now the converter's calibration.
    Fitted {
        /// What the fit found.
        fit: Box<CalibrationFit>,
        /// The calibrated body's height (top of the head above the soles), metres.
        height_m: f32,
        /// Seconds of the log the fit looked at.
        sample_secs: f64,
    },
    /// The fit failed: the character's own body is used, trackers on its joints.
    Failed(String),
}

impl CalibrationEstimate {
    /// One line for the user: the height and the residual, or why it failed.
    pub fn line(&self) -> String {
        match self {
            CalibrationEstimate::Fitted {
                fit,
                height_m,
                sample_secs,
            } => {
                let warnings = match fit.warnings.len() {
                    0 => String::new(),
                    n => format!(", {n} warning(s): {}", fit.warnings[0]),
                };
                format!(
                    "body calibrated from the log's first {sample_secs:.1} s: height {height_m:.2} m, fit residual {:.1} cm RMS{warnings}",
                    fit.residual_rms_cm
                )
            }
            CalibrationEstimate::Failed(why) => format!(
                "no calibration from the log ({why}): the character's proportions, trackers on its joints"
            ),
        }
    }

    /// Every line of the estimate (segments, offsets, residual, warnings).
    pub fn summary_lines(&self, base: &Skeleton) -> Vec<String> {
        match self {
            CalibrationEstimate::Fitted { fit, .. } => fit.summary_lines(base),
            CalibrationEstimate::Failed(_) => vec![self.line()],
        }
    }
}

impl AutoCalibration {
    /// Fits the body to the log at `input` and sets it on `converter` (the character's body
    /// when the fit fails: [`CalibrationEstimate::Failed`]). A log that cannot be read fails
    /// as its conversion would.
    pub fn calibrate(
        &self,
        converter: &mut Converter,
        input: &Path,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<CalibrationEstimate, ConvertError> {
        let sample = CalibrationSample::read(input, &self.sample, cancelled)?;
        converter.set_calibration(Calibration::default())?;
        let base = converter.engine_mut().base_skeleton().clone();
        let missing = sample.missing_roles();
        if !missing.is_empty() {
            let names: Vec<&str> = missing.iter().map(|r| r.name()).collect();
            return Ok(CalibrationEstimate::Failed(format!(
                "no readings of {}",
                names.join(", ")
            )));
        }
        let fitted = fit_calibration(converter.engine_mut(), &sample.motion, &self.fit);
        match fitted {
            Ok(fit) => {
                converter.set_calibration(fit.calibration)?;
                let height_m = fit.calibration.height_m(&base);
                Ok(CalibrationEstimate::Fitted {
                    fit: Box::new(fit),
                    height_m,
                    sample_secs: sample.read_secs.min(self.sample.motion_secs),
                })
            }
            Err(e) => {
                converter.set_calibration(Calibration::default())?;
                Ok(CalibrationEstimate::Failed(e.to_string()))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use tracksuit_engine::FitWarning;

    use super::*;

    #[test]
    fn the_line_gives_the_height_the_residual_and_the_first_warning() {
        let fit = CalibrationFit {
            calibration: Calibration::default(),
            residual_rms_cm: 1.234,
            frames_used: 300,
            iterations: 3,
            warnings: vec![
                FitWarning::TooShort { secs: 4.0 },
                FitWarning::HighResidual { rms_cm: 4.0 },
            ],
        };
        let estimate = CalibrationEstimate::Fitted {
            fit: Box::new(fit),
            height_m: 1.6234,
            sample_secs: 4.0,
        };
        let line = estimate.line();
        assert!(
            line.contains("first 4.0 s: height 1.62 m, fit residual 1.2 cm RMS"),
            "{line}"
        );
        assert!(line.contains("2 warning(s): only 4.0 s"), "{line}");
        let base = tracksuit_math::character::skeleton();
        assert!(estimate.summary_lines(&base).len() > 3);
        let failed = CalibrationEstimate::Failed("no readings of head".into());
        assert!(
            failed.line().contains("no readings of head")
                && failed.line().contains("character's proportions")
        );
    }
}
