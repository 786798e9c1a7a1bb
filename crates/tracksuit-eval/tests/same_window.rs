//! One pose for one window on every path (issues 12 and 13): the same tracker stream through
//! the frame-by-frame engine ([`Engine::process`]), the batched path `tracksuit convert`
//! drives ([`Engine::push`] then [`Engine::poll_batch`] of 512) and `tracksuit eval`'s
//! [`run_engine`] (the same engine, driven the same way) give the same network outputs, with
//! the default model `models/body_int8.onnx`, to [`TOLERANCE`], and eval shows the engine's
//! own poses. A model whose numbers depend on the batch (dynamic quantisation: activation
//! scales taken over the whole batch) fails this. Skips when ONNX Runtime or the model is
//! missing.

use std::path::PathBuf;

use tracksuit_engine::{Engine, EngineConfig, Models};
use tracksuit_eval::{BodyJoints, run_engine};
use tracksuit_features::WINDOW_FRAMES;
use tracksuit_infer::{BODY_OUTPUT_SIZE, BodyModel, ModelOptions, Runtime};
use tracksuit_math::character;
use tracksuit_trackers::{
    ReadMode, Resampler, ResamplerConfig, TrackerFrame, TrackerLogReader, TrackerSample,
};

/// Largest difference allowed between two paths' outputs for one window (the issue's
/// "to 1e-4 in the network's outputs").
const TOLERANCE: f32 = 1e-4;

/// Largest difference allowed between eval's joint positions and the frame-by-frame engine's,
/// metres: the same network outputs (to [`TOLERANCE`]) through the same IK and kinematics.
const POSITION_TOLERANCE_M: f32 = 1e-4;

/// The converter's batch (`tracksuit-convert`'s `FRAMES_PER_BATCH`).
const CONVERTER_BATCH: usize = 512;

const FPS: f64 = 30.0;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sample_log() -> Vec<TrackerSample> {
    let path = repo_root().join("assets/samples/procedural_walk_trackers.csv");
    TrackerLogReader::open(&path, ReadMode::Strict)
        .expect("sample opens")
        .collect::<Result<_, _>>()
        .expect("sample parses")
}

/// The default model, `None` (with a message) when it or ONNX Runtime is missing.
fn default_model() -> Option<BodyModel> {
    if let Err(e) = Runtime::get() {
        tracksuit_testkit::skip(format_args!("{e}"));
        return None;
    }
    let path = repo_root().join("models/body_int8.onnx");
    if !path.is_file() {
        tracksuit_testkit::skip(format_args!("no {}", path.display()));
        return None;
    }
    Some(BodyModel::load(&path, &ModelOptions::default()).expect("default model loads"))
}

/// An engine on the character with `body`, hands off (only the body network is compared).
fn engine(body: BodyModel) -> Engine {
    let config = EngineConfig {
        hands: false,
        ..EngineConfig::default()
    };
    Engine::new(Models { body, hand: None }, character::skeleton(), config).expect("engine starts")
}

/// The sample's tracker frames at the model rate, as the engine's resampler makes them.
fn tracker_frames(samples: &[TrackerSample]) -> Vec<TrackerFrame> {
    let mut resampler = Resampler::with_config(ResamplerConfig::new(FPS).with_max_gap_secs(0.1))
        .expect("resampler");
    samples.iter().for_each(|s| resampler.push(s));
    resampler.finish();
    std::iter::from_fn(|| resampler.pop_frame()).collect()
}

/// (a) Frame by frame: the output row of each frame.
fn per_frame(engine: &mut Engine, frames: &[TrackerFrame]) -> Vec<Vec<f32>> {
    frames
        .iter()
        .map(|f| {
            engine.process(f).expect("frame runs");
            engine.last_body_output().to_vec()
        })
        .collect()
}

/// (b) As the converter drives the engine: every sample pushed, then batches of 512 polled.
fn converter_batches(engine: &mut Engine, samples: &[TrackerSample]) -> (Vec<f64>, Vec<Vec<f32>>) {
    samples.iter().for_each(|s| engine.push(s));
    engine.finish();
    let (mut times, mut rows) = (Vec::new(), Vec::new());
    loop {
        let frames = engine.poll_batch(CONVERTER_BATCH).expect("batch runs");
        if frames.is_empty() {
            break;
        }
        times.extend(frames.iter().map(|f| f.time_secs));
        rows.extend(
            engine
                .last_body_output()
                .chunks_exact(BODY_OUTPUT_SIZE)
                .map(<[f32]>::to_vec),
        );
    }
    (times, rows)
}

/// (c) As `tracksuit eval` runs a clip: [`run_engine`] on the samples, then the shown body
/// joints and the network outputs of the last batch it ran.
fn eval_run(engine: &mut Engine, samples: &[TrackerSample]) -> tracksuit_eval::ShownMotion {
    run_engine(engine, samples, FPS).expect("eval's run")
}

fn max_difference(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn engine_converter_and_eval_give_one_output_per_window() {
    let (Some(a), Some(b), Some(c)) = (default_model(), default_model(), default_model()) else {
        return;
    };
    let samples = sample_log();
    let frames = tracker_frames(&samples);
    let single = per_frame(&mut engine(a), &frames);
    let (times, batched) = converter_batches(&mut engine(b), &samples);
    assert_eq!(
        times,
        frames.iter().map(|f| f.time_secs).collect::<Vec<_>>(),
        "the engine's resampler makes the same frames"
    );
    let mut eval_engine = engine(c);
    let eval = eval_run(&mut eval_engine, &samples);
    assert_eq!(
        eval.motion.len(),
        frames.len(),
        "eval shows one pose for every frame of the stream"
    );
    let joints = BodyJoints::of(eval_engine.skeleton()).expect("body joints");
    let mut worst_pose_m = 0.0f32;
    let mut reference = engine(default_model().expect("model loads again"));
    for (k, frame) in frames.iter().enumerate() {
        let shown = reference.process(frame).expect("frame runs");
        let (world, _) = joints.select(&shown.joints_world, &shown.pose);
        for (a, b) in world.iter().zip(&eval.motion.world[k]) {
            worst_pose_m = worst_pose_m.max((a.pos_world - b.pos_world).length());
        }
    }
    let (mut worst_batch, mut worst_eval) = (0.0f32, 0.0f32);
    let eval_rows: Vec<&[f32]> = eval_engine
        .last_body_output()
        .chunks_exact(BODY_OUTPUT_SIZE)
        .collect();
    // eval's last batch holds the stream's last frames: line them up with the tail of `single`.
    let tail = frames.len() - eval_rows.len();
    for k in WINDOW_FRAMES..frames.len() {
        worst_batch = worst_batch.max(max_difference(&single[k], &batched[k]));
        if k >= tail {
            worst_eval = worst_eval.max(max_difference(&single[k], eval_rows[k - tail]));
        }
    }
    eprintln!(
        "largest difference from the frame-by-frame engine: converter batches {worst_batch:e}, eval {worst_eval:e} (outputs), eval {worst_pose_m:e} m (joints)"
    );
    assert!(
        single[WINDOW_FRAMES..]
            .iter()
            .any(|row| row.iter().any(|v| v.abs() > 0.1)),
        "the outputs are not all zero"
    );
    assert!(
        worst_batch <= TOLERANCE,
        "the converter's batches change the output by {worst_batch}"
    );
    assert!(
        worst_eval <= TOLERANCE,
        "eval's path changes the output by {worst_eval}"
    );
    assert!(
        worst_pose_m <= POSITION_TOLERANCE_M,
        "eval's poses differ from the engine's by {worst_pose_m} m"
    );
}
