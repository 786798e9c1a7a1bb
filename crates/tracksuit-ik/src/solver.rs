//! Two-bone IK applied to a [`Pose`] on a [`Skeleton`]: [`solve_limb`] and its in-place form.

use glam::{Quat, Vec3};
use tracksuit_math::{JointTransform, Pose, Skeleton, forward_kinematics};

use crate::{LimbChain, TwoBoneChain, TwoBoneOptions, TwoBoneSolution};

/// Offsets across the root-to-end line shorter than this fraction of the upper bone count as
/// a straight limb, whose bend plane the pose does not define.
const STRAIGHT_FRACTION: f32 = 1e-3;

/// Where the mid joint (knee, elbow) should bend.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PoleHint {
    /// The bend the pose already has: the mid joint's current offset from the root-to-end line;
    /// for a straight limb the chain's `default_pole_in_root` turned by the root joint.
    #[default]
    Keep,
    /// A world direction (only its part across the root-to-target line counts).
    Direction(Vec3),
}

/// Returns `pose` with `chain` solved so that its end joint reaches `target_pos_world`.
///
/// The root and mid local rotations change; with `target_rot_world`, the end joint's local
/// rotation is set so that its world rotation is exactly that. Everything else is untouched.
/// Non-finite or out-of-range input gives the pose unchanged (never NaN).
pub fn solve_limb(
    skeleton: &Skeleton,
    pose: &Pose,
    chain: &LimbChain,
    target_pos_world: Vec3,
    target_rot_world: Option<Quat>,
    pole: PoleHint,
    options: &TwoBoneOptions,
) -> Pose {
    let mut out = pose.clone();
    let fk = forward_kinematics(skeleton, pose);
    solve_limb_in_place(
        skeleton,
        &mut out,
        &fk,
        chain,
        target_pos_world,
        target_rot_world,
        pole,
        options,
    );
    out
}

/// As [`solve_limb`], editing `pose` in place; `fk` must be `pose`'s forward kinematics (it is
/// not updated). Returns the two-bone solution, or `None` when nothing was changed.
#[allow(clippy::too_many_arguments)]
pub fn solve_limb_in_place(
    skeleton: &Skeleton,
    pose: &mut Pose,
    fk: &[JointTransform],
    chain: &LimbChain,
    target_pos_world: Vec3,
    target_rot_world: Option<Quat>,
    pole: PoleHint,
    options: &TwoBoneOptions,
) -> Option<TwoBoneSolution> {
    let frames = ChainFrames::gather(skeleton, fk, chain)?;
    if !target_pos_world.is_finite() {
        return None;
    }
    let two_bone = TwoBoneChain {
        root_pos_world: frames.root.pos_world,
        mid_pos_world: frames.mid.pos_world,
        end_pos_world: frames.end.pos_world,
    };
    let pole_world = resolve_pole(&two_bone, frames.root.rot_world, chain, pole);
    let solution = two_bone.solve(target_pos_world, pole_world, options);
    if pose.rot_local.len() < skeleton.len() {
        pose.rot_local.resize(skeleton.len(), Quat::IDENTITY);
    }
    frames.write_locals(
        pose,
        chain,
        &solution,
        target_rot_world.and_then(clean_rotation),
    );
    Some(solution)
}

/// A unit quaternion, or `None` for a non-finite or zero one.
pub(crate) fn clean_rotation(q: Quat) -> Option<Quat> {
    let len = q.length();
    (q.is_finite() && len > 1e-6).then(|| q / len)
}

/// The world pole direction for a hint.
fn resolve_pole(
    two_bone: &TwoBoneChain,
    root_rot_world: Quat,
    chain: &LimbChain,
    pole: PoleHint,
) -> Vec3 {
    match pole {
        PoleHint::Direction(d) if d.is_finite() => d,
        PoleHint::Direction(_) | PoleHint::Keep => {
            let upper = two_bone.mid_pos_world - two_bone.root_pos_world;
            let line = (two_bone.end_pos_world - two_bone.root_pos_world)
                .try_normalize()
                .unwrap_or(Vec3::ZERO);
            let across = upper - line * line.dot(upper);
            if across.length() > STRAIGHT_FRACTION * upper.length() {
                across
            } else {
                root_rot_world * chain.default_pole_in_root
            }
        }
    }
}

/// The world transforms a limb solve needs: the chain's joints and their parents.
struct ChainFrames {
    root: JointTransform,
    mid: JointTransform,
    end: JointTransform,
    root_parent_rot_world: Quat,
    mid_parent_rot_world: Quat,
    end_parent_rot_world: Quat,
}

impl ChainFrames {
    fn gather(skeleton: &Skeleton, fk: &[JointTransform], chain: &LimbChain) -> Option<Self> {
        let parent_rot = |j: usize| -> Option<Quat> {
            match skeleton.parents().get(j)? {
                None => Some(Quat::IDENTITY),
                Some(p) => fk.get(*p).map(|t| t.rot_world),
            }
        };
        let frames = Self {
            root: *fk.get(chain.root)?,
            mid: *fk.get(chain.mid)?,
            end: *fk.get(chain.end)?,
            root_parent_rot_world: parent_rot(chain.root)?,
            mid_parent_rot_world: parent_rot(chain.mid)?,
            end_parent_rot_world: parent_rot(chain.end)?,
        };
        let finite = [frames.root, frames.mid, frames.end]
            .iter()
            .all(|t| t.pos_world.is_finite() && t.rot_world.is_finite());
        finite.then_some(frames)
    }

