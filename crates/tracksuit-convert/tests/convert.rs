//! The converter end to end: what it writes reads back (glTF through the `gltf` crate, BVH
//! through our parser) as the animation it computed, within 1e-4; on a Bandai Namco test clip
//! (shared data; skipped without it) the written motion follows the clip and passes the Khronos
//! validator (where `npm ci --prefix tests/gltf` installed it). Skips without ONNX Runtime.

use rand::rngs::StdRng;
use rand::SeedableRng;
use tracksuit_convert::Converter;
use tracksuit_engine::{Engine, EngineConfig, Models};
use tracksuit_export::{read_animation_file, Animation, OutputFormat};
use tracksuit_infer::{BodyModel, HandModel, ModelOptions, Runtime};
use tracksuit_math::{character, forward_kinematics, JointTransform};
use tracksuit_mocap::virtual_trackers::{frames_to_samples, tracker_frames, VirtualTrackerOptions};
use tracksuit_mocap::{bvh_files, load_clip, shared_data_dir};
use tracksuit_testkit::{gltf_validator, repo_root as root};
use tracksuit_trackers::{ReadMode, TrackerLogWriter, TrackerNoise};

/// A converter posing `skeleton` (the character, or a clip's own proportions).
fn converter(skeleton: tracksuit_math::Skeleton) -> Option<Converter> {
    if let Err(e) = Runtime::get() {
        eprintln!("skipping: {e}");
        return None;
    }
    let options = ModelOptions::default();
    let body = BodyModel::load(&root().join("models/body_int8.onnx"), &options).expect("body model loads");
    let hand = HandModel::load(&root().join("models/hand.onnx"), &options).expect("hand model loads");
    let engine = Engine::new(Models { body, hand: Some(hand) }, skeleton, EngineConfig { delay: 5, ..EngineConfig::default() }).expect("engine");
    Some(Converter::new(engine, 30.0, ReadMode::Strict))
}

fn world(animation: &Animation) -> Vec<Vec<JointTransform>> {
    (0..animation.len()).filter_map(|k| animation.pose(k)).map(|p| forward_kinematics(animation.skeleton(), &p)).collect()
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
            worst.1 = worst.1.max(2.0 * (ja.rot_world.inverse() * jb.rot_world).xyz().length());
        }
    }
    worst
}

#[test]
fn written_files_read_back_as_the_computed_animation() {
    let Some(mut converter) = converter(character::skeleton()) else { return };
    let log = root().join("assets/samples/procedural_walk_trackers.csv");
    let computed = converter.animation(&log).expect("the sample converts");
    assert_eq!(computed.len(), 241);
    let tmp = tempfile::tempdir().expect("temp dir");
    for format in [OutputFormat::Glb, OutputFormat::Gltf, OutputFormat::Bvh] {
        let file = tmp.path().join(format!("walk.{}", format.extension()));
        let report = converter.convert(&log, &file, format, &|_| {}, &|| false).expect("converts");
        assert_eq!(report.output_frames, computed.len());
        let read = read_animation_file(&file).expect("reads back");
        let (pos_m, rot_rad) = worst_difference(&computed, &read);
        assert!(pos_m < 1e-4 && rot_rad < 1e-4, "{format:?}: joints differ by {pos_m} m, {rot_rad} rad");
    }
}

#[test]
fn a_test_clip_converts_to_a_valid_glb_that_follows_the_motion() {
    let Some(data) = shared_data_dir() else {
        eprintln!("skipping: no shared motion data (TRACKSUIT_DATA)");
        return;
    };
    let Some(clip_path) = bvh_files(&data.join("bandai-namco/test")).into_iter().find(|p| p.to_string_lossy().contains("walk")) else {
        eprintln!("skipping: no Bandai Namco test walk in {}", data.display());
        return;
    };
    let clip = load_clip(&clip_path).expect("the clip loads");
    let Some(mut converter) = converter(clip.skeleton.clone()) else { return };
    let mut rng = StdRng::seed_from_u64(0);
    let noise = Some(TrackerNoise::new(0.005, 1f32.to_radians()));
    let frames = tracker_frames(&clip, 90.0, &VirtualTrackerOptions { offsets: None, noise }, &mut rng).expect("tracked joints");
    let tmp = tempfile::tempdir().expect("temp dir");
    let log = tmp.path().join("clip.csv");
    let mut writer = TrackerLogWriter::create(&log).expect("log");
    frames_to_samples(&frames).for_each(|s| writer.write_sample(&s).expect("row"));
    writer.finish().expect("log written");

    let glb = tmp.path().join("clip.glb");
    converter.convert(&log, &glb, OutputFormat::Glb, &|_| {}, &|| false).expect("converts");
    gltf_validator::assert_valid(&glb);
    let animation = read_animation_file(&glb).expect("reads back");
    let truth = clip.resampled(30.0);
    let frames = animation.len().min(truth.len());
    assert!(frames + 2 >= truth.len(), "the animation covers the clip: {} of {} frames", animation.len(), truth.len());
    let body = tracksuit_math::character::indices_of(animation.skeleton(), &tracksuit_math::character::BODY_JOINTS).expect("body joints");
    let pred: Vec<_> = world(&animation).into_iter().take(frames).collect();
    let want: Vec<_> = (0..frames).filter_map(|k| truth.world_transforms(k)).collect();
    let mpjpe_cm = tracksuit_metrics::mpjpe_cm(&pred, &want, &body);
    eprintln!("{}: MPJPE {mpjpe_cm:.2} cm over {frames} frames (the clip's proportions)", clip_path.display());
    assert!(mpjpe_cm < 4.0, "the converted motion follows the clip: MPJPE {mpjpe_cm:.2} cm");
}
