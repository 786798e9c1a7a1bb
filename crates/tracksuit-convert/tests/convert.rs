//! The converter end to end: what it writes reads back (glTF through the `gltf` crate, BVH
//! through our parser) as the animation it computed, within 1e-4; on a Bandai Namco test clip
//! (shared data; skipped without it) the written motion follows the clip and passes the Khronos
//! validator (where `npm ci --prefix tests/gltf` installed it). Skips without ONNX Runtime.

use rand::SeedableRng;
use rand::rngs::StdRng;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use tracksuit_convert::{ConvertError, Converter};
use tracksuit_engine::{Engine, EngineConfig, Models};
use tracksuit_export::{Animation, OutputFormat, read_animation_file};
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, Runtime};
use tracksuit_math::{JointTransform, character, forward_kinematics};
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, frames_to_samples, tracker_frames};
use tracksuit_mocap::{bvh_files, load_clip, shared_data_dir};
use tracksuit_testkit::{gltf_validator, repo_root as root};
use tracksuit_trackers::{
    ReadMode, TrackerLogReader, TrackerLogWriter, TrackerNoise, TrackerSample,
};

/// A converter posing `skeleton` (the character, or a clip's own proportions).
fn converter(skeleton: tracksuit_math::Skeleton) -> Option<Converter> {
    converter_with(skeleton, "models/body_int8.onnx")
}

/// As [`converter`], with the body model at `body_model` (relative to the repository).
fn converter_with(skeleton: tracksuit_math::Skeleton, body_model: &str) -> Option<Converter> {
    if let Err(e) = Runtime::get() {
        tracksuit_testkit::skip(format_args!("{e}"));
        return None;
    }
    let options = ModelOptions::default();
    let body = BodyModel::load(&root().join(body_model), &options).expect("body model loads");
    let hand =
        HandModel::load(&root().join("models/hand.onnx"), &options).expect("hand model loads");
    let engine = Engine::new(
        Models {
            body,
            hand: Some(hand),
        },
        skeleton,
        EngineConfig {
            delay: 5,
            ..EngineConfig::default()
        },
    )
    .expect("engine");
    Some(Converter::new(engine, 30.0, ReadMode::Strict))
}

fn world(animation: &Animation) -> Vec<Vec<JointTransform>> {
    (0..animation.len())
        .filter_map(|k| animation.pose(k))
        .map(|p| forward_kinematics(animation.skeleton(), &p))
        .collect()
}

/// Largest joint position (m) and rotation (rad) difference over all frames and joints.
fn worst_difference(a: &Animation, b: &Animation) -> (f32, f32) {
    assert_eq!(a.len(), b.len(), "frame counts");
    let (wa, wb) = (world(a), world(b));
    let mut worst = (0.0f32, 0.0f32);
    for (fa, fb) in wa.iter().zip(&wb) {
        for (ja, jb) in fa.iter().zip(fb) {
            worst.0 = worst.0.max((ja.pos_world - jb.pos_world).length());
            // 2 |sin(angle / 2)|: exact for small angles (acos of a dot near 1 is f32 noise)
            worst.1 = worst
                .1
                .max(2.0 * (ja.rot_world.inverse() * jb.rot_world).xyz().length());
        }
    }
    worst
}

#[test]
fn written_files_read_back_as_the_computed_animation() {
    let Some(mut converter) = converter(character::skeleton()) else {
        return;
    };
    let log = root().join("assets/samples/procedural_walk_trackers.csv");
    let computed = converter.animation(&log).expect("the sample converts");
    assert_eq!(computed.len(), 241);
    let tmp = tempfile::tempdir().expect("temp dir");
    for format in [OutputFormat::Glb, OutputFormat::Gltf, OutputFormat::Bvh] {
        let file = tmp.path().join(format!("walk.{}", format.extension()));
        let report = converter
            .convert(&log, &file, format, &|_| {}, &|| false)
            .expect("converts");
        assert_eq!(report.output_frames, computed.len());
        let read = read_animation_file(&file).expect("reads back");
        let (pos_m, rot_rad) = worst_difference(&computed, &read);
        assert!(
            pos_m < 1e-4 && rot_rad < 1e-4,
            "{format:?}: joints differ by {pos_m} m, {rot_rad} rad"
        );
    }
}

