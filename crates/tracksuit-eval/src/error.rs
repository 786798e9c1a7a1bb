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
    /// The options make no sense, or the input is unusable.
    #[error("{0}")]
    Input(String),
}
