//! The dataset builder on the project's own sample motion: shapes, the features being exactly
//! the engine's, invariance to where the motion happens, augmentation, bad files.

use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};
use rand::SeedableRng;
use tracksuit_dataset::{
    CalibratedBody, DatasetInputs, DatasetOptions, ProportionSpread, TrackerAugmentation,
    build_dataset,
};
use tracksuit_features::{
    FEATURES_PER_TRACKER, FRAME_FEATURES, ROOT_POSE_LEN, RootPose, WINDOW_FRAMES, frame_features,
};
use tracksuit_fs::npy::read_f32_array;
use tracksuit_math::rotation::quat_from_rot6d;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, tracker_frames};
use tracksuit_mocap::{load_clip, save_clip};
use tracksuit_trackers::{TrackerNoise, TrackerPose};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/samples/procedural_walk.bvh")
}

fn build(input: &Path, out: &Path, options: &DatasetOptions) -> tracksuit_dataset::DatasetSummary {
    let inputs = DatasetInputs {
        body_dirs: vec![input.to_path_buf()],
        hand_dirs: vec![input.to_path_buf()],
    };
    build_dataset(&inputs, out, options, &|_| {}).expect("dataset builds")
}

fn one_clip_dir(root: &Path, name: &str, clip: &tracksuit_mocap::Clip) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    save_clip(clip, &dir.join("motion.bvh")).unwrap();
    dir
}

#[test]
fn shapes_and_features_match_the_engine_function() {
    let tmp = tempfile::tempdir().unwrap();
    let clip = load_clip(&sample()).unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &clip);
    let out = tmp.path().join("ds");
    let summary = build(&dir, &out, &DatasetOptions::default());
    let frames = clip.len() - 1;
    assert_eq!(summary.body_windows, frames + 1 - WINDOW_FRAMES);
    assert_eq!(summary.hand_samples, clip.len() - 2);
    let (shape, inputs) = read_f32_array(&out.join("body_inputs.npy")).unwrap();
    assert_eq!(
        shape,
        vec![frames + 1 - WINDOW_FRAMES, WINDOW_FRAMES, FRAME_FEATURES]
    );
    let (tshape, _) = read_f32_array(&out.join("body_targets.npy")).unwrap();
    assert_eq!(tshape, vec![frames + 1 - WINDOW_FRAMES, WINDOW_FRAMES, 120]);
    let (hshape, _) = read_f32_array(&out.join("hand_inputs.npy")).unwrap();
    assert_eq!(hshape, vec![clip.len() - 2, 3, 120]);

    // Recompute window 5's newest frame with the engine's own function: bit for bit.
    let saved = load_clip(&dir.join("motion.bvh")).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    let trackers =
        tracker_frames(&saved, 30.0, &VirtualTrackerOptions::default(), &mut rng).unwrap();
    let pose =
        |k: usize| -> [TrackerPose; 6] { std::array::from_fn(|r| trackers[k].poses[r].unwrap()) };
    let (window, slot) = (5, WINDOW_FRAMES - 1);
    let frame = window + slot + 1; // dataset frame 0 is clip frame 1
    let expected = frame_features(&pose(frame - 1), &pose(frame), 1.0 / 30.0);
    let start = (window * WINDOW_FRAMES + slot) * FRAME_FEATURES;
    assert_eq!(&inputs[start..start + FRAME_FEATURES], &expected[..]);
    let std = read_f32_array(&out.join("body_input_std.npy")).unwrap().1;
    assert!(std.iter().all(|s| *s > 0.0 && s.is_finite()));

    // Exact trackers: the true root is the pelvis tracker, so the root target is its own
    // rotation feature and a zero offset.
    let (rshape, roots) = read_f32_array(&out.join("body_root_targets.npy")).unwrap();
    assert_eq!(
        rshape,
        vec![frames + 1 - WINDOW_FRAMES, WINDOW_FRAMES, ROOT_POSE_LEN]
    );
    let pelvis_rot = &inputs[start + FEATURES_PER_TRACKER + 3..start + FEATURES_PER_TRACKER + 9];
    let root = &roots[(window * WINDOW_FRAMES + slot) * ROOT_POSE_LEN..][..ROOT_POSE_LEN];
    assert!(
        pelvis_rot
            .iter()
            .zip(&root[..6])
            .all(|(a, b)| (a - b).abs() < 1e-5),
        "{pelvis_rot:?} vs {root:?}"
    );
    assert!(root[6..].iter().all(|v| v.abs() < 1e-6));
    assert_eq!(
        read_f32_array(&out.join("body_root_target_std.npy"))
            .unwrap()
            .0,
        vec![ROOT_POSE_LEN]
    );
}

