//! The training-data builder behind `tracksuit dataset`.
//!
//! Motion folders in, `.npy` arrays out, which `numpy.load` (and so PyTorch) reads with no
//! custom parsing; `docs/dataset.md` describes every file. The tracker features come from
//! [`tracksuit_features::frame_features`], the same function the engine calls live, so what
//! a model is trained on is, bit for bit, what it is fed.

mod body;
mod builder;
mod calibrated_body;
mod error;
mod hands;
mod manifest;
mod options;
mod proportions;
mod stats;

pub use body::{BodyClipArrays, body_clip_arrays};
pub use builder::{DatasetInputs, DatasetSummary, build_dataset};
pub use calibrated_body::CalibratedBody;
pub use error::DatasetError;
pub use hands::{HAND_CONTEXT_FRAMES, HandClipArrays, hand_clip_arrays};
pub use options::{DatasetOptions, TrackerAugmentation};
pub use proportions::ProportionSpread;
