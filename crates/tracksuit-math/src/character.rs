//! The tracksuit character: the project's own humanoid with a full body and full hands.
//!
//! At zero rotation it stands in a T-pose with every joint frame aligned with the world axes:
//! +Y up, metres, facing +Z, its left side toward +X, palms down, thumbs forward.
//! `docs/skeleton.md` lists the joints, which carry trackers, and the dataset name mappings.
//!
//! The joints fall into three sets: [`BODY_JOINTS`] (posed by the body model, the root
//! `pelvis` first), [`FINGER_JOINTS`] (posed by the hand model) and the end joints
//! (`head_end`, fingertips, `*_toes_end`), which carry only a length and are never rotated.

use glam::Vec3;

use crate::{MissingJoint, Skeleton};

/// Name of the five fingers, thumb first.
pub const FINGERS: [&str; 5] = ["thumb", "index", "middle", "ring", "pinky"];

/// Number of joints of the character skeleton.
pub const JOINT_COUNT: usize = 64;

/// The body joints, in joint order: the root and everything the body model poses.
pub const BODY_JOINTS: [&str; 21] = [
    "pelvis",
    "spine",
    "chest",
    "neck",
    "head",
    "left_shoulder",
    "left_upper_arm",
    "left_lower_arm",
    "left_hand",
    "right_shoulder",
    "right_upper_arm",
    "right_lower_arm",
    "right_hand",
    "left_upper_leg",
    "left_lower_leg",
    "left_foot",
    "left_toes",
    "right_upper_leg",
    "right_lower_leg",
    "right_foot",
    "right_toes",
];

/// The joint each tracker sits on, in tracker-role order: head, pelvis, left wrist, right wrist,
/// left ankle, right ankle (`docs/skeleton.md`).
pub const TRACKED_JOINTS: [&str; 6] = [
    "head",
    "pelvis",
    "left_hand",
    "right_hand",
    "left_foot",
    "right_foot",
];

/// Indices of [`TRACKED_JOINTS`] in `skeleton`, or the first joint it lacks.
pub fn tracked_joint_indices(skeleton: &Skeleton) -> Result<[usize; 6], MissingJoint> {
    let mut out = [0; 6];
    for (slot, name) in out.iter_mut().zip(TRACKED_JOINTS) {
        *slot = skeleton.require(name)?;
    }
    Ok(out)
}

/// Rest positions (world, root at its rest offset) of [`TRACKED_JOINTS`] in `skeleton`.
pub fn tracked_rest_positions(skeleton: &Skeleton) -> Result<[Vec3; 6], MissingJoint> {
    let rest = skeleton.rest_positions_world();
    Ok(tracked_joint_indices(skeleton)?.map(|j| rest[j]))
}

/// Left-hand finger segments relative to their parent (metres); thumb first, 3 segments and a tip.
const LEFT_FINGER_OFFSETS: [[[f32; 3]; 4]; 5] = [
    [
        [0.025, -0.012, 0.030],
        [0.032, -0.004, 0.022],
        [0.028, -0.002, 0.015],
        [0.025, 0.0, 0.012],
    ],
    [
        [0.095, 0.004, 0.025],
        [0.040, 0.0, 0.0],
        [0.025, 0.0, 0.0],
        [0.022, 0.0, 0.0],
    ],
    [
        [0.097, 0.004, 0.004],
        [0.045, 0.0, 0.0],
        [0.028, 0.0, 0.0],
        [0.024, 0.0, 0.0],
    ],
    [
        [0.090, 0.002, -0.015],
        [0.042, 0.0, 0.0],
        [0.026, 0.0, 0.0],
        [0.022, 0.0, 0.0],
    ],
    [
        [0.080, -0.002, -0.032],
        [0.032, 0.0, 0.0],
        [0.020, 0.0, 0.0],
        [0.019, 0.0, 0.0],
    ],
];

/// Trunk, left arm and left leg: (name, parent, offset in parent in metres). Right = mirror.
const TRUNK: [(&str, &str, [f32; 3]); 6] = [
    ("pelvis", "", [0.0, 0.95, 0.0]),
    ("spine", "pelvis", [0.0, 0.10, 0.0]),
    ("chest", "spine", [0.0, 0.17, 0.0]),
    ("neck", "chest", [0.0, 0.24, 0.0]),
    ("head", "neck", [0.0, 0.10, 0.01]),
    ("head_end", "head", [0.0, 0.18, 0.0]),
];
const LEFT_ARM: [(&str, &str, [f32; 3]); 4] = [
    ("left_shoulder", "chest", [0.03, 0.20, 0.0]),
    ("left_upper_arm", "left_shoulder", [0.14, 0.0, 0.0]),
    ("left_lower_arm", "left_upper_arm", [0.28, 0.0, 0.0]),
    ("left_hand", "left_lower_arm", [0.25, 0.0, 0.0]),
];
const LEFT_LEG: [(&str, &str, [f32; 3]); 5] = [
    ("left_upper_leg", "pelvis", [0.09, -0.06, 0.0]),
    ("left_lower_leg", "left_upper_leg", [0.0, -0.42, 0.0]),
    ("left_foot", "left_lower_leg", [0.0, -0.40, 0.0]),
    ("left_toes", "left_foot", [0.0, -0.07, 0.13]),
    ("left_toes_end", "left_toes", [0.0, 0.0, 0.06]),
];

