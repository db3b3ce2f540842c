//! `diffuse`: an ideal Lambertian reflector, one-sided (black from behind), as Mitsuba's.
//!
//! Parameters of `diffuse`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `reflectance` | rgb, float or texture | 0.5 | The albedo. An `<rgb>` must lie in \[0, 1\] (Mitsuba refuses others). |

use super::interface::{Bsdf, BsdfSample};
use crate::error::{Error, Result};
use crate::math::Rgb;
use crate::math::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::params::LoadContext;
use crate::params::node::Value;
use crate::params::props::Props;
use crate::texture::{Texture, spectrum_param};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;
use std::sync::Arc;

/// The `diffuse` BSDF.
#[derive(Debug)]
pub struct Diffuse {
    reflectance: Arc<dyn Texture>,
}

impl Diffuse {
    /// A diffuse surface of the given reflectance (values in \[0, 1\]), for scenes built in
    /// code.
    pub fn new(reflectance: Arc<dyn Texture>) -> Self {
        Self { reflectance }
    }

    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        Ok(Self { reflectance: reflectance_param(props, "reflectance", 0.5, ctx)? })
    }
}

/// Reads a reflectance-like colour parameter (albedo, specular reflectance or transmittance)
/// like [`spectrum_param`], with Mitsuba's range check: an `<rgb>` outside \[0, 1\] is an
/// error (bounded colours); negative numbers are refused too. Textures are not checked.
pub(crate) fn reflectance_param(
    props: &Props,
    name: &str,
    default: f32,
    ctx: &mut LoadContext,
) -> Result<Arc<dyn Texture>> {
    if let Some(p) = props.get(name)? {
        let bad = match p.value {
            Value::Rgb(c) => !(c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all()),
            Value::Float(v) => v < 0.0,
            Value::Integer(v) => v < 0,
            _ => false,
        };
        if bad {
            return Err(Error::at(
                &p.loc,
                format!("{}: \"{name}\" must be a reflectance in [0, 1]", props.node().describe()),
            ));
        }
    }
    spectrum_param(props, name, default, ctx)
}

impl Bsdf for Diffuse {
    fn sample(&self, uv: Vec2, wi: Vec3, _u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = square_to_cosine_hemisphere(u);
        let pdf = cosine_hemisphere_pdf(wo);
        if pdf <= 0.0 {
            return None;
        }
        // f cos / pdf = (R / pi) cos / (cos / pi) = R.
        Some(BsdfSample { wo, pdf, weight: self.reflectance.eval(uv), eta: 1.0, delta: false })
    }

    fn eval(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> Rgb {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Rgb::ZERO;
        }
        self.reflectance.eval(uv) * (wo.z * FRAC_1_PI)
    }

    fn pdf(&self, _uv: Vec2, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return 0.0;
        }
        cosine_hemisphere_pdf(wo)
    }

    fn eval_pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return (Rgb::ZERO, 0.0);
        }
        let pdf = cosine_hemisphere_pdf(wo);
        (self.reflectance.eval(uv) * pdf, pdf)
    }

    fn uses_uv(&self) -> bool {
        !self.reflectance.is_constant()
    }

    fn has_smooth(&self) -> bool {
        true
    }

    fn albedo(&self, uv: Vec2, _wi: Vec3) -> Rgb {
        self.reflectance.eval(uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::*;

    #[test]
    fn diffuse_samples_match_pdf_and_albedo_is_the_reflectance() {
        let plain = bsdf("diffuse", vec![rgb("reflectance", 0.2, 0.5, 0.9)]);
        let textured = bsdf("diffuse", vec![checker("reflectance", 0.8, 0.3)]);
        for (i, wi) in incident_dirs().into_iter().enumerate() {
            let r = check_bsdf(&format!("diffuse {i}"), plain.as_ref(), Vec2::ZERO, wi);
            assert!((r.albedo - Rgb::new(0.2, 0.5, 0.9)).abs().max_element() < 1e-5, "{}", r.albedo);
            assert!((r.pdf_total - 1.0).abs() < 1e-3);
            // Checkerboard: (0.1, 0.1) is in a color0 check, (0.6, 0.1) in a color1 check.
            let r = check_bsdf(&format!("diffuse textured {i}"), textured.as_ref(), Vec2::new(0.6, 0.1), wi);
            assert!((r.albedo - Rgb::splat(0.3)).abs().max_element() < 1e-5, "{}", r.albedo);
        }
        assert_eq!(textured.albedo(Vec2::new(0.1, 0.1), Vec3::Z), Rgb::splat(0.8));
    }

    #[test]
    fn diffuse_is_one_sided_and_defaults_to_half() {
        let d = bsdf("diffuse", vec![]);
        let wi = Vec3::new(0.0, 0.6, 0.8);
        assert_eq!(d.albedo(Vec2::ZERO, wi), Rgb::splat(0.5));
        assert!(d.sample(Vec2::ZERO, -wi, 0.5, Vec2::splat(0.5)).is_none());
        assert_eq!(d.eval(Vec2::ZERO, -wi, Vec3::Z), Rgb::ZERO);
        assert_eq!(d.eval(Vec2::ZERO, wi, -Vec3::Z), Rgb::ZERO);
        assert_eq!(d.pdf(Vec2::ZERO, wi, -Vec3::Z), 0.0);
        let e = d.eval(Vec2::ZERO, wi, Vec3::Z);
        assert!((e - Rgb::splat(0.5 / std::f32::consts::PI)).abs().max_element() < 1e-7);
    }

    #[test]
    fn diffuse_rejects_out_of_range_reflectance() {
        assert!(bsdf_error("diffuse", vec![rgb("reflectance", 1.2, 0.5, 0.5)]).contains("reflectance"));
        assert!(bsdf_error("diffuse", vec![float("reflectance", -0.1)]).contains("reflectance"));
        assert!(bsdf_error("diffuse", vec![string("reflectance", "red")]).contains("rgb"));
        assert!(bsdf_error("diffuse", vec![float("albedo", 0.3)]).contains("unreferenced"));
    }
}
