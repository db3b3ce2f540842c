//! The parametric dog of DynaDog+T: skeleton, template mesh, shape and texture spaces.
//!
//! Frame convention: metres, +Y up, the dog faces +Z, its left side is +X.

pub mod bake;
pub mod breeds;
pub mod coat;
pub mod noise;
pub mod pca;
pub mod plausibility;
pub mod shape_space;
pub mod skeleton;
pub mod tensor_file;
pub mod texture_space;
