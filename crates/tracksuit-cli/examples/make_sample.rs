//! Makes the embedded sample motion `assets/samples/procedural_walk.bvh`: the tracksuit
//! character walking with a human gait, turning left on the way. Entirely procedural, so the
//! project can ship it (the shared mocap data must never be committed).
//!
//! The gait: footsteps planned along the path, each foot planted flat from heel strike (rolling
//! down from toes-up about the heel) through heel-off (rolling up about the ball, the toes flat
//! on the floor) to toe-off, then swinging to the next footstep; the legs posed onto the feet by
//! two-bone IK. The pelvis bobs (highest over the stance foot), sways toward the stance foot,
//! lists and turns with the legs; the chest counter-rotates, the arms swing opposite the legs,
//! the head looks around, the fingers curl. No foot point goes under the floor (y = 0).
//!
//! ```text
//! cargo run --release -p tracksuit-cli --example make_sample -- assets/samples/procedural_walk.bvh
//! tracksuit trackers assets/samples/procedural_walk.bvh \
//!     -o assets/samples/procedural_walk_trackers.csv --noise-mm 2 --noise-deg 0.5 --force
//! ```
//! (the second line makes the committed 90 Hz tracker log; `tests/sample.rs` of tracksuit-cli
//! checks that the log is exactly that).

use std::f32::consts::{PI, TAU};
use std::path::PathBuf;

use glam::{Quat, Vec3};

use tracksuit_ik::{LimbChain, PoleHint, TwoBoneOptions, solve_limb_in_place};
use tracksuit_math::{Foot, Pose, Skeleton, character, forward_kinematics};
use tracksuit_metrics::floor_contact;
use tracksuit_mocap::{Clip, save_clip};

const FPS: f32 = 30.0;
const SECONDS: f32 = 8.0;
/// Walking speed along the path.
const SPEED_M_PER_S: f32 = 0.9;
/// Strides (a left and a right step) per second.
const STRIDE_HZ: f32 = 0.95;
/// The fraction of a stride each foot is on the floor (the rest is swing).
const STANCE: f32 = 0.6;
/// The stride phase (from heel strike) at which the pelvis passes over the planted foot.
const MID_STANCE: f32 = 0.25;
/// The left turn: its start and end along the path, and how far it turns.
const TURN_FROM_M: f32 = 2.2;
const TURN_TO_M: f32 = 4.6;
const TURN_RAD: f32 = 0.5 * PI;
/// How far each foot is placed beside the path, and how much it points outward.
const STEP_WIDTH_M: f32 = 0.085;
const TOE_OUT_RAD: f32 = 0.06;
/// The swinging ankle's lift over its straight path between footsteps.
const FOOT_LIFT_M: f32 = 0.075;
/// The foot's pitch at heel strike (toes up) and at toe-off (heel up).
const HEEL_STRIKE_RAD: f32 = 0.28;
const TOE_OFF_RAD: f32 = 0.6;
/// The stance leg's hip-to-ankle distance at mid-stance, as a fraction of the leg's length.
const MID_STANCE_REACH: f32 = 0.99;
/// Pelvis drop at double support, sway toward the stance foot, list, turn and forward tilt.
const BOB_M: f32 = 0.045;
const SWAY_M: f32 = 0.025;
const LIST_RAD: f32 = 0.05;
const PELVIS_TURN_RAD: f32 = 0.09;
const TILT_RAD: f32 = 0.03;
/// How much of the pelvis turn the chest turns back the other way.
const COUNTER_ROTATION: f32 = 1.7;
/// The posture: the low back arched, the upper back rounded, the neck forward and the head
/// level again (about X, forward positive).
const LOW_BACK_RAD: f32 = -0.07;
const UPPER_BACK_RAD: f32 = 0.11;
const NECK_RAD: f32 = 0.3;
const HEAD_RAD: f32 = -0.15;
/// Shoulders dropped from the T-pose line, the arms hanging from them, the forearms turned in.
const SHOULDER_DROP_RAD: f32 = 0.22;
const ARM_HANG_RAD: f32 = 1.02;
const FOREARM_TURN_RAD: f32 = 0.38;
/// Arm swing at the shoulder, about a hang a little forward.
const ARM_SWING_RAD: f32 = 0.35;
const ARM_FORWARD_RAD: f32 = 0.17;

