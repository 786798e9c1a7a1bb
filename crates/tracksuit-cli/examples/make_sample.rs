//! Makes the embedded sample motion `assets/samples/procedural_walk.bvh`: the tracksuit
//! character walking a circle, arms swinging, fingers curling. Entirely procedural, so the
//! project can ship it (the shared mocap data must never be committed).
//!
//! `cargo run --release -p tracksuit-cli --example make_sample -- assets/samples/procedural_walk.bvh`

use std::f32::consts::TAU;
use std::path::PathBuf;

use glam::{Quat, Vec3};

use tracksuit_math::{Pose, Skeleton, character};
use tracksuit_mocap::{Clip, save_clip};

const FPS: f32 = 30.0;
const SECONDS: f32 = 8.0;
const RADIUS_M: f32 = 1.5;
const SPEED_M_PER_S: f32 = 1.1;
const STEP_HZ: f32 = 0.9;

fn set(pose: &mut Pose, skeleton: &Skeleton, name: &str, rot: Quat) {
    if let Some(j) = skeleton.index_of(name) {
        pose.rot_local[j] = rot;
    }
}

fn legs(pose: &mut Pose, s: &Skeleton, phase: f32) {
    for (side, shift) in [("left", 0.0), ("right", 0.5 * TAU)] {
        let p = phase + shift;
        let hip = 0.45 * p.sin();
        let knee = 0.1 + 0.55 * (0.5 - 0.5 * (p + 0.9).cos()).powi(2);
        let ankle = 0.2 * (p - 0.6).sin();
        set(
            pose,
            s,
            &format!("{side}_upper_leg"),
            Quat::from_rotation_x(-hip),
        );
        set(
            pose,
            s,
            &format!("{side}_lower_leg"),
            Quat::from_rotation_x(knee),
        );
        set(
            pose,
            s,
            &format!("{side}_foot"),
            Quat::from_rotation_x(ankle - 0.1),
        );
    }
}

fn arms(pose: &mut Pose, s: &Skeleton, phase: f32, t: f32) {
    for (side, sign, shift) in [("left", 1.0f32, 0.5 * TAU), ("right", -1.0, 0.0)] {
        let swing = 0.35 * (phase + shift).sin();
        let lower = Quat::from_rotation_z(-sign * 1.25);
        set(
            pose,
            s,
            &format!("{side}_upper_arm"),
            Quat::from_rotation_x(-swing) * lower,
        );
        let elbow = 0.35 + 0.2 * (phase + shift).sin().max(0.0);
        set(
            pose,
            s,
            &format!("{side}_lower_arm"),
            Quat::from_rotation_y(-sign * elbow),
        );
        set(
            pose,
            s,
            &format!("{side}_hand"),
            Quat::from_rotation_x(0.15 * (0.7 * TAU * t).sin()),
        );
        let curl = 0.35 + 0.35 * (0.4 * TAU * t + shift).sin();
        for finger in character::FINGERS {
            let amount = if finger == "thumb" { 0.3 * curl } else { curl };
            for k in 1..=3 {
                set(
                    pose,
                    s,
                    &format!("{side}_{finger}_{k}"),
                    Quat::from_rotation_z(-sign * amount),
                );
            }
        }
    }
}

fn frame(s: &Skeleton, t: f32) -> Pose {
    let angle = SPEED_M_PER_S / RADIUS_M * t;
    let phase = TAU * STEP_HZ * t;
    let pos = Vec3::new(
        RADIUS_M * angle.cos(),
        0.93 + 0.025 * (2.0 * phase).cos(),
        RADIUS_M * angle.sin(),
    );
    let mut pose = Pose::rest(s.len(), pos);
    // Walking counter-clockwise seen from above: facing the tangent (-sin, 0, cos).
    let heading = (-angle.sin()).atan2(angle.cos());
    pose.rot_local[0] = Quat::from_rotation_y(heading) * Quat::from_rotation_y(0.12 * phase.sin());
    set(
        &mut pose,
        s,
        "spine",
        Quat::from_rotation_y(-0.1 * phase.sin()) * Quat::from_rotation_x(0.04),
    );
    set(
        &mut pose,
        s,
        "chest",
        Quat::from_rotation_y(-0.08 * phase.sin()),
    );
    set(
        &mut pose,
        s,
        "head",
        Quat::from_rotation_x(0.08 * (0.3 * TAU * t).sin())
            * Quat::from_rotation_y(0.3 * (0.15 * TAU * t).sin()),
    );
    legs(&mut pose, s, phase);
    arms(&mut pose, s, phase, t);
    pose
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "assets/samples/procedural_walk.bvh".into()),
    );
    let skeleton = character::skeleton();
    let count = (SECONDS * FPS) as usize + 1;
    let poses = (0..count)
        .map(|k| frame(&skeleton, k as f32 / FPS))
        .collect();
    let clip = Clip {
        skeleton,
        fps: FPS,
        poses,
    };
    save_clip(&clip, &path)?;
    println!("wrote {} ({} frames at {FPS} fps)", path.display(), count);
    Ok(())
}
