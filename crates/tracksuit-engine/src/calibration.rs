//! [`Calibration`]: each tracker's rigid offset to its joint and the user's body (its
//! [`BodyShape`]: segment lengths, or a uniform scale in old files), estimated from a T-pose
//! capture or from motion (`motion_fit`) and saved to / loaded from a JSON file.

use std::collections::BTreeMap;
use std::fmt;
use std::io::Read;
use std::marker::PhantomData;
use std::path::Path;

use glam::{Mat3, Quat, Vec3};
use serde::de::value::MapAccessDeserializer;
use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use tracksuit_fs::encoding::{TextEncodingProblem, sniff, strip_utf8_bom};
use tracksuit_fs::escape::escaped;

use tracksuit_math::Skeleton;
use tracksuit_trackers::{TrackerFrame, TrackerOffset, TrackerPose, TrackerRole};

use tracksuit_math::character::tracked_rest_positions;

use tracksuit_math::{BodyProportions, Segment, TrunkShape};

/// Format version of calibration files written (version 3: segment lengths and the trunk's
/// shape; version 2, segment lengths only, and version 1, a uniform `scale`, still read).
pub const CALIBRATION_VERSION: u32 = 3;

/// The `format` value of calibration files.
const CALIBRATION_FORMAT: &str = "tracksuit calibration";

/// Largest calibration file read, bytes (a saved one is under 2 KiB).
pub const MAX_CALIBRATION_BYTES: usize = 64 * 1024;

/// Accepted body scale, exclusive bounds (the user's size relative to the character).
pub const CALIBRATION_SCALE_RANGE: (f32, f32) = (0.1, 10.0);

/// Largest accepted tracker-to-joint offset length, metres.
pub const MAX_CALIBRATION_OFFSET_M: f32 = 2.0;

/// Accepted length of a stored rotation quaternion before it is normalised.
pub const CALIBRATION_QUAT_LENGTH_RANGE: (f32, f32) = (0.5, 2.0);

/// Why a calibration could not be made, read or written.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// A tracker was missing from too much of the capture.
    #[error("tracker {0} was seen in fewer than half of the calibration frames")]
    MissingTracker(&'static str),
    /// The capture does not look like a T-pose (e.g. the wrists are not apart).
    #[error("the capture is not a T-pose: {0}")]
    NotATPose(String),
    /// The motion does not fix the body (too few usable frames, or no movement).
    #[error("the motion cannot calibrate the body: {0}")]
    NotEnoughMotion(String),
    /// Posing the frames for a motion fit failed.
    #[error("posing the frames for the fit failed: {0}")]
    Engine(String),
    /// The skeleton lacks a tracked joint.
    #[error("the skeleton lacks joint {0}")]
    Skeleton(String),
    /// The caller stopped a motion fit before it finished ([`fit_calibration_unless`](crate::fit_calibration_unless)).
    #[error("the fit was stopped before it finished")]
    Cancelled,
    /// The file could not be read or written, or is not a plausible calibration (its JSON
    /// malformed, a field unknown or missing, a number out of range).
    #[error("{path}: {error}")]
    File {
        /// The file (or the name given to [`Calibration::from_json_str`]), escaped.
        path: String,
        /// What went wrong, with any quoted input escaped.
        error: String,
    },
}

/// What is known before a T-pose calibration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CalibrationOptions {
    /// The user's height (top of the head above the floor), metres.
    pub height_m: Option<f32>,
    /// The head tracker's (headset's) offset from the head joint, if known.
    pub head_offset: Option<TrackerOffset>,
    /// The trunk shape to give the base first (the body models' [`TrunkShape`]); it becomes
    /// the calibration's [`Calibration::trunk`].
    pub trunk: Option<TrunkShape>,
}

/// The user's body relative to the base skeleton the engine is given.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum BodyShape {
    /// The base skeleton as it is (the `given` body of an evaluation, or no calibration).
    #[default]
    AsBase,
    /// The base uniformly scaled (version 1 files, `"scale"`).
    Scaled(f32),
    /// Segment by segment, along the base's bone directions.
    Measured(BodyProportions),
}

