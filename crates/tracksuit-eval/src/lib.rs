//! Evaluation of the reconstruction on motion capture (`docs/metrics.md`).
//!
//! - [`TrackerCondition`]: `exact` trackers at the joints, or `noisy` (white noise on every
//!   reading plus a per-clip rigid offset: an imperfect calibration), seeded.
//! - [`evaluate_body`]: virtual trackers of every clip through the body model, at each delay;
//!   MPJPE, geodesic MPJRE and jitter of the body joints, and the data's own jitter.
//! - [`evaluate_hands`]: the hand model against the mean-pose and flat-hand baselines.

mod body_eval;
mod condition;
mod error;
mod hand_eval;
mod mean_pose;
mod windows;

pub use body_eval::{
    BodyEvalOptions, BodyMetrics, BodyReport, DataMetrics, METHODS, evaluate_body,
};
pub use condition::TrackerCondition;
pub use error::EvalError;
pub use hand_eval::{HandMetrics, HandReport, evaluate_hands, mean_finger_pose};
pub use mean_pose::mean_pose;
pub use windows::{ModelWindows, engine_tracker_frames, model_windows, pose_from_window};
