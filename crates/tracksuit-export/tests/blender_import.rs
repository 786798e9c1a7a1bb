//! The .glb and .bvh files tracksuit writes import into Blender with the full skeleton and the
//! right motion (issue 5).
//!
//! Runs Blender headless (`blender` on `PATH`, or `$BLENDER`) with
//! `tests/blender/check_gltf_import.py` (glTF importer) and `tests/blender/check_bvh_import.py`
//! (BVH importer) on a synthetic animation and checks the armature, the bone names, the action's
//! frame range, world-space bone heads against our forward kinematics at several frames, and
//! for the glTF that the mannequin mesh is skinned and follows the root. Skipped with a message
//! when Blender is not installed (Debian: `apt-get install -y --no-install-recommends blender
//! python3-numpy`).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use glam::Vec3;
use tracksuit_export::{mannequin, write_animation, Animation, OutputFormat};
use tracksuit_math::forward_kinematics;

/// Bones whose world-space heads are compared (the root, extremities, fingertips).
const CHECKED_BONES: [&str; 10] = [
    "pelvis", "head", "head_end", "left_hand", "right_hand", "left_foot", "right_toes_end", "left_index_tip",
    "right_thumb_tip", "left_pinky_3",
];

/// Largest accepted head position difference (metres).
const TOLERANCE_M: f32 = 1e-3;

/// Longest a single Blender run may take.
const BLENDER_TIMEOUT: Duration = Duration::from_secs(180);

fn find_blender() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("BLENDER").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(path));
    }
    common::find_on_path("blender")
}

/// What a Blender script reported.
#[derive(Debug, Default)]
struct Report {
    armatures: Option<usize>,
    bones: Option<usize>,
    bone_names: Vec<String>,
    meshes: Option<usize>,
    skinned_vertices: Option<usize>,
    frame_range: Option<(f32, f32)>,
    heads: Vec<(usize, String, Vec3)>,
    mesh_bounds: Vec<(usize, Vec3, Vec3)>,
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
        let vec = |i: usize| -> Result<Vec3, String> { Ok(Vec3::new(num(i)?, num(i + 1)?, num(i + 2)?)) };
        match words.first().copied() {
            Some("armatures") => report.armatures = Some(num(1)? as usize),
            Some("bones") => report.bones = Some(num(1)? as usize),
            Some("bone") => report.bone_names.push(words.get(1).unwrap_or(&"?").to_string()),
            Some("meshes") => report.meshes = Some(num(1)? as usize),
            Some("skinned_vertices") => report.skinned_vertices = Some(num(1)? as usize),
            Some("frame_range") => report.frame_range = Some((num(1)?, num(2)?)),
            Some("fps") => {}
            Some("head") if words.len() == 6 => report.heads.push((num(1)? as usize, words[2].to_string(), vec(3)?)),
            Some("mesh_bounds") if words.len() == 8 => report.mesh_bounds.push((num(1)? as usize, vec(2)?, vec(5)?)),
            Some("missing") => report.missing.push(words.get(1).unwrap_or(&"?").to_string()),
            _ => return Err(format!("unexpected line {line:?}")),
        }
    }
    Ok(report)
}

/// Runs a script under Blender with `args` after `--`; returns stdout, or an error with output.
fn run_blender(blender: &Path, script: &str, args: &[String], work: &Path, label: &str) -> Result<String, String> {
    let out_path = work.join(format!("{label}.stdout"));
    let err_path = work.join(format!("{label}.stderr"));
    let mut child = Command::new(blender)
        .args(["-b", "--factory-startup", "--python-exit-code", "3", "--python"])
        .arg(common::repo_root().join("tests/blender").join(script))
        .arg("--")
        .args(args)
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
    let output = format!("--- stdout ---\n{}\n--- stderr ---\n{}", common::tail(&stdout, 40), common::tail(&stderr, 40));
    eprintln!("{label}: Blender took {:.1} s", started.elapsed().as_secs_f32());
    match status {
        Some(s) if s.success() => Ok(stdout),
        Some(s) => Err(format!("Blender failed ({s}) on {label}\n{output}")),
        None => Err(format!("Blender ran over {BLENDER_TIMEOUT:?} on {label}\n{output}")),
    }
}

/// Frames checked: the first, two inside and the last.
fn checked_frames(animation: &Animation) -> Vec<usize> {
    let n = animation.len();
    let mut frames = vec![0, n / 3, n / 2, n - 1];
    frames.dedup();
    frames
}

/// Our FK of `name` at `frame`, in Blender's axes (glTF/BVH (x, y, z) -> Blender (x, -z, y)).
fn expected_head(animation: &Animation, frame: usize, name: &str) -> Vec3 {
    let skeleton = animation.skeleton();
    let fk = forward_kinematics(skeleton, &animation.pose(frame).expect("frame exists"));
    let p = fk[skeleton.index_of(name).expect("checked bones are character joints")].pos_world;
    Vec3::new(p.x, -p.z, p.y)
}

