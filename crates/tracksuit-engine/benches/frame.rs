//! The engine per stage and per whole frame (trained models from `models/` when present,
//! else tracksuit-infer's weightless stand-ins). Compare stages as ratios within one run.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use tracksuit_engine::{Engine, EngineConfig, Limbs, Models};
use tracksuit_features::BodyMeasurements;
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, Runtime};
use tracksuit_math::{Pose, character, forward_kinematics};
use tracksuit_trackers::{ReadMode, TrackerFrame, TrackerLogReader, TrackerPose, resample};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn model(name: &str, stand_in: &str) -> PathBuf {
    let trained = root().join("models").join(name);
    if trained.is_file() {
        trained
    } else {
        root()
            .join("crates/tracksuit-infer/tests/data")
            .join(stand_in)
    }
}

fn frames() -> Vec<TrackerFrame> {
    let log = root().join("assets/samples/procedural_walk_trackers.csv");
    let samples: Vec<_> = TrackerLogReader::open(&log, ReadMode::Strict)
        .and_then(|r| r.collect())
        .unwrap_or_default();
    resample(samples, 30.0).unwrap_or_default()
}

fn bench_stages(c: &mut Criterion) {
    if Runtime::get().is_err() {
        eprintln!("skipping: ONNX Runtime not found");
        return;
    }
    let options = ModelOptions::default();
    let (Ok(mut body), Ok(mut hand)) = (
        BodyModel::load(&model("body.onnx", "body_like.onnx"), &options),
        HandModel::load(&model("hand.onnx", "hand_like.onnx"), &options),
    ) else {
        eprintln!("skipping: models do not load");
        return;
    };
    if let Ok(measurements) = BodyMeasurements::of_skeleton(&character::skeleton()) {
        body.set_body_measurements(measurements.values());
    }
    let window = vec![0.1f32; 900];
    let mut body_out = vec![0.0; 1200];
    c.bench_function("stage/body_model", |b| {
        b.iter(|| body.run_into(black_box(&window), 1, &mut body_out))
    });
    let context = vec![0.1f32; 360];
    let mut hand_out = vec![0.0; 180];
    c.bench_function("stage/hand_model", |b| {
        b.iter(|| hand.run_into(black_box(&context), 1, &mut hand_out))
    });

    let skeleton = character::skeleton();
    let pose = Pose::rest(skeleton.len(), glam::Vec3::new(0.0, 0.95, 0.0));
    let world = forward_kinematics(&skeleton, &pose);
    let targets: [TrackerPose; 6] = std::array::from_fn(|k| {
        let j = skeleton.index_of(character::TRACKED_JOINTS[k]).unwrap_or(0);
        TrackerPose::new(
            world[j].pos_world + glam::Vec3::new(0.02, -0.03, 0.01),
            world[j].rot_world,
        )
    });
    let limbs = Limbs::of(&skeleton).expect("character limbs");
    let config = EngineConfig::default();
    c.bench_function("stage/foot_ik", |b| {
        b.iter(|| {
            let mut p = pose.clone();
            limbs.apply(&skeleton, &mut p, black_box(&targets), &config);
            p
        })
    });
    c.bench_function("stage/fk", |b| {
        b.iter(|| forward_kinematics(&skeleton, black_box(&pose)))
    });

    let frames = frames();
    let models = Models {
        body,
        hand: Some(hand),
    };
    let Ok(mut engine) = Engine::new(models, skeleton, EngineConfig::default()) else {
        return;
    };
    let span = frames.last().map_or(1.0, |f| f.time_secs + 1.0 / 30.0);
    let mut k = 0usize;
    c.bench_function("frame/whole", |b| {
        b.iter(|| {
            let mut f = frames[k % frames.len()];
            f.time_secs += span * (k / frames.len()) as f64;
            k += 1;
            engine.process(&f)
        })
    });
}

criterion_group!(benches, bench_stages);
criterion_main!(benches);
