//! Offline conversion: a tracker log (docs/tracker-log.md) streamed through the engine's
//! batched path ([`tracksuit_engine::Engine::poll_batch`]) into a character animation, resampled
//! to the output rate and written whole or not at all as glTF or BVH (`tracksuit-export`).
//! Memory stays flat in the length of the log apart from the animation itself. The caller's
//! cancel check is asked between chunks of readings and between network batches.

mod auto_calibration;
mod calibration_sample;
mod converter;
mod error;
mod gap_report;
mod pose_resampler;

pub use auto_calibration::{AutoCalibration, CalibrationEstimate};
pub use calibration_sample::{
    CALIBRATION_RATE_HZ, CalibrationSample, DEFAULT_MOTION_SECS, MAX_MOTION_SECS, MAX_TPOSE_SECS,
    SampleOptions,
};
pub use converter::{Converter, FileReport, MAX_OUTPUT_FRAMES};
pub use error::ConvertError;
pub use gap_report::{GAP_NOTE_SECS, GapReport};
pub use pose_resampler::PoseResampler;