/// The path: a point and heading every centimetre, from the origin heading +Z.
struct Path {
    points: Vec<(Vec3, f32)>,
}

impl Path {
    const STEP_M: f32 = 0.01;

    fn new(length_m: f32) -> Self {
        let count = (length_m / Self::STEP_M) as usize + 2;
        let mut points = Vec::with_capacity(count);
        let mut pos = Vec3::ZERO;
        for k in 0..count {
            let s = k as f32 * Self::STEP_M;
            let heading = Self::heading_at(s);
            points.push((pos, heading));
            pos += forward(heading) * Self::STEP_M;
        }
        Self { points }
    }

    /// Heading (yaw about +Y, 0 = +Z) at `s` metres along: straight, a smooth left turn, straight.
    fn heading_at(s: f32) -> f32 {
        TURN_RAD * smooth((s - TURN_FROM_M) / (TURN_TO_M - TURN_FROM_M))
    }

    /// Position and heading `s` metres along.
    fn at(&self, s: f32) -> (Vec3, f32) {
        let k = (s / Self::STEP_M).clamp(0.0, (self.points.len() - 2) as f32);
        let (lower, t) = (k.floor() as usize, k.fract());
        let (a, ha) = self.points[lower];
        let (b, hb) = self.points[lower + 1];
        (a.lerp(b, t), ha + (hb - ha) * t)
    }
}

/// Where the foot of one step is planted: flat-foot ankle position and heading.
#[derive(Clone, Copy)]
struct Footstep {
    ankle: Vec3,
    heading: f32,
}

/// The character's foot and leg measures the gait needs.
struct Body {
    /// Hip joint below the pelvis joint, and beside it (left positive).
    hip_drop_m: f32,
    /// Hip-to-ankle length of the straight leg.
    leg_m: f32,
    /// Ankle height over a flat sole, and the ball ahead of the ankle.
    ankle_m: f32,
    ball_ahead_m: f32,
}

impl Body {
    fn of(s: &Skeleton) -> Self {
        let rest = forward_kinematics(s, &Pose::rest(s.len(), Vec3::ZERO));
        let at = |name: &str| rest[s.index_of(name).expect("character joint")].pos_world;
        let (hip, knee, ankle, ball) = (
            at("left_upper_leg"),
            at("left_lower_leg"),
            at("left_foot"),
            at("left_toes"),
        );
        Self {
            hip_drop_m: -hip.y,
            leg_m: (knee - hip).length() + (ankle - knee).length(),
            ankle_m: ankle.y - ball.y,
            ball_ahead_m: ball.z - ankle.z,
        }
    }
}

struct Gait {
    path: Path,
    body: Body,
}

/// A foot's planned pose: ankle position, foot world rotation, toes' local pitch (up positive).
struct FootPose {
    ankle: Vec3,
    rot: Quat,
    toes_up_rad: f32,
    heading: f32,
}

impl Gait {
    /// Path metres covered at stride phase `phase` (strides since the start).
    fn distance_at(phase: f32) -> f32 {
        0.3 + SPEED_M_PER_S * phase / STRIDE_HZ
    }

    /// Footstep `n` of the foot whose strides start at phase `offset` (left 0, right 0.5).
    fn footstep(&self, n: f32, offset: f32, side: f32) -> Footstep {
        let (pos, heading) = self.path.at(Self::distance_at(n + offset + MID_STANCE));
        let beside = left_of(heading) * side * STEP_WIDTH_M;
        Footstep {
            ankle: pos + beside + Vec3::Y * self.body.ankle_m,
            heading: heading - side * TOE_OUT_RAD,
        }
    }

