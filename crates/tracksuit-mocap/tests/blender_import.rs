//! The BVH files tracksuit writes import into Blender with the right skeleton and motion.
//!
//! Runs Blender headless (`blender` on `PATH`, or `$BLENDER`) on clips written by
//! [`save_clip`] with `tests/blender/check_bvh_import.py`, which imports each file with
//! `bpy.ops.import_anim.bvh` and prints the armature, bone count, action frame range, scene
//! fps and world-space bone heads. This test checks them against the clip and our own FK.
//! Skipped with a message when Blender is not installed (Debian:
//! `apt-get install -y --no-install-recommends blender`).
//!
//! Blender's BVH import: one bone per `ROOT`/`JOINT` (an `End Site` only sets its parent's
//! tail, zero-length tails are lengthened), file frame `k` keyed at Blender frame `1 + k`,
//! position channels taken as the root's absolute position (like our writer), and with the
//! default axes (`axis_forward='-Z'`, `axis_up='Y'`) a file point `(x, y, z)` lands at
//! Blender `(x, -z, y)`; `global_scale=0.01` turns our centimetres into metres.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use glam::{Quat, Vec3};
use tracksuit_math::{character, forward_kinematics, Pose};
use tracksuit_mocap::{bvh_files, load_clip, save_clip, shared_data_dir, Clip};

/// Bones whose world-space heads are compared (extremities and the root).
const CHECKED_BONES: [&str; 9] = [
    "pelvis", "head", "head_end", "left_hand", "right_hand", "left_foot", "right_foot",
    "left_index_tip", "right_toes_end",
];

/// Largest accepted head position difference (metres).
const TOLERANCE_M: f32 = 1e-3;

/// Longest a single Blender run may take.
const BLENDER_TIMEOUT: Duration = Duration::from_secs(120);

/// Blender from `$BLENDER`, else `blender` on `PATH`.
fn find_blender() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("BLENDER").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|dir| dir.join("blender")).find(|p| p.is_file())
}

fn script_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/blender/check_bvh_import.py")
}

/// A 1.6 s clip on the character: walking forward while turning, knees, elbows, shoulders,
/// spine, head and fingers bending, with angles large enough to exercise the Euler order.
fn synthetic_clip() -> Clip {
    let skeleton = character::skeleton();
    let fps = 30.0;
    let j = |name: &str| skeleton.index_of(name).unwrap_or_else(|| panic!("character has {name}"));
    let poses = (0..48)
        .map(|k| {
            let t = k as f32 / fps;
            let phase = t * std::f32::consts::TAU;
            let mut pose = Pose::rest(skeleton.len(), Vec3::new(0.3 * t.sin(), 0.93 + 0.02 * phase.sin(), 0.8 * t));
            let r = &mut pose.rot_local;
            r[j("pelvis")] = Quat::from_rotation_y(0.9 * t) * Quat::from_rotation_x(0.1 * phase.sin());
            r[j("spine")] = Quat::from_euler(glam::EulerRot::YXZ, 0.3 * phase.cos(), 0.25, 0.1 * phase.sin());
            r[j("chest")] = Quat::from_rotation_z(0.2 * phase.sin());
            r[j("head")] = Quat::from_euler(glam::EulerRot::XYZ, 0.4 * phase.sin(), 0.7, -0.2);
            r[j("left_upper_arm")] = Quat::from_euler(glam::EulerRot::ZYX, -1.1, 0.5 * phase.sin(), 0.3);
            r[j("left_lower_arm")] = Quat::from_rotation_y(1.2 + 0.8 * phase.sin());
            r[j("left_hand")] = Quat::from_euler(glam::EulerRot::XZY, 0.6, 0.3, -0.4);
            r[j("right_upper_arm")] = Quat::from_euler(glam::EulerRot::ZYX, 1.0, -0.4, 0.2 * phase.cos());
            r[j("right_lower_arm")] = Quat::from_rotation_y(-1.8 * (0.5 + 0.5 * phase.cos()));
            r[j("left_upper_leg")] = Quat::from_rotation_x(-0.6 * phase.sin());
            r[j("left_lower_leg")] = Quat::from_rotation_x(1.3 * (0.5 + 0.5 * phase.sin()));
            r[j("left_foot")] = Quat::from_rotation_x(-0.3);
            r[j("right_upper_leg")] = Quat::from_rotation_x(0.6 * phase.sin()) * Quat::from_rotation_z(0.15);
            r[j("right_lower_leg")] = Quat::from_rotation_x(1.3 * (0.5 - 0.5 * phase.sin()));
            r[j("right_toes")] = Quat::from_rotation_x(0.4);
            for finger in character::FINGERS {
                for s in 1..=3 {
                    r[j(&format!("left_{finger}_{s}"))] = Quat::from_rotation_z(-0.5 * (0.5 + 0.5 * phase.sin()));
                }
            }
            // Past 90 degrees on the middle axis of the Z-X-Y channel order.
            r[j("neck")] = Quat::from_rotation_x(1.7 * (t / 1.6));
            pose
        })
        .collect();
    Clip { skeleton, fps, poses }
}

