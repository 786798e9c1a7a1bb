//! [`PoseModel`]: the body network behind the engine, as a trait, so the engine runs on the
//! ONNX [`BodyModel`] or on any other model (a small deterministic one in tests, no ONNX
//! Runtime needed).

use std::any::Any;

use tracksuit_infer::{BODY_MEASUREMENTS, BodyModel};

use crate::EngineError;

/// A body pose model: windows of tracker features in (with the measurements of the body being
/// posed), a window of body poses out, and optionally the root.
///
/// Sizes, per window (batch row): input `tracksuit_features::WINDOW_FEATURES` values (ten
/// frames of 90 features, METHOD.md); output `tracksuit_infer::BODY_OUTPUT_SIZE` values (ten
/// frames of `BODY_POSE_6D`: the body joints' 6D rotations in `PoseEncoding::body` order);
/// root `tracksuit_infer::BODY_ROOT_OUTPUT_SIZE` values (ten frames of `BODY_ROOT_POSE`,
/// `tracksuit_features::RootPose`). Each row's output must depend on that row alone (the
/// engine batches frames and expects the per-frame result).
pub trait PoseModel: Any + Send {
    /// Whether [`PoseModel::run`] writes the root; without it the engine roots the pose at the
    /// pelvis tracker.
    fn has_root(&self) -> bool;

    /// The measurements of the body being posed (`tracksuit_features::BodyMeasurements`),
    /// given before the first run and again after every new calibration.
    fn set_body_measurements(&mut self, measurements: &[f32; BODY_MEASUREMENTS]);

    /// Runs `batch` windows (`windows`) into `body_pose_6d` and, when [`PoseModel::has_root`],
    /// `root_pose` (left as it is otherwise; empty when the model has no root).
    fn run(
        &mut self,
        windows: &[f32],
        batch: usize,
        body_pose_6d: &mut [f32],
        root_pose: &mut [f32],
    ) -> Result<(), EngineError>;
}

impl PoseModel for BodyModel {
    fn has_root(&self) -> bool {
        BodyModel::has_root(self)
    }

    fn set_body_measurements(&mut self, measurements: &[f32; BODY_MEASUREMENTS]) {
        BodyModel::set_body_measurements(self, measurements);
    }

    fn run(
        &mut self,
        windows: &[f32],
        batch: usize,
        body_pose_6d: &mut [f32],
        root_pose: &mut [f32],
    ) -> Result<(), EngineError> {
        self.run_with_root_into(windows, batch, body_pose_6d, root_pose)?;
        Ok(())
    }
}
