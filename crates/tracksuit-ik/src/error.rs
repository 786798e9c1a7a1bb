//! [`IkError`]: what can go wrong when binding a solver to a skeleton.

/// Errors from building limb chains and solvers on a skeleton.
///
/// Solving itself never fails: bad targets give a finite pose (the input one, unchanged).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// A joint the solver needs is not in the skeleton.
    #[error(transparent)]
    MissingJoint(#[from] tracksuit_math::MissingJoint),
    /// A joint index does not exist in the skeleton.
    #[error("joint index {index} is out of range for a skeleton of {len} joints")]
    JointOutOfRange {
        /// The offending index.
        index: usize,
        /// Number of joints of the skeleton.
        len: usize,
    },
    /// Two joints that must form a chain do not: `descendant` is not below `ancestor`.
    #[error("joint `{descendant}` is not below joint `{ancestor}`")]
    NotAChain {
        /// The joint that should be the ancestor.
        ancestor: String,
        /// The joint that should be below it.
        descendant: String,
    },
    /// The neutral pose has a non-finite rotation or root position.
    #[error("the neutral pose is not finite")]
    NonFiniteNeutral,
}
