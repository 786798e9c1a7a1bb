//! [`lower_root_to_reach`]: the pelvis lowered just enough that both legs reach their ankle
//! targets, before the foot IK. A root a centimetre or two too high (a network's estimate) would
//! otherwise leave a straight leg short of its tracker and the planted foot floating above the
//! floor; the drop is bounded, so a tracker out of any reach does not drag the body down.

use glam::Vec3;
use tracksuit_math::{Pose, Skeleton, forward_kinematics};

use crate::LimbChain;

/// The most the root is lowered (3 cm): beyond it the legs stay short of their targets.
pub const MAX_ROOT_DROP_M: f32 = 0.03;

/// Lowers `pose`'s root until both legs of `skeleton` (the character's leg joint names) can
/// reach `ankle_targets_world` (left, right), by at most [`MAX_ROOT_DROP_M`]; returns the drop
/// in metres (0 when both already reach, or the skeleton has no such legs, or the input is not
/// finite).
pub fn lower_root_to_reach(
    skeleton: &Skeleton,
    pose: &mut Pose,
    ankle_targets_world: [Vec3; 2],
) -> f32 {
    let (Ok(left), Ok(right)) = (
        LimbChain::left_leg(skeleton),
        LimbChain::right_leg(skeleton),
    ) else {
        return 0.0;
    };
    if !pose.is_finite() || !ankle_targets_world.iter().all(|t| t.is_finite()) {
        return 0.0;
    }
    let fk = forward_kinematics(skeleton, pose);
    let drop_m = [left, right]
        .iter()
        .zip(ankle_targets_world)
        .map(|(leg, target)| drop_to_reach(fk[leg.root].pos_world, target, leg.reach_m(skeleton)))
        .fold(0.0, f32::max)
        .min(MAX_ROOT_DROP_M);
    pose.root_pos_world.y -= drop_m;
    drop_m
}

/// How far `hip` must come down for `target` to be within `reach_m` of it (0 when it is);
/// [`MAX_ROOT_DROP_M`] when no drop reaches it (the target too far to the side).
fn drop_to_reach(hip: Vec3, target: Vec3, reach_m: f32) -> f32 {
    let v = hip - target;
    let across_sq = v.x * v.x + v.z * v.z;
    if v.length_squared() <= reach_m * reach_m {
        return 0.0;
    }
    if across_sq >= reach_m * reach_m {
        return MAX_ROOT_DROP_M;
    }
    (v.y - (reach_m * reach_m - across_sq).sqrt()).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character;

    fn ankles(skeleton: &Skeleton, pose: &Pose) -> [Vec3; 2] {
        let fk = forward_kinematics(skeleton, pose);
        [
            fk[skeleton.index_of("left_foot").unwrap()].pos_world,
            fk[skeleton.index_of("right_foot").unwrap()].pos_world,
        ]
    }

    #[test]
    fn a_root_too_high_for_a_straight_leg_comes_down_by_the_shortfall() {
        let s = character::skeleton();
        let standing = Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0));
        let mut targets = ankles(&s, &standing);
        // Both ankles 1.5 cm under where the straight legs end.
        targets = targets.map(|t| t - Vec3::Y * 0.015);
        let mut pose = standing.clone();
        let drop = lower_root_to_reach(&s, &mut pose, targets);
        let slack = 0.001 * 0.82;
        assert!((drop - 0.015 - slack).abs() < 2e-4, "dropped {drop}");
        assert!((pose.root_pos_world.y - (0.95 - drop)).abs() < 1e-6);
    }

    #[test]
    fn reachable_targets_leave_the_root_and_the_drop_is_bounded() {
        let s = character::skeleton();
        let standing = Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0));
        let raised = ankles(&s, &standing).map(|t| t + Vec3::Y * 0.1);
        let mut pose = standing.clone();
        assert_eq!(lower_root_to_reach(&s, &mut pose, raised), 0.0);
        assert_eq!(pose, standing);
        let far_below = ankles(&s, &standing).map(|t| t - Vec3::Y * 0.5);
        assert_eq!(
            lower_root_to_reach(&s, &mut pose, far_below),
            MAX_ROOT_DROP_M
        );
        let far_aside = ankles(&s, &standing).map(|t| t + Vec3::X * 5.0);
        let mut aside = standing.clone();
        assert_eq!(
            lower_root_to_reach(&s, &mut aside, far_aside),
            MAX_ROOT_DROP_M
        );
        let mut nan = standing.clone();
        assert_eq!(lower_root_to_reach(&s, &mut nan, [Vec3::NAN; 2]), 0.0);
        assert_eq!(nan, standing);
    }
}
