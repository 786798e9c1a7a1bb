//! Unity's coordinates (VMC's) to ours and back.
//!
//! Unity: left-handed, +Y up, +Z forward, +X to the right of an avatar facing +Z. Ours
//! (docs/skeleton.md): right-handed, +Y up, the character faces +Z with its **left** toward +X.
//! So a Unity avatar facing +Z and ours facing +Z differ only in the sign of X: the conversion
//! is the mirror x -> -x, its own inverse. A rotation mirrored through the YZ plane keeps its
//! angle and its axis becomes (ax, -ay, -az) (an axis is a pseudovector), so a quaternion
//! (x, y, z, w) becomes (x, -y, -z, w).

use glam::{Quat, Vec3};
use tracksuit_trackers::TrackerPose;

/// A Unity position (metres) in our world.
pub fn pos_from_unity(pos_unity: Vec3) -> Vec3 {
    Vec3::new(-pos_unity.x, pos_unity.y, pos_unity.z)
}

/// Our position in Unity's world.
pub fn pos_to_unity(pos: Vec3) -> Vec3 {
    pos_from_unity(pos)
}

/// A Unity rotation in our world (the same turn seen in the mirror).
pub fn rot_from_unity(rot_unity: Quat) -> Quat {
    Quat::from_xyzw(rot_unity.x, -rot_unity.y, -rot_unity.z, rot_unity.w)
}

/// Our rotation in Unity's world.
pub fn rot_to_unity(rot: Quat) -> Quat {
    rot_from_unity(rot)
}

/// A Unity pose in our world.
pub fn pose_from_unity(pos_unity: Vec3, rot_unity: Quat) -> TrackerPose {
    TrackerPose::new(pos_from_unity(pos_unity), rot_from_unity(rot_unity))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unity's `Quaternion.Euler`-free check: a rotation's effect on a vector, in Unity's
    /// left-handed world, mirrored, equals the mirrored rotation's effect on the mirrored vector.
    #[test]
    fn a_mirrored_rotation_turns_mirrored_vectors_the_same_way() {
        let mirror = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
        let rot_unity = Quat::from_xyzw(0.3, -0.5, 0.2, 0.78).normalize();
        for v in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.3, -1.2, 2.0)] {
            let turned_then_mirrored = mirror(rot_unity * v);
            let mirrored_then_turned = rot_from_unity(rot_unity) * mirror(v);
            assert!(
                turned_then_mirrored.abs_diff_eq(mirrored_then_turned, 1e-5),
                "{v}"
            );
        }
    }

    #[test]
    fn the_conversion_is_its_own_inverse_both_ways() {
        let pos = Vec3::new(0.2, 1.6, -0.4);
        let rot = Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 0.2);
        assert_eq!(pos_from_unity(pos_to_unity(pos)), pos);
        assert_eq!(pos_to_unity(pos_from_unity(pos)), pos);
        assert!(rot_from_unity(rot_to_unity(rot)).abs_diff_eq(rot, 1e-7));
        assert!(rot_to_unity(rot_from_unity(rot)).abs_diff_eq(rot, 1e-7));
    }

    /// Unity's right (+X) is our character's right, i.e. our -X; up and forward agree; and
    /// `Quaternion.Euler(0, 90, 0)`, a turn to the right in Unity (its component formula is
    /// glam's), turns our character's forward to its right too.
    #[test]
    fn a_turn_to_the_right_in_unity_is_a_turn_to_the_right_in_ours() {
        assert_eq!(pos_from_unity(Vec3::X), Vec3::NEG_X);
        assert_eq!(pos_from_unity(Vec3::Y), Vec3::Y);
        assert_eq!(pos_from_unity(Vec3::Z), Vec3::Z);
        let right_turn_unity = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        assert!((right_turn_unity * Vec3::Z).abs_diff_eq(Vec3::X, 1e-6));
        assert!((rot_from_unity(right_turn_unity) * Vec3::Z).abs_diff_eq(Vec3::NEG_X, 1e-6));
    }
}
