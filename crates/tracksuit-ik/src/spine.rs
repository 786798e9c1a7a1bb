//! [`SpineChain`]: the trunk (`spine`, `chest`, `neck`) bent and twisted toward a head target.
//!
//! The twist about the trunk axis that the head target's rotation asks for is shared out
//! (by default 30 % spine, 30 % chest, 20 % neck; the head joint keeps the rest). Then the
//! swing: each link in turn takes its share of the rotation that aims it at the head target
//! (30/30/40 %, normalised over the links still to come, so the neck aims fully), repeated
//! a few times; then a curl of the links about their bend axis (in the same shares, sized so
//! the spine-to-head distance is right) and one aim take out the last millimetres, so a
//! reachable head target is met exactly. The head joint's world rotation is then the
//! target's exactly.

use glam::{Quat, Vec3};
use tracksuit_math::{JointTransform, Pose, Skeleton};

use crate::IkError;

/// Trunk joints from the root up.
const TRUNK_NAMES: [&str; 5] = ["pelvis", "spine", "chest", "neck", "head"];

/// How the trunk shares the work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpineOptions {
    /// Share of the swing toward the head target per link (`spine`, `chest`, `neck`).
    pub swing_shares: [f32; 3],
    /// Share of the head target's twist about the trunk axis per link; the head keeps the rest.
    pub twist_shares: [f32; 3],
    /// Most swing passes before the exact finish.
    pub max_passes: usize,
    /// Stop the passes once the head is this close to its target (metres).
    pub tolerance: f32,
}

impl Default for SpineOptions {
    fn default() -> Self {
        Self {
            swing_shares: [0.3, 0.3, 0.4],
            twist_shares: [0.3, 0.3, 0.2],
            max_passes: 4,
            tolerance: 1e-5,
        }
    }
}

/// The trunk of a skeleton: the root, three links and the head, each the parent of the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpineChain {
    /// `pelvis`, `spine`, `chest`, `neck`, `head` joint indices.
    pub joints: [usize; 5],
}

/// World transforms of the links and the head while solving.
struct Trunk {
    pos_world: [Vec3; 4],
    rot_world: [Quat; 4],
}

impl Trunk {
    /// Rotates link `k` and everything above it by `delta_world` about link `k`.
    fn rotate(&mut self, k: usize, delta_world: Quat) {
        let pivot = self.pos_world[k];
        for i in k..4 {
            self.pos_world[i] = pivot + delta_world * (self.pos_world[i] - pivot);
            self.rot_world[i] = (delta_world * self.rot_world[i]).normalize();
        }
    }

    fn head_pos_world(&self) -> Vec3 {
        self.pos_world[3]
    }
}

impl SpineChain {
    /// The trunk of the character (or any skeleton with its trunk names), checked to be a chain.
    pub fn from_skeleton(skeleton: &Skeleton) -> Result<Self, IkError> {
        let mut joints = [0; 5];
        for (slot, name) in joints.iter_mut().zip(TRUNK_NAMES) {
            *slot = skeleton.require(name)?;
        }
        for pair in joints.windows(2) {
            if skeleton.parents().get(pair[1]).copied().flatten() != Some(pair[0]) {
                let name = |i: usize| skeleton.names().get(i).cloned().unwrap_or_default();
                return Err(IkError::NotAChain {
                    ancestor: name(pair[0]),
                    descendant: name(pair[1]),
                });
            }
        }
        Ok(Self { joints })
    }

    /// Bends the trunk of `pose` (whose forward kinematics is `fk`) so that the head joint
    /// reaches `head_pos_world` with world rotation `head_rot_world`. Writes the local rotations
    /// of the links and the head; non-finite targets leave `pose` unchanged.
    pub fn solve_in_place(
        &self,
        pose: &mut Pose,
        fk: &[JointTransform],
        head_pos_world: Vec3,
        head_rot_world: Option<Quat>,
        options: &SpineOptions,
    ) {
        let Some((pelvis_rot_world, mut trunk)) = self.gather(fk) else {
            return;
        };
        if !head_pos_world.is_finite() {
            return;
        }
        if let Some(rot) = head_rot_world {
            share_twist(&mut trunk, head_pos_world, rot, &options.twist_shares);
        }
        share_swing(&mut trunk, head_pos_world, options);
        finish_exactly(&mut trunk, head_pos_world, options);
        let head_rot = head_rot_world.unwrap_or(trunk.rot_world[3]);
        let parents = [
            pelvis_rot_world,
            trunk.rot_world[0],
            trunk.rot_world[1],
            trunk.rot_world[2],
        ];
        let worlds = [
            trunk.rot_world[0],
            trunk.rot_world[1],
            trunk.rot_world[2],
            head_rot,
        ];
        for ((joint, parent), world) in self.joints[1..].iter().zip(parents).zip(worlds) {
            let local = (parent.inverse() * world).normalize();
            if let (Some(slot), true) = (pose.rot_local.get_mut(*joint), local.is_finite()) {
                *slot = local;
            }
        }
    }

