//! Offline conversion end to end: the sample tracker log read, run through the batched engine
//! (int8 body model, hand model, filter, foot and wrist IK) and written as a .glb, in model
//! frames per second; beside it the same log frame by frame through the real-time path, so the
//! batching gain reads as a ratio within one run. One ONNX Runtime thread (as each folder
//! worker uses on a 2-core machine).

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tracksuit_convert::Converter;
use tracksuit_engine::{Engine, EngineConfig, Models};
use tracksuit_export::OutputFormat;
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, Runtime};
use tracksuit_math::character;
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerSample};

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

fn engine() -> Option<Engine> {
    let options = ModelOptions { intra_threads: 1 };
    let body = BodyModel::load(&model("body_int8.onnx", "body_like.onnx"), &options).ok()?;
    let hand = HandModel::load(&model("hand.onnx", "hand_like.onnx"), &options).ok()?;
    let config = EngineConfig {
        delay: 5,
        ..EngineConfig::default()
    };
    Engine::new(
        Models {
            body,
            hand: Some(hand),
        },
        character::skeleton(),
        config,
    )
    .ok()
}

fn bench_convert(c: &mut Criterion) {
    if Runtime::get().is_err() {
        eprintln!("skipping: ONNX Runtime not found");
        return;
    }
    let (Some(batched), Some(mut per_frame)) = (engine(), engine()) else {
        eprintln!("skipping: models do not load");
        return;
    };
    let log = root().join("assets/samples/procedural_walk_trackers.csv");
    let Ok(tmp) = tempfile::tempdir() else { return };
    let glb = tmp.path().join("walk.glb");
    let mut converter = Converter::new(batched, 30.0, ReadMode::Strict);
    let Ok(report) = converter.convert(&log, &glb, OutputFormat::Glb, &|_| {}, &|| false) else {
        eprintln!("skipping: the sample does not convert");
        return;
    };
    let mut group = c.benchmark_group("convert");
    group.throughput(Throughput::Elements(report.model_frames));
    group.sample_size(20);
    group.bench_function("sample_to_glb_batched", |b| {
        b.iter(|| {
            converter
                .convert(black_box(&log), &glb, OutputFormat::Glb, &|_| {}, &|| false)
                .map(|r| r.model_frames)
        })
    });
    let samples: Vec<TrackerSample> = TrackerLogReader::open(&log, ReadMode::Strict)
        .and_then(|r| r.collect())
        .unwrap_or_default();
    group.bench_function("sample_engine_frame_by_frame", |b| {
        b.iter(|| {
            let _ = per_frame.reset();
            let mut frames = 0u64;
            for s in &samples {
                per_frame.push(s);
                while let Ok(Some(_)) = per_frame.poll() {
                    frames += 1;
                }
            }
            per_frame.finish();
            while let Ok(Some(_)) = per_frame.poll() {
                frames += 1;
            }
            frames
        })
    });
    group.finish();
}

criterion_group!(benches, bench_convert);
criterion_main!(benches);
