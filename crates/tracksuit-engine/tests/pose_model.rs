//! The engine on any [`PoseModel`]: a small deterministic model (`common::pose_model`) drives
//! the whole pipeline without ONNX Runtime, so these checks always run: the slot shown at each
//! delay, one pose for one window on every path (frame by frame, batched, `process`), the body
//! measurements told to the model, a model's root output.

mod common;

use common::pose_model::{ROOT_ABOVE_PELVIS_M, StepModel, slot_angle_rad};
use common::{calibration, run, sample_log, step_engine};
use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame};
use tracksuit_features::{BodyMeasurements, WINDOW_FRAMES};
use tracksuit_math::{Pose, character};
use tracksuit_trackers::{TrackerFrame, TrackerRole, resample};

/// The spine's turn about X, radians.
fn spine_angle_rad(engine: &Engine, frame: &EngineFrame) -> f32 {
    let spine = engine.skeleton().index_of("spine").expect("a spine");
    let q = frame.pose.rot_local[spine];
    2.0 * q.x.atan2(q.w)
}

fn no_ik() -> EngineConfig {
    EngineConfig {
        foot_ik: false,
        wrist_ik: false,
        ..EngineConfig::default()
    }
}

#[test]
fn the_pose_shown_is_the_window_slot_of_the_delay_in_effect() {
    let mut e = step_engine(StepModel::default(), no_ik());
    let frames = run(&mut e, &sample_log(), |engine, n| {
        engine.set_delay(1 + (n / 20) % 10)
    });
    assert!(frames.len() > 241, "the tail of the last delay asked");
    for f in &frames {
        let slot = WINDOW_FRAMES as f32 - f.delay;
        let expected = slot_angle_rad(slot);
        let got = spine_angle_rad(&e, f);
        assert!(
            (got - expected).abs() < 1e-4,
            "delay {}: spine at {got} rad, slot {slot} is {expected}",
            f.delay
        );
    }
    assert!(
        frames.iter().any(|f| f.delay.fract() != 0.0),
        "fractional delays seen"
    );
}

/// The poses and network outputs of `frames` through `engine` one `process` call at a time.
fn processed(engine: &mut Engine, frames: &[TrackerFrame]) -> (Vec<Pose>, Vec<Vec<f32>>) {
    frames
        .iter()
        .map(|f| {
            let out = engine.process(f).expect("runs");
            (out.pose, engine.last_body_output().to_vec())
        })
        .unzip()
}

#[test]
fn one_pose_for_one_window_on_every_path() {
    let config = EngineConfig {
        delay: 4,
        ..EngineConfig::default()
    };
    let samples = sample_log();
    // Frame by frame (push, poll) and batched (push everything, poll_batch of 64).
    let mut single = step_engine(StepModel::default(), config.clone());
    let per_frame = run(&mut single, &samples, |_, _| {});
    let mut batch = step_engine(StepModel::default(), config.clone());
    samples.iter().for_each(|s| batch.push(s));
    batch.finish();
    let mut batched = Vec::new();
    let mut rows = Vec::new();
    loop {
        let frames = batch.poll_batch(64).expect("runs");
        if frames.is_empty() {
            break;
        }
        rows.extend(
            batch
                .last_body_output()
                .chunks_exact(1200)
                .map(<[f32]>::to_vec),
        );
        batched.extend(frames);
    }
    assert_eq!(per_frame.len(), batched.len());
    for (a, b) in per_frame.iter().zip(&batched) {
        assert_eq!(a.time_secs, b.time_secs);
        assert_eq!(a.pose, b.pose, "frame at {} s", a.time_secs);
    }
    // `process` on the resampled frames (no tail: that is `finish`'s) gives the same rows.
    let mut direct = step_engine(StepModel::default(), config);
    let (poses, direct_rows) = processed(&mut direct, &resample(samples, 30.0).expect("ok"));
    assert_eq!(direct_rows[..], rows[..poses.len()]);
    for (pose, frame) in poses.iter().zip(&per_frame) {
        assert_eq!(pose, &frame.pose);
    }
}

#[test]
fn the_ik_only_engine_gives_one_pose_per_window_on_every_path() {
    let base = character::skeleton();
    let ik = || {
        let neutral = Pose::rest(base.len(), glam::Vec3::ZERO);
        Engine::ik_only(
            neutral,
            &base,
            Calibration::default(),
            EngineConfig::default(),
        )
        .expect("starts")
    };
    let samples = sample_log();
    let per_frame = run(&mut ik(), &samples, |_, _| {});
    let mut batch = ik();
    samples.iter().for_each(|s| batch.push(s));
    batch.finish();
    let batched = batch.poll_batch(1000).expect("runs");
    assert_eq!(
        per_frame.len(),
        241,
        "IK alone shows the newest frame: no tail"
    );
    assert_eq!(per_frame.len(), batched.len());
    for (a, b) in per_frame.iter().zip(&batched) {
        assert_eq!(a.pose, b.pose);
    }
}

#[test]
fn the_model_is_told_the_body_of_each_calibration() {
    let model = StepModel::default();
    let told = model.measurements.clone();
    let mut e = step_engine(model, no_ik());
    let base = character::skeleton();
    let measured = |c: &Calibration| {
        *BodyMeasurements::of_skeleton(&c.skeleton(&base))
            .expect("measured")
            .values()
    };
    assert_eq!(
        told.lock().expect("log").last(),
        Some(&measured(&Calibration::default()))
    );
    let tall = calibration(1.2, 0.0);
    assert_ne!(measured(&tall), measured(&Calibration::default()));
    e.set_calibration(tall).expect("valid");
    let expected = measured(e.calibration());
    assert_eq!(told.lock().expect("log").last(), Some(&expected));
}

#[test]
fn a_root_output_places_the_root() {
    let model = StepModel {
        root: true,
        ..StepModel::default()
    };
    let mut e = step_engine(model, no_ik());
    let frames = run(&mut e, &sample_log(), |_, _| {});
    for f in &frames {
        let pelvis = f.targets[TrackerRole::Pelvis.index()].pose_world;
        let above = f.pose.root_pos_world - pelvis.pos_world;
        assert!(
            (above.y - ROOT_ABOVE_PELVIS_M).abs() < 1e-5 && above.x.hypot(above.z) < 1e-5,
            "root {above:?} from the pelvis tracker"
        );
    }
}

#[test]
fn only_an_onnx_engine_gives_its_models_back() {
    assert!(
        step_engine(StepModel::default(), no_ik())
            .into_models()
            .is_none()
    );
    let base = character::skeleton();
    let neutral = Pose::rest(base.len(), glam::Vec3::ZERO);
    let ik = Engine::ik_only(neutral, &base, Calibration::default(), no_ik()).expect("starts");
    assert!(ik.into_models().is_none());
    let Some(e) = common::engine(no_ik()) else {
        return;
    };
    let models = e.into_models().expect("the ONNX models back");
    assert!(models.hand.is_some());
    let again = Engine::new(models, character::skeleton(), no_ik()).expect("starts again");
    assert_eq!(again.skeleton(), &character::skeleton());
}
