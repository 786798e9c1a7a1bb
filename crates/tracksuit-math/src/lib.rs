//! Skeleton math for tracksuit, on `glam` (f32, radians, metres, +Y up).
//!
//! - [`rotation`]: quaternion / rotation matrix / 6D (Zhou et al. 2019) conversions.
//! - [`Skeleton`]: joints sorted parents-first, so forward kinematics is one loop.
//! - [`Pose`]: local joint rotations plus the root translation; [`forward_kinematics`].
//! - [`RootFrame`]: the pelvis projected to the floor, yaw only (METHOD.md).
//! - [`character`]: the project's own humanoid with full hands.
//! - [`Foot`]: a foot's floor points (heel, ball, toe tip), for the floor step and its metric.
//! - [`BodyProportions`]: a body segment by segment ([`Segment`] lengths), applied to a base skeleton.
//! - [`TrunkShape`]: where the hips, shoulders and trunk joints sit per metre of height, the
//!   part of a body the trackers do not see (a mean of training bodies, applied before the lengths).
//! - [`MissingJoint`]: the one error for a joint looked up by name and not found.

pub mod character;
mod error;
mod fk;
mod foot;
mod pose;
mod proportions;
mod root_frame;
pub mod rotation;
mod skeleton;
mod trunk_shape;

pub use error::MissingJoint;
pub use fk::{JointTransform, forward_kinematics, forward_kinematics_into};
pub use foot::Foot;
pub use pose::Pose;
pub use proportions::{BodyProportions, Segment, SegmentMap};
pub use root_frame::RootFrame;
pub use skeleton::{Skeleton, SkeletonError};
pub use trunk_shape::{MAX_TRUNK_SHAPE_BYTES, TRUNK_BONES, TrunkShape, TrunkShapeError};