    fn gather(&self, fk: &[JointTransform]) -> Option<(Quat, Trunk)> {
        let pelvis = fk.get(self.joints[0])?;
        let mut trunk = Trunk {
            pos_world: [Vec3::ZERO; 4],
            rot_world: [Quat::IDENTITY; 4],
        };
        for (k, joint) in self.joints[1..].iter().enumerate() {
            let t = fk.get(*joint)?;
            trunk.pos_world[k] = t.pos_world;
            trunk.rot_world[k] = t.rot_world;
        }
        Some((pelvis.rot_world, trunk))
    }
}

/// Shares the twist of `head_rot_world` relative to the current head about the trunk axis.
fn share_twist(trunk: &mut Trunk, head_pos_world: Vec3, head_rot_world: Quat, shares: &[f32; 3]) {
    let axis = (head_pos_world - trunk.pos_world[0])
        .try_normalize()
        .or_else(|| (trunk.head_pos_world() - trunk.pos_world[0]).try_normalize());
    let Some(axis) = axis else { return };
    let mut relative = head_rot_world * trunk.rot_world[3].inverse();
    if relative.w < 0.0 {
        relative = -relative;
    }
    let twist = 2.0 * relative.xyz().dot(axis).atan2(relative.w);
    if !twist.is_finite() {
        return;
    }
    for (k, share) in shares.iter().enumerate() {
        trunk.rotate(k, Quat::from_axis_angle(axis, share * twist));
    }
}

