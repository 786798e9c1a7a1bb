//! Foot skating, the paper's eq. 7.

use tracksuit_math::JointTransform;

/// `H` of FS1: feet higher than this do not count (25 cm).
pub const FS_HEIGHT_M: f32 = 0.25;
/// Ground-truth contact for FS2: the foot below this height...
pub const CONTACT_HEIGHT_M: f32 = 0.05;
/// ...and slower than this, horizontally, per frame in the ground truth (1 cm a frame).
pub const CONTACT_SPEED_M_PER_FRAME: f32 = 0.01;

/// FS1 and FS2 in centimetres per frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootSkating {
    /// `mean(v * (2 - 2^(h/H)))` where `h < H` (0 elsewhere), `v` the foot's horizontal speed.
    pub fs1_cm: f64,
    /// `mean(c * v)`, `c` = 1 where the ground truth has the foot in contact.
    pub fs2_cm: f64,
}

/// Foot skating of `frames` for the foot joints `feet` (the paper's eq. 7), averaged over every
/// frame transition and foot; contact labels come from `truth` (same length as `frames`).
/// Heights are the joints' `y` (the floor is y = 0).
pub fn foot_skating(
    frames: &[Vec<JointTransform>],
    truth: &[Vec<JointTransform>],
    feet: &[usize],
) -> FootSkating {
    let (mut fs1, mut fs2, mut count) = (0.0, 0.0, 0usize);
    for (k, w) in frames.windows(2).enumerate() {
        for &f in feet {
            let (Some(a), Some(b)) = (w[0].get(f), w[1].get(f)) else {
                continue;
            };
            let v_cm = f64::from(horizontal(a, b)) * 100.0;
            let h = b.pos_world.y;
            if h < FS_HEIGHT_M {
                fs1 += v_cm * (2.0 - 2f64.powf(f64::from(h / FS_HEIGHT_M)));
            }
            if in_contact(truth, k, f) {
                fs2 += v_cm;
            }
            count += 1;
        }
    }
    let n = count.max(1) as f64;
    FootSkating {
        fs1_cm: fs1 / n,
        fs2_cm: fs2 / n,
    }
}

fn horizontal(a: &JointTransform, b: &JointTransform) -> f32 {
    let d = b.pos_world - a.pos_world;
    d.x.hypot(d.z)
}

/// Ground-truth contact of foot `f` between frames `k` and `k + 1`.
fn in_contact(truth: &[Vec<JointTransform>], k: usize, f: usize) -> bool {
    let (Some(a), Some(b)) = (
        truth.get(k).and_then(|t| t.get(f)),
        truth.get(k + 1).and_then(|t| t.get(f)),
    ) else {
        return false;
    };
    b.pos_world.y < CONTACT_HEIGHT_M && horizontal(a, b) < CONTACT_SPEED_M_PER_FRAME
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn foot(x: f32, y: f32) -> Vec<JointTransform> {
        vec![JointTransform {
            pos_world: Vec3::new(x, y, 0.0),
            rot_world: Quat::IDENTITY,
        }]
    }

    #[test]
    fn sliding_on_the_floor_counts_fully_and_high_feet_not_at_all() {
        let truth = vec![foot(0.0, 0.0), foot(0.0, 0.0)];
        let sliding = vec![foot(0.0, 0.0), foot(0.02, 0.0)];
        let fs = foot_skating(&sliding, &truth, &[0]);
        assert!((fs.fs1_cm - 2.0).abs() < 1e-4, "weight 2 - 2^0 = 1: {fs:?}");
        assert!((fs.fs2_cm - 2.0).abs() < 1e-4);
        let high = vec![foot(0.0, 0.3), foot(0.02, 0.3)];
        assert_eq!(foot_skating(&high, &truth, &[0]).fs1_cm, 0.0);
        let swinging_truth = vec![foot(0.0, 0.1), foot(0.05, 0.1)];
        assert_eq!(
            foot_skating(&sliding, &swinging_truth, &[0]).fs2_cm,
            0.0,
            "no contact in the truth"
        );
    }
}
