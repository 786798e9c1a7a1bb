//! One pipeline (issue 13): `tracksuit eval`'s number for a clip is the number a user gets
//! from the commands they have, `tracksuit trackers CLIP.bvh -o LOG.csv`, `tracksuit convert
//! LOG.csv -o OUT.bvh --delay 1 --fps 30 --calibration C.json`, `tracksuit retarget CLIP.bvh -o
//! GT.bvh --fps 30`, `tracksuit compare GT.bvh OUT.bvh --shift 0` (eval scores the pose shown
//! at each frame's own time).
//!
//! Both paths must see the same body: `convert` poses the character skeleton, so
//! - on the embedded sample (made on the character skeleton) eval's `given` body is compared
//!   with a convert under the default calibration (the character as it is, trackers at the
//!   joints), written to a file so a calibrating `convert` default cannot change it, and its
//!   `calibrated` body with a convert under the calibration eval fitted for it;
//! - on held-out clips (when `$TRACKSUIT_DATA` is there) eval's `calibrated` body is compared
//!   with a convert under the very calibration eval used for the clip (eval writes it under
//!   `--out DIR/calibrations/`).
//!
//! What differs between the paths is text: the log's numbers, the BVH files' Euler angles and
//! offsets, and the sample clip's skeleton read back from its BVH: measured 0.001 cm and
//! 0.003 deg on the sample and four held-out clips, far below
//! [`MPJPE_TOLERANCE_CM`] / [`MPJRE_TOLERANCE_DEG`]; a second copy of any per-frame step (a
//! missing filter, another calibration, a frame off by one) moves the numbers by far more.
//! Needs ONNX Runtime and the shipped models (skips with a message without the runtime).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use tracksuit_engine::Calibration;
use tracksuit_testkit::repo_root as root;

/// Largest difference allowed between eval's MPJPE and the user's path's, cm.
const MPJPE_TOLERANCE_CM: f64 = 0.02;
/// Largest difference allowed between eval's rotation error and the user's path's, degrees.
const MPJRE_TOLERANCE_DEG: f64 = 0.05;

/// Held-out clips taken from each data folder when the data is there.
const DATA_CLIPS: usize = 2;