/// Rigid tracker-to-joint offsets (in the joint's frame) and the user's body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Calibration {
    /// The user's body.
    pub body: BodyShape,
    /// Where the user's hips, shoulders and trunk joints sit, applied to the base before the
    /// body (the body models' [`TrunkShape`], what the trackers cannot measure); `None`: the
    /// base's own.
    pub trunk: Option<TrunkShape>,
    /// `tracker = joint * offset`, per role in [`TrackerRole::ALL`] order.
    pub offsets: [TrackerOffset; TrackerRole::COUNT],
}

impl Calibration {
    /// The joint pose under a tracker reading: `joint = tracker * offset^-1`.
    pub fn joint_from_tracker(&self, role: TrackerRole, tracker: &TrackerPose) -> TrackerPose {
        let offset = &self.offsets[role.index()];
        let rot = (tracker.rot_world * offset.rot_local.inverse()).normalize();
        TrackerPose::new(tracker.pos_world - rot * offset.pos_local, rot)
    }

    /// Every reading of `frame` mapped to its joint.
    pub fn joints_from_trackers(&self, frame: &TrackerFrame) -> TrackerFrame {
        let mut out = *frame;
        for role in TrackerRole::ALL {
            out.poses[role.index()] =
                frame.poses[role.index()].map(|p| self.joint_from_tracker(role, &p));
        }
        out
    }

    /// `base` with the user's trunk shape (if any), then the user's body: as it is, uniformly
    /// scaled, or with the measured segment lengths along its bone directions
    /// ([`BodyProportions::apply`]).
    pub fn skeleton(&self, base: &Skeleton) -> Skeleton {
        let shaped;
        let base = match &self.trunk {
            Some(trunk) => {
                shaped = trunk.apply(base);
                &shaped
            }
            None => base,
        };
        match &self.body {
            BodyShape::AsBase => base.clone(),
            BodyShape::Scaled(scale) => {
                let offsets = base
                    .offsets_in_parent()
                    .iter()
                    .map(|o| *o * *scale)
                    .collect();
                base.with_offsets(offsets).unwrap_or_else(|_| base.clone())
            }
            BodyShape::Measured(proportions) => proportions.apply(base),
        }
    }

    /// The segment lengths of the user's body on `base` (measured, or read off the scaled or
    /// unchanged base).
    pub fn proportions(&self, base: &Skeleton) -> BodyProportions {
        match &self.body {
            BodyShape::Measured(p) => *p,
            _ => BodyProportions::of_skeleton(&self.skeleton(base)),
        }
    }

    /// The standing height of the user's body on `base` (the top of the head above the
    /// soles), metres.
    pub fn height_m(&self, base: &Skeleton) -> f32 {
        let skeleton = self.skeleton(base);
        BodyProportions::of_skeleton(&skeleton).height_m(&skeleton)
    }

    /// Estimates the calibration from frames of the user standing in the character's T-pose
    /// (arms out, palms down, facing any direction).
    ///
    /// A T-pose shows totals only, and those only up to the trackers' own offsets (a wrist
    /// tracker 3 cm out looks like an arm 3 cm longer), so the body comes out as the base's
    /// proportions at the fitted size ([`BodyShape::Measured`], every segment in the base's
    /// ratios); the split into thigh and shin, upper and lower arm, trunk and neck comes from
    /// motion ([`crate::fit_calibration`], which starts from this estimate when given it).
    ///
    /// One T-pose cannot tell a shift common to every tracker from where the user stands, so
    /// something must anchor the body: with `options.head_offset` (the headset's known place on
    /// the head) the head fixes position, heading and, without `height_m`, the scale, and every
    /// other offset is recovered exactly; without it the common shift is split evenly over the
    /// trackers by least squares (heading from the wrists), which leaves errors of about the
    /// offsets' own spread.
    pub fn from_tpose(
        frames: &[TrackerFrame],
        base: &Skeleton,
        options: &CalibrationOptions,
    ) -> Result<Self, CalibrationError> {
        let shaped = options.trunk.map(|trunk| trunk.apply(base));
        let base = shaped.as_ref().unwrap_or(base);
        let trackers = average_poses(frames)?;
        let rest =
            tracked_rest_positions(base).map_err(|e| CalibrationError::Skeleton(e.to_string()))?;
        let height_scale = match options.height_m {
            Some(h) => Some(h / rest_height(base)?),
            None => None,
        };
        let (scale, root, turn) = match options.head_offset {
            Some(head) => anchor_on_head(&trackers, &rest, &head, height_scale)?,
            None => {
                let turn = Quat::from_rotation_y(heading_of(&trackers)?);
                let rest_turned = rest.map(|r| turn * r);
                let (scale, root) = match height_scale {
                    Some(scale) => (scale, fit_root(&trackers, &rest_turned, scale)),
                    None => fit_scale_and_root(&trackers, &rest_turned)?,
                };
                (scale, root, turn)
            }
        };
        let inv = turn.inverse();
        let offsets = std::array::from_fn(|k| {
            let joint_pos = root + turn * rest[k] * scale;
            TrackerOffset::new(
                inv * (trackers[k].pos_world - joint_pos),
                (inv * trackers[k].rot_world).normalize(),
            )
        });
        let body = BodyShape::Measured(BodyProportions::of_skeleton(base).scaled(scale));
        let mut calibration = Self {
            body,
            trunk: options.trunk,
            offsets,
        };
        if let Some(head) = options.head_offset {
            calibration.offsets[TrackerRole::Head.index()] = head;
        }
        Ok(calibration)
    }

