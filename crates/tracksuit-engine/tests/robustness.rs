//! Bad input never stops the engine: NaN, dropouts, trackers gone for good, time going
//! backwards, jumps of metres, delay changes. Runs the trained models when `models/` has them,
//! else the weightless stand-ins of tracksuit-infer's tests (the checks are about the
//! pipeline, not the network); skips when ONNX Runtime is missing.

mod common;

use common::{engine, run, sample_log, stand_in};
use glam::Vec3;
use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame, Models, TrackerStatus};
use tracksuit_infer::{BodyModel, ModelOptions, Runtime};
use tracksuit_math::character;
use tracksuit_trackers::{TrackerRole, TrackerSample};

/// Finite everywhere, every joint within 2.5 m of the pelvis, the pelvis on the pelvis tracker path.
fn assert_sane(frames: &[EngineFrame], label: &str) {
    assert!(frames.len() > 200, "{label}: only {} frames", frames.len());
    for f in frames {
        assert!(
            f.pose.is_finite(),
            "{label}: non-finite pose at {}",
            f.time_secs
        );
        let pelvis = f.joints_world[0].pos_world;
        for j in &f.joints_world {
            assert!(
                j.pos_world.is_finite() && (j.pos_world - pelvis).length() < 2.5,
                "{label}: joint flew away at {}",
                f.time_secs
            );
        }
        assert!(
            pelvis.y > 0.3 && pelvis.y < 1.5,
            "{label}: pelvis at {pelvis:?}"
        );
    }
}

#[test]
fn clean_stream_gives_one_frame_per_model_frame() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let frames = run(&mut e, &sample_log(), |_, _| {});
    assert_eq!(frames.len(), 241, "8 s at 30 fps");
    assert_sane(&frames, "clean");
    assert!(frames.iter().all(|f| f.trackers == [TrackerStatus::Ok; 6]));
}

#[test]
fn nan_values_are_dropped_and_counted() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let mut samples = sample_log();
    for (k, s) in samples.iter_mut().enumerate() {
        if k % 17 == 0 {
            s.pose.pos_world.x = f32::NAN;
        }
        if k % 23 == 0 {
            s.pose.rot_world.w = f32::INFINITY;
        }
    }
    let frames = run(&mut e, &samples, |_, _| {});
    assert_sane(&frames, "nan");
    assert!(e.stats().invalid_samples > 300, "{:?}", e.stats());
}

#[test]
fn dropouts_are_held_then_lost_and_a_tracker_gone_for_good_is_flagged() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let samples: Vec<TrackerSample> = sample_log()
        .into_iter()
        .filter(|s| !(s.role == TrackerRole::LeftWrist && (2.0..3.0).contains(&s.time_secs)))
        .filter(|s| !(s.role == TrackerRole::RightAnkle && s.time_secs > 5.0))
        .collect();
    let frames = run(&mut e, &samples, |_, _| {});
    assert_sane(&frames, "dropouts");
    let status_at = |t: f64, role: TrackerRole| {
        frames
            .iter()
            .find(|f| f.time_secs >= t)
            .map(|f| f.trackers[role.index()])
    };
    assert_eq!(
        status_at(2.2, TrackerRole::LeftWrist),
        Some(TrackerStatus::Held)
    );
    assert_eq!(
        status_at(2.9, TrackerRole::LeftWrist),
        Some(TrackerStatus::Lost)
    );
    assert_eq!(
        status_at(3.5, TrackerRole::LeftWrist),
        Some(TrackerStatus::Ok),
        "back when the tracker is"
    );
    assert_eq!(
        status_at(7.5, TrackerRole::RightAnkle),
        Some(TrackerStatus::Lost)
    );
    assert!(
        frames.last().unwrap().time_secs > 7.9,
        "the stream went on to the end"
    );
}

#[test]
fn time_going_backwards_is_dropped() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let mut samples = sample_log();
    for k in (600..samples.len()).step_by(97) {
        samples[k].time_secs -= 0.5;
    }
    let repeated: Vec<TrackerSample> = samples.iter().flat_map(|s| [*s, *s]).collect();
    let frames = run(&mut e, &repeated, |_, _| {});
    assert_sane(&frames, "backwards");
    assert!(e.stats().out_of_order_samples > 10, "{:?}", e.stats());
}

