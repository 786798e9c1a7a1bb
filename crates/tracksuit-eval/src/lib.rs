//! Evaluation of the reconstruction on motion capture (`docs/metrics.md`), through the shipped
//! engine: one pipeline.
//!
//! - [`TrackerCondition`]: `exact` trackers at the joints, or `noisy` (white noise on every
//!   reading plus a per-clip rigid offset: an imperfect calibration), seeded.
//! - [`BodyCondition`]: `given` (the engine poses the clip's own skeleton: an oracle) or
//!   `calibrated` (the character calibrated from the tracker stream, as a user's would be).
//! - [`evaluate_body`]: every clip's virtual trackers as a 90 Hz tracker stream through
//!   [`tracksuit_engine::Engine`] ([`run_engine`], batched as `tracksuit convert` drives it),
//!   per method and delay; MPJPE, geodesic MPJRE, jitter and foot skating of the body joints.
//! - [`compare_clips`]: one animation against another (`tracksuit compare`), the user's path.
//! - [`evaluate_hands`]: the hand model against the mean-pose and flat-hand baselines.

mod body_condition;
mod body_eval;
mod body_motion;
mod clip_stream;
mod compare;
mod condition;
mod engine_run;
mod error;
mod hand_eval;
mod mean_pose;

pub use body_condition::{BodyCondition, CalibrationSource};
pub use body_eval::{
    BodyEvalOptions, BodyMetrics, BodyReport, ByBody, ClipResult, ClipScore, DataMetrics,
    FitSummary, METHODS, evaluate_body,
};
pub use body_motion::{BodyJoints, BodyMotion, MotionScore};
pub use clip_stream::{ClipStream, TPOSE_SECS, clip_seed};
pub use compare::{Comparison, DEFAULT_MAX_SHIFT_FRAMES, TimeShift, compare_clips};
pub use condition::TrackerCondition;
pub use engine_run::{ShownMotion, run_engine};
pub use error::EvalError;
pub use hand_eval::{HandMetrics, HandReport, evaluate_hands, mean_finger_pose};
pub use mean_pose::mean_pose;
