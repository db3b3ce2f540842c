//! Shapes. Every shape becomes a triangle [`Mesh`] in world space; spheres, disks and
//! rectangles keep their analytic description so that hits, shading normals and (u, v) are exact.

pub mod alpha;
pub mod mesh;
pub mod mesh_data;
pub mod normal_map;
pub mod obj;
pub mod ply;
pub mod primitives;

pub use mesh::{Analytic, Mesh};