#[test]
fn a_test_clip_converts_to_a_valid_glb_that_follows_the_motion() {
    let Some(data) = shared_data_dir() else {
        tracksuit_testkit::skip("no shared motion data (TRACKSUIT_DATA)");
        return;
    };
    let Some(clip_path) = bvh_files(&data.join("bandai-namco/test"))
        .into_iter()
        .find(|p| p.to_string_lossy().contains("walk"))
    else {
        tracksuit_testkit::skip(format_args!(
            "no Bandai Namco test walk in {}",
            data.display()
        ));
        return;
    };
    let clip = load_clip(&clip_path).expect("the clip loads");
    let Some(mut converter) = converter(clip.skeleton.clone()) else {
        return;
    };
    let mut rng = StdRng::seed_from_u64(0);
    let noise = Some(TrackerNoise::new(0.005, 1f32.to_radians()));
    let frames = tracker_frames(
        &clip,
        90.0,
        &VirtualTrackerOptions {
            offsets: None,
            noise,
        },
        &mut rng,
    )
    .expect("tracked joints");
    let tmp = tempfile::tempdir().expect("temp dir");
    let log = tmp.path().join("clip.csv");
    let mut writer = TrackerLogWriter::create(&log).expect("log");
    frames_to_samples(&frames).for_each(|s| writer.write_sample(&s).expect("row"));
    writer.finish().expect("log written");

    let glb = tmp.path().join("clip.glb");
    converter
        .convert(&log, &glb, OutputFormat::Glb, &|_| {}, &|| false)
        .expect("converts");
    gltf_validator::assert_valid(&glb);
    let animation = read_animation_file(&glb).expect("reads back");
    let truth = clip.resampled(30.0);
    let frames = animation.len().min(truth.len());
    assert!(
        frames + 2 >= truth.len(),
        "the animation covers the clip: {} of {} frames",
        animation.len(),
        truth.len()
    );
    let body = tracksuit_math::character::indices_of(
        animation.skeleton(),
        &tracksuit_math::character::BODY_JOINTS,
    )
    .expect("body joints");
    let pred: Vec<_> = world(&animation).into_iter().take(frames).collect();
    let want: Vec<_> = (0..frames)
        .filter_map(|k| truth.world_transforms(k))
        .collect();
    let mpjpe_cm = tracksuit_metrics::mpjpe_cm(&pred, &want, &body);
    eprintln!(
        "{}: MPJPE {mpjpe_cm:.2} cm over {frames} frames (the clip's proportions)",
        clip_path.display()
    );
    assert!(
        mpjpe_cm < 4.0,
        "the converted motion follows the clip: MPJPE {mpjpe_cm:.2} cm"
    );
}

fn sample_log() -> PathBuf {
    root().join("assets/samples/procedural_walk_trackers.csv")
}

fn sample_readings() -> Vec<TrackerSample> {
    TrackerLogReader::open(sample_log(), ReadMode::Strict)
        .expect("sample")
        .collect::<Result<_, _>>()
        .expect("sample rows")
}

fn write_log(path: &Path, samples: impl IntoIterator<Item = TrackerSample>) {
    let mut writer = TrackerLogWriter::create(path).expect("log");
    samples
        .into_iter()
        .for_each(|s| writer.write_sample(&s).expect("row"));
    writer.finish().expect("log written");
}

/// The sample with its readings after 4 s moved `gap_secs` later (the trackers silent meanwhile).
fn log_with_gap(path: &Path, gap_secs: f64) {
    write_log(
        path,
        sample_readings().into_iter().map(|s| {
            if s.time_secs > 4.0 {
                TrackerSample {
                    time_secs: s.time_secs + gap_secs,
                    ..s
                }
            } else {
                s
            }
        }),
    );
}

#[test]
fn the_stop_flag_is_asked_between_network_batches() {
    let Some(mut converter) = converter(character::skeleton()) else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    // One chunk of readings (under 4096) but 28 s of frames: two network batches of 512 and more.
    let log = tmp.path().join("gap.csv");
    log_with_gap(&log, 20.0);
    let asked = AtomicUsize::new(0);
    let stop_on_third = || asked.fetch_add(1, Ordering::SeqCst) >= 2;
    let out = tmp.path().join("gap.glb");
    let result = converter.convert(&log, &out, OutputFormat::Glb, &|_| {}, &stop_on_third);
    assert!(
        matches!(result, Err(ConvertError::Interrupted)),
        "stopped inside the batches of one chunk: {result:?}"
    );
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(tmp.path()).expect("list").count(),
        1,
        "no partial file"
    );
}

