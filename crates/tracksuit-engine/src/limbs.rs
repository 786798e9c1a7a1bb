//! [`Limbs`]: the IK pass after the networks: feet (and optionally hands) onto their trackers.

use tracksuit_ik::{LimbChain, PoleHint, TwoBoneOptions, solve_limb_in_place};
use tracksuit_math::{Pose, Skeleton, forward_kinematics};
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::{EngineConfig, EngineError};

/// The four two-bone chains of the character.
#[derive(Debug, Clone, Copy)]
pub struct Limbs {
    legs: [(LimbChain, TrackerRole); 2],
    arms: [(LimbChain, TrackerRole); 2],
}

impl Limbs {
    /// The chains of `skeleton` (the character's joint names).
    pub fn of(skeleton: &Skeleton) -> Result<Self, EngineError> {
        Ok(Self {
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

    /// Re-solves the legs onto the ankle targets (knee damped, bending in the plane the network
    /// chose) when `config.foot_ik`, and the arms onto the wrist targets when `config.wrist_ik`.
    /// The limbs are independent chains, so one forward kinematics serves them all.
    pub fn apply(
        &self,
        skeleton: &Skeleton,
        pose: &mut Pose,
        targets: &[TrackerPose; TrackerRole::COUNT],
        config: &EngineConfig,
    ) {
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
}
