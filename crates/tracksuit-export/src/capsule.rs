//! [`Capsule`]: the mannequin's one building block, a tapered, rounded tube along a bone,
//! smooth-skinned across the joints at its ends.

use glam::{Vec2, Vec3};

use crate::SkinnedMesh;

/// How finely a capsule is cut.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Resolution {
    /// Vertices around the tube.
    pub around: usize,
    /// Rings on each rounded end (the pole excluded).
    pub cap_rings: usize,
    /// Segments along the straight part.
    pub body_rings: usize,
}

/// Joint weights of a capsule's vertices, from their distance along the bone.
///
/// A vertex at distance `s` past the owner joint along `dir` is weighted to the parent by
/// `1 - smoothstep(-b, b, s)` and to the child by `smoothstep(-b, b, s - length)` (`b` the
/// blend half width); the owner takes the rest. At a joint both neighbouring capsules weight it
/// half and half, so the skin bends smoothly there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Skin {
    /// The joint the capsule belongs to.
    pub owner: u16,
    /// The owner joint's rest position.
    pub origin: Vec3,
    /// Unit direction of the bone.
    pub dir: Vec3,
    /// Distance from the owner joint to the child joint along `dir`.
    pub length: f32,
    /// Parent joint and blend half width, if the capsule blends into its parent.
    pub parent: Option<(u16, f32)>,
    /// Child joint and blend half width, if the capsule blends into its child.
    pub child: Option<(u16, f32)>,
}

/// A tapered tube from `start` to `end` with rounded ends, its cross-section a superellipse.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Capsule {
    /// Centre of the starting end.
    pub start: Vec3,
    /// Centre of the far end.
    pub end: Vec3,
    /// Radii (along `width_hint`, across it) at `start`.
    pub radius_start: Vec2,
    /// Radii at `end`.
    pub radius_end: Vec2,
    /// Direction of the first radius (made perpendicular to the axis).
    pub width_hint: Vec3,
    /// Length of the rounded end beyond `start` and beyond `end`.
    pub caps: Vec2,
    /// Superellipse exponent of the cross-section: 2 an ellipse, 4 a rounded box.
    pub squareness: f32,
    /// How finely it is cut.
    pub resolution: Resolution,
}

fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Skin {
    /// Joints and weights (sum 1, unused slots joint 0 with weight 0) of a point.
    pub fn weights_at(&self, point: Vec3) -> ([u16; 4], [f32; 4]) {
        let s = (point - self.origin).dot(self.dir);
        let w_parent = self.parent.map_or(0.0, |(_, b)| 1.0 - smoothstep(-b, b, s));
        let w_child = self
            .child
            .map_or(0.0, |(_, b)| smoothstep(-b, b, s - self.length));
        let w_owner = (1.0 - w_parent - w_child).max(0.0);
        let mut joints = [0u16; 4];
        let mut weights = [0.0f32; 4];
        let influences = [
            (Some(self.owner), w_owner),
            (self.parent.map(|p| p.0), w_parent),
            (self.child.map(|c| c.0), w_child),
        ];
        let mut slot = 0;
        for (joint, weight) in influences {
            if let Some(joint) = joint.filter(|_| weight > 1e-4) {
                joints[slot] = joint;
                weights[slot] = weight;
                slot += 1;
            }
        }
        let total: f32 = weights.iter().sum();
        if total <= 0.0 {
            return ([self.owner, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]);
        }
        weights.iter_mut().for_each(|w| *w /= total);
        (joints, weights)
    }
}

/// A point of the superellipse of exponent `n` at angle `phi` (unit radii).
fn superellipse(phi: f32, n: f32) -> Vec2 {
    let (s, c) = phi.sin_cos();
    let f = |x: f32| x.signum() * x.abs().powf(2.0 / n);
    Vec2::new(f(c), f(s))
}

impl Capsule {
    /// The capsule's axis frame: `(u, v, axis)` right-handed, `u` along the width hint.
    fn frame(&self) -> (Vec3, Vec3, Vec3) {
        let axis = (self.end - self.start).normalize_or(Vec3::Y);
        let hint = self.width_hint - axis * self.width_hint.dot(axis);
        let u = hint
            .try_normalize()
            .unwrap_or_else(|| axis.any_orthonormal_vector());
        (u, axis.cross(u), axis)
    }

    /// The rings from the start pole to the end pole: (distance along the axis past `start`,
    /// radii). Poles are not included.
    fn rings(&self) -> Vec<(f32, Vec2)> {
        let r = self.resolution;
        let length = (self.end - self.start).length();
        let quarter = std::f32::consts::FRAC_PI_2;
        let mut out = Vec::new();
        for i in 1..r.cap_rings.max(1) {
            let theta = quarter * i as f32 / r.cap_rings as f32;
            out.push((-self.caps.x * theta.cos(), self.radius_start * theta.sin()));
        }
        for i in 0..=r.body_rings.max(1) {
            let t = i as f32 / r.body_rings.max(1) as f32;
            out.push((length * t, self.radius_start.lerp(self.radius_end, t)));
        }
        for i in (1..r.cap_rings.max(1)).rev() {
            let theta = quarter * i as f32 / r.cap_rings as f32;
            out.push((
                length + self.caps.y * theta.cos(),
                self.radius_end * theta.sin(),
            ));
        }
        out
    }

