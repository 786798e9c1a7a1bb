//! The real-time engine: the per-frame loop of the paper as a library the CLI and viewer use.
//!
//! Push [`TrackerSample`](tracksuit_trackers::TrackerSample)s as they arrive (any rate, any
//! order of roles); [`Engine::poll`] returns one [`EngineFrame`] per model frame (30 fps), or
//! [`Engine::poll_until`] every frame a clock has reached even when trackers fall silent: the
//! trackers are resampled, mapped to their joints by the [`Calibration`], checked (NaN, jumps,
//! dropouts are held, then posed without and flagged), filtered, turned into the 90 features
//! of METHOD.md, pushed into the 10-frame window, decoded by the body model (any
//! [`PoseModel`]; the ONNX one through [`Models`]); the frame at the chosen delay (1..10,
//! changed smoothly) is shown, the hand model adds the fingers, IK puts the feet and hands on
//! their trackers, and the root comes from the model or the pelvis tracker. [`Engine::finish`]
//! ends a stream (its delayed tail included); the calibration and the settings change live
//! ([`Engine::set_calibration`], [`Engine::set_config`]).

mod calibration;
mod calibration_engine;
mod calibration_lsq;
mod calibration_summary;
mod config;
mod delay;
mod engine;
mod error;
mod foot_lock;
mod frame;
mod guard;
mod history;
mod limbs;
mod motion_fit;
mod pose_model;
mod recovery;
mod running_calibration;

pub use calibration::{
    BodyShape, CALIBRATION_QUAT_LENGTH_RANGE, CALIBRATION_SCALE_RANGE, CALIBRATION_VERSION,
    Calibration, CalibrationError, CalibrationOptions, MAX_CALIBRATION_BYTES,
    MAX_CALIBRATION_OFFSET_M,
};
pub use calibration_engine::{fit_calibration, fit_calibration_unless};
pub use config::EngineConfig;
pub use engine::{Engine, Models};
pub use error::EngineError;
pub use frame::{EngineFrame, EngineStats, StageTimes, TrackerStatus, TrackerTarget};
/// The IK pass after the networks, for the per-stage benchmarks (`benches/`).
pub use limbs::Limbs;
pub use motion_fit::{
    BodyPoser, CalibrationFit, FitOptions, FitWarning, MIN_OFFSET_M, fit_calibration_with,
};
pub use pose_model::PoseModel;
pub use recovery::RECOVERY_FRAMES;
pub use running_calibration::RunningCalibration;
pub use tracksuit_math::{BodyProportions, Segment};

use delay::SmoothDelay;
use foot_lock::FootLock;
