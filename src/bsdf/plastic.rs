//! `plastic`: a diffuse base under a smooth dielectric coating: a delta specular reflection
//! plus a diffuse lobe attenuated by Fresnel transmission in and out and normalised for
//! internal scattering; one-sided, as Mitsuba's.
//!
//! Parameters of `plastic`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `diffuse_reflectance` | rgb, float or texture | 0.5 | The base's albedo. |
//! | `specular_reflectance` | rgb, float or texture | 1 | A tint of the coating's reflection. |
//! | `int_ior` | float or material name | `polypropylene` (1.49) | The coating's index of refraction. |
//! | `ext_ior` | float or material name | `air` (1.000277) | The index of refraction outside. |
//! | `nonlinear` | boolean | false | Model the colour shift of repeated internal bounces (R / (1 - R Fdr) instead of R / (1 - Fdr)). |
//!
//! Lobes are picked in proportion to F_i w and (1 - F_i)(1 - w) with w = mean specular /
//! (mean diffuse + mean specular) of the textures, as Mitsuba steers its samples.

use super::diffuse::reflectance_param;
use super::fresnel::{self, ior_param, reflect};
use super::interface::{Bsdf, BsdfSample};
use crate::error::Result;
use crate::math::Rgb;
use crate::math::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::params::LoadContext;
use crate::params::props::Props;
use crate::texture::Texture;
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// The `plastic` BSDF.
#[derive(Debug)]
pub struct Plastic {
    eta: f32,
    inv_eta2: f32,
    /// Diffuse Fresnel reflectance of the coating seen from inside.
    fdr_int: f32,
    diffuse_reflectance: Arc<dyn Texture>,
    specular_reflectance: Arc<dyn Texture>,
    nonlinear: bool,
    specular_sampling_weight: f32,
}

/// The scalar mean Mitsuba steers lobe selection by (mean of the texture's channels).
fn scalar_mean(t: &dyn Texture) -> f32 {
    let m = t.mean();
    (m.x + m.y + m.z) / 3.0
}

/// The weight w that biases lobe selection towards the specular lobe.
pub(crate) fn specular_sampling_weight(diffuse: &dyn Texture, specular: &dyn Texture) -> f32 {
    let (d, s) = (scalar_mean(diffuse), scalar_mean(specular));
    if d + s > 0.0 { s / (d + s) } else { 0.5 }
}

/// Probability of the specular lobe given how much the coating reflects (`reflected`) and
/// the sampling weight `w`.
#[inline]
pub(crate) fn specular_probability(reflected: f32, w: f32) -> f32 {
    let (s, d) = (reflected * w, (1.0 - reflected) * (1.0 - w));
    if s + d > 0.0 { s / (s + d) } else { 0.0 }
}

/// The base albedo with the internal bounces between coating and base summed up:
/// R / (1 - Fdr), or R / (1 - R Fdr) when `nonlinear`.
#[inline]
pub(crate) fn internal_scattering(r: Rgb, fdr: f32, nonlinear: bool) -> Rgb {
    if nonlinear { r / (Rgb::ONE - r * fdr) } else { r / (1.0 - fdr) }
}

impl Plastic {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        let int_ior = ior_param(props, "int_ior", "polypropylene")?;
        let ext_ior = ior_param(props, "ext_ior", "air")?;
        let eta = int_ior / ext_ior;
        let diffuse_reflectance = reflectance_param(props, "diffuse_reflectance", 0.5, ctx)?;
        let specular_reflectance = reflectance_param(props, "specular_reflectance", 1.0, ctx)?;
        let nonlinear = props.bool("nonlinear", false)?;
        Ok(Self {
            eta,
            inv_eta2: 1.0 / (eta * eta),
            fdr_int: fresnel::diffuse_reflectance(1.0 / eta),
            specular_sampling_weight: specular_sampling_weight(
                diffuse_reflectance.as_ref(),
                specular_reflectance.as_ref(),
            ),
            diffuse_reflectance,
            specular_reflectance,
            nonlinear,
        })
    }

    /// The diffuse lobe's f cos / (cos / pi), i.e. without the cosine-weighted density.
    fn diffuse_term(&self, uv: Vec2, f_i: f32, cos_o: f32) -> Rgb {
        let f_o = fresnel::dielectric(cos_o, self.eta).f;
        let base = internal_scattering(self.diffuse_reflectance.eval(uv), self.fdr_int, self.nonlinear);
        base * (self.inv_eta2 * (1.0 - f_i) * (1.0 - f_o))
    }
}

