//! [`Converter`]: one tracker log through the engine into an animation file, streaming.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use tracksuit_engine::{Calibration, Engine, EngineStats};
use tracksuit_export::{
    Animation, ExportError, OutputFormat, SkinnedMesh, mannequin, write_animation_with_mesh,
};
use tracksuit_trackers::{ReadMode, TrackerLogReader, TrackerSample};

use crate::{ConvertError, GapReport, PoseResampler};

/// Tracker readings read before the engine runs the frames they completed.
const SAMPLES_PER_CHUNK: usize = 4096;
/// Most frames per network batch.
const FRAMES_PER_BATCH: usize = 512;
/// Input bytes per read (also how often progress is reported).
const READ_BUFFER_BYTES: usize = 1 << 16;
/// Most frames of one animation (about 2 GB in memory; 18.5 hours at 30 fps): a safety net
/// behind the readers' bounds on a log's time span, so a wild timestamp cannot fill memory.
pub const MAX_OUTPUT_FRAMES: usize = 2_000_000;

/// What one conversion did.
#[derive(Debug, Clone, Default)]
pub struct FileReport {
    /// Engine (model) frames computed, [`FileReport::tail_frames`] included.
    pub model_frames: u64,
    /// Of those, the frames after the log's end: the engine holds its last readings for
    /// `delay - 1` frames ([`Engine::finish`]), so the delayed output reaches the log's last
    /// moment.
    pub tail_frames: u64,
    /// The engine's (model's) frame rate, Hz.
    pub model_rate_hz: f64,
    /// Frames in the written animation.
    pub output_frames: usize,
    /// Length of the animation, seconds.
    pub duration_secs: f64,
    /// Malformed rows skipped (lenient reading only).
    pub skipped_rows: u64,
    /// What the engine repaired (dropouts, jumps, NaN...).
    pub repairs: EngineStats,
    /// Gaps in the readings long enough to note: the engine held the last poses through them.
    pub gaps: GapReport,
}

/// An engine, the output settings and the character mesh, reused for log after log.
pub struct Converter {
    engine: Engine,
    mesh: SkinnedMesh,
    fps: f64,
    mode: ReadMode,
    /// Write the animation on the engine's base skeleton (the character's own proportions).
    character_proportions: bool,
}

impl Converter {
    /// A converter writing animations at `fps` (finite, positive), reading logs in `mode`.
    pub fn new(engine: Engine, fps: f64, mode: ReadMode) -> Self {
        let mesh = mannequin(engine.skeleton());
        Self {
            engine,
            mesh,
            fps,
            mode,
            character_proportions: false,
        }
    }