/// One joint of the table: name, parent name, offset in the parent.
type JointRow = (String, String, Vec3);

fn mirror_row(row: &JointRow) -> JointRow {
    let swap = |s: &str| s.replacen("left_", "right_", 1);
    (
        swap(&row.0),
        swap(&row.1),
        row.2 * Vec3::new(-1.0, 1.0, 1.0),
    )
}

fn fixed_rows(rows: &[(&str, &str, [f32; 3])]) -> Vec<JointRow> {
    rows.iter()
        .map(|(n, p, o)| (n.to_string(), p.to_string(), Vec3::from_array(*o)))
        .collect()
}

fn left_hand_rows() -> Vec<JointRow> {
    let mut rows = Vec::new();
    for (finger, segments) in FINGERS.iter().zip(LEFT_FINGER_OFFSETS) {
        let mut parent = "left_hand".to_string();
        for (k, offset) in segments.iter().enumerate() {
            let name = if k < 3 {
                format!("left_{finger}_{}", k + 1)
            } else {
                format!("left_{finger}_tip")
            };
            rows.push((name.clone(), parent, Vec3::from_array(*offset)));
            parent = name;
        }
    }
    rows
}

fn side_rows(left_rows: Vec<JointRow>) -> Vec<JointRow> {
    let right: Vec<JointRow> = left_rows.iter().map(mirror_row).collect();
    left_rows.into_iter().chain(right).collect()
}

fn joint_rows() -> Vec<JointRow> {
    let mut arm = fixed_rows(&LEFT_ARM);
    arm.extend(left_hand_rows());
    let mut rows = fixed_rows(&TRUNK);
    rows.extend(side_rows(arm));
    rows.extend(side_rows(fixed_rows(&LEFT_LEG)));
    rows
}

/// The character skeleton with its default proportions (1.74 m tall).
pub fn skeleton() -> Skeleton {
    let rows = joint_rows();
    let names: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
    let parents = rows
        .iter()
        .map(|r| names.iter().position(|n| *n == r.1))
        .collect();
    let offsets = rows.iter().map(|r| r.2).collect();
    // The table above is fixed and covered by tests, so this cannot fail at run time.
    match Skeleton::new(names, parents, offsets) {
        Ok(s) => s,
        Err(e) => unreachable!("the character table is invalid: {e}"),
    }
}

/// Names of the finger joints (animated by the hand model), in joint order: left then right,
/// thumb to pinky, segments 1..3.
pub fn finger_joint_names() -> Vec<String> {
    let mut out = Vec::with_capacity(30);
    for side in ["left", "right"] {
        for finger in FINGERS {
            for k in 1..=3 {
                out.push(format!("{side}_{finger}_{k}"));
            }
        }
    }
    out
}

/// Indices into `skeleton` of `names`, or the first name it lacks.
pub fn indices_of(
    skeleton: &Skeleton,
    names: &[impl AsRef<str>],
) -> Result<Vec<usize>, MissingJoint> {
    names.iter().map(|n| skeleton.require(n.as_ref())).collect()
}

/// True for joints that only carry a length (head top, fingertips, toe tips).
pub fn is_end_joint(name: &str) -> bool {
    name.ends_with("_end") || name.ends_with("_tip")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn has_expected_joint_sets() {
        let s = skeleton();
        assert_eq!(s.len(), JOINT_COUNT);
        assert_eq!(s.names()[0], "pelvis");
        let body = indices_of(&s, &BODY_JOINTS).unwrap();
        assert!(
            body.windows(2).all(|w| w[0] < w[1]),
            "body joints in joint order"
        );
        let fingers = indices_of(&s, &finger_joint_names()).unwrap();
        assert_eq!(fingers.len(), 30);
        assert!(
            fingers.windows(2).all(|w| w[0] < w[1]),
            "finger joints in joint order"
        );
        let ends = s.names().iter().filter(|n| is_end_joint(n)).count();
        assert_eq!(body.len() + fingers.len() + ends, JOINT_COUNT);
    }

    #[test]
    fn t_pose_is_upright_and_symmetric() {
        let s = skeleton();
        let rest = s.rest_positions_world();
        let at = |n: &str| rest[s.index_of(n).unwrap()];
        assert!(at("left_toes_end").y.abs() < 1e-6, "toes on the floor");
        assert!(at("head_end").y > 1.7 && at("head_end").y < 1.8);
        assert!(at("left_hand").x > 0.6, "left arm along +X");
        assert!(
            (at("left_hand").y - at("left_shoulder").y).abs() < 1e-6,
            "arms horizontal"
        );
        assert!(
            at("left_toes").z > at("left_foot").z,
            "feet point forward (+Z)"
        );
        assert!(
            at("left_thumb_tip").z > at("left_index_1").z,
            "thumbs forward"
        );
        for (i, name) in s.names().iter().enumerate() {
            if let Some(left) = name.strip_prefix("right_") {
                let mirror = at(&format!("left_{left}")) * Vec3::new(-1.0, 1.0, 1.0);
                assert!(
                    (rest[i] - mirror).length() < 1e-6,
                    "{name} mirrors left_{left}"
                );
            }
        }
    }
}
