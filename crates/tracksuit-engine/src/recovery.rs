//! [`Recovery`]: when trackers come back after a dropout, the pose glides back onto them.
//!
//! While a tracker is gone the guard holds it, so the pose drifts away from the real body
//! (all six gone: the character stands frozen while the wearer walks on). When it returns
//! two things would jump: the network's window still holds the held frames and then one
//! frame of an impossible velocity, and the output pose would snap to the tracked one. So a
//! return restarts the window from the returned frame (as at the start of a stream: its
//! features hold no stale velocity), and the jump between the last pose shown and the new
//! one is spread over [`RECOVERY_FRAMES`] frames: the difference is added to the new poses
//! and shrinks linearly to nothing (inertialization), so the pose moves with the tracked
//! motion plus at most 1/[`RECOVERY_FRAMES`] of the jump per frame.

use glam::{Quat, Vec3};
use tracksuit_math::Pose;
use tracksuit_trackers::TrackerRole;

use crate::TrackerStatus;

/// Frames over which the jump of a return is spread (1/3 s at 30 fps): the pose is back on
/// the tracked motion after this many frames (the window the network sees is all new by
/// then too), and each frame moves at most a tenth of the jump more than the motion does.
pub const RECOVERY_FRAMES: usize = 10;

/// A tracker gone at least this many model frames (0.1 s at 30 fps) counts as returning.
/// The resampler bridges shorter dropouts, so a shorter hold is a rejected glitch.
const RETURN_AFTER_FRAMES: u32 = 3;

/// What is left of the jump of the last return: the rotation and root offset from the new
/// pose to the one shown before it, and the frames of the glide still to come.
#[derive(Debug, Clone)]
struct Glide {
    rot_offsets: Vec<Quat>,
    root_offset: Vec3,
    frames_left: usize,
}

/// Per-role dropout counts, the last pose shown and the glide in progress.
#[derive(Debug, Clone, Default)]
pub struct Recovery {
    gone_frames: [u32; TrackerRole::COUNT],
    last_pose: Option<Pose>,
    glide: Option<Glide>,
}

impl Recovery {
    /// Forgets the stream.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Counts this frame's tracker statuses; true when a tracker gone for a while is back
    /// (the caller restarts its window, filter and history).
    pub fn observe(&mut self, status: &[TrackerStatus; TrackerRole::COUNT]) -> bool {
        let mut returned = false;
        for (gone, s) in self.gone_frames.iter_mut().zip(status) {
            if *s == TrackerStatus::Ok {
                returned |= *gone >= RETURN_AFTER_FRAMES;
                *gone = 0;
            } else {
                *gone = gone.saturating_add(1);
            }
        }
        returned
    }

    /// The pose to show for the newly solved `pose`: on a return (`returned`) the glide from
    /// the last pose shown starts; while one is in progress its offset, shrinking, is added.
    pub fn ease(&mut self, mut pose: Pose, returned: bool) -> Pose {
        if returned {
            self.glide = self
                .last_pose
                .as_ref()
                .and_then(|last| glide_from(last, &pose));
        }
        if let Some(glide) = &mut self.glide {
            let weight = (glide.frames_left - 1) as f32 / RECOVERY_FRAMES as f32;
            for (rot, offset) in pose.rot_local.iter_mut().zip(&glide.rot_offsets) {
                *rot = (Quat::IDENTITY.slerp(*offset, weight) * *rot).normalize();
            }
            pose.root_pos_world += glide.root_offset * weight;
            glide.frames_left -= 1;
            if glide.frames_left == 0 {
                self.glide = None;
            }
        }
        match &mut self.last_pose {
            Some(last) if last.rot_local.len() == pose.rot_local.len() => last.clone_from(&pose),
            last => *last = Some(pose.clone()),
        }
        pose
    }
}

