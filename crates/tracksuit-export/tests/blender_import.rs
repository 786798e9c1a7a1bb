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

use std::path::Path;

use glam::Vec3;
use tracksuit_export::{Animation, OutputFormat, mannequin, write_animation};
use tracksuit_math::forward_kinematics;
use tracksuit_testkit::blender::{Report, csv_arg, find_blender, run_script};
use tracksuit_testkit::tail;

/// Bones whose world-space heads are compared (the root, extremities, fingertips).
const CHECKED_BONES: [&str; 10] = [
    "pelvis",
    "head",
    "head_end",
    "left_hand",
    "right_hand",
    "left_foot",
    "right_toes_end",
    "left_index_tip",
    "right_thumb_tip",
    "left_pinky_3",
];

/// Largest accepted head position difference (metres).
const TOLERANCE_M: f32 = 1e-3;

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
    let p = fk[skeleton
        .index_of(name)
        .expect("checked bones are character joints")]
    .pos_world;
    Vec3::new(p.x, -p.z, p.y)
}

/// Problems with the skeleton and bone heads of a report.
fn check_motion(
    animation: &Animation,
    report: &Report,
    frames: &[usize],
    label: &str,
) -> Vec<String> {
    let mut problems = Vec::new();
    let joints = animation.skeleton().len();
    if report.armatures != Some(1) {
        problems.push(format!(
            "expected one armature, Blender has {:?}",
            report.armatures
        ));
    }
    if report.bones != Some(joints) {
        problems.push(format!(
            "expected {joints} bones, Blender has {:?}",
            report.bones
        ));
    }
    if !report.missing.is_empty() {
        problems.push(format!("bones missing in Blender: {:?}", report.missing));
    }
    if report.heads.len() != frames.len() * CHECKED_BONES.len() {
        problems.push(format!(
            "expected {} head positions, got {}",
            frames.len() * CHECKED_BONES.len(),
            report.heads.len()
        ));
    }
    let mut worst = 0.0f32;
    for (frame, name, blender_pos) in &report.heads {
        let expected = expected_head(animation, *frame, name);
        let error = (*blender_pos - expected).length();
        worst = worst.max(error);
        if error > TOLERANCE_M {
            problems.push(format!(
                "frame {frame} {name}: Blender {blender_pos:?}, FK {expected:?} ({:.1} mm)",
                error * 1e3
            ));
        }
    }
    eprintln!(
        "{label}: worst bone head error {:.3} mm over {} positions",
        worst * 1e3,
        report.heads.len()
    );
    problems
}

fn check_glb(blender: &Path, animation: &Animation, work: &Path) -> Result<(), String> {
    let path = work.join("synthetic.glb");
    write_animation(&path, animation, OutputFormat::Glb).map_err(|e| e.to_string())?;
    let frames = checked_frames(animation);
    let args = [
        path.display().to_string(),
        animation.fps().to_string(),
        csv_arg(&frames),
        csv_arg(&CHECKED_BONES),
    ];
    let stdout = run_script(blender, "check_gltf_import.py", &args, work, "glb")?;
    let report = Report::parse(&stdout).map_err(|e| format!("glb: {e}\n{}", tail(&stdout, 40)))?;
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
        range => problems.push(format!(
            "expected an action {} frames long, Blender has {range:?}",
            n - 1.0
        )),
    }
    let vertices = mannequin(animation.skeleton()).vertex_count();
    if report.meshes != Some(1) || report.skinned_vertices != Some(vertices) {
        problems.push(format!(
            "expected one mesh of {vertices} skinned vertices, Blender has {:?} / {:?}",
            report.meshes, report.skinned_vertices
        ));
    }
    problems.extend(check_mesh_follows(animation, &report));
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "glb ({}):\n  {}",
            path.display(),
            problems.join("\n  ")
        ))
    }
}

/// The deformed mesh moves with the character: its bounds hold the checked joints (within
/// 3 cm: the toe tip joint sits at the front of the sole, the mesh's toe ends rounded).
fn check_mesh_follows(animation: &Animation, report: &Report) -> Vec<String> {
    let mut problems = Vec::new();
    for (frame, lo, hi) in &report.mesh_bounds {
        for name in CHECKED_BONES {
            let p = expected_head(animation, *frame, name);
            if p.cmplt(*lo - 0.03).any() || p.cmpgt(*hi + 0.03).any() {
                problems.push(format!(
                    "frame {frame}: {name} at {p:?} is outside the deformed mesh {lo:?}..{hi:?}"
                ));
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
    let args = [
        path.display().to_string(),
        csv_arg(&frames),
        csv_arg(&CHECKED_BONES),
    ];
    let stdout = run_script(blender, "check_bvh_import.py", &args, work, "bvh")?;
    let report = Report::parse(&stdout).map_err(|e| format!("bvh: {e}\n{}", tail(&stdout, 40)))?;
    let mut problems = check_motion(animation, &report, &frames, "bvh");
    let n = animation.len() as f32;
    if report.frame_range != Some((1.0, n)) {
        problems.push(format!(
            "expected action frame range (1, {n}), Blender has {:?}",
            report.frame_range
        ));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "bvh ({}):\n  {}",
            path.display(),
            problems.join("\n  ")
        ))
    }
}

#[test]
fn blender_imports_written_glb_and_bvh() {
    let Some(blender) = find_blender() else {
        tracksuit_testkit::skip("blender not found (apt-get install blender python3-numpy)");
        return;
    };
    let work = tempfile::tempdir().expect("temp dir");
    let animation = common::synthetic_animation();
    let failures: Vec<String> = [
        check_glb(&blender, &animation, work.path()),
        check_bvh(&blender, &animation, work.path()),
    ]
    .into_iter()
    .filter_map(Result::err)
    .collect();
    assert!(
        failures.is_empty(),
        "Blender import checks failed:\n{}",
        failures.join("\n\n")
    );
}
