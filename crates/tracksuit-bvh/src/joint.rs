//! [`BvhJoint`]: one joint of a BVH hierarchy.

use glam::Vec3;

use crate::channel::Channel;

/// One joint of a BVH hierarchy (`ROOT` or `JOINT` block).
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// Joint name as written after `ROOT` / `JOINT` (may contain `:`, e.g. `mixamorig:Hips`).
    pub name: String,
    /// Index of the parent joint in [`crate::Bvh::joints`]; `None` for a root.
    ///
    /// Joints are in file order, so a parent always comes before its children.
    pub parent: Option<usize>,
    /// The joint's `OFFSET` from its parent, in file units.
    pub offset: Vec3,
    /// The joint's channels in file order (any order, any subset of the six).
    pub channels: Vec<Channel>,
    /// The `End Site` offset, in file units, if the joint has an `End Site` block.
    pub end_site: Option<Vec3>,
}

impl BvhJoint {
    /// A joint with the given name, parent, offset and channels and no end site.
    pub fn new(
        name: impl Into<String>,
        parent: Option<usize>,
        offset: Vec3,
        channels: Vec<Channel>,
    ) -> Self {
        BvhJoint {
            name: name.into(),
            parent,
            offset,
            channels,
            end_site: None,
        }
    }

    /// True if any of the joint's channels is a position channel.
    pub fn has_position_channels(&self) -> bool {
        self.channels.iter().any(|channel| channel.is_position())
    }

    /// The joint's rotation channels, in file order.
    pub fn rotation_channels(&self) -> impl Iterator<Item = Channel> + '_ {
        self.channels
            .iter()
            .copied()
            .filter(|channel| channel.is_rotation())
    }
}