    /// Turns the solution's world deltas into local rotations of root, mid and (optionally) end.
    /// The mid's parent is the root or below it, the end's the mid or below it.
    fn write_locals(
        &self,
        pose: &mut Pose,
        chain: &LimbChain,
        s: &TwoBoneSolution,
        end_rot_world: Option<Quat>,
    ) {
        let root_rot_world = s.root_rot_world(self.root.rot_world);
        let mid_rot_world = s.mid_rot_world(self.mid.rot_world);
        let mid_parent = s.root_delta_world * self.mid_parent_rot_world;
        let end_parent = s.mid_delta_world * s.root_delta_world * self.end_parent_rot_world;
        let set = |pose: &mut Pose, j: usize, parent: Quat, world: Quat| {
            if let Some(q) = pose.rot_local.get_mut(j) {
                *q = (parent.inverse() * world).normalize();
            }
        };
        set(pose, chain.root, self.root_parent_rot_world, root_rot_world);
        set(pose, chain.mid, mid_parent, mid_rot_world);
        if let Some(end_world) = end_rot_world {
            set(pose, chain.end, end_parent, end_world);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character;

    fn bent_pose(s: &Skeleton) -> Pose {
        let mut pose = Pose::rest(s.len(), Vec3::new(0.2, 0.9, -0.1));
        pose.rot_local[0] = Quat::from_rotation_y(0.6);
        let i = |n: &str| s.index_of(n).unwrap();
        pose.rot_local[i("left_upper_leg")] = Quat::from_rotation_x(-0.5);
        pose.rot_local[i("left_lower_leg")] = Quat::from_rotation_x(0.8);
        pose
    }

    #[test]
    fn leg_reaches_target_and_foot_takes_target_rotation() {
        let s = character::skeleton();
        let pose = bent_pose(&s);
        let chain = LimbChain::left_leg(&s).unwrap();
        let fk = forward_kinematics(&s, &pose);
        let target = fk[chain.end].pos_world + Vec3::new(0.05, 0.08, 0.1);
        let foot_rot = Quat::from_rotation_y(0.9) * Quat::from_rotation_x(0.2);
        let out = solve_limb(
            &s,
            &pose,
            &chain,
            target,
            Some(foot_rot),
            PoleHint::Keep,
            &TwoBoneOptions::default(),
        );
        let fk_out = forward_kinematics(&s, &out);
        assert!((fk_out[chain.end].pos_world - target).length() < 1e-5);
        assert!(fk_out[chain.end].rot_world.angle_between(foot_rot) < 1e-3);
        // The knee keeps bending forward (Keep), only the leg's joints changed.
        let knee_forward = (fk_out[chain.mid].pos_world - fk_out[chain.root].pos_world)
            .dot(pose.rot_local[0] * Vec3::Z);
        assert!(knee_forward > 0.0);
        for j in 0..s.len() {
            if ![chain.root, chain.mid, chain.end].contains(&j) {
                assert_eq!(out.rot_local[j], pose.rot_local[j]);
            }
        }
    }

    #[test]
    fn straight_limb_bends_toward_default_pole() {
        let s = character::skeleton();
        let pose = Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0));
        let fk = forward_kinematics(&s, &pose);
        let arm = LimbChain::left_arm(&s).unwrap();
        let target = fk[arm.root].pos_world + Vec3::new(0.4, 0.0, 0.1);
        let out = solve_limb(
            &s,
            &pose,
            &arm,
            target,
            None,
            PoleHint::Keep,
            &TwoBoneOptions::default(),
        );
        let fk_out = forward_kinematics(&s, &out);
        assert!((fk_out[arm.end].pos_world - target).length() < 1e-5);
        assert!(
            fk_out[arm.mid].pos_world.z < fk[arm.mid].pos_world.z,
            "elbow goes back"
        );
        // The hand's world rotation follows the forearm when no target rotation is given.
        assert!(out.rot_local[arm.end] == pose.rot_local[arm.end]);
    }

    #[test]
    fn bad_input_leaves_pose_unchanged() {
        let s = character::skeleton();
        let pose = bent_pose(&s);
        let chain = LimbChain::left_leg(&s).unwrap();
        let opts = TwoBoneOptions::default();
        let out = solve_limb(
            &s,
            &pose,
            &chain,
            Vec3::NAN,
            Some(Quat::NAN),
            PoleHint::Direction(Vec3::NAN),
            &opts,
        );
        assert_eq!(out, pose);
        let short = Pose {
            rot_local: vec![Quat::IDENTITY; 3],
            root_pos_world: Vec3::ZERO,
        };
        let out = solve_limb(
            &s,
            &short,
            &chain,
            Vec3::new(0.1, 0.2, 0.3),
            Some(Quat::NAN),
            PoleHint::Keep,
            &opts,
        );
        assert!(out.is_finite() && out.rot_local.len() == s.len());
        let far_chain = LimbChain {
            root: 100,
            mid: 101,
            end: 102,
            default_pole_in_root: Vec3::Z,
        };
        assert_eq!(
            solve_limb(
                &s,
                &pose,
                &far_chain,
                Vec3::ZERO,
                None,
                PoleHint::Keep,
                &opts
            ),
            pose
        );
    }
}
