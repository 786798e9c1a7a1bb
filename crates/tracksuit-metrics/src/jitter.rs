//! Jitter: the mean jerk of joint positions.

use tracksuit_math::JointTransform;

/// Mean over frames and `joints` of the jerk magnitude `|p[t+3] - 3p[t+2] + 3p[t+1] - p[t]| * fps^3`,
/// in units of 10^2 m/s^3 (the paper's unit). It grows with the frame rate cubed: compare only
/// at the same rate. 0 for fewer than four frames.
pub fn jitter(frames: &[Vec<JointTransform>], joints: &[usize], fps: f64) -> f64 {
    let mut sum = 0.0;
    let mut count = 0usize;
    for w in frames.windows(4) {
        for &j in joints {
            let p = |k: usize| w[k].get(j).map(|t| t.pos_world.as_dvec3());
            if let (Some(a), Some(b), Some(c), Some(d)) = (p(0), p(1), p(2), p(3)) {
                sum += (d - 3.0 * c + 3.0 * b - a).length() * fps.powi(3);
                count += 1;
            }
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f64 / 100.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn track(f: impl Fn(f32) -> f32, fps: f32, n: usize) -> Vec<Vec<JointTransform>> {
        (0..n)
            .map(|k| {
                vec![JointTransform {
                    pos_world: Vec3::new(f(k as f32 / fps), 0.0, 0.0),
                    rot_world: Quat::IDENTITY,
                }]
            })
            .collect()
    }

    #[test]
    fn constant_acceleration_has_no_jerk_and_a_cubic_has_its_jerk() {
        assert!(
            jitter(&track(|t| 3.0 * t * t, 30.0, 20), &[0], 30.0) < 1e-3,
            "f32 positions: only rounding noise"
        );
        // x = t^3 has jerk 6 m/s^3 = 0.06 x 10^2 m/s^3.
        let j = jitter(&track(|t| t * t * t, 30.0, 20), &[0], 30.0);
        assert!((j - 0.06).abs() < 1e-3, "{j}");
        assert_eq!(jitter(&track(|t| t, 30.0, 3), &[0], 30.0), 0.0);
    }
}
