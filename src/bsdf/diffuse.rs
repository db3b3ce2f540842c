//! `diffuse` (placeholder until implemented).

use super::{Bsdf, BsdfSample};
use crate::error::Result;
use crate::math::Rgb;
use crate::scene::LoadContext;
use crate::scene::props::Props;
use glam::{Vec2, Vec3};

/// The `diffuse` BSDF.
#[derive(Debug)]
pub struct Diffuse;

impl Diffuse {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, _ctx: &mut LoadContext) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}

impl Bsdf for Diffuse {
    fn sample(&self, _uv: Vec2, _wi: Vec3, _u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        None
    }
    fn eval(&self, _uv: Vec2, _wi: Vec3, _wo: Vec3) -> Rgb {
        Rgb::ZERO
    }
    fn pdf(&self, _uv: Vec2, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }
    fn has_smooth(&self) -> bool {
        false
    }
    fn albedo(&self, _uv: Vec2, _wi: Vec3) -> Rgb {
        Rgb::ZERO
    }
}
