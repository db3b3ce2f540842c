//! The assembled scene: everything the renderer needs for one image, in world space, however
//! it was described (an XML or glTF file, or the builder).

use super::integrator::PathConfig;
use crate::camera::Perspective;
use crate::emitter::Emitter;
use crate::film::FilmConfig;
use crate::sampler::SamplerConfig;
use crate::shape::Mesh;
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
