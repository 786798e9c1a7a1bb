//! The hand model: body-pose context in, finger poses (6D rotations) out.

use std::collections::BTreeMap;
use std::path::Path;

use crate::{InferError, ModelOptions, OnnxModel};

/// Name of the hand model's input.
pub const HAND_INPUT_NAME: &str = "body_pose_6d_context";
/// Context values per row (the input row size).
pub const HAND_CONTEXT: usize = 360;
/// Name of the hand model's output.
pub const HAND_OUTPUT_NAME: &str = "finger_pose_6d";
/// Output values per row (finger 6D rotations).
pub const HAND_OUTPUT_SIZE: usize = 180;

/// The hand model: `body_pose_6d_context: f32[batch, 360] -> finger_pose_6d: f32[batch, 180]`, checked at load.
pub struct HandModel {
    model: OnnxModel,
}

impl HandModel {
    /// Loads and checks the model's signature.
    pub fn load(path: &Path, options: &ModelOptions) -> Result<Self, InferError> {
        let model = OnnxModel::load(path, options)?;
        model.signature_check(
            HAND_INPUT_NAME,
            &[HAND_CONTEXT],
            HAND_OUTPUT_NAME,
            &[HAND_OUTPUT_SIZE],
        )?;
        Ok(Self { model })
    }

    /// Runs `batch` rows of `HAND_CONTEXT` values; returns `batch * HAND_OUTPUT_SIZE` values.
    pub fn run(&mut self, context: &[f32], batch: usize) -> Result<Vec<f32>, InferError> {
        self.model.run_f32(context, batch)
    }

    /// Like [`HandModel::run`], writing into `finger_pose_6d` (`batch * HAND_OUTPUT_SIZE` values).
    pub fn run_into(
        &mut self,
        context: &[f32],
        batch: usize,
        finger_pose_6d: &mut [f32],
    ) -> Result<(), InferError> {
        self.model.run_f32_into(context, batch, finger_pose_6d)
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
