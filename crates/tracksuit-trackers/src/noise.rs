//! White Gaussian noise on tracker poses, for data augmentation.

use glam::{Quat, Vec3};
use rand::Rng;
use rand_distr::StandardNormal;

use crate::TrackerPose;

/// White Gaussian tracker noise: per-axis position noise and a random
/// axis-angle rotation error, independent per call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerNoise {
    /// Standard deviation of the position error per world axis, metres.
    pub pos_sigma_m: f32,
    /// Standard deviation of each component of the rotation-error vector, radians.
    pub rot_sigma_rad: f32,
}

impl TrackerNoise {
    /// No noise at all.
    pub const NONE: TrackerNoise = TrackerNoise {
        pos_sigma_m: 0.0,
        rot_sigma_rad: 0.0,
    };

    /// Noise with the given position and rotation standard deviations.
    pub fn new(pos_sigma_m: f32, rot_sigma_rad: f32) -> Self {
        Self {
            pos_sigma_m,
            rot_sigma_rad,
        }
    }

    /// Returns `pose` with noise added: `pos + N(0, pos_sigma)³` and
    /// `delta * rot`, where `delta` is the rotation by a scaled-axis vector
    /// drawn from `N(0, rot_sigma)³` (world frame).
    pub fn apply(&self, pose: TrackerPose, rng: &mut impl Rng) -> TrackerPose {
        let pos_noise_m = gaussian_vec3(rng, self.pos_sigma_m);
        let delta = Quat::from_scaled_axis(gaussian_vec3(rng, self.rot_sigma_rad));
        TrackerPose {
            pos_world: pose.pos_world + pos_noise_m,
            rot_world: (delta * pose.rot_world).normalize(),
        }
    }
}

/// A vector with independent `N(0, sigma)` components.
pub(crate) fn gaussian_vec3(rng: &mut impl Rng, sigma: f32) -> Vec3 {
    let mut draw = || {
        let unit: f32 = rng.sample(StandardNormal);
        unit * sigma
    };
    Vec3::new(draw(), draw(), draw())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    const DRAWS: usize = 20_000;

    fn mean_and_std(values: &[f32]) -> (f64, f64) {
        let n = values.len() as f64;
        let mean = values.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
        let var = values
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0);
        (mean, var.sqrt())
    }

    fn check_axis(values: &[f32], sigma: f32) {
        let (mean, std) = mean_and_std(values);
        let sigma = f64::from(sigma);
        assert!(mean.abs() < 0.05 * sigma, "mean {mean} vs sigma {sigma}");
        assert!(
            (std / sigma - 1.0).abs() < 0.1,
            "std {std} vs sigma {sigma}"
        );
    }

    #[test]
    fn position_and_rotation_noise_have_requested_sigma() {
        let mut rng = StdRng::seed_from_u64(7);
        let noise = TrackerNoise::new(0.01, 0.05);
        let base = TrackerPose::new(Vec3::new(0.3, 1.6, -0.2), Quat::from_rotation_y(1.0));
        let mut pos = [Vec::new(), Vec::new(), Vec::new()];
        let mut rot = [Vec::new(), Vec::new(), Vec::new()];
        for _ in 0..DRAWS {
            let noisy = noise.apply(base, &mut rng);
            let dp = noisy.pos_world - base.pos_world;
            let dr = (noisy.rot_world * base.rot_world.inverse()).to_scaled_axis();
            for axis in 0..3 {
                pos[axis].push(dp[axis]);
                rot[axis].push(dr[axis]);
            }
        }
        for axis in 0..3 {
            check_axis(&pos[axis], noise.pos_sigma_m);
            check_axis(&rot[axis], noise.rot_sigma_rad);
        }
    }

    #[test]
    fn zero_noise_is_identity() {
        let mut rng = StdRng::seed_from_u64(1);
        let base = TrackerPose::new(Vec3::new(1.0, 2.0, 3.0), Quat::from_rotation_x(0.5));
        let out = TrackerNoise::NONE.apply(base, &mut rng);
        assert_eq!(out.pos_world, base.pos_world);
        assert!(out.rot_world.dot(base.rot_world) > 1.0 - 1e-6);
    }
}
