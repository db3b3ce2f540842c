//! `roughconductor`: a rough metal, the Cook-Torrance microfacet model with conductor
//! Fresnel and Smith shadowing (Walter et al. 2007), one-sided, as Mitsuba's.
//!
//! Parameters of `roughconductor`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `distribution` | string | `beckmann` | Microfacet distribution: `beckmann` or `ggx`. |
//! | `alpha` | float | 0.1 | Roughness; or give `alpha_u` and `alpha_v` instead. |
//! | `alpha_u` | float | 0.1 | Roughness along the first tangent, given with `alpha_v` (an anisotropic surface). |
//! | `alpha_v` | float | 0.1 | Roughness along the second tangent, given with `alpha_u`. |
//! | `sample_visible` | boolean | true | Sample visible normals. |
//! | `material` | string | `none` | As `conductor`'s: only `none`, a perfect reflector. |
//! | `eta` | rgb, float or texture | 0 | As `conductor`'s. |
//! | `k` | rgb, float or texture | 1 | As `conductor`'s. |
//! | `specular_reflectance` | rgb, float or texture | 1 | A tint. |
//!
//! Roughnesses are floats only (no textures) and must not be negative.

use super::conductor::ConductorIor;
use super::diffuse::reflectance_param;
use super::fresnel::reflect_about;
use super::interface::{Bsdf, BsdfSample};
use super::microfacet::Microfacet;
use crate::error::Result;
use crate::math::Rgb;
use crate::params::LoadContext;
use crate::params::props::Props;
use crate::texture::Texture;
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// The `roughconductor` BSDF.
#[derive(Debug)]
pub struct RoughConductor {
    distr: Microfacet,
    ior: ConductorIor,
    specular_reflectance: Arc<dyn Texture>,
}

impl RoughConductor {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        Ok(Self {
            ior: ConductorIor::from_props(props, ctx)?,
            distr: Microfacet::from_props(props)?,
            specular_reflectance: reflectance_param(props, "specular_reflectance", 1.0, ctx)?,
        })
    }
}

