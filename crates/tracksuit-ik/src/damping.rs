//! The knee damping of METHOD.md ("IK pass against foot skating", eq. 4-6, Kovar et al. 2002).
//!
//! Angles are the knee's **interior** angle in radians: `pi` is a straight leg, smaller is more
//! bent. With `rho = 130 degrees` and `t = (x - rho) / (pi - rho)` the weight is
//!
//! ```text
//! f(x) = 1                              x < rho
//! f(x) = alpha'(t) = 2t^3 - 3t^2 + 1    rho <= x <= pi   (0 beyond pi)
//! alpha(t) = t^3 (0.5 t - 1) + t        (eq. 6, the integral of alpha' from 0)
//! ```
//!
//! and the damped angle is `theta = theta0 + integral_{theta0}^{theta0 + dtheta} f(x) dx` (eq. 4),
//! in closed form through the antiderivative `F(x) = x` below `rho`,
//! `F(x) = rho + (pi - rho) alpha(t)` above. The paper prints `f = alpha(t)` above `rho`, which
//! would jump from 1 to 0 at the threshold; we read it as `alpha'(t)` (METHOD.md).
//!
//! Consequences, all tested below: a knee that starts at or below `rho` never passes
//! [`KNEE_DAMPED_MAX_ANGLE`] = `rho + 0.5 (pi - rho)` = 155 degrees however far the IK asks it
//! to straighten. A knee that *starts* above `rho` can end above 155 degrees: eq. 4 integrates
//! from `theta0` itself, so from `theta0 = 155` degrees the limit is about 159.7 degrees
//! ([`damped_angle_limit`] gives the exact figure). Bending (`dtheta < 0`) is the same integral
//! backwards: undamped below `rho`, damped above it. [`KneeDamping::StraighteningOnly`] is the
//! variant that never damps bending.

use std::f32::consts::PI;

/// The threshold `rho` of eq. 5: 130 degrees, in radians.
pub const KNEE_DAMPING_THRESHOLD: f32 = 130.0 * PI / 180.0;

/// `rho + 0.5 (pi - rho)` = 155 degrees: the straightest a knee starting at or below `rho`
/// can be damped to.
pub const KNEE_DAMPED_MAX_ANGLE: f32 = KNEE_DAMPING_THRESHOLD + 0.5 * DAMPED_SPAN;

/// `pi - rho`: the width of the damped band.
const DAMPED_SPAN: f32 = PI - KNEE_DAMPING_THRESHOLD;

/// How a two-bone solve treats the change of the mid joint's interior angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KneeDamping {
    /// Plain two-bone IK: the interior angle goes wherever the target asks.
    #[default]
    Off,
    /// Eq. 4 as written, both directions: straightening and bending are damped above `rho`.
    Integral,
    /// Eq. 4 when the joint straightens; bending is never damped (the foot can always come
    /// closer, which matters when the network's knee is nearly straight).
    StraighteningOnly,
}

impl KneeDamping {
    /// The interior angle to use when the joint is at `theta0_rad` and the plain solution asks
    /// for `theta_plain_rad`.
    pub fn apply(self, theta0_rad: f32, theta_plain_rad: f32) -> f32 {
        match self {
            Self::Off => theta_plain_rad,
            Self::Integral => damped_knee_angle(theta0_rad, theta_plain_rad - theta0_rad),
            Self::StraighteningOnly if theta_plain_rad > theta0_rad => {
                damped_knee_angle(theta0_rad, theta_plain_rad - theta0_rad)
            }
            Self::StraighteningOnly => theta_plain_rad,
        }
    }
}

/// The weight `f(x)` of eq. 5 at the interior angle `interior_angle_rad` (our reading:
/// `alpha'(t)` above the threshold). 1 below 130 degrees, falling smoothly to 0 at 180 degrees,
/// 0 beyond; 0 for a non-finite angle.
pub fn damping_weight(interior_angle_rad: f32) -> f32 {
    let x = interior_angle_rad;
    if x.is_nan() {
        return 0.0;
    }
    if x < KNEE_DAMPING_THRESHOLD {
        return 1.0;
    }
    if x >= PI {
        return 0.0;
    }
    let t = (x - KNEE_DAMPING_THRESHOLD) / DAMPED_SPAN;
    (2.0 * t - 3.0) * t * t + 1.0
}

/// `alpha(t) = t^3 (0.5 t - 1) + t` (eq. 6).
fn alpha(t: f32) -> f32 {
    t * t * t * (0.5 * t - 1.0) + t
}

