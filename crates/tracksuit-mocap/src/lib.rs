//! Motion capture for tracksuit.
//!
//! - [`SourceRig`]: how a dataset's skeleton maps onto the character (joint names and the
//!   rest alignment of its joint frames), with presets for Bandai Namco, Mixamo and our own files.
//! - [`Retargeter`]: BVH motion to a [`Clip`] on the character skeleton, through world space.
//! - [`Clip`]: a character motion at a frame rate, resampled on demand.
//! - [`virtual_trackers`]: the six trackers of METHOD.md from any clip.
//! - [`load_clip`] / [`save_clip`]: BVH files in and out.

mod clip;
mod data_dir;
mod error;
mod files;
mod retarget;
mod rig;
pub mod tpose;
pub mod virtual_trackers;

pub use clip::Clip;
pub use data_dir::{bvh_files, shared_data_dir};
pub use error::MocapError;
pub use files::{clip_from_bvh, clip_to_bvh, load_clip, save_clip};
pub use retarget::{Retargeter, source_transforms_world};
pub use rig::{RigKind, SourceRig};
