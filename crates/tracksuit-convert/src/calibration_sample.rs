//! [`CalibrationSample`]: the part of a tracker log a calibration looks at, read once and
//! bounded whatever the log's length: the 30 fps frames of its first minutes (the motion fit)
//! and of a T-pose time range. Both `tracksuit calibrate` and the calibrating `convert` read
//! logs through it.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::ops::Range;
use std::path::Path;

use tracksuit_trackers::{
    ReadMode, Resampler, ResamplerConfig, TrackerFrame, TrackerLogReader, TrackerRole,
    TrackerSample,
};

use tracksuit_engine::EngineError;

use crate::ConvertError;
use crate::converter::looks_like_bvh;

/// Frame rate of the calibration frames, Hz (the engine's model rate).
pub const CALIBRATION_RATE_HZ: f64 = 30.0;

/// Seconds from a log's start that a calibration from motion looks at by default: five
/// minutes, 9,000 frames (about 2 MB), whatever the log's length.
pub const DEFAULT_MOTION_SECS: f64 = 300.0;

/// Longest accepted motion window, seconds (an hour: about 25 MB of frames).
pub const MAX_MOTION_SECS: f64 = 3600.0;

/// Longest accepted T-pose range, seconds.
pub const MAX_TPOSE_SECS: f64 = 60.0;

/// Longest gap the resampler bridges by interpolation, seconds (as the engine's).
const MAX_GAP_SECS: f64 = 0.1;

/// Input bytes per read.
const READ_BUFFER_BYTES: usize = 1 << 16;

/// What to read of a log.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleOptions {
    /// Seconds from the log's first reading kept for the motion fit (at most
    /// [`MAX_MOTION_SECS`]).
    pub motion_secs: f64,
    /// The T-pose, seconds from the log's first reading (at most [`MAX_TPOSE_SECS`] long).
    pub tpose_secs: Option<Range<f64>>,
    /// Strict or lenient reading, as the converter's.
    pub mode: ReadMode,
}

impl Default for SampleOptions {
    fn default() -> Self {
        Self {
            motion_secs: DEFAULT_MOTION_SECS,
            tpose_secs: None,
            mode: ReadMode::Strict,
        }
    }
}

/// The frames of a log a calibration is made from.
#[derive(Debug, Clone, Default)]
pub struct CalibrationSample {
    /// 30 fps frames of the log's first [`SampleOptions::motion_secs`] seconds.
    pub motion: Vec<TrackerFrame>,
    /// 30 fps frames inside [`SampleOptions::tpose_secs`] (empty without one).
    pub tpose: Vec<TrackerFrame>,
    /// Time of the log's first frame, seconds (the log's own clock).
    pub start_secs: f64,
    /// Seconds from the first to the last frame read.
    pub read_secs: f64,
    /// True when the log was read to its end (so [`CalibrationSample::read_secs`] is its
    /// length); false when reading stopped after the windows asked for.
    pub whole_log: bool,
    /// Readings per role, over the part read.
    pub readings: [u64; TrackerRole::COUNT],
    /// Rows skipped (lenient reading).
    pub skipped_rows: u64,
    /// Readings the resampler dropped: non-finite, or older than their tracker's latest.
    pub dropped_readings: u64,
}

