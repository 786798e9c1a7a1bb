//! [`ClipStream`]: one clip as a user's tracker log would carry it, beside its ground truth.

use rand::SeedableRng;
use rand::rngs::StdRng;

use tracksuit_math::Pose;
use tracksuit_mocap::Clip;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, frames_to_samples, tracker_frames};
use tracksuit_trackers::{Resampler, ResamplerConfig, TrackerFrame, TrackerSample};

use crate::{BodyMotion, EvalError, TrackerCondition};

/// Length of the T-pose synthesised for the `--tpose` calibration, seconds.
pub const TPOSE_SECS: f32 = 1.0;

/// The seed of clip `index` of an evaluation seeded `seed`: `tracksuit trackers --seed` with
/// this value (and the condition's noise flags) writes the same log as the evaluation feeds.
pub fn clip_seed(seed: u64, index: usize) -> u64 {
    seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// A clip's virtual tracker stream and its ground truth.
#[derive(Debug, Clone)]
pub struct ClipStream {
    /// The body joints of the clip at the model rate, on the clip's own skeleton.
    pub truth: BodyMotion,
    /// The virtual trackers as a log carries them: one sample per tracker per reading, at the
    /// tracker rate, from time 0 (`tracksuit trackers`).
    pub samples: Vec<TrackerSample>,
    /// [`TPOSE_SECS`] of the clip's skeleton standing at rest (the character's T-pose) where
    /// the clip starts, at the model rate, with the same tracker offsets and noise as
    /// `samples`: what a user's T-pose capture before the motion would give.
    pub tpose: Vec<TrackerFrame>,
    /// The seed the trackers were drawn with.
    pub seed: u64,
}

impl ClipStream {
    /// The trackers of `clip` under `condition` at `tracker_rate_hz`, drawn from `seed` as
    /// `tracksuit trackers --seed` draws them, and the truth at `model_rate_hz`.
    pub fn new(
        clip: &Clip,
        condition: TrackerCondition,
        seed: u64,
        tracker_rate_hz: f32,
        model_rate_hz: f32,
    ) -> Result<Self, EvalError> {
        let mut rng = StdRng::seed_from_u64(seed);
        let options: VirtualTrackerOptions = condition.options(&mut rng);
        let frames = tracker_frames(clip, tracker_rate_hz, &options, &mut rng)?;
        let samples = frames_to_samples(&frames).collect();
        let truth_clip = clip.resampled(model_rate_hz);
        let truth = BodyMotion::of_poses(&truth_clip.skeleton, &truth_clip.poses)?;
        let tpose = tpose_frames(clip, &options, model_rate_hz, &mut rng)?;
        Ok(Self {
            truth,
            samples,
            tpose,
            seed,
        })
    }
}

/// Longest gap the resampler bridges (the engine's and `convert`'s calibration sample's).
const RESAMPLER_MAX_GAP_SECS: f64 = 0.1;

impl ClipStream {
    /// The samples as tracker frames at `rate_hz` (the engine's resampler on them), what a
    /// motion calibration of the log fits.
    pub fn frames_at(&self, rate_hz: f64) -> Result<Vec<TrackerFrame>, EvalError> {
        let config = ResamplerConfig::new(rate_hz).with_max_gap_secs(RESAMPLER_MAX_GAP_SECS);
        let mut resampler = Resampler::with_config(config)
            .map_err(|e| EvalError::Input(format!("resampler: {e}")))?;
        self.samples.iter().for_each(|s| resampler.push(s));
        resampler.finish();
        Ok(std::iter::from_fn(|| resampler.pop_frame()).collect())
    }
}

/// The clip's skeleton at rest (no rotation: the character's T-pose), its root where the
/// clip's root starts, seen by trackers with `options` for [`TPOSE_SECS`].
fn tpose_frames(
    clip: &Clip,
    options: &VirtualTrackerOptions,
    rate_hz: f32,
    rng: &mut StdRng,
) -> Result<Vec<TrackerFrame>, EvalError> {
    let root = clip
        .poses
        .first()
        .map(|p| p.root_pos_world)
        .ok_or_else(|| EvalError::Input("the clip has no frames".into()))?;
    let frames = (TPOSE_SECS * rate_hz).round().max(1.0) as usize + 1;
    let still = Clip {
        skeleton: clip.skeleton.clone(),
        fps: rate_hz,
        poses: vec![Pose::rest(clip.skeleton.len(), root); frames],
    };
    Ok(tracker_frames(&still, rate_hz, options, rng)?)
}
