//! [`Bvh::from_local_transforms`]: building BVH motion from per-frame local transforms.

use glam::{Quat, Vec3};

use crate::bvh::Bvh;
use crate::channel::Channel;
use crate::error::{BvhError, InvalidBvhKind};
use crate::euler::{closest_equivalent_euler_degrees, euler_degrees_from_quat};
use crate::joint::BvhJoint;

impl Bvh {
    /// Builds a `Bvh` from a hierarchy and, per frame, one `(translation, rotation)` local
    /// transform per joint (same order as `joints`), as [`Bvh::local_transform`] returns them.
    ///
    /// - Position channels take the matching axis of the translation; translations of joints
    ///   without position channels are ignored (their `OFFSET` applies), as are axes without
    ///   a position channel.
    /// - Rotations become Euler angles in each joint's rotation-channel order via
    ///   [`euler_degrees_from_quat`], and each frame's angles are the equivalent triple closest
    ///   to the previous frame's ([`closest_equivalent_euler_degrees`]), so curves do not jump
    ///   by 360°. A joint with fewer than three rotation channels keeps only its axes' angles
    ///   (the rotation about the missing axes is lost).
    ///
    /// Errors if a frame's length differs from `joints.len()`, a value is not finite, a parent
    /// is not an earlier joint, or the frame time is not positive.
    pub fn from_local_transforms<'a, I>(
        joints: Vec<BvhJoint>,
        frame_time_secs: f32,
        frames: I,
    ) -> Result<Bvh, BvhError>
    where
        I: IntoIterator<Item = &'a [(Vec3, Quat)]>,
    {
        let mut encoders: Vec<JointEncoder> = joints.iter().map(JointEncoder::new).collect();
        let mut bvh = Bvh {
            joints,
            frame_time_secs,
            frame_count: 0,
            values: Vec::new(),
        };
        bvh.validate()?;
        for (frame, transforms) in frames.into_iter().enumerate() {
            push_frame(&mut bvh, &mut encoders, frame, transforms)?;
            bvh.frame_count += 1;
        }
        Ok(bvh)
    }
}

/// Appends one frame's channel values to `bvh.values`.
fn push_frame(
    bvh: &mut Bvh,
    encoders: &mut [JointEncoder],
    frame: usize,
    transforms: &[(Vec3, Quat)],
) -> Result<(), BvhError> {
    if transforms.len() != bvh.joints.len() {
        return Err(BvhError::Invalid(InvalidBvhKind::FrameJointCount {
            frame,
            expected: bvh.joints.len(),
            found: transforms.len(),
        }));
    }
    for ((joint, encoder), &(translation, rotation)) in
        bvh.joints.iter().zip(encoders.iter_mut()).zip(transforms)
    {
        let start = bvh.values.len();
        encoder.encode(joint, translation, rotation, &mut bvh.values);
        if bvh
            .values
            .get(start..)
            .is_some_and(|new| new.iter().any(|v| !v.is_finite()))
        {
            let joint = joint.name.clone();
            return Err(BvhError::Invalid(InvalidBvhKind::NonFiniteTransform {
                frame,
                joint,
            }));
        }
    }
    Ok(())
}

/// Per-joint state for turning transforms into channel values.
struct JointEncoder {
    /// The joint's rotation channels in file order, completed with the missing axes.
    order: Option<[Channel; 3]>,
    /// The previous frame's Euler angles, for continuity.
    previous: Option<[f32; 3]>,
}

impl JointEncoder {
    /// Encoder for `joint`'s channel layout.
    fn new(joint: &BvhJoint) -> JointEncoder {
        JointEncoder {
            order: completed_rotation_order(joint),
            previous: None,
        }
    }

    /// Appends `joint`'s channel values for one transform.
    fn encode(&mut self, joint: &BvhJoint, translation: Vec3, rotation: Quat, out: &mut Vec<f32>) {
        let angles = self.angles(rotation);
        let mut rotation_index = 0;
        for &channel in &joint.channels {
            let value = match channel {
                Channel::Xposition => translation.x,
                Channel::Yposition => translation.y,
                Channel::Zposition => translation.z,
                _ => {
                    rotation_index += 1;
                    angles.get(rotation_index - 1).copied().unwrap_or(0.0)
                }
            };
            out.push(value);
        }
    }

    /// Euler angles of `rotation` in this joint's order, continuous with the previous frame.
    fn angles(&mut self, rotation: Quat) -> [f32; 3] {
        let Some(order) = self.order else {
            return [0.0; 3];
        };
        let mut angles = euler_degrees_from_quat(rotation, order);
        if let Some(previous) = self.previous {
            angles = closest_equivalent_euler_degrees(angles, previous);
        }
        self.previous = Some(angles);
        angles
    }
}

