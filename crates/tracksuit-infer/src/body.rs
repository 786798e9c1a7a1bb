//! The body model: tracker features in, a window of body poses (6D rotations) out.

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

/// The body model: `features: f32[batch, 900] -> body_pose_6d: f32[batch, 10, 120]`, checked at load.
pub struct BodyModel {
    model: OnnxModel,
}

impl BodyModel {
    /// Loads and checks the model's signature.
    pub fn load(path: &Path, options: &ModelOptions) -> Result<Self, InferError> {
        let model = OnnxModel::load(path, options)?;
        model.signature_check(
            BODY_INPUT_NAME,
            &[BODY_FEATURES],
            BODY_OUTPUT_NAME,
            &[BODY_FRAMES, BODY_POSE_6D],
        )?;
        Ok(Self { model })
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

    /// The model's custom metadata.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        self.model.metadata()
    }

    /// The underlying model.
    pub fn model(&mut self) -> &mut OnnxModel {
        &mut self.model
    }
}
