//! Bodies the models never saw and the noisy trackers of `tracksuit eval`, for the calibration
//! tests.

use rand::SeedableRng;
use rand::rngs::StdRng;
use tracksuit_engine::{BodyProportions, Segment};
use tracksuit_math::Skeleton;
use tracksuit_mocap::Clip;
use tracksuit_mocap::virtual_trackers::{VirtualTrackerOptions, tracker_frames};
use tracksuit_trackers::{TrackerFrame, TrackerNoise, TrackerOffset};

/// `clip` on its skeleton with each listed segment's length times its factor: the same joint
/// rotations, the root raised (or lowered) with the legs.
pub fn with_segments_scaled(clip: &Clip, factors: &[(Segment, f32)]) -> Clip {
    let mut body = BodyProportions::of_skeleton(&clip.skeleton);
    for &(segment, factor) in factors {
        body.set(segment, body.get(segment) * factor);
    }
    with_skeleton(clip, body.apply(&clip.skeleton))
}

/// `clip`'s joint rotations on `skeleton` (the character's joints), the root raised (or
/// lowered) with the root's rest height.
pub fn with_skeleton(clip: &Clip, skeleton: Skeleton) -> Clip {
    let lift = skeleton.offsets_in_parent()[0].y - clip.skeleton.offsets_in_parent()[0].y;
    let poses = clip
        .poses
        .iter()
        .map(|p| {
            let mut p = p.clone();
            p.root_pos_world.y += lift;
            p
        })
        .collect();
    Clip {
        skeleton,
        fps: clip.fps,
        poses,
    }
}

/// The noisy trackers of `tracksuit eval` at 30 fps: offsets of 10 mm / 3 deg, noise 5 mm /
/// 1 deg; with the offsets drawn.
pub fn noisy_trackers(clip: &Clip, seed: u64) -> (Vec<TrackerFrame>, [TrackerOffset; 6]) {
    let mut rng = StdRng::seed_from_u64(seed);
    let offsets = std::array::from_fn(|_| TrackerOffset::random(0.01, 3f32.to_radians(), &mut rng));
    let options = VirtualTrackerOptions {
        offsets: Some(offsets),
        noise: Some(TrackerNoise::new(0.005, 1f32.to_radians())),
    };
    (
        tracker_frames(clip, 30.0, &options, &mut rng).unwrap(),
        offsets,
    )
}
