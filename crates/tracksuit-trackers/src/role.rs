//! The six tracker roles and their fixed order.

use std::fmt;
use std::str::FromStr;

use thiserror::Error;

/// The six tracker roles, in this fixed order everywhere (index 0..6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TrackerRole {
    /// Head-mounted display.
    Head,
    /// Waist / pelvis tracker.
    Pelvis,
    /// Left hand controller or wrist tracker.
    LeftWrist,
    /// Right hand controller or wrist tracker.
    RightWrist,
    /// Left ankle tracker.
    LeftAnkle,
    /// Right ankle tracker.
    RightAnkle,
}

/// Error returned when parsing a tracker role name fails; carries the bad name.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "unknown tracker role '{name}' (expected one of head, pelvis, left_wrist, right_wrist, left_ankle, right_ankle)"
)]
pub struct UnknownRoleError {
    /// The name that did not match any role.
    pub name: String,
}

impl TrackerRole {
    /// Number of roles.
    pub const COUNT: usize = 6;

    /// All roles in index order.
    pub const ALL: [TrackerRole; 6] = [
        TrackerRole::Head,
        TrackerRole::Pelvis,
        TrackerRole::LeftWrist,
        TrackerRole::RightWrist,
        TrackerRole::LeftAnkle,
        TrackerRole::RightAnkle,
    ];

    /// Position of this role in [`TrackerRole::ALL`] (0..6).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The role at `index`, or `None` if `index >= 6`.
    pub fn from_index(index: usize) -> Option<Self> {
        Self::ALL.get(index).copied()
    }

    /// Snake-case name used in files: `"head"`, `"left_wrist"`, ...
    pub fn name(self) -> &'static str {
        match self {
            TrackerRole::Head => "head",
            TrackerRole::Pelvis => "pelvis",
            TrackerRole::LeftWrist => "left_wrist",
            TrackerRole::RightWrist => "right_wrist",
            TrackerRole::LeftAnkle => "left_ankle",
            TrackerRole::RightAnkle => "right_ankle",
        }
    }

    /// Parses an exact snake-case role name (case-sensitive, no trimming).
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|role| role.name() == s)
    }
}

impl fmt::Display for TrackerRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for TrackerRole {
    type Err = UnknownRoleError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::from_name(s).ok_or_else(|| UnknownRoleError { name: s.to_owned() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_matches_order_and_names_round_trip() {
        for (i, role) in TrackerRole::ALL.into_iter().enumerate() {
            assert_eq!(role.index(), i);
            assert_eq!(TrackerRole::from_index(i), Some(role));
            assert_eq!(TrackerRole::from_name(role.name()), Some(role));
            assert_eq!(role.to_string().parse::<TrackerRole>(), Ok(role));
        }
        assert_eq!(TrackerRole::from_index(6), None);
    }

    #[test]
    fn unknown_names_are_rejected_with_the_name() {
        assert_eq!(TrackerRole::from_name("Head"), None);
        assert_eq!(TrackerRole::from_name(" head"), None);
        let err = "left_hand".parse::<TrackerRole>().unwrap_err();
        assert_eq!(err.name, "left_hand");
        assert!(err.to_string().contains("'left_hand'"));
    }
}
