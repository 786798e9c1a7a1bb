//! [`EvalError`]: why an evaluation could not run.

/// Why an evaluation could not run.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A motion file could not be used.
    #[error(transparent)]
    Motion(#[from] tracksuit_mocap::MocapError),
    /// The model could not run.
    #[error(transparent)]
    Model(#[from] tracksuit_infer::InferError),
    /// The clip's skeleton lacks a joint the evaluation needs.
    #[error(transparent)]
    MissingJoint(#[from] tracksuit_math::MissingJoint),
    /// The engine could not be built or run.
    #[error(transparent)]
    Engine(#[from] tracksuit_engine::EngineError),
    /// A calibration could not be made or written.
    #[error(transparent)]
    Calibration(#[from] tracksuit_engine::CalibrationError),
    /// The options make no sense, or the input is unusable.
    #[error("{0}")]
    Input(String),
}
