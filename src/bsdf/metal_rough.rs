//! `metal_rough`: glTF 2.0's metallic-roughness material (the specification's Appendix B),
//! with the KHR_materials_specular weight:
//!
//! f = mix(dielectric, metal, metallic), where
//! - metal = F_schlick(base_colour, v.h) D G / (4 cos_i cos_o),
//! - dielectric = (1 - F) base_colour / pi + F D G / (4 cos_i cos_o), with
//!   F = specular (f0 + (1 - f0) (1 - cos_i)^5) and f0 = ((ior - 1) / (ior + 1))^2 = 0.04
//!   (the specification takes F at v.h, which creates energy at grazing angles; see `eval`),
//! - D the GGX distribution and G Smith's separable shadowing (Mitsuba's form) with
//!   alpha = roughness^2, floored at [`MIN_ALPHA`] so that a roughness of 0 stays smooth.
//!
//! Base colour, metallic and roughness may vary over the surface (glTF packs metallic in the
//! blue and roughness in the green channel of one texture). One-sided, as Mitsuba's BSDFs:
//! black from behind unless wrapped in [`super::twosided::TwoSided`] (glTF's doubleSided).
//!
//! Not an XML plugin: built by the glTF reader.

use super::fresnel::reflect_about;
use super::interface::{Bsdf, BsdfSample};
use super::microfacet::{Microfacet, MicrofacetType};
use crate::math::Rgb;
use crate::math::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::texture::Texture;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;
use std::sync::Arc;

/// Smallest GGX alpha used (glTF allows roughness 0, a mirror, which a microfacet lobe cannot
/// represent; 1e-3 is visually a mirror).
pub const MIN_ALPHA: f32 = 1e-3;

/// Normal-incidence Fresnel reflectance of glTF's default dielectric (ior 1.5).
const DIELECTRIC_F0: f32 = 0.04;

/// The glTF metallic-roughness BSDF.
#[derive(Debug)]
pub struct MetalRough {
    /// Linear base colour (factor times texture).
    pub base_colour: Arc<dyn Texture>,
    /// Metallic (blue) and roughness (green) over the surface, already times their factors;
    /// `None`: the constant factors below.
    pub metal_rough: Option<Arc<dyn Texture>>,
    /// Metallic factor (used without a texture).
    pub metallic: f32,
    /// Roughness factor (used without a texture).
    pub roughness: f32,
    /// KHR_materials_specular's specularFactor (1 without the extension).
    pub specular: f32,
}

/// The material's parameters at one surface point.
struct Local {
    base: Rgb,
    metallic: f32,
    distr: Microfacet,
    /// Probability of sampling the specular lobe.
    p_spec: f32,
}

impl MetalRough {
    fn at(&self, uv: Vec2) -> Local {
        let base = self.base_colour.eval(uv).clamp(Rgb::ZERO, Rgb::ONE);
        let (metallic, roughness) = match &self.metal_rough {
            Some(t) => {
                let c = t.eval(uv);
                (c.z, c.y)
            }
            None => (self.metallic, self.roughness),
        };
        let metallic = metallic.clamp(0.0, 1.0);
        let alpha = (roughness.clamp(0.0, 1.0).powi(2)).max(MIN_ALPHA);
        // Any split is unbiased (the pdf accounts for it); this one samples the specular lobe
        // in proportion to its share where it is cheap to tell, and never starves a lobe.
        let p_spec = if metallic >= 1.0 {
            1.0
        } else if self.specular <= 0.0 && metallic <= 0.0 {
            0.0
        } else {
            metallic + (1.0 - metallic) * 0.25
        };
        Local { base, metallic, distr: Microfacet::new(MicrofacetType::Ggx, alpha, alpha, true), p_spec }
    }

    /// f cos_o at a point whose parameters are `l`.
    fn eval_local(&self, l: &Local, wi: Vec3, wo: Vec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        let h = (wi + wo).normalize_or_zero();
        if h == Vec3::ZERO {
            return Rgb::ZERO;
        }
        let vh = wi.dot(h).max(0.0);
        let schlick = (1.0 - vh).powi(5);
        let spec = l.distr.d(h) * l.distr.g(wi, wo, h) / (4.0 * wi.z * wo.z);
        let metal = (l.base + (Rgb::ONE - l.base) * schlick) * spec;
        // The layer's weight is Fresnel at the incident angle, not at v.h as in the
        // specification's fresnel_mix: with v.h a white base reflects more than arrives at
        // grazing angles (`check_bsdf` measures it; docs/gltf.md gives the figure); at the
        // incident angle it is a convex mix of two lobes that each conserve energy.
        let f = self.specular * (DIELECTRIC_F0 + (1.0 - DIELECTRIC_F0) * (1.0 - wi.z).powi(5));
        let dielectric = l.base * (FRAC_1_PI * (1.0 - f)) + Rgb::splat(f * spec);
        (dielectric * (1.0 - l.metallic) + metal * l.metallic) * wo.z
    }

