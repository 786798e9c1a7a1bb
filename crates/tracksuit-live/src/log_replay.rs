//! [`LogReplay`]: a tracker log (docs/tracker-log.md; one a live session recorded, with its
//! arrival times) streamed as a live source at its recorded timing, or `speed` times faster
//! (infinitely fast for tests and soaks). Rows with the same time arrive together, as the
//! packet that brought them did. Read as it plays: a log of any length takes constant memory.

use std::path::Path;
use std::time::{Duration, Instant};

use tracksuit_fs::escape::escaped;
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerSample};

use crate::{Arrival, LiveError, SourceStats, TrackerSource};

/// Rows one arrival holds at most (a recorded packet has six).
const MAX_ROWS_PER_ARRIVAL: usize = 64;

/// A tracker log played back as a live source.
pub struct LogReplay {
    name: String,
    rows:
        Box<dyn Iterator<Item = Result<TrackerSample, tracksuit_trackers::TrackerLogError>> + Send>,
    /// The first row not yet handed on.
    pending: Option<TrackerSample>,
    speed: f64,
    /// Wall time and log time of the first row.
    start: Option<(Instant, f64)>,
    /// Log time of the newest row handed on.
    newest_secs: f64,
    finished: bool,
    stats: SourceStats,
}

impl LogReplay {
    /// Opens the log at `path` for replay at `speed` times its recorded timing (1: as
    /// recorded; `f64::INFINITY`: as fast as the engine takes it). Rows are read strictly: a
    /// malformed row ends the replay with its line number.
    pub fn open(path: &Path, speed: f64) -> Result<Self, LiveError> {
        if speed.is_nan() || speed <= 0.0 {
            return Err(LiveError::Config(format!(
                "replay speed {speed}: must be more than 0"
            )));
        }
        let reader = TrackerLogReader::open(path, ReadMode::Strict)?;
        Ok(Self::from_rows(
            format!("replay of {}", escaped(&path.display().to_string())),
            reader,
            speed,
        ))
    }

    /// A replay of any rows (e.g. made in memory), named `name`.
    pub fn from_rows(
        name: String,
        rows: impl Iterator<Item = Result<TrackerSample, tracksuit_trackers::TrackerLogError>>
        + Send
        + 'static,
        speed: f64,
    ) -> Self {
        Self {
            name,
            rows: Box::new(rows),
            pending: None,
            speed,
            start: None,
            newest_secs: 0.0,
            finished: false,
            stats: SourceStats::default(),
        }
    }

    /// The next row, read if none is pending; `None` at the end.
    fn peek(&mut self) -> Result<Option<TrackerSample>, LiveError> {
        if self.pending.is_none() && !self.finished {
            match self.rows.next() {
                Some(row) => self.pending = Some(row?),
                None => self.finished = true,
            }
        }
        Ok(self.pending)
    }

    /// When the row at log time `time_secs` is due, on the wall clock.
    fn due(&self, time_secs: f64) -> Option<Instant> {
        let (wall, log) = self.start?;
        let wait = (time_secs - log) / self.speed;
        (wait.is_finite() && wait > 0.0).then(|| wall + Duration::from_secs_f64(wait.min(1e9)))
    }
}

impl TrackerSource for LogReplay {
    fn name(&self) -> &str {
        &self.name
    }

    fn next(&mut self, timeout: Duration) -> Result<Option<Arrival>, LiveError> {
        let Some(first) = self.peek()? else {
            return Ok(None);
        };
        self.start.get_or_insert((Instant::now(), first.time_secs));
        if let Some(due) = self.due(first.time_secs) {
            let now = Instant::now();
            if due > now + timeout {
                std::thread::sleep(timeout);
                return Ok(None);
            }
            std::thread::sleep(due.saturating_duration_since(now));
        }
        let mut samples = Vec::with_capacity(TRACKERS_HINT);
        while let Some(row) = self.peek()? {
            if row.time_secs != first.time_secs || samples.len() == MAX_ROWS_PER_ARRIVAL {
                break;
            }
            samples.push(row);
            self.pending = None;
        }
        self.newest_secs = first.time_secs;
        self.stats.packets += 1;
        self.stats.readings += samples.len() as u64;
        Ok(Some(Arrival {
            received: Instant::now(),
            samples,
        }))
    }

    fn now_secs(&self) -> f64 {
        match self.start {
            Some((wall, log)) if self.speed.is_finite() => {
                (log + wall.elapsed().as_secs_f64() * self.speed).max(self.newest_secs)
            }
            _ => self.newest_secs,
        }
    }

    fn is_finished(&self) -> bool {
        self.finished && self.pending.is_none()
    }

    fn stats(&self) -> SourceStats {
        self.stats
    }
}

/// Rows a typical arrival holds (one per tracker).
const TRACKERS_HINT: usize = tracksuit_trackers::TrackerRole::COUNT;

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_trackers::{TrackerPose, TrackerRole};

    /// `moments` moments 10 ms apart, two trackers each.
    fn rows(moments: usize) -> Vec<Result<TrackerSample, tracksuit_trackers::TrackerLogError>> {
        (0..moments)
            .flat_map(|k| {
                let t = 5.0 + 0.01 * k as f64;
                [TrackerRole::Head, TrackerRole::Pelvis]
                    .map(|r| Ok(TrackerSample::new(t, r, TrackerPose::IDENTITY)))
            })
            .collect()
    }

    #[test]
    fn rows_of_one_moment_arrive_together_at_the_recorded_timing_scaled() {
        let mut replay = LogReplay::from_rows("test".into(), rows(21).into_iter(), 2.0);
        let started = Instant::now();
        let mut arrivals = Vec::new();
        while !replay.is_finished() {
            if let Some(a) = replay.next(Duration::from_millis(50)).unwrap() {
                arrivals.push((a.samples.len(), a.samples[0].time_secs, replay.now_secs()));
            }
        }
        let took = started.elapsed().as_secs_f64();
        assert_eq!(arrivals.len(), 21);
        assert!(arrivals.iter().all(|(n, _, _)| *n == 2));
        // 0.2 s of log at twice its speed: about 0.1 s.
        assert!((0.09..0.5).contains(&took), "took {took} s");
        // The clock is the log's: each arrival's rows are not ahead of it.
        assert!(arrivals.iter().all(|(_, t, now)| t <= now));
        assert_eq!(replay.stats().readings, 42);
    }

    #[test]
    fn a_bad_row_ends_the_replay_with_its_error_and_a_bad_speed_is_refused() {
        let mut bad = rows(2);
        bad.push(Err(tracksuit_trackers::TrackerLogError::NonFiniteSample {
            target: "x".into(),
            role: TrackerRole::Head,
            time_secs: f64::NAN,
        }));
        let mut replay = LogReplay::from_rows("test".into(), bad.into_iter(), f64::INFINITY);
        assert!(replay.next(Duration::ZERO).unwrap().is_some());
        assert!(replay.next(Duration::ZERO).is_err());
        let dir = tempfile::tempdir().unwrap();
        for speed in [0.0, -1.0, f64::NAN] {
            assert!(LogReplay::open(&dir.path().join("x.csv"), speed).is_err());
        }
    }
}
