//! `constant`: the ambient light, uniform radiance from every direction.
//!
//! Parameters of `constant`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `radiance` | rgb or float | 1 | Radiance from every direction, finite and not negative. |
//!
//! Mitsuba samples it uniformly over the sphere; dynadog draws cosine-weighted directions
//! around the gathering point's normal instead, which is exact importance sampling for diffuse
//! surfaces and unbiased for every BSDF (MIS covers the other hemisphere through BSDF samples).
//! From a rough metal it draws cos^k about the lobe's axis instead ([`Aim`]).

use super::aim::Aim;
use super::interface::{EmitterSample, emission_param};
use crate::error::Result;
use crate::math::Frame;
use crate::math::Rgb;
use crate::math::sampling::{
    INV_FOUR_PI, cosine_hemisphere_pdf, power_cosine_pdf, square_to_cosine_hemisphere, square_to_power_cosine,
    square_to_uniform_sphere,
};
use crate::params::props::Props;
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

    /// Cosine-weighted around the aim's normal (uniform when there is none), or cos^k about a
    /// glossy lobe's axis, k = 2^lobe.
    pub fn sample(&self, aim: &Aim, u: Vec2) -> Option<EmitterSample> {
        let (wi, pdf) = if aim.is_about_normal() {
            sample_about_normal(aim.normal, u)
        } else {
            sample_power_cosine(aim.axis, 1 << aim.lobe, u)
        };
        (pdf > 0.0).then_some(EmitterSample { wi, dist: f32::INFINITY, value: self.radiance, pdf, delta: false })
    }

    /// Density of [`Self::sample`] aimed by `aim` for direction `d`.
    pub fn pdf(&self, aim: &Aim, d: Vec3) -> f32 {
        if aim.is_about_normal() {
            pdf_about_normal(aim.normal, d)
        } else {
            pdf_power_cosine(aim.axis, 1 << aim.lobe, d)
        }
    }
}

/// A direction about the unit `axis` with density (k + 1) / (2 pi) cos^k to it, and that
/// density.
#[inline]
fn sample_power_cosine(axis: Vec3, k: i32, u: Vec2) -> (Vec3, f32) {
    let d = Frame::from_normal(axis).to_world(square_to_power_cosine(u, k));
    (d, pdf_power_cosine(axis, k, d))
}

/// Density of [`sample_power_cosine`] for direction `d`.
#[inline]
fn pdf_power_cosine(axis: Vec3, k: i32, d: Vec3) -> f32 {
    power_cosine_pdf(Vec3::new(0.0, 0.0, axis.dot(d)), k)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sampling::tests::{check_warp_against_pdf, integrate_over_sphere};

    #[test]
    fn samples_about_the_normal_or_a_lobe_match_their_density() {
        let light = ConstantLight { radiance: Rgb::ONE };
        let n = Vec3::new(0.2, 0.9, -0.3).normalize();
        let axis = Vec3::new(-0.6, 0.7, 0.2).normalize();
        let aims = [Aim::NONE, Aim::surface(n)].into_iter().chain((0..4).map(|lobe| Aim { normal: n, axis, lobe }));
        for aim in aims {
            let total = integrate_over_sphere(|d| light.pdf(&aim, d), 400_000);
            assert!((total - 1.0).abs() < 0.01, "{aim:?}: {total}");
            check_warp_against_pdf(|u| light.sample(&aim, u).map(|s| s.wi).unwrap_or(Vec3::Z), |d| light.pdf(&aim, d));
            for k in 0..100 {
                let u = Vec2::new((k as f32 * 0.618).fract(), (k as f32 * 0.377 + 0.1).fract());
                if let Some(s) = light.sample(&aim, u) {
                    // (To rounding: near the horizon the local and the world cosine differ by an ulp.)
                    assert!((s.pdf - light.pdf(&aim, s.wi)).abs() <= 1e-4 * s.pdf + 1e-6, "{aim:?}");
                }
            }
        }
    }
}