/// The joint's rotation channels in file order followed by the axes it lacks; `None` if it
/// has no rotation channels or more than three.
fn completed_rotation_order(joint: &BvhJoint) -> Option<[Channel; 3]> {
    let mut order: Vec<Channel> = joint.rotation_channels().collect();
    if order.is_empty() || order.len() > 3 {
        return None;
    }
    for axis in 0..3 {
        let channel = Channel::rotation_about(axis);
        if !order.contains(&channel) {
            order.push(channel);
        }
    }
    order.try_into().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use Channel::*;

    fn hierarchy() -> Vec<BvhJoint> {
        vec![
            BvhJoint::new(
                "hips",
                None,
                Vec3::ZERO,
                vec![
                    Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
                ],
            ),
            BvhJoint::new(
                "spine",
                Some(0),
                Vec3::Y,
                vec![Yrotation, Xrotation, Zrotation],
            ),
            BvhJoint::new("hinge", Some(1), Vec3::Y, vec![Xrotation]),
        ]
    }

    #[test]
    fn reproduces_transforms() {
        let frames: Vec<Vec<(Vec3, Quat)>> = (0..20)
            .map(|i| {
                let t = i as f32 * 0.3;
                vec![
                    (
                        Vec3::new(t, 1.0, -t),
                        Quat::from_euler(glam::EulerRot::YXZ, t, 0.5 * t, -t),
                    ),
                    (
                        Vec3::Y,
                        Quat::from_rotation_z(t) * Quat::from_rotation_x(0.2),
                    ),
                    (Vec3::Y, Quat::from_rotation_x(t)),
                ]
            })
            .collect();
        let bvh =
            Bvh::from_local_transforms(hierarchy(), 1.0 / 30.0, frames.iter().map(Vec::as_slice))
                .unwrap();
        assert_eq!(bvh.frame_count, 20);
        assert_eq!(bvh.values.len(), 20 * 10);
        let mut out = Vec::new();
        for (index, frame) in frames.iter().enumerate() {
            assert!(bvh.frame_local_transforms(index, &mut out));
            for (&(t, q), &(t2, q2)) in frame.iter().zip(&out) {
                assert!((t - t2).length() < 1e-5);
                assert!(
                    q.dot(q2).abs() > 1.0 - 1e-6,
                    "frame {index}: {q:?} vs {q2:?}"
                );
            }
        }
    }

    #[test]
    fn keeps_angles_continuous() {
        let joints = vec![BvhJoint::new(
            "spin",
            None,
            Vec3::ZERO,
            vec![Zrotation, Xrotation, Yrotation],
        )];
        let frames: Vec<[(Vec3, Quat); 1]> = (0..100)
            .map(|i| {
                [(
                    Vec3::ZERO,
                    Quat::from_rotation_z((i as f32 * 10.0).to_radians()),
                )]
            })
            .collect();
        let bvh =
            Bvh::from_local_transforms(joints, 0.1, frames.iter().map(|f| f.as_slice())).unwrap();
        for pair in bvh.values.chunks_exact(3).collect::<Vec<_>>().windows(2) {
            let jump = (pair[1][0] - pair[0][0]).abs();
            assert!(jump < 10.5, "jump of {jump} degrees");
        }
        let last = bvh.frame(99).unwrap();
        assert!((last[0] - 990.0).abs() < 1e-2, "{last:?}");
    }

    #[test]
    fn rejects_wrong_frame_length_and_nan() {
        let short = [(Vec3::ZERO, Quat::IDENTITY)];
        let error = Bvh::from_local_transforms(hierarchy(), 0.1, [short.as_slice()]).unwrap_err();
        assert!(matches!(
            error,
            BvhError::Invalid(InvalidBvhKind::FrameJointCount { frame: 0, .. })
        ));
        let nan = [
            (Vec3::NAN, Quat::IDENTITY),
            (Vec3::ZERO, Quat::IDENTITY),
            (Vec3::ZERO, Quat::IDENTITY),
        ];
        let error = Bvh::from_local_transforms(hierarchy(), 0.1, [nan.as_slice()]).unwrap_err();
        assert!(matches!(
            error,
            BvhError::Invalid(InvalidBvhKind::NonFiniteTransform { .. })
        ));
        let error = Bvh::from_local_transforms(hierarchy(), 0.0, std::iter::empty()).unwrap_err();
        assert!(matches!(
            error,
            BvhError::Invalid(InvalidBvhKind::BadFrameTime { .. })
        ));
    }
}
