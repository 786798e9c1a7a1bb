//! Session settings.

/// How to build an ONNX Runtime session for a model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelOptions {
    /// Threads used inside each operator. One is best for small per-frame models (no
    /// thread-pool wake-up tail); more helps large, bandwidth-bound models and big batches.
    pub intra_threads: usize,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self { intra_threads: 1 }
    }
}
