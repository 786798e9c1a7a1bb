//! [`LimbChain`]: which three joints of a skeleton form a two-bone limb.

use glam::Vec3;
use tracksuit_math::Skeleton;

use crate::IkError;

/// Three joints of a skeleton forming a two-bone limb, and where the mid joint bends by default.
///
/// `mid` must be below `root` and `end` below `mid` (direct children on the character; joints in
/// between are carried along rigidly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbChain {
    /// Upper joint: hip or shoulder (`left_upper_leg`, `left_upper_arm`).
    pub root: usize,
    /// Middle joint: knee or elbow.
    pub mid: usize,
    /// End joint: ankle or wrist (the foot or hand joint).
    pub end: usize,
    /// The direction the mid joint sticks out toward when bent, in the root joint's frame: used
    /// when the limb is straight and the pose says nothing. Knees point forward (+Z), elbows back
    /// (-Z) on the character, whose joint frames are world-aligned in the T-pose.
    pub default_pole_in_root: Vec3,
}

impl LimbChain {
    /// A chain from joint indices, checked against `skeleton`.
    pub fn new(
        skeleton: &Skeleton,
        root: usize,
        mid: usize,
        end: usize,
        default_pole_in_root: Vec3,
    ) -> Result<Self, IkError> {
        for index in [root, mid, end] {
            if index >= skeleton.len() {
                return Err(IkError::JointOutOfRange {
                    index,
                    len: skeleton.len(),
                });
            }
        }
        check_below(skeleton, root, mid)?;
        check_below(skeleton, mid, end)?;
        Ok(Self {
            root,
            mid,
            end,
            default_pole_in_root,
        })
    }

    /// A chain from joint names.
    pub fn from_names(
        skeleton: &Skeleton,
        root: &str,
        mid: &str,
        end: &str,
        default_pole_in_root: Vec3,
    ) -> Result<Self, IkError> {
        let find = |name: &str| skeleton.require(name);
        Self::new(
            skeleton,
            find(root)?,
            find(mid)?,
            find(end)?,
            default_pole_in_root,
        )
    }

    /// The character's left leg: `left_upper_leg`, `left_lower_leg`, `left_foot`; knee forward.
    pub fn left_leg(skeleton: &Skeleton) -> Result<Self, IkError> {
        Self::from_names(
            skeleton,
            "left_upper_leg",
            "left_lower_leg",
            "left_foot",
            Vec3::Z,
        )
    }

    /// The character's right leg: `right_upper_leg`, `right_lower_leg`, `right_foot`; knee forward.
    pub fn right_leg(skeleton: &Skeleton) -> Result<Self, IkError> {
        Self::from_names(
            skeleton,
            "right_upper_leg",
            "right_lower_leg",
            "right_foot",
            Vec3::Z,
        )
    }

    /// The character's left arm: `left_upper_arm`, `left_lower_arm`, `left_hand`; elbow back.
    pub fn left_arm(skeleton: &Skeleton) -> Result<Self, IkError> {
        Self::from_names(
            skeleton,
            "left_upper_arm",
            "left_lower_arm",
            "left_hand",
            -Vec3::Z,
        )
    }

    /// The character's right arm: `right_upper_arm`, `right_lower_arm`, `right_hand`; elbow back.
    pub fn right_arm(skeleton: &Skeleton) -> Result<Self, IkError> {
        Self::from_names(
            skeleton,
            "right_upper_arm",
            "right_lower_arm",
            "right_hand",
            -Vec3::Z,
        )
    }

    /// How far from its root the chain reaches on `skeleton`, metres: 99.9 % of its two
    /// bones' length, so a target this close counts as reached without a locked-straight
    /// joint (the root and shoulder reach steps share it).
    pub fn reach_m(&self, skeleton: &Skeleton) -> f32 {
        let offsets = skeleton.offsets_in_parent();
        REACH_FRACTION * (offsets[self.mid].length() + offsets[self.end].length())
    }
}

/// The fraction of a chain's length within which a target counts as reached.
const REACH_FRACTION: f32 = 0.999;

/// Ok when `descendant` is strictly below `ancestor`.
fn check_below(skeleton: &Skeleton, ancestor: usize, descendant: usize) -> Result<(), IkError> {
    let parents = skeleton.parents();
    let mut joint = parents.get(descendant).copied().flatten();
    while let Some(j) = joint {
        if j == ancestor {
            return Ok(());
        }
        joint = parents.get(j).copied().flatten();
    }
    let name = |i: usize| skeleton.names().get(i).cloned().unwrap_or_default();
    Err(IkError::NotAChain {
        ancestor: name(ancestor),
        descendant: name(descendant),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracksuit_math::character;

    #[test]
    fn character_limbs_resolve() {
        let s = character::skeleton();
        let leg = LimbChain::left_leg(&s).unwrap();
        assert_eq!(leg.root, s.index_of("left_upper_leg").unwrap());
        assert_eq!(leg.end, s.index_of("left_foot").unwrap());
        for chain in [
            LimbChain::right_leg(&s),
            LimbChain::left_arm(&s),
            LimbChain::right_arm(&s),
        ] {
            assert!(chain.is_ok());
        }
    }

    #[test]
    fn bad_chains_are_errors() {
        let s = character::skeleton();
        assert_eq!(
            LimbChain::from_names(&s, "left_upper_leg", "nope", "left_foot", Vec3::Z),
            Err(IkError::MissingJoint(tracksuit_math::MissingJoint::new(
                "nope"
            )))
        );
        assert!(matches!(
            LimbChain::from_names(&s, "left_upper_arm", "left_lower_leg", "left_foot", Vec3::Z),
            Err(IkError::NotAChain { .. })
        ));
        assert!(matches!(
            LimbChain::new(&s, 0, 1, 999, Vec3::Z),
            Err(IkError::JointOutOfRange { index: 999, .. })
        ));
    }
}
