//! `conductor`: a smooth metal, a delta reflection weighted by the exact conductor Fresnel
//! reflectance; one-sided, as Mitsuba's.
//!
//! Parameters of `conductor`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `material` | string | `none` | Only `none` (no Fresnel: an ideal mirror, eta = 0 and k = 1) is supported; Mitsuba's measured-metal presets (Au, Cu, ...) are not. Not together with `eta` or `k`. |
//! | `eta` | rgb, float or texture | 0 | The real part of the complex index of refraction eta + i k of the metal relative to the outside. Must not be negative. |
//! | `k` | rgb, float or texture | 1 | The imaginary part, k. Must not be negative. |
//! | `specular_reflectance` | rgb, float or texture | 1 | A tint. |

use super::diffuse::reflectance_param;
use super::fresnel::{self, reflect};
use super::interface::{Bsdf, BsdfSample};
use crate::error::Result;
use crate::math::Rgb;
use crate::params::LoadContext;
use crate::params::props::Props;
use crate::texture::{Texture, spectrum_param};
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// The complex index of refraction of a metal, as read by both conductor plugins.
#[derive(Debug)]
pub struct ConductorIor {
    /// Real part.
    pub eta: Arc<dyn Texture>,
    /// Imaginary part (extinction).
    pub k: Arc<dyn Texture>,
}

impl ConductorIor {
    /// True when neither part varies over the surface.
    pub fn is_constant(&self) -> bool {
        self.eta.is_constant() && self.k.is_constant()
    }

    /// Reads `material`, `eta` and `k` with Mitsuba's defaults.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        let material = props.string("material", "none")?;
        if material != "none" {
            if props.has("eta") || props.has("k") {
                return Err(props.error("specify either \"eta\"/\"k\" or \"material\", not both"));
            }
            return Err(props.error(format!(
                "conductor material \"{material}\" is not supported (only \"none\"); give \"eta\" and \"k\" instead"
            )));
        }
        let eta = spectrum_param(props, "eta", 0.0, ctx)?;
        let k = spectrum_param(props, "k", 1.0, ctx)?;
        for (name, t) in [("eta", &eta), ("k", &k)] {
            if t.mean().min_element() < 0.0 {
                return Err(props.error(format!("\"{name}\" must not be negative")));
            }
        }
        Ok(Self { eta, k })
    }

    /// Fresnel reflectance at `uv` for incident cosine `cos_theta_i` (> 0).
    #[inline]
    pub fn fresnel(&self, uv: Vec2, cos_theta_i: f32) -> Rgb {
        fresnel::conductor(cos_theta_i, self.eta.eval(uv), self.k.eval(uv))
    }
}

/// The `conductor` BSDF.
#[derive(Debug)]
pub struct Conductor {
    ior: ConductorIor,
    specular_reflectance: Arc<dyn Texture>,
}

impl Conductor {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        Ok(Self {
            ior: ConductorIor::from_props(props, ctx)?,
            specular_reflectance: reflectance_param(props, "specular_reflectance", 1.0, ctx)?,
        })
    }
}

impl Bsdf for Conductor {
    fn sample(&self, uv: Vec2, wi: Vec3, _u_lobe: f32, _u: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let weight = self.specular_reflectance.eval(uv) * self.ior.fresnel(uv, wi.z);
        Some(BsdfSample { wo: reflect(wi), pdf: 1.0, weight, eta: 1.0, delta: true })
    }

    fn eval(&self, _uv: Vec2, _wi: Vec3, _wo: Vec3) -> Rgb {
        Rgb::ZERO
    }

    fn pdf(&self, _uv: Vec2, _wi: Vec3, _wo: Vec3) -> f32 {
        0.0
    }

    fn uses_uv(&self) -> bool {
        !(self.ior.is_constant() && self.specular_reflectance.is_constant())
    }

    fn has_smooth(&self) -> bool {
        false
    }

    fn albedo(&self, uv: Vec2, _wi: Vec3) -> Rgb {
        self.specular_reflectance.eval(uv) * self.ior.fresnel(uv, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::*;

    #[test]
    fn mirror_by_default_and_fresnel_weighted_with_eta_k() {
        let mirror = bsdf("conductor", vec![]);
        let gold = bsdf(
            "conductor",
            vec![rgb("eta", 0.2, 0.45, 1.4), rgb("k", 3.6, 2.4, 1.8), rgb("specular_reflectance", 1.0, 0.9, 0.8)],
        );
        let textured = bsdf("conductor", vec![checker("specular_reflectance", 0.7, 0.2)]);
        for (i, wi) in incident_dirs().into_iter().enumerate() {
            let r = check_bsdf(&format!("mirror {i}"), mirror.as_ref(), Vec2::ZERO, wi);
            assert!((r.albedo - Rgb::ONE).abs().max_element() < 1e-5, "{}", r.albedo);
            assert_eq!(r.delta_fraction, 1.0);
            let s = mirror.sample(Vec2::ZERO, wi, 0.3, Vec2::splat(0.5)).unwrap();
            assert!((s.wo - Vec3::new(-wi.x, -wi.y, wi.z)).length() < 1e-6 && s.delta && s.pdf == 1.0);

            let r = check_bsdf(&format!("gold {i}"), gold.as_ref(), Vec2::ZERO, wi);
            let f =
                fresnel::conductor(wi.z, Rgb::new(0.2, 0.45, 1.4), Rgb::new(3.6, 2.4, 1.8)) * Rgb::new(1.0, 0.9, 0.8);
            assert!((r.albedo - f).abs().max_element() < 1e-5, "{} vs {f}", r.albedo);

            let r = check_bsdf(&format!("conductor textured {i}"), textured.as_ref(), Vec2::new(0.7, 0.2), wi);
            assert!((r.albedo - Rgb::splat(0.2)).abs().max_element() < 1e-5);
        }
        assert!(mirror.sample(Vec2::ZERO, -Vec3::Z, 0.5, Vec2::ZERO).is_none());
        let f0 = gold.albedo(Vec2::ZERO, Vec3::Z);
        assert!(
            (f0 - fresnel::conductor(1.0, Rgb::new(0.2, 0.45, 1.4), Rgb::new(3.6, 2.4, 1.8)) * Rgb::new(1.0, 0.9, 0.8))
                .abs()
                .max_element()
                < 1e-6
        );
    }

    #[test]
    fn conductor_parameter_errors() {
        assert!(bsdf_error("conductor", vec![string("material", "Au")]).contains("not supported"));
        assert!(bsdf_error("conductor", vec![string("material", "Au"), float("eta", 0.2)]).contains("not both"));
        assert!(bsdf_error("conductor", vec![float("k", -1.0)]).contains("negative"));
        let _ = bsdf("conductor", vec![string("material", "none"), float("eta", 1.5), float("k", 0.0)]);
    }
}
