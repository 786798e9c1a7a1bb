//! [`TimelineSource`]: where the engine thread's tracker readings come from (the simulator, a
//! log replayed at its recorded timing, and any live source of `tracksuit-live` through
//! [`LiveFeed`](crate::LiveFeed)), and [`Dropouts`], the "drop this tracker for a moment" every
//! source offers.

use tracksuit_math::JointTransform;
use tracksuit_trackers::{TrackerFrame, TrackerRole};

use crate::simulator::SimulatorSettings;

/// A source of tracker readings on a timeline the viewer can play, pause and scrub.
pub trait TimelineSource: Send {
    /// What the panel calls it, e.g. "simulator: the embedded sample walk".
    fn name(&self) -> &str;

    /// The timeline's length, seconds.
    fn duration_secs(&self) -> f32;

    /// The readings at stream time `stream_secs` (the engine's clock, always running forward),
    /// showing the timeline at `timeline_secs`; dropped trackers left out.
    fn frame(&mut self, stream_secs: f64, timeline_secs: f32) -> TrackerFrame;

    /// The true pose at `timeline_secs`, where the source knows it (the simulator's clip).
    fn truth_at(&self, _timeline_secs: f32) -> Option<Vec<JointTransform>> {
        None
    }

    /// Whether the readings come live (no timeline: the transport controls do not apply).
    fn is_live(&self) -> bool {
        false
    }

    /// Whether the readings are simulated (the noise and offset sliders apply).
    fn simulates(&self) -> bool {
        false
    }

    /// The simulator's noise and offsets (other sources ignore them).
    fn set_simulator(&mut self, _settings: SimulatorSettings) {}

    /// The source's dropouts.
    fn dropouts(&mut self) -> &mut Dropouts;
}

/// Per tracker, the stream time until which its readings are left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dropouts {
    until_secs: [f64; TrackerRole::COUNT],
}

impl Default for Dropouts {
    fn default() -> Self {
        Self {
            until_secs: [f64::NEG_INFINITY; TrackerRole::COUNT],
        }
    }
}

impl Dropouts {
    /// Leaves `role` out from `now_secs` for `secs` seconds.
    pub fn drop_for(&mut self, role: TrackerRole, now_secs: f64, secs: f64) {
        self.until_secs[role.index()] = now_secs + secs.max(0.0);
    }

    /// Whether `role` is left out at `now_secs`.
    pub fn is_dropped(&self, role: TrackerRole, now_secs: f64) -> bool {
        now_secs < self.until_secs[role.index()]
    }

    /// `frame` without the trackers dropped at its time.
    pub fn apply(&self, mut frame: TrackerFrame) -> TrackerFrame {
        for role in TrackerRole::ALL {
            if self.is_dropped(role, frame.time_secs) {
                frame.set_pose(role, None);
            }
        }
        frame
    }
}
