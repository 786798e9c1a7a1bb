//! [`BodyMeasurements`]: the size of the body, the extra input of a body-aware body model.
//!
//! The trackers alone cannot tell a tracker worn 3 cm off its joint from a forearm 3 cm longer,
//! so a model trained on many bodies hedges between them. A body-aware model also reads these
//! [`BODY_MEASUREMENTS`] = 10 numbers: the rest (T-pose) positions of the head, left wrist,
//! right wrist, left ankle and right ankle joints relative to the pelvis joint in the body's
//! frontal plane (x toward the character's left, y up; metres), in tracker-role order without the
//! pelvis. Depth is left out: in a T-pose it is a few millimetres that say nothing of the body's
//! size, and a skeleton off the training set's in it would feed the network numbers it never saw.
//! They come from the skeleton being posed: the clip's (resized) one in training and evaluation,
//! the calibrated one (`Calibration::skeleton`) in the engine.

use tracksuit_math::character::tracked_rest_positions;
use tracksuit_math::{MissingJoint, Skeleton};
use tracksuit_trackers::TrackerRole;

/// Numbers of [`BodyMeasurements`].
pub const BODY_MEASUREMENTS: usize = 10;

/// The tracker roles measured, in order (the pelvis is the origin).
const MEASURED_ROLES: [TrackerRole; 5] = [
    TrackerRole::Head,
    TrackerRole::LeftWrist,
    TrackerRole::RightWrist,
    TrackerRole::LeftAnkle,
    TrackerRole::RightAnkle,
];

/// Rest positions (x, y) of the tracked joints but the pelvis, relative to the pelvis joint (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyMeasurements {
    values: [f32; BODY_MEASUREMENTS],
}

impl BodyMeasurements {
    /// The measurements of `skeleton`, or the tracked joint it lacks.
    pub fn of_skeleton(skeleton: &Skeleton) -> Result<Self, MissingJoint> {
        let rest = tracked_rest_positions(skeleton)?;
        let pelvis = rest[TrackerRole::Pelvis.index()];
        let mut values = [0.0; BODY_MEASUREMENTS];
        for (slot, role) in values.chunks_exact_mut(2).zip(MEASURED_ROLES) {
            slot.copy_from_slice(&(rest[role.index()] - pelvis).truncate().to_array());
        }
        Ok(Self { values })
    }

    /// The [`BODY_MEASUREMENTS`] numbers.
    pub fn values(&self) -> &[f32; BODY_MEASUREMENTS] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character::skeleton as character_skeleton;

    #[test]
    fn character_head_is_above_and_ankles_below_the_pelvis() {
        let m = BodyMeasurements::of_skeleton(&character_skeleton()).unwrap();
        let v = m.values();
        assert!(v[1] > 0.4, "head height above the pelvis {}", v[1]);
        assert!(
            v[2] > 0.5 && v[4] < -0.5,
            "left wrist +X, right wrist -X: {} {}",
            v[2],
            v[4]
        );
        assert!(
            v[7] < -0.7 && v[9] < -0.7,
            "ankles below the pelvis: {} {}",
            v[7],
            v[9]
        );
    }

    #[test]
    fn scale_with_the_skeleton() {
        let base = character_skeleton();
        let offsets = base.offsets_in_parent().iter().map(|o| *o * 1.1).collect();
        let tall = base.with_offsets(offsets).unwrap();
        let (a, b) = (
            BodyMeasurements::of_skeleton(&base).unwrap(),
            BodyMeasurements::of_skeleton(&tall).unwrap(),
        );
        for (x, y) in a.values().iter().zip(b.values()) {
            assert!((x * 1.1 - y).abs() < 1e-5);
        }
    }
}
