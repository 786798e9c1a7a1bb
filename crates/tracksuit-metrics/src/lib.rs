//! Motion reconstruction metrics (`docs/metrics.md`), one implementation for the training
//! reports and the engine's evaluation.
//!
//! Every function takes whole sequences of per-joint world transforms (from
//! [`tracksuit_math::forward_kinematics`]) or local rotations, and a list of joint indices to
//! average over, and returns the mean over frames and joints.
//!
//! - [`mpjpe_cm`]: mean per-joint position error, centimetres.
//! - [`mpjre_deg`]: mean per-joint rotation error, the **geodesic** angle of the local rotation
//!   error, degrees.
//! - [`jitter`]: mean jerk (third time derivative of joint positions), 10^2 m/s^3.
//! - [`foot_skating`]: FS1 and FS2 of the paper's eq. 7, cm per frame.
//! - [`floor_contact`]: the lowest foot point (heel, ball, toe tip) per frame against the floor
//!   at y = 0: frames through it, the worst depth, the sole height of planted feet.

mod errors;
mod feet;
mod floor;
mod jitter;

pub use errors::{mpjpe_cm, mpjre_deg, relative_position_error_cm};
pub use feet::{
    CONTACT_HEIGHT_M, CONTACT_SPEED_M_PER_FRAME, FS_HEIGHT_M, FootSkating, foot_skating,
};
pub use floor::{
    FLOOR_TOLERANCE_M, FloorContact, PLANTED_HEIGHT_M, PLANTED_SPEED_M_PER_S, floor_contact,
    lowest_foot_point_m,
};
pub use jitter::jitter;