#[test]
fn root_targets_undo_the_pelvis_tracker_offset() {
    let tmp = tempfile::tempdir().unwrap();
    let clip = load_clip(&sample()).unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &clip);
    let options = DatasetOptions {
        augmentation: TrackerAugmentation {
            noise: TrackerNoise::new(0.0, 0.0),
            offset_sigma_m: 0.02,
            offset_sigma_rad: 0.1,
            ..TrackerAugmentation::default()
        },
        ..DatasetOptions::default()
    };
    build(&dir, &tmp.path().join("ds"), &options);
    let roots = read_f32_array(&tmp.path().join("ds/body_root_targets.npy"))
        .unwrap()
        .1;
    let inputs = read_f32_array(&tmp.path().join("ds/body_inputs.npy"))
        .unwrap()
        .1;
    let frame0 = |a: &[f32], size: usize, k: usize| a[k * size..(k + 1) * size].to_vec();
    let (root, features) = (
        frame0(&roots, ROOT_POSE_LEN, 0),
        frame0(&inputs, FRAME_FEATURES, 0),
    );
    let offset = Vec3::from_slice(&root[6..]).length();
    assert!(
        offset > 1e-3 && offset < 0.2,
        "a rigid offset of a few cm: {offset}"
    );
    let tracker_rot = &features[FEATURES_PER_TRACKER + 3..FEATURES_PER_TRACKER + 9];
    let worst = tracker_rot
        .iter()
        .zip(&root[..6])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(
        worst > 1e-3,
        "the true pelvis rotation is not the offset tracker's"
    );
    // Decoded from the offset tracker (its pose in its own root frame, read back from the
    // features), the root lands on the clip's true pelvis: same height, same tilt.
    let tracker_pos = Vec3::from_slice(&features[FEATURES_PER_TRACKER..FEATURES_PER_TRACKER + 3]);
    let rot6d: [f32; 6] = std::array::from_fn(|i| tracker_rot[i]);
    let tracker = TrackerPose::new(tracker_pos, quat_from_rot6d(&rot6d));
    let decoded = RootPose::decode(&root, &tracker).unwrap();
    let truth = &load_clip(&dir.join("motion.bvh"))
        .unwrap()
        .resampled(30.0)
        .poses[1];
    assert!(
        (decoded.pos_world.y - truth.root_pos_world.y).abs() < 1e-4,
        "{} vs {}",
        decoded.pos_world.y,
        truth.root_pos_world.y
    );
    let up = |q: Quat| (q * Vec3::Y).y;
    assert!((up(decoded.rot_world) - up(truth.rot_local[0])).abs() < 1e-4);
}

#[test]
fn features_do_not_depend_on_where_the_motion_happens() {
    let tmp = tempfile::tempdir().unwrap();
    let clip = load_clip(&sample()).unwrap();
    let mut moved = clip.clone();
    let turn = Quat::from_rotation_y(2.1);
    let shift = Vec3::new(4.0, 0.0, -7.5);
    for pose in &mut moved.poses {
        pose.root_pos_world = turn * pose.root_pos_world + shift;
        pose.rot_local[0] = turn * pose.rot_local[0];
    }
    let a = build(
        &one_clip_dir(tmp.path(), "a", &clip),
        &tmp.path().join("da"),
        &DatasetOptions::default(),
    );
    let b = build(
        &one_clip_dir(tmp.path(), "b", &moved),
        &tmp.path().join("db"),
        &DatasetOptions::default(),
    );
    assert_eq!(a.body_windows, b.body_windows);
    let fa = read_f32_array(&tmp.path().join("da/body_inputs.npy"))
        .unwrap()
        .1;
    let fb = read_f32_array(&tmp.path().join("db/body_inputs.npy"))
        .unwrap()
        .1;
    let worst = fa
        .iter()
        .zip(&fb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 2e-3, "features differ by {worst}");
    let ta = read_f32_array(&tmp.path().join("da/body_targets.npy"))
        .unwrap()
        .1;
    let tb = read_f32_array(&tmp.path().join("db/body_targets.npy"))
        .unwrap()
        .1;
    assert!(
        ta.iter().zip(&tb).all(|(x, y)| (x - y).abs() < 1e-4),
        "body targets are local: unchanged"
    );
}

