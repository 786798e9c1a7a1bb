//! [`SourceRig`]: how a dataset's skeleton maps onto the character skeleton.
//!
//! A rig names, for each character joint, the source joint that drives it, and gives each
//! source joint's *T-pose frame*: the axis-aligned orientation of that joint's frame in the
//! world when the source character stands in the character's T-pose. Mixamo's zero pose is
//! that T-pose with world-aligned frames (identity everywhere). Bandai Namco's zero pose is
//! not a T-pose (every bone lies along its joint's local X axis, Maya-style): its T-pose
//! frames were derived from the data (see `docs/skeleton.md` and the `bandai_alignment`
//! test, which derives them again from the shared data and checks this table).

use glam::{Mat3, Quat, Vec3};

use tracksuit_bvh::Bvh;

/// The datasets whose skeletons tracksuit knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RigKind {
    /// Bandai Namco Research Motion Dataset 1 and 2 (22 joints, cm, 6 channels per joint).
    BandaiNamco,
    /// Mixamo (65-81 joints, cm, fingers).
    Mixamo,
    /// tracksuit's own character skeleton, as written by [`crate::save_clip`] (cm).
    Character,
}

/// A dataset skeleton's mapping onto the character.
#[derive(Debug, Clone)]
pub struct SourceRig {
    /// Which dataset.
    pub kind: RigKind,
    /// For each character joint, the source joint names that may drive it, first match wins.
    /// Character joints not listed (or with no match in a file) keep their rest rotation.
    pub joint_map: Vec<(String, Vec<String>)>,
    /// T-pose frame (`world_from_joint`, axis-aligned) of source joints; unlisted ones: identity.
    pub tpose_frames: Vec<(String, Quat)>,
    /// Metres per file unit.
    pub metres_per_unit: f32,
}

impl RigKind {
    /// A short name for messages.
    pub fn name(self) -> &'static str {
        match self {
            RigKind::BandaiNamco => "Bandai Namco",
            RigKind::Mixamo => "Mixamo",
            RigKind::Character => "tracksuit character",
        }
    }
}

/// Bandai Namco T-pose frames: where the joint's local +X, +Y, +Z point in the world.
const BANDAI_TPOSE_AXES: [(&str, [&str; 3]); 21] = [
    ("Hips", ["+Y", "-X", "+Z"]),
    ("Spine", ["+Y", "+Z", "+X"]),
    ("Chest", ["+Y", "+Z", "+X"]),
    ("Neck", ["+Y", "+Z", "+X"]),
    ("Head", ["+Y", "+Z", "+X"]),
    ("Shoulder_L", ["+X", "+Y", "+Z"]),
    ("UpperArm_L", ["+X", "+Y", "+Z"]),
    ("LowerArm_L", ["+X", "+Y", "+Z"]),
    ("Hand_L", ["+X", "+Y", "+Z"]),
    ("Shoulder_R", ["+X", "-Y", "-Z"]),
    ("UpperArm_R", ["+X", "-Y", "-Z"]),
    ("LowerArm_R", ["+X", "-Y", "-Z"]),
    ("Hand_R", ["+X", "-Y", "-Z"]),
    ("UpperLeg_L", ["-Y", "+X", "+Z"]),
    ("LowerLeg_L", ["-Y", "+X", "+Z"]),
    ("Foot_L", ["+Z", "+X", "+Y"]),
    ("Toes_L", ["+Z", "+X", "+Y"]),
    ("UpperLeg_R", ["+Y", "+X", "-Z"]),
    ("LowerLeg_R", ["+Y", "+X", "-Z"]),
    ("Foot_R", ["-Z", "+X", "-Y"]),
    ("Toes_R", ["-Z", "+X", "-Y"]),
];

/// Bandai Namco joint names for the character's body joints.
const BANDAI_MAP: [(&str, &str); 21] = [
    ("pelvis", "Hips"),
    ("spine", "Spine"),
    ("chest", "Chest"),
    ("neck", "Neck"),
    ("head", "Head"),
    ("left_shoulder", "Shoulder_L"),
    ("left_upper_arm", "UpperArm_L"),
    ("left_lower_arm", "LowerArm_L"),
    ("left_hand", "Hand_L"),
    ("right_shoulder", "Shoulder_R"),
    ("right_upper_arm", "UpperArm_R"),
    ("right_lower_arm", "LowerArm_R"),
    ("right_hand", "Hand_R"),
    ("left_upper_leg", "UpperLeg_L"),
    ("left_lower_leg", "LowerLeg_L"),
    ("left_foot", "Foot_L"),
    ("left_toes", "Toes_L"),
    ("right_upper_leg", "UpperLeg_R"),
    ("right_lower_leg", "LowerLeg_R"),
    ("right_foot", "Foot_R"),
    ("right_toes", "Toes_R"),
];

/// Mixamo trunk and head names (left/right limbs are generated).
const MIXAMO_TRUNK: [(&str, &[&str]); 6] = [
    ("pelvis", &["Hips"]),
    ("spine", &["Spine"]),
    ("chest", &["Spine2"]),
    ("neck", &["Neck"]),
    ("head", &["Head"]),
    ("head_end", &["HeadTop_End", "Head_end"]),
];

/// Mixamo limb names per side, `{S}` standing for `Left` or `Right`.
const MIXAMO_LIMBS: [(&str, &[&str]); 9] = [
    ("shoulder", &["{S}Shoulder"]),
    ("upper_arm", &["{S}Arm"]),
    ("lower_arm", &["{S}ForeArm"]),
    ("hand", &["{S}Hand"]),
    ("upper_leg", &["{S}UpLeg"]),
    ("lower_leg", &["{S}Leg"]),
    ("foot", &["{S}Foot"]),
    ("toes", &["{S}ToeBase"]),
    (
        "toes_end",
        &["{S}Toe_End", "{S}ToeBase_end", "{S}FootToeBase_End"],
    ),
];