/// The antiderivative `F(x)` of the weight, with `F(x) = x` below the threshold.
fn weight_antiderivative(x: f32) -> f32 {
    if x <= KNEE_DAMPING_THRESHOLD {
        x
    } else if x >= PI {
        KNEE_DAMPED_MAX_ANGLE
    } else {
        KNEE_DAMPING_THRESHOLD + DAMPED_SPAN * alpha((x - KNEE_DAMPING_THRESHOLD) / DAMPED_SPAN)
    }
}

/// The damped knee angle of eq. 4: `theta0 + integral_{theta0}^{theta0 + dtheta} f(x) dx`.
///
/// `theta0_rad` is the current interior angle (clamped to `[0, pi]`), `dtheta_rad` the change
/// the plain solution asks for, of either sign. The result lies in `[0, pi]` and between
/// `theta0` and `theta0 + dtheta`. A non-finite `dtheta` counts as 0; a non-finite `theta0`
/// gives `pi` when it is `+inf` and 0 otherwise.
pub fn damped_knee_angle(theta0_rad: f32, dtheta_rad: f32) -> f32 {
    let theta0 = if theta0_rad.is_nan() {
        0.0
    } else {
        theta0_rad.clamp(0.0, PI)
    };
    let dtheta = if dtheta_rad.is_finite() {
        dtheta_rad
    } else {
        0.0
    };
    let theta1 = (theta0 + dtheta).clamp(0.0, PI);
    let theta = theta0 + weight_antiderivative(theta1) - weight_antiderivative(theta0);
    theta.clamp(0.0, PI)
}