    /// The capsule as a mesh skinned by `skin`.
    pub fn mesh(&self, skin: &Skin) -> SkinnedMesh {
        let (u, v, axis) = self.frame();
        let around = self.resolution.around.max(3);
        let rings = self.rings();
        let mut positions = vec![self.start - axis * self.caps.x];
        for (along, radius) in &rings {
            for k in 0..around {
                let phi = std::f32::consts::TAU * k as f32 / around as f32;
                let p = superellipse(phi, self.squareness) * *radius;
                positions.push(self.start + axis * *along + u * p.x + v * p.y);
            }
        }
        positions.push(self.end + axis * self.caps.y);
        let indices = tube_indices(rings.len(), around);
        finish_mesh(positions, indices, skin)
    }
}

/// Triangles of a tube of `ring_count` rings of `around` vertices between two poles (vertex 0
/// and the last), counter-clockwise seen from outside.
fn tube_indices(ring_count: usize, around: usize) -> Vec<u32> {
    let at = |ring: usize, k: usize| (1 + ring * around + k % around) as u32;
    let last = (1 + ring_count * around) as u32;
    let mut out = Vec::with_capacity(6 * ring_count * around);
    for k in 0..around {
        out.extend([0, at(0, k + 1), at(0, k)]);
    }
    for ring in 0..ring_count.saturating_sub(1) {
        for k in 0..around {
            out.extend([at(ring, k), at(ring, k + 1), at(ring + 1, k + 1)]);
            out.extend([at(ring, k), at(ring + 1, k + 1), at(ring + 1, k)]);
        }
    }
    for k in 0..around {
        out.extend([at(ring_count - 1, k), at(ring_count - 1, k + 1), last]);
    }
    out
}

/// Area-weighted vertex normals and skin weights for a closed triangle mesh.
fn finish_mesh(positions: Vec<Vec3>, indices: Vec<u32>, skin: &Skin) -> SkinnedMesh {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| positions[tri[k] as usize]);
        let n = (b - a).cross(c - a);
        for &i in tri {
            normals[i as usize] += n;
        }
    }
    let (joints, weights) = positions.iter().map(|p| skin.weights_at(*p)).unzip();
    SkinnedMesh {
        positions: positions.iter().map(|p| p.to_array()).collect(),
        normals: normals
            .iter()
            .map(|n| n.normalize_or(Vec3::Y).to_array())
            .collect(),
        joints,
        weights,
        indices,
        base_color: [1.0; 4],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn capsule() -> Capsule {
        Capsule {
            start: Vec3::ZERO,
            end: Vec3::new(1.0, 0.0, 0.0),
            radius_start: Vec2::new(0.2, 0.1),
            radius_end: Vec2::new(0.1, 0.1),
            width_hint: Vec3::Y,
            caps: Vec2::new(0.2, 0.1),
            squareness: 3.0,
            resolution: Resolution {
                around: 12,
                cap_rings: 3,
                body_rings: 4,
            },
        }
    }

    fn skin() -> Skin {
        Skin {
            owner: 1,
            origin: Vec3::ZERO,
            dir: Vec3::X,
            length: 1.0,
            parent: Some((0, 0.2)),
            child: Some((2, 0.2)),
        }
    }

    #[test]
    fn faces_point_outward_and_extent_matches() {
        let mesh = capsule().mesh(&skin());
        mesh.validate(3).unwrap();
        let (lo, hi) = mesh.bounds();
        assert!(
            (lo[0] + 0.2).abs() < 1e-6 && (hi[0] - 1.1).abs() < 1e-6,
            "{lo:?} {hi:?}"
        );
        assert!(
            (hi[1] - 0.2).abs() < 1e-6 && (hi[2] - 0.1).abs() < 1e-6,
            "{hi:?}"
        );
        for tri in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from_array(mesh.positions[tri[k] as usize]));
            let centre = (a + b + c) / 3.0;
            let axis_point = Vec3::new(centre.x.clamp(0.0, 1.0), 0.0, 0.0);
            assert!(
                (b - a).cross(c - a).dot(centre - axis_point) > 0.0,
                "triangle {tri:?} faces inward"
            );
        }
    }

    #[test]
    fn weights_blend_across_joints() {
        let s = skin();
        let (j, w) = s.weights_at(Vec3::ZERO);
        assert_eq!((j[0], j[1]), (1, 0));
        assert!((w[0] - 0.5).abs() < 1e-6 && (w[1] - 0.5).abs() < 1e-6);
        assert_eq!(
            s.weights_at(Vec3::new(0.5, 0.0, 0.0)),
            ([1, 0, 0, 0], [1.0, 0.0, 0.0, 0.0])
        );
        let (j, w) = s.weights_at(Vec3::new(1.1, 0.0, 0.0));
        assert_eq!((j[0], j[1]), (1, 2));
        assert!(w[1] > w[0] && (w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }
}