impl Bsdf for Plastic {
    fn sample(&self, uv: Vec2, wi: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let f_i = fresnel::dielectric(wi.z, self.eta).f;
        let p_spec = specular_probability(f_i, self.specular_sampling_weight);
        if u_lobe < p_spec {
            let weight = self.specular_reflectance.eval(uv) * (f_i / p_spec);
            return Some(BsdfSample { wo: reflect(wi), pdf: p_spec, weight, eta: 1.0, delta: true });
        }
        let p_diff = 1.0 - p_spec;
        let wo = square_to_cosine_hemisphere(u);
        let pdf = p_diff * cosine_hemisphere_pdf(wo);
        if pdf <= 0.0 {
            return None;
        }
        let weight = self.diffuse_term(uv, f_i, wo.z) / p_diff;
        Some(BsdfSample { wo, pdf, weight, eta: 1.0, delta: false })
    }

    fn eval(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> Rgb {
        self.eval_pdf(uv, wi, wo).0
    }

    fn pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> f32 {
        self.eval_pdf(uv, wi, wo).1
    }

    fn eval_pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return (Rgb::ZERO, 0.0);
        }
        let f_i = fresnel::dielectric(wi.z, self.eta).f;
        let cos_pdf = cosine_hemisphere_pdf(wo);
        let p_diff = 1.0 - specular_probability(f_i, self.specular_sampling_weight);
        (self.diffuse_term(uv, f_i, wo.z) * cos_pdf, p_diff * cos_pdf)
    }

    fn uses_uv(&self) -> bool {
        !(self.diffuse_reflectance.is_constant() && self.specular_reflectance.is_constant())
    }

    fn delta_lobe(&self, uv: Vec2, wi: Vec3) -> Option<(Vec3, Rgb)> {
        (wi.z > 0.0).then(|| (reflect(wi), self.specular_reflectance.eval(uv) * fresnel::dielectric(wi.z, self.eta).f))
    }

    fn has_smooth(&self) -> bool {
        true
    }

    fn has_delta_lobe(&self) -> bool {
        true
    }

    fn albedo(&self, uv: Vec2, _wi: Vec3) -> Rgb {
        self.diffuse_reflectance.eval(uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::*;
    use crate::params::node::Value;

    #[test]
    fn plastic_sampling_and_energy() {
        let plain = bsdf("plastic", vec![rgb("diffuse_reflectance", 0.8, 0.4, 0.1)]);
        let textured = bsdf(
            "plastic",
            vec![
                checker("diffuse_reflectance", 0.9, 0.2),
                float("int_ior", 1.9),
                prop("nonlinear", Value::Boolean(true)),
            ],
        );
        for (i, wi) in incident_dirs().into_iter().enumerate() {
            let r = check_bsdf(&format!("plastic {i}"), plain.as_ref(), Vec2::ZERO, wi);
            // Delta lobe: F_i exactly; the diffuse lobe by direct integration of eval.
            let f_i = fresnel::dielectric(wi.z, 1.49 / 1.000277).f;
            let diffuse = integrate_sphere(|wo| plain.eval(Vec2::ZERO, wi, wo).x);
            assert!(
                (r.albedo.x - (f_i + diffuse)).abs() < 4.0 * r.albedo_err.x + 1e-3,
                "{} vs {}",
                r.albedo.x,
                f_i + diffuse
            );
            assert!(r.delta_fraction > 0.0 && r.delta_fraction < 1.0);
            assert!((r.pdf_total + r.delta_fraction - 1.0).abs() < 3e-3);
            check_bsdf(&format!("plastic textured {i}"), textured.as_ref(), Vec2::new(0.3, 0.8), wi);
        }
    }

    #[test]
    fn the_delta_lobe_is_the_coating_sample_at_its_whole_weight() {
        let p = bsdf(
            "plastic",
            vec![rgb("diffuse_reflectance", 0.2, 0.3, 0.1), rgb("specular_reflectance", 0.9, 0.8, 1.0)],
        );
        for wi in incident_dirs() {
            let (wo, weight) = p.delta_lobe(Vec2::ZERO, wi).expect("a coating");
            // u_lobe 0 picks the coating (its probability is positive).
            let s = p.sample(Vec2::ZERO, wi, 0.0, Vec2::splat(0.5)).unwrap();
            // Exactly: the path tracer goes on along the ray it gathered along.
            assert!(s.delta && s.wo == wo, "{wi}");
            assert!((s.weight * s.pdf - weight).abs().max_element() < 1e-6, "{} vs {weight}", s.weight * s.pdf);
            let f_i = fresnel::dielectric(wi.z, 1.49 / 1.000277).f;
            assert!((weight - Rgb::new(0.9, 0.8, 1.0) * f_i).abs().max_element() < 1e-6);
        }
        assert!(p.delta_lobe(Vec2::ZERO, Vec3::new(0.0, 0.6, -0.8)).is_none(), "one-sided");
        assert!(bsdf("diffuse", vec![]).delta_lobe(Vec2::ZERO, Vec3::Z).is_none());
        assert!(p.has_delta_lobe() && !bsdf("diffuse", vec![]).has_delta_lobe());
    }

    #[test]
    fn white_plastic_is_nearly_energy_conserving() {
        // With a white base, internal scattering returns (almost) everything that enters:
        // the diffuse Fresnel fits are accurate to a fraction of a percent.
        let white = bsdf("plastic", vec![float("diffuse_reflectance", 1.0)]);
        for wi in incident_dirs() {
            let f_i = fresnel::dielectric(wi.z, 1.49 / 1.000277).f;
            let total = f_i + integrate_sphere(|wo| white.eval(Vec2::ZERO, wi, wo).x);
            assert!((total - 1.0).abs() < 0.01, "{total}");
        }
    }

    #[test]
    fn plastic_closed_form_and_errors() {
        let p = bsdf("plastic", vec![]);
        let (wi, wo) = (Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, 0.0, 1.0));
        let eta = 1.49f32 / 1.000277;
        let (fi, fo) = (fresnel::dielectric(0.8, eta).f, fresnel::dielectric(1.0, eta).f);
        let fdr = fresnel::diffuse_reflectance(1.0 / eta);
        let expect = 0.5 / (1.0 - fdr) / (eta * eta) * (1.0 - fi) * (1.0 - fo) / std::f32::consts::PI;
        assert!((p.eval(Vec2::ZERO, wi, wo).x - expect).abs() < 1e-6);
        assert_eq!(p.albedo(Vec2::ZERO, wi), Rgb::splat(0.5));
        assert!(p.sample(Vec2::ZERO, -wi, 0.0, Vec2::ZERO).is_none());
        let _ = bsdf("plastic", vec![string("int_ior", "bk7"), string("ext_ior", "water")]);
        assert!(bsdf_error("plastic", vec![float("int_ior", -1.5)]).contains("int_ior"));
        assert!(bsdf_error("plastic", vec![rgb("diffuse_reflectance", 2.0, 0.0, 0.0)]).contains("diffuse_reflectance"));
    }
}
