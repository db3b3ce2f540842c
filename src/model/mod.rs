//! The parametric dog of DynaDog+T: skeleton, template mesh, shape and texture spaces.
//!
//! Frame convention: metres, +Y up, the dog faces +Z, its left side is +X.
//!
//! The template is built from a [`morphology::Morphology`]: its rest skeleton
//! ([`morphology::rest_joints`]), a quad cage of fixed connectivity ([`cage`]), Catmull–Clark
//! subdivision ([`subdivision`]), part labels ([`parts`]), a UV atlas ([`uv`]), skinning
//! weights ([`weights`]) and landmarks ([`landmarks`]), gathered by
//! [`template::build_template`]. [`mesh_checks`] verifies the result; [`export`] writes OBJ
//! and Mitsuba preview scenes.

pub mod bake;
pub mod breeds;
pub mod build;
pub mod cage;
pub mod coat;
pub mod dog;
pub mod export;
pub mod keypoints;
pub mod label;
pub mod landmarks;
pub mod mesh_checks;
pub mod morphology;
pub mod noise;
pub mod parts;
pub mod pca;
pub mod plausibility;
pub mod quad_mesh;
pub mod sample;
pub mod shape_space;
pub mod sheet;
pub mod subdivision;
pub mod template;
pub mod tensor_file;
pub mod texture_space;
pub mod uv;
pub mod weights;

pub use dog::{DEFAULT_MODEL, DogModel};
