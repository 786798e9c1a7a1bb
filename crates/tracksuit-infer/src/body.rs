//! The body model: tracker features in, a window of body poses (6D rotations) out, and
//! optionally the root (pelvis joint) of every window frame relative to the pelvis tracker.

use std::collections::BTreeMap;
use std::path::Path;

use crate::{InferError, ModelOptions, OnnxModel};

/// Name of the body model's input.
pub const BODY_INPUT_NAME: &str = "features";
/// Feature values per window (the input row size).
pub const BODY_FEATURES: usize = 900;
/// Name of the body model's output.
pub const BODY_OUTPUT_NAME: &str = "body_pose_6d";
/// Frames per output window.
pub const BODY_FRAMES: usize = 10;
/// 6D rotation values per output frame (20 joints x 6).
pub const BODY_POSE_6D: usize = 120;
/// Output values per window (`BODY_FRAMES * BODY_POSE_6D`).
pub const BODY_OUTPUT_SIZE: usize = BODY_FRAMES * BODY_POSE_6D;
/// Name of the optional second output: the root of every window frame.
pub const BODY_ROOT_OUTPUT_NAME: &str = "root_pose";
/// Root values per output frame: the pelvis joint's rotation as 6D in the frame's root frame,
/// then its position minus the pelvis tracker's in that frame (`tracksuit_features::RootPose`).
pub const BODY_ROOT_POSE: usize = 9;
/// Root values per window (`BODY_FRAMES * BODY_ROOT_POSE`).
pub const BODY_ROOT_OUTPUT_SIZE: usize = BODY_FRAMES * BODY_ROOT_POSE;

/// The body model: `features: f32[batch, 900] -> body_pose_6d: f32[batch, 10, 120]`, and, in
/// models trained with it, a second output `root_pose: f32[batch, 10, 9]`; checked at load.
pub struct BodyModel {
    model: OnnxModel,
    has_root: bool,
}

impl BodyModel {
    /// Loads and checks the model's signature (one output, or the two).
    pub fn load(path: &Path, options: &ModelOptions) -> Result<Self, InferError> {
        let model = OnnxModel::load(path, options)?;
        let pose = (BODY_OUTPUT_NAME, &[BODY_FRAMES, BODY_POSE_6D][..]);
        let root = (BODY_ROOT_OUTPUT_NAME, &[BODY_FRAMES, BODY_ROOT_POSE][..]);
        let has_root = model.outputs().len() == 2;
        let outputs = if has_root { vec![pose, root] } else { vec![pose] };
        model.signature_check_outputs(BODY_INPUT_NAME, &[BODY_FEATURES], &outputs)?;
        Ok(Self { model, has_root })
    }

    /// Whether the model predicts the root (`root_pose`); without it the root comes from the
    /// pelvis tracker.
    pub fn has_root(&self) -> bool {
        self.has_root
    }

    /// Runs `batch` windows of `BODY_FEATURES` values; returns `batch * BODY_OUTPUT_SIZE` values.
    pub fn run(&mut self, features: &[f32], batch: usize) -> Result<Vec<f32>, InferError> {
        self.model.run_f32(features, batch)
    }

    /// Like [`BodyModel::run`], writing into `body_pose_6d` (`batch * BODY_OUTPUT_SIZE` values).
    pub fn run_into(
        &mut self,
        features: &[f32],
        batch: usize,
        body_pose_6d: &mut [f32],
    ) -> Result<(), InferError> {
        self.model.run_f32_into(features, batch, body_pose_6d)
    }

    /// Like [`BodyModel::run_into`], also writing the root into `root_pose`
    /// (`batch * BODY_ROOT_OUTPUT_SIZE` values) when the model has it; returns whether it did
    /// (`root_pose` is left untouched otherwise).
    pub fn run_with_root_into(
        &mut self,
        features: &[f32],
        batch: usize,
        body_pose_6d: &mut [f32],
        root_pose: &mut [f32],
    ) -> Result<bool, InferError> {
        if self.has_root {
            self.model
                .run_f32_outputs_into(features, batch, &mut [body_pose_6d, root_pose])?;
        } else {
            self.model.run_f32_into(features, batch, body_pose_6d)?;
        }
        Ok(self.has_root)
    }

    /// The model's custom metadata.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        self.model.metadata()
    }

    /// The underlying model.
    pub fn model(&mut self) -> &mut OnnxModel {
        &mut self.model
    }
}
