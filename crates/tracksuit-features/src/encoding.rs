//! [`PoseEncoding`]: a set of joints' local rotations as 6D vectors.

use tracksuit_math::rotation::{ROT6D_LEN, quat_from_rot6d, rot6d_from_quat};
use tracksuit_math::{MissingJoint, Pose, Skeleton, character};

/// Which joints a model reads or writes, as 6D local rotations in this order.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseEncoding {
    joints: Vec<usize>,
    names: Vec<String>,
}

impl PoseEncoding {
    /// The body model's output: every body joint of the character but the root
    /// (the root's rotation and position come from the pelvis tracker).
    pub fn body(skeleton: &Skeleton) -> Result<Self, MissingJoint> {
        Self::of(skeleton, &character::BODY_JOINTS[1..])
    }

    /// The hand model's output: the 30 finger joints.
    pub fn fingers(skeleton: &Skeleton) -> Result<Self, MissingJoint> {
        Self::of(skeleton, &character::finger_joint_names())
    }

    /// The joints called `names`, or the first name `skeleton` lacks.
    pub fn of(skeleton: &Skeleton, names: &[impl AsRef<str>]) -> Result<Self, MissingJoint> {
        let joints = character::indices_of(skeleton, names)?;
        let names = names.iter().map(|n| n.as_ref().to_string()).collect();
        Ok(Self { joints, names })
    }

    /// Joint indices, in encoding order.
    pub fn joints(&self) -> &[usize] {
        &self.joints
    }

    /// Joint names, in encoding order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Numbers per pose: 6 per joint.
    pub fn len(&self) -> usize {
        self.joints.len() * ROT6D_LEN
    }

    /// True when no joints are encoded.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Writes the joints' local rotations as 6D into `out` (length [`Self::len`]).
    pub fn encode(&self, pose: &Pose, out: &mut [f32]) {
        for (chunk, &j) in out.chunks_exact_mut(ROT6D_LEN).zip(&self.joints) {
            let q = pose.rot_local.get(j).copied().unwrap_or_default();
            chunk.copy_from_slice(&rot6d_from_quat(q));
        }
    }

    /// Sets the joints' local rotations of `pose` from 6D values (Gram-Schmidt), ignoring
    /// joints the pose lacks.
    pub fn decode(&self, values: &[f32], pose: &mut Pose) {
        for (chunk, &j) in values.chunks_exact(ROT6D_LEN).zip(&self.joints) {
            let mut r = [0.0; ROT6D_LEN];
            r.copy_from_slice(chunk);
            if let Some(slot) = pose.rot_local.get_mut(j) {
                *slot = quat_from_rot6d(&r);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    #[test]
    fn round_trips_body_and_fingers() {
        let s = character::skeleton();
        let body = PoseEncoding::body(&s).unwrap();
        let fingers = PoseEncoding::fingers(&s).unwrap();
        assert_eq!(body.len(), 120);
        assert_eq!(fingers.len(), 180);
        let mut pose = Pose::rest(s.len(), Vec3::ZERO);
        for (i, q) in pose.rot_local.iter_mut().enumerate() {
            *q = Quat::from_rotation_x(0.05 * i as f32) * Quat::from_rotation_z(-0.02 * i as f32);
        }
        let mut values = vec![0.0; body.len()];
        body.encode(&pose, &mut values);
        let mut back = Pose::rest(s.len(), Vec3::ZERO);
        body.decode(&values, &mut back);
        for &j in body.joints() {
            assert!(pose.rot_local[j].dot(back.rot_local[j]).abs() > 1.0 - 1e-6);
        }
        assert_eq!(back.rot_local[0], Quat::IDENTITY, "root untouched");
    }
}
