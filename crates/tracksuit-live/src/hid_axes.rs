//! [`Axes`]: a HID device's coordinate convention, as a signed permutation of its axes, and the
//! conversion of its positions and rotations into ours (right-handed, +Y up, the character
//! facing +Z with its left toward +X, metres).
//!
//! Each of our axes x, y, z is one of the device's axes, maybe negated: `["-x", "y", "z"]`
//! says our x is the device's -x and our y and z are its y and z (Unity's convention). A
//! position converts axis by axis. A rotation R converts as M R Mᵀ (M the signed permutation),
//! which for a quaternion keeps w and turns the vector part (x, y, z) like a pseudovector:
//! `det(M) * M * (x, y, z)`, so a mirror (det -1, a change of handedness) flips it once more.
//! For Unity that gives (x, -y, -z, w), as [`crate::unity`] does.

use glam::{Quat, Vec3};

/// How a device's coordinates map to ours: for each of our axes (x, y, z) the device axis it
/// is (0 = x, 1 = y, 2 = z) and whether it is negated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axes {
    ours_from_device: [(usize, bool); 3],
}

impl Axes {
    /// Our own convention: right-handed, +Y up, the character facing +Z, its left toward +X.
    pub const OURS: Axes = Axes {
        ours_from_device: [(0, false), (1, false), (2, false)],
    };
    /// Unity's (and VMC's): left-handed, +Y up, facing +Z with the right toward +X, so our x
    /// is its -x: `["-x", "y", "z"]`.
    pub const UNITY: Axes = Axes {
        ours_from_device: [(0, true), (1, false), (2, false)],
    };
    /// Right-handed, +Z up, the character facing -Y with its left toward +X (Blender's
    /// convention): `["x", "z", "-y"]`.
    pub const Z_UP_RIGHT_HANDED: Axes = Axes {
        ours_from_device: [(0, false), (2, false), (1, true)],
    };
    /// OpenVR's and OpenXR's: right-handed, +Y up, the user facing -Z with the right toward
    /// +X: `["-x", "y", "-z"]`.
    pub const OPENVR: Axes = Axes {
        ours_from_device: [(0, true), (1, false), (2, true)],
    };

    /// The names a profile's `axes` may give, and the conventions they stand for.
    pub const NAMED: [(&'static str, Axes); 4] = [
        ("ours", Axes::OURS),
        ("unity", Axes::UNITY),
        ("z_up_right_handed", Axes::Z_UP_RIGHT_HANDED),
        ("openvr", Axes::OPENVR),
    ];

    /// The convention called `name` (one of [`Axes::NAMED`]).
    pub fn from_name(name: &str) -> Option<Axes> {
        Axes::NAMED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, axes)| *axes)
    }

    /// The general form: our x, y and z as signed device axes (`"x"`, `"-y"`, `"+z"`, ...),
    /// each device axis used once. The error says what is wrong.
    pub fn from_signed(names: &[&str]) -> Result<Axes, String> {
        let [x, y, z] = names else {
            return Err(format!(
                "{} axes given: three expected (our x, y, z)",
                names.len()
            ));
        };
        let ours_from_device = [signed_axis(x)?, signed_axis(y)?, signed_axis(z)?];
        let mut used = [false; 3];
        for (axis, _) in ours_from_device {
            if std::mem::replace(&mut used[axis], true) {
                return Err("a device axis is used twice: each of x, y, z must appear once".into());
            }
        }
        Ok(Axes { ours_from_device })
    }

    /// Whether the device's handedness differs from ours (the permutation is a mirror).
    pub fn is_mirror(&self) -> bool {
        self.determinant() < 0.0
    }

    /// A device position (already in metres) in our world.
    pub fn pos_to_ours(&self, pos_device: Vec3) -> Vec3 {
        let device = pos_device.to_array();
        let pick = |(axis, negate): (usize, bool)| {
            let v = device.get(axis).copied().unwrap_or(0.0);
            if negate { -v } else { v }
        };
        let [x, y, z] = self.ours_from_device;
        Vec3::new(pick(x), pick(y), pick(z))
    }

    /// A device rotation in our world (the same turn, seen in our axes).
    pub fn rot_to_ours(&self, rot_device: Quat) -> Quat {
        let vector = self.pos_to_ours(Vec3::new(rot_device.x, rot_device.y, rot_device.z))
            * self.determinant();
        Quat::from_xyzw(vector.x, vector.y, vector.z, rot_device.w)
    }

    /// The determinant of the signed permutation: 1 for a rotation, -1 for a mirror.
    fn determinant(&self) -> f32 {
        let columns = [Vec3::X, Vec3::Y, Vec3::Z].map(|v| self.pos_to_ours(v));
        let [a, b, c] = columns;
        a.dot(b.cross(c))
    }
}