    /// The calibration as the JSON text of a calibration file (version
    /// [`CALIBRATION_VERSION`]: `segments_m` for a measured body, `scale` for a scaled one,
    /// neither for the base as it is).
    pub fn to_json_string(&self) -> String {
        let offsets = OffsetsJson::from_fn(|role| {
            let offset = &self.offsets[role.index()];
            OffsetJson {
                pos_local_m: offset.pos_local.to_array(),
                rot_local_xyzw: offset.rot_local.to_array(),
            }
        });
        let (scale, segments_m) = match &self.body {
            BodyShape::AsBase => (None, None),
            BodyShape::Scaled(scale) => (Some(*scale), None),
            BodyShape::Measured(p) => (None, Some(SegmentsJson::of(p))),
        };
        let file = CalibrationJson {
            format: Some(CALIBRATION_FORMAT.to_owned()),
            version: CALIBRATION_VERSION,
            scale,
            segments_m,
            trunk_bones_per_m_height: self.trunk.as_ref().map(TrunkShape::named_bones),
            offsets,
        };
        // Plain structs of numbers and strings always serialise.
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// Writes the calibration as JSON (atomically).
    pub fn save(&self, path: &Path) -> Result<(), CalibrationError> {
        tracksuit_fs::write_atomically(path, self.to_json_string().as_bytes())
            .map_err(|e| file_error(&path.display().to_string(), e))
    }

    /// Reads a calibration file written by [`Calibration::save`], at most
    /// [`MAX_CALIBRATION_BYTES`], checked as [`Calibration::from_json_str`] does.
    pub fn load(path: &Path) -> Result<Self, CalibrationError> {
        let name = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| file_error(&name, e))?;
        let mut bytes = Vec::new();
        file.take(MAX_CALIBRATION_BYTES as u64 + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| file_error(&name, e))?;
        if bytes.len() > MAX_CALIBRATION_BYTES {
            return Err(file_error(
                &name,
                format!("larger than {MAX_CALIBRATION_BYTES} bytes: not a tracksuit calibration"),
            ));
        }
        check_encoding(&bytes, &name)?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|_| file_error(&name, "not UTF-8 text: not a tracksuit calibration"))?;
        Self::from_json_str(text, &name)
    }

    /// Parses the JSON text of a calibration file; `source_name` names it in errors.
    ///
    /// Unknown fields are refused, `version` must be [`CALIBRATION_VERSION`], `format` (if
    /// present) `"tracksuit calibration"`, every role's offset present, every number finite, the
    /// scale within [`CALIBRATION_SCALE_RANGE`], offsets at most [`MAX_CALIBRATION_OFFSET_M`]
    /// long and rotations of a length within [`CALIBRATION_QUAT_LENGTH_RANGE`] (normalised).
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, CalibrationError> {
        if text.len() > MAX_CALIBRATION_BYTES {
            return Err(file_error(
                source_name,
                format!("larger than {MAX_CALIBRATION_BYTES} bytes: not a tracksuit calibration"),
            ));
        }
        check_encoding(text.as_bytes(), source_name)?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut json = serde_json::Deserializer::from_str(text);
        let file: CalibrationJson = object_only(&mut json, "a JSON object (a calibration file)")
            .and_then(|file| json.end().map(|()| file))
            .map_err(|e| file_error(source_name, e))?;
        file.into_calibration()
            .map_err(|reason| file_error(source_name, reason))
    }
}

