//! [`RootPose`]: the character's root (pelvis joint) relative to the pelvis tracker, the
//! optional second output of the body model.
//!
//! Nine numbers per frame: the pelvis joint's world rotation as 6D in the frame's
//! [`RootFrame`] (the pelvis tracker on the floor, turned by its heading), then the pelvis
//! joint's position minus the pelvis tracker's position, turned into the same frame (metres).
//! With exact trackers the offset is zero and the rotation is the tracker's own rotation in
//! its root frame; with a miscalibrated tracker the model can learn the true root instead of
//! inheriting the tracker's tilt.

use glam::{Quat, Vec3};

use tracksuit_math::RootFrame;
use tracksuit_math::rotation::{ROT6D_LEN, quat_from_rot6d, rot6d_from_quat};
use tracksuit_trackers::TrackerPose;

/// Numbers per frame of the root output: 6D rotation then the 3D offset.
pub const ROOT_POSE_LEN: usize = ROT6D_LEN + 3;

/// The pelvis joint's world pose (the character's root).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootPose {
    /// Root joint position, world, metres.
    pub pos_world: Vec3,
    /// Root joint rotation, world.
    pub rot_world: Quat,
}

impl RootPose {
    /// The root exactly where the pelvis tracker is (the models without a root output).
    pub fn from_tracker(pelvis: &TrackerPose) -> Self {
        Self {
            pos_world: pelvis.pos_world,
            rot_world: pelvis.rot_world,
        }
    }

    /// This root as the nine numbers seen from the pelvis tracker `pelvis`.
    pub fn encode(&self, pelvis: &TrackerPose) -> [f32; ROOT_POSE_LEN] {
        let frame = RootFrame::from_pelvis(pelvis.pos_world, pelvis.rot_world);
        let rot = rot6d_from_quat(frame.rotation_from_world(self.rot_world));
        let offset = frame.vector_from_world(self.pos_world - pelvis.pos_world);
        let mut out = [0.0; ROOT_POSE_LEN];
        out[..ROT6D_LEN].copy_from_slice(&rot);
        out[ROT6D_LEN..].copy_from_slice(&offset.to_array());
        out
    }

    /// The root from nine numbers (Gram-Schmidt on the 6D) seen from the pelvis tracker
    /// `pelvis`; `None` unless `values` holds exactly [`ROOT_POSE_LEN`] finite numbers.
    pub fn decode(values: &[f32], pelvis: &TrackerPose) -> Option<Self> {
        if values.len() != ROOT_POSE_LEN || !values.iter().all(|v| v.is_finite()) {
            return None;
        }
        let frame = RootFrame::from_pelvis(pelvis.pos_world, pelvis.rot_world);
        let mut r = [0.0; ROT6D_LEN];
        r.copy_from_slice(&values[..ROT6D_LEN]);
        let rot_world = frame.rotation_to_world(quat_from_rot6d(&r)).normalize();
        let offset = Vec3::from_slice(&values[ROT6D_LEN..]);
        Some(Self {
            pos_world: pelvis.pos_world + frame.rot_world() * offset,
            rot_world,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tracker() -> TrackerPose {
        TrackerPose::new(
            Vec3::new(1.5, 0.93, -2.0),
            Quat::from_rotation_y(2.2) * Quat::from_rotation_x(0.3),
        )
    }

    #[test]
    fn round_trips_through_the_tracker_frame() {
        let pelvis = tracker();
        let root = RootPose {
            pos_world: Vec3::new(1.52, 0.91, -1.97),
            rot_world: Quat::from_rotation_y(2.0) * Quat::from_rotation_z(0.1),
        };
        let values = root.encode(&pelvis);
        let back = RootPose::decode(&values, &pelvis).unwrap();
        assert!((back.pos_world - root.pos_world).length() < 1e-5);
        assert!(back.rot_world.dot(root.rot_world).abs() > 1.0 - 1e-6);
    }

    #[test]
    fn the_tracker_itself_is_a_zero_offset_and_does_not_depend_on_heading() {
        let pelvis = tracker();
        let values = RootPose::from_tracker(&pelvis).encode(&pelvis);
        assert!(values[ROT6D_LEN..].iter().all(|v| v.abs() < 1e-6));
        let turned = TrackerPose::new(
            Vec3::new(-4.0, 0.93, 3.0),
            Quat::from_rotation_y(-0.7) * Quat::from_rotation_x(0.3),
        );
        let again = RootPose::from_tracker(&turned).encode(&turned);
        for (a, b) in values.iter().zip(&again) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn refuses_wrong_lengths_and_non_finite_numbers() {
        let pelvis = tracker();
        assert!(RootPose::decode(&[0.0; 8], &pelvis).is_none());
        let mut values = RootPose::from_tracker(&pelvis).encode(&pelvis);
        values[7] = f32::NAN;
        assert!(RootPose::decode(&values, &pelvis).is_none());
    }
}
