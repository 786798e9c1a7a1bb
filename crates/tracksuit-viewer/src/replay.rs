//! [`Replay`]: a tracker log (docs/tracker-log.md) played back at its recorded timing: read
//! whole (at most [`MAX_REPLAY_SECS`]) and resampled to 90 Hz frames, then shown at any point of
//! its timeline, restamped to the engine's clock.

use std::path::Path;

use anyhow::{Context, Result, bail};
use tracksuit_trackers::{ReadMode, Resampler, TrackerFrame, TrackerLogReader};

use crate::timeline_source::{Dropouts, TimelineSource};

/// Longest stretch of a log the viewer replays (the first half hour), seconds.
pub const MAX_REPLAY_SECS: f64 = 1800.0;

/// The replay's frame rate (the simulator's too).
const REPLAY_RATE_HZ: f64 = 90.0;

/// A log's frames on a timeline from 0.
pub struct Replay {
    name: String,
    frames: Vec<TrackerFrame>,
    dropouts: Dropouts,
}

impl Replay {
    /// Reads the log at `path` (strictly: a malformed row is an error with its line number);
    /// a log longer than [`MAX_REPLAY_SECS`] is cut there, with a warning.
    pub fn load(path: &Path) -> Result<Self> {
        let shown = tracksuit_fs::escape::escaped(&path.display().to_string());
        let reader =
            TrackerLogReader::open(path, ReadMode::Strict).with_context(|| shown.clone())?;
        let mut resampler = Resampler::new(REPLAY_RATE_HZ)?;
        let mut first = None;
        for sample in reader {
            let sample = sample.with_context(|| shown.clone())?;
            let start = *first.get_or_insert(sample.time_secs);
            if sample.time_secs - start > MAX_REPLAY_SECS {
                tracing::warn!("{shown}: replaying its first {MAX_REPLAY_SECS} s only");
                break;
            }
            resampler.push(&sample);
        }
        resampler.finish();
        let mut frames: Vec<TrackerFrame> = resampler.drain_frames().collect();
        let Some(start) = frames.first().map(|f| f.time_secs) else {
            bail!("{shown}: no tracker readings to replay");
        };
        for frame in &mut frames {
            frame.time_secs -= start;
        }
        Ok(Self {
            name: format!("replay: {shown}"),
            frames,
            dropouts: Dropouts::default(),
        })
    }
}

impl TimelineSource for Replay {
    fn name(&self) -> &str {
        &self.name
    }

    fn duration_secs(&self) -> f32 {
        self.frames.last().map_or(0.0, |f| f.time_secs as f32)
    }

    fn frame(&mut self, stream_secs: f64, timeline_secs: f32) -> TrackerFrame {
        let last = self.frames.len().saturating_sub(1);
        let index =
            ((f64::from(timeline_secs) * REPLAY_RATE_HZ).round().max(0.0) as usize).min(last);
        let mut frame = self
            .frames
            .get(index)
            .copied()
            .unwrap_or(TrackerFrame::empty(0.0));
        frame.time_secs = stream_secs;
        self.dropouts.apply(frame)
    }

    fn dropouts(&mut self) -> &mut Dropouts {
        &mut self.dropouts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_trackers::TrackerRole;

    fn sample_log() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../assets/samples/procedural_walk_trackers.csv")
    }

    #[test]
    fn the_sample_log_replays_on_the_engines_clock_and_bad_logs_are_named() {
        let mut replay = Replay::load(&sample_log()).unwrap();
        assert!(
            (replay.duration_secs() - 8.1).abs() < 0.3,
            "{}",
            replay.duration_secs()
        );
        let a = replay.frame(100.0, 1.0);
        assert_eq!(a.time_secs, 100.0);
        assert!(TrackerRole::ALL.iter().all(|r| a.pose(*r).is_some()));
        let b = replay.frame(100.5, 1.0);
        assert_eq!(
            a.pose(TrackerRole::Head),
            b.pose(TrackerRole::Head),
            "same timeline time"
        );
        let end = replay.frame(101.0, 1e9);
        assert!(end.pose(TrackerRole::Pelvis).is_some(), "held at the end");
        replay
            .dropouts()
            .drop_for(TrackerRole::LeftAnkle, 101.0, 1.0);
        assert!(
            replay
                .frame(101.5, 2.0)
                .pose(TrackerRole::LeftAnkle)
                .is_none()
        );

        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, "not a tracker log\n").unwrap();
        let message = format!("{:#}", Replay::load(&bad).err().unwrap());
        assert!(message.contains("bad.csv"), "{message}");
    }
}
