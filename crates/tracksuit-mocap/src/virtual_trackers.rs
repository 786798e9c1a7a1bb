//! Virtual trackers: the six trackers of METHOD.md placed on a clip's joints.
//!
//! Each role sits on one character joint ([`TRACKED_JOINTS`]); optional per-tracker rigid
//! offsets (in the joint's frame) and white noise make them look like real, imperfectly
//! calibrated trackers, for augmentation and evaluation.

use rand::Rng;

use tracksuit_math::{JointTransform, MissingJoint, forward_kinematics};
use tracksuit_trackers::{
    TrackerFrame, TrackerNoise, TrackerOffset, TrackerPose, TrackerRole, TrackerSample,
};

use crate::Clip;

pub use tracksuit_math::character::{TRACKED_JOINTS, tracked_joint_indices};

/// How virtual trackers deviate from the joints.
#[derive(Debug, Clone, Copy, Default)]
pub struct VirtualTrackerOptions {
    /// Rigid tracker-to-joint offsets, per role (none: trackers at the joint centres).
    pub offsets: Option<[TrackerOffset; TrackerRole::COUNT]>,
    /// White noise added to every reading.
    pub noise: Option<TrackerNoise>,
}

/// The exact tracker poses (at the joints) of one frame's world transforms.
pub fn trackers_at_joints(
    world: &[JointTransform],
    tracked: &[usize; TrackerRole::COUNT],
) -> [TrackerPose; TrackerRole::COUNT] {
    tracked.map(|j| {
        let t = world.get(j).copied().unwrap_or(JointTransform::IDENTITY);
        TrackerPose::new(t.pos_world, t.rot_world)
    })
}

/// Tracker frames of `clip` at `rate_hz` (the clip resampled first), with offsets and noise.
pub fn tracker_frames(
    clip: &Clip,
    rate_hz: f32,
    options: &VirtualTrackerOptions,
    rng: &mut impl Rng,
) -> Result<Vec<TrackerFrame>, MissingJoint> {
    let tracked = tracked_joint_indices(&clip.skeleton)?;
    let clip = clip.resampled(rate_hz);
    let frames = clip
        .poses
        .iter()
        .enumerate()
        .map(|(k, pose)| {
            let world = forward_kinematics(&clip.skeleton, pose);
            let poses = trackers_at_joints(&world, &tracked);
            let mut frame = TrackerFrame::empty(k as f64 / rate_hz as f64);
            for (role, pose) in TrackerRole::ALL.into_iter().zip(poses) {
                frame.set_pose(role, Some(perturb(pose, role, options, rng)));
            }
            frame
        })
        .collect();
    Ok(frames)
}

/// The frames as a sample stream (what a tracker log holds), role by role within each instant.
pub fn frames_to_samples(frames: &[TrackerFrame]) -> impl Iterator<Item = TrackerSample> + '_ {
    frames.iter().flat_map(|frame| {
        TrackerRole::ALL.into_iter().filter_map(move |role| {
            frame
                .pose(role)
                .map(|p| TrackerSample::new(frame.time_secs, role, *p))
        })
    })
}

fn perturb(
    pose: TrackerPose,
    role: TrackerRole,
    options: &VirtualTrackerOptions,
    rng: &mut impl Rng,
) -> TrackerPose {
    let offset_pose = match &options.offsets {
        Some(offsets) => offsets[role.index()].apply(pose),
        None => pose,
    };
    match &options.noise {
        Some(noise) => noise.apply(offset_pose, rng),
        None => offset_pose,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};
    use rand::SeedableRng;
    use tracksuit_math::{Pose, character};

    fn walking_clip() -> Clip {
        let skeleton = character::skeleton();
        let poses = (0..31)
            .map(|k| Pose::rest(skeleton.len(), Vec3::new(0.0, 0.95, k as f32 * 0.05)))
            .collect();
        Clip {
            skeleton,
            fps: 30.0,
            poses,
        }
    }

    #[test]
    fn exact_trackers_sit_on_joints() {
        let clip = walking_clip();
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let frames =
            tracker_frames(&clip, 90.0, &VirtualTrackerOptions::default(), &mut rng).unwrap();
        assert_eq!(frames.len(), 91);
        let last = frames.last().unwrap();
        let head = last.pose(TrackerRole::Head).unwrap();
        let rest = clip.skeleton.rest_positions_world();
        let head_rest = rest[clip.skeleton.index_of("head").unwrap()];
        assert!((head.pos_world - (head_rest + Vec3::new(0.0, 0.0, 1.5))).length() < 1e-5);
        assert!((last.time_secs - 1.0).abs() < 1e-9);
    }

    #[test]
    fn offsets_move_trackers_rigidly() {
        let clip = walking_clip();
        let offset = TrackerOffset::new(Vec3::new(0.0, 0.0, 0.1), Quat::from_rotation_x(0.2));
        let options = VirtualTrackerOptions {
            offsets: Some([offset; 6]),
            noise: None,
        };
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let exact =
            tracker_frames(&clip, 30.0, &VirtualTrackerOptions::default(), &mut rng).unwrap();
        let moved = tracker_frames(&clip, 30.0, &options, &mut rng).unwrap();
        let (a, b) = (
            exact[5].pose(TrackerRole::LeftAnkle).unwrap(),
            moved[5].pose(TrackerRole::LeftAnkle).unwrap(),
        );
        assert!(((b.pos_world - a.pos_world).length() - 0.1).abs() < 1e-5);
        assert!(
            (a.rot_world * Quat::from_rotation_x(0.2))
                .dot(b.rot_world)
                .abs()
                > 1.0 - 1e-6
        );
    }
}
