//! [`LiveFeed`]: a live source of `tracksuit-live` (VMC over OSC, a HID device) as the viewer's
//! [`TimelineSource`]: each tick takes every reading that arrived since the last, and hands on
//! each tracker's newest pose while it is fresh (seen in the last [`FRESH_SECS`]); a tracker
//! that stops sending is left out, so the engine holds it, then marks it lost.

use std::time::{Duration, Instant};

use tracksuit_live::TrackerSource;
use tracksuit_trackers::{TrackerFrame, TrackerPose, TrackerRole};

use crate::timeline_source::{Dropouts, TimelineSource};

/// How long a tracker's newest reading stands in for it (the engine's bridging gap).
pub const FRESH_SECS: f32 = 0.1;

/// Readings taken from the source in one tick at most.
const MAX_ARRIVALS_PER_TICK: usize = 256;

/// A live source, its newest reading per tracker.
pub struct LiveFeed {
    source: Box<dyn TrackerSource>,
    name: String,
    newest: [Option<(TrackerPose, Instant)>; TrackerRole::COUNT],
    dropouts: Dropouts,
}

impl LiveFeed {
    /// Feeds the viewer from `source`.
    pub fn new(source: Box<dyn TrackerSource>) -> Self {
        Self {
            name: format!("live: {}", source.name()),
            source,
            newest: [None; TrackerRole::COUNT],
            dropouts: Dropouts::default(),
        }
    }

    /// Takes every reading waiting.
    fn drain(&mut self) {
        for _ in 0..MAX_ARRIVALS_PER_TICK {
            let Ok(Some(arrival)) = self.source.next(Duration::ZERO) else {
                return;
            };
            for sample in &arrival.samples {
                self.newest[sample.role.index()] = Some((sample.pose, arrival.received));
            }
        }
    }
}

impl TimelineSource for LiveFeed {
    fn name(&self) -> &str {
        &self.name
    }

    fn duration_secs(&self) -> f32 {
        0.0
    }

    fn frame(&mut self, stream_secs: f64, _timeline_secs: f32) -> TrackerFrame {
        self.drain();
        let mut frame = TrackerFrame::empty(stream_secs);
        for role in TrackerRole::ALL {
            let fresh = self.newest[role.index()]
                .filter(|(_, at)| at.elapsed().as_secs_f32() < FRESH_SECS)
                .map(|(pose, _)| pose);
            frame.set_pose(role, fresh);
        }
        self.dropouts.apply(frame)
    }

    fn is_live(&self) -> bool {
        true
    }

    fn dropouts(&mut self) -> &mut Dropouts {
        &mut self.dropouts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_live::{LogReplay, TrackerSource};
    use tracksuit_trackers::TrackerSample;

    /// A replay of `rows` as fast as it is read: a live source with no sockets.
    fn replay(rows: Vec<TrackerSample>) -> Box<dyn TrackerSource> {
        Box::new(LogReplay::from_rows(
            "rows".into(),
            rows.into_iter().map(Ok),
            f64::INFINITY,
        ))
    }

    #[test]
    fn the_newest_fresh_reading_of_each_tracker_is_handed_on_and_a_stale_one_left_out() {
        let head = |y: f32| {
            TrackerSample::new(
                0.0,
                TrackerRole::Head,
                TrackerPose::new(glam::Vec3::new(0.0, y, 0.0), glam::Quat::IDENTITY),
            )
        };
        let mut feed = LiveFeed::new(replay(vec![head(1.6), head(1.7)]));
        assert!(feed.is_live());
        let mut frame = feed.frame(1.0, 0.0);
        for _ in 0..3 {
            frame = feed.frame(1.0, 0.0);
        }
        let pose = frame.pose(TrackerRole::Head).expect("fresh");
        assert_eq!(pose.pos_world.y, 1.7);
        assert_eq!(frame.pose(TrackerRole::Pelvis), None);
        std::thread::sleep(Duration::from_secs_f32(FRESH_SECS + 0.05));
        assert_eq!(feed.frame(2.0, 0.0).pose(TrackerRole::Head), None);
    }
}