#[test]
fn augmentation_is_seeded_and_copies_multiply() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &load_clip(&sample()).unwrap());
    let options = DatasetOptions {
        copies: 2,
        augmentation: TrackerAugmentation {
            noise: TrackerNoise::new(0.005, 1f32.to_radians()),
            offset_sigma_m: 0.01,
            offset_sigma_rad: 3f32.to_radians(),
            ..TrackerAugmentation::default()
        },
        seed: 7,
        ..DatasetOptions::default()
    };
    let exact = build(&dir, &tmp.path().join("exact"), &DatasetOptions::default());
    let noisy = build(&dir, &tmp.path().join("noisy"), &options);
    build(&dir, &tmp.path().join("again"), &options);
    assert_eq!(noisy.body_windows, 2 * exact.body_windows);
    let read = |d: &str| {
        read_f32_array(&tmp.path().join(d).join("body_inputs.npy"))
            .unwrap()
            .1
    };
    let (e, n, a) = (read("exact"), read("noisy"), read("again"));
    assert_eq!(n, a, "same seed, same data");
    let half = e.len();
    assert!(n[..half] != n[half..], "copies differ");
    let mean_abs = e
        .iter()
        .zip(&n[..half])
        .map(|(x, y)| (x - y).abs())
        .sum::<f32>()
        / half as f32;
    assert!(mean_abs > 1e-3, "noise changes the features");
}

#[test]
fn bad_files_are_listed_and_the_rest_is_built() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &load_clip(&sample()).unwrap());
    std::fs::write(
        dir.join("broken.bvh"),
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n",
    )
    .unwrap();
    let summary = build(&dir, &tmp.path().join("ds"), &DatasetOptions::default());
    assert_eq!(summary.body_clips, 1);
    assert_eq!(
        summary.failed.len(),
        2,
        "listed once for the body and once for the hands"
    );
    assert!(
        summary.failed[0].1.contains("broken.bvh:4"),
        "names the file and line: {}",
        summary.failed[0].1
    );
    let manifest = std::fs::read_to_string(tmp.path().join("ds/manifest.json")).unwrap();
    assert!(manifest.contains("broken.bvh"));
}

#[test]
fn bad_options_and_empty_input_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let inputs = DatasetInputs {
        body_dirs: vec![tmp.path().to_path_buf()],
        hand_dirs: vec![],
    };
    assert!(
        build_dataset(
            &inputs,
            &tmp.path().join("o"),
            &DatasetOptions::default(),
            &|_| {}
        )
        .is_err()
    );
    let bad = DatasetOptions {
        stride: 0,
        ..DatasetOptions::default()
    };
    assert!(build_dataset(&inputs, &tmp.path().join("o"), &bad, &|_| {}).is_err());
    let missing = DatasetInputs {
        body_dirs: vec![tmp.path().join("nope")],
        hand_dirs: vec![],
    };
    assert!(
        build_dataset(
            &missing,
            &tmp.path().join("o"),
            &DatasetOptions::default(),
            &|_| {}
        )
        .is_err()
    );
}

#[test]
fn an_exact_copy_is_the_clean_build() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &load_clip(&sample()).unwrap());
    let options = DatasetOptions {
        copies: 2,
        exact_copy: true,
        augmentation: TrackerAugmentation {
            noise: TrackerNoise::new(0.005, 0.02),
            offset_sigma_m: 0.01,
            offset_sigma_rad: 0.05,
            ..TrackerAugmentation::default()
        },
        ..DatasetOptions::default()
    };
    let exact = build(&dir, &tmp.path().join("exact"), &DatasetOptions::default());
    let mixed = build(&dir, &tmp.path().join("mixed"), &options);
    assert_eq!(mixed.body_windows, 3 * exact.body_windows);
    let read = |d: &str| {
        read_f32_array(&tmp.path().join(d).join("body_inputs.npy"))
            .unwrap()
            .1
    };
    let (e, m) = (read("exact"), read("mixed"));
    assert_eq!(
        &m[2 * e.len()..],
        &e[..],
        "the last copy has exact trackers"
    );
}

