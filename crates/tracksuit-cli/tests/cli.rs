//! The `tracksuit` binary end to end on the project's sample motion.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerRole};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/samples/procedural_walk.bvh")
}

fn tracksuit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tracksuit"))
        .args(args)
        .output()
        .expect("the binary runs")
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
    let out = tracksuit(&[
        "trackers",
        path_str(&sample()),
        "-o",
        path_str(&log),
        "--rate",
        "90",
        "--noise-mm",
        "5",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let samples: Vec<_> = TrackerLogReader::open(&log, ReadMode::Strict)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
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
    let forced = tracksuit(&[
        "trackers",
        path_str(&sample()),
        "-o",
        path_str(&log),
        "--force",
    ]);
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
    let rate = tracksuit(&[
        "trackers",
        path_str(&sample()),
        "-o",
        path_str(&log),
        "--rate=-3",
    ]);
    assert!(
        !rate.status.success() && stderr(&rate).contains("--rate"),
        "{}",
        stderr(&rate)
    );
}

#[test]
fn retarget_round_trips_our_own_bvh() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a.bvh");
    let b = tmp.path().join("b.bvh");
    assert!(
        tracksuit(&["retarget", path_str(&sample()), "-o", path_str(&a)])
            .status
            .success()
    );
    assert!(
        tracksuit(&["retarget", path_str(&a), "-o", path_str(&b), "--fps", "60"])
            .status
            .success()
    );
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
    let out = tracksuit(&[
        "dataset",
        "--body",
        path_str(&input),
        "--hands",
        path_str(&input),
        "-o",
        path_str(&out_dir),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for file in [
        "body_inputs.npy",
        "body_targets.npy",
        "hand_inputs.npy",
        "hand_targets.npy",
        "skeleton.json",
        "manifest.json",
    ] {
        assert!(out_dir.join(file).is_file(), "{file}");
    }
    let none = tracksuit(&["dataset", "-o", path_str(&out_dir)]);
    assert!(!none.status.success());
}

#[test]
fn info_summarises_a_tracker_log() {
    let log = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/samples/procedural_walk_trackers.csv");
    let out = tracksuit(&["info", path_str(&log)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("left_ankle") && text.contains("90.0 Hz"),
        "{text}"
    );
}

fn log_header() -> &'static str {
    "# tracksuit tracker log v1\n# units: time=s position=m rotation=quaternion(xyzw) frame=+Y-up right-handed, metres\ntime_s,role,px,py,pz,qx,qy,qz,qw\n"
}

#[cfg(unix)]
fn is_char_device(path: &str) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// Issue 12, hostile input 2: `--force` never turns a device, a pipe or a folder into a file.
#[cfg(unix)]
#[test]
fn outputs_that_are_not_regular_files_are_refused_even_with_force() {
    let tmp = tempfile::tempdir().unwrap();
    let link = tmp.path().join("null.csv");
    std::os::unix::fs::symlink("/dev/null", &link).unwrap();
    let link_glb = tmp.path().join("null.glb");
    std::os::unix::fs::symlink("/dev/null", &link_glb).unwrap();
    let folder = tmp.path().join("folder.csv");
    std::fs::create_dir(&folder).unwrap();
    let bvh = path_str(&sample()).to_string();
    let log = path_str(&log_sample()).to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["retarget", &bvh, "-o", "/dev/null", "--force"],
            "/dev/null is a character device, not a regular file",
        ),
        (
            vec!["trackers", &bvh, "-o", "/dev/full", "--force"],
            "/dev/full is a character device, not a regular file",
        ),
        (
            vec!["trackers", &bvh, "-o", path_str(&link), "--force"],
            "is a symbolic link to a character device",
        ),
        (
            vec!["convert", &log, "-o", path_str(&link_glb), "--force"],
            "is a symbolic link to a character device",
        ),
        (
            vec!["trackers", &bvh, "-o", path_str(&folder), "--force"],
            "is a folder, not a regular file",
        ),
    ];
    for (args, want) in cases {
        let out = tracksuit(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(want), "{args:?}: {}", stderr(&out));
    }
    assert!(
        is_char_device("/dev/null") && is_char_device("/dev/full"),
        "the devices are still devices"
    );
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(folder.is_dir() && std::fs::read_dir(&folder).unwrap().count() == 0);
    let fifo = tmp.path().join("fifo.csv");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let out = tracksuit(&["trackers", &bvh, "-o", path_str(&fifo), "--force"]);
        assert!(
            !out.status.success() && stderr(&out).contains("is a named pipe (FIFO)"),
            "{}",
            stderr(&out)
        );
    }
}

/// A link to a regular file is replaced itself, as `mv` does; the file it pointed to is kept.
#[cfg(unix)]
#[test]
fn a_link_to_a_file_is_replaced_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let original = tmp.path().join("original.csv");
    std::fs::write(&original, "precious").unwrap();
    let link = tmp.path().join("link.csv");
    std::os::unix::fs::symlink(&original, &link).unwrap();
    let refused = tracksuit(&["trackers", path_str(&sample()), "-o", path_str(&link)]);
    assert!(
        !refused.status.success() && stderr(&refused).contains("--force"),
        "a link counts as existing: {}",
        stderr(&refused)
    );
    let out = tracksuit(&[
        "trackers",
        path_str(&sample()),
        "-o",
        path_str(&link),
        "--force",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::symlink_metadata(&link).unwrap().is_file());
    assert_eq!(std::fs::read_to_string(&original).unwrap(), "precious");
}

