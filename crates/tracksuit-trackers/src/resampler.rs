//! Streaming resampling of tracker samples to a fixed frame rate.

use std::collections::VecDeque;

use thiserror::Error;

use crate::{TrackerFrame, TrackerPose, TrackerRole, TrackerSample};

/// Default longest gap between two samples of a role that is still interpolated, seconds.
pub const DEFAULT_MAX_GAP_SECS: f64 = 0.25;

/// Squared quaternion length below which a sample's rotation is rejected.
const MIN_QUAT_LENGTH_SQUARED: f32 = 1e-12;

/// Invalid resampler settings.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ResampleError {
    /// The output rate is not finite and positive (or its period is not).
    #[error("resample rate must be finite and positive, got {rate_hz} Hz")]
    BadRate {
        /// The rejected rate.
        rate_hz: f64,
    },
    /// The maximum gap is negative or not finite.
    #[error("max gap must be finite and non-negative, got {max_gap_secs} s")]
    BadMaxGap {
        /// The rejected gap.
        max_gap_secs: f64,
    },
    /// The start time is not finite.
    #[error("start time must be finite, got {start_time_secs} s")]
    BadStartTime {
        /// The rejected start time.
        start_time_secs: f64,
    },
}

/// Settings for a [`Resampler`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResamplerConfig {
    /// Output frame rate, Hz.
    pub rate_hz: f64,
    /// Time of output frame 0, seconds; `None` uses the first accepted sample's time.
    pub start_time_secs: Option<f64>,
    /// Longest gap between a role's consecutive samples that is interpolated, and
    /// how long a role's last pose is held when no later sample is usable; also
    /// the longest a frame waits for a lagging role. Seconds.
    pub max_gap_secs: f64,
}

impl ResamplerConfig {
    /// Settings for `rate_hz` with default start time and gap.
    pub fn new(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            start_time_secs: None,
            max_gap_secs: DEFAULT_MAX_GAP_SECS,
        }
    }

    /// Returns these settings with output frame 0 at `start_time_secs`.
    pub fn with_start_time_secs(self, start_time_secs: f64) -> Self {
        Self {
            start_time_secs: Some(start_time_secs),
            ..self
        }
    }

    /// Returns these settings with a different maximum gap.
    pub fn with_max_gap_secs(self, max_gap_secs: f64) -> Self {
        Self {
            max_gap_secs,
            ..self
        }
    }

    fn validate(&self) -> Result<f64, ResampleError> {
        let period_secs = self.rate_hz.recip();
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && period_secs.is_finite()) {
            return Err(ResampleError::BadRate {
                rate_hz: self.rate_hz,
            });
        }
        if !(self.max_gap_secs.is_finite() && self.max_gap_secs >= 0.0) {
            return Err(ResampleError::BadMaxGap {
                max_gap_secs: self.max_gap_secs,
            });
        }
        if let Some(start_time_secs) = self.start_time_secs.filter(|t| !t.is_finite()) {
            return Err(ResampleError::BadStartTime { start_time_secs });
        }
        Ok(period_secs)
    }
}

/// A role's accepted sample.
#[derive(Debug, Clone, Copy)]
struct Stamped {
    time_secs: f64,
    pose: TrackerPose,
}

/// One role's value in a frame still being assembled.
#[derive(Debug, Clone, Copy)]
enum Slot {
    /// No sample at or after the frame time yet.
    Open,
    /// Decided.
    Filled(Option<TrackerPose>),
}

/// An output frame waiting for lagging roles.
#[derive(Debug)]
struct PendingFrame {
    time_secs: f64,
    slots: [Slot; TrackerRole::COUNT],
}

/// A run of finished frames across a time jump, expanded lazily on pop.
#[derive(Debug)]
struct HoldRun {
    next_index: u64,
    end_index: u64,
    lasts: [Option<Stamped>; TrackerRole::COUNT],
}

/// Finished output.
#[derive(Debug)]
enum Ready {
    Frame(TrackerFrame),
    Run(HoldRun),
}

