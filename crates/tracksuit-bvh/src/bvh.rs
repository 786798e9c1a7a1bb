//! [`Bvh`]: a parsed BVH file (hierarchy plus motion) and per-frame local transforms.

use glam::{Quat, Vec3};

use crate::channel::Channel;
use crate::error::{BvhError, InvalidBvhKind};
use crate::joint::BvhJoint;

/// A BVH file: joint hierarchy and raw channel values of every frame.
///
/// All fields are public and nothing is cached, so a `Bvh` can be built with a struct literal
/// and edited freely; [`Bvh::validate`] checks that the fields agree with each other.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// Joints in file order; a parent always precedes its children.
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame (`Frame Time:`).
    pub frame_time_secs: f32,
    /// Number of frames (`Frames:`).
    pub frame_count: usize,
    /// `frame_count * channel_count()` values, row-major, in the file's channel order
    /// (positions in file units, rotations in degrees).
    pub values: Vec<f32>,
}

impl Bvh {
    /// Total number of channels over all joints (values per frame).
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|joint| joint.channels.len()).sum()
    }

    /// Index of `joint`'s first value within a frame, or `None` if there is no such joint.
    pub fn channel_start(&self, joint: usize) -> Option<usize> {
        if joint >= self.joints.len() {
            return None;
        }
        Some(
            self.joints
                .iter()
                .take(joint)
                .map(|j| j.channels.len())
                .sum(),
        )
    }

    /// The channel values of frame `index`, or `None` if out of range.
    pub fn frame(&self, index: usize) -> Option<&[f32]> {
        if index >= self.frame_count {
            return None;
        }
        let width = self.channel_count();
        let start = index.checked_mul(width)?;
        self.values.get(start..start.checked_add(width)?)
    }

    /// Local transform of `joint` at `frame`: `(translation, rotation)`.
    ///
    /// The translation is the joint's `OFFSET`, with each axis that has a position channel
    /// replaced by that channel's value. The rotation composes the rotation channels in file
    /// order (for `Zrotation Xrotation Yrotation`, `R = Rz * Rx * Ry`), degrees converted to
    /// radians. `None` if the frame or joint is out of range.
    pub fn local_transform(&self, frame: usize, joint: usize) -> Option<(Vec3, Quat)> {
        let values = self.frame(frame)?;
        let start = self.channel_start(joint)?;
        let joint = self.joints.get(joint)?;
        let joint_values = values.get(start..start.checked_add(joint.channels.len())?)?;
        Some(joint_local_transform(joint, joint_values))
    }

    /// Writes the local transforms of every joint at `frame` into `out` (cleared first), in
    /// joint order, in a single pass over the frame's values.
    ///
    /// Returns `false` (with `out` empty) if the frame is out of range.
    pub fn frame_local_transforms(&self, frame: usize, out: &mut Vec<(Vec3, Quat)>) -> bool {
        out.clear();
        let Some(mut rest) = self.frame(frame) else {
            return false;
        };
        out.reserve(self.joints.len());
        for joint in &self.joints {
            let Some((mine, tail)) = rest.split_at_checked(joint.channels.len()) else {
                out.clear();
                return false;
            };
            out.push(joint_local_transform(joint, mine));
            rest = tail;
        }
        true
    }

    /// Index of the first joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|joint| joint.name == name)
    }

    /// Duration covered by the frames: `frame_count * frame_time_secs`.
    pub fn duration_secs(&self) -> f32 {
        self.frame_count as f32 * self.frame_time_secs
    }

    /// Checks that parents precede children, the frame time is positive and finite,
    /// `values` holds exactly `frame_count * channel_count()` values, and all numbers are finite.
    pub fn validate(&self) -> Result<(), BvhError> {
        for (index, joint) in self.joints.iter().enumerate() {
            if let Some(parent) = joint.parent.filter(|&parent| parent >= index) {
                return Err(BvhError::Invalid(InvalidBvhKind::BadParent {
                    joint: index,
                    parent,
                }));
            }
            let end_site_finite = joint.end_site.is_none_or(|end| end.is_finite());
            if !joint.offset.is_finite() || !end_site_finite {
                let place = format!("joint `{}` OFFSET", joint.name);
                return Err(BvhError::Invalid(InvalidBvhKind::NonFinite { place }));
            }
        }
        if !(self.frame_time_secs.is_finite() && self.frame_time_secs > 0.0) {
            return Err(BvhError::Invalid(InvalidBvhKind::BadFrameTime {
                value: self.frame_time_secs,
            }));
        }
        let channel_count = self.channel_count();
        if self.frame_count.checked_mul(channel_count) != Some(self.values.len()) {
            return Err(BvhError::Invalid(InvalidBvhKind::ValueCount {
                frame_count: self.frame_count,
                channel_count,
                found: self.values.len(),
            }));
        }
        if let Some(index) = self.values.iter().position(|value| !value.is_finite()) {
            let place = format!(
                "frame {}, value {}",
                index / channel_count.max(1),
                index % channel_count.max(1)
            );
            return Err(BvhError::Invalid(InvalidBvhKind::NonFinite { place }));
        }
        Ok(())
    }
}