/// A calibration file as stored: `{"format", "version", "segments_m": {segment: metres} or
/// "scale" (version 1: required), "offsets": {role: ...}}`.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CalibrationJson {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    format: Option<String>,
    version: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scale: Option<f32>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "segments_object"
    )]
    segments_m: Option<SegmentsJson>,
    /// The trunk's bones per metre of height ([`TrunkShape::named_bones`]), version 3.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "trunk_object"
    )]
    trunk_bones_per_m_height: Option<BTreeMap<String, [f32; 3]>>,
    #[serde(deserialize_with = "offsets_object")]
    offsets: OffsetsJson,
}

/// The segment lengths, metres, by [`Segment::key`].
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SegmentsJson {
    pelvis_to_hip_m: f32,
    thigh_m: f32,
    shin_m: f32,
    ankle_height_m: f32,
    pelvis_to_neck_m: f32,
    neck_to_head_m: f32,
    shoulder_m: f32,
    upper_arm_m: f32,
    lower_arm_m: f32,
}

impl SegmentsJson {
    fn of(p: &BodyProportions) -> Self {
        Self {
            pelvis_to_hip_m: p.get(Segment::PelvisToHip),
            thigh_m: p.get(Segment::Thigh),
            shin_m: p.get(Segment::Shin),
            ankle_height_m: p.get(Segment::AnkleHeight),
            pelvis_to_neck_m: p.get(Segment::PelvisToNeck),
            neck_to_head_m: p.get(Segment::NeckToHead),
            shoulder_m: p.get(Segment::Shoulder),
            upper_arm_m: p.get(Segment::UpperArm),
            lower_arm_m: p.get(Segment::LowerArm),
        }
    }

    fn proportions(&self) -> BodyProportions {
        BodyProportions::from_lengths([
            self.pelvis_to_hip_m,
            self.thigh_m,
            self.shin_m,
            self.ankle_height_m,
            self.pelvis_to_neck_m,
            self.neck_to_head_m,
            self.shoulder_m,
            self.upper_arm_m,
            self.lower_arm_m,
        ])
    }
}

/// `segments_m`: an object keyed by segment name, never an array.
fn segments_object<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<SegmentsJson>, D::Error> {
    object_only(
        deserializer,
        "an object of segment lengths in metres (pelvis_to_hip_m, thigh_m, ...)",
    )
    .map(Some)
}

/// `trunk_bones_per_m_height`: an object keyed by bone name, never an array.
fn trunk_object<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<BTreeMap<String, [f32; 3]>>, D::Error> {
    object_only(
        deserializer,
        "an object of trunk bones per metre of height (spine, chest, ...)",
    )
    .map(Some)
}

/// The six offsets, by role name.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OffsetsJson {
    #[serde(deserialize_with = "offset_object")]
    head: OffsetJson,
    #[serde(deserialize_with = "offset_object")]
    pelvis: OffsetJson,
    #[serde(deserialize_with = "offset_object")]
    left_wrist: OffsetJson,
    #[serde(deserialize_with = "offset_object")]
    right_wrist: OffsetJson,
    #[serde(deserialize_with = "offset_object")]
    left_ankle: OffsetJson,
    #[serde(deserialize_with = "offset_object")]
    right_ankle: OffsetJson,
}

/// Refuses `bytes` that are UTF-16 or binary; CR-only line endings are fine (CR is JSON
/// whitespace).
fn check_encoding(bytes: &[u8], source_name: &str) -> Result<(), CalibrationError> {
    match sniff(strip_utf8_bom(bytes)) {
        None | Some(TextEncodingProblem::CrOnlyLineEndings) => Ok(()),
        Some(problem) => Err(file_error(
            source_name,
            format!("{problem} (not a tracksuit calibration)"),
        )),
    }
}