/// Problems with the skeleton and bone heads of a report.
fn check_motion(animation: &Animation, report: &Report, frames: &[usize], label: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let joints = animation.skeleton().len();
    if report.armatures != Some(1) {
        problems.push(format!("expected one armature, Blender has {:?}", report.armatures));
    }
    if report.bones != Some(joints) {
        problems.push(format!("expected {joints} bones, Blender has {:?}", report.bones));
    }
    if !report.missing.is_empty() {
        problems.push(format!("bones missing in Blender: {:?}", report.missing));
    }
    if report.heads.len() != frames.len() * CHECKED_BONES.len() {
        problems.push(format!("expected {} head positions, got {}", frames.len() * CHECKED_BONES.len(), report.heads.len()));
    }
    let mut worst = 0.0f32;
    for (frame, name, blender_pos) in &report.heads {
        let expected = expected_head(animation, *frame, name);
        let error = (*blender_pos - expected).length();
        worst = worst.max(error);
        if error > TOLERANCE_M {
            problems.push(format!("frame {frame} {name}: Blender {blender_pos:?}, FK {expected:?} ({:.1} mm)", error * 1e3));
        }
    }
    eprintln!("{label}: worst bone head error {:.3} mm over {} positions", worst * 1e3, report.heads.len());
    problems
}

fn check_glb(blender: &Path, animation: &Animation, work: &Path) -> Result<(), String> {
    let path = work.join("synthetic.glb");
    write_animation(&path, animation, OutputFormat::Glb).map_err(|e| e.to_string())?;
    let frames = checked_frames(animation);
    let frames_arg = frames.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(",");
    let args = [path.display().to_string(), animation.fps().to_string(), frames_arg, CHECKED_BONES.join(",")];
    let stdout = run_blender(blender, "check_gltf_import.py", &args, work, "glb")?;
    let report = parse_report(&stdout).map_err(|e| format!("glb: {e}\n{}", common::tail(&stdout, 40)))?;
    let mut problems = check_motion(animation, &report, &frames, "glb");
    let mut names = report.bone_names.clone();
    let mut expected: Vec<String> = animation.skeleton().names().to_vec();
    names.sort();
    expected.sort();
    if names != expected {
        problems.push(format!("bone names differ from the skeleton's: {names:?}"));
    }
    let n = animation.len() as f32;
    match report.frame_range {
        Some((start, end)) if (end - start - (n - 1.0)).abs() < 1e-3 => {}
        range => problems.push(format!("expected an action {} frames long, Blender has {range:?}", n - 1.0)),
    }
    let vertices = mannequin(animation.skeleton()).vertex_count();
    if report.meshes != Some(1) || report.skinned_vertices != Some(vertices) {
        problems.push(format!("expected one mesh of {vertices} skinned vertices, Blender has {:?} / {:?}", report.meshes, report.skinned_vertices));
    }
    problems.extend(check_mesh_follows(animation, &report));
    if problems.is_empty() { Ok(()) } else { Err(format!("glb ({}):\n  {}", path.display(), problems.join("\n  "))) }
}

/// The deformed mesh moves with the character: its bounds hold the checked joints (within
/// 3 cm: the toe tip joint sits at the front of the sole, the mesh's toe ends rounded).
fn check_mesh_follows(animation: &Animation, report: &Report) -> Vec<String> {
    let mut problems = Vec::new();
    for (frame, lo, hi) in &report.mesh_bounds {
        for name in CHECKED_BONES {
            let p = expected_head(animation, *frame, name);
            if p.cmplt(*lo - 0.03).any() || p.cmpgt(*hi + 0.03).any() {
                problems.push(format!("frame {frame}: {name} at {p:?} is outside the deformed mesh {lo:?}..{hi:?}"));
            }
        }
    }
    if report.mesh_bounds.is_empty() {
        problems.push("no deformed mesh bounds reported".into());
    }
    problems
}

fn check_bvh(blender: &Path, animation: &Animation, work: &Path) -> Result<(), String> {
    let path = work.join("synthetic.bvh");
    write_animation(&path, animation, OutputFormat::Bvh).map_err(|e| e.to_string())?;
    let frames = checked_frames(animation);
    let frames_arg = frames.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(",");
    let args = [path.display().to_string(), frames_arg, CHECKED_BONES.join(",")];
    let stdout = run_blender(blender, "check_bvh_import.py", &args, work, "bvh")?;
    let report = parse_report(&stdout).map_err(|e| format!("bvh: {e}\n{}", common::tail(&stdout, 40)))?;
    let mut problems = check_motion(animation, &report, &frames, "bvh");
    let n = animation.len() as f32;
    if report.frame_range != Some((1.0, n)) {
        problems.push(format!("expected action frame range (1, {n}), Blender has {:?}", report.frame_range));
    }
    if problems.is_empty() { Ok(()) } else { Err(format!("bvh ({}):\n  {}", path.display(), problems.join("\n  "))) }
}

#[test]
fn blender_imports_written_glb_and_bvh() {
    let Some(blender) = find_blender() else {
        eprintln!("skipping: blender not found (apt-get install blender python3-numpy)");
        return;
    };
    let work = tempfile::tempdir().expect("temp dir");
    let animation = common::synthetic_animation();
    let failures: Vec<String> = [check_glb(&blender, &animation, work.path()), check_bvh(&blender, &animation, work.path())]
        .into_iter()
        .filter_map(Result::err)
        .collect();
    assert!(failures.is_empty(), "Blender import checks failed:\n{}", failures.join("\n\n"));
}