    fn heel(&self, step: &Footstep) -> Vec3 {
        step.ankle - Vec3::Y * self.body.ankle_m
    }

    fn ball(&self, step: &Footstep) -> Vec3 {
        self.heel(step) + forward(step.heading) * self.body.ball_ahead_m
    }

    /// The foot on `step` pitched toes-up by `rad` about the heel.
    fn heel_rocker(&self, step: &Footstep, rad: f32) -> (Vec3, Quat) {
        let rot = Quat::from_rotation_y(step.heading) * Quat::from_rotation_x(-rad);
        (self.heel(step) + rot * (Vec3::Y * self.body.ankle_m), rot)
    }

    /// The foot on `step` pitched heel-up by `rad` about the ball.
    fn ball_rocker(&self, step: &Footstep, rad: f32) -> (Vec3, Quat) {
        let rot = Quat::from_rotation_y(step.heading) * Quat::from_rotation_x(rad);
        let ankle_from_ball = Vec3::new(0.0, self.body.ankle_m, -self.body.ball_ahead_m);
        (self.ball(step) + rot * ankle_from_ball, rot)
    }

    /// One foot at stride phase `phase`.
    fn foot(&self, phase: f32, offset: f32, side: f32) -> FootPose {
        let n = (phase - offset).floor();
        let u = phase - offset - n;
        let step = self.footstep(n, offset, side);
        if u < STANCE {
            return self.stance(&step, u / STANCE);
        }
        let next = self.footstep(n + 1.0, offset, side);
        self.swing(&step, &next, (u - STANCE) / (1.0 - STANCE))
    }

    /// The planted foot, `a` from heel strike (0) to toe-off (1).
    fn stance(&self, step: &Footstep, a: f32) -> FootPose {
        let (ankle, rot, toes_up_rad) = if a < 0.15 {
            let (p, r) = self.heel_rocker(step, HEEL_STRIKE_RAD * (1.0 - smooth(a / 0.15)));
            (p, r, 0.0)
        } else if a < 0.6 {
            let (p, r) = self.heel_rocker(step, 0.0);
            (p, r, 0.0)
        } else {
            let pitch = TOE_OFF_RAD * smooth((a - 0.6) / 0.4);
            let (p, r) = self.ball_rocker(step, pitch);
            (p, r, pitch)
        };
        FootPose {
            ankle,
            rot,
            toes_up_rad,
            heading: step.heading,
        }
    }

    /// The swinging foot, `w` from toe-off on `from` (0) to heel strike on `to` (1).
    fn swing(&self, from: &Footstep, to: &Footstep, w: f32) -> FootPose {
        let (start, _) = self.ball_rocker(from, TOE_OFF_RAD);
        let (end, _) = self.heel_rocker(to, HEEL_STRIKE_RAD);
        let along = min_jerk(w);
        let lift = FOOT_LIFT_M * (PI * w.powf(0.7)).sin();
        let pitch = TOE_OFF_RAD + (-HEEL_STRIKE_RAD - TOE_OFF_RAD) * smooth(w.powf(0.8));
        let heading = from.heading + (to.heading - from.heading) * along;
        FootPose {
            ankle: start.lerp(end, along) + Vec3::Y * lift,
            rot: Quat::from_rotation_y(heading) * Quat::from_rotation_x(pitch),
            toes_up_rad: TOE_OFF_RAD * (1.0 - smooth(w / 0.4)),
            heading,
        }
    }

