//! The body model: tracker features in, a window of body poses (6D rotations) out, and
//! optionally the root (pelvis joint) of every window frame relative to the pelvis tracker.

use std::collections::BTreeMap;
use std::path::Path;

use crate::{InferError, ModelOptions, OnnxModel};

/// Name of the body model's input.
pub const BODY_INPUT_NAME: &str = "features";
/// Feature values per window (the input row size of a model that does not read the body).
pub const BODY_FEATURES: usize = 900;
/// Body measurements a body-aware model reads after each window's features
/// (`tracksuit_features::BodyMeasurements`; its input row is `BODY_FEATURES + BODY_MEASUREMENTS`).
pub const BODY_MEASUREMENTS: usize = 10;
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
///
/// A *body-aware* model's input rows are `910` wide: the window's 900 features, then the
/// [`BODY_MEASUREMENTS`] of the body being posed. Callers always pass 900-value windows; the
/// model appends the measurements given to [`BodyModel::set_body_measurements`].
pub struct BodyModel {
    model: OnnxModel,
    has_root: bool,
    /// The body measurements a body-aware model appends to every row (`None` until given).
    measurements: Option<[f32; BODY_MEASUREMENTS]>,
    reads_body: bool,
    /// Rows of features and measurements (body-aware models only; grown to the largest batch).
    rows: Vec<f32>,
}

impl BodyModel {
    /// Loads and checks the model's signature (one output, or the two).
    pub fn load(path: &Path, options: &ModelOptions) -> Result<Self, InferError> {
        let model = OnnxModel::load(path, options)?;
        let pose = (BODY_OUTPUT_NAME, &[BODY_FRAMES, BODY_POSE_6D][..]);
        let root = (BODY_ROOT_OUTPUT_NAME, &[BODY_FRAMES, BODY_ROOT_POSE][..]);
        let has_root = model.outputs().len() == 2;
        let outputs = if has_root {
            vec![pose, root]
        } else {
            vec![pose]
        };
        let body_aware = BODY_FEATURES + BODY_MEASUREMENTS;
        let reads_body = model.inputs().first().and_then(|i| i.row_size()) == Some(body_aware);
        model.signature_check_outputs(
            BODY_INPUT_NAME,
            &[if reads_body {
                body_aware
            } else {
                BODY_FEATURES
            }],
            &outputs,
        )?;
        Ok(Self {
            model,
            has_root,
            measurements: None,
            reads_body,
            rows: Vec::new(),
        })
    }

    /// Whether the model reads the body measurements after each window.
    pub fn reads_body(&self) -> bool {
        self.reads_body
    }

    /// The measurements of the body being posed (`tracksuit_features::BodyMeasurements`), appended
    /// to every window of a body-aware model; kept but unused by the others.
    pub fn set_body_measurements(&mut self, measurements: &[f32; BODY_MEASUREMENTS]) {
        self.measurements = Some(*measurements);
    }

    /// Whether the model predicts the root (`root_pose`); without it the root comes from the
    /// pelvis tracker.
    pub fn has_root(&self) -> bool {
        self.has_root
    }

    /// Runs `batch` windows of `BODY_FEATURES` values; returns `batch * BODY_OUTPUT_SIZE` values.
    pub fn run(&mut self, features: &[f32], batch: usize) -> Result<Vec<f32>, InferError> {
        // Check the input before allocating an output sized from the caller's batch.
        windows_check(features, batch)?;
        let mut out = vec![0.0; batch.saturating_mul(BODY_OUTPUT_SIZE)];
        self.run_into(features, batch, &mut out)?;
        Ok(out)
    }

    /// Like [`BodyModel::run`], writing into `body_pose_6d` (`batch * BODY_OUTPUT_SIZE` values).
    pub fn run_into(
        &mut self,
        features: &[f32],
        batch: usize,
        body_pose_6d: &mut [f32],
    ) -> Result<(), InferError> {
        self.run_rows(features, batch, &mut [body_pose_6d])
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
            self.run_rows(features, batch, &mut [body_pose_6d, root_pose])?;
        } else {
            self.run_rows(features, batch, &mut [body_pose_6d])?;
        }
        Ok(self.has_root)
    }

    /// Runs `batch` windows into `outs`: `features` as they are, or for a body-aware model each
    /// window followed by the body measurements.
    fn run_rows(
        &mut self,
        features: &[f32],
        batch: usize,
        outs: &mut [&mut [f32]],
    ) -> Result<(), InferError> {
        if !self.reads_body {
            return self.model.run_f32_outputs_into(features, batch, outs);
        }
        let measurements = self.measurements.ok_or_else(|| InferError::UnsupportedModel {
            path: self.model.path().to_path_buf(),
            reason: "the model reads the body measurements, and none were given (BodyModel::set_body_measurements)".into(),
        })?;
        windows_check(features, batch)?;
        self.rows.clear();
        for window in features.chunks_exact(BODY_FEATURES) {
            self.rows.extend_from_slice(window);
            self.rows.extend_from_slice(&measurements);
        }
        self.model.run_f32_outputs_into(&self.rows, batch, outs)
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

/// `features` holds `batch` windows of [`BODY_FEATURES`] values.
fn windows_check(features: &[f32], batch: usize) -> Result<(), InferError> {
    let expected = batch.saturating_mul(BODY_FEATURES);
    if features.len() == expected {
        Ok(())
    } else {
        Err(InferError::ShapeMismatch {
            what: "input",
            expected,
            got: features.len(),
        })
    }
}
