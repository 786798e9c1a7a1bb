//! `tracksuit convert` end to end on the project's sample tracker log: glTF, BVH, folders,
//! bad logs, existing outputs, interruption. Needs ONNX Runtime and the shipped models (skips
//! with a message without the runtime). The Khronos validator runs on the sample's output
//! where `tests/gltf/node_modules` is installed (`npm ci --prefix tests/gltf`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use tracksuit_export::read_animation_file;
use tracksuit_testkit::{gltf_validator, repo_root as root};
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerRole};

fn sample_log() -> PathBuf {
    root().join("assets/samples/procedural_walk_trackers.csv")
}

fn tracksuit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tracksuit"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

/// Sends `SIG{name}` to our own child `pid` (with `kill`, so the tests need no libc).
fn send_signal(name: &str, pid: u32) {
    let sent = Command::new("kill")
        .args([format!("-{name}"), pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success(), "kill -{name} {pid}");
}

fn runtime_missing() -> bool {
    match tracksuit_infer::Runtime::get() {
        Ok(_) => false,
        Err(e) => {
            tracksuit_testkit::skip(format_args!("{e}"));
            true
        }
    }
}

/// Files left in `dir` (recursively) whose name marks an unfinished write.
fn partial_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() {
            found.extend(partial_files(&path));
        } else if path
            .file_name()
            .is_some_and(|n| n.to_string_lossy().ends_with(".partial"))
        {
            found.push(path);
        }
    }
    found
}

#[test]
fn the_sample_converts_to_a_valid_glb_that_follows_the_trackers() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let glb = tmp.path().join("walk.glb");
    let out = tracksuit(&["convert", path_str(&sample_log()), "-o", path_str(&glb)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("241 frames at 30 fps (8.0 s)"), "{stdout}");
    assert!(
        stdout.contains("245 model frames at 30 Hz")
            && stdout.contains("4 of them after the end of the log(s)"),
        "the frame counts are explained: {stdout}"
    );
    let animation = read_animation_file(&glb).expect("the glb reads back");
    assert_eq!(animation.len(), 241, "8 s at 30 fps");
    assert_eq!(animation.skeleton().len(), 64, "body and fingers");
    let pelvis: Vec<_> = TrackerLogReader::open(sample_log(), ReadMode::Strict)
        .unwrap()
        .map(|s| s.unwrap())
        .filter(|s| s.role == TrackerRole::Pelvis)
        .collect();
    // The model places the root itself (near, not on, the pelvis tracker): compare the mean
    // distance at the frame's own time with the tracker shifted by a few frames either way.
    let roots = animation.root_positions();
    let mean_distance_m = |lag_frames: i32| {
        let total: f32 = roots
            .iter()
            .enumerate()
            .map(|(k, root)| {
                let t = (k as i32 + lag_frames) as f64 / 30.0;
                let nearest = pelvis
                    .iter()
                    .min_by(|a, b| (a.time_secs - t).abs().total_cmp(&(b.time_secs - t).abs()))
                    .unwrap();
                (glam::Vec3::from(*root) - nearest.pose.pos_world).length()
            })
            .sum();
        total / roots.len() as f32
    };
    let at_zero = mean_distance_m(0);
    // measured 3.4 cm on this synthetic walk (unlike the training motion)
    assert!(
        at_zero < 0.06,
        "the root follows the pelvis tracker (mean {at_zero} m)"
    );
    let (best_lag, _) = (-6..=6)
        .map(|lag| (lag, mean_distance_m(lag)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        best_lag.abs() <= 1,
        "the animation is aligned in time with the log (best lag {best_lag} frames)"
    );
    let moved_m = (glam::Vec3::from(roots[240]) - glam::Vec3::from(roots[0])).length();
    assert!(moved_m > 0.3, "the character moves ({moved_m} m)");
    gltf_validator::assert_valid(&glb);
}

#[test]
fn gltf_and_bvh_outputs_at_another_rate() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    for name in ["walk.gltf", "walk.bvh"] {
        let file = tmp.path().join(name);
        let out = tracksuit(&[
            "convert",
            path_str(&sample_log()),
            "-o",
            path_str(&file),
            "--fps",
            "60",
            "--delay",
            "1",
            "--no-ik",
        ]);
        assert!(out.status.success(), "{name}: {}", text(&out.stderr));
        assert!(
            text(&out.stdout).contains("481 frames"),
            "{name}: {}",
            text(&out.stdout)
        );
    }
    let gltf = read_animation_file(&tmp.path().join("walk.gltf")).expect("the gltf reads back");
    assert_eq!(gltf.len(), 481);
    assert!((gltf.fps() - 60.0).abs() < 1e-3);
    let bvh = std::fs::read_to_string(tmp.path().join("walk.bvh")).unwrap();
    assert!(
        bvh.starts_with("HIERARCHY") && bvh.contains("Frames: 481"),
        "{}",
        &bvh[..200.min(bvh.len())]
    );
    gltf_validator::assert_valid(&tmp.path().join("walk.gltf"));
}

