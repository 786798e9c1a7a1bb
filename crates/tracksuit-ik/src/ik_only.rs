//! [`IkOnly`]: the paper's "IK only" baseline, posing the whole body from six joint targets.
//!
//! From the caller's neutral pose, in this order:
//! 1. the root (`pelvis`) takes the pelvis target's position and rotation;
//! 2. the trunk bends and twists toward the head target ([`SpineChain`]); the head takes the
//!    head target's rotation;
//! 3. each clavicle (`*_shoulder`) swings a little toward its wrist target when the arm would
//!    otherwise be nearly straight or out of reach;
//! 4. two-bone arms to the wrist targets, the hands at the targets' rotations. **Elbow pole**:
//!    the hand's -Z axis (away from the thumb) in the world. On the character the elbow hinge
//!    is the forearm's Y axis and the thumb points along +Z in the T-pose, so with no forearm
//!    twist the elbow sits on the side of the shoulder-wrist line opposite the thumb, and wrist
//!    flexion (about the thumb axis) does not move that direction. Forearm twist (pronation)
//!    is what it cannot see: it is read as upper-arm rotation;
//! 5. two-bone legs to the ankle targets, the feet at the targets' rotations. **Knee pole**:
//!    `(ankle_target - hip) x foot_x`, the foot's forward axis made perpendicular to the leg
//!    through the knee hinge (the foot's X axis, the axis knees bend about on the character):
//!    the knee points where the toes point, and ankle flexion (about that same axis, e.g. on
//!    tiptoe or kneeling) does not move it. A foot rolled onto its side falls back to the foot's
//!    +Z projected across the leg.
//!
//! Fingers, toes and everything else keep the neutral pose. A non-finite target leaves its part
//! of the body at the neutral pose; the result is always finite.

use glam::{Quat, Vec3};
use tracksuit_math::{JointTransform, Pose, Skeleton, forward_kinematics_into};

use crate::solver::clean_rotation;
use crate::{
    IkError, JointTarget, LimbChain, LimbTargets, PoleHint, SpineChain, SpineOptions,
    TwoBoneOptions, solve_limb_in_place,
};

/// Options of the IK-only solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOnlyOptions {
    /// How the trunk shares the bend and twist toward the head.
    pub spine: SpineOptions,
    /// Fraction (0..1) of the swing that would aim a clavicle at its wrist target, applied in
    /// full once the shoulder-to-wrist distance is 110 % of the arm's length, none below 90 %.
    pub clavicle_share: f32,
    /// Most a clavicle swings (radians).
    pub clavicle_max_angle: f32,
    /// Two-bone options of the arms.
    pub arms: TwoBoneOptions,
    /// Two-bone options of the legs (knee damping off: there is no network pose to stay near).
    pub legs: TwoBoneOptions,
}

impl Default for IkOnlyOptions {
    fn default() -> Self {
        Self {
            spine: SpineOptions::default(),
            clavicle_share: 0.5,
            clavicle_max_angle: 20f32.to_radians(),
            arms: TwoBoneOptions::default(),
            legs: TwoBoneOptions::default(),
        }
    }
}

/// One arm: its clavicle, the clavicle's parent, and the two-bone chain.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Arm {
    clavicle: usize,
    clavicle_parent: usize,
    chain: LimbChain,
}

/// Poses a skeleton from six joint targets by IK alone, starting from a neutral pose.
#[derive(Debug, Clone)]
pub struct IkOnly {
    skeleton: Skeleton,
    neutral_pose: Pose,
    spine: SpineChain,
    arms: [Arm; 2],
    legs: [LimbChain; 2],
    options: IkOnlyOptions,
}

impl IkOnly {
    /// A solver for `skeleton` (the character's joint names) starting every frame from
    /// `neutral_pose` (e.g. the training set's mean pose) with default options.
    pub fn new(skeleton: Skeleton, neutral_pose: Pose) -> Result<Self, IkError> {
        Self::with_options(skeleton, neutral_pose, IkOnlyOptions::default())
    }

    /// As [`IkOnly::new`] with `options`.
    pub fn with_options(
        skeleton: Skeleton,
        mut neutral_pose: Pose,
        options: IkOnlyOptions,
    ) -> Result<Self, IkError> {
        if !neutral_pose.is_finite() {
            return Err(IkError::NonFiniteNeutral);
        }
        neutral_pose
            .rot_local
            .resize(skeleton.len(), Quat::IDENTITY);
        for q in &mut neutral_pose.rot_local {
            *q = clean_rotation(*q).unwrap_or(Quat::IDENTITY);
        }
        let spine = SpineChain::from_skeleton(&skeleton)?;
        let arms = [
            arm(&skeleton, "left", LimbChain::left_arm(&skeleton)?)?,
            arm(&skeleton, "right", LimbChain::right_arm(&skeleton)?)?,
        ];
        let legs = [
            LimbChain::left_leg(&skeleton)?,
            LimbChain::right_leg(&skeleton)?,
        ];
        Ok(Self {
            skeleton,
            neutral_pose,
            spine,
            arms,
            legs,
            options,
        })
    }

    /// The skeleton it poses.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The pose every solve starts from.
    pub fn neutral_pose(&self) -> &Pose {
        &self.neutral_pose
    }

    /// The options in use.
    pub fn options(&self) -> &IkOnlyOptions {
        &self.options
    }

