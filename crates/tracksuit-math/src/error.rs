//! [`MissingJoint`]: the one error for "this skeleton has no joint of that name", shared by
//! every crate that looks joints up by name (features, IK, mocap, the engine, eval).

use tracksuit_fs::escape::Escaped;

/// A joint looked up by name is not in the skeleton. The name is displayed with its control
/// characters escaped: it may come from a file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the skeleton has no joint named `{}`", Escaped(name))]
pub struct MissingJoint {
    /// The name looked for.
    pub name: String,
}

impl MissingJoint {
    /// The error for `name`.
    pub fn new(name: impl Into<String>) -> Self {
        Self { name: name.into() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_joint_with_control_characters_escaped() {
        let message = MissingJoint::new("left_hand\u{1b}]0;x\u{7}").to_string();
        assert!(message.contains("left_hand\\x1b]0;x\\x07"), "{message}");
        assert!(!message.chars().any(char::is_control), "{message}");
    }

    #[test]
    fn every_lookup_by_name_gives_it() {
        let skeleton = crate::character::skeleton();
        assert_eq!(skeleton.require("pelvis"), Ok(0));
        assert_eq!(skeleton.require("tail"), Err(MissingJoint::new("tail")));
        assert_eq!(
            crate::character::indices_of(&skeleton, &["head", "wing"]),
            Err(MissingJoint::new("wing"))
        );
        let tiny = crate::Skeleton::new(vec!["pelvis".into()], vec![None], vec![glam::Vec3::ZERO])
            .unwrap();
        assert_eq!(
            crate::character::tracked_joint_indices(&tiny),
            Err(MissingJoint::new("head"))
        );
    }
}
