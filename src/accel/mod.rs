//! Ray-scene intersection behind a small trait, so that backends are interchangeable: obvhs'
//! CWBVH (pure Rust, the default) and, with the cargo feature `embree`, Intel Embree 3. Both
//! leave spheres, disks, rectangles and cubes to the same exact tests ([`analytic`]).

pub mod analytic;
pub mod clusters;
pub mod cutout;
pub mod decoded_cwbvh;
#[cfg(feature = "embree")]
pub mod embree_bvh;
pub mod huge_pages;
pub mod obvhs_bvh;
pub mod triangle_block;

use crate::error::{Error, Result};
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

/// Builds the default backend over `meshes`.
pub fn build(meshes: &[Mesh]) -> Box<dyn Accel> {
    cutout::wrap(Box::new(ObvhsAccel::new(meshes)), meshes)
}

/// Which acceleration structure traces the rays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// obvhs' CWBVH (always built in).
    #[default]
    Obvhs,
    /// Intel Embree 3 (cargo feature `embree`).
    Embree,
}

impl Backend {
    /// The backends of this build.
    pub fn available() -> Vec<Backend> {
        let mut v = vec![Backend::Obvhs];
        if cfg!(feature = "embree") {
            v.push(Backend::Embree);
        }
        v
    }

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Obvhs => "obvhs",
            Backend::Embree => "embree",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "obvhs" => Ok(Backend::Obvhs),
            "embree" if cfg!(feature = "embree") => Ok(Backend::Embree),
            "embree" => Err(Error::msg(
                "this dynadog was built without Embree: build with `cargo build --release --features embree` (needs libembree-dev)",
            )),
            _ => Err(Error::msg(format!("--backend must be obvhs or embree, not \"{s}\""))),
        }
    }
}

/// Builds `backend` over `meshes`.
pub fn build_with(meshes: &[Mesh], backend: Backend) -> Result<Box<dyn Accel>> {
    match backend {
        Backend::Obvhs => Ok(build(meshes)),
        #[cfg(feature = "embree")]
        Backend::Embree => Ok(cutout::wrap(Box::new(embree_bvh::EmbreeAccel::new(meshes)?), meshes)),
        #[cfg(not(feature = "embree"))]
        Backend::Embree => Err("embree".parse::<Backend>().unwrap_err()),
    }
}

#[cfg(test)]
pub(crate) mod testing {
    use crate::bsdf::Absorber;
    use crate::shape::Mesh;
    use glam::Vec3;
    use std::sync::Arc;

    /// The square [-1, 1]^2 at height `z`, as two triangles sharing the diagonal.
    pub fn quad_mesh(z: f32) -> Mesh {
        Mesh {
            id: None,
            positions: vec![
                Vec3::new(-1.0, -1.0, z),
                Vec3::new(1.0, -1.0, z),
                Vec3::new(1.0, 1.0, z),
                Vec3::new(-1.0, 1.0, z),
            ],
            normals: vec![],
            uvs: vec![],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            bsdf: Arc::new(Absorber),
            emitter: None,
            analytic: None,
            normal_map: None,
            alpha: None,
        }
    }
}
