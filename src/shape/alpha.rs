//! Alpha-tested surfaces (glTF's alphaMode MASK and BLEND): where the base colour's alpha says
//! so, the surface is not there, for every ray (camera, bounce, shadow, labels). MASK keeps
//! points with alpha >= alphaCutoff; BLEND keeps a point with probability alpha (stochastic
//! transparency: a path tracer's unbiased reading of "alpha blends this over what is behind"),
//! drawn from a hash of the ray and the triangle so that every image stays reproducible.

use crate::texture::Texture;
use glam::Vec2;
use std::sync::Arc;

/// How alpha decides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Present where alpha >= the cutoff.
    Mask(f32),
    /// Present with probability alpha.
    Blend,
}

/// A surface's alpha.
#[derive(Debug)]
pub struct AlphaMask {
    /// Alpha over the surface (in the first channel), already times the factor.
    pub alpha: Arc<dyn Texture>,
    /// The test.
    pub mode: AlphaMode,
}

impl AlphaMask {
    /// True when the surface is present at `uv`; `u` is a uniform number in [0, 1) for BLEND.
    pub fn present(&self, uv: Vec2, u: f32) -> bool {
        let a = self.alpha.eval(uv).x;
        match self.mode {
            AlphaMode::Mask(cutoff) => a >= cutoff,
            AlphaMode::Blend => u < a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::Constant;
    use glam::Vec3;

    #[test]
    fn mask_compares_with_the_cutoff_and_blend_with_the_number() {
        let m = AlphaMask { alpha: Arc::new(Constant(Vec3::splat(0.4))), mode: AlphaMode::Mask(0.5) };
        assert!(!m.present(Vec2::ZERO, 0.0));
        let m = AlphaMask { alpha: Arc::new(Constant(Vec3::splat(0.5))), mode: AlphaMode::Mask(0.5) };
        assert!(m.present(Vec2::ZERO, 0.99));
        let b = AlphaMask { alpha: Arc::new(Constant(Vec3::splat(0.25))), mode: AlphaMode::Blend };
        assert!(b.present(Vec2::ZERO, 0.2) && !b.present(Vec2::ZERO, 0.3));
    }
}
