//! Position and rotation errors against the ground truth.

use glam::Quat;

use tracksuit_math::JointTransform;
use tracksuit_math::rotation::geodesic_angle;

/// Mean over frames and `joints` of the distance between predicted and true joint positions,
/// in centimetres. Frames beyond the shorter sequence are ignored; 0 for no frames.
pub fn mpjpe_cm(
    pred: &[Vec<JointTransform>],
    truth: &[Vec<JointTransform>],
    joints: &[usize],
) -> f64 {
    mean_over(pred, truth, joints, |p, t| {
        f64::from((p.pos_world - t.pos_world).length()) * 100.0
    })
}

/// Mean over frames and `joints` of the distance between predicted and true positions of each
/// joint *relative to* `origin` expressed in `origin`'s frame (e.g. fingertips relative to the
/// wrist), in centimetres.
pub fn relative_position_error_cm(
    pred: &[Vec<JointTransform>],
    truth: &[Vec<JointTransform>],
    joints: &[usize],
    origin: usize,
) -> f64 {
    let mut sum = 0.0;
    let mut count = 0usize;
    for (p, t) in pred.iter().zip(truth) {
        let (Some(po), Some(to)) = (p.get(origin), t.get(origin)) else {
            continue;
        };
        for &j in joints {
            let (Some(pj), Some(tj)) = (p.get(j), t.get(j)) else {
                continue;
            };
            let a = po.rot_world.inverse() * (pj.pos_world - po.pos_world);
            let b = to.rot_world.inverse() * (tj.pos_world - to.pos_world);
            sum += f64::from((a - b).length()) * 100.0;
            count += 1;
        }
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// Mean over frames and `joints` of the geodesic angle between predicted and true *local*
/// rotations, in degrees.
pub fn mpjre_deg(pred: &[Vec<Quat>], truth: &[Vec<Quat>], joints: &[usize]) -> f64 {
    mean_over(pred, truth, joints, |p, t| {
        f64::from(geodesic_angle(*p, *t)).to_degrees()
    })
}

fn mean_over<T>(
    pred: &[Vec<T>],
    truth: &[Vec<T>],
    joints: &[usize],
    error: impl Fn(&T, &T) -> f64,
) -> f64 {
    let mut sum = 0.0;
    let mut count = 0usize;
    for (p, t) in pred.iter().zip(truth) {
        for &j in joints {
            if let (Some(a), Some(b)) = (p.get(j), t.get(j)) {
                sum += error(a, b);
                count += 1;
            }
        }
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn at(x: f32) -> JointTransform {
        JointTransform {
            pos_world: Vec3::new(x, 0.0, 0.0),
            rot_world: Quat::IDENTITY,
        }
    }

    #[test]
    fn mpjpe_is_mean_distance_in_cm() {
        let truth = vec![vec![at(0.0), at(1.0)]; 3];
        let pred = vec![vec![at(0.01), at(1.03)]; 3];
        assert!((mpjpe_cm(&pred, &truth, &[0, 1]) - 2.0).abs() < 1e-4);
        assert!((mpjpe_cm(&pred, &truth, &[1]) - 3.0).abs() < 1e-4);
        assert_eq!(mpjpe_cm(&[], &truth, &[0]), 0.0);
    }

    #[test]
    fn mpjre_is_geodesic_degrees() {
        let truth = vec![vec![Quat::IDENTITY, Quat::from_rotation_x(0.3)]];
        let pred = vec![vec![
            Quat::from_rotation_y(10f32.to_radians()),
            Quat::from_rotation_x(0.3),
        ]];
        assert!((mpjre_deg(&pred, &truth, &[0]) - 10.0).abs() < 1e-2);
        assert!((mpjre_deg(&pred, &truth, &[0, 1]) - 5.0).abs() < 1e-2);
        // q and -q are the same rotation.
        let flipped = vec![vec![-Quat::IDENTITY, Quat::from_rotation_x(0.3)]];
        assert!(mpjre_deg(&flipped, &truth, &[0]) < 1e-2);
    }

    #[test]
    fn relative_error_ignores_the_origin_motion() {
        let origin = |x: f32, yaw: f32| JointTransform {
            pos_world: Vec3::new(x, 0.0, 0.0),
            rot_world: Quat::from_rotation_y(yaw),
        };
        let tip = |o: JointTransform, local: Vec3| JointTransform {
            pos_world: o.transform_point(local),
            rot_world: o.rot_world,
        };
        let (a, b) = (origin(0.0, 0.0), origin(5.0, 1.0));
        let truth = vec![vec![a, tip(a, Vec3::new(0.1, 0.0, 0.0))]];
        let pred = vec![vec![b, tip(b, Vec3::new(0.1, 0.02, 0.0))]];
        assert!((relative_position_error_cm(&pred, &truth, &[1], 0) - 2.0).abs() < 1e-3);
    }
}
