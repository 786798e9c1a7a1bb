//! Inverse kinematics for tracksuit, on `glam` (f32, radians, metres, +Y up).
//!
//! - [`damping`]: the knee damping of METHOD.md (eq. 4-6): [`damping_weight`],
//!   [`damped_knee_angle`], and [`KneeDamping`] to pick it in a solve.
//! - [`TwoBoneChain`]: analytic two-bone IK on world positions, with a pole direction.
//! - [`solve_limb`]: a two-bone solve applied to a [`tracksuit_math::Pose`] for a [`LimbChain`]
//!   (the character's arms and legs by name), the end optionally at a target rotation.
//! - [`lower_root_to_reach`]: the pelvis lowered (at most 3 cm) so both legs reach their ankle
//!   targets, before the foot IK.
//! - [`swing_shoulder_to_reach`]: the shoulder swung (at most 20 degrees) so an arm reaches a
//!   wrist target beyond its length, before the arm IK.
//! - [`FeetOnFloor`]: the floor step after the foot IK, no heel, ball or toe tip under y = 0.
//! - [`IkOnly`]: the paper's "IK only" baseline, the whole body from six [`LimbTargets`].
//!
//! Solving never fails and never returns NaN: bad input leaves the pose as it was.

#![warn(missing_docs)]

pub mod damping;
mod error;
mod floor;
mod ik_only;
mod limb_chain;
mod root_reach;
mod shoulder_reach;
mod solver;
mod spine;
mod targets;
mod two_bone;

pub use damping::{KneeDamping, damped_knee_angle, damping_weight};
pub use error::IkError;
pub use floor::{FeetOnFloor, keep_feet_above_floor};
pub use ik_only::{IkOnly, IkOnlyOptions};
pub use limb_chain::LimbChain;
pub use root_reach::{MAX_ROOT_DROP_M, lower_root_to_reach};
pub use shoulder_reach::{MAX_SHOULDER_SWING_RAD, swing_shoulder_to_reach};
pub use solver::{PoleHint, solve_limb, solve_limb_in_place};
pub use spine::{SpineChain, SpineOptions};
pub use targets::{JointTarget, LimbTargets};
pub use two_bone::{TwoBoneChain, TwoBoneOptions, TwoBoneSolution};