/// `T` read from a JSON object only. serde's derived struct `Deserialize` also accepts an
/// array of the fields in declaration order, which would let `"offsets": [...]` silently bind
/// offsets to roles by position; `what` names the object expected in the error.
fn object_only<'de, D, T>(deserializer: D, what: &'static str) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    deserializer.deserialize_map(ObjectOnly {
        what,
        value: PhantomData,
    })
}

/// `offsets`: an object keyed by role name, never an array.
fn offsets_object<'de, D: Deserializer<'de>>(deserializer: D) -> Result<OffsetsJson, D::Error> {
    object_only(
        deserializer,
        "an object keyed by role name (head, pelvis, left_wrist, right_wrist, left_ankle, right_ankle)",
    )
}

/// One role's offset: an object with `pos_local_m` and `rot_local_xyzw`, never an array.
fn offset_object<'de, D: Deserializer<'de>>(deserializer: D) -> Result<OffsetJson, D::Error> {
    object_only(
        deserializer,
        "an object with pos_local_m and rot_local_xyzw",
    )
}

/// The [`Visitor`] of [`object_only`]: a map handed to `T`'s own `Deserialize`.
struct ObjectOnly<T> {
    what: &'static str,
    value: PhantomData<T>,
}

impl<'de, T: Deserialize<'de>> Visitor<'de> for ObjectOnly<T> {
    type Value = T;

    fn expecting(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(self.what)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(MapAccessDeserializer::new(map))
    }
}

/// One tracker's offset from its joint, in the joint's frame.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OffsetJson {
    pos_local_m: [f32; 3],
    rot_local_xyzw: [f32; 4],
}

impl OffsetsJson {
    fn from_fn(mut offset: impl FnMut(TrackerRole) -> OffsetJson) -> Self {
        Self {
            head: offset(TrackerRole::Head),
            pelvis: offset(TrackerRole::Pelvis),
            left_wrist: offset(TrackerRole::LeftWrist),
            right_wrist: offset(TrackerRole::RightWrist),
            left_ankle: offset(TrackerRole::LeftAnkle),
            right_ankle: offset(TrackerRole::RightAnkle),
        }
    }

    fn get(&self, role: TrackerRole) -> &OffsetJson {
        match role {
            TrackerRole::Head => &self.head,
            TrackerRole::Pelvis => &self.pelvis,
            TrackerRole::LeftWrist => &self.left_wrist,
            TrackerRole::RightWrist => &self.right_wrist,
            TrackerRole::LeftAnkle => &self.left_ankle,
            TrackerRole::RightAnkle => &self.right_ankle,
        }
    }
}

impl CalibrationJson {
    /// The calibration, if every field is plausible; otherwise why not.
    fn into_calibration(self) -> Result<Calibration, String> {
        if let Some(format) = self.format.as_deref().filter(|f| *f != CALIBRATION_FORMAT) {
            return Err(format!(
                "format is '{}', expected '{CALIBRATION_FORMAT}'",
                escaped(&format.chars().take(60).collect::<String>())
            ));
        }
        let body = self.body()?;
        let trunk = match (&self.trunk_bones_per_m_height, self.version) {
            (None, _) => None,
            (Some(bones), 3) => Some(TrunkShape::from_named_bones(bones)?),
            (Some(_), _) => return Err("trunk_bones_per_m_height needs version 3".into()),
        };
        let mut offsets = [TrackerOffset::IDENTITY; TrackerRole::COUNT];
        for role in TrackerRole::ALL {
            offsets[role.index()] = offset_from_json(role, self.offsets.get(role))?;
        }
        Ok(Calibration {
            body,
            trunk,
            offsets,
        })
    }

