//! [`Channel`]: one animated degree of freedom of a BVH joint.

use glam::Vec3;

/// One animated degree of freedom of a joint, as named on a BVH `CHANNELS` line.
///
/// Position channels are in file units; rotation channels are in degrees in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Translation along X.
    Xposition,
    /// Translation along Y.
    Yposition,
    /// Translation along Z.
    Zposition,
    /// Rotation about X (degrees in the file).
    Xrotation,
    /// Rotation about Y (degrees in the file).
    Yrotation,
    /// Rotation about Z (degrees in the file).
    Zrotation,
}

impl Channel {
    /// All six channels, positions first.
    pub const ALL: [Channel; 6] = [
        Channel::Xposition,
        Channel::Yposition,
        Channel::Zposition,
        Channel::Xrotation,
        Channel::Yrotation,
        Channel::Zrotation,
    ];

    /// Parses a channel keyword as written in a BVH file (`Xposition`, `Zrotation`, ...).
    ///
    /// Matching is case-insensitive, since some exporters write `XPOSITION` or `xrotation`.
    pub fn from_keyword(word: &str) -> Option<Channel> {
        Channel::ALL
            .into_iter()
            .find(|channel| channel.keyword().eq_ignore_ascii_case(word))
    }

    /// The keyword for this channel as written in a BVH file.
    pub fn keyword(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// True for `Xposition`, `Yposition` and `Zposition`.
    pub fn is_position(self) -> bool {
        matches!(
            self,
            Channel::Xposition | Channel::Yposition | Channel::Zposition
        )
    }

    /// True for `Xrotation`, `Yrotation` and `Zrotation`.
    pub fn is_rotation(self) -> bool {
        !self.is_position()
    }

    /// The axis index this channel acts on: 0 for X, 1 for Y, 2 for Z.
    pub fn axis_index(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }

    /// The unit vector of this channel's axis.
    pub fn axis(self) -> Vec3 {
        match self.axis_index() {
            0 => Vec3::X,
            1 => Vec3::Y,
            _ => Vec3::Z,
        }
    }

    /// The rotation channel about the given axis index (0 = X, 1 = Y, anything else = Z).
    pub fn rotation_about(axis_index: usize) -> Channel {
        match axis_index {
            0 => Channel::Xrotation,
            1 => Channel::Yrotation,
            _ => Channel::Zrotation,
        }
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.keyword())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_round_trip() {
        for channel in Channel::ALL {
            assert_eq!(Channel::from_keyword(channel.keyword()), Some(channel));
        }
        assert_eq!(Channel::from_keyword("XROTATION"), Some(Channel::Xrotation));
        assert_eq!(Channel::from_keyword("Wrotation"), None);
    }

    #[test]
    fn axes_match_names() {
        assert_eq!(Channel::Yposition.axis(), Vec3::Y);
        assert_eq!(Channel::Zrotation.axis_index(), 2);
        assert!(Channel::Xposition.is_position());
        assert!(Channel::Xrotation.is_rotation());
        assert_eq!(Channel::rotation_about(1), Channel::Yrotation);
    }
}
