//! [`compare_clips`]: one animation of the character's joints scored against another (the
//! user's path of `docs/metrics.md`: `tracksuit compare GT.bvh OUT.bvh`).

use serde::Serialize;

use tracksuit_mocap::Clip;

use crate::{BodyMotion, EvalError};

/// Largest time shift searched by [`TimeShift::Auto`] by default, frames (0.5 s at 30 fps).
pub const DEFAULT_MAX_SHIFT_FRAMES: usize = 15;

/// How the two animations are lined up in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeShift {
    /// The shift (within +-`max_frames`) with the lowest MPJPE; ties go to the smallest.
    Auto {
        /// Largest shift tried, frames.
        max_frames: usize,
    },
    /// Output frame `k + frames` is compared with truth frame `k`.
    Frames(i64),
}

/// How far an animation is from the truth, over the frames both have.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Comparison {
    /// Mean per-joint position error of the 21 body joints, world positions, cm.
    pub mpjpe_cm: f64,
    /// Mean geodesic local rotation error of the 21 body joints, degrees.
    pub mpjre_deg: f64,
    /// The shift used: output frame `k + shift_frames` against truth frame `k`.
    pub shift_frames: i64,
    /// Frames compared.
    pub frames: usize,
    /// Frame rate of the comparison (the truth's), Hz.
    pub fps: f32,
}

/// Scores `output` against `truth` (both on skeletons of the character's topology, each
/// posed with its own proportions) over the body joints, fingers and end joints left out.
/// `output` is resampled to the truth's frame rate first.
pub fn compare_clips(
    truth: &Clip,
    output: &Clip,
    shift: TimeShift,
) -> Result<Comparison, EvalError> {
    let output = output.resampled(truth.fps);
    let truth_motion = BodyMotion::of_poses(&truth.skeleton, &truth.poses)?;
    let out_motion = BodyMotion::of_poses(&output.skeleton, &output.poses)?;
    let shift_frames = match shift {
        TimeShift::Frames(frames) => frames,
        TimeShift::Auto { max_frames } => best_shift(&truth_motion, &out_motion, max_frames),
    };
    let (truth_part, out_part) =
        overlap(&truth_motion, &out_motion, shift_frames).ok_or_else(|| {
            EvalError::Input(format!(
                "no frames overlap at a shift of {shift_frames} frames"
            ))
        })?;
    let score = out_part.score(&truth_part, f64::from(truth.fps));
    Ok(Comparison {
        mpjpe_cm: score.mpjpe_cm,
        mpjre_deg: score.mpjre_deg,
        shift_frames,
        frames: truth_part.len(),
        fps: truth.fps,
    })
}

/// The frames of both at `shift` (output `k + shift` against truth `k`), `None` without any.
fn overlap(
    truth: &BodyMotion,
    output: &BodyMotion,
    shift: i64,
) -> Option<(BodyMotion, BodyMotion)> {
    let truth_len = i64::try_from(truth.len()).ok()?;
    let out_len = i64::try_from(output.len()).ok()?;
    let first = 0.max(-shift);
    let last = truth_len.min(out_len - shift);
    if last <= first {
        return None;
    }
    let truth_range = usize::try_from(first).ok()?..usize::try_from(last).ok()?;
    let out_range = usize::try_from(first + shift).ok()?..usize::try_from(last + shift).ok()?;
    Some((truth.slice(truth_range), output.slice(out_range)))
}

/// The shift within +-`max_frames` with the lowest MPJPE over at least half the shorter motion
/// (0 when none qualifies); tried from 0 outward, so ties keep the smallest shift.
fn best_shift(truth: &BodyMotion, output: &BodyMotion, max_frames: usize) -> i64 {
    let need = truth.len().min(output.len()).div_ceil(2).max(1);
    let max = i64::try_from(max_frames).unwrap_or(i64::MAX);
    let candidates = std::iter::once(0).chain((1..=max).flat_map(|s| [s, -s]));
    let mut best = (f64::INFINITY, 0);
    for shift in candidates {
        let Some((t, o)) = overlap(truth, output, shift) else {
            continue;
        };
        if t.len() < need {
            continue;
        }
        let error = o.mpjpe_cm(&t);
        if error < best.0 {
            best = (error, shift);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};
    use tracksuit_math::{Pose, character};

    /// A clip whose root walks along z and whose left knee swings, frame `k` at phase `k + lag`.
    fn swinging(frames: usize, lag: usize) -> Clip {
        let skeleton = character::skeleton();
        let knee = skeleton.index_of("left_lower_leg").unwrap();
        let poses = (0..frames)
            .map(|k| {
                let phase = (k + lag) as f32;
                let mut pose = Pose::rest(skeleton.len(), Vec3::new(0.0, 0.95, phase * 0.03));
                pose.rot_local[knee] = Quat::from_rotation_x((phase * 0.4).sin());
                pose
            })
            .collect();
        Clip {
            skeleton,
            fps: 30.0,
            poses,
        }
    }

    #[test]
    fn identical_clips_agree_at_shift_zero() {
        let clip = swinging(40, 0);
        let c = compare_clips(&clip, &clip, TimeShift::Auto { max_frames: 10 }).unwrap();
        assert_eq!(c.shift_frames, 0);
        assert_eq!(c.frames, 40);
        assert!(c.mpjpe_cm < 1e-6 && c.mpjre_deg < 0.05, "{c:?}");
    }

    #[test]
    fn the_search_finds_a_delay_and_a_fixed_shift_is_honoured() {
        let truth = swinging(60, 0);
        // Output frame k shows truth frame k - 3: three frames late.
        let late = Clip {
            poses: [vec![truth.poses[0].clone(); 3], truth.poses[..57].to_vec()].concat(),
            ..truth.clone()
        };
        let auto = compare_clips(&truth, &late, TimeShift::Auto { max_frames: 10 }).unwrap();
        assert_eq!(auto.shift_frames, 3);
        assert!(auto.mpjpe_cm < 1e-6, "{auto:?}");
        assert_eq!(auto.frames, 57);
        let fixed = compare_clips(&truth, &late, TimeShift::Frames(0)).unwrap();
        assert!(fixed.mpjpe_cm > 1.0 && fixed.mpjre_deg > 1.0, "{fixed:?}");
        assert!(compare_clips(&truth, &late, TimeShift::Frames(100)).is_err());
    }
}