#[test]
fn a_long_gap_is_reported() {
    let Some(mut converter) = converter(character::skeleton()) else {
        return;
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    let log = tmp.path().join("gap.csv");
    log_with_gap(&log, 20.0);
    let report = converter
        .convert(
            &log,
            &tmp.path().join("gap.bvh"),
            OutputFormat::Bvh,
            &|_| {},
            &|| false,
        )
        .expect("converts");
    assert_eq!(report.gaps.count, 1, "{:?}", report.gaps);
    assert!(
        (report.gaps.longest_secs - (20.0 + 1.0 / 90.0)).abs() < 1e-3,
        "{:?}",
        report.gaps
    );
    let clean = converter
        .convert(
            &sample_log(),
            &tmp.path().join("walk.bvh"),
            OutputFormat::Bvh,
            &|_| {},
            &|| false,
        )
        .expect("converts");
    assert_eq!(clean.gaps.count, 0);
    assert_eq!(
        clean.tail_frames, 4,
        "delay 5: four frames of held readings after the log's end"
    );
    assert_eq!(clean.model_frames, 245);
    assert_eq!(clean.output_frames, 241);
}

#[test]
fn a_bvh_given_as_a_log_is_named_as_a_motion() {
    let Some(mut converter) = converter(character::skeleton()) else {
        return;
    };
    let bvh = root().join("assets/samples/procedural_walk.bvh");
    let error = converter.animation(&bvh).expect_err("a BVH is not a log");
    assert!(matches!(error, ConvertError::MotionNotLog(_)), "{error:?}");
    assert!(error.to_string().contains("tracksuit trackers"), "{error}");
}

/// The sample's first `secs` seconds (rows at or before it), cut from its text: reading and
/// writing the rows again would round the numbers differently (quaternions are normalised on
/// reading), and a changed last digit is a different input.
fn prefix_log(path: &Path, secs: f64) {
    let text = std::fs::read_to_string(sample_log()).expect("sample");
    let early = |line: &&str| {
        line.split(',')
            .next()
            .and_then(|t| t.parse::<f64>().ok())
            .is_none_or(|t| t <= secs + 1e-9)
    };
    let kept: Vec<&str> = text.lines().filter(early).collect();
    std::fs::write(path, kept.join("\n") + "\n").expect("prefix written");
}

/// Largest difference (radians) between the local joint rotations of `a` and `b` over their
/// first `frames` frames.
fn worst_local_rotation_rad(a: &Animation, b: &Animation, frames: usize) -> f32 {
    let mut worst = 0.0f32;
    for k in 0..frames {
        let (pa, pb) = (a.pose(k).expect("frame"), b.pose(k).expect("frame"));
        for (ra, rb) in pa.rot_local.iter().zip(&pb.rot_local) {
            worst = worst.max(2.0 * (ra.inverse() * *rb).xyz().length());
        }
    }
    worst
}

/// Issue 12, finding 3: a frame's pose must not depend on the rest of the log (the batch it
/// is computed in). The first 6 s of the sample give the same frames as the whole log, up to
/// the frames whose delayed window reaches the cut, with the default engine (foot and wrist
/// IK on). Measured: 0 rad with `body.onnx` and with the per-row int8 model; the old
/// `DynamicQuantizeLinear` int8 model gave 4.1e-2 rad (2.37 degrees).
#[test]
fn a_prefix_of_a_log_converts_to_the_same_first_frames() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let prefix = tmp.path().join("first6s.csv");
    prefix_log(&prefix, 6.0);
    // frames 0..=176 (5.87 s): the delay of 5 looks four frames ahead, the cut is at frame 180
    let frames = 177;
    for model in ["models/body.onnx", "models/body_int8.onnx"] {
        let Some(mut converter) = converter_with(character::skeleton(), model) else {
            return;
        };
        let whole = converter.animation(&sample_log()).expect("whole log");
        let part = converter.animation(&prefix).expect("prefix");
        let worst_rad = worst_local_rotation_rad(&whole, &part, frames);
        eprintln!(
            "{model}: first {frames} frames of the 6 s prefix vs the whole log: worst local rotation {worst_rad:.2e} rad"
        );
        assert!(
            worst_rad < PREFIX_TOLERANCE_RAD,
            "{model}: frames differ by {worst_rad} rad ({:.3} deg)",
            worst_rad.to_degrees()
        );
    }
}

/// 2e-4 rad (0.011 deg) on every local rotation: the network's 1e-4 on its 6D output turned
/// into a rotation (a 6D column moved by 1e-4 turns its rotation by about as much). The IK can
/// amplify a difference near a straight limb (an `acos` close to 1), so this holds only where
/// the networks' outputs are equal far below 1e-4, as they are (bit for bit) here.
const PREFIX_TOLERANCE_RAD: f32 = 2e-4;
