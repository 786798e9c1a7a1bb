//! [`EngineError`]: why the engine could not start or run a model.

/// Why the engine could not start or run a model.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A setting is out of range.
    #[error("invalid engine setting: {0}")]
    Config(String),
    /// A model failed (missing runtime, bad file, shape mismatch).
    #[error(transparent)]
    Model(#[from] tracksuit_infer::InferError),
    /// The skeleton lacks a joint the engine needs.
    #[error(transparent)]
    MissingJoint(#[from] tracksuit_math::MissingJoint),
    /// The skeleton cannot be posed the way the engine needs (IK chains).
    #[error("unusable skeleton: {0}")]
    Skeleton(#[from] tracksuit_ik::IkError),
}
