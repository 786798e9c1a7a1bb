//! Reading and writing BVH (Biovision hierarchy) motion files.
//!
//! A [`Bvh`] holds a joint hierarchy ([`BvhJoint`]s in file order, parents first) and the raw
//! channel values of every frame. [`parse_str`] / [`parse_bytes`] / [`read_file`] read BVH text
//! (bounded: see the `MAX_*` limits), [`to_string`] /
//! [`write_file`] write it, [`Bvh::local_transform`] turns channel values into per-joint local
//! transforms, and [`Bvh::from_local_transforms`] builds motion back from local transforms.
//!
//! Conventions: rotations are `glam` `f32` quaternions in radians; Euler angles in BVH files are
//! degrees, composed in the file's channel order (for `Zrotation Xrotation Yrotation`,
//! `R = Rz * Rx * Ry`). Positions are in the file's units.

#![warn(missing_docs)]

mod bvh;
mod channel;
mod error;
mod euler;
mod hierarchy;
mod joint;
mod limits;
mod motion;
mod motion_builder;
mod parse;
mod skeleton_motion;
mod tokens;
mod write;

pub use bvh::Bvh;
pub use channel::Channel;
pub use error::{BvhError, InvalidBvhKind, ParseErrorKind};
pub use euler::{
    closest_equivalent_euler_degrees, euler_degrees_from_quat, quat_from_euler_degrees,
};
pub use joint::BvhJoint;
pub use limits::{
    MAX_ABS_VALUE, MAX_FILE_BYTES, MAX_FRAME_TIME_SECS, MAX_FRAMES, MAX_JOINTS, MAX_TOKEN_BYTES,
    MIN_FRAME_TIME_SECS,
};
pub use parse::{parse_bytes, parse_str, read_file};
pub use skeleton_motion::CM_PER_M;
pub use write::{to_string, write_file};