impl CalibrationSample {
    /// Reads the log at `path` as far as `options` needs. `cancelled` is asked between chunks
    /// of readings ([`ConvertError::Interrupted`]).
    pub fn read(
        path: &Path,
        options: &SampleOptions,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<Self, ConvertError> {
        let open_error = |source| ConvertError::Open {
            path: path.to_path_buf(),
            source,
        };
        let file = File::open(path).map_err(open_error)?;
        let mut input = BufReader::with_capacity(READ_BUFFER_BYTES, file);
        if looks_like_bvh(input.fill_buf().map_err(open_error)?) {
            return Err(ConvertError::MotionNotLog(path.to_path_buf()));
        }
        let mut reader =
            TrackerLogReader::from_reader(input, path.display().to_string(), options.mode)?;
        let mut sample = Self::collect(reader.by_ref(), options, cancelled)?;
        sample.skipped_rows = reader.skipped_rows();
        if sample.motion.is_empty() && sample.tpose.is_empty() {
            return Err(ConvertError::Empty(path.to_path_buf()));
        }
        Ok(sample)
    }

    /// The sample of a stream of readings (in the order a log holds them).
    pub fn collect<E>(
        samples: impl Iterator<Item = Result<TrackerSample, E>>,
        options: &SampleOptions,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<Self, ConvertError>
    where
        ConvertError: From<E>,
    {
        let mut collector = Collector::new(options)?;
        for (n, sample) in samples.enumerate() {
            if n % 4096 == 0 && cancelled() {
                return Err(ConvertError::Interrupted);
            }
            if !collector.push(&sample?) {
                return Ok(collector.finish(false));
            }
        }
        Ok(collector.finish(true))
    }

    /// Seconds a role was seen in, as a fraction of the motion frames (0 when none).
    pub fn coverage(&self, role: TrackerRole) -> f64 {
        let seen = self
            .motion
            .iter()
            .filter(|f| f.pose(role).is_some())
            .count();
        seen as f64 / self.motion.len().max(1) as f64
    }

    /// The roles never read.
    pub fn missing_roles(&self) -> Vec<TrackerRole> {
        TrackerRole::ALL
            .into_iter()
            .filter(|role| self.readings[role.index()] == 0)
            .collect()
    }
}

/// The sample being read.
struct Collector {
    resampler: Resampler,
    motion_secs: f64,
    tpose_secs: Option<Range<f64>>,
    /// Seconds after the start past which nothing more is needed.
    needed_secs: f64,
    sample: CalibrationSample,
    start_secs: Option<f64>,
    last_frame_secs: f64,
}

impl Collector {
    fn new(options: &SampleOptions) -> Result<Self, ConvertError> {
        let motion_secs = options.motion_secs.clamp(0.0, MAX_MOTION_SECS);
        let tpose_secs = options.tpose_secs.clone().map(|range| Range {
            start: range.start.max(0.0),
            end: range.end.min(range.start.max(0.0) + MAX_TPOSE_SECS),
        });
        let needed_secs = tpose_secs
            .as_ref()
            .map_or(motion_secs, |r| r.end.max(motion_secs));
        let config = ResamplerConfig::new(CALIBRATION_RATE_HZ).with_max_gap_secs(MAX_GAP_SECS);
        let resampler = Resampler::with_config(config)
            .map_err(|e| ConvertError::Engine(EngineError::Config(e.to_string())))?;
        Ok(Self {
            resampler,
            motion_secs,
            tpose_secs,
            needed_secs,
            sample: CalibrationSample::default(),
            start_secs: None,
            last_frame_secs: 0.0,
        })
    }

    /// Takes one reading; false once every window asked for is complete.
    fn push(&mut self, reading: &TrackerSample) -> bool {
        self.sample.readings[reading.role.index()] += 1;
        self.resampler.push(reading);
        self.drain()
    }

    /// Files the finished frames; false once past the windows.
    fn drain(&mut self) -> bool {
        while let Some(frame) = self.resampler.pop_frame() {
            let start = *self.start_secs.get_or_insert(frame.time_secs);
            let since_start = frame.time_secs - start;
            self.last_frame_secs = since_start;
            if since_start > self.needed_secs + 1e-9 {
                return false;
            }
            if since_start <= self.motion_secs + 1e-9 {
                self.sample.motion.push(frame);
            }
            if self
                .tpose_secs
                .as_ref()
                .is_some_and(|r| since_start >= r.start - 1e-9 && since_start <= r.end + 1e-9)
            {
                self.sample.tpose.push(frame);
            }
        }
        true
    }

    fn finish(mut self, whole_log: bool) -> CalibrationSample {
        if whole_log {
            self.resampler.finish();
            self.drain();
        }
        self.sample.start_secs = self.start_secs.unwrap_or(0.0);
        self.sample.read_secs = self.last_frame_secs.max(0.0);
        self.sample.whole_log = whole_log;
        self.sample.dropped_readings =
            self.resampler.dropped_invalid() + self.resampler.dropped_out_of_order();
        self.sample
    }
}

#[cfg(test)]
mod tests {
    use glam::{Quat, Vec3};
    use tracksuit_trackers::TrackerPose;

    use super::*;

    /// Every role at 90 Hz for `secs` seconds, starting at `t0`.
    fn readings(t0: f64, secs: f64) -> Vec<Result<TrackerSample, ConvertError>> {
        let rows = (secs * 90.0) as usize + 1;
        (0..rows)
            .flat_map(|k| {
                TrackerRole::ALL.into_iter().map(move |role| {
                    let time_secs = t0 + k as f64 / 90.0;
                    let pose = TrackerPose::new(Vec3::new(0.0, 1.0, 0.0), Quat::IDENTITY);
                    Ok(TrackerSample::new(time_secs, role, pose))
                })
            })
            .collect()
    }

    #[test]
    fn the_windows_are_cut_in_seconds_from_the_logs_start() {
        let options = SampleOptions {
            motion_secs: 2.0,
            tpose_secs: Some(1.0..1.5),
            mode: ReadMode::Strict,
        };
        let sample =
            CalibrationSample::collect(readings(100.0, 10.0).into_iter(), &options, &|| false)
                .unwrap();
        assert_eq!(sample.motion.len(), 61, "0 .. 2 s at 30 fps");
        assert_eq!(sample.tpose.len(), 16, "1 .. 1.5 s at 30 fps");
        assert!((sample.tpose[0].time_secs - 101.0).abs() < 1e-9);
        assert!(!sample.whole_log, "reading stops after the windows");
        assert!(sample.missing_roles().is_empty());
        assert_eq!(sample.coverage(TrackerRole::LeftAnkle), 1.0);
    }

    #[test]
    fn a_short_log_is_read_whole_and_says_so() {
        let options = SampleOptions::default();
        let sample =
            CalibrationSample::collect(readings(0.0, 3.0).into_iter(), &options, &|| false)
                .unwrap();
        assert!(sample.whole_log);
        assert!(
            (sample.read_secs - 3.0).abs() < 0.05,
            "{}",
            sample.read_secs
        );
        assert!(sample.tpose.is_empty());
    }

    #[test]
    fn a_missing_role_is_named_and_cancelling_stops() {
        let without_head: Vec<_> = readings(0.0, 2.0)
            .into_iter()
            .filter(|r| r.as_ref().is_ok_and(|s| s.role != TrackerRole::Head))
            .collect();
        let sample = CalibrationSample::collect(
            without_head.into_iter(),
            &SampleOptions::default(),
            &|| false,
        )
        .unwrap();
        assert_eq!(sample.missing_roles(), vec![TrackerRole::Head]);
        assert_eq!(sample.coverage(TrackerRole::Head), 0.0);
        let stopped = CalibrationSample::collect(
            readings(0.0, 2.0).into_iter(),
            &SampleOptions::default(),
            &|| true,
        );
        assert!(matches!(stopped, Err(ConvertError::Interrupted)));
    }

    #[test]
    fn a_long_tpose_range_is_capped() {
        let options = SampleOptions {
            motion_secs: 0.0,
            tpose_secs: Some(0.0..1e9),
            mode: ReadMode::Strict,
        };
        let collector = Collector::new(&options).unwrap();
        assert_eq!(collector.needed_secs, MAX_TPOSE_SECS);
    }
}