#[test]
fn a_jump_of_metres_is_rejected() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let mut samples = sample_log();
    for s in samples
        .iter_mut()
        .filter(|s| s.role == TrackerRole::RightWrist && (4.0..4.1).contains(&s.time_secs))
    {
        s.pose.pos_world += Vec3::new(4.0, 3.0, 0.0);
    }
    let frames = run(&mut e, &samples, |_, _| {});
    assert_sane(&frames, "jump");
    assert!(e.stats().rejected_jumps >= 2, "{:?}", e.stats());
    let during = frames.iter().find(|f| f.time_secs >= 4.05).unwrap();
    assert_eq!(
        during.trackers[TrackerRole::RightWrist.index()],
        TrackerStatus::Held
    );
}

#[test]
fn delay_changes_between_any_two_frames_without_a_jump_in_time() {
    let Some(mut e) = engine(EngineConfig::default()) else {
        return;
    };
    let frames = run(&mut e, &sample_log(), |engine, n| {
        engine.set_delay(1 + (n * 7) % 10)
    });
    assert_sane(&frames, "delay");
    let dt = 1.0 / 30.0;
    for w in frames.windows(2).skip(10) {
        let advance = (w[1].shown_time_secs - w[0].shown_time_secs) / dt;
        assert!(
            (0.45..=1.55).contains(&advance),
            "shown time advanced {advance} frames at {}",
            w[1].time_secs
        );
    }
}

#[test]
fn the_root_comes_from_the_model_when_it_has_a_root_output() {
    if Runtime::get().is_err() {
        return;
    }
    let options = ModelOptions::default();
    let config = EngineConfig {
        foot_ik: false,
        wrist_ik: false,
        ..EngineConfig::default()
    };
    let frames = |body: &str| {
        let body = BodyModel::load(&stand_in(body), &options).expect("stand-in loads");
        let mut e = Engine::new(
            Models { body, hand: None },
            character::skeleton(),
            config.clone(),
        )
        .expect("engine starts");
        run(&mut e, &sample_log(), |_, _| {})
    };
    let (tracker_root, model_root) = (frames("body_like.onnx"), frames("body_root_like.onnx"));
    assert_eq!(tracker_root.len(), model_root.len());
    // The stand-in's "root" is a slice of its input: not the pelvis tracker, but decodable.
    let moved = tracker_root
        .iter()
        .zip(&model_root)
        .filter(|(a, b)| {
            assert!(b.pose.is_finite());
            (a.joints_world[0].pos_world - b.joints_world[0].pos_world).length() > 1e-3
        })
        .count();
    assert!(
        moved > tracker_root.len() * 9 / 10,
        "root moved on {moved} of {} frames",
        tracker_root.len()
    );
    // The rest of the pose is the same network output.
    let (a, b) = (&tracker_root[100].pose, &model_root[100].pose);
    assert!(
        a.rot_local[1..]
            .iter()
            .zip(&b.rot_local[1..])
            .all(|(x, y)| x.dot(*y).abs() > 1.0 - 1e-6)
    );
}

#[test]
fn a_body_aware_model_reads_the_calibrated_body() {
    if Runtime::get().is_err() {
        return;
    }
    // The stand-in copies its input to its output: at delay 3 the decoded frame holds the body
    // measurements (input columns 900..910) in two joints' 6D slots, so a taller calibrated body
    // must show in the pose.
    let config = EngineConfig {
        delay: 3,
        foot_ik: false,
        wrist_ik: false,
        ..EngineConfig::default()
    };
    let frames = |scale: f32| {
        let body = BodyModel::load(&stand_in("body_aware_like.onnx"), &ModelOptions::default())
            .expect("stand-in loads");
        let calibration = Calibration {
            body: tracksuit_engine::BodyShape::Scaled(scale),
            ..Calibration::default()
        };
        let mut e = Engine::with_calibration(
            Models { body, hand: None },
            &character::skeleton(),
            calibration,
            config.clone(),
        )
        .expect("engine starts");
        run(&mut e, &sample_log(), |_, _| {})
    };
    let (short, tall) = (frames(1.0), frames(1.2));
    assert_eq!(short.len(), tall.len());
    assert!(!short.is_empty());
    let differ = short
        .iter()
        .zip(&tall)
        .filter(|(a, b)| {
            a.pose
                .rot_local
                .iter()
                .zip(&b.pose.rot_local)
                .any(|(x, y)| x.dot(*y).abs() < 1.0 - 1e-4)
        })
        .count();
    assert!(
        differ > short.len() / 2,
        "the pose changed with the body on {differ} of {} frames",
        short.len()
    );
}
