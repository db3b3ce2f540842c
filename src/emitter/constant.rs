//! `constant`: the ambient light, uniform radiance from every direction.
//!
//! Parameters: `radiance` (rgb or float, 1).
//!
//! Mitsuba samples it uniformly over the sphere; dynadog draws cosine-weighted directions
//! around the gathering point's normal instead, which is exact importance sampling for diffuse
//! surfaces and unbiased for every BSDF (MIS covers the other hemisphere through BSDF samples).

use super::{EmitterSample, emission_param};
use crate::error::Result;
use crate::math::Frame;
use crate::math::Rgb;
use crate::math::sampling::{
    INV_FOUR_PI, cosine_hemisphere_pdf, square_to_cosine_hemisphere, square_to_uniform_sphere,
};
use crate::scene::props::Props;
use glam::{Vec2, Vec3};

/// Uniform environment radiance.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantLight {
    /// Radiance from every direction.
    pub radiance: Rgb,
}

impl ConstantLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        Ok(Self { radiance: emission_param(props, "radiance", 1.0)? })
    }

    /// Cosine-weighted around `n`, or uniform when there is no normal.
    pub fn sample(&self, n: Vec3, u: Vec2) -> Option<EmitterSample> {
        let (wi, pdf) = sample_about_normal(n, u);
        (pdf > 0.0).then_some(EmitterSample { wi, dist: f32::INFINITY, value: self.radiance, pdf, delta: false })
    }

    /// Density of [`Self::sample`] for direction `d`.
    pub fn pdf(&self, n: Vec3, d: Vec3) -> f32 {
        pdf_about_normal(n, d)
    }
}

/// A direction cosine-weighted about the unit normal `n`, or uniform over the sphere when `n`
/// is zero (no surface), and its density (also the envmap's fallback in
/// [`super::EnvMap::sample_covering`]).
#[inline]
pub(crate) fn sample_about_normal(n: Vec3, u: Vec2) -> (Vec3, f32) {
    if n == Vec3::ZERO {
        (square_to_uniform_sphere(u), INV_FOUR_PI)
    } else {
        let l = square_to_cosine_hemisphere(u);
        (Frame::from_normal(n).to_world(l), cosine_hemisphere_pdf(l))
    }
}

/// Density of [`sample_about_normal`] for direction `d`.
#[inline]
pub(crate) fn pdf_about_normal(n: Vec3, d: Vec3) -> f32 {
    if n == Vec3::ZERO { INV_FOUR_PI } else { cosine_hemisphere_pdf(Vec3::new(0.0, 0.0, n.dot(d))) }
}