/// What the Blender script reported.
#[derive(Debug, Default)]
struct Report {
    armatures: Option<usize>,
    bones: Option<usize>,
    frame_range: Option<(f32, f32)>,
    fps: Option<f32>,
    heads: Vec<(usize, String, Vec3)>,
    missing: Vec<String>,
}

fn parse_report(stdout: &str) -> Result<Report, String> {
    let mut report = Report::default();
    for line in stdout.lines() {
        let Some(rest) = line.strip_prefix("TRACKSUIT ") else { continue };
        let words: Vec<&str> = rest.split_whitespace().collect();
        let num = |i: usize| -> Result<f32, String> {
            words.get(i).and_then(|w| w.parse::<f64>().ok()).map(|v| v as f32).ok_or_else(|| format!("bad line {line:?}"))
        };
        match words.first().copied() {
            Some("armatures") => report.armatures = Some(num(1)? as usize),
            Some("bones") => report.bones = Some(num(1)? as usize),
            Some("frame_range") => report.frame_range = Some((num(1)?, num(2)?)),
            Some("fps") => report.fps = Some(num(1)?),
            Some("head") if words.len() == 6 => {
                report.heads.push((num(1)? as usize, words[2].to_string(), Vec3::new(num(3)?, num(4)?, num(5)?)))
            }
            Some("missing") => report.missing.push(words.get(1).unwrap_or(&"?").to_string()),
            _ => return Err(format!("unexpected line {line:?}")),
        }
    }
    Ok(report)
}

/// The last `n` lines of `text`.
fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// Runs the import script on `bvh`; returns its stdout, or an error with Blender's output.
fn run_blender(blender: &Path, bvh: &Path, frames: &[usize], work: &Path) -> Result<String, String> {
    let out_path = work.join(format!("{}.stdout", bvh.file_name().unwrap().to_string_lossy()));
    let err_path = out_path.with_extension("stderr");
    let frames_arg = frames.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(",");
    let mut child = Command::new(blender)
        .args(["-b", "--factory-startup", "--python-exit-code", "3", "--python"])
        .arg(script_path())
        .arg("--")
        .arg(bvh)
        .arg(frames_arg)
        .arg(CHECKED_BONES.join(","))
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).map_err(|e| e.to_string())?)
        .stderr(std::fs::File::create(&err_path).map_err(|e| e.to_string())?)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", blender.display()))?;
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break Some(status);
        }
        if started.elapsed() > BLENDER_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let output = format!("--- stdout (tail) ---\n{}\n--- stderr (tail) ---\n{}", tail(&stdout, 40), tail(&stderr, 40));
    match status {
        Some(s) if s.success() => Ok(stdout),
        Some(s) => Err(format!("Blender failed ({s}) on {}\n{output}", bvh.display())),
        None => Err(format!("Blender ran over {BLENDER_TIMEOUT:?} on {}\n{output}", bvh.display())),
    }
}

