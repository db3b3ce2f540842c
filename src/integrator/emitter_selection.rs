//! Which emitter next-event estimation samples at a surface point.
//!
//! Mitsuba picks one uniformly, so that a small bright lamp and a dim sky get half the shadow
//! rays each wherever the point is. Here each emitter is weighed by how much it could add at
//! the point *and how badly it needs the shadow ray*:
//!
//! - the irradiance it could deliver there, unoccluded: luminance times the solid angle it
//!   subtends times the cosine at the point (pi times the mean radiance for the environment);
//! - times the share of the directions around the point that it leaves uncovered: for an
//!   area light seen from afar nearly 1, falling as the point nears it; for the environment
//!   1 - (the solid angle its light is spread over) / (4 pi); for a delta light 1. A light
//!   that fills the sky is found as well by the BSDF-sampled ray, whose hit MIS weighs in
//!   anyway; a small one (and a delta light, which only a shadow ray can reach) is found by
//!   next-event estimation or not at all. So a constant environment next to a sun or a lamp
//!   gets few shadow rays, an environment that is mostly one bright sun keeps its share.
//!
//! The weights are mixed with a uniform share ([`UNIFORM_SHARE`]), so that an emitter the
//! estimate undervalues (an environment seen through a gap, a panel at a grazing angle, a
//! light behind a transmissive surface) keeps a fair chance. Every emitter keeps a positive
//! probability everywhere and MIS weighs BSDF-sampled hits with the same probabilities
//! ([`EmitterSelection::pdf`] at the vertex the ray left), so the image's expectation is
//! unchanged: only its noise is. On the Mitsuba cross-check scenes with several emitters it
//! lowers the error at equal samples on all but one, a constant sky and a weak sun over flat
//! cards (textures_jpg_exr), where uniform picking happens to balance the two exactly; the
//! figures are in `docs/benchmarks.md`.
//!
//! With a single emitter nothing is computed.

use crate::emitter::Emitter;
use crate::math::spectrum::luminance;
use crate::shape::{Analytic, Mesh};
use glam::Vec3;
use std::f32::consts::PI;

/// Fraction of the probability spread uniformly over the emitters, whatever the weights.
pub const UNIFORM_SHARE: f32 = 0.1;

/// What the selection knows of an emitter.
#[derive(Clone, Copy, Debug)]
enum Estimate {
    /// The same everywhere (the environment): its weight.
    Uniform(f32),
    /// Parallel light: luminance of its irradiance, and the unit direction towards it.
    Directional { irradiance: f32, towards: Vec3 },
    /// A point (or spot) light: luminance of its intensity, and where it is.
    Point { intensity: f32, position: Vec3 },
    /// A shape's emission: luminance of its radiance, centroid, surface area, and the normal
    /// of its front side if it is flat.
    Area { radiance: f32, centroid: Vec3, area: f32, normal: Option<Vec3> },
}

