//! [`StepModel`]: a small deterministic body model for engine tests, no ONNX Runtime needed.

use std::sync::{Arc, Mutex};

use glam::{Quat, Vec3};
use tracksuit_engine::{EngineError, PoseModel};
use tracksuit_features::{FRAME_FEATURES, ROOT_POSE_LEN, WINDOW_FEATURES, WINDOW_FRAMES};
use tracksuit_infer::{BODY_MEASUREMENTS, BODY_OUTPUT_SIZE, BODY_POSE_6D, BODY_ROOT_OUTPUT_SIZE};
use tracksuit_math::rotation::{ROT6D_LEN, rot6d_from_quat};

/// Spine angle of window slot `s` (0 oldest): a marker of the slot shown, radians.
pub fn slot_angle_rad(slot: f32) -> f32 {
    0.05 * (slot + 1.0)
}

/// Root height above the pelvis tracker the model gives when it has a root, metres.
pub const ROOT_ABOVE_PELVIS_M: f32 = 0.1;

/// Every window slot `s`: the spine (the first body joint) turned about X by
/// [`slot_angle_rad`]`(s)`, every other body joint by a hundredth of one of that slot's
/// features (so the output follows the input, row by row); with `root`, the root
/// [`ROOT_ABOVE_PELVIS_M`] above the pelvis tracker, unturned in its root frame. Records the
/// body measurements it is told.
#[derive(Debug, Default)]
pub struct StepModel {
    pub root: bool,
    pub measurements: Arc<Mutex<Vec<[f32; BODY_MEASUREMENTS]>>>,
}

impl PoseModel for StepModel {
    fn has_root(&self) -> bool {
        self.root
    }

    fn set_body_measurements(&mut self, measurements: &[f32; BODY_MEASUREMENTS]) {
        if let Ok(mut log) = self.measurements.lock() {
            log.push(*measurements);
        }
    }

    fn run(
        &mut self,
        windows: &[f32],
        batch: usize,
        body_pose_6d: &mut [f32],
        root_pose: &mut [f32],
    ) -> Result<(), EngineError> {
        if windows.len() != batch * WINDOW_FEATURES
            || body_pose_6d.len() != batch * BODY_OUTPUT_SIZE
        {
            return Err(EngineError::Config("wrong batch size".into()));
        }
        for (window, out) in windows
            .chunks_exact(WINDOW_FEATURES)
            .zip(body_pose_6d.chunks_exact_mut(BODY_OUTPUT_SIZE))
        {
            for slot in 0..WINDOW_FRAMES {
                let features = &window[slot * FRAME_FEATURES..(slot + 1) * FRAME_FEATURES];
                let joints = &mut out[slot * BODY_POSE_6D..(slot + 1) * BODY_POSE_6D];
                for (j, rot6d) in joints.chunks_exact_mut(ROT6D_LEN).enumerate() {
                    let angle = if j == 0 {
                        slot_angle_rad(slot as f32)
                    } else {
                        0.01 * features[j % FRAME_FEATURES].clamp(-10.0, 10.0)
                    };
                    rot6d.copy_from_slice(&rot6d_from_quat(Quat::from_rotation_x(angle)));
                }
            }
        }
        if self.root {
            let mut root = [0.0; ROOT_POSE_LEN];
            root[..ROT6D_LEN].copy_from_slice(&rot6d_from_quat(Quat::IDENTITY));
            root[ROT6D_LEN..].copy_from_slice(&(Vec3::Y * ROOT_ABOVE_PELVIS_M).to_array());
            for chunk in root_pose[..batch * BODY_ROOT_OUTPUT_SIZE].chunks_exact_mut(ROOT_POSE_LEN)
            {
                chunk.copy_from_slice(&root);
            }
        }
        Ok(())
    }
}
