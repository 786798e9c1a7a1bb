//! [`swing_shoulder_to_reach`]: the shoulder (clavicle) joint swung just enough that the arm
//! reaches a wrist target beyond its length, before the arm IK. A trunk posed a few centimetres
//! off (a network's estimate, or a trunk bent to meet the head tracker) would otherwise leave
//! a straight arm short of its tracker; the swing is bounded, so a tracker out of any reach
//! does not wrench the shoulder.

use glam::{Quat, Vec3};
use tracksuit_math::{JointTransform, Pose, Skeleton};

use crate::LimbChain;

/// The most the shoulder swings (20 degrees: a shrug or a reach forward).
pub const MAX_SHOULDER_SWING_RAD: f32 = 20.0 * std::f32::consts::PI / 180.0;
/// Bisection steps on the swing angle (2^-16 of the largest swing: far below a millimetre).
const STEPS: usize = 16;

/// Swings the parent of `arm.root` (the shoulder joint) of `pose`, whose forward kinematics is
/// `fk`, toward `target_world` until the arm can reach it, by at most
/// [`MAX_SHOULDER_SWING_RAD`]; returns the swing in radians (0 when the arm already reaches,
/// the arm has no parent joint, or the input is not finite). `fk` is not updated.
pub fn swing_shoulder_to_reach(
    skeleton: &Skeleton,
    pose: &mut Pose,
    fk: &[JointTransform],
    arm: &LimbChain,
    target_world: Vec3,
) -> f32 {
    let Some(shoulder) = skeleton.parents().get(arm.root).copied().flatten() else {
        return 0.0;
    };
    let (Some(shoulder_world), Some(root_world)) = (fk.get(shoulder), fk.get(arm.root)) else {
        return 0.0;
    };
    if !target_world.is_finite() || !pose.is_finite() {
        return 0.0;
    }
    let reach_m = arm.reach_m(skeleton);
    let pivot = shoulder_world.pos_world;
    let clavicle = root_world.pos_world - pivot;
    let toward = target_world - pivot;
    let axis = clavicle.cross(toward).normalize_or_zero();
    let misses = |angle: f32| {
        (pivot + Quat::from_axis_angle(axis, angle) * clavicle).distance(target_world) > reach_m
    };
    if axis == Vec3::ZERO || !misses(0.0) {
        return 0.0;
    }
    let largest = MAX_SHOULDER_SWING_RAD.min(clavicle.angle_between(toward));
    let swing = if misses(largest) {
        largest
    } else {
        let (mut low, mut high) = (0.0, largest);
        for _ in 0..STEPS {
            let mid = 0.5 * (low + high);
            if misses(mid) { low = mid } else { high = mid }
        }
        high
    };
    let delta_world = Quat::from_axis_angle(axis, swing);
    let parent_rot_world = shoulder_world.rot_world * pose.rot_local[shoulder].inverse();
    let new_world = delta_world * shoulder_world.rot_world;
    pose.rot_local[shoulder] = (parent_rot_world.inverse() * new_world).normalize();
    swing
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::{character, forward_kinematics};

    fn setup() -> (Skeleton, Pose, LimbChain) {
        let s = character::skeleton();
        let pose = Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0));
        let arm = LimbChain::left_arm(&s).unwrap();
        (s, pose, arm)
    }

    #[test]
    fn an_arm_short_of_its_target_gets_there_by_the_shoulder_and_no_more() {
        let (s, mut pose, arm) = setup();
        let fk = forward_kinematics(&s, &pose);
        // Straight ahead of the upper arm, 3 cm beyond the arm's reach (0.53 m).
        let target = fk[arm.root].pos_world + Vec3::new(0.0, 0.0, 0.56);
        let swing = swing_shoulder_to_reach(&s, &mut pose, &fk, &arm, target);
        assert!(swing > 0.0 && swing < MAX_SHOULDER_SWING_RAD, "{swing}");
        let after = forward_kinematics(&s, &pose);
        let reach =
            s.offsets_in_parent()[arm.mid].length() + s.offsets_in_parent()[arm.end].length();
        let distance = after[arm.root].pos_world.distance(target);
        assert!(
            distance <= reach && distance > 0.998 * reach,
            "{distance} vs {reach}"
        );
        // Only the shoulder turned: the chest and the other arm are where they were.
        let chest = s.index_of("chest").unwrap();
        assert_eq!(after[chest], fk[chest]);
        let right = s.index_of("right_hand").unwrap();
        assert!(
            after[right]
                .pos_world
                .abs_diff_eq(fk[right].pos_world, 1e-6)
        );
    }

    #[test]
    fn a_reachable_target_leaves_the_pose_and_a_far_one_swings_the_most() {
        let (s, pose, arm) = setup();
        let fk = forward_kinematics(&s, &pose);
        let mut same = pose.clone();
        let near = fk[arm.mid].pos_world;
        assert_eq!(swing_shoulder_to_reach(&s, &mut same, &fk, &arm, near), 0.0);
        assert_eq!(same, pose);
        let mut far = pose.clone();
        let away = fk[arm.end].pos_world + Vec3::new(0.0, 0.0, 2.0);
        let swing = swing_shoulder_to_reach(&s, &mut far, &fk, &arm, away);
        assert!((swing - MAX_SHOULDER_SWING_RAD).abs() < 1e-6);
        let mut nan = pose.clone();
        assert_eq!(
            swing_shoulder_to_reach(&s, &mut nan, &fk, &arm, Vec3::NAN),
            0.0
        );
        assert_eq!(nan, pose);
    }
}
