//! What every backend answers: the closest hit along a ray segment, or whether anything blocks
//! it.

use glam::Vec3;

/// A ray segment: points `origin + t * dir` for `t` in \[`t_min`, `t_max`\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaySegment {
    /// Origin.
    pub origin: Vec3,
    /// Direction (unit length for the returned `t` to be a distance).
    pub dir: Vec3,
    /// Nearest accepted distance.
    pub t_min: f32,
    /// Farthest accepted distance.
    pub t_max: f32,
}

/// The closest intersection along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f32,
    /// Index of the mesh in the scene.
    pub mesh: u32,
    /// Index of the triangle within its mesh.
    pub triangle: u32,
    /// Barycentric coordinate of the triangle's second vertex.
    pub b1: f32,
    /// Barycentric coordinate of the triangle's third vertex.
    pub b2: f32,
    /// The triangle's [`Mesh::face_normal`](crate::shape::Mesh::face_normal), when the
    /// backend keeps it (`None`: left to `Mesh::surface`).
    pub face_normal: Option<Vec3>,
}

/// An acceleration structure over all triangles of a scene.
pub trait Accel: Send + Sync {
    /// The closest hit in the segment, if any.
    fn intersect(&self, ray: &RaySegment) -> Option<Hit>;
    /// True when anything blocks the segment.
    fn occluded(&self, ray: &RaySegment) -> bool;
}