impl Bsdf for RoughConductor {
    fn sample(&self, uv: Vec2, wi: Vec3, _u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let (m, pdf_m) = self.distr.sample(wi, u);
        let wo = reflect_about(wi, m);
        let wo_m = wo.dot(m);
        if pdf_m <= 0.0 || wo.z <= 0.0 || wo_m <= 0.0 {
            return None;
        }
        // eval / pdf simplifies: with visible normals to F G1(wo); otherwise to
        // F G (wi . m) / (cos_i cos_m).
        let shadow = if self.distr.sample_visible {
            self.distr.smith_g1(wo, m)
        } else {
            self.distr.g(wi, wo, m) * wi.dot(m) / (wi.z * m.z)
        };
        let weight = self.ior.fresnel(uv, wi.dot(m)) * self.specular_reflectance.eval(uv) * shadow;
        // Jacobian of the reflection about m.
        let pdf = pdf_m / (4.0 * wo_m);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight, eta: 1.0, delta: false })
    }

    fn eval(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> Rgb {
        self.eval_pdf(uv, wi, wo).0
    }

    fn pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> f32 {
        self.eval_pdf(uv, wi, wo).1
    }

    fn eval_pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        let h = (wi + wo).normalize();
        // The sides smith_g1 rejects (no value) must get no density either.
        if wi.z <= 0.0 || wo.z <= 0.0 || wi.dot(h) <= 0.0 || wo.dot(h) <= 0.0 {
            return (Rgb::ZERO, 0.0);
        }
        let d = self.distr.d(h);
        if d == 0.0 {
            return (Rgb::ZERO, 0.0);
        }
        let g1_i = self.distr.smith_g1(wi, h);
        // f cos_o = F D G / (4 cos_i cos_o) cos_o
        let value = d * (g1_i * self.distr.smith_g1(wo, h)) / (4.0 * wi.z);
        let f = self.ior.fresnel(uv, wi.dot(h)) * self.specular_reflectance.eval(uv) * value;
        let pdf =
            if self.distr.sample_visible { d * g1_i / (4.0 * wi.z) } else { self.distr.pdf(wi, h) / (4.0 * wo.dot(h)) };
        (f, pdf)
    }

    fn uses_uv(&self) -> bool {
        !(self.ior.is_constant() && self.specular_reflectance.is_constant())
    }

    fn has_smooth(&self) -> bool {
        true
    }

    fn glossy_lobe(&self, _uv: Vec2, wi: Vec3) -> Option<(Vec3, f32)> {
        // The mirror direction; the wider of an anisotropic lobe's two roughnesses.
        (wi.z > 0.0).then(|| (Vec3::new(-wi.x, -wi.y, wi.z), self.distr.alpha_u.max(self.distr.alpha_v)))
    }

    fn albedo(&self, uv: Vec2, _wi: Vec3) -> Rgb {
        self.specular_reflectance.eval(uv) * self.ior.fresnel(uv, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::*;
    use crate::params::node::Value;

    /// Sampling, weights and energy for low, medium and high roughness at all test angles.
    fn check_distribution(dist: &str) {
        let wis = incident_dirs();
        {
            for alpha in [0.05, 0.3, 0.9] {
                let b = bsdf("roughconductor", vec![string("distribution", dist), float("alpha", alpha)]);
                for (i, &wi) in wis.iter().enumerate() {
                    let r = check_bsdf(&format!("roughconductor {dist} {alpha} {i}"), b.as_ref(), Vec2::ZERO, wi);
                    // The sampled albedo equals the integral of eval, up to Mitsuba's Beckmann
                    // masking fit: sampling follows exact masking, eval the fit.
                    let direct = integrate_sphere(|wo| b.eval(Vec2::ZERO, wi, wo).x);
                    let fit = if dist == "beckmann" { 0.004 * direct } else { 0.0 };
                    let tol = 4.0 * r.albedo_err.x + 1e-3 + fit;
                    assert!((r.albedo.x - direct).abs() < tol, "{dist} {alpha} {i}: {} vs {direct}", r.albedo.x);
                    if alpha < 0.1 && i < 2 {
                        assert!(r.albedo.x > 0.97, "smooth-ish metal keeps its energy: {}", r.albedo.x);
                    }
                }
            }
        }
    }

    #[test]
    fn rough_conductor_beckmann() {
        check_distribution("beckmann");
    }

    #[test]
    fn rough_conductor_ggx() {
        check_distribution("ggx");
    }

    #[test]
    fn rough_conductor_variants() {
        let wi = incident_dirs()[1];
        let aniso =
            bsdf("roughconductor", vec![string("distribution", "ggx"), float("alpha_u", 0.1), float("alpha_v", 0.5)]);
        check_bsdf("roughconductor aniso", aniso.as_ref(), Vec2::ZERO, wi);
        let aniso_b = bsdf("roughconductor", vec![float("alpha_u", 0.4), float("alpha_v", 0.1)]);
        check_bsdf("roughconductor aniso beckmann", aniso_b.as_ref(), Vec2::ZERO, incident_dirs()[2]);
        for dist in ["beckmann", "ggx"] {
            let all = bsdf(
                "roughconductor",
                vec![string("distribution", dist), float("alpha", 0.3), prop("sample_visible", Value::Boolean(false))],
            );
            check_bsdf(&format!("roughconductor all normals {dist}"), all.as_ref(), Vec2::ZERO, wi);
        }
        let tinted = bsdf(
            "roughconductor",
            vec![
                string("distribution", "ggx"),
                float("alpha", 0.2),
                rgb("eta", 0.2, 0.9, 1.1),
                rgb("k", 3.9, 2.4, 2.2),
                checker("specular_reflectance", 0.9, 0.5),
            ],
        );
        for (i, wi) in incident_dirs().into_iter().enumerate() {
            let r = check_bsdf(&format!("roughconductor tinted {i}"), tinted.as_ref(), Vec2::new(0.1, 0.1), wi);
            assert!(r.albedo.max_element() < 0.9);
        }
        assert!(tinted.sample(Vec2::ZERO, Vec3::new(0.0, 0.6, -0.8), 0.5, Vec2::splat(0.5)).is_none());
        assert_eq!(tinted.eval(Vec2::ZERO, Vec3::Z, -Vec3::Z), Rgb::ZERO);
    }

    #[test]
    fn rough_conductor_parameter_errors() {
        assert!(bsdf_error("roughconductor", vec![float("alpha", -0.1)]).contains("negative"));
        assert!(bsdf_error("roughconductor", vec![string("distribution", "phong")]).contains("distribution"));
        assert!(bsdf_error("roughconductor", vec![float("alpha_u", 0.1)]).contains("alpha_v"));
        assert!(
            bsdf_error("roughconductor", vec![float("alpha", 0.1), float("alpha_u", 0.1), float("alpha_v", 0.1)])
                .contains("not both")
        );
    }
}
