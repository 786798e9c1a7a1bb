//! Instruction counts of the engine's per-frame stages and of the whole frame, under valgrind
//! (callgrind, through gungraun): the CI guard that timing noise cannot trip.
//!
//! Every benchmark runs [`FRAMES`] consecutive frames of one stage on the sample walk
//! (`assets/samples/procedural_walk.bvh` at 30 Hz, trackers at the joints). Everything else
//! happens in the setup functions, which callgrind does not count: loading the ONNX Runtime
//! and the models, building the inputs, and a few warm-up runs (so the one-off work of a first
//! run, such as ONNX Runtime's arena growth, stays out). ONNX Runtime runs with one intra-op
//! thread (`ModelOptions::default()`): its idle threads execute nothing measured.
//!
//! Callgrind starts with instrumentation off (`--instr-atstart=no`) and each setup switches it
//! on as its last step ([`callgrind_start_instrumentation`]): uninstrumented, loading the
//! runtime and a session takes seconds instead of a minute, and the counts moved by at most
//! 0.2 % (callgrind still counts only inside the benchmark function).
//!
//! Run it through `scripts/check-instructions`, which compares the counts with the committed
//! baseline `benches/baselines/instructions.json` (`--update` rewrites it). Needs valgrind and
//! `gungraun-runner` of the same version as the `gungraun` library (see the workspace
//! Cargo.toml); `cargo bench ... -- --test` runs each benchmark once without valgrind.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use gungraun::{
    Callgrind, LibraryBenchmarkConfig, library_benchmark, library_benchmark_group, main,
};
use tracksuit_engine::{Engine, EngineConfig, EngineFrame, Limbs, Models};
use tracksuit_features::{
    BodyMeasurements, FeatureWindow, PoseEncoding, WINDOW_FEATURES, WINDOW_FRAMES, frame_features,
};
use tracksuit_infer::{
    BODY_OUTPUT_SIZE, BODY_POSE_6D, BodyModel, HAND_CONTEXT, HAND_OUTPUT_SIZE, HandModel,
    ModelOptions,
};
use tracksuit_math::character::tracked_joint_indices;
use tracksuit_math::{Pose, Skeleton, character, forward_kinematics};
use tracksuit_mocap::virtual_trackers::trackers_at_joints;
use tracksuit_mocap::{Clip, load_clip};
use tracksuit_trackers::{TrackerFrame, TrackerPose, TrackerRole};

/// Frames measured per benchmark (the counts in the baseline are for this many frames).
const FRAMES: usize = 10;
/// Runs of a model or frames of the engine before the measured ones.
const WARMUP_RUNS: usize = 3;
/// The model's frame rate.
const RATE_HZ: f32 = 30.0;

type Trackers = [TrackerPose; TrackerRole::COUNT];

/// Callgrind's client request code `VG_USERREQ__START_INSTRUMENTATION` (valgrind/callgrind.h:
/// the tool base `('C' << 24) | ('T' << 16)`, fifth request).
#[cfg(target_arch = "x86_64")]
const CALLGRIND_START_INSTRUMENTATION: u64 = (((b'C' as u64) << 24) | ((b'T' as u64) << 16)) + 4;

/// Switches callgrind's instrumentation on (`CALLGRIND_START_INSTRUMENTATION` of
/// valgrind/callgrind.h); a no-op outside valgrind. The valgrind-requests crate does the same
/// but needs libclang to build; this is the amd64 request sequence of valgrind.h.
fn callgrind_start_instrumentation() {
    #[cfg(target_arch = "x86_64")]
    {
        let request: [u64; 6] = [CALLGRIND_START_INSTRUMENTATION, 0, 0, 0, 0, 0];
        // SAFETY: valgrind's client request preamble: the four rotations of rdi add up to 128
        // bits (rdi unchanged) and `xchg rbx, rbx` is a no-op, so natively nothing changes but
        // the flags; under valgrind the core reads the six words at rax and writes the result
        // to rdx. No stack is used.
        unsafe {
            std::arch::asm!(
                "rol rdi, 3",
                "rol rdi, 13",
                "rol rdi, 61",
                "rol rdi, 51",
                "xchg rbx, rbx",
                in("rax") request.as_ptr(),
                inout("rdx") 0u64 => _,
                options(nostack),
            );
        }
    }
}

