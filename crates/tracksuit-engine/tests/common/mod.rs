//! Shared by the engine's integration tests: the models (trained ones from `models/` when
//! present, else tracksuit-infer's weightless stand-ins) and the project's sample log.

#![allow(dead_code)]

use std::path::PathBuf;

use tracksuit_engine::{Engine, EngineConfig, EngineFrame, Models};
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
