//! A synthetic animation of the character for export and import tests.

use glam::{EulerRot, Quat, Vec3};
use tracksuit_math::{Pose, Skeleton, character};

/// Frames of [`walking_poses`] (1.6 s).
pub const FRAMES: usize = 48;

/// Rate of [`walking_poses`], frames per second.
pub const FPS: f32 = 30.0;

/// The character skeleton and 1.6 s of it at [`FPS`]: walking forward while turning, with the
/// spine, head, arms, legs and every finger of both hands bending, angles large enough to
/// exercise Euler orders (the neck passes 90 degrees about X).
pub fn walking_poses() -> (Skeleton, Vec<Pose>) {
    let skeleton = character::skeleton();
    let poses = (0..FRAMES)
        .map(|k| walking_pose(&skeleton, k as f32 / FPS))
        .collect();
    (skeleton, poses)
}

fn walking_pose(skeleton: &Skeleton, t: f32) -> Pose {
    let j = |name: &str| {
        skeleton
            .index_of(name)
            .unwrap_or_else(|| panic!("character has {name}"))
    };
    let phase = t * std::f32::consts::TAU;
    let mut pose = Pose::rest(
        skeleton.len(),
        Vec3::new(0.3 * t.sin(), 0.93 + 0.02 * phase.sin(), 0.8 * t),
    );
    let r = &mut pose.rot_local;
    r[j("pelvis")] = Quat::from_rotation_y(0.9 * t) * Quat::from_rotation_x(0.1 * phase.sin());
    r[j("spine")] = Quat::from_euler(EulerRot::YXZ, 0.3 * phase.cos(), 0.25, 0.1 * phase.sin());
    r[j("chest")] = Quat::from_rotation_z(0.2 * phase.sin());
    r[j("head")] = Quat::from_euler(EulerRot::XYZ, 0.4 * phase.sin(), 0.7, -0.2);
    r[j("left_upper_arm")] = Quat::from_euler(EulerRot::ZYX, -1.1, 0.5 * phase.sin(), 0.3);
    r[j("left_lower_arm")] = Quat::from_rotation_y(1.2 + 0.8 * phase.sin());
    r[j("left_hand")] = Quat::from_euler(EulerRot::XZY, 0.6, 0.3, -0.4);
    r[j("right_upper_arm")] = Quat::from_euler(EulerRot::ZYX, 1.0, -0.4, 0.2 * phase.cos());
    r[j("right_lower_arm")] = Quat::from_rotation_y(-1.8 * (0.5 + 0.5 * phase.cos()));
    r[j("left_upper_leg")] = Quat::from_rotation_x(-0.6 * phase.sin());
    r[j("left_lower_leg")] = Quat::from_rotation_x(1.3 * (0.5 + 0.5 * phase.sin()));
    r[j("left_foot")] = Quat::from_rotation_x(-0.3);
    r[j("right_upper_leg")] =
        Quat::from_rotation_x(0.6 * phase.sin()) * Quat::from_rotation_z(0.15);
    r[j("right_lower_leg")] = Quat::from_rotation_x(1.3 * (0.5 - 0.5 * phase.sin()));
    r[j("right_toes")] = Quat::from_rotation_x(0.4);
    for finger in character::FINGERS {
        for s in 1..=3 {
            let curl = 0.5 * (0.5 + 0.5 * phase.sin()) * s as f32 / 2.0;
            r[j(&format!("left_{finger}_{s}"))] = Quat::from_rotation_z(-curl);
            r[j(&format!("right_{finger}_{s}"))] = Quat::from_rotation_z(curl * 0.5);
        }
    }
    // Past 90 degrees on the middle axis of the Z-X-Y channel order.
    r[j("neck")] = Quat::from_rotation_x(1.7 * (t / 1.6));
    pose
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_forward_and_bends_the_neck_past_ninety_degrees() {
        let (skeleton, poses) = walking_poses();
        assert_eq!(poses.len(), FRAMES);
        assert!(poses.iter().all(|p| p.rot_local.len() == skeleton.len()));
        assert!(poses[FRAMES - 1].root_pos_world.z > poses[0].root_pos_world.z + 1.0);
        let neck = skeleton.index_of("neck").unwrap();
        assert!(poses[FRAMES - 1].rot_local[neck].to_axis_angle().1 > std::f32::consts::FRAC_PI_2);
    }
}