    /// The pose that puts the head, hands and feet at `targets` (as near as reachable).
    pub fn solve(&self, targets: &LimbTargets) -> Pose {
        let mut pose = self.neutral_pose.clone();
        let mut fk = Vec::with_capacity(self.skeleton.len());
        self.place_root(&mut pose, &targets.pelvis);
        forward_kinematics_into(&self.skeleton, &pose, &mut fk);
        let head_rot = clean_rotation(targets.head.rot_world);
        self.spine.solve_in_place(
            &mut pose,
            &fk,
            targets.head.pos_world,
            head_rot,
            &self.options.spine,
        );
        forward_kinematics_into(&self.skeleton, &pose, &mut fk);
        for (arm, target) in self
            .arms
            .iter()
            .zip([&targets.left_wrist, &targets.right_wrist])
        {
            self.swing_clavicle(&mut pose, &fk, arm, target.pos_world);
        }
        forward_kinematics_into(&self.skeleton, &pose, &mut fk);
        for (arm, target) in self
            .arms
            .iter()
            .zip([&targets.left_wrist, &targets.right_wrist])
        {
            self.solve_arm(&mut pose, &fk, &arm.chain, target);
        }
        for (leg, target) in self
            .legs
            .iter()
            .zip([&targets.left_ankle, &targets.right_ankle])
        {
            self.solve_leg(&mut pose, &fk, leg, target);
        }
        if pose.is_finite() {
            pose
        } else {
            self.neutral_pose.clone()
        }
    }

    fn place_root(&self, pose: &mut Pose, pelvis: &JointTarget) {
        if pelvis.pos_world.is_finite() {
            pose.root_pos_world = pelvis.pos_world;
        }
        let root = self.spine.joints[0];
        if let (Some(rot), Some(slot)) = (
            clean_rotation(pelvis.rot_world),
            pose.rot_local.get_mut(root),
        ) {
            *slot = rot;
        }
    }

    /// Swings a clavicle toward the wrist target, only as the arm nears full stretch.
    fn swing_clavicle(
        &self,
        pose: &mut Pose,
        fk: &[JointTransform],
        arm: &Arm,
        wrist_pos_world: Vec3,
    ) {
        let (Some(clavicle), Some(parent), Some(root), Some(mid), Some(end)) = (
            fk.get(arm.clavicle),
            fk.get(arm.clavicle_parent),
            fk.get(arm.chain.root),
            fk.get(arm.chain.mid),
            fk.get(arm.chain.end),
        ) else {
            return;
        };
        let arm_len =
            (mid.pos_world - root.pos_world).length() + (end.pos_world - mid.pos_world).length();
        let stretch = (wrist_pos_world - root.pos_world).length() / arm_len.max(1e-6);
        let weight =
            ((stretch - 0.9) / 0.2).clamp(0.0, 1.0) * self.options.clavicle_share.clamp(0.0, 1.0);
        let (Some(from), Some(to)) = (
            (root.pos_world - clavicle.pos_world).try_normalize(),
            (wrist_pos_world - clavicle.pos_world).try_normalize(),
        ) else {
            return;
        };
        if weight.is_nan() || weight <= 0.0 {
            return;
        }
        let (axis, angle) = Quat::from_rotation_arc(from, to).to_axis_angle();
        let delta =
            Quat::from_axis_angle(axis, (angle * weight).min(self.options.clavicle_max_angle));
        let local = (parent.rot_world.inverse() * delta * clavicle.rot_world).normalize();
        if let (Some(slot), true) = (pose.rot_local.get_mut(arm.clavicle), local.is_finite()) {
            *slot = local;
        }
    }

    fn solve_arm(
        &self,
        pose: &mut Pose,
        fk: &[JointTransform],
        chain: &LimbChain,
        target: &JointTarget,
    ) {
        let rot = clean_rotation(target.rot_world);
        let pole = rot.map_or(PoleHint::Keep, |r| PoleHint::Direction(r * -Vec3::Z));
        solve_limb_in_place(
            &self.skeleton,
            pose,
            fk,
            chain,
            target.pos_world,
            rot,
            pole,
            &self.options.arms,
        );
    }

    fn solve_leg(
        &self,
        pose: &mut Pose,
        fk: &[JointTransform],
        chain: &LimbChain,
        target: &JointTarget,
    ) {
        let rot = clean_rotation(target.rot_world);
        let hip = fk.get(chain.root).map_or(Vec3::ZERO, |t| t.pos_world);
        let pole = rot.map_or(PoleHint::Keep, |r| {
            PoleHint::Direction(knee_pole(target.pos_world - hip, r))
        });
        solve_limb_in_place(
            &self.skeleton,
            pose,
            fk,
            chain,
            target.pos_world,
            rot,
            pole,
            &self.options.legs,
        );
    }
}

/// The knee pole for a hip-to-ankle vector and a foot rotation (see the module docs).
fn knee_pole(hip_to_ankle: Vec3, foot_rot_world: Quat) -> Vec3 {
    let pole = hip_to_ankle.cross(foot_rot_world * Vec3::X);
    if pole.length() > 1e-3 * hip_to_ankle.length() {
        pole
    } else {
        foot_rot_world * Vec3::Z
    }
}

/// The arm of `side` with its clavicle (`{side}_shoulder`, the parent of the upper arm).
fn arm(skeleton: &Skeleton, side: &str, chain: LimbChain) -> Result<Arm, IkError> {
    let name = format!("{side}_shoulder");
    let clavicle = skeleton.require(&name)?;
    let parent_of = |j: usize| skeleton.parents().get(j).copied().flatten();
    let not_chain = |ancestor: &str, descendant: &str| IkError::NotAChain {
        ancestor: ancestor.into(),
        descendant: descendant.into(),
    };
    if parent_of(chain.root) != Some(clavicle) {
        return Err(not_chain(&name, &format!("{side}_upper_arm")));
    }
    let clavicle_parent = parent_of(clavicle).ok_or_else(|| not_chain("a parent", &name))?;
    Ok(Arm {
        clavicle,
        clavicle_parent,
        chain,
    })
}