impl Default for Axes {
    fn default() -> Self {
        Axes::OURS
    }
}

/// `"x"`, `"+y"`, `"-z"`, ... as (axis index, negated).
fn signed_axis(name: &str) -> Result<(usize, bool), String> {
    let (negate, axis) = match name.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, name.strip_prefix('+').unwrap_or(name)),
    };
    let index = match axis {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => {
            return Err(format!(
                "\"{}\" is not an axis (one of x, y, z, -x, -y, -z)",
                tracksuit_fs::escape::escaped(name)
            ));
        }
    };
    Ok((index, negate))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unity;

    fn some_rotations() -> [Quat; 4] {
        [
            Quat::IDENTITY,
            Quat::from_rotation_y(1.2),
            Quat::from_xyzw(0.3, -0.5, 0.2, 0.78).normalize(),
            Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 0.2),
        ]
    }

    #[test]
    fn unity_axes_agree_with_the_unity_module() {
        assert!(Axes::UNITY.is_mirror());
        let pos = Vec3::new(0.2, 1.6, -0.4);
        assert_eq!(Axes::UNITY.pos_to_ours(pos), unity::pos_from_unity(pos));
        for rot in some_rotations() {
            let ours = Axes::UNITY.rot_to_ours(rot);
            assert!(ours.abs_diff_eq(unity::rot_from_unity(rot), 1e-7), "{rot}");
        }
    }

    /// For every convention, turning a device vector with the device rotation and converting
    /// equals converting both and turning in our world: the rotation is the same turn.
    #[test]
    fn converted_rotations_turn_converted_vectors_the_same_way() {
        let custom = Axes::from_signed(&["z", "-x", "y"]).unwrap();
        let all = Axes::NAMED.map(|(_, a)| a);
        for axes in all.iter().chain([&custom]) {
            for rot in some_rotations() {
                for v in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(0.3, -1.2, 2.0)] {
                    let turned_then_converted = axes.pos_to_ours(rot * v);
                    let converted_then_turned = axes.rot_to_ours(rot) * axes.pos_to_ours(v);
                    assert!(
                        turned_then_converted.abs_diff_eq(converted_then_turned, 1e-5),
                        "{axes:?} {rot} {v}"
                    );
                }
            }
        }
    }

    /// Z-up right-handed (Blender): up is +Z, the character faces -Y, its left is +X.
    #[test]
    fn z_up_right_handed_puts_up_forward_and_left_where_documented() {
        let axes = Axes::Z_UP_RIGHT_HANDED;
        assert!(!axes.is_mirror());
        assert_eq!(axes.pos_to_ours(Vec3::Z), Vec3::Y);
        assert_eq!(axes.pos_to_ours(Vec3::NEG_Y), Vec3::Z);
        assert_eq!(axes.pos_to_ours(Vec3::X), Vec3::X);
        let openvr = Axes::OPENVR;
        assert_eq!(openvr.pos_to_ours(Vec3::NEG_Z), Vec3::Z);
        assert_eq!(openvr.pos_to_ours(Vec3::X), Vec3::NEG_X);
    }

    #[test]
    fn names_and_signed_forms_agree_and_bad_forms_are_refused() {
        assert_eq!(Axes::from_name("unity"), Some(Axes::UNITY));
        assert_eq!(Axes::from_name("Unity"), None);
        assert_eq!(Axes::from_signed(&["-x", "+y", "z"]), Ok(Axes::UNITY));
        assert_eq!(
            Axes::from_signed(&["x", "z", "-y"]),
            Ok(Axes::Z_UP_RIGHT_HANDED)
        );
        assert!(
            Axes::from_signed(&["x", "x", "z"])
                .unwrap_err()
                .contains("twice")
        );
        assert!(
            Axes::from_signed(&["x", "y"])
                .unwrap_err()
                .contains("three")
        );
        let err = Axes::from_signed(&["x", "y", "w\u{1b}"]).unwrap_err();
        assert!(err.contains("w\\x1b") || err.contains("\\u{1b}"), "{err}");
        assert!(!err.contains('\u{1b}'));
    }
}
