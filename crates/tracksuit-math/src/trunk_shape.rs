//! [`TrunkShape`]: where a body's hips, shoulders and trunk joints sit, the part of a body the
//! six trackers do not see.
//!
//! A calibration measures segment lengths ([`crate::BodyProportions`]) and applies them along
//! a base skeleton's bone *directions*; the hip and shoulder bones' drop and the trunk's split
//! into spine, chest and neck stay the base's. Motion capture puts those joints elsewhere than
//! the character does (a Bandai Namco actor's spine joint sits 8 cm higher above the pelvis,
//! its hips 2.4 cm higher), and no tracker shows it. A trunk shape is those bones (offsets in
//! the parent) per metre of standing height: learnt as the mean of the training bodies
//! (`tracksuit dataset` writes it, `models/trunk_shape.json` ships it) and applied to the base
//! before the measured lengths, it is the calibration's best guess of what it cannot measure.
//!
//! The file is small JSON (`docs/engine.md`, "Trunk shape"): `format`, `version`, how many
//! distinct skeletons it is the mean of, and each bone's offset per metre of height.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use tracksuit_fs::escape::escaped;

use crate::proportions::standing_on_floor_of;
use crate::{BodyProportions, Skeleton};

/// The bones a trunk shape holds: the hip and shoulder bones and the trunk's chain.
pub const TRUNK_BONES: [&str; 10] = [
    "left_upper_leg",
    "right_upper_leg",
    "left_shoulder",
    "right_shoulder",
    "left_upper_arm",
    "right_upper_arm",
    "spine",
    "chest",
    "neck",
    "head",
];

/// The `format` value of trunk shape files.
const FORMAT: &str = "tracksuit trunk shape";

/// Format version written and read.
const VERSION: u32 = 1;

/// Largest trunk shape file read, bytes (a written one is under 2 KiB).
pub const MAX_TRUNK_SHAPE_BYTES: u64 = 64 * 1024;

/// Longest accepted bone, per metre of height (the character's longest trunk bone is 0.14).
const MAX_BONE_PER_M: f32 = 0.5;

/// Why a trunk shape could not be made, read or written.
#[derive(Debug, thiserror::Error)]
pub enum TrunkShapeError {
    /// No skeleton with every trunk bone and a height was given.
    #[error("no skeleton had every trunk bone and a standing height")]
    NoSkeleton,
    /// The file could not be read or written, or is not a plausible trunk shape.
    #[error("{path}: {error}")]
    File {
        /// The file, escaped.
        path: String,
        /// What went wrong, with any quoted input escaped.
        error: String,
    },
}

/// The hip, shoulder and trunk bones of a body ([`TRUNK_BONES`] order), per metre of its
/// standing height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrunkShape {
    bones_per_m: [Vec3; TRUNK_BONES.len()],
}

/// The file as written.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrunkShapeJson {
    format: String,
    version: u32,
    skeletons: usize,
    bones_per_m_height: BTreeMap<String, [f32; 3]>,
}

impl TrunkShape {
    /// The trunk of `skeleton`; `None` when it lacks a trunk bone or has no height.
    pub fn of_skeleton(skeleton: &Skeleton) -> Option<Self> {
        let height = standing_height_m(skeleton);
        if !(height.is_finite() && height > 0.1) {
            return None;
        }
        let mut bones_per_m = [Vec3::ZERO; TRUNK_BONES.len()];
        for (bone, name) in bones_per_m.iter_mut().zip(TRUNK_BONES) {
            *bone = skeleton.offsets_in_parent()[skeleton.index_of(name)?] / height;
        }
        Some(Self { bones_per_m })
    }