    /// The body the file describes: version 1 a required `scale`; version 2 `segments_m`, a
    /// `scale`, or neither (the base as it is), never both.
    fn body(&self) -> Result<BodyShape, String> {
        let body = match (self.version, self.scale, &self.segments_m) {
            (1, Some(scale), None) => BodyShape::Scaled(scale),
            (1, None, _) => return Err("missing field `scale` (version 1)".into()),
            (1, Some(_), Some(_)) => return Err("segments_m needs version 2".into()),
            (2 | 3, None, None) => BodyShape::AsBase,
            (2 | 3, Some(scale), None) => BodyShape::Scaled(scale),
            (2 | 3, None, Some(segments)) => {
                let proportions = segments.proportions();
                proportions.check()?;
                BodyShape::Measured(proportions)
            }
            (2 | 3, Some(_), Some(_)) => {
                return Err("give either scale or segments_m, not both".into());
            }
            (version, ..) => {
                return Err(format!(
                    "version {version} is not understood (this reader reads versions 1 to {CALIBRATION_VERSION})"
                ));
            }
        };
        if let BodyShape::Scaled(scale) = body {
            let (min_scale, max_scale) = CALIBRATION_SCALE_RANGE;
            if !(scale.is_finite() && scale > min_scale && scale < max_scale) {
                return Err(format!(
                    "scale {} is outside {min_scale} .. {max_scale}",
                    shown(scale.into())
                ));
            }
        }
        Ok(body)
    }
}

/// One role's offset, if plausible.
fn offset_from_json(role: TrackerRole, json: &OffsetJson) -> Result<TrackerOffset, String> {
    let pos = Vec3::from_array(json.pos_local_m);
    // Lengths in f64, so that 1e30 is reported as 1e30, not as an overflow.
    let pos_length = pos.as_dvec3().length();
    if !(pos.is_finite() && pos_length <= f64::from(MAX_CALIBRATION_OFFSET_M)) {
        return Err(format!(
            "offset of {role} is {} m long, more than {MAX_CALIBRATION_OFFSET_M} m",
            shown(pos_length)
        ));
    }
    let rot = Quat::from_array(json.rot_local_xyzw);
    let (min_length, max_length) = CALIBRATION_QUAT_LENGTH_RANGE;
    let length = glam::DVec4::from_array(json.rot_local_xyzw.map(f64::from)).length();
    if !(rot.is_finite() && (f64::from(min_length)..=f64::from(max_length)).contains(&length)) {
        return Err(format!(
            "rotation of {role} has length {}, expected {min_length} .. {max_length}",
            shown(length)
        ));
    }
    Ok(TrackerOffset::new(pos, rot.normalize()))
}

/// `x` as plain digits for everyday magnitudes, `1e30` style for huge and tiny ones.
fn shown(x: f64) -> String {
    // As f32 (the stored precision), so that 1e30 reads as written.
    let y = x as f32;
    if !y.is_finite() {
        format!("{x:.3e}")
    } else if y == 0.0 || (1e-3..1e6).contains(&y.abs()) {
        format!("{y}")
    } else {
        format!("{y:e}")
    }
}

fn file_error(source_name: &str, error: impl std::fmt::Display) -> CalibrationError {
    CalibrationError::File {
        path: escaped(source_name),
        error: escaped(&error.to_string()),
    }
}

/// The mean pose of every role over the capture.
fn average_poses(
    frames: &[TrackerFrame],
) -> Result<[TrackerPose; TrackerRole::COUNT], CalibrationError> {
    let mut out = [TrackerPose::IDENTITY; TrackerRole::COUNT];
    for role in TrackerRole::ALL {
        let poses: Vec<TrackerPose> = frames
            .iter()
            .filter_map(|f| f.poses[role.index()])
            .filter(|p| p.is_finite())
            .collect();
        if poses.len() * 2 < frames.len().max(1) || poses.is_empty() {
            return Err(CalibrationError::MissingTracker(role.name()));
        }
        let pos = poses.iter().map(|p| p.pos_world).sum::<Vec3>() / poses.len() as f32;
        let first = poses[0].rot_world;
        let sum = poses
            .iter()
            .map(|p| {
                if p.rot_world.dot(first) < 0.0 {
                    -p.rot_world
                } else {
                    p.rot_world
                }
            })
            .fold(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), |a, b| a + b);
        out[role.index()] = TrackerPose::new(pos, sum.normalize());
    }
    Ok(out)
}

