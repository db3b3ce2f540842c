//! What a glTF file leaves open (image size, samples, an environment, which animation and
//! camera), given by the caller.

use crate::math::Rgb;
use glam::Vec3;
use std::path::PathBuf;

/// The environment to light a glTF scene with.
#[derive(Clone, Debug, PartialEq)]
pub enum Environment {
    /// Uniform radiance.
    Constant(Rgb),
    /// An equirectangular image (Mitsuba's envmap orientation: +Y up).
    Map(PathBuf),
}

/// What a glTF file leaves open.
#[derive(Clone, Debug)]
pub struct GltfOptions {
    /// Animation time in seconds; with `animation` `None`, the first animation is used.
    pub time: Option<f32>,
    /// Animation by name or index.
    pub animation: Option<String>,
    /// Camera by index (among the nodes' cameras, in node order). Default: the first.
    pub camera: Option<usize>,
    /// A camera at `.0` looking at `.1` instead of the file's (+Y up).
    pub lookat: Option<(Vec3, Vec3)>,
    /// The environment. Default: none when the file has lights, else a uniform radiance 1.
    pub environment: Option<Environment>,
    /// Image width in pixels.
    pub width: u32,
    /// Image height (default: from the camera's aspect ratio, else 3/4 of the width).
    pub height: Option<u32>,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// Longest path (-1: unbounded).
    pub max_depth: i32,
}

impl Default for GltfOptions {
    fn default() -> Self {
        Self {
            time: None,
            animation: None,
            camera: None,
            lookat: None,
            environment: None,
            width: 640,
            height: None,
            spp: 64,
            seed: 0,
            max_depth: -1,
        }
    }
}