#[test]
fn a_folder_converts_in_parallel_and_one_bad_file_stops_nothing() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let logs = tmp.path().join("logs");
    std::fs::create_dir_all(logs.join("day2")).unwrap();
    let good = std::fs::read_to_string(sample_log()).unwrap();
    std::fs::write(logs.join("a.csv"), &good).unwrap();
    std::fs::write(logs.join("day2/b.csv"), &good).unwrap();
    let mut lines: Vec<&str> = good.lines().collect();
    lines[16] = "0.1,left_wrist,0.1,oops,0.3,0,0,0,1";
    std::fs::write(logs.join("bad.csv"), lines.join("\n")).unwrap();
    std::fs::write(logs.join("notes.txt"), "not a log").unwrap();
    let out_dir = tmp.path().join("out");
    let out = tracksuit(&[
        "convert",
        path_str(&logs),
        "-o",
        path_str(&out_dir),
        "--jobs",
        "2",
        "--stats",
    ]);
    assert!(
        !out.status.success(),
        "a failed file makes the exit status non-zero"
    );
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(stdout.contains("converted 2 file(s)"), "{stdout}");
    assert!(
        stderr.contains("failed 1") && stderr.contains("bad.csv:17"),
        "line-numbered reason: {stderr}"
    );
    assert!(out_dir.join("a.glb").is_file() && out_dir.join("day2/b.glb").is_file());
    assert!(
        !out_dir.join("bad.glb").exists(),
        "nothing written for the bad log"
    );
    assert!(partial_files(&out_dir).is_empty());
    let stats: serde_json::Value =
        serde_json::from_str(stdout.lines().last().unwrap()).expect("--stats prints JSON last");
    assert_eq!(stats["files_converted"], 2);
    assert!(stats["model_frames_per_sec"].as_f64().unwrap() > 0.0);

    let again = tracksuit(&[
        "convert",
        path_str(&logs),
        "-o",
        path_str(&out_dir),
        "--lenient",
    ]);
    let stdout = text(&again.stdout);
    assert!(
        again.status.success(),
        "lenient: the bad row is skipped, the rest exist: {}",
        text(&again.stderr)
    );
    assert!(
        stdout.contains("skipped 2:") && stdout.contains("--force"),
        "existing outputs are kept: {stdout}"
    );
    assert!(
        stdout.contains("1 rows skipped (malformed, implausible or out of order)"),
        "{stdout}"
    );
    assert!(out_dir.join("bad.glb").is_file());
}

#[test]
fn an_existing_file_is_kept_without_force() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let glb = tmp.path().join("walk.glb");
    std::fs::write(&glb, "precious").unwrap();
    let out = tracksuit(&["convert", path_str(&sample_log()), "-o", path_str(&glb)]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("--force"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&glb).unwrap(), "precious");
    let forced = tracksuit(&[
        "convert",
        path_str(&sample_log()),
        "-o",
        path_str(&glb),
        "--force",
    ]);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert!(read_animation_file(&glb).is_ok());
}