/// Issue 12, hostile input 6: numbers out of their plausible range are usage errors (status 2)
/// naming the argument, and nothing is written or created.
#[test]
fn numeric_arguments_are_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let bvh = path_str(&sample()).to_string();
    let log = path_str(&log_sample()).to_string();
    let new_dir = tmp.path().join("new");
    let glb = new_dir.join("x.glb");
    let csv = new_dir.join("x.csv");
    let (glb, csv) = (path_str(&glb).to_string(), path_str(&csv).to_string());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["trackers", &bvh, "-o", &csv, "--noise-mm", "1e30"],
            "--noise-mm",
        ),
        (
            vec!["trackers", &bvh, "-o", &csv, "--offset-mm", "1001"],
            "--offset-mm",
        ),
        (
            vec!["trackers", &bvh, "-o", &csv, "--offset-deg", "400"],
            "--offset-deg",
        ),
        (
            vec!["trackers", &bvh, "-o", &csv, "--noise-deg", "NaN"],
            "--noise-deg",
        ),
        (
            vec!["trackers", &bvh, "-o", &csv, "--rate", "1e-300"],
            "--rate",
        ),
        (
            vec!["convert", &log, "-o", &glb, "--fps", "1e-300"],
            "--fps",
        ),
        (vec!["convert", &log, "-o", &glb, "--delay", "0"], "--delay"),
        (
            vec!["convert", &log, "-o", &glb, "--threads", "0"],
            "--threads",
        ),
        (vec!["convert", &log, "-o", &glb, "--jobs=0"], "--jobs"),
        (vec!["retarget", &bvh, "-o", &csv, "--fps", "inf"], "--fps"),
        (
            vec!["dataset", "--body", &bvh, "-o", &csv, "--copies", "0"],
            "--copies",
        ),
        (
            vec!["dataset", "--body", &bvh, "-o", &csv, "--height-sigma", "5"],
            "--height-sigma",
        ),
        (vec!["bench", "--frames", "0"], "--frames"),
        (
            vec!["eval", "--data", &bvh, "--tracker-rate", "0"],
            "--tracker-rate",
        ),
    ];
    for (args, flag) in cases {
        let out = tracksuit(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains(flag) && stderr(&out).contains("must be from"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    assert!(!new_dir.exists(), "nothing created");
    let hostile = tracksuit(&["convert", &log, "-o", &glb, "--fps", "\x1b]0;PWNED\x07"]);
    assert_eq!(hostile.status.code(), Some(2));
    assert!(
        !stderr(&hostile).contains('\x1b') && stderr(&hostile).contains("\\x1b]0;PWNED\\x07"),
        "{:?}",
        stderr(&hostile)
    );
    let help = tracksuit(&["convert", "--help"]);
    assert!(help.status.success() && String::from_utf8_lossy(&help.stdout).contains("--fps"));
}

fn log_sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/samples/procedural_walk_trackers.csv")
}

/// Issue 12, hostile input 6: a log with no valid rows is an error, not `inf .. -inf`.
#[test]
fn info_on_a_log_without_readings_fails() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = tmp.path().join("empty.csv");
    std::fs::write(&empty, log_header()).unwrap();
    let bad_rows = tmp.path().join("bad_rows.csv");
    std::fs::write(
        &bad_rows,
        format!("{}0.0,head,x,0,0,0,0,0,1\n", log_header()),
    )
    .unwrap();
    for args in [
        vec!["info", path_str(&empty)],
        vec!["info", path_str(&bad_rows), "--lenient"],
    ] {
        let out = tracksuit(&args);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stdout)
        );
        assert!(
            stderr(&out).contains("no valid tracker readings"),
            "{}",
            stderr(&out)
        );
        assert!(!String::from_utf8_lossy(&out.stdout).contains("inf"));
    }
}

/// Issue 12, hostile input 4: a file name with terminal escapes is quoted escaped.
#[cfg(unix)]
#[test]
fn file_names_with_control_characters_are_escaped() {
    let tmp = tempfile::tempdir().unwrap();
    let hostile = tmp.path().join("x\x1b]0;PWNED\x07\x1b[2J.csv");
    std::fs::write(&hostile, log_header()).unwrap();
    let out = tracksuit(&["info", path_str(&hostile)]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        !err.contains('\x1b') && !err.contains('\x07'),
        "no raw escape reaches the terminal: {err:?}"
    );
    assert!(err.contains("x\\x1b]0;PWNED\\x07\\x1b[2J.csv"), "{err}");
    let role = tmp.path().join("role.csv");
    std::fs::write(
        &role,
        format!(
            "{}0.0,\x1b]0;PWNED\x07\x1b[2J,0,0,0,0,0,0,1\n",
            log_header()
        ),
    )
    .unwrap();
    // convert reads the log only once the models are loaded
    let commands: &[&str] = if tracksuit_infer::Runtime::get().is_ok() {
        &["info", "convert"]
    } else {
        &["info"]
    };
    for &command in commands {
        let out = tracksuit(
            &[
                command,
                path_str(&role),
                "-o",
                path_str(&tmp.path().join("role.glb")),
            ][..if command == "info" { 2 } else { 4 }],
        );
        let err = stderr(&out);
        assert!(
            !out.status.success() && !err.contains('\x1b') && err.contains("\\x1b]0;PWNED"),
            "{command}: {err:?}"
        );
    }
}

