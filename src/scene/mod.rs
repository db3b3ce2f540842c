//! Scene description: the XML reader, typed plugin parameters, and the assembled [`Scene`]
//! that the renderer consumes.

pub mod builder;
pub mod gltf;
pub mod loader;
pub mod node;
pub mod props;
pub mod xml;

use crate::bsdf::Bsdf;
use crate::camera::Perspective;
use crate::emitter::Emitter;
use crate::film::FilmConfig;
use crate::integrator::PathConfig;
use crate::sampler::SamplerConfig;
use crate::shape::Mesh;
use crate::texture::Texture;
use std::collections::HashMap;
use std::sync::Arc;

pub use loader::{LoadOptions, load_file, load_string};

/// Everything needed to render one image. Geometry is in world space.
#[derive(Debug)]
pub struct Scene {
    /// All shapes, as triangle meshes.
    pub meshes: Vec<Mesh>,
    /// All emitters; area emitters refer to their mesh and meshes to their emitter.
    pub emitters: Vec<Emitter>,
    /// Index into `emitters` of the environment (`constant` or `envmap`), if any; Mitsuba allows
    /// at most one.
    pub environment: Option<usize>,
    /// The camera.
    pub camera: Perspective,
    /// Image size and reconstruction filter.
    pub film: FilmConfig,
    /// Samples per pixel and seed.
    pub sampler: SamplerConfig,
    /// Path tracer settings.
    pub integrator: PathConfig,
}

/// State shared while building one scene: objects declared once and referenced many times are
/// built once. Keys are node addresses (`Arc::as_ptr`).
#[derive(Default)]
pub struct LoadContext {
    /// BSDFs built so far.
    pub bsdfs: HashMap<usize, Arc<dyn Bsdf>>,
    /// Textures built so far.
    pub textures: HashMap<usize, Arc<dyn Texture>>,
    /// Decoded images by (path, raw), so that textures on one file share its pixels.
    pub images: HashMap<(std::path::PathBuf, bool), Arc<crate::texture::image::RgbImage>>,
}
