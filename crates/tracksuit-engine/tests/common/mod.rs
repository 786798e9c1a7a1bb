//! Shared by the engine's integration tests: the models (trained ones from `models/` when
//! present, else tracksuit-infer's weightless stand-ins) and the project's sample log.

#![allow(dead_code)]

pub mod bodies;
pub mod pose_model;

use std::path::PathBuf;

use tracksuit_engine::{Calibration, Engine, EngineConfig, EngineFrame, Models};
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, Runtime};
use tracksuit_math::character;
pub use tracksuit_testkit::repo_root as root;
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerSample};

/// tracksuit-infer's weightless stand-in model `name` (`crates/tracksuit-infer/tests/data`).
pub fn stand_in(name: &str) -> PathBuf {
    root().join("crates/tracksuit-infer/tests/data").join(name)
}

/// `models/NAME` when trained, else the stand-in of that shape.
pub fn model_path(name: &str, stand_in_name: &str) -> PathBuf {
    let trained = root().join("models").join(name);
    if trained.is_file() {
        trained
    } else {
        stand_in(stand_in_name)
    }
}

/// An engine on the character with the body and hand models; `None` (with a message) when
/// ONNX Runtime is missing.
pub fn engine(config: EngineConfig) -> Option<Engine> {
    if let Err(e) = Runtime::get() {
        tracksuit_testkit::skip(format_args!("{e}"));
        return None;
    }
    let options = ModelOptions::default();
    let body = BodyModel::load(&model_path("body.onnx", "body_like.onnx"), &options)
        .expect("body model loads");
    let hand = HandModel::load(&model_path("hand.onnx", "hand_like.onnx"), &options)
        .expect("hand model loads");
    Some(
        Engine::new(
            Models {
                body,
                hand: Some(hand),
            },
            character::skeleton(),
            config,
        )
        .expect("engine starts"),
    )
}

/// An engine on the character with the deterministic [`pose_model::StepModel`] and no hand
/// model: runs without ONNX Runtime.
pub fn step_engine(model: pose_model::StepModel, config: EngineConfig) -> Engine {
    Engine::with_pose_model(
        Box::new(model),
        None,
        &character::skeleton(),
        Calibration::default(),
        config,
    )
    .expect("engine starts")
}

/// A version-1 calibration file's calibration: `scale` and a wrist offset of `wrist_m`.
pub fn calibration(scale: f32, wrist_m: f32) -> Calibration {
    let offset = |x: f32| serde_json::json!({ "pos_local_m": [x, 0.0, 0.0], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] });
    let json = serde_json::json!({
        "format": "tracksuit calibration",
        "version": 1,
        "scale": scale,
        "offsets": {
            "head": offset(0.0), "pelvis": offset(0.0),
            "left_wrist": offset(wrist_m), "right_wrist": offset(-wrist_m),
            "left_ankle": offset(0.0), "right_ankle": offset(0.0),
        },
    });
    Calibration::from_json_str(&json.to_string(), "test").expect("a valid calibration")
}

/// The readings of `assets/samples/procedural_walk_trackers.csv`.
pub fn sample_log() -> Vec<TrackerSample> {
    let path = root().join("assets/samples/procedural_walk_trackers.csv");
    TrackerLogReader::open(&path, ReadMode::Strict)
        .expect("sample opens")
        .collect::<Result<_, _>>()
        .expect("sample parses")
}

/// Every frame of `samples` through `engine` frame by frame (`poll`), the stream finished at
/// the end; `each` runs after every frame with the count so far.
pub fn run(
    engine: &mut Engine,
    samples: &[TrackerSample],
    mut each: impl FnMut(&mut Engine, usize),
) -> Vec<EngineFrame> {
    let mut out = Vec::new();
    for s in samples {
        engine.push(s);
        while let Some(frame) = engine.poll().expect("models run") {
            out.push(frame);
            each(engine, out.len());
        }
    }
    engine.finish();
    while let Some(frame) = engine.poll().expect("models run") {
        out.push(frame);
    }
    out
}
