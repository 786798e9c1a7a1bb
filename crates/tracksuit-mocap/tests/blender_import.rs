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

use std::path::Path;

use glam::Vec3;
use tracksuit_math::forward_kinematics;
use tracksuit_mocap::{Clip, bvh_files, load_clip, save_clip, shared_data_dir};
use tracksuit_testkit::blender::{Report, csv_arg, find_blender, run_script};
use tracksuit_testkit::{synthetic, tail};

/// Bones whose world-space heads are compared (extremities and the root).
const CHECKED_BONES: [&str; 9] = [
    "pelvis",
    "head",
    "head_end",
    "left_hand",
    "right_hand",
    "left_foot",
    "right_foot",
    "left_index_tip",
    "right_toes_end",
];

/// Largest accepted head position difference (metres).
const TOLERANCE_M: f32 = 1e-3;

/// [`synthetic::walking_poses`] as a clip.
fn synthetic_clip() -> Clip {
    let (skeleton, poses) = synthetic::walking_poses();
    Clip {
        skeleton,
        fps: synthetic::FPS,
        poses,
    }
}

/// Writes `clip`, imports it into Blender and checks the armature and motion against it.
fn check_clip_in_blender(
    blender: &Path,
    clip: &Clip,
    label: &str,
    work: &Path,
) -> Result<(), String> {
    let path = work.join(format!("{label}.bvh"));
    save_clip(clip, &path).map_err(|e| format!("{label}: save_clip failed: {e}"))?;
    let n = clip.len();
    let mut frames = vec![0, n / 3, n / 2, n - 1];
    frames.dedup();
    let args = [
        path.display().to_string(),
        csv_arg(&frames),
        csv_arg(&CHECKED_BONES),
    ];
    let stdout = run_script(blender, "check_bvh_import.py", &args, work, label)?;
    let report =
        Report::parse(&stdout).map_err(|e| format!("{label}: {e}\n{}", tail(&stdout, 40)))?;
    eprintln!("{label}: {n} frames");

    let mut problems = Vec::new();
    if report.armatures != Some(1) {
        problems.push(format!(
            "expected exactly one armature, Blender has {:?}",
            report.armatures
        ));
    }
    // One bone per ROOT/JOINT; Blender makes no bone for an `End Site`.
    if report.bones != Some(clip.skeleton.len()) {
        problems.push(format!(
            "expected {} bones, Blender has {:?}",
            clip.skeleton.len(),
            report.bones
        ));
    }
    if report.frame_range != Some((1.0, n as f32)) {
        problems.push(format!(
            "expected action frame range (1, {n}), Blender has {:?}",
            report.frame_range
        ));
    }
    match report.fps {
        Some(fps) if (fps - clip.fps).abs() < 1e-3 => {}
        fps => problems.push(format!(
            "expected scene fps {}, Blender has {fps:?}",
            clip.fps
        )),
    }
    if !report.missing.is_empty() {
        problems.push(format!("bones missing in Blender: {:?}", report.missing));
    }
    if report.heads.len() + report.missing.len() != frames.len() * CHECKED_BONES.len() {
        problems.push(format!(
            "expected {} head positions, got {}",
            frames.len() * CHECKED_BONES.len(),
            report.heads.len()
        ));
    }
    let mut worst = 0.0f32;
    for (frame, name, blender_pos) in &report.heads {
        let fk = forward_kinematics(&clip.skeleton, &clip.poses[*frame]);
        let p = fk[clip
            .skeleton
            .index_of(name)
            .expect("checked bones are character joints")]
        .pos_world;
        // BVH (x, y, z) (+Y up, facing +Z) -> Blender (x, -z, y) (+Z up, facing -Y).
        let expected = Vec3::new(p.x, -p.z, p.y);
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
        "{label}: worst head error {:.3} mm over {} positions",
        worst * 1e3,
        report.heads.len()
    );
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{label} ({}):\n  {}\n{}",
            path.display(),
            problems.join("\n  "),
            tail(&stdout, 20)
        ))
    }
}

#[test]
fn blender_imports_written_bvh() {
    let Some(blender) = find_blender() else {
        tracksuit_testkit::skip("blender not found (apt-get install blender)");
        return;
    };
    let work = tempfile::tempdir().expect("temp dir");
    let mut failures = Vec::new();

    let clip = synthetic_clip();
    if let Err(e) = check_clip_in_blender(&blender, &clip, "synthetic", work.path()) {
        failures.push(e);
    }

    match shared_data_dir() {
        None => eprintln!(
            "skipping the real clip: TRACKSUIT_DATA (or ~/.cache/tracksuit-data) not found"
        ),
        Some(dir) => {
            let test_dir = dir.join("mixamo").join("test");
            match bvh_files(&test_dir).first() {
                None => eprintln!(
                    "skipping the real clip: no .bvh files in {}",
                    test_dir.display()
                ),
                Some(path) => {
                    let clip = load_clip(path)
                        .unwrap_or_else(|e| panic!("load_clip({}): {e}", path.display()));
                    assert!(!clip.is_empty(), "{} has frames", path.display());
                    let label = format!("mixamo_{}", path.file_stem().unwrap().to_string_lossy());
                    if let Err(e) = check_clip_in_blender(&blender, &clip, &label, work.path()) {
                        failures.push(e);
                    }
                }
            }
        }
    }

    assert!(
        failures.is_empty(),
        "Blender import checks failed:\n{}",
        failures.join("\n\n")
    );
}