    /// The engine, e.g. to fit a calibration to a log before converting it.
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }

    /// Poses the next logs on `calibration`'s body (and its mannequin, unless the output keeps
    /// the character's proportions).
    pub fn set_calibration(&mut self, calibration: Calibration) -> Result<(), ConvertError> {
        self.engine.set_calibration(calibration)?;
        if !self.character_proportions {
            self.mesh = mannequin(self.engine.skeleton());
        }
        Ok(())
    }

    /// With `on`, the animation is written on the character's own proportions (the engine's
    /// base skeleton) for retargeting onto a fixed avatar, while the engine still poses the
    /// calibrated body: `Animation::with_proportions_of`.
    pub fn set_character_proportions(&mut self, on: bool) {
        self.character_proportions = on;
        self.mesh = mannequin(self.output_skeleton());
    }

    /// The skeleton of the written animation and its mesh.
    fn output_skeleton(&self) -> &tracksuit_math::Skeleton {
        if self.character_proportions {
            self.engine.base_skeleton()
        } else {
            self.engine.skeleton()
        }
    }

    /// Converts the log at `input` into `output` in `format` (written whole or not at all).
    /// `on_bytes` hears how many input bytes each read consumed (for a progress bar);
    /// `cancelled` is asked between chunks of readings and between network batches, and a
    /// `true` abandons the file ([`ConvertError::Interrupted`]).
    pub fn convert(
        &mut self,
        input: &Path,
        output: &Path,
        format: OutputFormat,
        on_bytes: &(dyn Fn(u64) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<FileReport, ConvertError> {
        let animation = self.animate(input, on_bytes, cancelled)?;
        let export_error = |source: ExportError| ConvertError::Export {
            path: output.to_path_buf(),
            source,
        };
        write_animation_with_mesh(output, &animation.animation, &self.mesh, format)
            .map_err(export_error)?;
        Ok(FileReport {
            output_frames: animation.animation.len(),
            duration_secs: animation.animation.duration_secs().into(),
            ..animation.report
        })
    }

    /// The animation of the log at `input`, in memory.
    pub fn animation(&mut self, input: &Path) -> Result<Animation, ConvertError> {
        Ok(self.animate(input, &|_| {}, &|| false)?.animation)
    }

    fn animate(
        &mut self,
        input: &Path,
        on_bytes: &(dyn Fn(u64) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<Animated, ConvertError> {
        self.engine.reset()?;
        let open_error = |source| ConvertError::Open {
            path: input.to_path_buf(),
            source,
        };
        let file = File::open(input).map_err(open_error)?;
        let mut counted = BufReader::with_capacity(
            READ_BUFFER_BYTES,
            CountingReader {
                inner: file,
                on_bytes,
            },
        );
        if looks_like_bvh(counted.fill_buf().map_err(open_error)?) {
            return Err(ConvertError::MotionNotLog(input.to_path_buf()));
        }
        let mut reader =
            TrackerLogReader::from_reader(counted, input.display().to_string(), self.mode)?;
        let mut job =
            Job::new(&self.engine, self.fps, cancelled).map_err(ConvertError::Animation)?;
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
        if self.character_proportions {
            let base = self.engine.base_skeleton().clone();
            job.animation = job
                .animation
                .with_proportions_of(base)
                .map_err(ConvertError::Animation)?;
        }
        let report = FileReport {
            model_frames: job.model_frames,
            tail_frames: job.tail_frames,
            model_rate_hz: job.model_rate_hz,
            skipped_rows: reader.skipped_rows(),
            repairs: self.engine.stats(),
            gaps: job.gaps,
            ..FileReport::default()
        };
        Ok(Animated {
            animation: job.animation,
            report,
        })
    }
}

/// A log's animation and what it took.
struct Animated {
    animation: Animation,
    report: FileReport,
}

/// Whether a file starting with `head` is a BVH motion (`HIERARCHY` first, after a BOM or
/// blank lines) rather than a tracker log.
pub(crate) fn looks_like_bvh(head: &[u8]) -> bool {
    let text = head.strip_prefix(b"\xef\xbb\xbf").unwrap_or(head);
    text.trim_ascii_start()
        .get(..9)
        .is_some_and(|word| word.eq_ignore_ascii_case(b"HIERARCHY"))
}

/// The state of one conversion: the animation so far and what the tail needs.
struct Job<'c> {
    animation: Animation,
    cancelled: &'c (dyn Fn() -> bool + Sync),
    gaps: GapReport,
    last_time_secs: Option<f64>,
    resampler: PoseResampler,
    model_frames: u64,
    tail_frames: u64,
    model_rate_hz: f64,
}

impl<'c> Job<'c> {
    fn new(
        engine: &Engine,
        fps: f64,
        cancelled: &'c (dyn Fn() -> bool + Sync),
    ) -> Result<Self, ExportError> {
        Ok(Self {
            animation: Animation::new(engine.skeleton().clone(), fps as f32)?,
            cancelled,
            gaps: GapReport::default(),
            last_time_secs: None,
            resampler: PoseResampler::new(fps),
            model_frames: 0,
            tail_frames: 0,
            model_rate_hz: engine.config().model_rate_hz,
        })
    }

    fn push(&mut self, engine: &mut Engine, samples: &[TrackerSample]) -> Result<(), ConvertError> {
        for sample in samples {
            if let Some(last_secs) = self.last_time_secs {
                self.gaps.note(sample.time_secs - last_secs);
            }
            self.last_time_secs = Some(
                self.last_time_secs
                    .map_or(sample.time_secs, |t| t.max(sample.time_secs)),
            );
            engine.push(sample);
        }
        self.drain(engine)
    }

    /// Runs the frames the resampler has finished, in batches, into the animation; asks
    /// `cancelled` before every batch and stops at [`MAX_OUTPUT_FRAMES`].
    fn drain(&mut self, engine: &mut Engine) -> Result<(), ConvertError> {
        loop {
            if (self.cancelled)() {
                return Err(ConvertError::Interrupted);
            }
            if self.animation.len() > MAX_OUTPUT_FRAMES {
                return Err(ConvertError::TooLong {
                    frames: MAX_OUTPUT_FRAMES,
                });
            }
            let frames = engine.poll_batch(FRAMES_PER_BATCH)?;
            if frames.is_empty() {
                return Ok(());
            }
            self.model_frames += frames.len() as u64;
            let log_end_secs = self.last_time_secs.unwrap_or(f64::INFINITY) + 1e-9;
            self.tail_frames += frames.iter().filter(|f| f.time_secs > log_end_secs).count() as u64;
            for frame in frames {
                let animation = &mut self.animation;
                self.resampler
                    .push(frame.shown_time_secs, frame.pose, |pose| {
                        animation.push(pose)
                    })
                    .map_err(ConvertError::Animation)?;
            }
        }
    }

    /// The end of the log: the engine runs the rest, its delayed tail included.
    fn finish(&mut self, engine: &mut Engine) -> Result<(), ConvertError> {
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
