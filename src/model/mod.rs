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

pub mod build;
pub mod dog;
pub mod keypoints;
pub mod landmarks;
pub mod mesh_checks;
pub mod parts;
pub mod pca;
pub mod plausibility;
pub mod sample;
pub mod shape_space;
pub mod tensor_file;
pub mod texture_space;

pub use dog::{DEFAULT_MODEL, DogModel};
