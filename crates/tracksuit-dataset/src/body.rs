//! [`body_clip_arrays`]: one clip's per-frame tracker features and body targets.

use glam::Vec3;
use rand::SeedableRng;
use rand::rngs::StdRng;

use tracksuit_features::{
    BodyMeasurements, FRAME_FEATURES, PoseEncoding, ROOT_POSE_LEN, RootPose, frame_features,
};
use tracksuit_mocap::Clip;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, tracker_frames};
use tracksuit_trackers::{TrackerOffset, TrackerPose, TrackerRole};

use crate::{DatasetError, DatasetOptions};

/// Per-frame arrays of one body clip (one augmentation copy).
#[derive(Debug, Clone)]
pub struct BodyClipArrays {
    /// Frames (the clip's first frame is dropped: it has no previous frame for velocities).
    pub frames: usize,
    /// `frames x 90` tracker features.
    pub features: Vec<f32>,
    /// `frames x 120` body targets (6D local rotations of the body joints but the root).
    pub targets: Vec<f32>,
    /// `frames x 9` root targets: the true pelvis joint seen from the pelvis tracker ([`RootPose`]).
    pub roots: Vec<f32>,
    /// The clip's own skeleton offsets (joint order of the character; not those of a copy resized
    /// by [`ProportionSpread`](crate::ProportionSpread)), metres.
    pub offsets: Vec<Vec3>,
    /// This copy's skeleton offsets (resized or not): the body the trackers were worn on and
    /// the targets move, metres.
    pub copy_offsets: Vec<Vec3>,
    /// The offsets of the skeleton the engine poses for this copy: the
    /// [`CalibratedBody`](crate::CalibratedBody) when the options ask for one, else
    /// `copy_offsets`, metres.
    pub posed_offsets: Vec<Vec3>,
    /// The measurements of the posed skeleton: what the model is told.
    pub measurements: BodyMeasurements,
}

/// Mixed into the seed of a copy's calibration errors, a stream of its own: the trackers,
/// offsets and noise of a copy stay those of a build without a calibrated body.
const CALIBRATION_SALT: u64 = 0xCA11_B8A7_E5D0_0D1E;

fn clip_rng(seed: u64, clip: usize, copy: usize) -> StdRng {
    StdRng::seed_from_u64(
        seed ^ (clip as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ ((copy as u64) << 48),
    )
}

/// Features and targets of `clip` (already at `options.fps`), augmentation copy `copy`.
pub fn body_clip_arrays(
    clip: &Clip,
    clip_id: usize,
    copy: usize,
    options: &DatasetOptions,
) -> Result<BodyClipArrays, DatasetError> {
    let mut rng = clip_rng(options.seed, clip_id, copy);
    let aug = &options.augmentation;
    let resized = (!aug.proportions.is_none()).then(|| aug.proportions.resized(clip, &mut rng));
    let source = clip;
    let clip = resized.as_ref().unwrap_or(clip);
    let offsets = (aug.offset_sigma_m > 0.0 || aug.offset_sigma_rad > 0.0).then(|| {
        std::array::from_fn(|_| {
            TrackerOffset::random(aug.offset_sigma_m, aug.offset_sigma_rad, &mut rng)
        })
    });
    let noise = (aug.noise.pos_sigma_m > 0.0 || aug.noise.rot_sigma_rad > 0.0).then_some(aug.noise);
    let vt = VirtualTrackerOptions { offsets, noise };
    let trackers = tracker_frames(clip, options.fps, &vt, &mut rng)
        .map_err(|e| DatasetError::Options(e.to_string()))?;
    let posed = options.calibrated_body.map(|body| {
        body.skeleton(
            &clip.skeleton,
            &mut clip_rng(options.seed ^ CALIBRATION_SALT, clip_id, copy),
        )
    });
    let posed = posed.as_ref().unwrap_or(&clip.skeleton);
    let measurements =
        BodyMeasurements::of_skeleton(posed).map_err(|e| DatasetError::Options(e.to_string()))?;
    let encoding =
        PoseEncoding::body(&clip.skeleton).map_err(|e| DatasetError::Options(e.to_string()))?;
    let poses: Vec<[TrackerPose; TrackerRole::COUNT]> = trackers
        .iter()
        .map(|f| std::array::from_fn(|k| f.poses[k].unwrap_or(TrackerPose::IDENTITY)))
        .collect();
    let frames = poses
        .len()
        .saturating_sub(1)
        .min(clip.poses.len().saturating_sub(1));
    let dt = 1.0 / options.fps;
    let mut features = Vec::with_capacity(frames * FRAME_FEATURES);
    let mut targets = vec![0.0; frames * encoding.len()];
    let mut roots = Vec::with_capacity(frames * ROOT_POSE_LEN);
    let pelvis = TrackerRole::Pelvis.index();
    for k in 1..=frames {
        features.extend_from_slice(&frame_features(&poses[k - 1], &poses[k], dt));
        encoding.encode(
            &clip.poses[k],
            &mut targets[(k - 1) * encoding.len()..k * encoding.len()],
        );
        roots.extend_from_slice(&true_root(&clip.poses[k]).encode(&poses[k][pelvis]));
    }
    Ok(BodyClipArrays {
        frames,
        features,
        targets,
        roots,
        offsets: source.skeleton.offsets_in_parent().to_vec(),
        copy_offsets: clip.skeleton.offsets_in_parent().to_vec(),
        posed_offsets: posed.offsets_in_parent().to_vec(),
        measurements,
    })
}

/// The pose's root joint (the pelvis, joint 0) in the world.
fn true_root(pose: &tracksuit_math::Pose) -> RootPose {
    RootPose {
        pos_world: pose.root_pos_world,
        rot_world: pose.rot_local.first().copied().unwrap_or_default(),
    }
}
