//! [`TrackerCondition`]: how the virtual trackers of an evaluation deviate from the joints.

use rand::Rng;

use tracksuit_mocap::virtual_trackers::VirtualTrackerOptions;
use tracksuit_trackers::{TrackerNoise, TrackerOffset, TrackerRole};

/// The tracker condition of an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackerCondition {
    /// Trackers exactly at the joints.
    Exact,
    /// Every reading with white Gaussian noise of 5 mm per axis and 1 degree per axis, plus a
    /// per-clip constant rigid offset in the joint's frame of 1 cm per axis and 3 degrees per
    /// axis (standard deviations): an imperfect calibration.
    Noisy,
}

/// Noise of the `noisy` condition: 5 mm and 1 degree per axis.
pub const NOISY_NOISE: TrackerNoise = TrackerNoise {
    pos_sigma_m: 0.005,
    rot_sigma_rad: 1.0 * std::f32::consts::PI / 180.0,
};
/// Per-clip offset of the `noisy` condition: 1 cm per axis.
pub const NOISY_OFFSET_M: f32 = 0.01;
/// Per-clip rotation offset of the `noisy` condition: 3 degrees per axis.
pub const NOISY_OFFSET_RAD: f32 = 3.0 * std::f32::consts::PI / 180.0;

impl TrackerCondition {
    /// Parses `exact` or `noisy`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "exact" => Some(Self::Exact),
            "noisy" => Some(Self::Noisy),
            _ => None,
        }
    }

    /// `exact` or `noisy`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Noisy => "noisy",
        }
    }

    /// Virtual tracker options of one clip (offsets drawn from `rng`).
    pub fn options(self, rng: &mut impl Rng) -> VirtualTrackerOptions {
        match self {
            Self::Exact => VirtualTrackerOptions::default(),
            Self::Noisy => VirtualTrackerOptions {
                offsets: Some(std::array::from_fn::<_, { TrackerRole::COUNT }, _>(|_| {
                    TrackerOffset::random(NOISY_OFFSET_M, NOISY_OFFSET_RAD, rng)
                })),
                noise: Some(NOISY_NOISE),
            },
        }
    }
}
