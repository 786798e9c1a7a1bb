//! [`TwoBoneChain`]: analytic two-bone IK (hip-knee-ankle, shoulder-elbow-wrist) on world
//! positions, with the knee damping of [`crate::damping`] as an option.
//!
//! The solve keeps the mid joint a hinge: the current bend plane (its normal is the hinge axis)
//! is carried onto the new bend plane by the root's rotation, and the mid joint then turns only
//! about that axis. The new plane contains the root-to-target line and the pole direction.

use glam::{Quat, Vec3};

use crate::damping::KneeDamping;

/// Bones or distances shorter than this (metres) count as zero.
const EPS_LEN: f32 = 1e-6;
/// A pole whose component across the root-to-target line is shorter than this is unusable.
const EPS_DIR: f32 = 1e-4;

/// Options of a two-bone solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TwoBoneOptions {
    /// Damping of the mid joint's interior-angle change (eq. 4); off by default.
    pub knee_damping: KneeDamping,
}

/// A two-bone chain in the world: root (hip, shoulder), mid (knee, elbow), end (ankle, wrist).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneChain {
    /// Root joint position (metres).
    pub root_pos_world: Vec3,
    /// Mid joint position (metres).
    pub mid_pos_world: Vec3,
    /// End joint position (metres).
    pub end_pos_world: Vec3,
}

/// The result of a two-bone solve: world-space rotation deltas and where the joints end up.
///
/// Apply `root_delta_world` about the root joint to the whole limb, then `mid_delta_world`
/// about the mid joint to the lower bone: `root_rot_world_new = root_delta * root_rot_world`,
/// `mid_rot_world_new = mid_delta * root_delta * mid_rot_world`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBoneSolution {
    /// Rotation applied to the root joint's world rotation (about the root position).
    pub root_delta_world: Quat,
    /// Rotation applied after the root's to the mid joint's world rotation (about the mid).
    pub mid_delta_world: Quat,
    /// The mid joint's new position (metres).
    pub mid_pos_world: Vec3,
    /// The end joint's new position (metres): the target when reachable and undamped.
    pub end_pos_world: Vec3,
    /// The new interior angle at the mid joint, radians (`pi` = straight).
    pub interior_angle: f32,
}

impl TwoBoneSolution {
    /// No change: identity deltas, the chain's own positions.
    pub fn unchanged(chain: &TwoBoneChain) -> Self {
        Self {
            root_delta_world: Quat::IDENTITY,
            mid_delta_world: Quat::IDENTITY,
            mid_pos_world: chain.mid_pos_world,
            end_pos_world: chain.end_pos_world,
            interior_angle: chain.interior_angle(),
        }
    }

    /// The root joint's new world rotation, given its old one.
    pub fn root_rot_world(&self, root_rot_world_old: Quat) -> Quat {
        (self.root_delta_world * root_rot_world_old).normalize()
    }

    /// The mid joint's new world rotation, given its old one.
    pub fn mid_rot_world(&self, mid_rot_world_old: Quat) -> Quat {
        (self.mid_delta_world * self.root_delta_world * mid_rot_world_old).normalize()
    }
}

impl TwoBoneChain {
    /// Length of the upper bone (root to mid).
    pub fn upper_len(&self) -> f32 {
        (self.mid_pos_world - self.root_pos_world).length()
    }

    /// Length of the lower bone (mid to end).
    pub fn lower_len(&self) -> f32 {
        (self.end_pos_world - self.mid_pos_world).length()
    }

    /// Interior angle at the mid joint (radians, `pi` = straight); `pi` for a zero-length bone.
    pub fn interior_angle(&self) -> f32 {
        let to_root = (self.root_pos_world - self.mid_pos_world).try_normalize();
        let to_end = (self.end_pos_world - self.mid_pos_world).try_normalize();
        match (to_root, to_end) {
            (Some(a), Some(b)) => a.dot(b).clamp(-1.0, 1.0).acos(),
            _ => std::f32::consts::PI,
        }
    }

    /// Solves for the end at `target_pos_world`, the mid joint bending toward `pole_world`
    /// (a world direction; only its part across the root-to-target line counts).
    ///
    /// Out of reach, the limb points at the target, straight or folded as far as it goes; with
    /// damping the end may stop short (intended). Never NaN: non-finite input gives
    /// [`TwoBoneSolution::unchanged`]; zero-length bones swing the whole limb; a target on the
    /// root keeps the current direction; a pole along the line falls back to the current bend.
    pub fn solve(
        &self,
        target_pos_world: Vec3,
        pole_world: Vec3,
        options: &TwoBoneOptions,
    ) -> TwoBoneSolution {
        let finite = self.root_pos_world.is_finite()
            && self.mid_pos_world.is_finite()
            && self.end_pos_world.is_finite()
            && target_pos_world.is_finite();
        if !finite {
            return TwoBoneSolution::unchanged(self);
        }
        let pole = if pole_world.is_finite() {
            pole_world
        } else {
            Vec3::ZERO
        };
        let (l1, l2) = (self.upper_len(), self.lower_len());
        if l1 < EPS_LEN || l2 < EPS_LEN {
            return self.solve_single_bone(target_pos_world);
        }
        let solution = self.solve_two_bones(target_pos_world, pole, l1, l2, options);
        let finite = solution.root_delta_world.is_finite()
            && solution.mid_delta_world.is_finite()
            && solution.end_pos_world.is_finite();
        if finite {
            solution
        } else {
            TwoBoneSolution::unchanged(self)
        }
    }

