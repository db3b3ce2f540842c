//! A closed quad mesh with per-face labels: the control cage of the template and each level of
//! its subdivision.

use crate::model::parts::Part;
use glam::{Vec2, Vec3};

/// A quad mesh whose faces each carry a part, a UV chart and four corner UVs.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex indices of each quad, counter-clockwise seen from outside.
    pub quads: Vec<[u32; 4]>,
    /// Part of each quad.
    pub parts: Vec<Part>,
    /// UV chart of each quad (charts are disjoint in UV space).
    pub charts: Vec<u32>,
    /// UV at each corner of each quad, in the order of `quads`.
    pub corner_uvs: Vec<[Vec2; 4]>,
}

/// A point of the cage that survives subdivision as a vertex: the named landmarks are kept as
/// sites and resolved to a vertex of the subdivided mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Site {
    /// A cage vertex.
    Vertex(u32),
    /// The midpoint of a cage edge (an edge point of the first subdivision).
    Edge(u32, u32),
    /// The centre of a cage face (a face point of the first subdivision).
    Face(u32),
}

impl QuadMesh {
    /// Two triangles per quad, split along the diagonal from corner 0 to corner 2 (fixed, so
    /// that every dog has the same triangles). Returns the triangles and, per triangle, its quad.
    pub fn triangles(&self) -> (Vec<[u32; 3]>, Vec<u32>) {
        let mut tris = Vec::with_capacity(self.quads.len() * 2);
        let mut owner = Vec::with_capacity(self.quads.len() * 2);
        for (f, q) in self.quads.iter().enumerate() {
            tris.push([q[0], q[1], q[2]]);
            tris.push([q[0], q[2], q[3]]);
            owner.push(f as u32);
            owner.push(f as u32);
        }
        (tris, owner)
    }

    /// Number of charts (one more than the largest chart id).
    pub fn chart_count(&self) -> usize {
        self.charts.iter().map(|&c| c as usize + 1).max().unwrap_or(0)
    }
}
