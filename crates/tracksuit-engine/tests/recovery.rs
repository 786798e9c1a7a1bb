//! Recovery after tracker loss (issue 12, finding 8): when trackers come back after a dropout,
//! the pose returns to the tracked motion smoothly (no joint moving further in one frame than
//! the intact motion does, plus a small margin) and within ten frames. Each case runs the
//! sample log twice, intact and with trackers removed for a second, and compares the frames
//! from the return on. Runs the trained models when `models/` has them, else tracksuit-infer's
//! weightless stand-ins; skips without ONNX Runtime.

mod common;

use common::{engine, run, sample_log};
use tracksuit_engine::{EngineConfig, EngineFrame, RECOVERY_FRAMES, TrackerStatus};
use tracksuit_trackers::{TrackerRole, TrackerSample};

/// The gap: every reading of the lost roles in `GAP_START_SECS..GAP_END_SECS` is removed.
const GAP_START_SECS: f64 = 3.0;
const GAP_END_SECS: f64 = 4.0;

/// How much further than the intact motion a joint may move in one frame after the gap,
/// metres, beyond its share of the distance the body covered unseen. While every tracker is
/// gone nothing says where the wearer went (the sample walks 1.07 m in the gap), so that
/// distance has to be made up within the recovery: each of its [`RECOVERY_FRAMES`] frames
/// may move a tenth of it more than the motion, plus this margin. Before the fix one frame
/// moved 1.16 m further than the motion (7 cm with a wrist lost, 15 cm with both ankles).
const STEP_MARGIN_M: f32 = 0.05;

/// Frames after the return by which the pose must be back on the intact conversion (before
/// the fix: 10-11).
const CONVERGE_FRAMES: usize = 10;

/// "Back on the intact conversion": every joint within this of the intact pose ...
const CONVERGED_M: f32 = 0.01;
/// ... and the local rotations within this of it on average over the joints, degrees.
const CONVERGED_DEG: f32 = 1.0;

/// Frames checked from the return on.
const CHECKED_FRAMES: usize = 30;

/// What the frames after the gap did, against the intact run.
#[derive(Debug)]
struct Recovery {
    /// How far the body moved while the pelvis tracker was lost (zero when it was not), metres.
    unseen_m: f32,
    /// Largest excess, over all joints and frames from the return on, of a joint's one-frame
    /// displacement over the intact motion's, metres.
    worst_step_excess_m: f32,
    /// Frames after the return before the pose stays back on the intact one (`None`: not
    /// within the frames checked).
    frames_to_converge: Option<usize>,
}

fn without(samples: &[TrackerSample], roles: &[TrackerRole]) -> Vec<TrackerSample> {
    samples
        .iter()
        .filter(|s| {
            !(roles.contains(&s.role) && (GAP_START_SECS..GAP_END_SECS).contains(&s.time_secs))
        })
        .copied()
        .collect()
}

/// Largest distance between the same joint of two frames, metres.
fn joint_distance_m(a: &EngineFrame, b: &EngineFrame) -> f32 {
    a.joints_world
        .iter()
        .zip(&b.joints_world)
        .map(|(x, y)| (x.pos_world - y.pos_world).length())
        .fold(0.0, f32::max)
}

fn angle_deg((x, y): (&glam::Quat, &glam::Quat)) -> f32 {
    (2.0 * x.dot(*y).abs().min(1.0).acos()).to_degrees()
}

/// Largest local rotation difference, degrees.
fn rotation_difference_deg(a: &EngineFrame, b: &EngineFrame) -> f32 {
    a.pose
        .rot_local
        .iter()
        .zip(&b.pose.rot_local)
        .map(angle_deg)
        .fold(0.0, f32::max)
}

/// Mean local rotation difference over the joints (the MPJRE of one frame), degrees.
fn mean_rotation_difference_deg(a: &EngineFrame, b: &EngineFrame) -> f32 {
    a.pose
        .rot_local
        .iter()
        .zip(&b.pose.rot_local)
        .map(angle_deg)
        .sum::<f32>()
        / a.pose.rot_local.len() as f32
}

/// The worst excess, over the joints, of frame `k`'s one-frame step in `gap` over the same
/// step in `intact`, metres.
fn step_excess_m(intact: &[EngineFrame], gap: &[EngineFrame], k: usize) -> f32 {
    let step = |frames: &[EngineFrame], j: usize| {
        (frames[k].joints_world[j].pos_world - frames[k - 1].joints_world[j].pos_world).length()
    };
    (0..gap[k].joints_world.len())
        .map(|j| step(gap, j) - step(intact, j))
        .fold(f32::MIN, f32::max)
}

