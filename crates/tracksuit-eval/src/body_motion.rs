//! [`BodyMotion`]: the 21 body joints of a motion, world transforms and local rotations per
//! frame: what every score of this crate compares.

use glam::Quat;

use tracksuit_math::{JointTransform, MissingJoint, Pose, Skeleton, character, forward_kinematics};
use tracksuit_metrics::{foot_skating, jitter, mpjpe_cm, mpjre_deg};
use tracksuit_trackers::TrackerRole;

/// Index in [`character::BODY_JOINTS`] of each tracked joint, in [`TrackerRole::ALL`] order
/// (head, pelvis, left hand, right hand, left foot, right foot).
const TRACKED_IN_BODY: [usize; TrackerRole::COUNT] = [4, 0, 8, 12, 15, 19];

/// Index in [`character::BODY_JOINTS`] of the toes (foot skating).
const TOES_IN_BODY: [usize; 2] = [16, 20];

/// The body joints of a motion, frame by frame.
#[derive(Debug, Clone, Default)]
pub struct BodyMotion {
    /// World transform of each body joint ([`character::BODY_JOINTS`] order), per frame.
    pub world: Vec<Vec<JointTransform>>,
    /// Local rotation of each body joint, per frame.
    pub rot_local: Vec<Vec<Quat>>,
}

/// Errors, smoothness and foot skating of one motion against the truth.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotionScore {
    /// Mean per-joint position error of the body joints, cm.
    pub mpjpe_cm: f64,
    /// Mean geodesic local rotation error of the body joints, degrees.
    pub mpjre_deg: f64,
    /// Mean jerk of the body joints, 10^2 m/s^3.
    pub jitter: f64,
    /// Foot skating FS1 (eq. 7, H = 25 cm), cm per frame.
    pub fs1: f64,
    /// Foot skating FS2 (contact from the truth), cm per frame.
    pub fs2: f64,
}

/// Where the body joints sit in a skeleton of the character's topology.
#[derive(Debug, Clone)]
pub struct BodyJoints {
    indices: Vec<usize>,
}

impl BodyJoints {
    /// The body joints of `skeleton`, or the first it lacks.
    pub fn of(skeleton: &Skeleton) -> Result<Self, MissingJoint> {
        Ok(Self {
            indices: character::indices_of(skeleton, &character::BODY_JOINTS)?,
        })
    }

    /// The body joints of one frame: its world transforms (all joints) and its pose.
    pub fn select(
        &self,
        world: &[JointTransform],
        pose: &Pose,
    ) -> (Vec<JointTransform>, Vec<Quat>) {
        let pick_world = self
            .indices
            .iter()
            .map(|&j| world.get(j).copied().unwrap_or(JointTransform::IDENTITY))
            .collect();
        let pick_rot = self
            .indices
            .iter()
            .map(|&j| pose.rot_local.get(j).copied().unwrap_or(Quat::IDENTITY))
            .collect();
        (pick_world, pick_rot)
    }
}

impl BodyMotion {
    /// The body joints of `poses` on `skeleton`.
    pub fn of_poses(skeleton: &Skeleton, poses: &[Pose]) -> Result<Self, MissingJoint> {
        let joints = BodyJoints::of(skeleton)?;
        let mut motion = Self::default();
        for pose in poses {
            motion.push(joints.select(&forward_kinematics(skeleton, pose), pose));
        }
        Ok(motion)
    }

    /// Appends one frame's body joints (world transforms, local rotations).
    pub fn push(&mut self, (world, rot): (Vec<JointTransform>, Vec<Quat>)) {
        self.world.push(world);
        self.rot_local.push(rot);
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.world.len()
    }

    /// True without frames.
    pub fn is_empty(&self) -> bool {
        self.world.is_empty()
    }

    /// Frames `range` of the motion.
    pub fn slice(&self, range: std::ops::Range<usize>) -> BodyMotion {
        BodyMotion {
            world: self.world[range.clone()].to_vec(),
            rot_local: self.rot_local[range].to_vec(),
        }
    }

    /// World position of the joint under tracker `role` at `frame`.
    pub fn tracked_position(&self, frame: usize, role: TrackerRole) -> Option<glam::Vec3> {
        let joint = self.world.get(frame)?.get(TRACKED_IN_BODY[role.index()])?;
        Some(joint.pos_world)
    }

    /// This motion (same length, frame for frame) scored against `truth` at `fps`.
    pub fn score(&self, truth: &BodyMotion, fps: f64) -> MotionScore {
        let all: Vec<usize> = (0..character::BODY_JOINTS.len()).collect();
        let fs = foot_skating(&self.world, &truth.world, &TOES_IN_BODY);
        MotionScore {
            mpjpe_cm: mpjpe_cm(&self.world, &truth.world, &all),
            mpjre_deg: mpjre_deg(&self.rot_local, &truth.rot_local, &all),
            jitter: jitter(&self.world, &all, fps),
            fs1: fs.fs1_cm,
            fs2: fs.fs2_cm,
        }
    }

    /// Position error only (cheap: the time-shift search).
    pub fn mpjpe_cm(&self, truth: &BodyMotion) -> f64 {
        let all: Vec<usize> = (0..character::BODY_JOINTS.len()).collect();
        mpjpe_cm(&self.world, &truth.world, &all)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn tracked_and_toe_slots_name_the_right_joints() {
        for (role, slot) in TrackerRole::ALL.iter().zip(TRACKED_IN_BODY) {
            assert_eq!(
                character::BODY_JOINTS[slot],
                character::TRACKED_JOINTS[role.index()]
            );
        }
        assert_eq!(character::BODY_JOINTS[TOES_IN_BODY[0]], "left_toes");
        assert_eq!(character::BODY_JOINTS[TOES_IN_BODY[1]], "right_toes");
    }

    #[test]
    fn a_motion_scores_zero_against_itself_and_a_shift_shows() {
        let skeleton = character::skeleton();
        let poses: Vec<Pose> = (0..8)
            .map(|k| Pose::rest(skeleton.len(), Vec3::new(0.0, 0.95, k as f32 * 0.1)))
            .collect();
        let motion = BodyMotion::of_poses(&skeleton, &poses).unwrap();
        assert_eq!(motion.len(), 8);
        let self_score = motion.score(&motion, 30.0);
        assert!(self_score.mpjpe_cm < 1e-9 && self_score.mpjre_deg < 1e-6);
        let moved: Vec<Pose> = poses
            .iter()
            .map(|p| Pose::rest(skeleton.len(), p.root_pos_world + Vec3::new(0.02, 0.0, 0.0)))
            .collect();
        let moved = BodyMotion::of_poses(&skeleton, &moved).unwrap();
        assert!(
            (moved.mpjpe_cm(&motion) - 2.0).abs() < 1e-3,
            "2 cm everywhere"
        );
    }
}
