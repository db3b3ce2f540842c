//! `dielectric`: a smooth interface between two dielectrics (glass, water): a delta
//! reflection and a delta refraction, one chosen in proportion to the Fresnel reflectance,
//! from either side, as Mitsuba's.
//!
//! Parameters of `dielectric`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `int_ior` | float or material name | `bk7` (1.5046) | The index of refraction inside (below the normal). |
//! | `ext_ior` | float or material name | `air` (1.000277) | The index of refraction outside. |
//! | `specular_reflectance` | rgb, float or texture | 1 | A tint of the reflected lobe. |
//! | `specular_transmittance` | rgb, float or texture | 1 | A tint of the refracted lobe. |
//!
//! Refracted radiance is scaled by 1/eta^2 (eta the relative index along the path), as
//! Mitsuba does in radiance transport, and `BsdfSample::eta` carries eta for the integrator.

use super::diffuse::reflectance_param;
use super::fresnel::{self, ior_param, reflect, refract};
use super::interface::{Bsdf, BsdfSample};
use crate::error::Result;
use crate::math::Rgb;
use crate::params::LoadContext;
use crate::params::props::Props;
use crate::texture::Texture;
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// The `dielectric` BSDF.
#[derive(Debug)]
pub struct Dielectric {
    /// int_ior / ext_ior.
    eta: f32,
    specular_reflectance: Arc<dyn Texture>,
    specular_transmittance: Arc<dyn Texture>,
}

impl Dielectric {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        let int_ior = ior_param(props, "int_ior", "bk7")?;
        let ext_ior = ior_param(props, "ext_ior", "air")?;
        Ok(Self {
            eta: int_ior / ext_ior,
            specular_reflectance: reflectance_param(props, "specular_reflectance", 1.0, ctx)?,
            specular_transmittance: reflectance_param(props, "specular_transmittance", 1.0, ctx)?,
        })
    }
}

impl Bsdf for Dielectric {
    fn sample(&self, uv: Vec2, wi: Vec3, u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        let fr = fresnel::dielectric(wi.z, self.eta);
        let r = fr.f;
        if u_lobe <= r && r > 0.0 {
            Some(BsdfSample {
                wo: reflect(wi),
                pdf: r,
                weight: self.specular_reflectance.eval(uv),
                eta: 1.0,
                delta: true,
            })
        } else {
            let t = 1.0 - r;
            if t <= 0.0 {
                return None;
            }
            // Radiance is compressed into the smaller solid angle on the denser side.
            let weight = self.specular_transmittance.eval(uv) * (fr.eta_ti * fr.eta_ti);
            let wo = refract(wi, fr.cos_theta_t, fr.eta_ti);
            Some(BsdfSample { wo, pdf: t, weight, eta: fr.eta_it, delta: true })
        }
    }

    fn eval(&self, _uv: Vec2, _wi: Vec3, _wo: Vec3) -> Rgb {
        Rgb::ZERO
    }

    fn pdf(&self, _uv: Vec2, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }

    fn uses_uv(&self) -> bool {
        !(self.specular_reflectance.is_constant() && self.specular_transmittance.is_constant())
    }

    fn has_smooth(&self) -> bool {
        false
    }

    fn albedo(&self, _uv: Vec2, _wi: Vec3) -> Rgb {
        Rgb::ONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::*;

    #[test]
    fn reflection_and_transmission_conserve_energy() {
        let glass = bsdf("dielectric", vec![]);
        let water = bsdf("dielectric", vec![string("int_ior", "water"), float("ext_ior", 1.0)]);
        for (name, b, eta) in [("glass", &glass, 1.5046f32 / 1.000277), ("water", &water, 1.333)] {
            for (i, wi) in incident_dirs().into_iter().enumerate() {
                for (side, w) in [("outside", wi), ("inside", Vec3::new(wi.x, wi.y, -wi.z))] {
                    let r = check_bsdf(&format!("dielectric {name} {side} {i}"), b.as_ref(), Vec2::ZERO, w);
                    assert_eq!(r.delta_fraction, 1.0);
                    // Reflected plus transmitted energy (radiance scale undone) is one.
                    assert!((r.energy - Rgb::ONE).abs().max_element() < 1e-4, "{}", r.energy);
                    // The sampled weights themselves: F + (1 - F) / eta_path^2.
                    let fr = fresnel::dielectric(w.z, eta);
                    let expect = fr.f + (1.0 - fr.f) * fr.eta_ti * fr.eta_ti;
                    assert!((r.albedo.x - expect).abs() < 4.0 * r.albedo_err.x + 1e-4, "{} vs {expect}", r.albedo.x);
                }
            }
        }
    }

    #[test]
    fn dielectric_directions_and_tints() {
        let b = bsdf(
            "dielectric",
            vec![float("int_ior", 1.5), float("ext_ior", 1.0), rgb("specular_transmittance", 0.5, 0.6, 0.7)],
        );
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let f = fresnel::dielectric(0.8, 1.5).f;
        let refl = b.sample(Vec2::ZERO, wi, f * 0.5, Vec2::ZERO).unwrap();
        assert_eq!(refl.wo, Vec3::new(-0.6, 0.0, 0.8));
        assert!((refl.pdf - f).abs() < 1e-6 && refl.weight == Rgb::ONE && refl.eta == 1.0);
        let tr = b.sample(Vec2::ZERO, wi, 0.99, Vec2::ZERO).unwrap();
        assert!(tr.wo.z < 0.0 && (tr.wo.x + 0.4).abs() < 1e-6, "{}", tr.wo);
        assert!((tr.eta - 1.5).abs() < 1e-6);
        assert!((tr.weight - Rgb::new(0.5, 0.6, 0.7) / 2.25).abs().max_element() < 1e-6);
        // From inside beyond the critical angle: only reflection.
        let tir = b.sample(Vec2::ZERO, Vec3::new(0.8, 0.0, -0.6), 0.999, Vec2::ZERO).unwrap();
        assert_eq!(tir.wo, Vec3::new(-0.8, 0.0, -0.6));
        assert!(!b.has_smooth() && b.albedo(Vec2::ZERO, wi) == Rgb::ONE);
        // Textured tints weight their lobes.
        let tinted = bsdf(
            "dielectric",
            vec![checker("specular_reflectance", 0.8, 0.4), checker("specular_transmittance", 0.6, 0.3)],
        );
        let r = check_bsdf("dielectric textured", tinted.as_ref(), Vec2::new(0.7, 0.3), wi);
        let fr = fresnel::dielectric(wi.z, 1.5046 / 1.000277);
        let expect = 0.4 * fr.f + 0.3 * (1.0 - fr.f) * fr.eta_ti * fr.eta_ti;
        assert!((r.albedo.x - expect).abs() < 4.0 * r.albedo_err.x + 1e-4, "{} vs {expect}", r.albedo.x);
    }

    #[test]
    fn dielectric_parameter_errors() {
        assert!(bsdf_error("dielectric", vec![float("int_ior", 0.0)]).contains("int_ior"));
        assert!(bsdf_error("dielectric", vec![float("ext_ior", -1.0)]).contains("ext_ior"));
        assert!(bsdf_error("dielectric", vec![string("int_ior", "kryptonite")]).contains("unknown material"));
    }
}