fn axis_from_name(name: &str) -> Vec3 {
    let sign = if name.starts_with('-') { -1.0 } else { 1.0 };
    let axis = match name.trim_start_matches(['+', '-']) {
        "X" => Vec3::X,
        "Y" => Vec3::Y,
        _ => Vec3::Z,
    };
    axis * sign
}

/// The rotation whose columns (images of local X, Y, Z) are the named world axes.
pub(crate) fn quat_from_axis_names(axes: [&str; 3]) -> Quat {
    let m = Mat3::from_cols(
        axis_from_name(axes[0]),
        axis_from_name(axes[1]),
        axis_from_name(axes[2]),
    );
    Quat::from_mat3(&m).normalize()
}

fn owned_map(rows: impl IntoIterator<Item = (String, Vec<String>)>) -> Vec<(String, Vec<String>)> {
    rows.into_iter().collect()
}

impl SourceRig {
    /// The Bandai Namco rig.
    pub fn bandai_namco() -> Self {
        let joint_map = owned_map(
            BANDAI_MAP
                .iter()
                .map(|(c, s)| (c.to_string(), vec![s.to_string()])),
        );
        let tpose_frames = BANDAI_TPOSE_AXES
            .iter()
            .map(|(n, axes)| (n.to_string(), quat_from_axis_names(*axes)))
            .collect();
        Self {
            kind: RigKind::BandaiNamco,
            joint_map,
            tpose_frames,
            metres_per_unit: 0.01,
        }
    }

    /// The Mixamo rig (names without any `mixamorig:` prefix).
    pub fn mixamo() -> Self {
        let mut rows: Vec<(String, Vec<String>)> = MIXAMO_TRUNK
            .iter()
            .map(|(c, s)| (c.to_string(), s.iter().map(|n| n.to_string()).collect()))
            .collect();
        for (side, s) in [("left", "Left"), ("right", "Right")] {
            for (c, names) in MIXAMO_LIMBS {
                rows.push((
                    format!("{side}_{c}"),
                    names.iter().map(|n| n.replace("{S}", s)).collect(),
                ));
            }
            for finger in tracksuit_math::character::FINGERS {
                let f = capitalise(finger);
                for k in 1..=3 {
                    rows.push((
                        format!("{side}_{finger}_{k}"),
                        vec![format!("{s}Hand{f}{k}")],
                    ));
                }
                let tips = vec![format!("{s}Hand{f}4"), format!("{s}Hand{f}3_end")];
                rows.push((format!("{side}_{finger}_tip"), tips));
            }
        }
        Self {
            kind: RigKind::Mixamo,
            joint_map: owned_map(rows),
            tpose_frames: Vec::new(),
            metres_per_unit: 0.01,
        }
    }

    /// tracksuit's own character skeleton (identity mapping), in centimetres.
    pub fn character() -> Self {
        let skeleton = tracksuit_math::character::skeleton();
        let joint_map = skeleton
            .names()
            .iter()
            .map(|n| (n.clone(), vec![n.clone()]))
            .collect();
        Self {
            kind: RigKind::Character,
            joint_map,
            tpose_frames: Vec::new(),
            metres_per_unit: 0.01,
        }
    }

    /// The rig whose joint names a BVH file uses, if any.
    pub fn detect(bvh: &Bvh) -> Option<Self> {
        let has = |name: &str| bvh.joints.iter().any(|j| strip_namespace(&j.name) == name);
        if has("UpperLeg_L") && has("Hips") {
            Some(Self::bandai_namco())
        } else if has("LeftUpLeg") && has("Hips") {
            Some(Self::mixamo())
        } else if has("left_upper_leg") && has("pelvis") {
            Some(Self::character())
        } else {
            None
        }
    }

    /// T-pose frame of a source joint (identity when unlisted).
    pub fn tpose_frame(&self, source_joint: &str) -> Quat {
        self.tpose_frames
            .iter()
            .find(|(n, _)| n == source_joint)
            .map_or(Quat::IDENTITY, |(_, q)| *q)
    }
}

/// A joint name without a `namespace:` prefix (`mixamorig:Hips` -> `Hips`).
pub fn strip_namespace(name: &str) -> &str {
    name.rsplit(':').next().unwrap_or(name)
}

fn capitalise(s: &str) -> String {
    let mut chars = s.chars();
    chars
        .next()
        .map(|c| c.to_ascii_uppercase().to_string() + chars.as_str())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_tables_are_rotations() {
        for (name, axes) in BANDAI_TPOSE_AXES {
            let q = quat_from_axis_names(axes);
            for (k, axis) in [Vec3::X, Vec3::Y, Vec3::Z].iter().enumerate() {
                assert!(
                    (q * *axis - axis_from_name(axes[k])).length() < 1e-5,
                    "{name} axis {k}"
                );
            }
        }
    }

    #[test]
    fn mixamo_map_covers_every_animated_character_joint() {
        let rig = SourceRig::mixamo();
        let skeleton = tracksuit_math::character::skeleton();
        for name in skeleton.names() {
            assert!(
                rig.joint_map.iter().any(|(c, _)| c == name),
                "{name} unmapped"
            );
        }
        assert!(
            rig.joint_map
                .iter()
                .any(|(c, s)| c == "right_pinky_2" && s[0] == "RightHandPinky2")
        );
    }

    #[test]
    fn strips_namespaces() {
        assert_eq!(strip_namespace("mixamorig:Hips"), "Hips");
        assert_eq!(strip_namespace("Hips"), "Hips");
    }
}