/// Local transform of one joint from its channel values (`values` in `joint.channels` order).
fn joint_local_transform(joint: &BvhJoint, values: &[f32]) -> (Vec3, Quat) {
    let mut translation = joint.offset;
    let mut rotation = Quat::IDENTITY;
    for (&channel, &value) in joint.channels.iter().zip(values) {
        match channel {
            Channel::Xposition => translation.x = value,
            Channel::Yposition => translation.y = value,
            Channel::Zposition => translation.z = value,
            Channel::Xrotation => rotation *= Quat::from_rotation_x(value.to_radians()),
            Channel::Yrotation => rotation *= Quat::from_rotation_y(value.to_radians()),
            Channel::Zrotation => rotation *= Quat::from_rotation_z(value.to_radians()),
        }
    }
    (translation, rotation.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use Channel::*;

    fn two_joint_bvh() -> Bvh {
        let root = BvhJoint::new(
            "root",
            None,
            Vec3::new(1.0, 2.0, 3.0),
            vec![Xposition, Zposition, Zrotation, Xrotation, Yrotation],
        );
        let child = BvhJoint::new(
            "child",
            Some(0),
            Vec3::new(0.0, 5.0, 0.0),
            vec![Yrotation, Xrotation],
        );
        Bvh {
            joints: vec![root, child],
            frame_time_secs: 1.0 / 30.0,
            frame_count: 2,
            values: vec![
                10.0, 30.0, 90.0, 0.0, 0.0, 0.0, 0.0, //
                -1.0, -3.0, 10.0, 20.0, 30.0, 40.0, 50.0,
            ],
        }
    }

    fn assert_quat_close(a: Quat, b: Quat) {
        assert!(a.dot(b).abs() > 1.0 - 1e-6, "{a:?} vs {b:?}");
    }

    #[test]
    fn position_subset_keeps_offset_for_missing_axes() {
        let bvh = two_joint_bvh();
        let (translation, _) = bvh.local_transform(1, 0).unwrap();
        assert_eq!(translation, Vec3::new(-1.0, 2.0, -3.0));
        let (child_translation, _) = bvh.local_transform(1, 1).unwrap();
        assert_eq!(child_translation, Vec3::new(0.0, 5.0, 0.0));
    }

    #[test]
    fn rotation_composes_in_file_order() {
        let bvh = two_joint_bvh();
        let (_, rotation) = bvh.local_transform(1, 0).unwrap();
        let expected = Quat::from_rotation_z(10f32.to_radians())
            * Quat::from_rotation_x(20f32.to_radians())
            * Quat::from_rotation_y(30f32.to_radians());
        assert_quat_close(rotation, expected);
        let (_, child) = bvh.local_transform(1, 1).unwrap();
        let expected =
            Quat::from_rotation_y(40f32.to_radians()) * Quat::from_rotation_x(50f32.to_radians());
        assert_quat_close(child, expected);
    }

    #[test]
    fn frame_pass_matches_single_lookups() {
        let bvh = two_joint_bvh();
        let mut out = Vec::new();
        for frame in 0..bvh.frame_count {
            assert!(bvh.frame_local_transforms(frame, &mut out));
            for (joint, &(translation, rotation)) in out.iter().enumerate() {
                let (t, r) = bvh.local_transform(frame, joint).unwrap();
                assert_eq!(translation, t);
                assert_quat_close(rotation, r);
            }
        }
        assert!(!bvh.frame_local_transforms(2, &mut out));
        assert!(out.is_empty());
    }

    #[test]
    fn out_of_range_is_none() {
        let bvh = two_joint_bvh();
        assert_eq!(bvh.channel_count(), 7);
        assert!(bvh.frame(2).is_none());
        assert!(bvh.local_transform(0, 2).is_none());
        assert!(bvh.local_transform(5, 0).is_none());
        assert_eq!(bvh.joint_index("child"), Some(1));
        assert_eq!(bvh.joint_index("nope"), None);
    }

    #[test]
    fn validate_catches_mismatches() {
        let mut bvh = two_joint_bvh();
        assert!(bvh.validate().is_ok());
        bvh.values.pop();
        assert!(matches!(
            bvh.validate(),
            Err(BvhError::Invalid(InvalidBvhKind::ValueCount { .. }))
        ));
        let mut bvh = two_joint_bvh();
        bvh.joints[0].parent = Some(1);
        assert!(matches!(
            bvh.validate(),
            Err(BvhError::Invalid(InvalidBvhKind::BadParent { .. }))
        ));
    }
}
