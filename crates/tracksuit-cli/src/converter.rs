//! [`Converter`]: one tracker log through the engine into an animation file, streaming.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use anyhow::{Context, Result};
use indicatif::ProgressBar;

use tracksuit_engine::{Engine, EngineStats};
use tracksuit_export::{write_animation, Animation, OutputFormat};
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerRole, TrackerSample};

use crate::interrupt;
use crate::pose_resampler::PoseResampler;

/// Tracker readings read before the engine runs what they completed.
const SAMPLES_PER_CHUNK: usize = 4096;
/// Most frames per network batch.
const FRAMES_PER_BATCH: usize = 512;
/// Input bytes per read (also how often the progress bar moves).
const READ_BUFFER_BYTES: usize = 1 << 16;

/// The user asked to stop (Ctrl-C): the file was abandoned, nothing was written.
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

/// What one conversion did.
#[derive(Debug, Clone, Default)]
pub struct FileReport {
    /// Engine (model) frames computed.
    pub model_frames: u64,
    /// Frames in the written animation.
    pub output_frames: usize,
    /// Length of the animation, seconds.
    pub duration_secs: f64,
    /// Malformed rows skipped (lenient reading only).
    pub skipped_rows: u64,
    /// What the engine repaired (dropouts, jumps, NaN...).
    pub repairs: EngineStats,
}

/// An engine and the output settings, reused for file after file.
pub struct Converter {
    engine: Engine,
    fps: f64,
    mode: ReadMode,
}

impl Converter {
    /// A converter writing animations at `fps` (checked by the caller), reading logs in `mode`.
    pub fn new(engine: Engine, fps: f64, mode: ReadMode) -> Self {
        Self { engine, fps, mode }
    }

    /// Converts the log at `input` into `output` (written whole or not at all). Input bytes
    /// read are added to `progress`.
    pub fn convert(&mut self, input: &Path, output: &Path, format: OutputFormat, progress: &ProgressBar) -> Result<FileReport> {
        self.engine.reset()?;
        let file = File::open(input).with_context(|| format!("cannot open {}", input.display()))?;
        let counted = BufReader::with_capacity(READ_BUFFER_BYTES, ProgressReader { inner: file, progress: progress.clone() });
        let mut reader = TrackerLogReader::from_reader(counted, input.display().to_string(), self.mode)?;
        let mut job = Job::new(&self.engine, self.fps)?;
        let mut chunk = Vec::with_capacity(SAMPLES_PER_CHUNK);
        loop {
            chunk.clear();
            for sample in reader.by_ref().take(SAMPLES_PER_CHUNK) {
                chunk.push(sample?);
            }
            if interrupt::requested() {
                return Err(Interrupted.into());
            }
            if chunk.is_empty() {
                break;
            }
            job.push(&mut self.engine, &chunk)?;
        }
        job.finish(&mut self.engine)?;
        anyhow::ensure!(!job.animation.is_empty(), "{} has no tracker readings", input.display());
        write_animation(output, &job.animation, format).with_context(|| format!("writing {}", output.display()))?;
        Ok(FileReport {
            model_frames: job.model_frames,
            output_frames: job.animation.len(),
            duration_secs: job.animation.len().saturating_sub(1) as f64 / self.fps,
            skipped_rows: reader.skipped_rows(),
            repairs: self.engine.stats(),
        })
    }
}

/// The state of one conversion: the animation so far and what the tail needs.
struct Job {
    animation: Animation,
    resampler: PoseResampler,
    last_samples: [Option<TrackerSample>; TrackerRole::COUNT],
    model_frames: u64,
    model_rate_hz: f64,
    delay: usize,
}

impl Job {
    fn new(engine: &Engine, fps: f64) -> Result<Self> {
        Ok(Self {
            animation: Animation::new(engine.skeleton().clone(), fps as f32)?,
            resampler: PoseResampler::new(fps),
            last_samples: [None; TrackerRole::COUNT],
            model_frames: 0,
            model_rate_hz: engine.config().model_rate_hz,
            delay: engine.delay(),
        })
    }

    fn push(&mut self, engine: &mut Engine, samples: &[TrackerSample]) -> Result<()> {
        for sample in samples {
            engine.push(sample);
            self.last_samples[sample.role.index()] = Some(*sample);
        }
        self.drain(engine)
    }

    /// Runs the frames the resampler has finished, in batches, into the animation.
    fn drain(&mut self, engine: &mut Engine) -> Result<()> {
        loop {
            let frames = engine.poll_batch(FRAMES_PER_BATCH)?;
            if frames.is_empty() {
                return Ok(());
            }
            self.model_frames += frames.len() as u64;
            for frame in frames {
                let animation = &mut self.animation;
                self.resampler.push(frame.shown_time_secs, frame.pose, |pose| animation.push(pose))?;
            }
        }
    }

    /// The end of the log: the last readings are held for `delay - 1` more model frames, so
    /// the delayed output reaches the last real frame.
    fn finish(&mut self, engine: &mut Engine) -> Result<()> {
        let period_secs = 1.0 / self.model_rate_hz;
        for k in 1..self.delay {
            for sample in self.last_samples.iter().flatten() {
                engine.push(&TrackerSample { time_secs: sample.time_secs + k as f64 * period_secs, ..*sample });
            }
        }
        engine.finish();
        self.drain(engine)
    }
}

/// A reader that adds the bytes it reads to a progress bar.
struct ProgressReader<R> {
    inner: R,
    progress: ProgressBar,
}

impl<R: Read> Read for ProgressReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.progress.inc(n as u64);
        Ok(n)
    }
}