    /// The whole pose at time `t`, and how far the ankles missed their planned positions.
    fn frame(&self, s: &Skeleton, t: f32) -> (Pose, f32) {
        let phase = STRIDE_HZ * t;
        // 0 at the left foot's mid-stance, 0.5 at the right's.
        let support = TAU * (phase - MID_STANCE);
        let (along, heading) = self.path.at(Self::distance_at(phase));
        let height = self.body.ankle_m + MID_STANCE_REACH * self.body.leg_m + self.body.hip_drop_m
            - BOB_M * (0.5 - 0.5 * (2.0 * support).cos());
        let root = along + left_of(heading) * SWAY_M * support.cos() + Vec3::Y * height;
        let mut pose = Pose::rest(s.len(), root);
        let turn = -PELVIS_TURN_RAD * (TAU * phase).cos();
        let list = LIST_RAD * support.cos();
        pose.rot_local[0] = Quat::from_rotation_y(heading + turn)
            * Quat::from_rotation_x(TILT_RAD)
            * Quat::from_rotation_z(list);
        trunk(&mut pose, s, turn, list, t);
        arms(&mut pose, s, phase, t);
        let miss_m = self.legs(&mut pose, s, phase);
        (pose, miss_m)
    }

    /// Both legs onto their feet by two-bone IK, knees toward the feet's headings; returns
    /// the larger distance from an ankle to its planned position (0 when both reach).
    fn legs(&self, pose: &mut Pose, s: &Skeleton, phase: f32) -> f32 {
        let fk = forward_kinematics(s, pose);
        let mut planned = Vec::new();
        for (side, offset, sign) in [("left", 0.0, 1.0), ("right", 0.5, -1.0)] {
            let foot = self.foot(phase, offset, sign);
            let chain = if sign > 0.0 {
                LimbChain::left_leg(s)
            } else {
                LimbChain::right_leg(s)
            }
            .expect("character legs");
            planned.push((chain.end, foot.ankle));
            solve_limb_in_place(
                s,
                pose,
                &fk,
                &chain,
                foot.ankle,
                Some(foot.rot),
                PoleHint::Direction(forward(foot.heading)),
                &TwoBoneOptions::default(),
            );
            set(
                pose,
                s,
                &format!("{side}_toes"),
                Quat::from_rotation_x(-foot.toes_up_rad),
            );
        }
        let fk = forward_kinematics(s, pose);
        planned
            .iter()
            .map(|(joint, at)| fk[*joint].pos_world.distance(*at))
            .fold(0.0, f32::max)
    }
}

fn set(pose: &mut Pose, skeleton: &Skeleton, name: &str, rot: Quat) {
    if let Some(j) = skeleton.index_of(name) {
        pose.rot_local[j] = rot;
    }
}

/// Spine and chest turn back against the pelvis and level its list; the head looks around.
fn trunk(pose: &mut Pose, s: &Skeleton, turn: f32, list: f32, t: f32) {
    set(
        pose,
        s,
        "spine",
        Quat::from_rotation_y(-0.5 * COUNTER_ROTATION * turn)
            * Quat::from_rotation_z(-0.7 * list)
            * Quat::from_rotation_x(LOW_BACK_RAD),
    );
    set(
        pose,
        s,
        "chest",
        Quat::from_rotation_y(-0.5 * COUNTER_ROTATION * turn)
            * Quat::from_rotation_z(-0.3 * list)
            * Quat::from_rotation_x(UPPER_BACK_RAD),
    );
    set(
        pose,
        s,
        "neck",
        Quat::from_rotation_y((COUNTER_ROTATION - 1.0) * turn) * Quat::from_rotation_x(NECK_RAD),
    );
    set(
        pose,
        s,
        "head",
        Quat::from_rotation_x(HEAD_RAD + 0.06 * (0.3 * TAU * t).sin())
            * Quat::from_rotation_y(0.3 * (0.12 * TAU * t).sin()),
    );
}

