//! [`DatasetOptions`]: frame rate, window stride, tracker augmentation, seed.

use tracksuit_features::WINDOW_FRAMES;
use tracksuit_trackers::TrackerNoise;

use crate::{CalibratedBody, DatasetError, ProportionSpread};

/// How an augmented copy of a body clip is perturbed: its virtual trackers and its body's proportions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerAugmentation {
    /// White noise on every reading.
    pub noise: TrackerNoise,
    /// Standard deviation of the per-clip rigid tracker offset, per axis (metres).
    pub offset_sigma_m: f32,
    /// Standard deviation of the per-clip rotation offset, per axis (radians).
    pub offset_sigma_rad: f32,
    /// Random body size and limb lengths per copy.
    pub proportions: ProportionSpread,
}

impl Default for TrackerAugmentation {
    fn default() -> Self {
        Self {
            noise: TrackerNoise::NONE,
            offset_sigma_m: 0.0,
            offset_sigma_rad: 0.0,
            proportions: ProportionSpread::default(),
        }
    }
}

impl TrackerAugmentation {
    /// True when it changes nothing.
    pub fn is_none(&self) -> bool {
        self.noise.pos_sigma_m == 0.0
            && self.noise.rot_sigma_rad == 0.0
            && self.offset_sigma_m == 0.0
            && self.offset_sigma_rad == 0.0
            && self.proportions.is_none()
    }
}

/// How a dataset is built.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetOptions {
    /// Model frame rate (the paper: 30 fps).
    pub fps: f32,
    /// Frames between consecutive windows (1: every window).
    pub stride: usize,
    /// Copies of every body clip, each with fresh offsets and noise (1 without augmentation).
    pub copies: usize,
    /// Add one more copy of every body clip with exact trackers (no noise, no offsets), so a
    /// model trained on noise still sees clean input.
    pub exact_copy: bool,
    /// Tracker perturbation.
    pub augmentation: TrackerAugmentation,
    /// Train for a calibrated engine: every copy (the exact one too) is told, and posed on, the
    /// skeleton a calibration of its body would give ([`CalibratedBody`]); `None`: its own.
    pub calibrated_body: Option<CalibratedBody>,
    /// Seed of every random draw.
    pub seed: u64,
}

impl Default for DatasetOptions {
    fn default() -> Self {
        Self {
            fps: 30.0,
            stride: 1,
            copies: 1,
            exact_copy: false,
            augmentation: TrackerAugmentation::default(),
            calibrated_body: None,
            seed: 0,
        }
    }
}

impl DatasetOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), DatasetError> {
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 1000.0) {
            return Err(DatasetError::Options(format!(
                "fps must be in (0, 1000], got {}",
                self.fps
            )));
        }
        if self.stride == 0 || self.stride > 10 * WINDOW_FRAMES {
            return Err(DatasetError::Options(format!(
                "stride must be 1..={}, got {}",
                10 * WINDOW_FRAMES,
                self.stride
            )));
        }
        if self.copies == 0 || self.copies > 100 {
            return Err(DatasetError::Options(format!(
                "copies must be 1..=100, got {}",
                self.copies
            )));
        }
        let a = &self.augmentation;
        let values = [
            a.noise.pos_sigma_m,
            a.noise.rot_sigma_rad,
            a.offset_sigma_m,
            a.offset_sigma_rad,
        ];
        if values.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(DatasetError::Options(
                "noise and offsets must be finite and non-negative".into(),
            ));
        }
        let p = &a.proportions;
        if [p.height_sigma, p.limb_sigma]
            .iter()
            .any(|v| !v.is_finite() || !(0.0..=0.3).contains(v))
        {
            return Err(DatasetError::Options(format!(
                "height and limb sigmas must be in [0, 0.3], got {} and {}",
                p.height_sigma, p.limb_sigma
            )));
        }
        if let Some(body) = self.calibrated_body
            && !(body.length_sigma_m.is_finite() && (0.0..=0.1).contains(&body.length_sigma_m))
        {
            return Err(DatasetError::Options(format!(
                "the calibrated body's length error must be in [0, 0.1] m, got {}",
                body.length_sigma_m
            )));
        }
        Ok(())
    }
}
