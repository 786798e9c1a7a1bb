//! Each [`EngineFrame`] carries the joint targets the pose was solved for (after calibration,
//! guard and filter), at the shown time, with their trackers' status.

mod common;

use common::{engine, run, sample_log};
use glam::{Quat, Vec3};
use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame, TrackerStatus};
use tracksuit_math::{Pose, character};
use tracksuit_trackers::{TrackerPose, TrackerRole, TrackerSample, resample};

fn unfiltered(delay: usize) -> EngineConfig {
    EngineConfig {
        delay,
        filter: false,
        foot_lock: false,
        ..EngineConfig::default()
    }
}

#[test]
fn the_targets_are_the_calibrated_readings_of_the_frame() {
    let base = character::skeleton();
    let calibration = Calibration::default();
    let neutral = Pose::rest(base.len(), Vec3::ZERO);
    let mut e = Engine::ik_only(neutral, &base, calibration, unfiltered(1)).expect("starts");
    let samples = sample_log();
    let frames = run(&mut e, &samples, |_, _| {});
    let resampled = resample(samples, 30.0).expect("resamples");
    assert_eq!(frames.len(), resampled.len());
    for (frame, readings) in frames.iter().zip(&resampled) {
        for role in TrackerRole::ALL {
            let target = frame.targets[role.index()];
            let reading = readings.pose(role).expect("a clean log");
            let joint = e.calibration().joint_from_tracker(role, reading);
            assert!((target.pose_world.pos_world - joint.pos_world).length() < 1e-6);
            assert!(target.pose_world.rot_world.dot(joint.rot_world).abs() > 1.0 - 1e-6);
            assert_eq!(target.status, TrackerStatus::Ok);
        }
    }
}

#[test]
fn the_ik_reaches_the_wrist_targets_and_a_lost_tracker_is_flagged() {
    let Some(mut e) = engine(unfiltered(1)) else {
        return;
    };
    let samples: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| !(s.role == TrackerRole::LeftWrist && (3.0..5.0).contains(&s.time_secs)))
        .collect();
    let frames = run(&mut e, &samples, |_, _| {});
    let skeleton = e.skeleton();
    let joint = |name: &str| skeleton.index_of(name).expect(name);
    let (shoulder, elbow, hand) = (
        joint("left_upper_arm"),
        joint("left_lower_arm"),
        joint("left_hand"),
    );
    let offsets = skeleton.offsets_in_parent();
    let arm_m = offsets[elbow].length() + offsets[hand].length();
    let role = TrackerRole::LeftWrist.index();
    // Wrist IK bends the elbow only: a target farther from the shoulder than the arm is long
    // cannot be reached. On the sample walk the arms hang nearly straight and the network's
    // shoulder sits a little off, so that is about two thirds of the frames (78 of 241 reachable).
    let reachable: Vec<_> = frames
        .iter()
        .filter(|f| {
            let target = f.targets[role].pose_world.pos_world;
            (target - f.joints_world[shoulder].pos_world).length() < arm_m - 0.002
        })
        .collect();
    let reached = reachable
        .iter()
        .filter(|f| {
            (f.joints_world[hand].pos_world - f.targets[role].pose_world.pos_world).length() < 0.01
        })
        .count();
    assert!(
        reachable.len() >= 30 && reached > reachable.len() * 9 / 10,
        "the hand is on its target in {reached} of the {} frames it can reach (of {})",
        reachable.len(),
        frames.len()
    );
    let at = |t: f64| frames.iter().find(|f| f.time_secs >= t).expect("a frame");
    assert_eq!(at(3.3).targets[role].status, TrackerStatus::Held);
    assert_eq!(at(4.5).targets[role].status, TrackerStatus::Lost);
    assert_eq!(at(5.5).targets[role].status, TrackerStatus::Ok);
    let held = at(4.5).targets[role].pose_world;
    assert!(held.is_finite() && held != TrackerPose::new(Vec3::ZERO, Quat::IDENTITY));
}

#[test]
fn at_a_delay_the_targets_are_those_of_the_shown_time() {
    let (Some(mut newest), Some(mut delayed)) = (engine(unfiltered(1)), engine(unfiltered(5)))
    else {
        return;
    };
    let samples: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| !(s.role == TrackerRole::Head && (2.0..3.0).contains(&s.time_secs)))
        .collect();
    let (now, late): (Vec<EngineFrame>, Vec<EngineFrame>) = (
        run(&mut newest, &samples, |_, _| {}),
        run(&mut delayed, &samples, |_, _| {}),
    );
    let head = |f: &EngineFrame| f.trackers[TrackerRole::Head.index()];
    let returned =
        |j: usize| head(&now[j]) == TrackerStatus::Ok && head(&now[j - 1]) != head(&now[j]);
    for (k, frame) in late.iter().enumerate().skip(4) {
        // On a return the held frames are replaced by the returned one (the shown pose never
        // goes back to stale readings), so the shown frame is not the old one for a while.
        if (k - 3..=k.min(now.len() - 1)).any(returned) {
            continue;
        }
        let shown = &now[k - 4];
        assert!((frame.shown_time_secs - shown.time_secs).abs() < 1e-9);
        for role in [TrackerRole::Head, TrackerRole::RightWrist] {
            let (a, b) = (frame.targets[role.index()], shown.targets[role.index()]);
            assert_eq!(a.status, b.status, "frame {k}");
            assert!((a.pose_world.pos_world - b.pose_world.pos_world).length() < 1e-6);
        }
    }
    assert!(
        late.iter()
            .any(|f| f.targets[TrackerRole::Head.index()].status == TrackerStatus::Held)
    );
}
