//! [`Clip`]: a motion on the character skeleton at a fixed frame rate.

use tracksuit_math::{JointTransform, Pose, Skeleton, forward_kinematics};

/// A motion: a skeleton (character topology, some proportions) and one pose per frame.
#[derive(Debug, Clone)]
pub struct Clip {
    /// The skeleton the poses apply to.
    pub skeleton: Skeleton,
    /// Frames per second.
    pub fps: f32,
    /// One pose per frame.
    pub poses: Vec<Pose>,
}

impl Clip {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// True when the clip has no frames.
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// Time from the first to the last frame, in seconds.
    pub fn duration_secs(&self) -> f32 {
        self.poses.len().saturating_sub(1) as f32 / self.fps
    }

    /// World transforms of every joint at `frame`.
    pub fn world_transforms(&self, frame: usize) -> Option<Vec<JointTransform>> {
        self.poses
            .get(frame)
            .map(|pose| forward_kinematics(&self.skeleton, pose))
    }

    /// The pose at `time_secs` (clamped to the clip): slerped rotations, lerped root.
    pub fn sample(&self, time_secs: f32) -> Option<Pose> {
        let last = self.poses.len().checked_sub(1)?;
        let at = (time_secs * self.fps).clamp(0.0, last as f32);
        let i = (at.floor() as usize).min(last);
        let (a, b) = (&self.poses[i], &self.poses[(i + 1).min(last)]);
        let t = at - i as f32;
        if t <= 0.0 {
            return Some(a.clone());
        }
        Some(a.interpolate(b, t))
    }

    /// The same motion at another frame rate (frames at `0, 1/fps, ...` up to the duration).
    pub fn resampled(&self, fps: f32) -> Clip {
        if (fps - self.fps).abs() < 1e-4 * self.fps || self.poses.is_empty() {
            return Clip {
                skeleton: self.skeleton.clone(),
                fps: self.fps,
                poses: self.poses.clone(),
            };
        }
        let count = (self.duration_secs() * fps + 1e-3).floor() as usize + 1;
        let poses = (0..count)
            .filter_map(|k| self.sample(k as f32 / fps))
            .collect();
        Clip {
            skeleton: self.skeleton.clone(),
            fps,
            poses,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use glam::Vec3;
    use tracksuit_math::character;

    fn spinning_clip(fps: f32, frames: usize) -> Clip {
        let skeleton = character::skeleton();
        let poses = (0..frames)
            .map(|k| {
                let t = k as f32 / fps;
                let mut pose = Pose::rest(skeleton.len(), Vec3::new(t, 0.9, 0.0));
                pose.rot_local[0] = Quat::from_rotation_y(t);
                pose
            })
            .collect();
        Clip {
            skeleton,
            fps,
            poses,
        }
    }

    #[test]
    fn resampling_keeps_the_motion() {
        let clip = spinning_clip(120.0, 241);
        let out = clip.resampled(30.0);
        assert_eq!(out.len(), 61);
        for (k, pose) in out.poses.iter().enumerate() {
            let t = k as f32 / 30.0;
            assert!((pose.root_pos_world.x - t).abs() < 1e-5);
            assert!(pose.rot_local[0].angle_between(Quat::from_rotation_y(t)) < 2e-3);
        }
    }

    #[test]
    fn empty_clip_samples_nothing() {
        let clip = spinning_clip(30.0, 0);
        assert!(clip.sample(0.0).is_none());
        assert!(clip.resampled(60.0).is_empty());
    }
}
