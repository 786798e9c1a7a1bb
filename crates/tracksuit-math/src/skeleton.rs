//! [`Skeleton`]: a joint hierarchy as plain arrays sorted parents-first.

use glam::Vec3;

use crate::MissingJoint;

/// Why a skeleton could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SkeletonError {
    /// The arrays have different lengths.
    #[error(
        "skeleton arrays differ in length: {names} names, {parents} parents, {offsets} offsets"
    )]
    LengthMismatch {
        /// Number of names.
        names: usize,
        /// Number of parents.
        parents: usize,
        /// Number of offsets.
        offsets: usize,
    },
    /// A joint's parent is not before it (or a non-first joint has no parent).
    #[error(
        "joint {index} ({name}) has parent {parent:?}; parents must come first and only joint 0 is a root"
    )]
    NotParentsFirst {
        /// Index of the joint.
        index: usize,
        /// Its name.
        name: String,
        /// Its parent.
        parent: Option<usize>,
    },
    /// Two joints share a name.
    #[error("joint name {0:?} appears twice")]
    DuplicateName(String),
    /// An offset is NaN or infinite.
    #[error("joint {0} has a non-finite offset")]
    NonFiniteOffset(String),
    /// The skeleton has no joints.
    #[error("a skeleton needs at least one joint")]
    Empty,
}

/// A joint hierarchy: `parents[i] < i` for every joint but the root (joint 0).
///
/// `offsets_in_parent[i]` is joint `i`'s rest position in its parent's frame (metres);
/// the root's offset is its rest position in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    offsets_in_parent: Vec<Vec3>,
}

impl Skeleton {
    /// Builds a skeleton, checking that it is sorted parents-first with a single root.
    pub fn new(
        names: Vec<String>,
        parents: Vec<Option<usize>>,
        offsets_in_parent: Vec<Vec3>,
    ) -> Result<Self, SkeletonError> {
        if names.len() != parents.len() || names.len() != offsets_in_parent.len() {
            return Err(SkeletonError::LengthMismatch {
                names: names.len(),
                parents: parents.len(),
                offsets: offsets_in_parent.len(),
            });
        }
        if names.is_empty() {
            return Err(SkeletonError::Empty);
        }
        for (index, parent) in parents.iter().enumerate() {
            let ok = match parent {
                None => index == 0,
                Some(p) => *p < index,
            };
            if !ok {
                return Err(SkeletonError::NotParentsFirst {
                    index,
                    name: names[index].clone(),
                    parent: *parent,
                });
            }
        }
        for (index, name) in names.iter().enumerate() {
            if names[..index].contains(name) {
                return Err(SkeletonError::DuplicateName(name.clone()));
            }
            if !offsets_in_parent[index].is_finite() {
                return Err(SkeletonError::NonFiniteOffset(name.clone()));
            }
        }
        Ok(Self {
            names,
            parents,
            offsets_in_parent,
        })
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Always false: a skeleton has at least its root.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Joint names, in joint order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Parent of each joint (`None` for the root).
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// Rest offset of each joint in its parent's frame (metres).
    pub fn offsets_in_parent(&self) -> &[Vec3] {
        &self.offsets_in_parent
    }

    /// Index of the joint called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Index of the joint called `name`, or the typed error naming it.
    pub fn require(&self, name: &str) -> Result<usize, MissingJoint> {
        self.index_of(name).ok_or_else(|| MissingJoint::new(name))
    }

    /// Children of joint `index`, in joint order.
    pub fn children(&self, index: usize) -> impl Iterator<Item = usize> + '_ {
        self.parents
            .iter()
            .enumerate()
            .filter(move |(_, p)| **p == Some(index))
            .map(|(i, _)| i)
    }

    /// The same hierarchy with other rest offsets (e.g. a user's or an actor's proportions).
    pub fn with_offsets(&self, offsets_in_parent: Vec<Vec3>) -> Result<Self, SkeletonError> {
        Self::new(self.names.clone(), self.parents.clone(), offsets_in_parent)
    }

    /// Rest positions of every joint in the world (zero rotations, root at its offset).
    pub fn rest_positions_world(&self) -> Vec<Vec3> {
        let mut out: Vec<Vec3> = Vec::with_capacity(self.len());
        for (i, offset) in self.offsets_in_parent.iter().enumerate() {
            let base = self.parents[i].map_or(Vec3::ZERO, |p| out[p]);
            out.push(base + *offset);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn rejects_child_before_parent() {
        let err = Skeleton::new(names(&["a", "b"]), vec![None, Some(1)], vec![Vec3::ZERO; 2]);
        assert!(matches!(
            err,
            Err(SkeletonError::NotParentsFirst { index: 1, .. })
        ));
    }

    #[test]
    fn rejects_second_root_duplicates_and_nan() {
        let two_roots = Skeleton::new(names(&["a", "b"]), vec![None, None], vec![Vec3::ZERO; 2]);
        assert!(matches!(
            two_roots,
            Err(SkeletonError::NotParentsFirst { .. })
        ));
        let dup = Skeleton::new(names(&["a", "a"]), vec![None, Some(0)], vec![Vec3::ZERO; 2]);
        assert_eq!(dup, Err(SkeletonError::DuplicateName("a".into())));
        let nan = Skeleton::new(names(&["a"]), vec![None], vec![Vec3::NAN]);
        assert_eq!(nan, Err(SkeletonError::NonFiniteOffset("a".into())));
        let short = Skeleton::new(names(&["a"]), vec![None], vec![]);
        assert!(matches!(short, Err(SkeletonError::LengthMismatch { .. })));
    }

    #[test]
    fn rest_positions_accumulate_offsets() {
        let s = Skeleton::new(
            names(&["root", "a", "b"]),
            vec![None, Some(0), Some(1)],
            vec![Vec3::new(0.0, 1.0, 0.0), Vec3::X, Vec3::Z],
        )
        .unwrap();
        assert_eq!(s.rest_positions_world()[2], Vec3::new(1.0, 1.0, 1.0));
        assert_eq!(s.children(0).collect::<Vec<_>>(), vec![1]);
        assert_eq!(s.index_of("b"), Some(2));
    }
}
