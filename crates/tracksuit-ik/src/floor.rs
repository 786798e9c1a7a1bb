//! [`FeetOnFloor`]: the floor step after the foot IK. No part of a foot goes under the floor
//! (y = 0, where mocap data and VR tracking spaces put it): heel, ball (the toes joint) and toe
//! tip.
//!
//! Per foot, in order, each change the least that does the job:
//! 1. a foot pitched toes-down with its ball under the floor turns up about the ankle (never
//!    past a flat sole) until the ball is on the floor;
//! 2. a heel or ball still under the floor lifts the ankle straight up by the depth (the leg
//!    re-solved, the foot's rotation kept), so a planted foot rises but does not slide;
//! 3. a toe tip under the floor bends the toes up about the ball until it is on the floor.
//!
//! Each correction grows continuously from zero with the depth, so feet never pop. Feet above
//! the floor are left exactly as they are.

use glam::{Quat, Vec3};
use tracksuit_math::{Foot, JointTransform, Pose, Skeleton, forward_kinematics};

use crate::{IkError, LimbChain, PoleHint, TwoBoneOptions, solve_limb_in_place};

/// Depths smaller than this are left alone (a micrometre: rounding, not a foot under the floor).
const EPSILON_M: f32 = 1e-6;

/// One foot: its leg chain and floor points.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FloorFoot {
    leg: LimbChain,
    points: Foot,
}

/// The floor step for a skeleton with the character's leg and foot joint names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeetOnFloor {
    feet: [FloorFoot; 2],
}

impl FeetOnFloor {
    /// The step for `skeleton` (`{left,right}_{upper_leg,lower_leg,foot,toes,toes_end}`); the heel
    /// depth under the ankle is the skeleton's own (its rest foot-to-toes height).
    pub fn of(skeleton: &Skeleton) -> Result<Self, IkError> {
        let [left, right] = Foot::both(skeleton)?;
        Ok(Self {
            feet: [
                FloorFoot {
                    leg: LimbChain::left_leg(skeleton)?,
                    points: left,
                },
                FloorFoot {
                    leg: LimbChain::right_leg(skeleton)?,
                    points: right,
                },
            ],
        })
    }

    /// Keeps both feet of `pose` (a pose of the skeleton this was made for) on or above the
    /// floor. A pose that does not fit the skeleton, or is not finite, is left as it is.
    pub fn apply(&self, skeleton: &Skeleton, pose: &mut Pose) {
        if pose.rot_local.len() != skeleton.len() || !pose.is_finite() {
            return;
        }
        let mut fk = forward_kinematics(skeleton, pose);
        for foot in &self.feet {
            if foot.apply(skeleton, pose, &fk) {
                fk = forward_kinematics(skeleton, pose);
            }
        }
    }
}

/// [`FeetOnFloor::of`] then [`FeetOnFloor::apply`]; a skeleton without the character's leg and
/// foot joints is left alone.
pub fn keep_feet_above_floor(skeleton: &Skeleton, pose: &mut Pose) {
    if let Ok(step) = FeetOnFloor::of(skeleton) {
        step.apply(skeleton, pose);
    }
}

/// A foot's world frame and points as the step changes them.
struct FootState {
    ankle: Vec3,
    foot_rot: Quat,
    heel: Vec3,
    ball: Vec3,
    toes_rot: Quat,
    tip: Vec3,
}

impl FloorFoot {
    /// Runs the three steps on this foot; true when `pose` changed.
    fn apply(&self, skeleton: &Skeleton, pose: &mut Pose, fk: &[JointTransform]) -> bool {
        let Some(mut state) = self.state(fk) else {
            return false;
        };
        let mut changed = false;
        if let Some(turn) = pitch_up(&state) {
            state.turn_foot(turn);
            set_world_rotation(skeleton, pose, fk, self.points.foot, state.foot_rot);
            changed = true;
        }
        let depth_m = -state.heel.y.min(state.ball.y);
        if depth_m > EPSILON_M {
            self.lift(skeleton, pose, &state, depth_m);
            state.shift_up(depth_m);
            changed = true;
        }
        if let Some(bend) = turn_up_about(state.ball, state.tip) {
            let foot_world = JointTransform {
                pos_world: state.ankle,
                rot_world: state.foot_rot,
            };
            let local = foot_world.rot_world.inverse() * (bend * state.toes_rot);
            pose.rot_local[self.points.toes] = local.normalize();
            changed = true;
        }
        changed
    }

    fn state(&self, fk: &[JointTransform]) -> Option<FootState> {
        let foot = fk.get(self.points.foot)?;
        let [heel, ball, tip] = self.points.points_world(fk)?;
        Some(FootState {
            ankle: foot.pos_world,
            foot_rot: foot.rot_world,
            heel,
            ball,
            toes_rot: fk.get(self.points.toes)?.rot_world,
            tip,
        })
    }

