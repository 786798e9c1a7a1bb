//! Inference for tracksuit: finds the ONNX Runtime shared library at run time (no download at
//! build time), loads ONNX models through the `ort` crate and runs them on plain `f32` buffers.
//!
//! - [`Runtime`] discovers and loads `libonnxruntime.so` once per process ([`describe`] reports it).
//! - [`OnnxModel`] is a single-input model with one or more outputs and a dynamic batch axis.
//! - [`BodyModel`] and [`HandModel`] check the tracksuit model signatures at load time (the
//!   body model's second output, the root, is optional).
//! - [`fixture_check`] compares a model against its `.npy` input/output fixtures.

#![warn(missing_docs)]

mod body;
mod error;
mod fixture;
mod hand;
mod model;
mod model_path;
mod options;
mod runtime;
mod tensor_info;

pub use body::{
    BODY_FEATURES, BODY_FRAMES, BODY_INPUT_NAME, BODY_MEASUREMENTS, BODY_OUTPUT_NAME,
    BODY_OUTPUT_SIZE, BODY_POSE_6D, BODY_ROOT_OUTPUT_NAME, BODY_ROOT_OUTPUT_SIZE, BODY_ROOT_POSE,
    BodyModel,
};
pub use error::InferError;
pub use fixture::{FixtureCheck, fixture_check, fixture_check_output};
pub use hand::{HAND_CONTEXT, HAND_INPUT_NAME, HAND_OUTPUT_NAME, HAND_OUTPUT_SIZE, HandModel};
pub use model::OnnxModel;
pub use model_path::resolve_model_path;
pub use options::ModelOptions;
pub use runtime::{INSTALL_HINT, Runtime, describe, runtime_search_paths};
pub use tensor_info::TensorInfo;