/// The straightest angle eq. 4 can reach from `theta0_rad` (asking for any straightening):
/// [`KNEE_DAMPED_MAX_ANGLE`] from at or below the threshold, more from above it.
pub fn damped_angle_limit(theta0_rad: f32) -> f32 {
    damped_knee_angle(theta0_rad, PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f32 = PI / 180.0;

    /// Midpoint-rule integral of the weight in f64, the independent check of the closed form.
    fn numeric_integral(from: f32, to: f32) -> f64 {
        let n = 20_000;
        let (a, b) = (from as f64, to as f64);
        let h = (b - a) / n as f64;
        (0..n)
            .map(|i| damping_weight((a + (i as f64 + 0.5) * h) as f32) as f64 * h)
            .sum()
    }

    #[test]
    fn weight_is_one_below_threshold() {
        for i in 0..1300 {
            assert_eq!(damping_weight(i as f32 * 0.1 * DEG), 1.0);
        }
        assert_eq!(damping_weight(-1.0), 1.0);
        assert_eq!(damping_weight(KNEE_DAMPING_THRESHOLD - 1e-6), 1.0);
    }

    #[test]
    fn weight_is_continuous_at_threshold_and_zero_at_straight() {
        assert!((damping_weight(KNEE_DAMPING_THRESHOLD) - 1.0).abs() < 1e-6);
        assert!((damping_weight(KNEE_DAMPING_THRESHOLD + 1e-4) - 1.0).abs() < 1e-4);
        assert_eq!(damping_weight(PI), 0.0);
        assert!(damping_weight(PI - 1e-4) < 1e-6);
        assert_eq!(damping_weight(4.0), 0.0);
        assert_eq!(damping_weight(f32::NAN), 0.0);
    }

    #[test]
    fn weight_is_smooth_at_both_ends_and_decreasing() {
        let h = 1e-3;
        let slope_rho = (damping_weight(KNEE_DAMPING_THRESHOLD + h) - 1.0) / h;
        let slope_pi = (0.0 - damping_weight(PI - h)) / h;
        assert!(slope_rho.abs() < 0.01, "slope at rho {slope_rho}");
        assert!(slope_pi.abs() < 0.01, "slope at pi {slope_pi}");
        let mut last = 1.0;
        for i in 0..=500 {
            let w = damping_weight(KNEE_DAMPING_THRESHOLD + DAMPED_SPAN * i as f32 / 500.0);
            assert!(w <= last + 1e-6 && (0.0..=1.0).contains(&w));
            last = w;
        }
    }

    #[test]
    fn closed_form_matches_numeric_integration() {
        let starts = [
            0.0, 60.0, 120.0, 129.0, 130.0, 135.0, 150.0, 155.0, 170.0, 179.0, 180.0,
        ];
        let changes = [
            -180.0, -60.0, -20.0, -3.0, 0.0, 2.0, 10.0, 25.0, 50.0, 90.0, 180.0,
        ];
        for &s in &starts {
            for &c in &changes {
                let (theta0, dtheta) = (s * DEG, c * DEG);
                let to = (theta0 + dtheta).clamp(0.0, PI);
                let expected = (theta0 as f64 + numeric_integral(theta0, to)).clamp(0.0, PI as f64);
                let got = damped_knee_angle(theta0, dtheta) as f64;
                assert!(
                    (got - expected).abs() < 1e-5,
                    "theta0 {s} dtheta {c}: {got} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn never_passes_155_degrees_from_at_or_below_threshold() {
        assert!((KNEE_DAMPED_MAX_ANGLE / DEG - 155.0).abs() < 1e-4);
        for i in 0..=130 {
            for j in 0..=180 {
                let theta = damped_knee_angle(i as f32 * DEG, j as f32 * DEG);
                assert!(
                    theta <= KNEE_DAMPED_MAX_ANGLE + 1e-6,
                    "{i} + {j} -> {}",
                    theta / DEG
                );
            }
        }
        assert!((damped_angle_limit(KNEE_DAMPING_THRESHOLD) - KNEE_DAMPED_MAX_ANGLE).abs() < 1e-6);
    }

    /// From above `rho` eq. 4 integrates from `theta0` itself: the limit is
    /// `155 + (pi - rho) t0^3 (1 - t0 / 2)` degrees, never straight.
    #[test]
    fn above_threshold_the_limit_follows_the_start() {
        for i in 131..=179 {
            let theta0 = i as f32 * DEG;
            let t0 = (theta0 - KNEE_DAMPING_THRESHOLD) / DAMPED_SPAN;
            let expected = KNEE_DAMPED_MAX_ANGLE + DAMPED_SPAN * t0.powi(3) * (1.0 - 0.5 * t0);
            let limit = damped_angle_limit(theta0);
            assert!(
                (limit - expected).abs() < 1e-5,
                "{i}: {limit} vs {expected}"
            );
            assert!(limit < PI && limit >= theta0);
        }
        let from_155 = damped_angle_limit(155.0 * DEG) / DEG;
        assert!((from_155 - 159.6875).abs() < 1e-3, "{from_155}");
    }

    #[test]
    fn monotone_in_dtheta_and_between_start_and_goal() {
        for s in [0.0, 90.0, 129.0, 131.0, 150.0, 170.0] {
            let theta0 = s * DEG;
            let mut last = -1.0;
            for j in -360..=360 {
                let dtheta = j as f32 * 0.5 * DEG;
                let theta = damped_knee_angle(theta0, dtheta);
                assert!(theta >= last - 1e-6, "not monotone at {s} {j}");
                let goal = (theta0 + dtheta).clamp(0.0, PI);
                assert!(theta >= theta0.min(goal) - 1e-6 && theta <= theta0.max(goal) + 1e-6);
                last = theta;
            }
        }
    }

    #[test]
    fn undamped_below_threshold() {
        for (s, c) in [
            (10.0, 50.0),
            (100.0, 29.0),
            (129.0, -60.0),
            (90.0, -90.0),
            (45.0, 0.0),
        ] {
            let (theta0, dtheta) = (s * DEG, c * DEG);
            assert!((damped_knee_angle(theta0, dtheta) - (theta0 + dtheta)).abs() < 1e-6);
        }
        // Bending back from above rho to below: the damped band is crossed, the rest is linear.
        let theta = damped_knee_angle(150.0 * DEG, -40.0 * DEG);
        let expected = 150.0 * DEG - (weight_antiderivative(150.0 * DEG) - 110.0 * DEG);
        assert!((theta - expected).abs() < 1e-6);
    }

    #[test]
    fn clamps_and_survives_bad_input() {
        assert_eq!(damped_knee_angle(-1.0, -1.0), 0.0);
        assert!(damped_knee_angle(4.0, 1.0) <= PI);
        assert_eq!(damped_knee_angle(1.0, f32::NAN), 1.0);
        assert_eq!(damped_knee_angle(f32::NAN, 1.0), 1.0);
        assert_eq!(damped_knee_angle(f32::INFINITY, 1.0), PI);
        assert!(damped_knee_angle(1.0, f32::INFINITY).is_finite());
    }

    #[test]
    fn damping_modes() {
        let (theta0, plain) = (170.0 * DEG, 150.0 * DEG);
        assert_eq!(KneeDamping::Off.apply(theta0, plain), plain);
        assert_eq!(KneeDamping::StraighteningOnly.apply(theta0, plain), plain);
        assert!((KneeDamping::Integral.apply(theta0, plain) / DEG - 162.8).abs() < 0.1);
        let straighten = KneeDamping::StraighteningOnly.apply(100.0 * DEG, PI);
        assert!((straighten - KNEE_DAMPED_MAX_ANGLE).abs() < 1e-6);
    }
}