/// Aims the links at the head target in shares, pass after pass, until the head is there.
fn share_swing(trunk: &mut Trunk, head_pos_world: Vec3, options: &SpineOptions) {
    for _ in 0..options.max_passes {
        for k in 0..3 {
            let remaining: f32 = options.swing_shares[k..].iter().sum();
            let weight = if remaining > 1e-6 {
                (options.swing_shares[k] / remaining).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let pivot = trunk.pos_world[k];
            let (Some(from), Some(to)) = (
                (trunk.head_pos_world() - pivot).try_normalize(),
                (head_pos_world - pivot).try_normalize(),
            ) else {
                continue;
            };
            let delta = Quat::IDENTITY.slerp(Quat::from_rotation_arc(from, to), weight);
            if delta.is_finite() {
                trunk.rotate(k, delta);
            }
        }
        if (trunk.head_pos_world() - head_pos_world).length() < options.tolerance {
            break;
        }
    }
}

/// Takes out the residual the passes leave (mostly along the trunk: the passes kink it, so the
/// head falls short or long): a curl about the current bend axis, shared out like the swing,
/// sized by a secant search so the spine-to-head distance is right, then one aim at the spine.
fn finish_exactly(trunk: &mut Trunk, head_pos_world: Vec3, options: &SpineOptions) {
    for _ in 0..3 {
        if (trunk.head_pos_world() - head_pos_world).length() < options.tolerance {
            return;
        }
        let Some(axis) = bend_axis(trunk, head_pos_world) else {
            return;
        };
        let curl = curl_for_distance(
            trunk,
            axis,
            (head_pos_world - trunk.pos_world[0]).length(),
            options,
        );
        apply_curl(trunk, axis, curl, &options.swing_shares);
        let pivot = trunk.pos_world[0];
        if let (Some(from), Some(to)) = (
            (trunk.head_pos_world() - pivot).try_normalize(),
            (head_pos_world - pivot).try_normalize(),
        ) {
            trunk.rotate(0, Quat::from_rotation_arc(from, to));
        }
    }
}

/// The axis the trunk curls about: the normal of its current bend, else of the aim.
fn bend_axis(trunk: &Trunk, head_pos_world: Vec3) -> Option<Vec3> {
    let [spine, chest, neck, head] = trunk.pos_world;
    let bend = (neck - spine).cross(head - chest);
    let aim = (head - spine).cross(head_pos_world - spine);
    let rot_axis = trunk.rot_world[0] * Vec3::X;
    [bend, aim, rot_axis]
        .into_iter()
        .find_map(|a| (a.length() > 1e-6).then(|| a.normalize()))
}

/// Curls each link by its share of `curl` radians about `axis`.
fn apply_curl(trunk: &mut Trunk, axis: Vec3, curl: f32, shares: &[f32; 3]) {
    for (k, share) in shares.iter().enumerate() {
        trunk.rotate(k, Quat::from_axis_angle(axis, share * curl));
    }
}

/// The curl (radians, within +-1) that makes the spine-to-head distance `distance`.
fn curl_for_distance(trunk: &Trunk, axis: Vec3, distance: f32, options: &SpineOptions) -> f32 {
    let error = |curl: f32| {
        let mut t = Trunk {
            pos_world: trunk.pos_world,
            rot_world: trunk.rot_world,
        };
        apply_curl(&mut t, axis, curl, &options.swing_shares);
        (t.head_pos_world() - t.pos_world[0]).length() - distance
    };
    let (mut c0, mut c1) = (0.0f32, 0.05f32);
    let (mut e0, mut e1) = (error(c0), error(c1));
    for _ in 0..12 {
        if e1.abs() < options.tolerance * 0.1 || (e1 - e0).abs() < 1e-9 {
            break;
        }
        let c2 = (c1 - e1 * (c1 - c0) / (e1 - e0)).clamp(-1.0, 1.0);
        (c0, e0) = (c1, e1);
        (c1, e1) = (c2, error(c2));
    }
    if e1.abs() <= e0.abs() && c1.is_finite() {
        c1
    } else {
        c0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::EulerRot;
    use tracksuit_math::{character, forward_kinematics};

    /// Head targets of strongly bent, twisted trunks are met from a straight trunk.
    #[test]
    fn reaches_bent_and_twisted_head_targets() {
        let s = character::skeleton();
        let chain = SpineChain::from_skeleton(&s).unwrap();
        let rest = Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0));
        let fk_rest = forward_kinematics(&s, &rest);
        for (pitch, yaw, roll) in [
            (0.3, 0.0, 0.0),
            (0.5, 0.3, 0.1),
            (-0.2, -0.4, 0.2),
            (0.0, 0.6, -0.3),
            (0.0, 0.4, 0.0),
        ] {
            let mut known = rest.clone();
            for k in 1..4 {
                known.rot_local[chain.joints[k]] =
                    Quat::from_euler(EulerRot::YXZ, yaw, pitch, roll);
            }
            let head = chain.joints[4];
            let target = forward_kinematics(&s, &known)[head];
            let mut pose = rest.clone();
            chain.solve_in_place(
                &mut pose,
                &fk_rest,
                target.pos_world,
                Some(target.rot_world),
                &SpineOptions::default(),
            );
            let fk = forward_kinematics(&s, &pose);
            assert!(
                (fk[head].pos_world - target.pos_world).length() < 1e-3,
                "{pitch} {yaw} {roll}"
            );
            assert!(fk[head].rot_world.angle_between(target.rot_world) < 1e-3);
            // A pure turn is shared: spine and chest take 60 % of the head's yaw.
            let chest_yaw = (fk[chain.joints[2]].rot_world * Vec3::Z)
                .x
                .atan2((fk[chain.joints[2]].rot_world * Vec3::Z).z);
            if pitch == 0.0 && roll == 0.0 {
                let ratio = chest_yaw / (3.0 * yaw);
                assert!((ratio - 0.6).abs() < 0.02, "chest yaw share {ratio}");
            }
        }
    }

    #[test]
    fn bad_targets_leave_trunk_unchanged() {
        let s = character::skeleton();
        let chain = SpineChain::from_skeleton(&s).unwrap();
        let rest = Pose::rest(s.len(), Vec3::new(0.0, 0.95, 0.0));
        let fk = forward_kinematics(&s, &rest);
        let mut pose = rest.clone();
        chain.solve_in_place(&mut pose, &fk, Vec3::NAN, None, &SpineOptions::default());
        assert_eq!(pose, rest);
        // A target on the spine joint itself: finite.
        chain.solve_in_place(
            &mut pose,
            &fk,
            fk[chain.joints[1]].pos_world,
            Some(Quat::IDENTITY),
            &SpineOptions::default(),
        );
        assert!(pose.is_finite());
    }
}