/// Issue 12, hostile input 5: a temporary left by a killed run is removed by the next run
/// writing into that folder; other files are left alone.
#[cfg(target_os = "linux")]
#[test]
fn a_stale_partial_of_a_dead_run_is_cleaned_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    let mut child = Command::new("true").spawn().unwrap();
    let dead_pid = child.id();
    child.wait().unwrap();
    let stale = tmp
        .path()
        .join(format!(".tracksuit-{dead_pid}-aB3xZ9.partial"));
    std::fs::write(&stale, vec![0u8; 1 << 20]).unwrap();
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(60);
    std::fs::File::options()
        .write(true)
        .open(&stale)
        .unwrap()
        .set_modified(old)
        .unwrap();
    let not_ours = tmp.path().join(".tracksuit-notes.partial.txt");
    std::fs::write(&not_ours, "mine").unwrap();
    let out = tracksuit(&[
        "trackers",
        path_str(&sample()),
        "-o",
        path_str(&tmp.path().join("log.csv")),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stale.exists(), "the dead run's partial was removed");
    assert!(not_ours.exists());
    let names: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

/// Issue 12, hostile input 6: a symlink loop in a folder is not walked.
#[cfg(unix)]
#[test]
fn folder_walks_do_not_follow_links_into_loops() {
    let tmp = tempfile::tempdir().unwrap();
    let logs = tmp.path().join("logs");
    std::fs::create_dir_all(logs.join("sub")).unwrap();
    std::os::unix::fs::symlink(&logs, logs.join("sub/loop")).unwrap();
    std::fs::write(logs.join("sub/notes.txt"), "not a log").unwrap();
    let started = std::time::Instant::now();
    let out = tracksuit(&[
        "convert",
        path_str(&logs),
        "-o",
        path_str(&tmp.path().join("out")),
    ]);
    assert!(started.elapsed() < std::time::Duration::from_secs(20));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("1 symbolic link(s) to folders not followed"),
        "{}",
        stderr(&out)
    );
    assert!(stderr(&out).contains("no tracker logs"), "{}", stderr(&out));
}

/// Issue 12, finding 3 of the fresh machine: doctor names the folder it resolved.
#[test]
fn doctor_prints_the_resolved_models_folder() {
    let out = tracksuit(&["doctor"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .find(|l| l.starts_with("models in "))
        .expect("a models line");
    let folder = line.trim_start_matches("models in ").trim_end_matches(':');
    assert!(
        Path::new(folder).is_absolute() && Path::new(folder).join("body_int8.onnx").is_file(),
        "{line}"
    );
}

/// Issue 12, hostile input 5, with the real binary: `kill -9` in the middle of writing a long
/// tracker log leaves the temporary; the next run into the folder removes it.
#[cfg(target_os = "linux")]
#[test]
fn kill_9_during_a_long_write_leaves_a_temporary_the_next_run_removes() {
    let tmp = tempfile::tempdir().unwrap();
    let long = tmp.path().join("long.bvh");
    let made = tracksuit(&[
        "retarget",
        path_str(&sample()),
        "-o",
        path_str(&long),
        "--fps",
        "1000",
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    let out_dir = tmp.path().join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let partials = || -> Vec<PathBuf> {
        let ours = |p: &PathBuf| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(".tracksuit-"))
        };
        std::fs::read_dir(&out_dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(ours)
            .collect()
    };
    let mut caught = false;
    for attempt in 0..5 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tracksuit"))
            .args([
                "trackers",
                path_str(&long),
                "-o",
                path_str(&out_dir.join(format!("log{attempt}.csv"))),
                "--rate",
                "2000",
            ])
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        while child.try_wait().unwrap().is_none() && partials().is_empty() {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        child.kill().ok(); // SIGKILL
        child.wait().unwrap();
        if !partials().is_empty() {
            caught = true;
            break;
        }
    }
    assert!(caught, "a write was killed half way");
    for partial in partials() {
        let idle = std::time::SystemTime::now() - std::time::Duration::from_secs(60);
        std::fs::File::options()
            .write(true)
            .open(&partial)
            .unwrap()
            .set_modified(idle)
            .unwrap();
    }
    let next = tracksuit(&[
        "trackers",
        path_str(&sample()),
        "-o",
        path_str(&out_dir.join("next.csv")),
    ]);
    assert!(next.status.success(), "{}", stderr(&next));
    assert!(partials().is_empty(), "left: {:?}", partials());
}
