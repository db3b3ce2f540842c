//! What every BSDF answers, in Mitsuba 3's conventions: both directions point away from the
//! surface and are given in the local shading frame (normal = +Z); `eval` includes the
//! foreshortening factor |cos theta_o|.

use crate::math::Rgb;
use glam::{Vec2, Vec3};
use std::fmt::Debug;

/// The result of sampling a BSDF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// The sampled direction (local frame).
    pub wo: Vec3,
    /// Its density: solid angle for smooth lobes; for a delta lobe, the discrete probability of
    /// having chosen it.
    pub pdf: f32,
    /// `eval(wi, wo) / pdf` (for a delta lobe, the lobe's weight over its probability).
    pub weight: Rgb,
    /// Relative index of refraction along the sampled path (1 for reflection).
    pub eta: f32,
    /// True when `wo` came from a Dirac delta lobe (no emitter-sampling counterpart).
    pub delta: bool,
}

/// A surface scattering model.
pub trait Bsdf: Send + Sync + Debug {
    /// Samples an outgoing direction for incident `wi`. `u_lobe` chooses between lobes, `u`
    /// the direction within one. `None` when no direction can be produced (e.g. `wi` below a
    /// one-sided surface).
    fn sample(&self, uv: Vec2, wi: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample>;

    /// f(wi, wo) |cos theta_o| of the smooth (non-delta) components.
    fn eval(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> Rgb;

    /// Solid-angle density with which `sample` produces `wo` through its smooth components
    /// (including the probability of choosing them).
    fn pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> f32;

    /// [`Bsdf::eval`] and [`Bsdf::pdf`] together, for emitter sampling, which needs both:
    /// BSDFs whose two share work (the half vector, D, Fresnel) compute it once.
    fn eval_pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        (self.eval(uv, wi, wo), self.pdf(uv, wi, wo))
    }

    /// True when the BSDF has a smooth component, so that emitter sampling can help.
    fn has_smooth(&self) -> bool;

    /// True when some parameter varies over the surface, so that the surface's uv must be
    /// computed (a sphere's costs two atan2; most spheres are plain colours).
    fn uses_uv(&self) -> bool {
        true
    }

    /// A reflectance colour for the albedo AOV (diffuse reflectance, or the specular tint of
    /// a purely specular material), for the side `wi` is on.
    fn albedo(&self, uv: Vec2, wi: Vec3) -> Rgb;

    /// For a BSDF whose [`Bsdf::sample`] picks at random between one Dirac delta lobe and
    /// smooth ones (a smooth coating over a diffuse base): the delta lobe's direction and its
    /// whole weight, as if it were always picked. A sample of that lobe has this weight over
    /// the probability of the pick. The path tracer gathers the emission the lobe sees at every
    /// such vertex, and not only when the lobe is picked. `None` for other BSDFs.
    fn delta_lobe(&self, _uv: Vec2, _wi: Vec3) -> Option<(Vec3, Rgb)> {
        None
    }

    /// For a glossy BSDF, whose reflection of light from `wi` gathers about one direction (a
    /// rough metal's, about the mirror direction): that axis (local frame) and the lobe's
    /// roughness alpha, at which emitters that can aim their samples (the envmap, see
    /// [`crate::emitter::Aim`]) aim them instead of about the normal. `None` (the default) for
    /// lobes spread like the diffuse cosine, or no reflection from that side.
    fn glossy_lobe(&self, _uv: Vec2, _wi: Vec3) -> Option<(Vec3, f32)> {
        None
    }

    /// True when [`Bsdf::delta_lobe`] can return a lobe (for some side and point), so that the
    /// path tracer asks only surfaces that have one.
    fn has_delta_lobe(&self) -> bool {
        false
    }
}

/// A surface that absorbs all light: for geometry that is only intersected (tests,
/// benchmarks, occluders).
#[derive(Clone, Copy, Debug, Default)]
pub struct Absorber;

impl Bsdf for Absorber {
    fn sample(&self, _: Vec2, _: Vec3, _: f32, _: Vec2) -> Option<BsdfSample> {
        None
    }
    fn eval(&self, _: Vec2, _: Vec3, _: Vec3) -> Rgb {
        Rgb::ZERO
    }
    fn pdf(&self, _: Vec2, _: Vec3, _: Vec3) -> f32 {
        0.0
    }
    fn has_smooth(&self) -> bool {
        false
    }
    fn albedo(&self, _: Vec2, _: Vec3) -> Rgb {
        Rgb::ZERO
    }
}