    /// The mean shape of the distinct bodies among `skeletons` (bodies whose trunk bones agree
    /// to 0.1 mm per metre count once, so a performer with many clips weighs as one), and how
    /// many distinct bodies that is.
    pub fn mean_of<'a>(
        skeletons: impl IntoIterator<Item = &'a Skeleton>,
    ) -> Result<(Self, usize), TrunkShapeError> {
        let mut distinct: Vec<Self> = Vec::new();
        for shape in skeletons.into_iter().filter_map(Self::of_skeleton) {
            let same = |s: &Self| {
                s.bones_per_m
                    .iter()
                    .zip(&shape.bones_per_m)
                    .all(|(a, b)| (*a - *b).abs().max_element() < 1e-4)
            };
            if !distinct.iter().any(same) {
                distinct.push(shape);
            }
        }
        if distinct.is_empty() {
            return Err(TrunkShapeError::NoSkeleton);
        }
        let mut bones_per_m = [Vec3::ZERO; TRUNK_BONES.len()];
        for shape in &distinct {
            for (sum, bone) in bones_per_m.iter_mut().zip(&shape.bones_per_m) {
                *sum += *bone / distinct.len() as f32;
            }
        }
        Ok((Self { bones_per_m }, distinct.len()))
    }

    /// Each bone of [`TRUNK_BONES`] per metre of height.
    pub fn bones_per_m(&self) -> &[Vec3; TRUNK_BONES.len()] {
        &self.bones_per_m
    }

    /// `base` with these trunk bones at its own standing height (joints it lacks are left
    /// out), standing on its floor; the other bones stay `base`'s.
    pub fn apply(&self, base: &Skeleton) -> Skeleton {
        let height = standing_height_m(base);
        let mut offsets = base.offsets_in_parent().to_vec();
        for (name, bone) in TRUNK_BONES.iter().zip(&self.bones_per_m) {
            if let Some(j) = base.index_of(name) {
                offsets[j] = *bone * height;
            }
        }
        standing_on_floor_of(base, offsets)
    }

    /// The bones by name, per metre of height (a calibration file stores them so).
    pub fn named_bones(&self) -> BTreeMap<String, [f32; 3]> {
        TRUNK_BONES
            .iter()
            .zip(&self.bones_per_m)
            .map(|(n, b)| ((*n).to_owned(), b.to_array()))
            .collect()
    }

    /// The shape from bones by name ([`TrunkShape::named_bones`]): every trunk bone present,
    /// finite and at most half a metre per metre of height, no other bone; otherwise why not.
    pub fn from_named_bones(bones: &BTreeMap<String, [f32; 3]>) -> Result<Self, String> {
        if let Some(extra) = bones.keys().find(|k| !TRUNK_BONES.contains(&k.as_str())) {
            return Err(format!("bone {} is not a trunk bone", escaped(extra)));
        }
        let mut bones_per_m = [Vec3::ZERO; TRUNK_BONES.len()];
        for (bone, name) in bones_per_m.iter_mut().zip(TRUNK_BONES) {
            let value = bones
                .get(name)
                .ok_or_else(|| format!("trunk bone {name} is missing"))?;
            *bone = Vec3::from_array(*value);
            if !(bone.is_finite() && bone.length() <= MAX_BONE_PER_M) {
                return Err(format!(
                    "trunk bone {name} is {value:?} per metre of height, not a finite offset of at most {MAX_BONE_PER_M}"
                ));
            }
        }
        Ok(Self { bones_per_m })
    }

    /// The JSON text of a trunk shape file of this shape, the mean of `skeletons` bodies.
    pub fn to_json_string(&self, skeletons: usize) -> String {
        let file = TrunkShapeJson {
            format: FORMAT.to_owned(),
            version: VERSION,
            skeletons,
            bones_per_m_height: self.named_bones(),
        };
        // A struct of numbers and strings always serialises.
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// Reads the JSON text of a trunk shape file; `name` is quoted in errors.
    pub fn from_json_str(name: &str, text: &str) -> Result<Self, TrunkShapeError> {
        let error = |error: String| TrunkShapeError::File {
            path: escaped(name),
            error,
        };
        let file: TrunkShapeJson =
            serde_json::from_str(text).map_err(|e| error(escaped(&e.to_string())))?;
        if file.format != FORMAT || file.version != VERSION {
            return Err(error(format!(
                "not a {FORMAT} file of version {VERSION} (format \"{}\", version {})",
                escaped(&file.format),
                file.version
            )));
        }
        if file.skeletons == 0 {
            return Err(error("skeletons is 0".to_owned()));
        }
        Self::from_named_bones(&file.bones_per_m_height).map_err(error)
    }

    /// Writes the shape, the mean of `skeletons` bodies, as JSON (atomically).
    pub fn save(&self, path: &Path, skeletons: usize) -> Result<(), TrunkShapeError> {
        tracksuit_fs::write_atomically(path, self.to_json_string(skeletons).as_bytes()).map_err(
            |e| TrunkShapeError::File {
                path: escaped(&path.display().to_string()),
                error: e.to_string(),
            },
        )
    }

    /// Reads a file written by [`TrunkShape::save`], at most [`MAX_TRUNK_SHAPE_BYTES`].
    pub fn load(path: &Path) -> Result<Self, TrunkShapeError> {
        let name = path.display().to_string();
        let error = |error: String| TrunkShapeError::File {
            path: escaped(&name),
            error,
        };
        let file = std::fs::File::open(path).map_err(|e| error(e.to_string()))?;
        let mut bytes = Vec::new();
        file.take(MAX_TRUNK_SHAPE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| error(e.to_string()))?;
        if bytes.len() as u64 > MAX_TRUNK_SHAPE_BYTES {
            return Err(error(format!(
                "larger than {MAX_TRUNK_SHAPE_BYTES} bytes: not a trunk shape file"
            )));
        }
        let text = String::from_utf8(bytes).map_err(|_| error("not UTF-8 text".to_owned()))?;
        Self::from_json_str(&name, &text)
    }
}

