//! Choosing a backend and building it over a scene's meshes; every backend is wrapped by the
//! alpha cutout test ([`super::cutout`]).

use super::cutout;
#[cfg(feature = "embree")]
use super::embree_bvh;
use super::interface::Accel;
use super::obvhs_bvh::ObvhsAccel;
use crate::error::{Error, Result};
use crate::shape::Mesh;

/// Builds the default backend over `meshes`.
pub fn build(meshes: &[Mesh]) -> Box<dyn Accel> {
    cutout::wrap(Box::new(ObvhsAccel::new(meshes)), meshes)
}

/// Which acceleration structure traces the rays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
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

    /// `self` when this build has it, else the error that says how to get a build that does.
    pub fn check_built(self) -> Result<Self> {
        if self == Backend::Embree && !cfg!(feature = "embree") {
            return Err(not_built());
        }
        Ok(self)
    }
}

/// What a build without the `embree` feature says when asked for Embree.
fn not_built() -> Error {
    Error::msg(
        "this dynadog was built without Embree: build with `cargo build --release --features embree` (needs libembree-dev)",
    )
}

/// Builds `backend` over `meshes`.
pub fn build_with(meshes: &[Mesh], backend: Backend) -> Result<Box<dyn Accel>> {
    match backend {
        Backend::Obvhs => Ok(build(meshes)),
        #[cfg(feature = "embree")]
        Backend::Embree => Ok(cutout::wrap(Box::new(embree_bvh::EmbreeAccel::new(meshes)?), meshes)),
        #[cfg(not(feature = "embree"))]
        Backend::Embree => Err(not_built()),
    }
}