    fn pdf_local(&self, l: &Local, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        let mut pdf = 0.0;
        if l.p_spec > 0.0 {
            let h = (wi + wo).normalize_or_zero();
            let oh = wo.dot(h);
            if oh > 0.0 {
                pdf += l.p_spec * l.distr.pdf(wi, h) / (4.0 * oh);
            }
        }
        if l.p_spec < 1.0 {
            pdf += (1.0 - l.p_spec) * cosine_hemisphere_pdf(wo);
        }
        pdf
    }
}

impl Bsdf for MetalRough {
    fn sample(&self, uv: Vec2, wi: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let l = self.at(uv);
        let wo = if u_lobe < l.p_spec {
            let m = l.distr.sample_normal(wi, u);
            reflect_about(wi, m)
        } else {
            square_to_cosine_hemisphere(u)
        };
        if wo.z <= 0.0 {
            return None;
        }
        let pdf = self.pdf_local(&l, wi, wo);
        if pdf.is_nan() || pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        let weight = self.eval_local(&l, wi, wo) / pdf;
        Some(BsdfSample { wo, pdf, weight, eta: 1.0, delta: false })
    }

    fn eval(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> Rgb {
        self.eval_local(&self.at(uv), wi, wo)
    }

    fn pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> f32 {
        self.pdf_local(&self.at(uv), wi, wo)
    }

    fn has_smooth(&self) -> bool {
        true
    }

    fn albedo(&self, uv: Vec2, _wi: Vec3) -> Rgb {
        self.base_colour.eval(uv).clamp(Rgb::ZERO, Rgb::ONE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::{check_bsdf, incident_dirs};
    use crate::texture::Constant;

    fn material(base: Rgb, metallic: f32, roughness: f32, specular: f32) -> MetalRough {
        MetalRough { base_colour: Arc::new(Constant(base)), metal_rough: None, metallic, roughness, specular }
    }

    #[test]
    fn sampling_matches_the_density_and_energy_is_conserved() {
        let cases = [
            ("metal_rough dielectric", material(Rgb::new(0.8, 0.5, 0.2), 0.0, 0.5, 1.0)),
            ("metal_rough metal", material(Rgb::new(0.9, 0.7, 0.4), 1.0, 0.3, 1.0)),
            ("metal_rough half", material(Rgb::new(0.5, 0.5, 0.9), 0.5, 0.7, 1.0)),
            ("metal_rough smooth", material(Rgb::ONE, 0.0, 0.15, 1.0)),
        ];
        for (name, m) in &cases {
            for wi in incident_dirs() {
                check_bsdf(name, m, Vec2::ZERO, wi);
            }
        }
    }

    #[test]
    fn without_specular_it_is_lambert() {
        let m = material(Rgb::new(0.3, 0.6, 0.9), 0.0, 0.4, 0.0);
        let (wi, wo) = (Vec3::new(0.3, 0.1, 0.95).normalize(), Vec3::new(-0.5, 0.2, 0.84).normalize());
        let f = m.eval(Vec2::ZERO, wi, wo);
        let expected = Rgb::new(0.3, 0.6, 0.9) * FRAC_1_PI * wo.z;
        assert!((f - expected).abs().max_element() < 1e-7, "{f} vs {expected}");
        assert_eq!(m.pdf(Vec2::ZERO, wi, wo), cosine_hemisphere_pdf(wo));
    }

    #[test]
    fn a_white_metal_is_a_perfect_ggx_reflector() {
        // Base colour 1: Schlick's F is 1 at every angle, so the lobe is D G / (4 cos cos):
        // Mitsuba's roughconductor with material "none" and GGX.
        let m = material(Rgb::ONE, 1.0, 0.5, 1.0);
        let d = Microfacet::new(MicrofacetType::Ggx, 0.25, 0.25, true);
        let (wi, wo) = (Vec3::new(0.4, -0.2, 0.89).normalize(), Vec3::new(-0.3, 0.1, 0.95).normalize());
        let h = (wi + wo).normalize();
        let expected = d.d(h) * d.g(wi, wo, h) / (4.0 * wi.z);
        let f = m.eval(Vec2::ZERO, wi, wo);
        assert!((f - Rgb::splat(expected)).abs().max_element() < 1e-6 * expected, "{f} vs {expected}");
        assert_eq!(m.eval(Vec2::ZERO, -wi, wo), Rgb::ZERO, "one-sided");
    }
}