#[test]
fn bad_arguments_and_logs_get_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let log = sample_log();
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["convert", "no/such.csv", "-o", "x.glb"], "does not exist"),
        (
            &["convert", path_str(&empty), "-o", "out"],
            "no tracker logs",
        ),
        (
            &["convert", path_str(&log), "-o", "x.fbx"],
            ".glb, .gltf or .bvh",
        ),
        (
            &["convert", path_str(&log), "-o", "x.glb", "--delay", "11"],
            "--delay",
        ),
    ];
    for (args, want) in cases {
        let out = tracksuit(args);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            text(&out.stderr).contains(want),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    if runtime_missing() {
        return;
    }
    let header = tmp.path().join("header.csv");
    std::fs::write(&header, "# tracksuit tracker log v1\n# units: time=s position=ft rotation=quaternion(xyzw) frame=+Y-up right-handed\n").unwrap();
    let out = tracksuit(&[
        "convert",
        path_str(&header),
        "-o",
        path_str(&tmp.path().join("h.glb")),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("header.csv:2"),
        "{}",
        text(&out.stderr)
    );
    assert!(!tmp.path().join("h.glb").exists());
}

#[test]
fn ctrl_c_stops_cleanly_and_leaves_no_partial_file() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let logs = tmp.path().join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    let good = std::fs::read_to_string(sample_log()).unwrap();
    for k in 0..60 {
        std::fs::write(logs.join(format!("take{k:02}.csv")), &good).unwrap();
    }
    let out_dir = tmp.path().join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_tracksuit"))
        .current_dir(root())
        .args([
            "convert",
            path_str(&logs),
            "-o",
            path_str(&out_dir),
            "--jobs",
            "1",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    while !out_dir.join("take00.glb").exists() && started.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    send_signal("INT", child.id());
    let out = child.wait_with_output().expect("the binary ends");
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("interrupted"),
        "{}",
        text(&out.stderr)
    );
    let written: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    assert!(
        !written.is_empty() && written.len() < 60,
        "stopped part way: {} files",
        written.len()
    );
    for file in &written {
        read_animation_file(file).unwrap_or_else(|e| panic!("{} is complete: {e}", file.display()));
    }
    assert!(partial_files(&out_dir).is_empty());
}

#[test]
fn a_calibration_file_scales_the_character_and_a_bad_one_is_refused() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let roles = [
        "head",
        "pelvis",
        "left_wrist",
        "right_wrist",
        "left_ankle",
        "right_ankle",
    ];
    let offsets: serde_json::Map<String, serde_json::Value> =
        roles.iter().map(|r| (r.to_string(), serde_json::json!({ "pos_local_m": [0.0, 0.0, 0.0], "rot_local_xyzw": [0.0, 0.0, 0.0, 1.0] }))).collect();
    let calibration = tmp.path().join("me.json");
    let json = serde_json::json!({ "format": "tracksuit calibration", "version": 1, "scale": 1.1, "offsets": offsets });
    std::fs::write(&calibration, json.to_string()).unwrap();
    let plain = tmp.path().join("plain.glb");
    let scaled = tmp.path().join("scaled.glb");
    let log = sample_log();
    for (file, extra) in [(&plain, None), (&scaled, Some(&calibration))] {
        let mut args = vec!["convert", path_str(&log), "-o", path_str(file)];
        match extra {
            Some(c) => args.extend(["--calibration", path_str(c)]),
            None => args.push("--no-calibrate"),
        }
        let out = tracksuit(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    let (plain, scaled) = (
        read_animation_file(&plain).unwrap(),
        read_animation_file(&scaled).unwrap(),
    );
    let shin = plain.skeleton().index_of("left_lower_leg").unwrap();
    let ratio = scaled.skeleton().offsets_in_parent()[shin].length()
        / plain.skeleton().offsets_in_parent()[shin].length();
    assert!(
        (ratio - 1.1).abs() < 1e-4,
        "bones scaled by the calibration: {ratio}"
    );

    std::fs::write(&calibration, "{ not json").unwrap();
    let out = tracksuit(&[
        "convert",
        path_str(&sample_log()),
        "-o",
        path_str(&tmp.path().join("bad.glb")),
        "--calibration",
        path_str(&calibration),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("me.json"),
        "{}",
        text(&out.stderr)
    );
    assert!(!tmp.path().join("bad.glb").exists());
}

/// Issue 12, hostile input 7: a conversion that would run on and on (a wild timestamp) ends
/// on SIGTERM, or fails at once where the reader refuses the row; never hangs, writes nothing.
#[test]
fn a_wild_timestamp_never_hangs_the_conversion() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let wild = tmp.path().join("wild.csv");
    let mut log_text = std::fs::read_to_string(sample_log()).unwrap();
    log_text.push_str("1e300,head,1.5,1.5,0.0,0,0,0,1\n");
    std::fs::write(&wild, log_text).unwrap();
    let glb = tmp.path().join("wild.glb");
    let mut child = Command::new(env!("CARGO_BIN_EXE_tracksuit"))
        .current_dir(root())
        .args(["convert", path_str(&wild), "-o", path_str(&glb)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    let mut signalled = false;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if !signalled && started.elapsed() > Duration::from_secs(5) {
            send_signal("TERM", child.id());
            signalled = true;
        }
        if started.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("still running 55 s after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = child.wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    if signalled {
        assert_eq!(status.code(), Some(130), "{stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
    } else {
        assert_eq!(status.code(), Some(1), "refused by the reader: {stderr}");
        assert!(stderr.contains("wild.csv:"), "names the line: {stderr}");
    }
    assert!(
        !glb.exists() && partial_files(tmp.path()).is_empty(),
        "nothing written"
    );
}

#[test]
fn a_gap_in_the_readings_is_noted_in_the_summary() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let gap = tmp.path().join("gap.csv");
    let lines: Vec<String> = std::fs::read_to_string(sample_log())
        .unwrap()
        .lines()
        .map(|line| match line.split_once(',') {
            Some((t, rest)) if t.parse::<f64>().is_ok_and(|t| t > 4.0) => {
                format!("{:.6},{rest}", t.parse::<f64>().unwrap() + 3.0)
            }
            _ => line.to_string(),
        })
        .collect();
    std::fs::write(&gap, lines.join("\n") + "\n").unwrap();
    let out = tracksuit(&[
        "convert",
        path_str(&gap),
        "-o",
        path_str(&tmp.path().join("gap.bvh")),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("1 gap(s) of 1 s or more in the readings (longest 3.0 s"),
        "{stdout}"
    );
}

#[test]
fn a_bvh_given_to_convert_points_to_tracksuit_trackers() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let bvh = root().join("assets/samples/procedural_walk.bvh");
    let out = tracksuit(&[
        "convert",
        path_str(&bvh),
        "-o",
        path_str(&tmp.path().join("x.glb")),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("is a BVH motion, not a tracker log")
            && stderr.contains("tracksuit trackers"),
        "{stderr}"
    );
}

/// Issue 12, hostile input 6: `--threads` and `--jobs` are capped, with a message.
#[test]
fn thread_counts_are_capped_with_a_message() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = tracksuit(&[
        "convert",
        path_str(&sample_log()),
        "-o",
        path_str(&tmp.path().join("w.bvh")),
        "--threads",
        "100000",
        "--jobs",
        "100000",
        "--stats",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("--threads 100000 capped to") && stderr.contains("--jobs 100000 capped to"),
        "{stderr}"
    );
    let stats: serde_json::Value =
        serde_json::from_str(text(&out.stdout).lines().last().unwrap()).unwrap();
    let threads = stats["threads_per_job"].as_u64().unwrap();
    assert!((1..=256).contains(&threads), "{threads}");
}

/// Issue 12, hostile input 6: a link loop beside a log: the log is converted once.
#[cfg(unix)]
#[test]
fn a_folder_with_a_link_loop_converts_its_log_once() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let logs = tmp.path().join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    std::fs::copy(sample_log(), logs.join("walk.csv")).unwrap();
    std::os::unix::fs::symlink(&logs, logs.join("loop")).unwrap();
    let out = tracksuit(&[
        "convert",
        path_str(&logs),
        "-o",
        path_str(&tmp.path().join("out")),
        "--format",
        "bvh",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("converted 1 file(s)"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn doctor_checks_the_default_model_and_calls_the_paper_baseline_optional() {
    if runtime_missing() {
        return;
    }
    let out = tracksuit(&["doctor"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    let line = |name: &str| {
        stdout
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("{name}: {stdout}"))
            .to_string()
    };
    assert!(line("body_int8.onnx").contains("ok:"), "{stdout}");
    assert!(line("trunk_shape.json").contains("ok:"), "{stdout}");
    let paper = line("body_paper.onnx");
    assert!(
        paper.contains("optional, not installed") || paper.contains("ok:"),
        "{stdout}"
    );
    assert!(!stdout.contains("missing"), "{stdout}");
}

/// A trunk shape file that is missing or not one stops `convert` before any model loads, names
/// the file and says how to go on without it.
#[test]
fn a_bad_trunk_shape_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("trunk\u{1b}.json");
    std::fs::write(
        &bad,
        "{\"format\": \"tracksuit trunk shape\", \"version\": 1}",
    )
    .unwrap();
    let missing = tmp.path().join("none.json");
    for file in [&bad, &missing] {
        let out_file = tmp.path().join("walk.glb");
        let out = tracksuit(&[
            "convert",
            path_str(&sample_log()),
            "-o",
            path_str(&out_file),
            "--trunk-shape",
            path_str(file),
        ]);
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("--no-trunk-shape"), "{stderr}");
        assert!(
            !stderr.chars().any(|c| c.is_control() && c != '\n'),
            "{stderr}"
        );
        assert!(!out_file.exists());
    }
}

/// Largest distance between the rest bones of two skeletons of the same joints, metres.
fn bones_apart_m(a: &tracksuit_math::Skeleton, b: &tracksuit_math::Skeleton) -> f32 {
    assert_eq!(a.names(), b.names());
    a.offsets_in_parent()
        .iter()
        .zip(b.offsets_in_parent())
        .map(|(x, y)| x.distance(*y))
        .fold(0.0, f32::max)
}

/// Issue 13: without `--calibration` each log calibrates itself (the same fit as `tracksuit
/// calibrate`), says so in one line (every line with `--stats`), and a folder converted in
/// parallel gives each log the body of its own, whatever the worker; `--no-calibrate` poses the
/// character as it is.
#[test]
fn convert_calibrates_each_log_from_itself_unless_told_not_to() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let auto = tmp.path().join("auto.glb");
    let out = tracksuit(&[
        "convert",
        path_str(&sample_log()),
        "-o",
        path_str(&auto),
        "--stats",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("body calibrated from the log's first 8.0 s: height")
            && stdout.contains("fit residual"),
        "{stdout}"
    );
    assert!(
        stdout.contains("thigh") && stdout.contains("tracker left_ankle"),
        "--stats: {stdout}"
    );
    let me = tmp.path().join("me.json");
    let made = tracksuit(&["calibrate", path_str(&sample_log()), "-o", path_str(&me)]);
    assert!(made.status.success(), "{}", text(&made.stderr));
    let calibrated = tracksuit_engine::Calibration::load(&me)
        .unwrap()
        .skeleton(&tracksuit_math::character::skeleton());
    let auto_anim = read_animation_file(&auto).unwrap();
    let apart_m = bones_apart_m(auto_anim.skeleton(), &calibrated);
    assert!(
        apart_m < 1e-3,
        "convert's body is calibrate's: {apart_m} m apart"
    );

    let plain = tmp.path().join("plain.glb");
    let out = tracksuit(&[
        "convert",
        path_str(&sample_log()),
        "-o",
        path_str(&plain),
        "--no-calibrate",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        !text(&out.stdout).contains("calibrated"),
        "{}",
        text(&out.stdout)
    );
    let plain_anim = read_animation_file(&plain).unwrap();
    let character = tracksuit_math::character::skeleton();
    assert!(bones_apart_m(plain_anim.skeleton(), &character) < 1e-5);
    assert!(
        bones_apart_m(auto_anim.skeleton(), &character) > 0.005,
        "the fitted body is not the character's"
    );

    let logs = tmp.path().join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    let walk = std::fs::read_to_string(sample_log()).unwrap();
    for name in ["a.csv", "b.csv", "c.csv"] {
        std::fs::write(logs.join(name), &walk).unwrap();
    }
    let out_dir = tmp.path().join("out");
    let out = tracksuit(&[
        "convert",
        path_str(&logs),
        "-o",
        path_str(&out_dir),
        "--jobs",
        "2",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert_eq!(
        stdout.matches("body calibrated from the log").count(),
        3,
        "{stdout}"
    );
    for name in ["a.glb", "b.glb", "c.glb"] {
        let anim = read_animation_file(&out_dir.join(name)).unwrap();
        let apart_m = bones_apart_m(anim.skeleton(), auto_anim.skeleton());
        assert!(
            apart_m < 1e-3,
            "{name}: its own fit, {apart_m} m from the single file's"
        );
        gltf_validator::assert_valid(&out_dir.join(name));
    }
}
