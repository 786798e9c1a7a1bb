//! [`Limbs`]: the IK pass after the networks: feet (and optionally the head and hands) onto
//! their trackers.

use tracksuit_ik::{
    LimbChain, PoleHint, SpineChain, SpineOptions, TwoBoneOptions, solve_limb_in_place,
    swing_shoulder_to_reach,
};
use tracksuit_math::{Pose, Skeleton, forward_kinematics};
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::{EngineConfig, EngineError};

/// The four two-bone chains of the character, and its trunk.
#[derive(Debug, Clone, Copy)]
pub struct Limbs {
    spine: SpineChain,
    legs: [(LimbChain, TrackerRole); 2],
    arms: [(LimbChain, TrackerRole); 2],
}

impl Limbs {
    /// The chains of `skeleton` (the character's joint names).
    pub fn of(skeleton: &Skeleton) -> Result<Self, EngineError> {
        Ok(Self {
            spine: SpineChain::from_skeleton(skeleton)?,
            legs: [
                (LimbChain::left_leg(skeleton)?, TrackerRole::LeftAnkle),
                (LimbChain::right_leg(skeleton)?, TrackerRole::RightAnkle),
            ],
            arms: [
                (LimbChain::left_arm(skeleton)?, TrackerRole::LeftWrist),
                (LimbChain::right_arm(skeleton)?, TrackerRole::RightWrist),
            ],
        })
    }

    /// With `config.reach_ik`, bends the trunk so the head joint meets the head target (the
    /// shoulders come along) and swings a shoulder when its wrist target is beyond the arm;
    /// then re-solves the legs onto the ankle targets (knee damped,
    /// bending in the plane the network chose) when `config.foot_ik`, and the arms onto the
    /// wrist targets when `config.wrist_ik`. The limbs are independent chains, so one forward
    /// kinematics after the trunk serves them all.
    pub fn apply(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        targets: &[TrackerPose; TrackerRole::COUNT],
        config: &EngineConfig,
    ) {
        if config.reach_ik {
            self.reach(skeleton, pose, targets, config.wrist_ik);
        }
        if !config.foot_ik && !config.wrist_ik {
            return;
        }
        let fk = forward_kinematics(skeleton, pose);
        let legs = TwoBoneOptions {
            knee_damping: config.knee_damping,
        };
        let arms = TwoBoneOptions::default();
        let chosen = self
            .legs
            .iter()
            .filter(|_| config.foot_ik)
            .map(|l| (l, &legs))
            .chain(
                self.arms
                    .iter()
                    .filter(|_| config.wrist_ik)
                    .map(|a| (a, &arms)),
            );
        for ((chain, role), options) in chosen {
            let target = targets[role.index()];
            solve_limb_in_place(
                skeleton,
                pose,
                &fk,
                chain,
                target.pos_world,
                Some(target.rot_world),
                PoleHint::Keep,
                options,
            );
        }
    }

    /// The trunk onto the head target, then each shoulder toward a wrist target out of the
    /// arm's reach (when `arms`).
    fn reach(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        targets: &[TrackerPose; TrackerRole::COUNT],
        arms: bool,
    ) {
        let fk = forward_kinematics(skeleton, pose);
        let head = targets[TrackerRole::Head.index()];
        self.spine.solve_in_place(
            pose,
            &fk,
            head.pos_world,
            Some(head.rot_world),
            &SpineOptions::default(),
        );
        if !arms {
            return;
        }
        let fk = forward_kinematics(skeleton, pose);
        for (chain, role) in &self.arms {
            let target = targets[role.index()].pos_world;
            swing_shoulder_to_reach(skeleton, pose, &fk, chain, target);
        }
    }
}
