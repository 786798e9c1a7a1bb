//! [`FootLock`]: planted feet stay planted. The foot IK pins each ankle to its tracker; under
//! tracker noise that makes a standing foot slide with the noise. While an ankle target is
//! low and slow (in contact with the floor), its horizontal position and its
//! rotation are held where the contact began; when the foot lifts or moves on, the target
//! glides back to the tracker over a short release instead of jumping. "Low" is relative to
//! the lowest an ankle has been in the stream (the floor as the trackers see it, whatever the
//! ankle height of the wearer or the floor level of the tracking space).

use glam::Vec3;
use tracksuit_trackers::{TrackerPose, TrackerRole};

/// Contact starts within this height above the lowest ankle position seen ...
const CONTACT_ABOVE_LOWEST_M: f32 = 0.04;
/// ... and below this horizontal speed of the ankle target.
const CONTACT_SPEED_M_PER_S: f32 = 0.3;
/// A lock is let go once the tracker is this far from it (a real step, not noise).
const MAX_DRIFT_M: f32 = 0.05;
/// Time to glide from a released lock back onto the tracker.
const RELEASE_SECS: f32 = 0.15;

/// The two ankles, in [`TrackerRole`] order.
const ANKLES: [TrackerRole; 2] = [TrackerRole::LeftAnkle, TrackerRole::RightAnkle];

/// One ankle's lock.
#[derive(Debug, Clone, Copy, Default)]
struct Foot {
    /// The live target of the previous frame (for its speed).
    previous_pos_world: Option<Vec3>,
    /// The held pose while in contact.
    locked: Option<TrackerPose>,
    /// The pose released last, and how far (0..1) the glide back to the tracker has come.
    releasing: Option<(TrackerPose, f32)>,
}

/// Contact-aware ankle targets for the foot IK.
#[derive(Debug, Clone, Default)]
pub struct FootLock {
    /// The lowest ankle height seen so far (either foot).
    lowest_y: Option<f32>,
    feet: [Foot; 2],
}

impl FootLock {
    /// Forgets the stream (floor and both feet).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Lets both feet go at once, keeping the floor: after a dropout the returned ankles are
    /// elsewhere, and the pose's own recovery (`Recovery`) glides the feet there, so a lock's
    /// release glide on top of it would move them twice.
    pub fn release(&mut self) {
        self.feet = Default::default();
    }

    /// Whether each foot (left, right) is planted: held where it touched down.
    pub fn planted(&self) -> [bool; 2] {
        self.feet.each_ref().map(|f| f.locked.is_some())
    }

    /// `targets` with each ankle held while planted; call once per frame, in order.
    pub fn apply(
        &mut self,
        targets: &[TrackerPose; TrackerRole::COUNT],
        dt_secs: f32,
    ) -> [TrackerPose; TrackerRole::COUNT] {
        let lowest = ANKLES
            .iter()
            .map(|r| targets[r.index()].pos_world.y)
            .fold(self.lowest_y.unwrap_or(f32::INFINITY), f32::min);
        self.lowest_y = Some(lowest);
        let mut out = *targets;
        for (foot, role) in self.feet.iter_mut().zip(ANKLES) {
            out[role.index()] = foot.step(
                targets[role.index()],
                dt_secs,
                lowest + CONTACT_ABOVE_LOWEST_M,
            );
        }
        out
    }
}

impl Foot {
    fn step(&mut self, live: TrackerPose, dt_secs: f32, contact_height_m: f32) -> TrackerPose {
        let speed = self.previous_pos_world.map_or(f32::INFINITY, |p| {
            horizontal(live.pos_world - p) / dt_secs.max(1e-6)
        });
        self.previous_pos_world = Some(live.pos_world);
        let planted = live.pos_world.y < contact_height_m && speed < CONTACT_SPEED_M_PER_S;
        let drifted = self
            .locked
            .is_some_and(|l| horizontal(live.pos_world - l.pos_world) > MAX_DRIFT_M);
        match self.locked {
            Some(lock) if planted && !drifted => return held(lock, live),
            Some(lock) => {
                self.locked = None;
                self.releasing = Some((held(lock, live), 0.0));
            }
            None if planted && self.releasing.is_none() => {
                self.locked = Some(live);
                return live;
            }
            None => {}
        }
        self.glide(live, dt_secs)
    }