    /// One bone is (nearly) zero: swing the whole limb so the end points at the target.
    fn solve_single_bone(&self, target_pos_world: Vec3) -> TwoBoneSolution {
        let root = self.root_pos_world;
        let (Some(from), Some(to)) = (
            (self.end_pos_world - root).try_normalize(),
            (target_pos_world - root).try_normalize(),
        ) else {
            return TwoBoneSolution::unchanged(self);
        };
        let root_delta_world = Quat::from_rotation_arc(from, to);
        TwoBoneSolution {
            root_delta_world,
            mid_delta_world: Quat::IDENTITY,
            mid_pos_world: root + root_delta_world * (self.mid_pos_world - root),
            end_pos_world: root + root_delta_world * (self.end_pos_world - root),
            interior_angle: self.interior_angle(),
        }
    }

    fn solve_two_bones(
        &self,
        target: Vec3,
        pole: Vec3,
        l1: f32,
        l2: f32,
        options: &TwoBoneOptions,
    ) -> TwoBoneSolution {
        let root = self.root_pos_world;
        let upper = self.mid_pos_world - root;
        let lower = self.end_pos_world - self.mid_pos_world;
        let (e0, f0) = (upper / l1, lower / l2);
        let u0 = (self.end_pos_world - root).try_normalize().unwrap_or(e0);
        let u = (target - root).try_normalize().unwrap_or(u0);

        let reach = (target - root).length().clamp((l1 - l2).abs(), l1 + l2);
        let theta0 = self.interior_angle();
        let theta = options
            .knee_damping
            .apply(theta0, interior_from_distance(l1, l2, reach));
        let dist = distance_from_interior(l1, l2, theta);

        let v = bend_direction(u, pole, upper);
        let n0 = current_hinge_axis(e0, f0, u0, pole);
        let n1 = v.cross(u);
        let cos_beta = if dist < EPS_LEN {
            0.0
        } else {
            (l1 * l1 + dist * dist - l2 * l2) / (2.0 * l1 * dist)
        };
        let cos_beta = cos_beta.clamp(-1.0, 1.0);
        let e1 = cos_beta * u + (1.0 - cos_beta * cos_beta).max(0.0).sqrt() * v;
        let mid_goal = root + l1 * e1;
        let f1 = (root + dist * u - mid_goal).try_normalize().unwrap_or(e1);

        let root_delta_world = align_bone_and_hinge(e0, n0, e1, n1);
        let mid_angle = signed_angle(root_delta_world * f0, f1, n1);
        let mid_delta_world = Quat::from_axis_angle(n1, mid_angle);
        let mid_pos_world = root + root_delta_world * upper;
        TwoBoneSolution {
            root_delta_world,
            mid_delta_world,
            mid_pos_world,
            end_pos_world: mid_pos_world + mid_delta_world * (root_delta_world * lower),
            interior_angle: theta,
        }
    }
}

/// Interior angle at the mid joint for a root-to-end distance (law of cosines).
fn interior_from_distance(l1: f32, l2: f32, dist: f32) -> f32 {
    ((l1 * l1 + l2 * l2 - dist * dist) / (2.0 * l1 * l2))
        .clamp(-1.0, 1.0)
        .acos()
}

/// Root-to-end distance for an interior angle at the mid joint (law of cosines).
fn distance_from_interior(l1: f32, l2: f32, interior: f32) -> f32 {
    (l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * interior.cos())
        .max(0.0)
        .sqrt()
}

/// Unit direction across the line `u` toward which the mid joint goes: the pole, else the
/// current mid offset (`upper`), else any direction across the line.
fn bend_direction(u: Vec3, pole: Vec3, upper: Vec3) -> Vec3 {
    let across = |d: Vec3| {
        let a = d - u * u.dot(d);
        if a.length() > EPS_DIR * d.length().max(1.0) {
            a.try_normalize()
        } else {
            None
        }
    };
    across(pole)
        .or_else(|| across(upper))
        .unwrap_or_else(|| u.any_orthonormal_vector())
}