#[test]
fn resized_copies_keep_the_pose_and_move_the_trackers() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &load_clip(&sample()).unwrap());
    let proportions = ProportionSpread {
        height_sigma: 0.1,
        limb_sigma: 0.1,
    };
    let options = DatasetOptions {
        copies: 2,
        augmentation: TrackerAugmentation {
            proportions,
            ..TrackerAugmentation::default()
        },
        ..DatasetOptions::default()
    };
    build(&dir, &tmp.path().join("exact"), &DatasetOptions::default());
    build(&dir, &tmp.path().join("resized"), &options);
    let read = |d: &str, f: &str| read_f32_array(&tmp.path().join(d).join(f)).unwrap().1;
    let (exact, resized) = (
        read("exact", "body_targets.npy"),
        read("resized", "body_targets.npy"),
    );
    assert_eq!(
        &resized[..exact.len()],
        &exact[..],
        "the local pose is the target, whatever the body"
    );
    assert_eq!(&resized[exact.len()..], &exact[..]);
    let (e, r) = (
        read("exact", "body_inputs.npy"),
        read("resized", "body_inputs.npy"),
    );
    let mean_abs = e
        .iter()
        .zip(&r[..e.len()])
        .map(|(x, y)| (x - y).abs())
        .sum::<f32>()
        / e.len() as f32;
    assert!(
        mean_abs > 1e-3,
        "another body puts the trackers elsewhere: {mean_abs}"
    );
    assert!(r[..e.len()] != r[e.len()..], "each copy draws its own body");
    let bad = DatasetOptions {
        augmentation: TrackerAugmentation {
            proportions: ProportionSpread {
                height_sigma: 1.0,
                limb_sigma: 0.0,
            },
            ..TrackerAugmentation::default()
        },
        ..DatasetOptions::default()
    };
    let inputs = DatasetInputs {
        body_dirs: vec![dir.clone()],
        hand_dirs: vec![],
    };
    assert!(
        build_dataset(&inputs, &tmp.path().join("bad"), &bad, &|_| {}).is_err(),
        "a 100 % spread is refused"
    );
}

#[test]
fn calibrated_copies_keep_their_trackers_and_record_the_body_the_engine_poses() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = one_clip_dir(tmp.path(), "in", &load_clip(&sample()).unwrap());
    let own = DatasetOptions {
        copies: 2,
        exact_copy: true,
        augmentation: TrackerAugmentation {
            noise: TrackerNoise::new(0.005, 0.02),
            proportions: ProportionSpread {
                height_sigma: 0.08,
                limb_sigma: 0.08,
            },
            ..TrackerAugmentation::default()
        },
        seed: 4,
        ..DatasetOptions::default()
    };
    let calibrated = DatasetOptions {
        calibrated_body: Some(CalibratedBody {
            length_sigma_m: 0.02,
        }),
        ..own.clone()
    };
    build(&dir, &tmp.path().join("own"), &own);
    build(&dir, &tmp.path().join("cal"), &calibrated);
    let read = |d: &str, f: &str| read_f32_array(&tmp.path().join(d).join(f)).unwrap();
    for file in [
        "body_inputs.npy",
        "body_targets.npy",
        "body_copy_offsets.npy",
    ] {
        assert_eq!(
            read("own", file),
            read("cal", file),
            "{file}: the trackers, targets and true bodies stay the copies' own"
        );
    }
    let joints = tracksuit_math::character::JOINT_COUNT;
    let (shape, truth) = read("own", "body_copy_offsets.npy");
    assert_eq!(
        shape,
        vec![1, 3, joints, 3],
        "one skeleton per copy, the exact one too"
    );
    assert_eq!(read("own", "body_copy_posed_offsets.npy").1, truth);
    let posed = read("cal", "body_copy_posed_offsets.npy").1;
    let bones = |v: &[f32]| -> Vec<Vec3> { v.chunks_exact(3).map(Vec3::from_slice).collect() };
    let (truth, posed) = (bones(&truth), bones(&posed));
    let character = tracksuit_math::character::skeleton();
    let arm = character.index_of("left_lower_arm").unwrap();
    for copy in 0..3 {
        let (t, p) = (truth[copy * joints + arm], posed[copy * joints + arm]);
        let base = character.offsets_in_parent()[arm];
        assert!(
            p.normalize().dot(base.normalize()) > 0.9999,
            "copy {copy}: the character's bone direction"
        );
        let error = (p.length() - t.length()).abs();
        assert!(
            error > 1e-4 && error <= 0.06 + 1e-4,
            "copy {copy}: the upper arm off by a fit's error, within 3 sigma: {error} m"
        );
    }
    assert_ne!(
        read("own", "body_measurements.npy").1,
        read("cal", "body_measurements.npy").1,
        "the model is told the calibrated body"
    );
}
