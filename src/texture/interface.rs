//! What every texture answers: a colour over texture space.

use crate::math::Rgb;
use glam::Vec2;
use std::fmt::Debug;

/// A colour over texture space.
pub trait Texture: Send + Sync + Debug {
    /// The colour at `uv`.
    fn eval(&self, uv: Vec2) -> Rgb;
    /// The mean colour over \[0,1\]^2.
    fn mean(&self) -> Rgb;
    /// True when the colour is the same everywhere, so that `uv` need not be computed for it.
    fn is_constant(&self) -> bool {
        false
    }
}

/// A uniform colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant(pub Rgb);

impl Texture for Constant {
    fn eval(&self, _uv: Vec2) -> Rgb {
        self.0
    }
    fn mean(&self) -> Rgb {
        self.0
    }
    fn is_constant(&self) -> bool {
        true
    }
}
