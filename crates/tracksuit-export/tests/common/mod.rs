//! Shared by the integration tests: a synthetic animation and finding outside tools.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};
use tracksuit_export::Animation;
use tracksuit_math::{character, Pose};

/// The workspace root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A 1.6 s animation of the character at 30 fps: walking forward while turning, with the
/// spine, head, arms, legs and every finger of both hands bending, angles large enough to
/// exercise Euler orders (the neck passes 90 degrees about X).
pub fn synthetic_animation() -> Animation {
    let skeleton = character::skeleton();
    let fps = 30.0;
    let n = skeleton.len();
    let j = |name: &str| skeleton.index_of(name).unwrap_or_else(|| panic!("character has {name}"));
    let poses: Vec<Pose> = (0..48)
        .map(|k| {
            let t = k as f32 / fps;
            let phase = t * std::f32::consts::TAU;
            let mut pose = Pose::rest(n, Vec3::new(0.3 * t.sin(), 0.93 + 0.02 * phase.sin(), 0.8 * t));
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
                    let curl = 0.5 * (0.5 + 0.5 * phase.sin()) * s as f32 / 2.0;
                    r[j(&format!("left_{finger}_{s}"))] = Quat::from_rotation_z(-curl);
                    r[j(&format!("right_{finger}_{s}"))] = Quat::from_rotation_z(curl * 0.5);
                }
            }
            r[j("neck")] = Quat::from_rotation_x(1.7 * (t / 1.6));
            pose
        })
        .collect();
    Animation::from_poses(skeleton, fps, &poses).expect("synthetic poses are valid")
}

/// An executable called `name` on `PATH`.
pub fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|dir| dir.join(name)).find(|p| p.is_file())
}

/// The last `n` lines of `text`.
pub fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}