/// The glide from `new` back to `last` (`None` when the two poses do not match in size).
fn glide_from(last: &Pose, new: &Pose) -> Option<Glide> {
    if last.rot_local.len() != new.rot_local.len() {
        return None;
    }
    let rot_offsets = last
        .rot_local
        .iter()
        .zip(&new.rot_local)
        .map(|(l, n)| shortest(*l * n.inverse()))
        .collect();
    Some(Glide {
        rot_offsets,
        root_offset: last.root_pos_world - new.root_pos_world,
        frames_left: RECOVERY_FRAMES,
    })
}

/// `q` or `-q`, whichever turns the short way (so the slerp from identity does).
fn shortest(q: Quat) -> Quat {
    if q.w < 0.0 { -q } else { q }.normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f32, angle: f32) -> Pose {
        let mut p = Pose::rest(3, Vec3::new(x, 1.0, 0.0));
        p.rot_local[1] = Quat::from_rotation_x(angle);
        p
    }

    fn gone(frames: usize, recovery: &mut Recovery) {
        for _ in 0..frames {
            assert!(!recovery.observe(&[TrackerStatus::Held; 6]));
        }
    }

    #[test]
    fn a_return_after_a_dropout_is_seen_once_and_a_glitch_is_not() {
        let mut r = Recovery::default();
        assert!(!r.observe(&[TrackerStatus::Ok; 6]), "never gone");
        gone(2, &mut r);
        assert!(
            !r.observe(&[TrackerStatus::Ok; 6]),
            "two frames is a glitch"
        );
        gone(3, &mut r);
        assert!(r.observe(&[TrackerStatus::Ok; 6]));
        assert!(
            !r.observe(&[TrackerStatus::Ok; 6]),
            "only on the frame it returns"
        );
        let mut wrist = [TrackerStatus::Ok; 6];
        wrist[2] = TrackerStatus::Lost;
        for _ in 0..5 {
            assert!(!r.observe(&wrist));
        }
        assert!(
            r.observe(&[TrackerStatus::Ok; 6]),
            "one tracker back is a return"
        );
    }

    #[test]
    fn the_jump_of_a_return_is_spread_evenly_and_then_gone() {
        let mut r = Recovery::default();
        r.ease(pose(0.0, 0.0), false);
        // The tracked pose is 0.1 m a frame of the glide away (and 1 rad) when the trackers
        // return, then stays.
        let jump_m = 0.1 * RECOVERY_FRAMES as f32;
        let shown: Vec<Pose> = (0..RECOVERY_FRAMES + 4)
            .map(|k| r.ease(pose(jump_m, 1.0), k == 0))
            .collect();
        let mut last_x = 0.0;
        for (k, p) in shown.iter().enumerate() {
            let step = p.root_pos_world.x - last_x;
            let expected = if k < RECOVERY_FRAMES { 0.1 } else { 0.0 };
            assert!((step - expected).abs() < 1e-5, "frame {k}: moved {step}");
            last_x = p.root_pos_world.x;
        }
        let angle = |p: &Pose| p.rot_local[1].angle_between(Quat::IDENTITY);
        let half = &shown[RECOVERY_FRAMES / 2 - 1];
        assert!(
            (angle(half) - 0.5).abs() < 1e-4,
            "half way after half the frames: {}",
            angle(half)
        );
        assert!(
            (angle(&shown[RECOVERY_FRAMES - 1]) - 1.0).abs() < 1e-5,
            "on the new pose"
        );
        assert_eq!(
            shown[RECOVERY_FRAMES + 3].root_pos_world,
            Vec3::new(jump_m, 1.0, 0.0)
        );
    }

    #[test]
    fn without_a_return_the_pose_passes_unchanged() {
        let mut r = Recovery::default();
        for k in 0..5 {
            let p = pose(k as f32, k as f32 * 0.1);
            assert_eq!(r.ease(p.clone(), false), p);
        }
        let first_weight = (RECOVERY_FRAMES - 1) as f32 / RECOVERY_FRAMES as f32;
        assert_eq!(
            r.ease(pose(9.0, 0.0), true).root_pos_world.x,
            9.0 - 5.0 * first_weight,
            "glides from the last shown"
        );
    }
}
