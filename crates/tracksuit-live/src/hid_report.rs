//! Decoding a HID input report with its [`HidProfile`]: the report id and length checked,
//! each field read and scaled, the pose refused when it is not finite or out of range
//! ([`PoseRefused`]), the quaternion normalised, the device's axes converted to ours.
//! Nothing in a report can make it panic; a [`ReportError`] says what was wrong.

use glam::{DVec3, Quat, Vec3};
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::hid_field::Field;
use crate::hid_profile::{HidProfile, TrackerLayout};

/// Farthest a position may be from the origin, metres (beyond it the scale or the bytes are
/// wrong).
pub const MAX_POSITION_M: f64 = 10_000.0;
/// The range a quaternion's length may have after its scale, before it is normalised (a
/// length far from 1 means a wrong scale or garbled bytes).
pub const ROTATION_NORM_RANGE: std::ops::RangeInclusive<f64> = 0.5..=2.0;

/// A report that could not be decoded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// Fewer bytes than the profile's report length (a source counts it as malformed).
    #[error("{got} bytes, shorter than the profile's {expected}-byte report")]
    Short {
        /// The profile's report length.
        expected: usize,
        /// The bytes that came.
        got: usize,
    },
    /// Another report than the pose report (a source counts it as malformed).
    #[error("report id {got}, not the profile's {expected}")]
    WrongReportId {
        /// The profile's report id.
        expected: u8,
        /// The report's first byte.
        got: u8,
    },
    /// A tracker's pose is not usable (a source counts it as non-finite).
    #[error("{role}: {reason}")]
    Refused {
        /// The tracker.
        role: TrackerRole,
        /// Why.
        reason: PoseRefused,
    },
}

/// Why a decoded pose was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PoseRefused {
    /// A position component is NaN or infinite.
    #[error("position not finite")]
    PositionNotFinite,
    /// The position is farther than [`MAX_POSITION_M`] from the origin (metres given).
    #[error("position {0:.0} m from the origin, beyond {MAX_POSITION_M} m")]
    PositionOutOfRange(f64),
    /// A quaternion component is NaN or infinite.
    #[error("rotation not finite")]
    RotationNotFinite,
    /// The quaternion's length is outside [`ROTATION_NORM_RANGE`] (zero included).
    #[error("rotation quaternion of length {0:.3}, not near 1 (wrong scale or garbled bytes)")]
    RotationNotUnit(f64),
}

impl ReportError {
    /// Whether the whole report is unusable (counted as malformed), rather than one pose in it.
    pub fn is_malformed(&self) -> bool {
        !matches!(self, ReportError::Refused { .. })
    }
}

impl HidProfile {
    /// Checks that `bytes` is the profile's report: long enough (longer is fine: the extra
    /// bytes are not read) and, for numbered reports, of its id.
    pub fn check_report(&self, bytes: &[u8]) -> Result<(), ReportError> {
        if bytes.len() < self.report_length() {
            return Err(ReportError::Short {
                expected: self.report_length(),
                got: bytes.len(),
            });
        }
        match (self.report_id(), bytes.first()) {
            (Some(expected), Some(&got)) if got != expected => {
                Err(ReportError::WrongReportId { expected, got })
            }
            _ => Ok(()),
        }
    }

    /// Every tracker's pose in a report, in our world; fails on the first pose refused (a
    /// source keeps the others: [`HidProfile::decode_tracker`]).
    pub fn parse_report(
        &self,
        bytes: &[u8],
    ) -> Result<Vec<(TrackerRole, TrackerPose)>, ReportError> {
        self.check_report(bytes)?;
        self.trackers()
            .iter()
            .map(|layout| Ok((layout.role, self.decode_tracker(layout, bytes)?)))
            .collect()
    }

    /// One tracker's pose in a report already checked ([`HidProfile::check_report`]), in our
    /// world: scaled, refused when not finite or out of range, normalised, axes converted.
    pub fn decode_tracker(
        &self,
        layout: &TrackerLayout,
        bytes: &[u8],
    ) -> Result<TrackerPose, ReportError> {
        let refused = |reason| ReportError::Refused {
            role: layout.role,
            reason,
        };
        let short = || ReportError::Short {
            expected: self.report_length(),
            got: bytes.len(),
        };
        let [px, py, pz] = read_all(&layout.position, bytes).ok_or_else(short)?;
        let [qx, qy, qz, qw] = read_all(&layout.rotation, bytes).ok_or_else(short)?;
        let pos_device = checked_position(DVec3::new(px, py, pz)).map_err(refused)?;
        let rot_device = checked_rotation([qx, qy, qz, qw]).map_err(refused)?;
        let axes = self.axes();
        Ok(TrackerPose::new(
            axes.pos_to_ours(pos_device),
            axes.rot_to_ours(rot_device).normalize(),
        ))
    }
}

/// The scaled values of `fields` in `bytes`; `None` when one lies beyond the end.
fn read_all<const N: usize>(fields: &[Field; N], bytes: &[u8]) -> Option<[f64; N]> {
    let mut values = [0.0; N];
    for (value, field) in values.iter_mut().zip(fields) {
        *value = field.read(bytes)?;
    }
    Some(values)
}

/// The position in metres, unless it is not finite or out of range.
fn checked_position(pos: DVec3) -> Result<Vec3, PoseRefused> {
    if !pos.is_finite() {
        return Err(PoseRefused::PositionNotFinite);
    }
    let distance = pos.length();
    if distance > MAX_POSITION_M {
        return Err(PoseRefused::PositionOutOfRange(distance));
    }
    Ok(pos.as_vec3())
}

/// The unit quaternion of components x, y, z, w, unless they are not finite or their length
/// is far from 1.
fn checked_rotation(xyzw: [f64; 4]) -> Result<Quat, PoseRefused> {
    if !xyzw.iter().all(|c| c.is_finite()) {
        return Err(PoseRefused::RotationNotFinite);
    }
    let norm = xyzw.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !ROTATION_NORM_RANGE.contains(&norm) {
        return Err(PoseRefused::RotationNotUnit(norm));
    }
    let [x, y, z, w] = xyzw.map(|c| (c / norm) as f32);
    Ok(Quat::from_xyzw(x, y, z, w))
}