impl Estimate {
    fn of(e: &Emitter, meshes: &[Mesh]) -> Self {
        let environment = |irradiance: f32, solid_angle: f32| {
            Estimate::Uniform(irradiance * (1.0 - solid_angle / (4.0 * PI)).clamp(0.0, 1.0))
        };
        match e {
            Emitter::Constant(c) => environment(PI * luminance(c.radiance), 4.0 * PI),
            Emitter::Envmap(m) => environment(PI * m.mean_luminance(), m.effective_solid_angle()),
            Emitter::Directional(d) => {
                Estimate::Directional { irradiance: luminance(d.irradiance).max(0.0), towards: -d.direction }
            }
            Emitter::Point(l) => Estimate::Point { intensity: luminance(l.intensity).max(0.0), position: l.position },
            Emitter::Spot(l) => Estimate::Point { intensity: luminance(l.intensity).max(0.0), position: l.position },
            Emitter::Area(a) => {
                let mesh = &meshes[a.mesh];
                let radiance = luminance(a.radiance).max(0.0);
                if let Some(Analytic::Sphere { center, radius, .. }) = mesh.analytic {
                    let area = 4.0 * PI * radius * radius;
                    return Estimate::Area { radiance, centroid: center, area, normal: None };
                }
                let (mut area, mut centroid) = (0.0f32, Vec3::ZERO);
                for i in 0..mesh.triangles.len() {
                    let a = mesh.triangle_area(i);
                    let [p, q, r] = mesh.corners(i);
                    area += a;
                    centroid += (p + q + r) * (a / 3.0);
                }
                let centroid = if area > 0.0 { centroid / area } else { Vec3::ZERO };
                // Flat when every face faces the same way and no shading normals bend it.
                let n0 = if mesh.triangles.is_empty() { Vec3::ZERO } else { mesh.face_normal(0) };
                let flat = mesh.normals.is_empty()
                    && mesh.normal_map.is_none()
                    && (0..mesh.triangles.len()).all(|i| mesh.face_normal(i).dot(n0) > 1.0 - 1e-4);
                Estimate::Area { radiance, centroid, area, normal: flat.then_some(n0) }
            }
        }
    }

    /// The emitter's weight at `p` on a surface of unit normal `n` (see the module's notes).
    #[inline]
    fn weight(&self, p: Vec3, n: Vec3) -> f32 {
        match *self {
            Estimate::Uniform(w) => w,
            Estimate::Directional { irradiance, towards } => irradiance * towards.dot(n).max(0.0),
            Estimate::Point { intensity, position } => {
                let v = position - p;
                let d2 = v.length_squared().max(1e-12);
                intensity * (v.dot(n).max(0.0) / d2.sqrt()) / d2
            }
            Estimate::Area { radiance, centroid, area, normal } => {
                let v = centroid - p;
                let d2 = v.length_squared();
                if d2 <= 0.0 {
                    return 0.0;
                }
                let inv_d = 1.0 / d2.sqrt();
                // Seen from outside, a convex body shows a quarter of its area on average;
                // a flat one shows its area times the cosine at its emitting side.
                let shown = match normal {
                    Some(nl) => area * (-nl.dot(v) * inv_d).max(0.0),
                    None => 0.25 * area,
                };
                // With y = shown / d^2 (the solid angle of a small light), the solid angle is
                // taken as y / (1 + y / 2 pi), which stays below 2 pi however close the point,
                // and the share of directions it leaves uncovered is then 1 / (1 + y / 2 pi).
                let y = shown * inv_d * inv_d;
                let q = 1.0 + y * (0.5 / PI);
                radiance * y * (n.dot(v) * inv_d).max(0.0) / (q * q)
            }
        }
    }
}

/// Per-point emitter choice for next-event estimation.
#[derive(Clone, Debug)]
pub struct EmitterSelection {
    /// One per emitter, in the scene's order; empty when there is at most one emitter.
    estimates: Vec<Estimate>,
    /// 1 / (number of emitters), and the part of it every emitter gets whatever the weights.
    uniform: f32,
    uniform_share: f32,
}

impl EmitterSelection {
    /// The selection over `emitters` (in their order; area emitters refer into `meshes`).
    /// With one emitter (or none) there is nothing to estimate.
    pub fn new(emitters: &[Emitter], meshes: &[Mesh]) -> Self {
        let estimates =
            if emitters.len() > 1 { emitters.iter().map(|e| Estimate::of(e, meshes)).collect() } else { Vec::new() };
        let uniform = 1.0 / emitters.len().max(1) as f32;
        Self { estimates, uniform, uniform_share: UNIFORM_SHARE * uniform }
    }

