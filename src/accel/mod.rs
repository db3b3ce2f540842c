//! Ray-scene intersection behind a small trait, so that backends (obvhs' CWBVH today, Embree
//! later) are interchangeable.

pub mod decoded_cwbvh;
pub mod obvhs_bvh;

use crate::shape::Mesh;
use glam::Vec3;

pub use obvhs_bvh::ObvhsAccel;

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
}

/// An acceleration structure over all triangles of a scene.
pub trait Accel: Send + Sync {
    /// The closest hit in the segment, if any.
    fn intersect(&self, ray: &RaySegment) -> Option<Hit>;
    /// True when anything blocks the segment.
    fn occluded(&self, ray: &RaySegment) -> bool;
}

/// Builds the default backend over `meshes`.
pub fn build(meshes: &[Mesh]) -> Box<dyn Accel> {
    Box::new(ObvhsAccel::new(meshes))
}
