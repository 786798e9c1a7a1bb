//! [`EngineFrame`]: what the engine returns each model frame.

use tracksuit_math::{JointTransform, Pose};
use tracksuit_trackers::{TrackerPose, TrackerRole};

/// How a tracker was used this frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrackerStatus {
    /// A fresh, plausible reading.
    #[default]
    Ok,
    /// No usable reading (missing, non-finite or an implausible jump): its last good pose is
    /// held, carried along with the pelvis.
    Held,
    /// Gone for longer than the hold time, or never seen: posed from the last hold (or the
    /// character's rest pose) and flagged.
    Lost,
}

/// A joint pose the pose was solved for, and how its tracker was used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerTarget {
    /// The joint's pose in the world under its tracker: the reading through the calibration,
    /// the guard (held when the tracker was not usable) and the filter; an ankle as the foot
    /// lock held it while planted.
    pub pose_world: TrackerPose,
    /// How the tracker's reading was used.
    pub status: TrackerStatus,
}

/// Counts of what the engine had to repair, since it started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EngineStats {
    /// Model frames produced.
    pub frames: u64,
    /// Samples the resampler dropped for going back in time.
    pub out_of_order_samples: u64,
    /// Samples the resampler dropped for NaN or infinite values.
    pub invalid_samples: u64,
    /// Tracker readings missing from a frame.
    pub missing_readings: u64,
    /// Readings rejected as implausible jumps.
    pub rejected_jumps: u64,
    /// Times a tracker that jumped was accepted at its new place after the hold time.
    pub relocks: u64,
    /// Frames the clock ([`Engine::poll_until`](crate::Engine::poll_until)) left behind: it
    /// ran more than a second ahead of the frames, and the backlog was dropped.
    pub skipped_frames: u64,
}

/// Time spent in each stage of one frame, microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// Calibration, tracker guard and the 90 features.
    pub features_us: f32,
    /// The body model (window copy and inference).
    pub body_us: f32,
    /// The hand model.
    pub hands_us: f32,
    /// The IK pass (or the whole IK-only solve).
    pub ik_us: f32,
    /// Forward kinematics of the output pose.
    pub fk_us: f32,
    /// The whole frame.
    pub frame_us: f32,
}

/// One output frame.
#[derive(Debug, Clone)]
pub struct EngineFrame {
    /// Time of the newest tracker frame, seconds.
    pub time_secs: f64,
    /// Time the shown pose belongs to (newest minus the delay), seconds.
    pub shown_time_secs: f64,
    /// The delay in effect (fractional while it changes).
    pub delay: f32,
    /// The full character pose (body and fingers).
    pub pose: Pose,
    /// World transform of every joint.
    pub joints_world: Vec<JointTransform>,
    /// How each tracker was used in the newest frame, in [`TrackerRole::ALL`] order.
    pub trackers: [TrackerStatus; TrackerRole::COUNT],
    /// The six joint targets at the shown time, in [`TrackerRole::ALL`] order: what the
    /// network's input and the IK aimed at (each with its status at that time).
    pub targets: [TrackerTarget; TrackerRole::COUNT],
    /// Whether each foot (left, right) is planted this frame: the foot lock holds it where it
    /// touched down (always false with the foot lock or foot IK off).
    pub feet_planted: [bool; 2],
    /// Repair counts so far.
    pub stats: EngineStats,
    /// Time spent in each stage.
    pub times: StageTimes,
}
