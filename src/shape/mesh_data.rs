//! The object-space triangle mesh that the file readers ([`super::obj`], [`super::ply`]) and
//! the generated primitives ([`super::primitives`]) produce, before a shape places it in the
//! world as a [`super::Mesh`].

use glam::{Vec2, Vec3};

/// An object-space triangle mesh, as read from a file or generated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals (not necessarily unit); empty when the source has none.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates; empty when the source has none.
    pub uvs: Vec<Vec2>,
    /// Vertex indices (all in range), counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
}
