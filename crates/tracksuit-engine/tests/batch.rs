//! The batched offline path ([`Engine::poll_batch`]) gives the frames of the per-frame path, and
//! [`Engine::reset`] makes an engine ready for another log. Runs the trained models when
//! `models/` has them, else tracksuit-infer's weightless stand-ins; skips without ONNX Runtime.

use std::path::{Path, PathBuf};

use tracksuit_engine::{Engine, EngineConfig, EngineFrame, Models};
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, Runtime};
use tracksuit_math::character;
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerSample};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn model_path(name: &str, stand_in: &str) -> PathBuf {
    let trained = root().join("models").join(name);
    if trained.is_file() { trained } else { root().join("crates/tracksuit-infer/tests/data").join(stand_in) }
}

fn engine(config: EngineConfig) -> Option<Engine> {
    if let Err(e) = Runtime::get() {
        eprintln!("skipping: {e}");
        return None;
    }
    let options = ModelOptions::default();
    let body = BodyModel::load(&model_path("body.onnx", "body_like.onnx"), &options).expect("body model loads");
    let hand = HandModel::load(&model_path("hand.onnx", "hand_like.onnx"), &options).expect("hand model loads");
    Some(Engine::new(Models { body, hand: Some(hand) }, character::skeleton(), config).expect("engine starts"))
}

fn sample_log() -> Vec<TrackerSample> {
    let path = root().join("assets/samples/procedural_walk_trackers.csv");
    TrackerLogReader::open(&path, ReadMode::Strict).expect("sample opens").collect::<Result<_, _>>().expect("sample parses")
}

fn frame_by_frame(engine: &mut Engine, samples: &[TrackerSample]) -> Vec<EngineFrame> {
    let mut out = Vec::new();
    for s in samples {
        engine.push(s);
        while let Some(frame) = engine.poll().expect("models run") {
            out.push(frame);
        }
    }
    engine.finish();
    while let Some(frame) = engine.poll().expect("models run") {
        out.push(frame);
    }
    out
}

fn batched(engine: &mut Engine, samples: &[TrackerSample], chunk: usize, batch: usize) -> Vec<EngineFrame> {
    let mut out = Vec::new();
    let mut drain = |engine: &mut Engine, out: &mut Vec<EngineFrame>| loop {
        let frames = engine.poll_batch(batch).expect("models run");
        if frames.is_empty() {
            break;
        }
        out.extend(frames);
    };
    for part in samples.chunks(chunk) {
        part.iter().for_each(|s| engine.push(s));
        drain(engine, &mut out);
    }
    engine.finish();
    drain(engine, &mut out);
    out
}

/// Largest difference of any joint's world position, metres.
fn max_joint_difference_m(a: &[EngineFrame], b: &[EngineFrame]) -> f32 {
    assert_eq!(a.len(), b.len(), "frame counts differ");
    a.iter()
        .zip(b)
        .flat_map(|(fa, fb)| {
            assert_eq!(fa.time_secs, fb.time_secs);
            assert_eq!(fa.shown_time_secs, fb.shown_time_secs);
            fa.joints_world.iter().zip(&fb.joints_world).map(|(ja, jb)| (ja.pos_world - jb.pos_world).length())
        })
        .fold(0.0, f32::max)
}

#[test]
fn batches_give_the_frames_of_the_per_frame_path() {
    let config = EngineConfig { delay: 5, ..EngineConfig::default() };
    let (Some(mut single), Some(mut batch)) = (engine(config.clone()), engine(config)) else { return };
    let samples = sample_log();
    let expected = frame_by_frame(&mut single, &samples);
    let got = batched(&mut batch, &samples, 500, 64);
    assert!(expected.len() > 200);
    let diff = max_joint_difference_m(&expected, &got);
    assert!(diff < 1e-4, "batched joints differ by {diff} m");
    assert!(got.iter().any(|f| f.pose.rot_local.iter().skip(1).any(|q| q.w < 0.999)), "the pose is not the rest pose");
}

#[test]
fn reset_starts_a_new_log_as_a_fresh_engine_would() {
    let (Some(mut fresh), Some(mut reused)) = (engine(EngineConfig::default()), engine(EngineConfig::default())) else { return };
    let samples = sample_log();
    let expected = batched(&mut fresh, &samples, 1000, 256);
    batched(&mut reused, &samples[..2000], 1000, 256);
    reused.reset().expect("reset");
    let got = batched(&mut reused, &samples, 1000, 256);
    assert_eq!(got.last().map(|f| f.stats.frames), Some(expected.len() as u64), "counts start again");
    assert!(max_joint_difference_m(&expected, &got) < 1e-4);
}

#[test]
fn an_empty_batch_is_no_frames() {
    let Some(mut e) = engine(EngineConfig::default()) else { return };
    assert!(e.poll_batch(256).expect("nothing to run").is_empty());
    assert!(e.process_batch(&[]).expect("nothing to run").is_empty());
}
