//! The embedded sample (`assets/samples/`, made by `examples/make_sample.rs`): its tracker log
//! is the motion's trackers as the example's documentation says, and the motion itself keeps
//! its feet on the floor (planted soles on it, nothing through it).

use std::path::{Path, PathBuf};
use std::process::Command;

use tracksuit_math::{Foot, forward_kinematics};
use tracksuit_metrics::floor_contact;
use tracksuit_mocap::load_clip;

fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/samples")
}

#[test]
fn the_committed_log_is_the_motions_trackers_with_the_documented_noise() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("log.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_tracksuit"))
        .arg("trackers")
        .arg(samples().join("procedural_walk.bvh"))
        .arg("-o")
        .arg(&log)
        .args(["--noise-mm", "2", "--noise-deg", "0.5"])
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let made = std::fs::read(&log).unwrap();
    let committed = std::fs::read(samples().join("procedural_walk_trackers.csv")).unwrap();
    assert!(
        made == committed,
        "assets/samples/procedural_walk_trackers.csv is not what make_sample.rs documents"
    );
}

#[test]
fn the_sample_walks_on_the_floor() {
    let clip = load_clip(&samples().join("procedural_walk.bvh")).expect("sample loads");
    let feet = Foot::both(&clip.skeleton).expect("character feet");
    let frames: Vec<_> = clip
        .poses
        .iter()
        .map(|p| forward_kinematics(&clip.skeleton, p))
        .collect();
    let c = floor_contact(&frames, &feet, clip.fps);
    assert_eq!(c.frames_below, 0, "{c:?}");
    assert!(c.worst_depth_m < 0.001, "nothing through the floor: {c:?}");
    assert!(
        c.planted as f32 > 0.6 * c.frames as f32,
        "a foot planted most of the time: {c:?}"
    );
    assert!(
        c.mean_planted_sole_m.abs() < 0.002,
        "planted soles on the floor: {c:?}"
    );
}