/// Streaming resampler from irregular per-role samples to fixed-rate [`TrackerFrame`]s.
///
/// Output frame `k` is at `t0 + k / rate_hz`. A role's pose at an output time
/// `t` is, in order of preference:
/// 1. interpolated between its samples bracketing `t` (lerp position,
///    shortest-path slerp rotation) when they are at most `max_gap_secs` apart;
/// 2. its last pose before `t`, held while `t` is at most `max_gap_secs` after it;
/// 3. `None` (never seen yet, or lost for longer than `max_gap_secs`).
///
/// A frame is emitted once every role seen so far has a sample at or after
/// `t` and some sample is later than `t`, or once data `max_gap_secs` past
/// `t` has arrived (lagging roles then hold or give `None`), or on
/// [`finish`](Self::finish). Samples older than their role's latest sample,
/// and samples with non-finite values or a zero quaternion, are dropped and
/// counted. Memory is bounded: one sample per role plus about
/// `max_gap_secs * rate_hz` frames in assembly, plus finished frames not yet
/// pulled with [`pop_frame`](Self::pop_frame) (time jumps are stored compactly).
#[derive(Debug)]
pub struct Resampler {
    rate_hz: f64,
    period_secs: f64,
    max_gap_secs: f64,
    start_time_secs: Option<f64>,
    newest_secs: Option<f64>,
    lasts: [Option<Stamped>; TrackerRole::COUNT],
    created_frames: u64,
    pending: VecDeque<PendingFrame>,
    ready: VecDeque<Ready>,
    dropped_out_of_order: u64,
    dropped_invalid: u64,
}

impl Resampler {
    /// A resampler producing `rate_hz` frames per second with default settings.
    pub fn new(rate_hz: f64) -> Result<Self, ResampleError> {
        Self::with_config(ResamplerConfig::new(rate_hz))
    }

    /// A resampler with explicit settings.
    pub fn with_config(config: ResamplerConfig) -> Result<Self, ResampleError> {
        let period_secs = config.validate()?;
        Ok(Self {
            rate_hz: config.rate_hz,
            period_secs,
            max_gap_secs: config.max_gap_secs,
            start_time_secs: config.start_time_secs,
            newest_secs: None,
            lasts: [None; TrackerRole::COUNT],
            created_frames: 0,
            pending: VecDeque::new(),
            ready: VecDeque::new(),
            dropped_out_of_order: 0,
            dropped_invalid: 0,
        })
    }

    /// Output rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Time of output frame 0, once known.
    pub fn start_time_secs(&self) -> Option<f64> {
        self.start_time_secs
    }

    /// Samples dropped because they were older than their role's latest sample.
    pub fn dropped_out_of_order(&self) -> u64 {
        self.dropped_out_of_order
    }

    /// Samples dropped for NaN/infinite time or pose, or a zero-length quaternion.
    pub fn dropped_invalid(&self) -> u64 {
        self.dropped_invalid
    }

    /// Feeds one sample (any role order; each role's times must not decrease).
    pub fn push(&mut self, sample: &TrackerSample) {
        let Some(stamped) = validate(sample) else {
            self.dropped_invalid += 1;
            return;
        };
        let index = sample.role.index();
        let last = self.lasts.get(index).copied().flatten();
        if last.is_some_and(|l| stamped.time_secs < l.time_secs) {
            self.dropped_out_of_order += 1;
            return;
        }
        let t0 = *self.start_time_secs.get_or_insert(stamped.time_secs);
        if self
            .newest_secs
            .is_none_or(|newest| stamped.time_secs > newest)
        {
            self.extend_frames(t0, stamped.time_secs);
            self.newest_secs = Some(stamped.time_secs);
        }
        self.fill(index, last, stamped);
        if let Some(slot) = self.lasts.get_mut(index) {
            *slot = Some(stamped);
        }
        self.finalize_front();
    }