    /// The target gliding from the released lock back onto `live`.
    fn glide(&mut self, live: TrackerPose, dt_secs: f32) -> TrackerPose {
        let Some((from, t)) = self.releasing else {
            return live;
        };
        let t = (t + dt_secs / RELEASE_SECS).min(1.0);
        self.releasing = if t < 1.0 { Some((from, t)) } else { None };
        from.interpolate(&live, t)
    }
}

/// The lock's horizontal position and rotation at the live height.
fn held(lock: TrackerPose, live: TrackerPose) -> TrackerPose {
    TrackerPose::new(
        Vec3::new(lock.pos_world.x, live.pos_world.y, lock.pos_world.z),
        lock.rot_world,
    )
}

fn horizontal(v: Vec3) -> f32 {
    v.x.hypot(v.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn frame(left: Vec3) -> [TrackerPose; TrackerRole::COUNT] {
        let mut t = [TrackerPose::IDENTITY; TrackerRole::COUNT];
        t[TrackerRole::LeftAnkle.index()] = TrackerPose::new(left, Quat::IDENTITY);
        t[TrackerRole::RightAnkle.index()] =
            TrackerPose::new(Vec3::new(0.2, 0.5, 0.0), Quat::IDENTITY);
        t
    }

    #[test]
    fn a_planted_foot_holds_through_noise_and_lets_go_smoothly() {
        let mut lock = FootLock::default();
        let dt = 1.0 / 30.0;
        let start = Vec3::new(0.0, 0.07, 0.0);
        lock.apply(&frame(start), dt);
        let first = lock.apply(&frame(start), dt)[TrackerRole::LeftAnkle.index()].pos_world;
        for k in 0..20 {
            let jitter = Vec3::new(if k % 2 == 0 { 0.004 } else { -0.004 }, 0.0, 0.003);
            let out =
                lock.apply(&frame(start + jitter), dt)[TrackerRole::LeftAnkle.index()].pos_world;
            assert!(horizontal(out - first) < 1e-6, "held at frame {k}");
            assert_eq!(
                lock.planted(),
                [true, false],
                "the still left foot planted, the raised right not"
            );
        }
        let mut previous = first;
        for k in 1..=10 {
            let moved = start + Vec3::new(0.03 * k as f32, 0.05 * k as f32, 0.0);
            let out = lock.apply(&frame(moved), dt)[TrackerRole::LeftAnkle.index()].pos_world;
            assert!(
                (out - previous).length() < 0.12,
                "no jump when released (frame {k})"
            );
            previous = out;
        }
        let live = start + Vec3::new(0.3, 0.5, 0.0);
        assert!(
            (previous - live).length() < 1e-5,
            "back on the tracker after the release"
        );
        assert!(!lock.planted()[0], "the lifted foot is not planted");
    }

    #[test]
    fn release_lets_go_at_once_and_keeps_the_floor() {
        let mut lock = FootLock::default();
        let dt = 1.0 / 30.0;
        let start = Vec3::new(0.0, 0.07, 0.0);
        for _ in 0..3 {
            lock.apply(&frame(start), dt);
        }
        lock.release();
        let far = start + Vec3::new(1.0, 0.0, 0.0);
        let out = lock.apply(&frame(far), dt)[TrackerRole::LeftAnkle.index()].pos_world;
        assert!(
            (out - far).length() < 1e-6,
            "on the tracker at once, no glide from the old lock"
        );
        assert_eq!(lock.lowest_y, Some(0.07), "the floor is kept");
    }

    #[test]
    fn a_swinging_foot_is_never_held() {
        let mut lock = FootLock::default();
        for k in 0..30 {
            let p = Vec3::new(0.05 * k as f32, 0.06, 0.0);
            let out = lock.apply(&frame(p), 1.0 / 30.0)[TrackerRole::LeftAnkle.index()].pos_world;
            assert!(
                (out - p).length() < 1e-6,
                "1.5 m/s is a step, not a contact"
            );
        }
    }
}
