//! [`Foot`]: the points of a foot that touch the floor, one definition for the floor step
//! (`tracksuit-ik`) and the floor metric (`tracksuit-metrics`).
//!
//! A foot's points are its heel (the sole under the foot joint), its ball (the toes joint) and
//! its toe tip (the toes' end joint). The heel's depth under the ankle comes from the skeleton:
//! in the rest pose the heel lies under the foot joint at the toes joint's height, so the
//! foot-to-toes offset gives the ankle height of whichever body the skeleton measures.

use glam::Vec3;

use crate::{JointTransform, MissingJoint, Skeleton};

/// One foot's joints and heel point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    /// The foot (ankle) joint.
    pub foot: usize,
    /// The toes joint (the ball of the foot).
    pub toes: usize,
    /// The toes' end joint (the toe tip).
    pub toes_end: usize,
    /// The heel in the foot joint's frame: under it, at the toes' rest height.
    pub heel_in_foot: Vec3,
}

impl Foot {
    /// The `side` ("left" or "right") foot of a skeleton with the character's joint names
    /// (`{side}_foot`, `{side}_toes`, `{side}_toes_end`).
    pub fn of(skeleton: &Skeleton, side: &str) -> Result<Self, MissingJoint> {
        let foot = skeleton.require(&format!("{side}_foot"))?;
        let toes = skeleton.require(&format!("{side}_toes"))?;
        let toes_end = skeleton.require(&format!("{side}_toes_end"))?;
        // Rest rotations are the identity, so the rest frames are the world's axes: the heel is
        // straight under the foot joint by the toes' rest drop.
        let toes_offset = skeleton.offsets_in_parent()[toes];
        let toes_below_foot = if skeleton.parents()[toes] == Some(foot) {
            toes_offset.y
        } else {
            let rest = skeleton.rest_positions_world();
            rest[toes].y - rest[foot].y
        };
        Ok(Self {
            foot,
            toes,
            toes_end,
            heel_in_foot: Vec3::new(0.0, toes_below_foot, 0.0),
        })
    }

    /// Both feet, left then right.
    pub fn both(skeleton: &Skeleton) -> Result<[Self; 2], MissingJoint> {
        Ok([Self::of(skeleton, "left")?, Self::of(skeleton, "right")?])
    }

    /// The ankle height the skeleton gives (the heel's depth under the foot joint), metres.
    pub fn ankle_height_m(&self) -> f32 {
        self.heel_in_foot.length()
    }

    /// Heel, ball and toe tip in world space; `None` when `joints` lacks one.
    pub fn points_world(&self, joints: &[JointTransform]) -> Option<[Vec3; 3]> {
        let foot = joints.get(self.foot)?;
        Some([
            foot.transform_point(self.heel_in_foot),
            joints.get(self.toes)?.pos_world,
            joints.get(self.toes_end)?.pos_world,
        ])
    }

    /// The lowest of the foot's points (world y); `None` when `joints` lacks one.
    pub fn lowest_y(&self, joints: &[JointTransform]) -> Option<f32> {
        self.points_world(joints)
            .map(|p| p.iter().map(|v| v.y).fold(f32::INFINITY, f32::min))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Pose, character, forward_kinematics};

    #[test]
    fn the_character_stands_on_its_heels_balls_and_toe_tips() {
        let s = character::skeleton();
        let feet = Foot::both(&s).unwrap();
        let rest = forward_kinematics(&s, &Pose::rest(s.len(), Vec3::ZERO));
        let floor = rest[feet[0].toes_end].pos_world.y;
        for foot in feet {
            assert!((foot.ankle_height_m() - 0.07).abs() < 1e-5);
            for p in foot.points_world(&rest).unwrap() {
                assert!((p.y - floor).abs() < 1e-5, "flat on the rest floor: {p}");
            }
        }
        let taller = s.with_offsets(
            s.offsets_in_parent()
                .iter()
                .zip(s.names())
                .map(|(o, n)| if n.ends_with("_toes") { *o * 1.5 } else { *o })
                .collect(),
        );
        let taller = Foot::of(&taller.unwrap(), "left").unwrap();
        assert!(
            (taller.ankle_height_m() - 0.105).abs() < 1e-5,
            "the skeleton's own ankle"
        );
    }

    #[test]
    fn a_skeleton_without_feet_names_the_missing_joint() {
        let s = Skeleton::new(vec!["pelvis".into()], vec![None], vec![Vec3::ZERO]).unwrap();
        assert!(
            Foot::of(&s, "left")
                .unwrap_err()
                .to_string()
                .contains("left_foot")
        );
    }
}
