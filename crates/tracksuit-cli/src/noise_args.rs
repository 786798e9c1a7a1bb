//! [`NoiseArgs`]: the tracker noise and offset options shared by `trackers` and `dataset`.

use anyhow::Result;

use tracksuit_trackers::TrackerNoise;

/// White noise on every reading, and a random rigid tracker-to-joint offset per tracker
/// (per clip copy for datasets); all standard deviations per axis.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct NoiseArgs {
    /// White position noise per reading and axis, millimetres (standard deviation).
    #[arg(long, default_value_t = 0.0)]
    pub noise_mm: f32,
    /// White rotation noise per reading and axis, degrees (standard deviation).
    #[arg(long, default_value_t = 0.0)]
    pub noise_deg: f32,
    /// Random rigid tracker-to-joint offset per tracker and axis, millimetres (std).
    #[arg(long, default_value_t = 0.0)]
    pub offset_mm: f32,
    /// Random rigid rotation offset per tracker and axis, degrees (std).
    #[arg(long, default_value_t = 0.0)]
    pub offset_deg: f32,
}

impl NoiseArgs {
    /// Fails unless every value is a finite, non-negative number.
    pub fn validate(&self) -> Result<()> {
        let values = [("noise-mm", self.noise_mm), ("noise-deg", self.noise_deg), ("offset-mm", self.offset_mm), ("offset-deg", self.offset_deg)];
        for (name, v) in values {
            anyhow::ensure!(v.is_finite() && v >= 0.0, "--{name} must be a non-negative number, got {v}");
        }
        Ok(())
    }

    /// The reading noise in metres and radians.
    pub fn noise(&self) -> TrackerNoise {
        TrackerNoise::new(self.noise_mm * 1e-3, self.noise_deg.to_radians())
    }

    /// The offset spread in metres and radians.
    pub fn offset_sigmas(&self) -> (f32, f32) {
        (self.offset_mm * 1e-3, self.offset_deg.to_radians())
    }
}
