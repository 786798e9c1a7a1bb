//! Feet against the floor: the lowest point of each foot per frame, the floor at y = 0 (mocap
//! data and VR tracking spaces put it there).
//!
//! A foot's points (heel, ball, toe tip, the heel's depth from the skeleton's own foot) are
//! [`tracksuit_math::Foot`]'s, the ones the engine's floor step keeps above the floor.

use glam::Vec3;
use tracksuit_math::{Foot, JointTransform};

/// A foot point lower than this under the floor counts as through it (5 mm).
pub const FLOOR_TOLERANCE_M: f32 = 0.005;
/// A foot counts as planted with its lowest point below this height ...
pub const PLANTED_HEIGHT_M: f32 = 0.10;
/// ... and its foot joint slower than this, horizontally and vertically.
pub const PLANTED_SPEED_M_PER_S: f32 = 0.3;

/// The feet of a motion against the floor.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FloorContact {
    /// Frames measured.
    pub frames: usize,
    /// Frames with any foot point more than [`FLOOR_TOLERANCE_M`] under the floor.
    pub frames_below: usize,
    /// The deepest any foot point went under the floor (0 when none did), metres.
    pub worst_depth_m: f32,
    /// Foot-frames counted as planted (low and slow).
    pub planted: usize,
    /// The mean lowest-point height of planted feet, metres (0 when none was planted).
    pub mean_planted_sole_m: f32,
}

impl FloorContact {
    /// `frames_below / frames` (0 for no frames).
    pub fn fraction_below(&self) -> f64 {
        self.frames_below as f64 / self.frames.max(1) as f64
    }

    /// Adds `other`'s frames (another clip) to these: counts summed, the worst of the two
    /// depths, the planted mean weighted by planted foot-frames.
    pub fn add(&mut self, other: &FloorContact) {
        let planted = self.planted + other.planted;
        if planted > 0 {
            let sum = f64::from(self.mean_planted_sole_m) * self.planted as f64
                + f64::from(other.mean_planted_sole_m) * other.planted as f64;
            self.mean_planted_sole_m = (sum / planted as f64) as f32;
        }
        self.planted = planted;
        self.frames += other.frames;
        self.frames_below += other.frames_below;
        self.worst_depth_m = self.worst_depth_m.max(other.worst_depth_m);
    }
}

/// The lowest foot point of one frame over `feet` (world y; `None` when no foot was found).
pub fn lowest_foot_point_m(joints: &[JointTransform], feet: &[Foot]) -> Option<f32> {
    feet.iter()
        .filter_map(|f| f.lowest_y(joints))
        .reduce(f32::min)
}

/// Floor contact of `frames` (per-frame world transforms at `fps`) for `feet`.
pub fn floor_contact(frames: &[Vec<JointTransform>], feet: &[Foot], fps: f32) -> FloorContact {
    let mut out = FloorContact::default();
    let mut sole_sum = 0.0f64;
    let max_step_m = PLANTED_SPEED_M_PER_S / fps.max(1e-3);
    for (k, joints) in frames.iter().enumerate() {
        let Some(lowest) = lowest_foot_point_m(joints, feet) else {
            continue;
        };
        out.frames += 1;
        if lowest < -FLOOR_TOLERANCE_M {
            out.frames_below += 1;
        }
        out.worst_depth_m = out.worst_depth_m.max(-lowest);
        let previous = k.checked_sub(1).and_then(|p| frames.get(p));
        for foot in feet {
            let Some(sole) = foot.lowest_y(joints) else {
                continue;
            };
            let slow = previous
                .and_then(|p| p.get(foot.foot))
                .zip(joints.get(foot.foot))
                .is_some_and(|(a, b)| step_is_slow(a.pos_world, b.pos_world, max_step_m));
            if slow && sole < PLANTED_HEIGHT_M {
                out.planted += 1;
                sole_sum += f64::from(sole);
            }
        }
    }
    if out.planted > 0 {
        out.mean_planted_sole_m = (sole_sum / out.planted as f64) as f32;
    }
    out
}

fn step_is_slow(a: Vec3, b: Vec3, max_step_m: f32) -> bool {
    let d = b - a;
    d.x.hypot(d.z) < max_step_m && d.y.abs() < max_step_m
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use tracksuit_math::{Pose, Skeleton, character, forward_kinematics};

    fn posed(lift_m: f32, toes_down_rad: f32) -> (Skeleton, Vec<JointTransform>) {
        let s = character::skeleton();
        let foot = s.index_of("left_foot").unwrap();
        let rest = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        let standing_y = 0.07 - rest[foot].pos_world.y;
        let mut pose = Pose::rest(s.len(), Vec3::new(0.0, standing_y + lift_m, 0.0));
        pose.rot_local[foot] = Quat::from_rotation_x(toes_down_rad);
        let fk = forward_kinematics(&s, &pose);
        (s, fk)
    }

    #[test]
    fn the_rest_pose_stands_on_the_floor_with_the_character_ankle_height() {
        let (s, fk) = posed(0.0, 0.0);
        let feet = Foot::both(&s).unwrap();
        assert!((feet[0].ankle_height_m() - 0.07).abs() < 1e-5);
        let lowest = lowest_foot_point_m(&fk, &feet).unwrap();
        assert!(lowest.abs() < 1e-5, "rest feet on the floor: {lowest}");
    }

    #[test]
    fn toes_pointing_down_go_through_the_floor_and_are_counted() {
        let (s, fk) = posed(0.0, 0.3);
        let feet = Foot::both(&s).unwrap();
        let lowest = lowest_foot_point_m(&fk, &feet).unwrap();
        assert!(lowest < -0.03, "toe tip under the floor: {lowest}");
        let contact = floor_contact(&[fk.clone(), fk], &feet, 30.0);
        assert_eq!(contact.frames_below, 2);
        assert!((contact.worst_depth_m + lowest).abs() < 1e-6);
        assert_eq!(contact.planted, 2, "the second frame, both feet still");
        assert!((contact.fraction_below() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_floating_still_body_is_planted_at_its_height() {
        let (s, fk) = posed(0.04, 0.0);
        let feet = Foot::both(&s).unwrap();
        let contact = floor_contact(&[fk.clone(), fk], &feet, 30.0);
        assert_eq!(contact.frames_below, 0);
        assert_eq!(contact.worst_depth_m, 0.0);
        assert!((contact.mean_planted_sole_m - 0.04).abs() < 1e-5);
        let mut total = contact;
        total.add(&FloorContact {
            frames: 2,
            frames_below: 1,
            worst_depth_m: 0.02,
            planted: 2,
            mean_planted_sole_m: 0.0,
        });
        assert_eq!((total.frames, total.frames_below, total.planted), (4, 1, 4));
        assert!(
            (total.mean_planted_sole_m - 0.02).abs() < 1e-6,
            "weighted mean"
        );
        assert_eq!(total.worst_depth_m, 0.02);
    }
}
