//! Offline conversion: a tracker log (docs/tracker-log.md) streamed through the engine's
//! batched path ([`tracksuit_engine::Engine::poll_batch`]) into a character animation, resampled
//! to the output rate and written whole or not at all as glTF or BVH (`tracksuit-export`).
//! Memory stays flat in the length of the log apart from the animation itself.

mod converter;
mod error;
mod pose_resampler;

pub use converter::{Converter, FileReport};
pub use error::ConvertError;
pub use pose_resampler::PoseResampler;
