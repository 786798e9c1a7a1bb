//! The numbers the models see and produce, in one place for training and the engine.
//!
//! - [`frame_features`]: 15 numbers per tracker (position, 6D rotation, linear and angular
//!   velocity, all in the root frame), 6 trackers: [`FRAME_FEATURES`] = 90 (eq. 1 of the paper).
//! - [`FeatureWindow`]: the last [`WINDOW_FRAMES`] = 10 frames of features, oldest first.
//! - [`PoseEncoding`]: local joint rotations as 6D vectors, for the body model's targets
//!   (every body joint but the root) and the hand model's (every finger joint).
//! - [`RootPose`]: the root joint relative to the pelvis tracker, [`ROOT_POSE_LEN`] = 9
//!   numbers a frame, the body model's optional second output.
//! - [`BodyMeasurements`]: the body's size, [`BODY_MEASUREMENTS`] = 10 numbers, the extra input
//!   of a body-aware body model.

mod encoding;
mod frame;
mod measurements;
mod root;
mod window;

pub use encoding::PoseEncoding;
pub use frame::{FEATURES_PER_TRACKER, FRAME_FEATURES, frame_features};
pub use measurements::{BODY_MEASUREMENTS, BodyMeasurements};
pub use root::{ROOT_POSE_LEN, RootPose};
pub use window::{FeatureWindow, WINDOW_FEATURES, WINDOW_FRAMES};