fn tracksuit(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_tracksuit"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "tracksuit {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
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

/// The noise flags of `tracksuit trackers` that make eval's `noisy` trackers.
const NOISY: [&str; 8] = [
    "--noise-mm",
    "5",
    "--noise-deg",
    "1",
    "--offset-mm",
    "10",
    "--offset-deg",
    "3",
];

/// `tracksuit eval` on `clips` (copied into a folder of their own), exact trackers, delay 1:
/// per clip, (MPJPE, MPJRE) of model_ik for `body` and the calibration file it used, if any.
fn eval_numbers(clips: &[PathBuf], body: &str, dir: &Path) -> Vec<(f64, f64, Option<PathBuf>)> {
    eval_numbers_with(clips, body, &["--trackers", "exact"], dir)
}

/// [`eval_numbers`] with other tracker arguments (`--trackers noisy --seed N`).
fn eval_numbers_with(
    clips: &[PathBuf],
    body: &str,
    trackers: &[&str],
    dir: &Path,
) -> Vec<(f64, f64, Option<PathBuf>)> {
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    for (k, clip) in clips.iter().enumerate() {
        std::fs::copy(clip, data.join(format!("{k:02}.bvh"))).unwrap();
    }
    let out = dir.join("eval");
    let mut args = vec![
        "eval",
        "--data",
        s(&data),
        "--delays",
        "1",
        "--body",
        body,
        "--out",
        s(&out),
    ];
    args.extend_from_slice(trackers);
    tracksuit(&args);
    let text = std::fs::read_to_string(out.join("metrics.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let per_clip = json["per_clip"].as_array().expect("per-clip results");
    assert_eq!(per_clip.len(), clips.len(), "every clip evaluated: {text}");
    per_clip
        .iter()
        .map(|c| {
            let score = &c["scores"][body]["model_ik"]["1"];
            let file = c["calibration_file"].as_str().map(PathBuf::from);
            (
                score["mpjpe_cm"].as_f64().unwrap(),
                score["mpjre_deg"].as_f64().unwrap(),
                file,
            )
        })
        .collect()
}

/// The user's commands on `clip` with `calibration`: (MPJPE, MPJRE, shift) from `compare`.
fn user_path(clip: &Path, calibration: &Path, dir: &Path) -> (f64, f64, i64) {
    user_path_with(clip, calibration, &[], dir)
}

/// [`user_path`] with more `tracksuit trackers` arguments (noise, seed).
fn user_path_with(
    clip: &Path,
    calibration: &Path,
    trackers: &[&str],
    dir: &Path,
) -> (f64, f64, i64) {
    let (log, out, gt) = (dir.join("log.csv"), dir.join("out.bvh"), dir.join("gt.bvh"));
    let mut args = vec!["trackers", s(clip), "-o", s(&log), "--force"];
    args.extend_from_slice(trackers);
    tracksuit(&args);
    tracksuit(&[
        "convert",
        s(&log),
        "-o",
        s(&out),
        "--delay",
        "1",
        "--fps",
        "30",
        "--calibration",
        s(calibration),
        "--force",
    ]);
    tracksuit(&["retarget", s(clip), "-o", s(&gt), "--fps", "30", "--force"]);
    // Shift 0: eval scores the pose shown for each frame's own time, as a user sees it.
    let compared = tracksuit(&["compare", s(&gt), s(&out), "--shift", "0", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&compared.stdout).unwrap();
    (
        json["mpjpe_cm"].as_f64().unwrap(),
        json["mpjre_deg"].as_f64().unwrap(),
        json["shift_frames"].as_i64().unwrap(),
    )
}

fn assert_agree(name: &str, eval: (f64, f64), user: (f64, f64, i64)) {
    eprintln!(
        "{name}: eval {:.3} cm / {:.3} deg, user's path {:.3} cm / {:.3} deg (shift {})",
        eval.0, eval.1, user.0, user.1, user.2
    );
    assert!(
        (eval.0 - user.0).abs() <= MPJPE_TOLERANCE_CM,
        "{name}: MPJPE {} (eval) against {} (convert + compare)",
        eval.0,
        user.0
    );
    assert!(
        (eval.1 - user.1).abs() <= MPJRE_TOLERANCE_DEG,
        "{name}: MPJRE {} (eval) against {} (convert + compare)",
        eval.1,
        user.1
    );
}

#[test]
fn eval_and_the_users_commands_agree_on_the_sample() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let sample = root().join("assets/samples/procedural_walk.bvh");
    let given = eval_numbers(
        std::slice::from_ref(&sample),
        "given",
        &tmp.path().join("given"),
    );
    let calibration = tmp.path().join("character.json");
    Calibration::default().save(&calibration).unwrap();
    let (mpjpe, mpjre, _) = given[0];
    assert_agree(
        "sample, given",
        (mpjpe, mpjre),
        user_path(&sample, &calibration, tmp.path()),
    );
    let calibrated = eval_numbers(
        std::slice::from_ref(&sample),
        "calibrated",
        &tmp.path().join("calibrated"),
    );
    let (mpjpe, mpjre, fitted) = calibrated[0].clone();
    let fitted = fitted.expect("eval wrote the sample's calibration");
    assert_agree(
        "sample, calibrated",
        (mpjpe, mpjre),
        user_path(&sample, &fitted, tmp.path()),
    );
}

#[test]
fn eval_noisy_trackers_are_the_trackers_command_with_the_clips_seed() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let sample = root().join("assets/samples/procedural_walk.bvh");
    let noisy = ["--trackers", "noisy", "--seed", "7"];
    let given = eval_numbers_with(std::slice::from_ref(&sample), "given", &noisy, tmp.path());
    let calibration = tmp.path().join("character.json");
    Calibration::default().save(&calibration).unwrap();
    // The only clip of the folder: clip_seed(7, 0) = 7.
    let seed = tracksuit_eval::clip_seed(7, 0).to_string();
    let mut trackers = NOISY.to_vec();
    trackers.extend(["--seed", seed.as_str()]);
    let (mpjpe, mpjre, _) = given[0];
    assert_agree(
        "sample, noisy, given",
        (mpjpe, mpjre),
        user_path_with(&sample, &calibration, &trackers, tmp.path()),
    );
    // The noise moves the numbers (positions or rotations: noise need not raise the mean
    // position error, and on this clip it barely does), so the agreement means something.
    let exact = user_path(&sample, &calibration, tmp.path());
    assert!(
        (exact.0 - mpjpe).abs() > 5.0 * MPJPE_TOLERANCE_CM
            || (exact.1 - mpjre).abs() > 5.0 * MPJRE_TOLERANCE_DEG,
        "the noise changes the numbers ({} cm / {} deg exact, {mpjpe} / {mpjre} noisy)",
        exact.0,
        exact.1
    );
}

#[test]
fn eval_and_the_users_commands_agree_on_held_out_clips() {
    if runtime_missing() {
        return;
    }
    let Some(data) = tracksuit_mocap::shared_data_dir() else {
        tracksuit_testkit::skip("no shared motion data ($TRACKSUIT_DATA)");
        return;
    };
    let clips: Vec<PathBuf> = ["bandai-namco/test", "mixamo/test"]
        .iter()
        .flat_map(|folder| {
            tracksuit_mocap::bvh_files(&data.join(folder))
                .into_iter()
                .take(DATA_CLIPS)
        })
        .collect();
    if clips.is_empty() {
        tracksuit_testkit::skip("no held-out clips in the shared motion data");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let numbers = eval_numbers(&clips, "calibrated", tmp.path());
    for (clip, (mpjpe, mpjre, calibration)) in clips.iter().zip(numbers) {
        let calibration = calibration.expect("eval wrote the clip's calibration");
        let name = format!("{}, calibrated", clip.display());
        assert_agree(
            &name,
            (mpjpe, mpjre),
            user_path(clip, &calibration, tmp.path()),
        );
    }
}
