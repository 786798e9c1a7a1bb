//! `tracksuit bench [--frames N]`: per-stage and whole-frame latency of the engine, p50 and
//! p99 in microseconds, as JSON.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use crate::arg_bounds::{self, capped_threads};
use crate::output::shown;
use tracksuit_engine::{Engine, EngineConfig, Models, StageTimes};
use tracksuit_infer::resolve_model_path as resolve;
use tracksuit_infer::{BodyModel, HandModel, ModelOptions};
use tracksuit_math::character;
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerSample, resample};

/// Arguments of `tracksuit bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Frames to time (the tracker log is looped, shifted in time).
    #[arg(long, default_value_t = 3000, value_parser = arg_bounds::bench_frames)]
    frames: usize,
    /// Body model (the default is the int8 fast path of models/body.onnx).
    #[arg(long, default_value = "models/body_int8.onnx")]
    model: PathBuf,
    /// Hand model.
    #[arg(long, default_value = "models/hand.onnx")]
    hand_model: PathBuf,
    /// Tracker log to replay.
    #[arg(long, default_value = "assets/samples/procedural_walk_trackers.csv")]
    log: PathBuf,
    /// ONNX Runtime intra-op threads (capped at twice the cores).
    #[arg(long, default_value_t = 1, value_parser = arg_bounds::thread_count)]
    threads: usize,
    /// Leave the hands where the network put them (no wrist IK).
    #[arg(long)]
    no_wrist_ik: bool,
}

fn percentiles(mut values: Vec<f32>) -> serde_json::Value {
    values.sort_by(f32::total_cmp);
    let at = |q: f64| {
        values
            .get(((values.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0.0)
    };
    serde_json::json!({ "p50_us": at(0.5), "p99_us": at(0.99) })
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode> {
    let threads = capped_threads("threads", args.threads);
    let options = ModelOptions {
        intra_threads: threads,
    };
    let models = Models {
        body: BodyModel::load(&resolve(&args.model), &options)?,
        hand: Some(HandModel::load(&resolve(&args.hand_model), &options)?),
    };
    let config = EngineConfig {
        wrist_ik: !args.no_wrist_ik,
        ..EngineConfig::default()
    };
    let mut engine = Engine::new(models, character::skeleton(), config)?;
    let samples: Vec<TrackerSample> =
        TrackerLogReader::open(&args.log, ReadMode::Strict)?.collect::<Result<_, _>>()?;
    let frames = resample(samples, 30.0)?;
    anyhow::ensure!(!frames.is_empty(), "{} has no frames", shown(&args.log));
    let span = frames.last().map_or(0.0, |f| f.time_secs) + 1.0 / 30.0;
    let mut times: Vec<StageTimes> = Vec::with_capacity(args.frames);
    for k in 0..args.frames + 30 {
        let mut frame = *frames.get(k % frames.len()).context("frame")?;
        frame.time_secs += span * (k / frames.len()) as f64;
        let out = engine.process(&frame)?;
        if k >= 30 {
            times.push(out.times);
        }
    }
    let stage = |f: fn(&StageTimes) -> f32| percentiles(times.iter().map(f).collect());
    let report = serde_json::json!({
        "stages": {
            "features": stage(|t| t.features_us),
            "body_model": stage(|t| t.body_us),
            "hand_model": stage(|t| t.hands_us),
            "ik": stage(|t| t.ik_us),
            "fk": stage(|t| t.fk_us),
        },
        "frame": stage(|t| t.frame_us),
        "frames": times.len(),
        "threads": threads,
        "model": args.model.display().to_string(),
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(ExitCode::SUCCESS)
}