/// Writes `clip`, imports it into Blender and checks the armature and motion against it.
fn check_clip_in_blender(blender: &Path, clip: &Clip, label: &str, work: &Path) -> Result<(), String> {
    let path = work.join(format!("{label}.bvh"));
    save_clip(clip, &path).map_err(|e| format!("{label}: save_clip failed: {e}"))?;
    let n = clip.len();
    let mut frames = vec![0, n / 3, n / 2, n - 1];
    frames.dedup();
    let started = Instant::now();
    let stdout = run_blender(blender, &path, &frames, work)?;
    let report = parse_report(&stdout).map_err(|e| format!("{label}: {e}\n{}", tail(&stdout, 40)))?;
    eprintln!("{label}: {n} frames, Blender took {:.1} s", started.elapsed().as_secs_f32());

    let mut problems = Vec::new();
    if report.armatures != Some(1) {
        problems.push(format!("expected exactly one armature, Blender has {:?}", report.armatures));
    }
    // One bone per ROOT/JOINT; Blender makes no bone for an `End Site`.
    if report.bones != Some(clip.skeleton.len()) {
        problems.push(format!("expected {} bones, Blender has {:?}", clip.skeleton.len(), report.bones));
    }
    if report.frame_range != Some((1.0, n as f32)) {
        problems.push(format!("expected action frame range (1, {n}), Blender has {:?}", report.frame_range));
    }
    match report.fps {
        Some(fps) if (fps - clip.fps).abs() < 1e-3 => {}
        fps => problems.push(format!("expected scene fps {}, Blender has {fps:?}", clip.fps)),
    }
    if !report.missing.is_empty() {
        problems.push(format!("bones missing in Blender: {:?}", report.missing));
    }
    if report.heads.len() + report.missing.len() != frames.len() * CHECKED_BONES.len() {
        problems.push(format!("expected {} head positions, got {}", frames.len() * CHECKED_BONES.len(), report.heads.len()));
    }
    let mut worst = 0.0f32;
    for (frame, name, blender_pos) in &report.heads {
        let fk = forward_kinematics(&clip.skeleton, &clip.poses[*frame]);
        let p = fk[clip.skeleton.index_of(name).expect("checked bones are character joints")].pos_world;
        // BVH (x, y, z) (+Y up, facing +Z) -> Blender (x, -z, y) (+Z up, facing -Y).
        let expected = Vec3::new(p.x, -p.z, p.y);
        let error = (*blender_pos - expected).length();
        worst = worst.max(error);
        if error > TOLERANCE_M {
            problems.push(format!("frame {frame} {name}: Blender {blender_pos:?}, FK {expected:?} ({:.1} mm)", error * 1e3));
        }
    }
    eprintln!("{label}: worst head error {:.3} mm over {} positions", worst * 1e3, report.heads.len());
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("{label} ({}):\n  {}\n{}", path.display(), problems.join("\n  "), tail(&stdout, 20)))
    }
}

#[test]
fn blender_imports_written_bvh() {
    let Some(blender) = find_blender() else {
        eprintln!("skipping: blender not found (apt-get install blender)");
        return;
    };
    let work = tempfile::tempdir().expect("temp dir");
    let mut failures = Vec::new();

    let clip = synthetic_clip();
    if let Err(e) = check_clip_in_blender(&blender, &clip, "synthetic", work.path()) {
        failures.push(e);
    }

    match shared_data_dir() {
        None => eprintln!("skipping the real clip: TRACKSUIT_DATA (or ~/.cache/tracksuit-data) not found"),
        Some(dir) => {
            let test_dir = dir.join("mixamo").join("test");
            match bvh_files(&test_dir).first() {
                None => eprintln!("skipping the real clip: no .bvh files in {}", test_dir.display()),
                Some(path) => {
                    let clip = load_clip(path).unwrap_or_else(|e| panic!("load_clip({}): {e}", path.display()));
                    assert!(!clip.is_empty(), "{} has frames", path.display());
                    let label = format!("mixamo_{}", path.file_stem().unwrap().to_string_lossy());
                    if let Err(e) = check_clip_in_blender(&blender, &clip, &label, work.path()) {
                        failures.push(e);
                    }
                }
            }
        }
    }

    assert!(failures.is_empty(), "Blender import checks failed:\n{}", failures.join("\n\n"));
}