/// Height of the skeleton's top (its highest rest joint).
fn rest_height(base: &Skeleton) -> Result<f32, CalibrationError> {
    let top = base
        .rest_positions_world()
        .iter()
        .map(|p| p.y)
        .fold(0.0, f32::max);
    if top > 0.1 {
        Ok(top)
    } else {
        Err(CalibrationError::Skeleton(
            "any joint above the floor".into(),
        ))
    }
}

/// The heading of a T-pose: the wrists span the body's left-right axis.
fn heading_of(trackers: &[TrackerPose; TrackerRole::COUNT]) -> Result<f32, CalibrationError> {
    let left = trackers[TrackerRole::LeftWrist.index()].pos_world
        - trackers[TrackerRole::RightWrist.index()].pos_world;
    let left = Vec3::new(left.x, 0.0, left.z);
    if left.length() < 0.5 {
        return Err(CalibrationError::NotATPose(format!(
            "the wrists are only {:.2} m apart",
            left.length()
        )));
    }
    let forward = left.cross(Vec3::Y);
    Ok(forward.x.atan2(forward.z))
}

/// Scale, floor root and heading from the head joint (the head tracker with its known offset).
fn anchor_on_head(
    trackers: &[TrackerPose; TrackerRole::COUNT],
    rest: &[Vec3; TrackerRole::COUNT],
    head_offset: &TrackerOffset,
    scale: Option<f32>,
) -> Result<(f32, Vec3, Quat), CalibrationError> {
    let k = TrackerRole::Head.index();
    let head = trackers[k];
    let rot = (head.rot_world * head_offset.rot_local.inverse()).normalize();
    let pos = head.pos_world - rot * head_offset.pos_local;
    let forward = rot * Vec3::Z;
    let turn = Quat::from_rotation_y(forward.x.atan2(forward.z));
    let scale = match scale {
        Some(s) => s,
        None if rest[k].y > 0.1 => pos.y / rest[k].y,
        None => return Err(CalibrationError::Skeleton("a head above the floor".into())),
    };
    if !(0.3..3.0).contains(&scale) {
        return Err(CalibrationError::NotATPose(format!(
            "implied body scale {scale:.2}"
        )));
    }
    let root = pos - turn * rest[k] * scale;
    Ok((scale, Vec3::new(root.x, 0.0, root.z), turn))
}

/// The floor point under the root, given the scale: the mean horizontal residual.
fn fit_root(
    trackers: &[TrackerPose; TrackerRole::COUNT],
    rest: &[Vec3; TrackerRole::COUNT],
    scale: f32,
) -> Vec3 {
    let mean = trackers
        .iter()
        .zip(rest)
        .map(|(t, r)| t.pos_world - *r * scale)
        .sum::<Vec3>()
        / TrackerRole::COUNT as f32;
    Vec3::new(mean.x, 0.0, mean.z)
}

/// Least squares for `tracker = (x0, 0, z0) + scale * rest` over every tracker and axis.
fn fit_scale_and_root(
    trackers: &[TrackerPose; TrackerRole::COUNT],
    rest: &[Vec3; TrackerRole::COUNT],
) -> Result<(f32, Vec3), CalibrationError> {
    // Unknowns (scale, x0, z0); rows: x = x0 + s rx, y = s ry, z = z0 + s rz.
    let mut ata = Mat3::ZERO;
    let mut atb = Vec3::ZERO;
    for (t, r) in trackers.iter().zip(rest) {
        for (row, b) in [
            (Vec3::new(r.x, 1.0, 0.0), t.pos_world.x),
            (Vec3::new(r.y, 0.0, 0.0), t.pos_world.y),
            (Vec3::new(r.z, 0.0, 1.0), t.pos_world.z),
        ] {
            ata += Mat3::from_cols(row * row.x, row * row.y, row * row.z);
            atb += row * b;
        }
    }
    if ata.determinant().abs() < 1e-9 {
        return Err(CalibrationError::NotATPose(
            "the trackers do not fix the body's size".into(),
        ));
    }
    let solution = ata.inverse() * atb;
    let scale = solution.x;
    if !(0.3..3.0).contains(&scale) {
        return Err(CalibrationError::NotATPose(format!(
            "implied body scale {scale:.2}"
        )));
    }
    Ok((scale, Vec3::new(solution.y, 0.0, solution.z)))
}
