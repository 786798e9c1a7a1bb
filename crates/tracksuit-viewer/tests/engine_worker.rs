//! The engine thread on the simulator, driven only through its commands, as the window drives
//! it: the delay slider reaches the engine, a dropped tracker is held then lost, the IK-only
//! engine runs beside it on request, pausing stops the clip, and "calibrate from motion" gives
//! a new body. The IK-only engine (no ONNX Runtime
//! needed); waits on the wall clock, with generous timeouts.

use std::time::{Duration, Instant};

use tracksuit_engine::{Engine, EngineConfig, FitOptions, TrackerStatus};
use tracksuit_math::{Pose, character};
use tracksuit_mocap::load_clip;
use tracksuit_trackers::TrackerRole;
use tracksuit_viewer::{Command, EngineWorker, Simulator, SimulatorSettings, Snapshot};

fn worker() -> EngineWorker {
    let base = character::skeleton();
    let neutral = Pose::rest(base.len(), base.offsets_in_parent()[0]);
    let config = EngineConfig {
        hands: false,
        ..EngineConfig::default()
    };
    let engine = Engine::ik_only(neutral, &base, Default::default(), config).unwrap();
    let clip =
        load_clip(&tracksuit_testkit::repo_root().join("assets/samples/procedural_walk.bvh"))
            .unwrap();
    let simulator = Simulator::new(clip, "the sample walk", SimulatorSettings::default()).unwrap();
    EngineWorker::start(engine, Box::new(simulator), FitOptions::default(), || {})
}

/// Waits (up to a minute) for a snapshot that passes `test`.
fn wait_for(worker: &EngineWorker, what: &str, test: impl Fn(&Snapshot) -> bool) -> Snapshot {
    let started = Instant::now();
    loop {
        if let Some(s) = worker.latest().filter(|s| test(s)) {
            return s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "waited a minute for {what}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn the_window_drives_the_engine_through_commands() {
    let worker = worker();
    let first = wait_for(&worker, "a first frame", |_| true);
    assert!(first.truth.is_some(), "the simulator gives the ghost");
    assert_eq!(first.body.version, 1);

    worker.send(Command::SetConfig(EngineConfig {
        delay: 1,
        hands: false,
        ..EngineConfig::default()
    }));
    wait_for(&worker, "the delay at 1", |s| s.frame.delay <= 1.01);

    worker.send(Command::DropTracker(TrackerRole::LeftWrist, 3.0));
    let dropped = wait_for(&worker, "the dropped wrist held or lost", |s| {
        s.readings[TrackerRole::LeftWrist.index()].is_none()
            && s.frame.trackers[TrackerRole::LeftWrist.index()] != TrackerStatus::Ok
    });
    let age = dropped.reading_age_secs[TrackerRole::LeftWrist.index()];
    assert!(age > 0.0 && age < 3.5, "the dropped wrist's age: {age} s");
    assert_eq!(dropped.reading_age_secs[TrackerRole::Head.index()], 0.0);

    worker.send(Command::SetIkOnlyBeside(true));
    let beside = wait_for(&worker, "the IK-only engine's joints", |s| {
        s.ik_only.is_some()
    });
    assert_eq!(
        beside.ik_only.as_ref().map(Vec::len),
        Some(beside.frame.joints_world.len())
    );
    worker.send(Command::SetIkOnlyBeside(false));
    wait_for(&worker, "the IK-only engine gone", |s| s.ik_only.is_none());

    worker.send(Command::SetPlaying(false));
    let paused = wait_for(&worker, "the pause", |s| !s.playing);
    std::thread::sleep(Duration::from_millis(300));
    let later = worker.latest().unwrap();
    assert!(
        (later.clip_secs - paused.clip_secs).abs() < 1e-4,
        "the clip moved while paused"
    );
    worker.send(Command::SetPlaying(true));

    let ready = wait_for(&worker, "5 s of motion", |s| {
        s.calibration_window_secs >= 5.5
    });
    worker.send(Command::CalibrateFromMotion);
    let calibrated = wait_for(&worker, "a calibration", |s| {
        s.body.version > ready.body.version
    });
    let lines = calibrated.body.lines.join("\n");
    assert!(lines.contains("height"), "{lines}");
    assert!(lines.contains("thigh"), "{lines}");
}
