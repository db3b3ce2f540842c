//! `checkerboard` texture (placeholder until implemented).

use super::Texture;
use crate::error::Result;
use crate::math::Rgb;
use crate::scene::LoadContext;
use crate::scene::props::Props;
use glam::Vec2;

/// The `checkerboard` texture.
#[derive(Debug)]
pub struct Checkerboard;

impl Checkerboard {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, _ctx: &mut LoadContext) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}

impl Texture for Checkerboard {
    fn eval(&self, _uv: Vec2) -> Rgb {
        Rgb::ZERO
    }
    fn mean(&self) -> Rgb {
        Rgb::ZERO
    }
}