/// Arms hanging and swinging opposite the legs (elbows bending more in front), hands and
/// fingers moving.
fn arms(pose: &mut Pose, s: &Skeleton, phase: f32, t: f32) {
    for (side, sign) in [("left", 1.0f32), ("right", -1.0)] {
        let joints = ["shoulder", "upper_arm", "lower_arm", "hand"];
        for (joint, rot) in joints.iter().zip(swinging_arm(sign, phase, t)) {
            set(pose, s, &format!("{side}_{joint}"), rot);
        }
        let curl = 0.3 + 0.25 * (0.4 * TAU * t + sign).sin();
        fingers(pose, s, side, sign, curl);
    }
}

/// Shoulder, upper arm, forearm and hand of an arm swinging with the walk (`sign` 1 left).
fn swinging_arm(sign: f32, phase: f32, t: f32) -> [Quat; 4] {
    // The left arm is furthest forward as the right foot strikes (phase 0.5).
    let swing = -sign * ARM_SWING_RAD * (TAU * (phase - 0.04)).cos();
    let hang = Quat::from_rotation_z(-sign * ARM_HANG_RAD);
    let elbow = 0.12 + 0.25 * (swing / ARM_SWING_RAD).max(0.0);
    [
        Quat::from_rotation_z(-sign * SHOULDER_DROP_RAD),
        Quat::from_rotation_x(-swing - ARM_FORWARD_RAD) * hang,
        Quat::from_rotation_y(-sign * elbow),
        Quat::from_rotation_x(-FOREARM_TURN_RAD + 0.1 * (0.7 * TAU * t).sin()),
    ]
}

fn fingers(pose: &mut Pose, s: &Skeleton, side: &str, sign: f32, curl: f32) {
    for finger in character::FINGERS {
        let amount = if finger == "thumb" { 0.3 * curl } else { curl };
        for k in 1..=3 {
            set(
                pose,
                s,
                &format!("{side}_{finger}_{k}"),
                Quat::from_rotation_z(-sign * amount),
            );
        }
    }
}

/// The horizontal unit vector of heading `yaw` (0 = +Z, turning toward +X, the left).
fn forward(yaw: f32) -> Vec3 {
    Vec3::new(yaw.sin(), 0.0, yaw.cos())
}

/// The horizontal unit vector to the left of heading `yaw`.
fn left_of(yaw: f32) -> Vec3 {
    Vec3::new(yaw.cos(), 0.0, -yaw.sin())
}

/// 0 below 0, 1 above 1, smooth in between.
fn smooth(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The minimum-jerk profile from 0 to 1.
fn min_jerk(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "assets/samples/procedural_walk.bvh".into()),
    );
    let skeleton = character::skeleton();
    let gait = Gait {
        path: Path::new(Gait::distance_at(STRIDE_HZ * SECONDS + 2.0)),
        body: Body::of(&skeleton),
    };
    let count = (SECONDS * FPS) as usize + 1;
    let (poses, misses): (Vec<_>, Vec<_>) = (0..count)
        .map(|k| gait.frame(&skeleton, k as f32 / FPS))
        .unzip();
    let worst_miss_m = misses.iter().copied().fold(0.0, f32::max);
    if worst_miss_m > 1e-3 {
        return Err(format!("a leg cannot reach its foot ({worst_miss_m} m short)").into());
    }
    let clip = Clip {
        skeleton,
        fps: FPS,
        poses,
    };
    let feet = Foot::both(&clip.skeleton)?;
    let joints: Vec<_> = clip
        .poses
        .iter()
        .map(|p| forward_kinematics(&clip.skeleton, p))
        .collect();
    let floor = floor_contact(&joints, &feet, FPS);
    if floor.worst_depth_m > 1e-3 {
        return Err(format!("a foot goes under the floor: {floor:?}").into());
    }
    save_clip(&clip, &path)?;
    println!(
        "wrote {} ({count} frames at {FPS} fps; planted soles {:.1} mm over the floor)",
        path.display(),
        floor.mean_planted_sole_m * 1000.0
    );
    Ok(())
}
