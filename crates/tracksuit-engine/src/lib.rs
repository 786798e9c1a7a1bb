//! The real-time engine: the per-frame loop of the paper as a library the CLI and viewer use.
//!
//! Push [`TrackerSample`](tracksuit_trackers::TrackerSample)s as they arrive (any rate, any
//! order of roles); [`Engine::poll`] returns one [`EngineFrame`] per model frame (30 fps): the
//! trackers are resampled, checked ([`TrackerGuard`]: NaN, jumps, dropouts are held or
//! posed without), turned into the 90 features of METHOD.md, pushed into the 10-frame window,
//! decoded by the body model; the frame at the chosen delay (1..10, changed smoothly) is
//! shown, the hand model adds the fingers, and the root comes from the pelvis tracker.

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
mod proportions;
mod recovery;

pub use limbs::Limbs;

pub use history::PoseHistory;

pub use calibration::{
    BodyShape, CALIBRATION_QUAT_LENGTH_RANGE, CALIBRATION_SCALE_RANGE, CALIBRATION_VERSION,
    Calibration, CalibrationError, CalibrationOptions, MAX_CALIBRATION_BYTES,
    MAX_CALIBRATION_OFFSET_M,
};
pub use calibration_engine::fit_calibration;
pub use config::EngineConfig;
pub use delay::SmoothDelay;
pub use engine::{Engine, Models, limb_targets};
pub use error::EngineError;
pub use foot_lock::FootLock;
pub use frame::{EngineFrame, EngineStats, StageTimes, TrackerStatus};
pub use guard::TrackerGuard;
pub use motion_fit::{BodyPoser, CalibrationFit, FitOptions, FitWarning, fit_calibration_with};
pub use proportions::{BodyProportions, Segment};
pub use recovery::{RECOVERY_FRAMES, Recovery};
