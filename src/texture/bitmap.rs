//! `bitmap` texture (placeholder until implemented).

use super::Texture;
use crate::error::Result;
use crate::math::Rgb;
use crate::scene::LoadContext;
use crate::scene::props::Props;
use glam::Vec2;

/// The `bitmap` texture.
#[derive(Debug)]
pub struct Bitmap;

impl Bitmap {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, _ctx: &mut LoadContext) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}

impl Texture for Bitmap {
    fn eval(&self, _uv: Vec2) -> Rgb {
        Rgb::ZERO
    }
    fn mean(&self) -> Rgb {
        Rgb::ZERO
    }
}