    /// The weights at the point `p` with normal `n` (on the side light is gathered there),
    /// for [`Self::pick`] and, when a BSDF-sampled ray from there finds an emitter,
    /// [`Self::pdf`].
    #[inline]
    pub fn at(&self, p: Vec3, n: Vec3) -> Weights {
        let mut c = Weights { p, n, scale: 0.0, inline: [0.0; INLINE] };
        let count = self.estimates.len();
        if count == 0 {
            // One emitter: nothing to weigh (pick and pdf never look).
            return c;
        }
        let total: f32 = if count <= INLINE {
            for (w, e) in c.inline.iter_mut().zip(&self.estimates) {
                *w = e.weight(p, n);
            }
            // (The unused entries are zeros, which would add nothing.)
            c.inline[..count].iter().sum()
        } else {
            self.estimates.iter().map(|e| e.weight(p, n)).sum()
        };
        // Weights that cannot steer the choice (all zero, or not finite) leave it uniform.
        if total.is_finite() && total > 0.0 {
            c.scale = (1.0 - UNIFORM_SHARE) / total;
        }
        c
    }

    /// Weight of emitter `i` in `c`.
    #[inline]
    fn weight(&self, c: &Weights, i: usize) -> f32 {
        if self.estimates.len() <= INLINE { c.inline[i] } else { self.estimates[i].weight(c.p, c.n) }
    }

    /// Probability of emitter `i` at the point of `c`.
    #[inline]
    fn prob(&self, c: &Weights, i: usize) -> f32 {
        if c.scale > 0.0 { self.weight(c, i) * c.scale + self.uniform_share } else { self.uniform }
    }

    /// Picks an emitter at the point of `c` from the uniform number `u`: its index and the
    /// probability it had. A single emitter is picked with probability 1 (and `u` is not
    /// looked at).
    #[inline]
    pub fn pick(&self, c: &Weights, u: f32) -> (usize, f32) {
        let Some(last) = self.estimates.len().checked_sub(1) else { return (0, 1.0) };
        let mut cdf = 0.0;
        for i in 0..last {
            let pi = self.prob(c, i);
            cdf += pi;
            if u < cdf {
                return (i, pi);
            }
        }
        // The last takes what is left, so that rounding in the sum never leaves u unmatched.
        (last, self.prob(c, last))
    }

    /// Probability with which [`Self::pick`] at the point of `c` chooses emitter `i`.
    #[inline]
    pub fn pdf(&self, c: &Weights, i: usize) -> f32 {
        if self.estimates.is_empty() { 1.0 } else { self.prob(c, i) }
    }
}

/// Up to this many emitters, [`Weights`] holds each one's weight; with more, they are
/// recomputed when asked for.
const INLINE: usize = 8;

/// The emitters' weights at one point (see [`EmitterSelection::at`]).
#[derive(Clone, Copy, Debug)]
pub struct Weights {
    p: Vec3,
    n: Vec3,
    /// (1 - [`UNIFORM_SHARE`]) / (sum of the weights); 0 when the choice is uniform.
    scale: f32,
    inline: [f32; INLINE],
}

