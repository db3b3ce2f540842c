//! Emitters: area lights on shapes, the environment (`constant`, `envmap`), and the delta
//! lights (`directional`, `point`).

pub mod area;
pub mod constant;
pub mod directional;
pub mod envmap;
pub mod point;

use crate::error::Result;
use crate::scene::LoadContext;
use crate::scene::node::Node;
use crate::scene::props::Props;

pub use area::AreaLight;
pub use constant::ConstantLight;
pub use directional::DirectionalLight;
pub use envmap::EnvMap;
pub use point::PointLight;

/// Any emitter.
#[derive(Debug)]
pub enum Emitter {
    /// Emission from the front of a shape.
    Area(AreaLight),
    /// Uniform radiance from every direction.
    Constant(ConstantLight),
    /// Radiance from an equirectangular image.
    Envmap(EnvMap),
    /// Parallel light from one direction.
    Directional(DirectionalLight),
    /// An isotropic point light.
    Point(PointLight),
}

impl Emitter {
    /// True for the environment emitters (seen by rays that escape the scene).
    pub fn is_environment(&self) -> bool {
        matches!(self, Emitter::Constant(_) | Emitter::Envmap(_))
    }
}

/// Builds a top-level `<emitter>` (not `area`, which belongs to a shape: see
/// [`AreaLight::from_node`]).
pub fn from_node(node: &Node, _ctx: &mut LoadContext) -> Result<Emitter> {
    let props = Props::new(node);
    let e = match node.plugin.as_str() {
        "constant" => Emitter::Constant(ConstantLight::from_props(&props)?),
        "envmap" => Emitter::Envmap(EnvMap::from_props(&props)?),
        "directional" => Emitter::Directional(DirectionalLight::from_props(&props)?),
        "point" => Emitter::Point(PointLight::from_props(&props)?),
        "area" => return Err(props.error("an area emitter must be nested inside a shape")),
        other => return Err(props.error(format!("unknown emitter plugin \"{other}\""))),
    };
    props.finish()?;
    Ok(e)
}
