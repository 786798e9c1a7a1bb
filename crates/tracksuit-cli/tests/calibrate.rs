//! `tracksuit calibrate` end to end: a T-pose log made here (a body 0.9 times the character's
//! size) and the embedded sample walk, and the refusals: bad ranges, a missing tracker, a
//! T-pose too short or after the log's end, an existing output, a device as output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::{Quat, Vec3};
use tracksuit_engine::Calibration;
use tracksuit_math::{Skeleton, TrunkShape, character};
use tracksuit_testkit::repo_root as root;
use tracksuit_trackers::{TrackerLogWriter, TrackerPose, TrackerRole, TrackerSample};

/// Size of the T-pose body relative to the character.
const BODY_SCALE: f32 = 0.9;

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

fn sample_log() -> PathBuf {
    root().join("assets/samples/procedural_walk_trackers.csv")
}

/// The character scaled by `scale`.
fn scaled_character(scale: f32) -> Skeleton {
    let base = character::skeleton();
    let offsets = base
        .offsets_in_parent()
        .iter()
        .map(|o| *o * scale)
        .collect();
    base.with_offsets(offsets).unwrap()
}

/// A log of `secs` seconds at 90 Hz of `body` standing still in its rest (T) pose, turned
/// 30 degrees and standing at (1, 0, 0.5), every role but those in `without`.
fn write_tpose_log(path: &Path, body: &Skeleton, secs: f64, without: &[TrackerRole]) {
    let rest = character::tracked_rest_positions(body).unwrap();
    let turn = Quat::from_rotation_y(30f32.to_radians());
    let place = Vec3::new(1.0, 0.0, 0.5);
    let mut log = TrackerLogWriter::create(path).unwrap();
    for k in 0..=(secs * 90.0) as usize {
        for role in TrackerRole::ALL
            .into_iter()
            .filter(|r| !without.contains(r))
        {
            let pos = place + turn * rest[role.index()];
            let sample = TrackerSample::new(k as f64 / 90.0, role, TrackerPose::new(pos, turn));
            log.write_sample(&sample).unwrap();
        }
    }
    log.finish().unwrap();
}

/// The trunk shape `calibrate` gives a body by default (the shipped `models/trunk_shape.json`).
fn shipped_trunk() -> TrunkShape {
    TrunkShape::load(&root().join("models/trunk_shape.json")).unwrap()
}

/// Length of the bone from `joint`'s parent to `joint`.
fn bone_m(skeleton: &Skeleton, joint: &str) -> f32 {
    skeleton.offsets_in_parent()[skeleton.index_of(joint).unwrap()].length()
}

#[test]
fn a_tpose_gives_the_bodys_size_and_the_file_loads() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("tpose.csv");
    // A body with the trunk shape calibration assumes (a T-pose shows only its size).
    let body = shipped_trunk().apply(&scaled_character(BODY_SCALE));
    write_tpose_log(&log, &body, 3.0, &[]);
    let me = tmp.path().join("me.json");
    let out = tracksuit(&[
        "calibrate",
        path_str(&log),
        "--tpose",
        "0.5..2",
        "-o",
        path_str(&me),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("from the T-pose at 0.5 s .. 2.0 s (46 frames"),
        "{stdout}"
    );
    assert!(stdout.contains("height"), "{stdout}");
    assert!(
        stdout.contains("placed by the body models' trunk shape"),
        "{stdout}"
    );
    let calibration = Calibration::load(&me).unwrap();
    assert_eq!(calibration.trunk, Some(shipped_trunk()));
    let base = character::skeleton();
    let fitted = calibration.skeleton(&base);
    for joint in ["left_lower_leg", "left_foot", "left_lower_arm", "head"] {
        let (got, want) = (bone_m(&fitted, joint), bone_m(&body, joint));
        assert!(
            (got - want).abs() < 0.015,
            "{joint}: {got:.3} m, the body's {want:.3} m\n{stdout}"
        );
    }
    for role in TrackerRole::ALL {
        let offset = calibration.offsets[role.index()];
        assert!(
            offset.pos_local.length() < 0.01,
            "{role}: trackers sat on the joints: {:?}",
            offset.pos_local
        );
    }

    let again = tracksuit(&[
        "calibrate",
        path_str(&log),
        "--tpose",
        "0.5..2",
        "-o",
        path_str(&me),
    ]);
    assert_eq!(again.status.code(), Some(1));
    assert!(
        text(&again.stderr).contains("--force"),
        "{}",
        text(&again.stderr)
    );
    let forced = tracksuit(&[
        "calibrate",
        path_str(&log),
        "--tpose",
        "1..2",
        "--height",
        "1.60",
        "-o",
        path_str(&me),
        "--force",
    ]);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
}