impl Default for Weights {
    /// Weights that make the choice uniform.
    fn default() -> Self {
        Self { p: Vec3::ZERO, n: Vec3::ZERO, scale: 0.0, inline: [0.0; INLINE] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Sampler;
    use crate::scene::{LoadOptions, Scene, load_string};

    /// A scene holding `emitters` (and a floor, so that it loads).
    fn scene(emitters: &str) -> Scene {
        let xml = format!(
            r#"<scene version="3.0.0">
                <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film></sensor>
                <shape type="rectangle"><transform name="to_world"><scale value="5"/></transform></shape>
                {emitters}
            </scene>"#
        );
        load_string(&xml, std::path::Path::new("/virtual/scene.xml"), &LoadOptions::default()).unwrap()
    }

    const SMALL_LAMP: &str = r#"<shape type="rectangle">
            <transform name="to_world"><scale value="0.1"/><rotate x="1" angle="180"/><translate value="0, 0, 3"/></transform>
            <emitter type="area"><rgb name="radiance" value="200"/></emitter></shape>"#;

    #[test]
    fn picks_follow_the_probabilities_it_reports() {
        let lights = format!(
            r#"<emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
            <emitter type="point"><point name="position" value="1, 0, 2"/><rgb name="intensity" value="5"/></emitter>
            <emitter type="directional"><vector name="direction" value="0.3, 0.2, -1"/><rgb name="irradiance" value="2"/></emitter>
            <shape type="sphere"><point name="center" value="-1, 1, 1"/><float name="radius" value="0.3"/>
                <emitter type="area"><rgb name="radiance" value="4"/></emitter></shape>
            {SMALL_LAMP}"#
        );
        let sc = scene(&lights);
        let k = sc.emitters.len();
        assert_eq!(k, 5);
        let sel = EmitterSelection::new(&sc.emitters, &sc.meshes);
        let mut rng = Sampler::new(3, 0, 0);
        let n_u = 20_000;
        for _ in 0..20 {
            let p = (Vec3::new(rng.next_1d(), rng.next_1d(), rng.next_1d()) - 0.5) * 4.0;
            let n = crate::math::sampling::square_to_uniform_sphere(rng.next_2d());
            let c = sel.at(p, n);
            let probs: Vec<f32> = (0..k).map(|i| sel.pdf(&c, i)).collect();
            assert!((probs.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{probs:?}");
            assert!(probs.iter().all(|&q| q >= UNIFORM_SHARE / k as f32 * (1.0 - 1e-6)), "{probs:?}");
            let mut count = vec![0usize; k];
            for j in 0..n_u {
                let (i, q) = sel.pick(&c, (j as f32 + 0.5) / n_u as f32);
                assert_eq!(q, probs[i]);
                count[i] += 1;
            }
            for i in 0..k {
                // Stratified u: each count is exact to a stratum or two.
                assert!(
                    (count[i] as f32 / n_u as f32 - probs[i]).abs() <= 2.0 / n_u as f32 + 1e-5,
                    "{count:?} vs {probs:?}"
                );
            }
        }
    }

    #[test]
    fn a_small_lamp_and_a_delta_light_get_the_shadow_rays_a_uniform_sky_does_not_need() {
        let (p, up) = (Vec3::ZERO, Vec3::Z);
        // A bright sky and a small lamp overhead: the sky only keeps the uniform share (BSDF
        // sampling finds it anyway).
        let sc = scene(&format!(r#"<emitter type="constant"><rgb name="radiance" value="5"/></emitter>{SMALL_LAMP}"#));
        let sel = EmitterSelection::new(&sc.emitters, &sc.meshes);
        let sky = sc.environment.unwrap();
        assert!((sel.pdf(&sel.at(p, up), sky) - UNIFORM_SHARE / 2.0).abs() < 1e-6, "{}", sel.pdf(&sel.at(p, up), sky));
        // Behind the lamp, facing away from it: nothing to weigh, so uniform.
        assert_eq!(sel.pdf(&sel.at(Vec3::new(0.0, 0.0, 4.0), up), sky), 0.5);
        // A sun the surface faces, and a faint sky: the sun; facing away from the sun, uniform.
        let sc = scene(
            r#"<emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>
            <emitter type="directional"><vector name="direction" value="0, 0, -1"/><rgb name="irradiance" value="3"/></emitter>"#,
        );
        let sel = EmitterSelection::new(&sc.emitters, &sc.meshes);
        let sun = 1 - sc.environment.unwrap();
        assert!((sel.pdf(&sel.at(p, up), sun) - (1.0 - UNIFORM_SHARE / 2.0)).abs() < 1e-6);
        assert_eq!(sel.pdf(&sel.at(p, -up), sun), 0.5);
    }

    #[test]
    fn one_emitter_is_picked_with_certainty() {
        let sc = scene(SMALL_LAMP);
        let sel = EmitterSelection::new(&sc.emitters, &sc.meshes);
        assert_eq!(sel.pick(&sel.at(Vec3::ZERO, Vec3::Z), 0.7), (0, 1.0));
        assert_eq!(sel.pdf(&sel.at(Vec3::ONE, -Vec3::Z), 0), 1.0);
    }
}