/// The sample log through two engines, intact and with `lost` gone for the gap, compared.
fn measure(config: EngineConfig, lost: &[TrackerRole]) -> Option<Recovery> {
    let (mut a, mut b) = (engine(config.clone())?, engine(config)?);
    let samples = sample_log();
    let intact = run(&mut a, &samples, |_, _| {});
    let gap = run(&mut b, &without(&samples, lost), |_, _| {});
    assert_eq!(intact.len(), gap.len(), "the gap changes no frame count");
    let gone = gap
        .iter()
        .position(|f| f.time_secs >= GAP_START_SECS)
        .expect("frames in the gap");
    let back = gap
        .iter()
        .position(|f| f.time_secs >= GAP_END_SECS)
        .expect("frames after the gap");
    let role = lost[0].index();
    assert_eq!(
        gap[back - 1].trackers[role],
        TrackerStatus::Lost,
        "lost before the return"
    );
    assert_eq!(
        gap[back].trackers[role],
        TrackerStatus::Ok,
        "back on the first frame with readings"
    );
    let checked = back..(back + CHECKED_FRAMES).min(gap.len());
    let worst_step_excess_m = checked
        .clone()
        .map(|k| step_excess_m(&intact, &gap, k))
        .fold(f32::MIN, f32::max);
    let close = |k: usize| {
        joint_distance_m(&intact[k], &gap[k]) <= CONVERGED_M
            && mean_rotation_difference_deg(&intact[k], &gap[k]) <= CONVERGED_DEG
    };
    let frames_to_converge = checked
        .clone()
        .find(|&k| (k..checked.end).all(close))
        .map(|k| k - back);
    let root_at = |k: usize| intact[k].joints_world[0].pos_world;
    let unseen_m = if lost.contains(&TrackerRole::Pelvis) {
        (root_at(back) - root_at(gone)).length()
    } else {
        0.0
    };
    let recovery = Recovery {
        unseen_m,
        worst_step_excess_m,
        frames_to_converge,
    };
    let (off_m, off_deg) = (
        joint_distance_m(&intact[back], &gap[back]),
        rotation_difference_deg(&intact[back], &gap[back]),
    );
    eprintln!(
        "lost {lost:?}: {recovery:?}; the return frame is {off_m:.3} m and {off_deg:.1} deg from the intact pose"
    );
    Some(recovery)
}

fn assert_recovers(recovery: &Recovery, label: &str) {
    let allowed_m = STEP_MARGIN_M + recovery.unseen_m / RECOVERY_FRAMES as f32;
    assert!(
        recovery.worst_step_excess_m <= allowed_m,
        "{label}: a joint moved {} m further in one frame than the motion, allowed {allowed_m} ({recovery:?})",
        recovery.worst_step_excess_m
    );
    let frames = recovery.frames_to_converge.unwrap_or(usize::MAX);
    assert!(
        frames <= CONVERGE_FRAMES,
        "{label}: back on the tracked motion only after {frames} frames ({recovery:?})"
    );
}

#[test]
fn all_six_trackers_lost_for_a_second_come_back_smoothly() {
    let Some(r) = measure(EngineConfig::default(), &TrackerRole::ALL) else {
        return;
    };
    assert_recovers(&r, "all six");
}

#[test]
fn all_six_lost_at_a_longer_delay_come_back_smoothly() {
    let Some(r) = measure(
        EngineConfig {
            delay: 5,
            ..EngineConfig::default()
        },
        &TrackerRole::ALL,
    ) else {
        return;
    };
    assert_recovers(&r, "all six, delay 5");
}

#[test]
fn a_wrist_lost_for_a_second_comes_back_smoothly() {
    let Some(r) = measure(EngineConfig::default(), &[TrackerRole::LeftWrist]) else {
        return;
    };
    assert_recovers(&r, "left wrist");
}

#[test]
fn the_ankles_lost_for_a_second_come_back_smoothly() {
    let Some(r) = measure(
        EngineConfig::default(),
        &[TrackerRole::LeftAnkle, TrackerRole::RightAnkle],
    ) else {
        return;
    };
    assert_recovers(&r, "both ankles");
}
