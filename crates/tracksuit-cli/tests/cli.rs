//! The `tracksuit` binary end to end on the project's sample motion.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerRole};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/samples/procedural_walk.bvh")
}

fn tracksuit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tracksuit")).args(args).output().expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

#[test]
fn trackers_writes_a_readable_log_at_the_rate_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("sub/log.csv");
    let out = tracksuit(&["trackers", path_str(&sample()), "-o", path_str(&log), "--rate", "90", "--noise-mm", "5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let samples: Vec<_> = TrackerLogReader::open(&log, ReadMode::Strict).unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(samples.len(), 721 * 6, "8 s at 90 Hz, six roles");
    for role in TrackerRole::ALL {
        assert_eq!(samples.iter().filter(|s| s.role == role).count(), 721);
    }
    let last = samples.last().unwrap();
    assert!((last.time_secs - 8.0).abs() < 1e-6);
}

#[test]
fn existing_output_is_kept_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("log.csv");
    std::fs::write(&log, "precious").unwrap();
    let out = tracksuit(&["trackers", path_str(&sample()), "-o", path_str(&log)]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--force"), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "precious");
    let forced = tracksuit(&["trackers", path_str(&sample()), "-o", path_str(&log), "--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
}

#[test]
fn malformed_motion_names_file_and_line_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.bvh");
    std::fs::write(&bad, "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 2\nFrame Time: 0.033\n0 1 2\n0 1\n").unwrap();
    let log = tmp.path().join("log.csv");
    let out = tracksuit(&["trackers", path_str(&bad), "-o", path_str(&log)]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("bad.bvh:11"), "{}", stderr(&out));
    assert!(!log.exists());
    let rate = tracksuit(&["trackers", path_str(&sample()), "-o", path_str(&log), "--rate=-3"]);
    assert!(!rate.status.success() && stderr(&rate).contains("--rate"), "{}", stderr(&rate));
}

#[test]
fn retarget_round_trips_our_own_bvh() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a.bvh");
    let b = tmp.path().join("b.bvh");
    assert!(tracksuit(&["retarget", path_str(&sample()), "-o", path_str(&a)]).status.success());
    assert!(tracksuit(&["retarget", path_str(&a), "-o", path_str(&b), "--fps", "60"]).status.success());
    let clip = tracksuit_mocap::load_clip(&b).unwrap();
    assert_eq!(clip.len(), 481);
    let info = tracksuit(&["info", path_str(&b)]);
    assert!(String::from_utf8_lossy(&info.stdout).contains("tracksuit character"));
}

#[test]
fn dataset_builds_from_a_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("in");
    std::fs::create_dir_all(&input).unwrap();
    std::fs::copy(sample(), input.join("walk.bvh")).unwrap();
    let out_dir = tmp.path().join("ds");
    let out = tracksuit(&["dataset", "--body", path_str(&input), "--hands", path_str(&input), "-o", path_str(&out_dir)]);
    assert!(out.status.success(), "{}", stderr(&out));
    for file in ["body_inputs.npy", "body_targets.npy", "hand_inputs.npy", "hand_targets.npy", "skeleton.json", "manifest.json"] {
        assert!(out_dir.join(file).is_file(), "{file}");
    }
    let none = tracksuit(&["dataset", "-o", path_str(&out_dir)]);
    assert!(!none.status.success());
}

#[test]
fn info_summarises_a_tracker_log() {
    let log = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/samples/procedural_walk_trackers.csv");
    let out = tracksuit(&["info", path_str(&log)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("left_ankle") && text.contains("90.0 Hz"), "{text}");
}
