//! [`SkinnedMesh`]: a triangle mesh bound to a skeleton in its rest pose.

use crate::ExportError;

/// Largest accepted difference of a vertex's weights from summing to one.
const WEIGHT_SUM_TOLERANCE: f32 = 1e-4;

/// A triangle mesh skinned to a skeleton, in the skeleton's rest pose (world space, metres).
///
/// Every vertex has up to four joint influences: `joints[v][k]` with weight `weights[v][k]`;
/// weights sum to one, unused slots have weight zero. Triangles are counter-clockwise seen from
/// outside (glTF's front face).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkinnedMesh {
    /// Vertex positions in the rest pose (world, metres).
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals in the rest pose.
    pub normals: Vec<[f32; 3]>,
    /// Joint indices (into the skeleton) of each vertex's influences.
    pub joints: Vec<[u16; 4]>,
    /// Weights of each vertex's influences (sum 1).
    pub weights: Vec<[f32; 4]>,
    /// Triangle vertex indices, three per triangle.
    pub indices: Vec<u32>,
    /// Base colour (linear RGBA) of the mesh's one material.
    pub base_color: [f32; 4],
}

impl SkinnedMesh {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks that the arrays agree, every number is finite, normals are unit, weights sum to
    /// one, joints are below `joint_count` and no triangle is degenerate.
    pub fn validate(&self, joint_count: usize) -> Result<(), ExportError> {
        let n = self.positions.len();
        if n == 0 || self.normals.len() != n || self.joints.len() != n || self.weights.len() != n {
            return Err(ExportError::InvalidMesh(format!(
                "{} positions, {} normals, {} joints, {} weights",
                n,
                self.normals.len(),
                self.joints.len(),
                self.weights.len()
            )));
        }
        self.validate_vertices(joint_count)?;
        self.validate_triangles()
    }

    fn validate_vertices(&self, joint_count: usize) -> Result<(), ExportError> {
        let bad =
            |v: usize, what: &str| Err(ExportError::InvalidMesh(format!("vertex {v}: {what}")));
        for v in 0..self.positions.len() {
            if !self.positions[v].iter().all(|x| x.is_finite()) {
                return bad(v, "non-finite position");
            }
            let len = self.normals[v].iter().map(|x| x * x).sum::<f32>().sqrt();
            if (len - 1.0).abs().is_nan() || (len - 1.0).abs() >= 1e-4 {
                return bad(v, "normal is not unit length");
            }
            let w = self.weights[v];
            if !w.iter().all(|x| x.is_finite() && *x >= 0.0)
                || (w.iter().sum::<f32>() - 1.0).abs() > WEIGHT_SUM_TOLERANCE
            {
                return bad(v, "weights are not non-negative with sum 1");
            }
            if self.joints[v]
                .iter()
                .any(|&j| usize::from(j) >= joint_count)
            {
                return bad(v, "joint index past the skeleton");
            }
        }
        Ok(())
    }

    fn validate_triangles(&self) -> Result<(), ExportError> {
        if self.indices.is_empty() || !self.indices.len().is_multiple_of(3) {
            return Err(ExportError::InvalidMesh(format!(
                "{} indices is not a whole number of triangles",
                self.indices.len()
            )));
        }
        let n = self.positions.len();
        for (t, tri) in self.indices.chunks_exact(3).enumerate() {
            if tri.iter().any(|&i| i as usize >= n) {
                return Err(ExportError::InvalidMesh(format!(
                    "triangle {t}: index past the vertices"
                )));
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(ExportError::InvalidMesh(format!(
                    "triangle {t} is degenerate"
                )));
            }
        }
        Ok(())
    }

    /// Component-wise minimum and maximum of the positions (glTF needs them on the accessor).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Appends `other`'s vertices and triangles (its material is dropped).
    pub fn append(&mut self, other: &SkinnedMesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.joints.extend_from_slice(&other.joints);
        self.weights.extend_from_slice(&other.weights);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }
}
