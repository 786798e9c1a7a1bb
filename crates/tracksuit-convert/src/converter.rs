//! [`Converter`]: one tracker log through the engine into an animation file, streaming.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use tracksuit_engine::{Engine, EngineStats};
use tracksuit_export::{mannequin, write_animation_with_mesh, Animation, ExportError, OutputFormat, SkinnedMesh};
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerRole, TrackerSample};

use crate::{ConvertError, PoseResampler};

/// Tracker readings read before the engine runs the frames they completed.
const SAMPLES_PER_CHUNK: usize = 4096;
/// Most frames per network batch.
const FRAMES_PER_BATCH: usize = 512;
/// Input bytes per read (also how often progress is reported).
const READ_BUFFER_BYTES: usize = 1 << 16;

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

/// An engine, the output settings and the character mesh, reused for log after log.
pub struct Converter {
    engine: Engine,
    mesh: SkinnedMesh,
    fps: f64,
    mode: ReadMode,
}

impl Converter {
    /// A converter writing animations at `fps` (finite, positive), reading logs in `mode`.
    pub fn new(engine: Engine, fps: f64, mode: ReadMode) -> Self {
        let mesh = mannequin(engine.skeleton());
        Self { engine, mesh, fps, mode }
    }

    /// Converts the log at `input` into `output` in `format` (written whole or not at all).
    /// `on_bytes` hears how many input bytes each read consumed (for a progress bar);
    /// `cancelled` is asked between chunks, and a `true` abandons the file.
    pub fn convert(
        &mut self,
        input: &Path,
        output: &Path,
        format: OutputFormat,
        on_bytes: &(dyn Fn(u64) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<FileReport, ConvertError> {
        let animation = self.animate(input, on_bytes, cancelled)?;
        let export_error = |source: ExportError| ConvertError::Export { path: output.to_path_buf(), source };
        write_animation_with_mesh(output, &animation.animation, &self.mesh, format).map_err(export_error)?;
        Ok(FileReport { output_frames: animation.animation.len(), duration_secs: animation.animation.duration_secs().into(), ..animation.report })
    }

    /// The animation of the log at `input`, in memory.
    pub fn animation(&mut self, input: &Path) -> Result<Animation, ConvertError> {
        Ok(self.animate(input, &|_| {}, &|| false)?.animation)
    }

    fn animate(&mut self, input: &Path, on_bytes: &(dyn Fn(u64) + Sync), cancelled: &(dyn Fn() -> bool + Sync)) -> Result<Animated, ConvertError> {
        self.engine.reset()?;
        let file = File::open(input).map_err(|source| ConvertError::Open { path: input.to_path_buf(), source })?;
        let counted = BufReader::with_capacity(READ_BUFFER_BYTES, CountingReader { inner: file, on_bytes });
        let mut reader = TrackerLogReader::from_reader(counted, input.display().to_string(), self.mode)?;
        let mut job = Job::new(&self.engine, self.fps).map_err(ConvertError::Animation)?;
        let mut chunk = Vec::with_capacity(SAMPLES_PER_CHUNK);
        loop {
            chunk.clear();
            for sample in reader.by_ref().take(SAMPLES_PER_CHUNK) {
                chunk.push(sample?);
            }
            if cancelled() {
                return Err(ConvertError::Interrupted);
            }
            if chunk.is_empty() {
                break;
            }
            job.push(&mut self.engine, &chunk)?;
        }
        job.finish(&mut self.engine)?;
        if job.animation.is_empty() {
            return Err(ConvertError::Empty(input.to_path_buf()));
        }
        let report = FileReport { model_frames: job.model_frames, skipped_rows: reader.skipped_rows(), repairs: self.engine.stats(), ..FileReport::default() };
        Ok(Animated { animation: job.animation, report })
    }
}

/// A log's animation and what it took.
struct Animated {
    animation: Animation,
    report: FileReport,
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
    fn new(engine: &Engine, fps: f64) -> Result<Self, ExportError> {
        Ok(Self {
            animation: Animation::new(engine.skeleton().clone(), fps as f32)?,
            resampler: PoseResampler::new(fps),
            last_samples: [None; TrackerRole::COUNT],
            model_frames: 0,
            model_rate_hz: engine.config().model_rate_hz,
            delay: engine.delay(),
        })
    }

    fn push(&mut self, engine: &mut Engine, samples: &[TrackerSample]) -> Result<(), ConvertError> {
        for sample in samples {
            engine.push(sample);
            self.last_samples[sample.role.index()] = Some(*sample);
        }
        self.drain(engine)
    }

    /// Runs the frames the resampler has finished, in batches, into the animation.
    fn drain(&mut self, engine: &mut Engine) -> Result<(), ConvertError> {
        loop {
            let frames = engine.poll_batch(FRAMES_PER_BATCH)?;
            if frames.is_empty() {
                return Ok(());
            }
            self.model_frames += frames.len() as u64;
            for frame in frames {
                let animation = &mut self.animation;
                self.resampler
                    .push(frame.shown_time_secs, frame.pose, |pose| animation.push(pose))
                    .map_err(ConvertError::Animation)?;
            }
        }
    }

    /// The end of the log: the last readings are held for `delay - 1` more model frames, so
    /// the delayed output reaches the last real frame.
    fn finish(&mut self, engine: &mut Engine) -> Result<(), ConvertError> {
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

/// A reader that reports the bytes it reads.
struct CountingReader<'a, R> {
    inner: R,
    on_bytes: &'a (dyn Fn(u64) + Sync),
}

impl<R: Read> Read for CountingReader<'_, R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        (self.on_bytes)(n as u64);
        Ok(n)
    }
}
