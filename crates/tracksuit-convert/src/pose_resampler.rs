//! [`PoseResampler`]: engine frames (at their shown times) to poses at the output rate.

use tracksuit_math::Pose;

/// Turns a stream of timed poses into poses at `0, 1/fps, 2/fps, ...` after the first one,
/// interpolating between neighbours. Holds one pose, so memory stays flat.
#[derive(Debug, Clone)]
pub struct PoseResampler {
    fps: f64,
    start_secs: Option<f64>,
    next_index: u64,
    previous: Option<(f64, Pose)>,
}

impl PoseResampler {
    /// A resampler to `fps` frames per second (finite and positive: the caller checks).
    pub fn new(fps: f64) -> Self {
        Self {
            fps,
            start_secs: None,
            next_index: 0,
            previous: None,
        }
    }

    /// Adds the pose of `time_secs` (never earlier than the last one) and hands every output
    /// frame now due to `emit`.
    pub fn push<E>(
        &mut self,
        time_secs: f64,
        pose: Pose,
        mut emit: impl FnMut(&Pose) -> Result<(), E>,
    ) -> Result<(), E> {
        let start = *self.start_secs.get_or_insert(time_secs);
        let (before_secs, before) = self
            .previous
            .take()
            .unwrap_or_else(|| (time_secs, pose.clone()));
        loop {
            let due_secs = start + self.next_index as f64 / self.fps;
            if due_secs > time_secs + 1e-9 {
                break;
            }
            let span = time_secs - before_secs;
            let t = if span > 1e-9 {
                ((due_secs - before_secs) / span).clamp(0.0, 1.0) as f32
            } else {
                1.0
            };
            emit(&before.interpolate(&pose, t))?;
            self.next_index += 1;
        }
        self.previous = Some((time_secs, pose));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn pose_at(x: f32) -> Pose {
        Pose {
            rot_local: vec![Quat::IDENTITY],
            root_pos_world: Vec3::new(x, 0.0, 0.0),
        }
    }

    fn resample(fps: f64, times: &[f64]) -> Vec<f32> {
        let mut r = PoseResampler::new(fps);
        let mut out = Vec::new();
        for &t in times {
            r.push(t, pose_at(t as f32), |p| {
                out.push(p.root_pos_world.x);
                Ok::<(), ()>(())
            })
            .unwrap();
        }
        out
    }

    #[test]
    fn same_rate_passes_frames_through() {
        let times: Vec<f64> = (0..5).map(|k| 10.0 + k as f64 / 30.0).collect();
        let out = resample(30.0, &times);
        assert_eq!(out.len(), 5);
        assert!(
            out.iter()
                .zip(&times)
                .all(|(x, t)| (f64::from(*x) - t).abs() < 1e-5)
        );
    }

    #[test]
    fn double_rate_interpolates_and_repeated_times_are_not_repeated() {
        let out = resample(60.0, &[0.0, 0.0, 0.0, 1.0 / 30.0, 2.0 / 30.0]);
        let want = [0.0, 1.0 / 60.0, 2.0 / 60.0, 3.0 / 60.0, 4.0 / 60.0];
        assert_eq!(out.len(), want.len(), "{out:?}");
        assert!(
            out.iter().zip(want).all(|(x, w)| (x - w).abs() < 1e-5),
            "{out:?}"
        );
    }

    #[test]
    fn lower_rate_drops_frames() {
        let times: Vec<f64> = (0..31).map(|k| k as f64 / 30.0).collect();
        assert_eq!(resample(10.0, &times).len(), 11);
    }
}
