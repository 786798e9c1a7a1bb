//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong finding the runtime, loading a model or running it.
#[derive(Debug, thiserror::Error)]
pub enum InferError {
    /// No ONNX Runtime library was found in any searched location.
    #[error(
        "ONNX Runtime library (libonnxruntime.so) not found; searched:\n{searched}\n{}",
        crate::runtime::INSTALL_HINT
    )]
    RuntimeMissing {
        /// The searched locations, one per line.
        searched: String,
    },
    /// `ORT_DYLIB_PATH` is set but does not name an existing file.
    #[error("ORT_DYLIB_PATH is set to `{}`, which is not a file; unset it, or {}", path.display(), crate::runtime::INSTALL_HINT)]
    DylibPathInvalid {
        /// The value of `ORT_DYLIB_PATH`.
        path: PathBuf,
    },
    /// The library was found but could not be loaded or initialised.
    #[error("could not load ONNX Runtime from `{}`: {message}\n{}", path.display(), crate::runtime::INSTALL_HINT)]
    RuntimeLoad {
        /// The library file that failed.
        path: PathBuf,
        /// What went wrong, as reported by `ort`.
        message: String,
    },
    /// The model file does not exist.
    #[error("model file `{}` does not exist", path.display())]
    ModelMissing {
        /// The missing file.
        path: PathBuf,
    },
    /// The file exists but ONNX Runtime could not read it as a model.
    #[error("`{}` is not a loadable ONNX model: {message}", path.display())]
    NotAModel {
        /// The file.
        path: PathBuf,
        /// ONNX Runtime's message.
        message: String,
    },
    /// The model loads but is not of a kind this crate can run (inputs, outputs, element type).
    #[error("model `{}` is not supported: {reason}", path.display())]
    UnsupportedModel {
        /// The model file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The model's input/output names or shapes are not the ones expected (e.g. for [`crate::BodyModel`]).
    #[error("model `{}` has the wrong signature: expected {expected}, found {found}", path.display())]
    WrongSignature {
        /// The model file.
        path: PathBuf,
        /// The expected signature.
        expected: String,
        /// The model's actual signature.
        found: String,
    },
    /// A buffer's length does not match what the model expects.
    #[error("{what}: expected {expected} values, got {got}")]
    ShapeMismatch {
        /// Which buffer (input, output buffer, model output, fixture).
        what: &'static str,
        /// The expected number of `f32` values.
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// A fixture file could not be read.
    #[error("could not read fixture `{}`: {source}", path.display())]
    Fixture {
        /// The fixture file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Any other error from ONNX Runtime.
    #[error("ONNX Runtime error while {context}: {source}")]
    Ort {
        /// What was being done.
        context: &'static str,
        /// The `ort` error.
        source: ort::Error,
    },
}

impl InferError {
    /// Wraps an `ort` error with what was being done.
    pub(crate) fn ort(context: &'static str) -> impl FnOnce(ort::Error) -> Self {
        move |source| Self::Ort { context, source }
    }
}