    /// Re-solves the leg with the ankle `depth_m` higher and the foot's rotation kept.
    fn lift(&self, skeleton: &Skeleton, pose: &mut Pose, state: &FootState, depth_m: f32) {
        let fk = forward_kinematics(skeleton, pose);
        solve_limb_in_place(
            skeleton,
            pose,
            &fk,
            &self.leg,
            state.ankle + Vec3::Y * depth_m,
            Some(state.foot_rot),
            PoleHint::Keep,
            &TwoBoneOptions::default(),
        );
    }
}

impl FootState {
    fn turn_foot(&mut self, turn: Quat) {
        let about_ankle = |p: Vec3| self.ankle + turn * (p - self.ankle);
        self.heel = about_ankle(self.heel);
        self.ball = about_ankle(self.ball);
        self.tip = about_ankle(self.tip);
        self.foot_rot = (turn * self.foot_rot).normalize();
        self.toes_rot = (turn * self.toes_rot).normalize();
    }

    fn shift_up(&mut self, depth_m: f32) {
        for p in [
            &mut self.ankle,
            &mut self.heel,
            &mut self.ball,
            &mut self.tip,
        ] {
            p.y += depth_m;
        }
    }
}

/// The turn about the ankle that brings a toes-down ball with its heel higher up onto the
/// floor, at most to a flat sole; `None` when the ball is not under the floor or the foot is
/// not toes-down.
fn pitch_up(state: &FootState) -> Option<Quat> {
    if state.ball.y >= -EPSILON_M || state.ball.y >= state.heel.y {
        return None;
    }
    let sole = state.ball - state.heel;
    let axis = sole.cross(Vec3::Y).try_normalize()?;
    let to_floor = elevation_turn(state.ankle, state.ball, axis)?;
    let to_flat = -(sole.y / sole.length()).clamp(-1.0, 1.0).asin();
    let angle = to_floor.min(to_flat);
    (angle > 0.0).then(|| Quat::from_axis_angle(axis, angle))
}

/// The turn about `pivot` that lifts `point` (under the floor) onto it, about the horizontal
/// axis across the pivot-to-point direction; `None` when the point is not under the floor.
fn turn_up_about(pivot: Vec3, point: Vec3) -> Option<Quat> {
    if point.y >= -EPSILON_M {
        return None;
    }
    let axis = (point - pivot).cross(Vec3::Y).try_normalize()?;
    let angle = elevation_turn(pivot, point, axis)?;
    (angle > 0.0).then(|| Quat::from_axis_angle(axis, angle))
}

/// The angle about `axis` (horizontal, through `pivot`, positive lifting `point`) that brings
/// `point` to height 0, or as close as its circle allows.
fn elevation_turn(pivot: Vec3, point: Vec3, axis: Vec3) -> Option<f32> {
    let r = point - pivot;
    let across = r - axis * r.dot(axis);
    let radius = across.length();
    if radius < EPSILON_M {
        return None;
    }
    let now = (across.y / radius).clamp(-1.0, 1.0).asin();
    let wanted = (-pivot.y / radius).clamp(-1.0, 1.0).asin();
    Some(wanted - now)
}

