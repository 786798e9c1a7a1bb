//! [`NoiseArgs`]: the tracker noise and offset options shared by `trackers` and `dataset`.

use tracksuit_trackers::TrackerNoise;

use crate::arg_bounds;

/// White noise on every reading, and a random rigid tracker-to-joint offset per tracker
/// (per clip copy for datasets); all standard deviations per axis.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct NoiseArgs {
    /// White position noise per reading and axis, millimetres (standard deviation, 0..=1000).
    #[arg(long, default_value_t = 0.0, value_parser = arg_bounds::spread_mm)]
    pub noise_mm: f32,
    /// White rotation noise per reading and axis, degrees (standard deviation, 0..=180).
    #[arg(long, default_value_t = 0.0, value_parser = arg_bounds::spread_deg)]
    pub noise_deg: f32,
    /// Random rigid tracker-to-joint offset per tracker and axis, millimetres (std, 0..=1000).
    #[arg(long, default_value_t = 0.0, value_parser = arg_bounds::spread_mm)]
    pub offset_mm: f32,
    /// Random rigid rotation offset per tracker and axis, degrees (std, 0..=180).
    #[arg(long, default_value_t = 0.0, value_parser = arg_bounds::spread_deg)]
    pub offset_deg: f32,
}

impl NoiseArgs {
    /// The reading noise in metres and radians.
    pub fn noise(&self) -> TrackerNoise {
        TrackerNoise::new(self.noise_mm * 1e-3, self.noise_deg.to_radians())
    }

    /// The offset spread in metres and radians.
    pub fn offset_sigmas(&self) -> (f32, f32) {
        (self.offset_mm * 1e-3, self.offset_deg.to_radians())
    }
}