/// The current hinge axis (bend-plane normal, `upper x lower`), from the pole when straight.
fn current_hinge_axis(e0: Vec3, f0: Vec3, u0: Vec3, pole: Vec3) -> Vec3 {
    let axis = e0.cross(f0);
    let axis = if axis.length() > EPS_DIR {
        axis
    } else {
        bend_direction(u0, pole, Vec3::ZERO).cross(u0)
    };
    (axis - e0 * e0.dot(axis))
        .try_normalize()
        .unwrap_or_else(|| e0.any_orthonormal_vector())
}

/// The rotation taking bone direction `e0` to `e1` and hinge axis `n0` (across `e0`) to `n1`.
fn align_bone_and_hinge(e0: Vec3, n0: Vec3, e1: Vec3, n1: Vec3) -> Quat {
    let swing = Quat::from_rotation_arc(e0, e1);
    let twist = signed_angle(swing * n0, n1, e1);
    (Quat::from_axis_angle(e1, twist) * swing).normalize()
}

/// Angle from `from` to `to` about `axis` (right-handed), radians in `(-pi, pi]`.
fn signed_angle(from: Vec3, to: Vec3, axis: Vec3) -> f32 {
    axis.dot(from.cross(to)).atan2(from.dot(to))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damping::KNEE_DAMPED_MAX_ANGLE;
    use std::f32::consts::PI;

    /// A left leg standing straight: hip, knee 0.42 below, ankle 0.40 below that.
    fn straight_leg() -> TwoBoneChain {
        TwoBoneChain {
            root_pos_world: Vec3::new(0.09, 0.89, 0.0),
            mid_pos_world: Vec3::new(0.09, 0.47, 0.0),
            end_pos_world: Vec3::new(0.09, 0.07, 0.0),
        }
    }

    fn bent_leg() -> TwoBoneChain {
        TwoBoneChain {
            root_pos_world: Vec3::new(0.0, 0.9, 0.0),
            mid_pos_world: Vec3::new(0.0, 0.9 - 0.42 * 0.8, 0.42 * 0.6),
            end_pos_world: Vec3::new(0.0, 0.9 - 0.42 * 0.8 - 0.4, 0.42 * 0.6 - 0.1),
        }
    }

    /// Applies the solution's rotations to the chain's bones, independently of its positions.
    fn apply(chain: &TwoBoneChain, s: &TwoBoneSolution) -> (Vec3, Vec3) {
        let mid = chain.root_pos_world
            + s.root_delta_world * (chain.mid_pos_world - chain.root_pos_world);
        let end = mid
            + s.mid_delta_world * s.root_delta_world * (chain.end_pos_world - chain.mid_pos_world);
        (mid, end)
    }

    fn check_finite(s: &TwoBoneSolution) {
        assert!(s.root_delta_world.is_finite() && s.mid_delta_world.is_finite());
        assert!(
            s.mid_pos_world.is_finite()
                && s.end_pos_world.is_finite()
                && s.interior_angle.is_finite()
        );
    }

    #[test]
    fn reaches_reachable_targets_keeping_bone_lengths() {
        let options = TwoBoneOptions::default();
        for chain in [straight_leg(), bent_leg()] {
            for target in [
                Vec3::new(0.1, 0.3, 0.2),
                Vec3::new(-0.2, 0.4, -0.1),
                Vec3::new(0.3, 0.8, 0.3),
            ] {
                let s = chain.solve(target, Vec3::Z, &options);
                let (mid, end) = apply(&chain, &s);
                assert!((end - target).length() < 1e-5, "{end} vs {target}");
                assert!(
                    (s.end_pos_world - end).length() < 1e-6
                        && (s.mid_pos_world - mid).length() < 1e-6
                );
                assert!(((mid - chain.root_pos_world).length() - chain.upper_len()).abs() < 1e-5);
                assert!(((end - mid).length() - chain.lower_len()).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn out_of_reach_points_straight_at_target() {
        let chain = bent_leg();
        let target = chain.root_pos_world + Vec3::new(1.0, -2.0, 0.5);
        let s = chain.solve(target, Vec3::Z, &TwoBoneOptions::default());
        check_finite(&s);
        let to_end = (s.end_pos_world - chain.root_pos_world).normalize();
        let to_target = (target - chain.root_pos_world).normalize();
        assert!(to_end.angle_between(to_target) < 1e-3);
        let full = chain.upper_len() + chain.lower_len();
        assert!(((s.end_pos_world - chain.root_pos_world).length() - full).abs() < 1e-4);
        assert!((s.interior_angle - PI).abs() < 1e-3);
    }

    #[test]
    fn too_close_folds_as_far_as_it_goes() {
        let chain = bent_leg();
        let target = chain.root_pos_world + Vec3::new(0.0, -0.005, 0.0);
        let s = chain.solve(target, Vec3::Z, &TwoBoneOptions::default());
        check_finite(&s);
        let shortest = (chain.upper_len() - chain.lower_len()).abs();
        assert!(((s.end_pos_world - chain.root_pos_world).length() - shortest).abs() < 1e-3);
        let s = chain.solve(chain.root_pos_world, Vec3::Z, &TwoBoneOptions::default());
        check_finite(&s);
    }

    #[test]
    fn mid_joint_bends_toward_the_pole() {
        let chain = straight_leg();
        let target = Vec3::new(0.09, 0.3, 0.0);
        for pole in [Vec3::Z, -Vec3::Z, Vec3::X, Vec3::new(-1.0, 0.3, 1.0)] {
            let s = chain.solve(target, pole, &TwoBoneOptions::default());
            let offset = s.mid_pos_world - chain.root_pos_world;
            let u = (target - chain.root_pos_world).normalize();
            let across = (offset - u * u.dot(offset)).normalize();
            let pole_across = (pole - u * u.dot(pole)).normalize();
            assert!(across.dot(pole_across) > 0.999, "pole {pole}: {across}");
            assert!((s.end_pos_world - target).length() < 1e-5);
        }
    }

    #[test]
    fn degenerate_input_stays_finite() {
        let options = TwoBoneOptions::default();
        let chain = straight_leg();
        let target = Vec3::new(0.09, 0.2, 0.0);
        // Pole along the leg, zero pole, NaN pole: fall back, still reach.
        for pole in [Vec3::Y, Vec3::ZERO, Vec3::NAN] {
            let s = chain.solve(target, pole, &options);
            check_finite(&s);
            assert!((s.end_pos_world - target).length() < 1e-5);
        }
        // NaN target: unchanged.
        let s = chain.solve(Vec3::NAN, Vec3::Z, &options);
        assert_eq!(s, TwoBoneSolution::unchanged(&chain));
        // Zero-length bones.
        let p = Vec3::new(0.0, 1.0, 0.0);
        for chain in [
            TwoBoneChain {
                root_pos_world: p,
                mid_pos_world: p,
                end_pos_world: p + Vec3::X,
            },
            TwoBoneChain {
                root_pos_world: p,
                mid_pos_world: p + Vec3::X,
                end_pos_world: p + Vec3::X,
            },
            TwoBoneChain {
                root_pos_world: p,
                mid_pos_world: p,
                end_pos_world: p,
            },
        ] {
            let s = chain.solve(p + Vec3::Y, Vec3::Z, &options);
            check_finite(&s);
        }
        // Fully folded chain.
        let folded = TwoBoneChain {
            root_pos_world: p,
            mid_pos_world: p + Vec3::X,
            end_pos_world: p,
        };
        let s = folded.solve(p + Vec3::new(0.0, 1.5, 0.0), Vec3::Z, &options);
        check_finite(&s);
        assert!((s.end_pos_world - (p + Vec3::new(0.0, 1.5, 0.0))).length() < 1e-4);
    }

    #[test]
    fn damping_keeps_the_knee_at_or_below_155_degrees() {
        let chain = bent_leg();
        assert!(chain.interior_angle() < crate::damping::KNEE_DAMPING_THRESHOLD);
        let options = TwoBoneOptions {
            knee_damping: KneeDamping::Integral,
        };
        let target = chain.root_pos_world + Vec3::new(0.0, -0.82, 0.05);
        let s = chain.solve(target, Vec3::Z, &options);
        check_finite(&s);
        assert!(s.interior_angle <= KNEE_DAMPED_MAX_ANGLE + 1e-5);
        let (mid, end) = apply(&chain, &s);
        let measured = TwoBoneChain {
            root_pos_world: chain.root_pos_world,
            mid_pos_world: mid,
            end_pos_world: end,
        };
        assert!((measured.interior_angle() - s.interior_angle).abs() < 1e-3);
        assert!(
            (end - target).length() > 0.01,
            "damped leg stops short of a straight-leg target"
        );
        let to_end = (end - chain.root_pos_world).normalize();
        assert!(to_end.angle_between((target - chain.root_pos_world).normalize()) < 1e-3);
    }

    #[test]
    fn bent_hinge_axis_is_kept() {
        // A knee bent about +X, asked to move the foot in the same plane: the hinge stays +X.
        let chain = bent_leg();
        let target = chain.root_pos_world + Vec3::new(0.0, -0.6, 0.2);
        let s = chain.solve(target, Vec3::Z, &TwoBoneOptions::default());
        let axis = s.mid_delta_world.to_axis_angle().0;
        assert!(axis.cross(Vec3::X).length() < 1e-3);
        let root_axis = s.root_delta_world.to_axis_angle().0;
        assert!(root_axis.cross(Vec3::X).length() < 1e-3);
    }
}