/// Sets joint `joint`'s local rotation so that its world rotation is `rot_world`, its parent
/// as in `fk`.
fn set_world_rotation(
    skeleton: &Skeleton,
    pose: &mut Pose,
    fk: &[JointTransform],
    joint: usize,
    rot_world: Quat,
) {
    let parent = skeleton.parents()[joint].map_or(Quat::IDENTITY, |p| fk[p].rot_world);
    pose.rot_local[joint] = (parent.inverse() * rot_world).normalize();
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character;

    fn lowest_points(skeleton: &Skeleton, pose: &Pose) -> [f32; 3] {
        let step = FeetOnFloor::of(skeleton).unwrap();
        let fk = forward_kinematics(skeleton, pose);
        let s = step.feet[0].state(&fk).unwrap();
        [s.heel.y, s.ball.y, s.tip.y]
    }

    fn left(skeleton: &Skeleton, name: &str) -> usize {
        skeleton.index_of(&format!("left_{name}")).unwrap()
    }

    #[test]
    fn a_rest_pose_on_the_floor_is_untouched() {
        let s = character::skeleton();
        let rest = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        let standing_y = -rest[left(&s, "foot")].pos_world.y + 0.07;
        let pose = Pose::rest(s.len(), Vec3::new(0.0, standing_y, 0.0));
        let mut floored = pose.clone();
        keep_feet_above_floor(&s, &mut floored);
        assert_eq!(floored, pose);
    }

    #[test]
    fn toes_through_the_floor_bend_up_and_the_ankle_stays() {
        let s = character::skeleton();
        let rest = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        let root_y = -rest[left(&s, "foot")].pos_world.y + 0.07 + 0.03;
        let mut pose = Pose::rest(s.len(), Vec3::new(0.0, root_y, 0.0));
        // Heel 3 cm up, foot pitched toes-down: the ball nearly on the floor, the tip under it.
        pose.rot_local[left(&s, "foot")] = Quat::from_rotation_x(0.25);
        let before = forward_kinematics(&s, &pose)[left(&s, "foot")].pos_world;
        let [_, _, tip] = lowest_points(&s, &pose);
        assert!(tip < -0.01, "the setup puts the tip under the floor: {tip}");
        keep_feet_above_floor(&s, &mut pose);
        let after = forward_kinematics(&s, &pose)[left(&s, "foot")].pos_world;
        let points = lowest_points(&s, &pose);
        assert!(points.iter().all(|y| *y > -1e-4), "all above: {points:?}");
        assert!(
            points[2].abs() < 1e-4,
            "the tip just on the floor: {points:?}"
        );
        assert!(
            (after - before).length() < 1e-5,
            "no lift needed: {before} -> {after}"
        );
    }

    #[test]
    fn a_sunken_foot_lifts_straight_up_onto_the_floor() {
        let s = character::skeleton();
        let foot = left(&s, "foot");
        let rest = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        // The hips 6 cm lower than standing, the ankle pulled to 3 cm (the heel 4 cm under).
        let root_y = -rest[foot].pos_world.y + 0.07 - 0.06;
        let mut pose = Pose::rest(s.len(), Vec3::new(0.3, root_y, -0.2));
        let fk = forward_kinematics(&s, &pose);
        let lowered = fk[foot].pos_world + Vec3::Y * 0.02;
        let leg = LimbChain::left_leg(&s).unwrap();
        let options = TwoBoneOptions::default();
        let flat = Some(Quat::IDENTITY);
        solve_limb_in_place(
            &s,
            &mut pose,
            &fk,
            &leg,
            lowered,
            flat,
            PoleHint::Keep,
            &options,
        );
        let sunk = lowest_points(&s, &pose);
        assert!(sunk[0] < -0.039, "the setup sinks the heel: {sunk:?}");
        keep_feet_above_floor(&s, &mut pose);
        let after = forward_kinematics(&s, &pose)[foot].pos_world;
        let points = lowest_points(&s, &pose);
        assert!(points.iter().all(|y| *y > -1e-4), "all above: {points:?}");
        assert!(points[0].abs() < 1e-4, "the heel on the floor: {points:?}");
        let slide = (after - lowered).with_y(0.0).length();
        assert!(slide < 1e-4, "lifted, not slid: {slide}");
    }

    #[test]
    fn a_toes_down_ball_under_the_floor_turns_up_before_lifting() {
        let s = character::skeleton();
        let rest = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        let root_y = -rest[left(&s, "foot")].pos_world.y + 0.07 + 0.01;
        let mut pose = Pose::rest(s.len(), Vec3::new(0.0, root_y, 0.0));
        pose.rot_local[left(&s, "foot")] = Quat::from_rotation_x(0.5);
        let before = forward_kinematics(&s, &pose)[left(&s, "foot")].pos_world;
        assert!(
            lowest_points(&s, &pose)[1] < -0.03,
            "the ball under the floor"
        );
        keep_feet_above_floor(&s, &mut pose);
        let after = forward_kinematics(&s, &pose)[left(&s, "foot")].pos_world;
        let points = lowest_points(&s, &pose);
        assert!(points.iter().all(|y| *y > -1e-4), "all above: {points:?}");
        assert!(
            (after - before).length() < 1e-5,
            "turned about the ankle, not lifted"
        );
    }

    #[test]
    fn hostile_poses_are_left_alone() {
        let s = character::skeleton();
        let mut short = Pose::rest(3, Vec3::ZERO);
        keep_feet_above_floor(&s, &mut short);
        assert_eq!(short, Pose::rest(3, Vec3::ZERO));
        let mut nan = Pose::rest(s.len(), Vec3::new(f32::NAN, 0.0, 0.0));
        keep_feet_above_floor(&s, &mut nan);
        assert!(nan.root_pos_world.x.is_nan());
        assert!(nan.rot_local.iter().all(|q| *q == Quat::IDENTITY));
        let mut far_below = Pose::rest(s.len(), Vec3::new(0.0, -5.0, 0.0));
        keep_feet_above_floor(&s, &mut far_below);
        assert!(far_below.is_finite(), "an unreachable floor gives no NaN");
    }
}