#[test]
fn bad_ranges_missing_trackers_and_short_tposes_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("tpose.csv");
    write_tpose_log(&log, &scaled_character(BODY_SCALE), 3.0, &[]);
    let me = tmp.path().join("me.json");
    for (range, says) in [
        ("2..1", "must end after it starts"),
        ("0..100", "longer than 60"),
        ("1", "START..END"),
        ("-1..2", "start must be from 0"),
    ] {
        let arg = format!("--tpose={range}");
        let out = tracksuit(&["calibrate", path_str(&log), &arg, "-o", path_str(&me)]);
        assert_eq!(out.status.code(), Some(2), "{range}: a usage error");
        assert!(
            text(&out.stderr).contains(says),
            "{range}: {}",
            text(&out.stderr)
        );
    }
    for (range, says) in [("0..0.1", "too short"), ("10..12", "after the log's end")] {
        let out = tracksuit(&[
            "calibrate",
            path_str(&log),
            "--tpose",
            range,
            "-o",
            path_str(&me),
        ]);
        assert_eq!(out.status.code(), Some(1), "{range}");
        assert!(
            text(&out.stderr).contains(says),
            "{range}: {}",
            text(&out.stderr)
        );
    }
    let short = tmp.path().join("short.csv");
    write_tpose_log(&short, &scaled_character(BODY_SCALE), 2.0, &[]);
    let out = tracksuit(&["calibrate", path_str(&short), "-o", path_str(&me)]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("too short to calibrate from the motion"),
        "{stderr}"
    );
    let height = tracksuit(&[
        "calibrate",
        path_str(&log),
        "--height",
        "175",
        "-o",
        path_str(&me),
    ]);
    assert_eq!(
        height.status.code(),
        Some(2),
        "height in cm is a usage error"
    );

    let no_ankle = tmp.path().join("no_ankle.csv");
    write_tpose_log(
        &no_ankle,
        &scaled_character(BODY_SCALE),
        3.0,
        &[TrackerRole::LeftAnkle],
    );
    let out = tracksuit(&[
        "calibrate",
        path_str(&no_ankle),
        "--tpose",
        "0..2",
        "-o",
        path_str(&me),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("no_ankle.csv: the log has no readings of left_ankle"),
        "{stderr}"
    );

    let to_device = tracksuit(&[
        "calibrate",
        path_str(&log),
        "--tpose",
        "0..2",
        "-o",
        "/dev/null",
    ]);
    assert_eq!(to_device.status.code(), Some(1));
    let bvh = root().join("assets/samples/procedural_walk.bvh");
    let motion = tracksuit(&[
        "calibrate",
        path_str(&bvh),
        "--tpose",
        "0..2",
        "-o",
        path_str(&me),
    ]);
    assert!(
        text(&motion.stderr).contains("tracksuit trackers"),
        "{}",
        text(&motion.stderr)
    );
    assert!(!me.exists(), "nothing written by a refusal");
    assert!(sample_log().exists());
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

/// The calibrated convert writes the user's body (skeleton and mannequin on the calibrated rest
/// pose); `--character-proportions` writes the same rotations on the character's skeleton with
/// the root scaled by the hip heights; both pass the Khronos validator.
#[test]
fn a_calibrated_convert_takes_the_users_proportions_or_keeps_the_characters() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let tpose = tmp.path().join("tpose.csv");
    write_tpose_log(&tpose, &scaled_character(BODY_SCALE), 3.0, &[]);
    let me = tmp.path().join("me.json");
    let out = tracksuit(&[
        "calibrate",
        path_str(&tpose),
        "--tpose",
        "0..2",
        "-o",
        path_str(&me),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let calibration = Calibration::load(&me).unwrap();
    let base = character::skeleton();
    let calibrated = calibration.skeleton(&base);

    let users = tmp.path().join("users.glb");
    let avatar = tmp.path().join("avatar.glb");
    let walk = sample_log();
    for (glb, extra) in [(&users, None), (&avatar, Some("--character-proportions"))] {
        let mut args = vec!["convert", path_str(&walk), "-o", path_str(glb)];
        args.extend(["--calibration", path_str(&me)]);
        args.extend(extra);
        let out = tracksuit(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    let users_anim = tracksuit_export::read_animation_file(&users).unwrap();
    let avatar_anim = tracksuit_export::read_animation_file(&avatar).unwrap();
    for (k, (got, want)) in users_anim
        .skeleton()
        .offsets_in_parent()
        .iter()
        .zip(calibrated.offsets_in_parent())
        .enumerate()
    {
        assert!(
            got.distance(*want) < 1e-5,
            "{}: the glb's rest bone {got} is the calibration's {want}",
            base.names()[k]
        );
    }
    assert!(
        (bone_m(users_anim.skeleton(), "left_lower_leg") - bone_m(&base, "left_lower_leg")).abs()
            > 0.02,
        "the calibrated shin differs from the character's"
    );
    for (got, want) in avatar_anim
        .skeleton()
        .offsets_in_parent()
        .iter()
        .zip(base.offsets_in_parent())
    {
        assert!(got.distance(*want) < 1e-5, "the character's own bones");
    }
    assert_eq!(users_anim.len(), avatar_anim.len());
    let ratio = tracksuit_export::hip_height_m(&base) / tracksuit_export::hip_height_m(&calibrated);
    assert!((ratio - 1.0 / BODY_SCALE).abs() < 0.02, "hip ratio {ratio}");
    for frame in [0, users_anim.len() / 2, users_anim.len() - 1] {
        let (u, a) = (
            users_anim.pose(frame).unwrap(),
            avatar_anim.pose(frame).unwrap(),
        );
        for (qu, qa) in u.rot_local.iter().zip(&a.rot_local) {
            assert!(
                qu.dot(*qa).abs() > 1.0 - 1e-6,
                "frame {frame}: same local rotations"
            );
        }
        assert!(
            a.root_pos_world.distance(u.root_pos_world * ratio) < 1e-4,
            "frame {frame}: root scaled by the hip heights"
        );
    }
    tracksuit_testkit::gltf_validator::assert_valid(&users);
    tracksuit_testkit::gltf_validator::assert_valid(&avatar);
}

/// Largest difference of the segment lengths of two skeletons (every bone), metres, and its bone.
fn worst_bone(a: &Skeleton, b: &Skeleton) -> (f32, String) {
    a.offsets_in_parent()
        .iter()
        .zip(b.offsets_in_parent())
        .zip(a.names())
        .filter(|(_, name)| {
            !character::is_end_joint(name)
                && !name.contains("thumb")
                && !name.contains("index")
                && !name.contains("middle")
                && !name.contains("ring")
                && !name.contains("pinky")
        })
        .map(|((x, y), name)| ((x.length() - y.length()).abs(), name.clone()))
        .fold((0.0, String::new()), |best, next| {
            if next.0 > best.0 { next } else { best }
        })
}

/// The embedded sample walk is the character's own body with the trackers on its joints, its
/// trunk included, so it is calibrated with `--no-trunk-shape` (the character's hips, shoulders
/// and spine): the fit from its motion must come close to the character, say what it found,
/// and warn that 8 s is a short capture. A T-pose second in front of the same walk is used with the motion.
#[test]
fn the_sample_walk_calibrates_from_its_motion_alone_or_after_a_tpose() {
    if runtime_missing() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let me = tmp.path().join("walk.json");
    let out = tracksuit(&[
        "calibrate",
        path_str(&sample_log()),
        "--no-trunk-shape",
        "-o",
        path_str(&me),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(!stdout.contains("trunk shape"), "{stdout}");
    for says in [
        "from the motion of its first 8.0 s",
        "height",
        "thigh",
        "shin",
        "upper arm",
        "tracker right_ankle",
        "residual",
        "warning: only 8.0 s",
    ] {
        assert!(stdout.contains(says), "{says}: {stdout}");
    }
    let base = character::skeleton();
    let fitted = Calibration::load(&me).unwrap().skeleton(&base);
    let (worst_m, bone) = worst_bone(&fitted, &base);
    eprintln!(
        "the sample walk's fit: worst bone {bone} {:.1} cm off the character",
        worst_m * 100.0
    );
    assert!(
        worst_m < 0.05,
        "{bone} {worst_m} m off the character's\n{stdout}"
    );

    // A second of T-pose, then the walk three seconds later.
    let combined = tmp.path().join("tpose_then_walk.csv");
    write_tpose_log(&combined, &base, 1.5, &[]);
    let mut text_log = std::fs::read_to_string(&combined).unwrap();
    let walk = std::fs::read_to_string(sample_log()).unwrap();
    for line in walk
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("time"))
    {
        let (time, rest) = line.split_once(',').unwrap();
        let time: f64 = time.parse().unwrap();
        text_log += &format!("{:.6},{rest}\n", time + 3.0);
    }
    std::fs::write(&combined, text_log).unwrap();
    let both = tmp.path().join("both.json");
    let out = tracksuit(&[
        "calibrate",
        path_str(&combined),
        "--no-trunk-shape",
        "--tpose",
        "0.2..1.2",
        "-o",
        path_str(&both),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("from the T-pose at 0.2 s .. 1.2 s")
            && stdout.contains("proportions refined from the motion"),
        "{stdout}"
    );
    let refined = Calibration::load(&both).unwrap().skeleton(&base);
    let (worst_m, bone) = worst_bone(&refined, &base);
    eprintln!(
        "T-pose then walk: worst bone {bone} {:.1} cm off the character",
        worst_m * 100.0
    );
    assert!(worst_m < 0.05, "{bone} {worst_m} m off\n{stdout}");
}