/// The standing height of `skeleton` as it is.
fn standing_height_m(skeleton: &Skeleton) -> f32 {
    BodyProportions::of_skeleton(skeleton).height_m(skeleton)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::character;

    /// The character with its hips 3 cm higher and its spine joint 6 cm higher.
    fn mocap_like() -> Skeleton {
        let base = character::skeleton();
        let mut offsets = base.offsets_in_parent().to_vec();
        for (name, dy) in [
            ("left_upper_leg", 0.03),
            ("right_upper_leg", 0.03),
            ("spine", 0.06),
            ("chest", -0.06),
        ] {
            offsets[base.index_of(name).unwrap()].y += dy;
        }
        base.with_offsets(offsets).unwrap()
    }

    fn max_offset_difference_m(a: &Skeleton, b: &Skeleton) -> f32 {
        a.offsets_in_parent()
            .iter()
            .zip(b.offsets_in_parent())
            .map(|(x, y)| (*x - *y).length())
            .fold(0.0, f32::max)
    }

    #[test]
    fn a_skeleton_given_its_own_shape_is_unchanged() {
        for skeleton in [character::skeleton(), mocap_like()] {
            let shape = TrunkShape::of_skeleton(&skeleton).unwrap();
            let again = shape.apply(&skeleton);
            assert!(max_offset_difference_m(&skeleton, &again) < 1e-5);
        }
    }

    #[test]
    fn a_shape_moves_the_unseen_joints_and_keeps_the_limbs_and_the_floor() {
        let base = character::skeleton();
        let body = mocap_like();
        let shaped = TrunkShape::of_skeleton(&body).unwrap().apply(&base);
        let rest = shaped.rest_positions_world();
        let base_rest = base.rest_positions_world();
        let j = |n: &str| shaped.index_of(n).unwrap();
        let above_pelvis = |r: &[Vec3], n: &str| r[j(n)].y - r[j("pelvis")].y;
        // Same height, so the per-metre bones come back at the same length.
        let hip_lift =
            above_pelvis(&rest, "left_upper_leg") - above_pelvis(&base_rest, "left_upper_leg");
        let spine_lift = above_pelvis(&rest, "spine") - above_pelvis(&base_rest, "spine");
        assert!((hip_lift - 0.03).abs() < 2e-3, "hips moved {hip_lift} m");
        assert!(
            (spine_lift - 0.06).abs() < 3e-3,
            "spine moved {spine_lift} m"
        );
        for limb in [
            "left_lower_leg",
            "left_foot",
            "left_hand",
            "right_lower_arm",
        ] {
            let k = j(limb);
            assert_eq!(
                shaped.offsets_in_parent()[k],
                base.offsets_in_parent()[k],
                "{limb}"
            );
        }
        let toes = |r: &[Vec3]| r[j("left_toes")].y;
        assert!(
            (toes(&rest) - toes(&base_rest)).abs() < 1e-6,
            "the body left its floor"
        );
    }

    #[test]
    fn the_mean_counts_each_body_once() {
        let a = character::skeleton();
        let b = mocap_like();
        let (mean, distinct) = TrunkShape::mean_of([&a, &a, &a, &b]).unwrap();
        assert_eq!(distinct, 2);
        let (sa, sb) = (
            TrunkShape::of_skeleton(&a).unwrap(),
            TrunkShape::of_skeleton(&b).unwrap(),
        );
        for (k, name) in TRUNK_BONES.iter().enumerate() {
            let expected = (sa.bones_per_m()[k] + sb.bones_per_m()[k]) / 2.0;
            assert!((mean.bones_per_m()[k] - expected).length() < 1e-6, "{name}");
        }
        assert!(matches!(
            TrunkShape::mean_of(std::iter::empty()),
            Err(TrunkShapeError::NoSkeleton)
        ));
    }

    #[test]
    fn a_file_round_trips_and_bad_files_are_refused_with_the_reason() {
        let shape = TrunkShape::of_skeleton(&mocap_like()).unwrap();
        let text = shape.to_json_string(3);
        assert_eq!(TrunkShape::from_json_str("t.json", &text).unwrap(), shape);
        let bad = |text: &str, why: &str| {
            let message = TrunkShape::from_json_str("t\u{1b}.json", text)
                .unwrap_err()
                .to_string();
            assert!(message.contains(why), "{message} lacks {why}");
            assert!(message.starts_with("t\\x1b.json: "), "{message}");
            assert!(!message.chars().any(char::is_control), "{message}");
        };
        bad(
            &text.replace("\"spine\"", "\"sp\\u0007ine\""),
            "sp\\x07ine is not a trunk bone",
        );
        bad(
            &text.replace("\"spine\"", "\"tail\""),
            "tail is not a trunk bone",
        );
        bad(
            &text.replace("\"skeletons\": 3", "\"skeletons\": 0"),
            "skeletons is 0",
        );
        bad(
            &text.replace("\"version\": 1", "\"version\": 9"),
            "version 9",
        );
        bad(
            &text.replace("tracksuit trunk shape", "calibration"),
            "format \"calibration\"",
        );
        bad(
            &text.replace("\"skeletons\": 3", "\"skeletons\": 3, \"extra\": 1"),
            "unknown field",
        );
        bad("{\n  \"format\": 1", "line 2");
        let mut far = shape.named_bones();
        far.insert("neck".into(), [0.0, 3.0, 0.0]);
        let err = TrunkShape::from_named_bones(&far).unwrap_err();
        assert!(err.contains("trunk bone neck"), "{err}");
        far.remove("neck");
        let err = TrunkShape::from_named_bones(&far).unwrap_err();
        assert!(err.contains("neck is missing"), "{err}");
    }

    #[test]
    fn files_are_saved_atomically_and_large_ones_refused() {
        let dir = std::env::temp_dir().join(format!("tracksuit-trunk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trunk_shape.json");
        let shape = TrunkShape::of_skeleton(&character::skeleton()).unwrap();
        shape.save(&path, 1).unwrap();
        assert_eq!(TrunkShape::load(&path).unwrap(), shape);
        std::fs::write(&path, vec![b' '; MAX_TRUNK_SHAPE_BYTES as usize + 1]).unwrap();
        let message = TrunkShape::load(&path).unwrap_err().to_string();
        assert!(message.contains("larger than"), "{message}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