    /// The clock says it is `now_secs` (on the samples' clock), whether or not samples came:
    /// frames are created up to it and those `max_gap_secs` or more before it are finished as
    /// if a sample that late had arrived (silent roles hold their last pose for `max_gap_secs`,
    /// then give `None`), so a stalled stream still yields frames. Before any sample, frame 0
    /// is at `now_secs`. A time not after the newest one seen (or not finite) does nothing.
    pub fn advance_to(&mut self, now_secs: f64) {
        if !now_secs.is_finite() || self.newest_secs.is_some_and(|newest| now_secs <= newest) {
            return;
        }
        let t0 = *self.start_time_secs.get_or_insert(now_secs);
        self.extend_frames(t0, now_secs);
        self.newest_secs = Some(now_secs);
        self.finalize_front();
    }

    /// Finishes every frame up to the newest sample, holding last poses for the tail.
    ///
    /// More samples may be pushed afterwards; they continue after the flushed frames.
    pub fn finish(&mut self) {
        while let Some(frame) = self.pending.pop_front() {
            let done = finalize(frame, &self.lasts, self.max_gap_secs);
            self.ready.push_back(Ready::Frame(done));
        }
    }

    /// Takes the next finished frame, in time order.
    pub fn pop_frame(&mut self) -> Option<TrackerFrame> {
        let t0 = self.start_time_secs.unwrap_or(0.0);
        let period_secs = self.period_secs;
        let frame = match self.ready.front_mut()? {
            Ready::Frame(frame) => *frame,
            Ready::Run(run) => {
                let time_secs = t0 + run.next_index as f64 * period_secs;
                run.next_index += 1;
                let frame = hold_frame(time_secs, &run.lasts, self.max_gap_secs);
                if run.next_index < run.end_index {
                    return Some(frame);
                }
                frame
            }
        };
        self.ready.pop_front();
        Some(frame)
    }

    /// Takes all finished frames, in time order.
    pub fn drain_frames(&mut self) -> impl Iterator<Item = TrackerFrame> + '_ {
        std::iter::from_fn(move || self.pop_frame())
    }

    fn frame_time(&self, index: u64) -> f64 {
        self.start_time_secs.unwrap_or(0.0) + index as f64 * self.period_secs
    }

    /// Number of frame indices whose time is `<= time_secs` (or `<` if not inclusive).
    fn count_frames(&self, time_secs: f64, inclusive: bool) -> u64 {
        let before = |index: u64| {
            let t = self.frame_time(index);
            if inclusive {
                t <= time_secs
            } else {
                t < time_secs
            }
        };
        let t0 = self.start_time_secs.unwrap_or(0.0);
        let estimate = ((time_secs - t0) / self.period_secs).floor();
        let mut count = if estimate >= 0.0 {
            (estimate as u64).saturating_add(1)
        } else {
            0
        };
        while count < u64::MAX && before(count) {
            count += 1;
        }
        while count > 0 && !before(count - 1) {
            count -= 1;
        }
        count
    }

    /// Creates output frames up to `time_secs`; frames already beyond reach of
    /// interpolation become a compact [`HoldRun`].
    fn extend_frames(&mut self, t0: f64, time_secs: f64) {
        if time_secs < t0 {
            return;
        }
        let target_end = self.count_frames(time_secs, true);
        if target_end <= self.created_frames {
            return;
        }
        let void_end = self
            .count_frames(time_secs - self.max_gap_secs, false)
            .clamp(self.created_frames, target_end);
        if void_end > self.created_frames {
            self.finish();
            self.ready.push_back(Ready::Run(HoldRun {
                next_index: self.created_frames,
                end_index: void_end,
                lasts: self.lasts,
            }));
        }
        for index in void_end..target_end {
            let time_secs = self.frame_time(index);
            self.pending.push_back(PendingFrame {
                time_secs,
                slots: [Slot::Open; TrackerRole::COUNT],
            });
        }
        self.created_frames = target_end;
    }

    /// Decides role `index` in pending frames up to the new sample's time.
    fn fill(&mut self, index: usize, last: Option<Stamped>, next: Stamped) {
        for frame in self.pending.iter_mut() {
            if frame.time_secs > next.time_secs {
                break;
            }
            if let Some(slot @ Slot::Open) = frame.slots.get_mut(index) {
                *slot = Slot::Filled(value_at(frame.time_secs, last, next, self.max_gap_secs));
            }
        }
    }

    /// Moves leading pending frames that are complete or forced to the ready queue.
    fn finalize_front(&mut self) {
        let Some(newest) = self.newest_secs else {
            return;
        };
        while let Some(front) = self.pending.front() {
            let forced = front.time_secs + self.max_gap_secs <= newest;
            let complete = newest > front.time_secs && self.is_complete(front);
            if !(forced || complete) {
                return;
            }
            if let Some(frame) = self.pending.pop_front() {
                let done = finalize(frame, &self.lasts, self.max_gap_secs);
                self.ready.push_back(Ready::Frame(done));
            }
        }
    }

    /// True when every role seen so far has decided its slot.
    fn is_complete(&self, frame: &PendingFrame) -> bool {
        frame
            .slots
            .iter()
            .zip(&self.lasts)
            .all(|(slot, last)| last.is_none() || matches!(slot, Slot::Filled(_)))
    }
}