/// Stops the benchmark with a clear message (the guard must fail loudly when it cannot measure).
fn fail(what: &str, error: impl std::fmt::Display) -> ! {
    eprintln!("frame_instructions: {what}: {error}");
    std::process::exit(2)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The sample walk on the character at the model's rate.
fn walk() -> Clip {
    let path = root().join("assets/samples/procedural_walk.bvh");
    let clip = load_clip(&path)
        .unwrap_or_else(|e| fail("loading the sample walk", e))
        .resampled(RATE_HZ);
    if clip.len() < 2 * WINDOW_FRAMES + FRAMES + WARMUP_RUNS + 2 {
        fail(
            "the sample walk",
            format!("{} frames is too short", clip.len()),
        );
    }
    clip
}

/// The six trackers at the joints, every frame of `clip`.
fn walk_trackers(clip: &Clip) -> Vec<Trackers> {
    let tracked =
        tracked_joint_indices(&clip.skeleton).unwrap_or_else(|e| fail("tracked joints", e));
    clip.poses
        .iter()
        .map(|pose| trackers_at_joints(&forward_kinematics(&clip.skeleton, pose), &tracked))
        .collect()
}

/// The body model, told the character's body (a body-aware model reads it after every window).
fn load_body(name: &str) -> BodyModel {
    let path = root().join("models").join(name);
    let mut body = BodyModel::load(&path, &ModelOptions::default())
        .unwrap_or_else(|e| fail(&format!("loading {}", path.display()), e));
    let measurements = BodyMeasurements::of_skeleton(&character::skeleton())
        .unwrap_or_else(|e| fail("body measurements", e));
    body.set_body_measurements(measurements.values());
    body
}

fn load_hand() -> HandModel {
    let path = root().join("models/hand.onnx");
    HandModel::load(&path, &ModelOptions::default())
        .unwrap_or_else(|e| fail(&format!("loading {}", path.display()), e))
}

/// Features stage: the trackers of consecutive frames, a window already full.
struct FeaturesInput {
    trackers: Vec<Trackers>,
    window: FeatureWindow,
    window_input: Box<[f32; WINDOW_FEATURES]>,
}

fn setup_features() -> FeaturesInput {
    let trackers = walk_trackers(&walk());
    let mut window = FeatureWindow::new();
    for pair in trackers[..=WINDOW_FRAMES].windows(2) {
        window.push(&frame_features(&pair[0], &pair[1], 1.0 / RATE_HZ));
    }
    let measured = trackers[WINDOW_FRAMES..=WINDOW_FRAMES + FRAMES].to_vec();
    callgrind_start_instrumentation();
    FeaturesInput {
        trackers: measured,
        window,
        window_input: Box::new([0.0; WINDOW_FEATURES]),
    }
}

// The 90 features of each frame, pushed into the 10-frame window and written out as the body
// model's input.
#[library_benchmark]
#[bench::walk(setup = setup_features)]
fn features(mut input: FeaturesInput) -> FeaturesInput {
    for pair in input.trackers.windows(2) {
        input.window.push(&frame_features(
            black_box(&pair[0]),
            black_box(&pair[1]),
            1.0 / RATE_HZ,
        ));
        input.window.write_to(&mut input.window_input);
        black_box(&input.window_input);
    }
    input
}

/// Body model stage: the model and the windows of consecutive frames.
struct BodyInput {
    model: BodyModel,
    windows: Vec<[f32; WINDOW_FEATURES]>,
    output: Vec<f32>,
}

/// The body model's input windows of `count` consecutive frames of the walk.
fn walk_windows(count: usize) -> Vec<[f32; WINDOW_FEATURES]> {
    let trackers = walk_trackers(&walk());
    let mut window = FeatureWindow::new();
    let mut windows = Vec::with_capacity(count);
    for (k, pair) in trackers.windows(2).enumerate() {
        window.push(&frame_features(&pair[0], &pair[1], 1.0 / RATE_HZ));
        if k + 1 >= WINDOW_FRAMES && windows.len() < count {
            let mut input = [0.0; WINDOW_FEATURES];
            window.write_to(&mut input);
            windows.push(input);
        }
    }
    windows
}

fn setup_body(name: &str) -> BodyInput {
    let mut model = load_body(name);
    let windows = walk_windows(FRAMES + WARMUP_RUNS);
    let mut output = vec![0.0; BODY_OUTPUT_SIZE];
    for window in &windows[..WARMUP_RUNS] {
        model
            .run_into(&window[..], 1, &mut output)
            .unwrap_or_else(|e| fail("body model warm-up", e));
    }
    let windows = windows[WARMUP_RUNS..].to_vec();
    callgrind_start_instrumentation();
    BodyInput {
        model,
        windows,
        output,
    }
}

// One run of the body model per frame (batch 1), int8 (the default fast path) and fp32.
#[library_benchmark]
#[bench::int8(args = ("body_int8.onnx"), setup = setup_body)]
#[bench::fp32(args = ("body.onnx"), setup = setup_body)]
fn body_model(mut input: BodyInput) -> BodyInput {
    for window in &input.windows {
        if let Err(e) = input
            .model
            .run_into(black_box(&window[..]), 1, &mut input.output)
        {
            fail("body model", e);
        }
    }
    input
}

/// Hand model stage: the model and the decoded-window contexts (three frames' body 6D).
struct HandInput {
    model: HandModel,
    contexts: Vec<Vec<f32>>,
    output: Vec<f32>,
}

fn setup_hand() -> HandInput {
    let clip = walk();
    let encoding = PoseEncoding::body(&clip.skeleton).unwrap_or_else(|e| fail("body encoding", e));
    let contexts: Vec<Vec<f32>> = clip.poses[WINDOW_FRAMES..]
        .windows(3)
        .take(FRAMES + WARMUP_RUNS)
        .map(|poses| {
            let mut context = vec![0.0; HAND_CONTEXT];
            for (pose, out) in poses.iter().zip(context.chunks_exact_mut(BODY_POSE_6D)) {
                encoding.encode(pose, out);
            }
            context
        })
        .collect();
    let mut model = load_hand();
    let mut output = vec![0.0; HAND_OUTPUT_SIZE];
    for context in &contexts[..WARMUP_RUNS] {
        model
            .run_into(context, 1, &mut output)
            .unwrap_or_else(|e| fail("hand model warm-up", e));
    }
    let contexts = contexts[WARMUP_RUNS..].to_vec();
    callgrind_start_instrumentation();
    HandInput {
        model,
        contexts,
        output,
    }
}

// One run of the hand model per frame (batch 1).
#[library_benchmark]
#[bench::walk(setup = setup_hand)]
fn hand_model(mut input: HandInput) -> HandInput {
    for context in &input.contexts {
        if let Err(e) = input
            .model
            .run_into(black_box(context), 1, &mut input.output)
        {
            fail("hand model", e);
        }
    }
    input
}

/// IK stage: each frame's pose with the next frame's trackers as targets (a small, realistic
/// miss for the limbs to correct).
struct IkInput {
    skeleton: Skeleton,
    limbs: Limbs,
    config: EngineConfig,
    poses: Vec<Pose>,
    targets: Vec<Trackers>,
}

fn setup_ik() -> IkInput {
    let clip = walk();
    let trackers = walk_trackers(&clip);
    let limbs = Limbs::of(&clip.skeleton).unwrap_or_else(|e| fail("limb chains", e));
    let start = WINDOW_FRAMES;
    callgrind_start_instrumentation();
    IkInput {
        poses: clip.poses[start..start + FRAMES].to_vec(),
        targets: trackers[start + 1..start + 1 + FRAMES].to_vec(),
        skeleton: clip.skeleton,
        limbs,
        config: EngineConfig::default(),
    }
}

// The engine's IK pass (knee-damped legs, and arms with the default wrist IK) per frame.
#[library_benchmark]
#[bench::walk(setup = setup_ik)]
fn ik(mut input: IkInput) -> IkInput {
    for (pose, targets) in input.poses.iter_mut().zip(&input.targets) {
        input
            .limbs
            .apply(&input.skeleton, pose, black_box(targets), &input.config);
    }
    input
}

fn setup_fk() -> Clip {
    let mut clip = walk();
    clip.poses = clip.poses[WINDOW_FRAMES..WINDOW_FRAMES + FRAMES].to_vec();
    callgrind_start_instrumentation();
    clip
}

// Forward kinematics of the whole character (64 joints) per frame.
#[library_benchmark]
#[bench::walk(setup = setup_fk)]
fn fk(clip: Clip) -> Clip {
    for pose in &clip.poses {
        black_box(forward_kinematics(&clip.skeleton, black_box(pose)));
    }
    clip
}

/// Whole-frame stage: an engine past its warm-up and the tracker frames to come.
struct FrameInput {
    engine: Engine,
    frames: Vec<TrackerFrame>,
}

fn setup_frame(body: &str) -> FrameInput {
    let models = Models {
        body: load_body(body),
        hand: Some(load_hand()),
    };
    let mut engine = Engine::new(models, character::skeleton(), EngineConfig::default())
        .unwrap_or_else(|e| fail("engine", e));
    let frames: Vec<TrackerFrame> = walk_trackers(&walk())
        .into_iter()
        .enumerate()
        .map(|(k, poses)| TrackerFrame {
            time_secs: k as f64 / f64::from(RATE_HZ),
            poses: poses.map(Some),
        })
        .collect();
    let warmup = 2 * WINDOW_FRAMES;
    for frame in &frames[..warmup] {
        engine
            .process(frame)
            .unwrap_or_else(|e| fail("engine warm-up", e));
    }
    let frames = frames[warmup..warmup + FRAMES].to_vec();
    callgrind_start_instrumentation();
    FrameInput { engine, frames }
}

// [`Engine::process`] per frame: guard, filter, features, body model, delay, hand model, IK,
// FK, with the default configuration (delay 1, hands, foot and wrist IK) and the default int8
// body model. (The fp32 body model is measured as a stage only: under valgrind its frames run
// about 2 s each, and the whole frame adds the same other stages to it.)
#[library_benchmark]
#[bench::int8(args = ("body_int8.onnx"), setup = setup_frame)]
fn frame(mut input: FrameInput) -> FrameInput {
    for frame in &input.frames {
        match input.engine.process(black_box(frame)) {
            Ok(out) => {
                black_box::<EngineFrame>(out);
            }
            Err(e) => fail("engine", e),
        }
    }
    input
}

library_benchmark_group!(name = stages; benchmarks = features, body_model, hand_model, ik, fk);
library_benchmark_group!(name = pipeline; benchmarks = frame);

main!(
    config = LibraryBenchmarkConfig::default()
        .tool(Callgrind::with_args(["--instr-atstart=no", "--cache-sim=no"]))
        .pass_through_envs(["ORT_DYLIB_PATH"]);
    library_benchmark_groups = stages, pipeline
);
