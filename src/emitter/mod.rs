//! Emitters: area lights on shapes, the environment (`constant`, `envmap`), and the delta
//! lights (`directional`, `point`, and glTF's spot).
//!
//! Every emitter answers the two questions next-event estimation with MIS asks: draw a
//! direction towards it from a point ([`Emitter::sample`]), and the solid-angle density with
//! which that strategy would have produced a direction found otherwise ([`Emitter::pdf_env`],
//! [`AreaLight::pdf_hit`]).
//!
//! Each plugin file (`area`, `constant`, `envmap`, `directional`, `point`) lists its XML
//! parameters in a table at the top, in the format [`crate::params`] describes. The spot light
//! is built from glTF only: it is not an XML plugin.

pub mod aim;
pub mod area;
pub mod constant;
pub mod directional;
pub mod envmap;
pub mod envmap_bins;
pub mod interface;
pub mod point;
pub mod spot;

use crate::error::Result;
use crate::math::Rgb;
use crate::params::LoadContext;
use crate::params::node::Node;
use crate::params::props::Props;
use crate::shape::Mesh;
use glam::{Vec2, Vec3};

pub use aim::Aim;
pub use area::AreaLight;
pub use constant::ConstantLight;
pub use directional::DirectionalLight;
pub use envmap::EnvMap;
pub use interface::EmitterSample;
pub use point::PointLight;
pub use spot::SpotLight;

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
    /// A point light limited to a cone (glTF's spot).
    Spot(SpotLight),
}

impl Emitter {
    /// True for the environment emitters (seen by rays that escape the scene).
    pub fn is_environment(&self) -> bool {
        matches!(self, Emitter::Constant(_) | Emitter::Envmap(_))
    }

    /// Draws a direction towards the emitter from `p`, aimed by `aim` (the surface normal on
    /// the side the light is gathered from, zero when there is none, and a glossy lobe's axis
    /// for the environment). `None` when the emitter contributes nothing from there.
    #[inline]
    pub fn sample(&self, meshes: &[Mesh], p: Vec3, aim: &Aim, u: Vec2) -> Option<EmitterSample> {
        match self {
            Emitter::Area(a) => a.sample(&meshes[a.mesh], p, u),
            Emitter::Constant(c) => c.sample(aim, u),
            Emitter::Envmap(e) => e.sample(aim, u),
            Emitter::Directional(d) => Some(d.sample()),
            Emitter::Point(l) => l.sample(p),
            Emitter::Spot(l) => l.sample(p),
        }
    }

    /// Like [`Emitter::sample`], for an estimate with no BSDF-sampled counterpart (the shadow
    /// catcher's): its density is positive wherever the emitter's light arrives from above
    /// `n` (see [`EnvMap::sample_covering`]).
    #[inline]
    pub fn sample_covering(&self, meshes: &[Mesh], p: Vec3, n: Vec3, u: Vec2) -> Option<EmitterSample> {
        match self {
            Emitter::Envmap(e) => e.sample_covering(n, u),
            _ => self.sample(meshes, p, &Aim::surface(n), u),
        }
    }

    /// Radiance arriving along world direction `d` from an environment emitter (zero for
    /// others).
    #[inline]
    pub fn eval_env(&self, d: Vec3) -> Rgb {
        match self {
            Emitter::Constant(c) => c.radiance,
            Emitter::Envmap(e) => e.eval(d),
            _ => Rgb::ZERO,
        }
    }

    /// [`Emitter::eval_env`] of four directions (the same values).
    #[inline]
    pub fn eval_env_x4(&self, d: [Vec3; 4]) -> [Rgb; 4] {
        match self {
            Emitter::Envmap(e) => e.eval_x4(d),
            _ => d.map(|d| self.eval_env(d)),
        }
    }

    /// Radiance along the escaping direction `d` and, when `want_pdf`, the density with which
    /// [`Emitter::sample`] aimed by `aim` produces it (environment emitters).
    #[inline]
    pub fn eval_pdf_env(&self, aim: &Aim, d: Vec3, want_pdf: bool) -> (Rgb, f32) {
        match self {
            Emitter::Envmap(e) if want_pdf => e.eval_pdf(aim, d),
            _ => (self.eval_env(d), if want_pdf { self.pdf_env(aim, d) } else { 0.0 }),
        }
    }

    /// Density with which [`Emitter::sample`] aimed by `aim` produces the escaping direction
    /// `d` (environment emitters only).
    #[inline]
    pub fn pdf_env(&self, aim: &Aim, d: Vec3) -> f32 {
        match self {
            Emitter::Constant(c) => c.pdf(aim, d),
            Emitter::Envmap(e) => e.pdf(aim, d),
            _ => 0.0,
        }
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