/// Resamples a whole sample sequence to `rate_hz` (offline convenience).
pub fn resample(
    samples: impl IntoIterator<Item = TrackerSample>,
    rate_hz: f64,
) -> Result<Vec<TrackerFrame>, ResampleError> {
    let mut resampler = Resampler::new(rate_hz)?;
    let mut frames = Vec::new();
    for sample in samples {
        resampler.push(&sample);
        frames.extend(resampler.drain_frames());
    }
    resampler.finish();
    frames.extend(resampler.drain_frames());
    Ok(frames)
}

/// Accepts a finite sample with a usable quaternion, normalising the rotation.
fn validate(sample: &TrackerSample) -> Option<Stamped> {
    if !sample.is_finite() {
        return None;
    }
    let rot = sample.pose.rot_world;
    let length_squared = rot.length_squared();
    if !(length_squared.is_finite() && length_squared > MIN_QUAT_LENGTH_SQUARED) {
        return None;
    }
    let pose = TrackerPose::new(sample.pose.pos_world, rot * length_squared.sqrt().recip());
    Some(Stamped {
        time_secs: sample.time_secs,
        pose,
    })
}

/// A role's pose at `t` given its previous sample (`last`, before `t`) and `next` (at or after `t`).
fn value_at(
    t: f64,
    last: Option<Stamped>,
    next: Stamped,
    max_gap_secs: f64,
) -> Option<TrackerPose> {
    if t >= next.time_secs {
        return Some(next.pose);
    }
    let prev = last?;
    let span = next.time_secs - prev.time_secs;
    if span > max_gap_secs {
        return hold(prev, t, max_gap_secs);
    }
    if span <= 0.0 {
        return Some(next.pose);
    }
    let alpha = ((t - prev.time_secs) / span).clamp(0.0, 1.0) as f32;
    Some(prev.pose.interpolate(&next.pose, alpha))
}

/// The held pose of `last` at `t`, if `t` is within `max_gap_secs` of it.
fn hold(last: Stamped, t: f64, max_gap_secs: f64) -> Option<TrackerPose> {
    (t - last.time_secs <= max_gap_secs).then_some(last.pose)
}

fn hold_frame(time_secs: f64, lasts: &[Option<Stamped>; 6], max_gap_secs: f64) -> TrackerFrame {
    let poses = lasts.map(|last| last.and_then(|l| hold(l, time_secs, max_gap_secs)));
    TrackerFrame { time_secs, poses }
}

/// Turns a pending frame into output; open slots hold the role's last pose.
fn finalize(frame: PendingFrame, lasts: &[Option<Stamped>; 6], max_gap_secs: f64) -> TrackerFrame {
    let mut out = hold_frame(frame.time_secs, lasts, max_gap_secs);
    for (pose, slot) in out.poses.iter_mut().zip(frame.slots) {
        if let Slot::Filled(value) = slot {
            *pose = value;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn sample(time_secs: f64, role: TrackerRole, x: f32) -> TrackerSample {
        TrackerSample::new(
            time_secs,
            role,
            TrackerPose::new(Vec3::new(x, 0.0, 0.0), Quat::IDENTITY),
        )
    }

    #[test]
    fn time_jump_is_stored_compactly() {
        let mut r = Resampler::new(30.0).unwrap();
        r.push(&sample(0.0, TrackerRole::Head, 0.0));
        r.push(&sample(0.01, TrackerRole::Head, 0.0));
        r.push(&sample(1.0e6, TrackerRole::Head, 1.0));
        assert!(r.pending.len() <= 10, "pending {}", r.pending.len());
        assert!(r.ready.len() <= 12, "ready {}", r.ready.len());
        let first: Vec<_> = r.drain_frames().take(20).collect();
        assert!(first[0].pose(TrackerRole::Head).is_some());
        assert!(first[19].pose(TrackerRole::Head).is_none());
        assert!((first[19].time_secs - 19.0 / 30.0).abs() < 1e-9);
    }

    #[test]
    fn the_clock_finishes_frames_of_a_stalled_stream() {
        let mut r = Resampler::new(10.0).unwrap();
        r.push(&sample(0.0, TrackerRole::Head, 0.0));
        r.push(&sample(0.0, TrackerRole::Pelvis, 0.0));
        r.push(&sample(0.1, TrackerRole::Head, 1.0));
        assert!(r.pop_frame().is_some(), "frame 0 is complete");
        assert!(r.pop_frame().is_none(), "frame 1 waits for the pelvis");
        r.advance_to(0.15);
        assert!(r.pop_frame().is_none(), "not yet max_gap_secs late");
        r.advance_to(0.6);
        let frames: Vec<TrackerFrame> = r.drain_frames().collect();
        let times: Vec<f64> = frames.iter().map(|f| f.time_secs).collect();
        assert_eq!(times.len(), 3, "{times:?}: the frames to 0.6 - max_gap");
        assert!(frames[0].pose(TrackerRole::Pelvis).is_some(), "held");
        assert!(frames[2].pose(TrackerRole::Pelvis).is_none(), "then gone");
        r.advance_to(0.5);
        assert!(r.pop_frame().is_none(), "the clock never goes back");
        let mut silent = Resampler::new(10.0).unwrap();
        silent.advance_to(5.0);
        silent.advance_to(5.0 + DEFAULT_MAX_GAP_SECS);
        let first = silent.pop_frame().expect("a frame without any sample");
        assert_eq!(first.time_secs, 5.0);
        assert_eq!(first.present_count(), 0);
    }

    #[test]
    fn count_frames_is_exact_at_boundaries() {
        let mut r =
            Resampler::with_config(ResamplerConfig::new(30.0).with_start_time_secs(1.0)).unwrap();
        r.push(&sample(1.0, TrackerRole::Head, 0.0));
        let t3 = r.frame_time(3);
        assert_eq!(r.count_frames(t3, true), 4);
        assert_eq!(r.count_frames(t3, false), 3);
        assert_eq!(r.count_frames(0.5, true), 0);
    }

    #[test]
    fn bad_settings_are_rejected() {
        assert!(Resampler::new(0.0).is_err());
        assert!(Resampler::new(f64::NAN).is_err());
        assert!(Resampler::new(1e-320).is_err());
        assert!(
            Resampler::with_config(ResamplerConfig::new(30.0).with_max_gap_secs(-1.0)).is_err()
        );
        assert!(
            Resampler::with_config(ResamplerConfig::new(30.0).with_start_time_secs(f64::INFINITY))
                .is_err()
        );
    }
}
