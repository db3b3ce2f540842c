//! Microfacet normal distributions (Beckmann and GGX / Trowbridge-Reitz) with Smith
//! shadowing-masking and sampling of either all or only the visible normals, in Mitsuba 3's
//! conventions (Walter et al. 2007; Heitz & d'Eon 2014).
//!
//! XML parameters read by [`Microfacet::from_props`] (shared by `roughconductor` and
//! `roughplastic`):
//! - `distribution` (string): `beckmann` (default) or `ggx`.
//! - `alpha` (float, default 0.1): roughness; or `alpha_u` and `alpha_v` (both, anisotropic).
//!   Values below 1e-4 are raised to 1e-4, as Mitsuba does.
//! - `sample_visible` (boolean, default true): sample visible normals only.

use crate::error::Result;
use crate::math::sampling::square_to_uniform_disk_concentric;
use crate::params::props::Props;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// The two supported normal distribution functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MicrofacetType {
    /// Beckmann: Gaussian random surfaces.
    Beckmann,
    /// GGX / Trowbridge-Reitz: longer tails.
    Ggx,
}

/// A microfacet distribution with its roughness along the two tangents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Microfacet {
    /// Which distribution.
    pub kind: MicrofacetType,
    /// Roughness along the first tangent (local X).
    pub alpha_u: f32,
    /// Roughness along the second tangent (local Y).
    pub alpha_v: f32,
    /// Whether [`Microfacet::sample`] draws visible normals only.
    pub sample_visible: bool,
}

/// Smallest roughness; Mitsuba clamps to it because a zero roughness has no density.
const MIN_ALPHA: f32 = 1e-4;

impl Microfacet {
    /// A distribution; roughness values are clamped to at least 1e-4.
    pub fn new(kind: MicrofacetType, alpha_u: f32, alpha_v: f32, sample_visible: bool) -> Self {
        Self { kind, alpha_u: alpha_u.max(MIN_ALPHA), alpha_v: alpha_v.max(MIN_ALPHA), sample_visible }
    }

    /// Reads `distribution`, `alpha` / `alpha_u` + `alpha_v` and `sample_visible`.
    pub fn from_props(props: &Props) -> Result<Self> {
        let kind = match props.string("distribution", "beckmann")?.to_lowercase().as_str() {
            "beckmann" => MicrofacetType::Beckmann,
            "ggx" => MicrofacetType::Ggx,
            other => {
                return Err(props.error(format!("invalid distribution \"{other}\", must be \"beckmann\" or \"ggx\"")));
            }
        };
        let (has_u, has_v) = (props.has("alpha_u"), props.has("alpha_v"));
        let (alpha_u, alpha_v) = if props.has("alpha") {
            if has_u || has_v {
                return Err(props.error("specify either \"alpha\" or \"alpha_u\"/\"alpha_v\", not both"));
            }
            let a = props.float("alpha", 0.1)?;
            (a, a)
        } else if has_u || has_v {
            if !(has_u && has_v) {
                return Err(props.error("both \"alpha_u\" and \"alpha_v\" must be specified"));
            }
            (props.float("alpha_u", 0.1)?, props.float("alpha_v", 0.1)?)
        } else {
            (0.1, 0.1)
        };
        if !(alpha_u >= 0.0 && alpha_v >= 0.0) {
            return Err(props.error(format!("roughness must not be negative (got {alpha_u}, {alpha_v})")));
        }
        let sample_visible = props.bool("sample_visible", true)?;
        Ok(Self::new(kind, alpha_u, alpha_v, sample_visible))
    }

    /// True when both roughness values are equal.
    pub fn is_isotropic(&self) -> bool {
        self.alpha_u == self.alpha_v
    }

    /// The distribution of normals D(m) (solid-angle density of normals, projected: it
    /// integrates D(m) cos(theta_m) to 1).
    #[inline]
    pub fn d(&self, m: Vec3) -> f32 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let c2 = m.z * m.z;
        let xy = (m.x / au).powi(2) + (m.y / av).powi(2);
        let result = match self.kind {
            MicrofacetType::Beckmann => (-xy / c2).exp() / (PI * au * av * c2 * c2),
            MicrofacetType::Ggx => 1.0 / (PI * au * av * (xy + c2).powi(2)),
        };
        // Drops the back hemisphere and denormal tails that would only cause trouble later.
        if result * m.z > 1e-20 { result } else { 0.0 }
    }

    /// Smith's shadowing-masking for one direction `v` and normal `m`. Beckmann uses the same
    /// rational approximation (< 0.35 % error) as Mitsuba, so that images agree.
    #[inline]
    pub fn smith_g1(&self, v: Vec3, m: Vec3) -> f32 {
        // A microfacet cannot be seen from the other side of the macrosurface.
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy_alpha2 = (self.alpha_u * v.x).powi(2) + (self.alpha_v * v.y).powi(2);
        if xy_alpha2 == 0.0 {
            return 1.0;
        }
        let tan2 = xy_alpha2 / (v.z * v.z);
        match self.kind {
            MicrofacetType::Beckmann => {
                let a = 1.0 / tan2.sqrt();
                if a >= 1.6 {
                    1.0
                } else {
                    let a2 = a * a;
                    (3.535 * a + 2.181 * a2) / (1.0 + 2.276 * a + 2.577 * a2)
                }
            }
            MicrofacetType::Ggx => 2.0 / (1.0 + (1.0 + tan2).sqrt()),
        }
    }

    /// The separable Smith shadowing-masking G(wi, wo, m) = G1(wi, m) G1(wo, m).
    #[inline]
    pub fn g(&self, wi: Vec3, wo: Vec3, m: Vec3) -> f32 {
        self.smith_g1(wi, m) * self.smith_g1(wo, m)
    }

    /// Solid-angle density of normals `m` produced by [`Microfacet::sample`] for `wi`.
    #[inline]
    pub fn pdf(&self, wi: Vec3, m: Vec3) -> f32 {
        if self.sample_visible { self.d(m) * self.smith_g1(wi, m) * wi.dot(m).abs() / wi.z } else { self.d(m) * m.z }
    }

    /// Samples a normal for incident `wi` (upper hemisphere); returns it and its density.
    pub fn sample(&self, wi: Vec3, u: Vec2) -> (Vec3, f32) {
        let m = self.sample_normal(wi, u);
        (m, self.pdf(wi, m))
    }

    /// The normal [`Microfacet::sample`] draws, without its pdf.
    #[inline]
    pub fn sample_normal(&self, wi: Vec3, u: Vec2) -> Vec3 {
        if self.sample_visible { self.sample_visible_normal(wi, u) } else { self.sample_all_normals(u) }
    }

    /// Draws from D(m) cos(theta_m), ignoring `wi`.
    fn sample_all_normals(&self, u: Vec2) -> Vec3 {
        let (sin_phi, cos_phi, alpha2) = if self.is_isotropic() {
            let (s, c) = crate::math::trig::sin_cos_turns(u.y);
            (s, c, self.alpha_u * self.alpha_u)
        } else {
            // Invert the azimuthal CDF of the elliptical distribution, keeping the quadrant
            // that u.y falls in.
            let t = self.alpha_v / self.alpha_u * (2.0 * PI * u.y).tan();
            let c = (1.0 / (t * t + 1.0).sqrt()).copysign((u.y - 0.5).abs() - 0.25);
            let s = c * t;
            (s, c, 1.0 / ((c / self.alpha_u).powi(2) + (s / self.alpha_v).powi(2)))
        };
        let tan2 = match self.kind {
            MicrofacetType::Beckmann => -alpha2 * (1.0 - u.x).ln(),
            MicrofacetType::Ggx => alpha2 * u.x / (1.0 - u.x),
        };
        let cos_t = 1.0 / (1.0 + tan2).sqrt();
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        Vec3::new(cos_phi * sin_t, sin_phi * sin_t, cos_t)
    }

    /// Draws from the distribution of normals visible from `wi`, D_wi(m) = G1(wi, m)
    /// max(0, wi . m) D(m) / cos(theta_i), by stretching to unit roughness.
    fn sample_visible_normal(&self, wi: Vec3, u: Vec2) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        let ws = self.stretch(wi);
        match self.kind {
            MicrofacetType::Ggx => {
                // GGX with unit roughness: the visible normals are those of a hemisphere seen
                // from ws, i.e. a uniform disk, half of it squashed by the projection
                // (Heitz 2018, "Sampling the GGX distribution of visible normals").
                let t1 = if ws.z < 0.99999 { Vec3::Z.cross(ws).normalize() } else { Vec3::X };
                let t2 = ws.cross(t1);
                let mut p = square_to_uniform_disk_concentric(u);
                let s = 0.5 * (1.0 + ws.z);
                p.y = (1.0 - s) * (1.0 - p.x * p.x).max(0.0).sqrt() + s * p.y;
                let n = p.x * t1 + p.y * t2 + (1.0 - p.length_squared()).max(0.0).sqrt() * ws;
                Vec3::new(au * n.x, av * n.y, n.z.max(0.0)).normalize()
            }
            MicrofacetType::Beckmann => {
                let slope = Vec2::new(beckmann_visible_slope_x(ws.z, u.x), beckmann_visible_slope_y(u.y));
                self.beckmann_normal_from_slopes(ws, slope)
            }
        }
    }

    /// `wi` in the space where the distribution has unit roughness.
    #[inline]
    fn stretch(&self, wi: Vec3) -> Vec3 {
        Vec3::new(self.alpha_u * wi.x, self.alpha_v * wi.y, wi.z).normalize()
    }

    /// The unstretched normal of unit-roughness Beckmann slopes drawn in the frame where the
    /// stretched incident direction `ws` lies in the x-z plane.
    #[inline]
    fn beckmann_normal_from_slopes(&self, ws: Vec3, slope: Vec2) -> Vec3 {
        let sin_t = (ws.x * ws.x + ws.y * ws.y).sqrt();
        let (sin_phi, cos_phi) = if sin_t > 0.0 { (ws.y / sin_t, ws.x / sin_t) } else { (0.0, 1.0) };
        let sx = (cos_phi * slope.x - sin_phi * slope.y) * self.alpha_u;
        let sy = (sin_phi * slope.x + cos_phi * slope.y) * self.alpha_v;
        Vec3::new(-sx, -sy, 1.0).normalize()
    }

    /// The coordinate of the sampling routine's unit square (0: u.x, 1: u.y) whose reflection
    /// about 1/2 reflects the visible normal drawn for an incident direction in the x-z plane
    /// across that plane (isotropic roughness): the concentric disk's x for GGX, the slope
    /// across the incident azimuth for Beckmann. A mean over visible normals of a function
    /// symmetric about the plane of incidence needs only half of that coordinate's range.
    pub fn mirror_coordinate(&self) -> usize {
        match self.kind {
            MicrofacetType::Ggx => 0,
            MicrofacetType::Beckmann => 1,
        }
    }

    /// Calls `f(i, j, m)` with `m = self.sample_normal(wi, Vec2::new(ux[i], uy[j]))` for every
    /// pair, bit for bit, but cheaper: Beckmann's visible slopes separate into an x part that
    /// depends only on `ux[i]` (a Newton solve) and a y part that depends only on `uy[j]`, so
    /// each is computed once per node. For the quadratures of coating tables.
    pub fn for_each_sampled_normal(&self, wi: Vec3, ux: &[f32], uy: &[f32], mut f: impl FnMut(usize, usize, Vec3)) {
        if self.sample_visible && self.kind == MicrofacetType::Beckmann {
            let ws = self.stretch(wi);
            let sy: Vec<f32> = uy.iter().map(|&u| beckmann_visible_slope_y(u)).collect();
            for (i, &u) in ux.iter().enumerate() {
                let sx = beckmann_visible_slope_x(ws.z, u);
                for (j, &y) in sy.iter().enumerate() {
                    f(i, j, self.beckmann_normal_from_slopes(ws, Vec2::new(sx, y)));
                }
            }
        } else {
            for (i, &x) in ux.iter().enumerate() {
                for (j, &y) in uy.iter().enumerate() {
                    f(i, j, self.sample_normal(wi, Vec2::new(x, y)));
                }
            }
        }
    }
}

/// 1 / sqrt(pi).
const INV_SQRT_PI: f32 = 0.564_189_6;

/// The slope along the incident azimuth of a visible normal of unit-roughness Beckmann, for
/// an incident direction with cosine `cos_i`. The slope's CDF is inverted numerically in the
/// erf domain, where it is nearly linear (Jakob 2014, "An improved visible normal sampling
/// routine for the Beckmann distribution"). Single precision, as Mitsuba's scalar variants:
/// the erf approximations are good to ~1e-7 anyway.
fn beckmann_visible_slope_x(cos_i: f32, u: f32) -> f32 {
    // The largest f32 below 1, and erf's range kept open so the slope stays finite.
    const BELOW_ONE: f32 = 1.0 - f32::EPSILON / 2.0;
    let u1 = u.clamp(1e-6, 1.0 - 1e-6);
    let tan_i = (1.0 - cos_i * cos_i).max(0.0).sqrt() / cos_i;
    let cot_i = 1.0 / tan_i;
    // The unnormalised CDF of the x-slope s is C(s) = 1 + erf(s) + tan_i exp(-s^2)/sqrt(pi)
    // (for s up to cot_i); parameterise by x = erf(s) in [-1, erf(cot_i)].
    let maxval = erf(cot_i);
    let tail = if tan_i > 0.0 { INV_SQRT_PI * tan_i * (-cot_i * cot_i).exp() } else { 0.0 };
    let target = u1 * (1.0 + maxval + tail);
    let x_max = maxval.clamp(-BELOW_ONE, BELOW_ONE);
    // Start from the exact solution for grazing incidence, then polish with Newton steps.
    let mut x = maxval - (maxval + 1.0) * erf((-u1.ln()).sqrt());
    for _ in 0..3 {
        let s = erfinv(x);
        let value = 1.0 + x + INV_SQRT_PI * tan_i * (-s * s).exp() - target;
        let derivative = 1.0 - s * tan_i;
        if derivative.abs() < 1e-12 {
            break;
        }
        x = (x - value / derivative).clamp(-BELOW_ONE, x_max);
    }
    erfinv(x)
}

/// The slope across the incident azimuth of a visible normal of unit-roughness Beckmann: a
/// Gaussian, independent of the incident direction.
#[inline]
fn beckmann_visible_slope_y(u: f32) -> f32 {
    erfinv(2.0 * u.clamp(1e-6, 1.0 - 1e-6) - 1.0)
}

/// The error function, to about 2e-7 absolute (a Chebyshev fit of erfc with fractional
/// error below 1.2e-7, Numerical Recipes' `erfcc`): ample for single-precision directions.
fn erf(x: f32) -> f32 {
    let ax = x.abs();
    let t = 1.0 / (1.0 + 0.5 * ax);
    let poly = -ax * ax - 1.265_512_2
        + t * (1.000_023_7
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_204 + t * (1.488_515_9 + t * (-0.822_152_2 + t * 0.170_872_77))))))));
    (1.0 - t * poly.exp()).copysign(x)
}

/// The inverse error function on (-1, 1), by Giles' (2010) single-precision approximation.
fn erfinv(y: f32) -> f32 {
    if y <= -1.0 {
        return f32::NEG_INFINITY;
    }
    if y >= 1.0 {
        return f32::INFINITY;
    }
    let mut w = -((1.0 - y) * (1.0 + y)).ln();
    let p = if w < 5.0 {
        w -= 2.5;
        let mut p = 2.810_226_4e-08;
        for c in [
            3.432_739_4e-07,
            -3.523_387_7e-06,
            -4.391_506_5e-06,
            2.185_808_7e-04,
            -1.253_725e-03,
            -4.177_681_6e-03,
            2.466_407_3e-01,
            1.501_409_4,
        ] {
            p = c + p * w;
        }
        p
    } else {
        w = w.sqrt() - 3.0;
        let mut p = -2.002_142_6e-04;
        for c in [
            1.009_505_6e-04,
            1.349_343_2e-03,
            -3.673_428_4e-03,
            5.739_507_7e-03,
            -7.622_461_3e-03,
            9.438_870_5e-03,
            1.001_674,
            2.832_976_8,
        ] {
            p = c + p * w;
        }
        p
    };
    p * y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::{chi2_test, integrate_sphere};

    fn dirs() -> [Vec3; 4] {
        [
            Vec3::Z,
            Vec3::new(0.5, 0.0, 0.75f32.sqrt()),
            Vec3::new(-0.6, 0.55, 0.3).normalize(),
            Vec3::new(0.98, 0.0, 0.2).normalize(),
        ]
    }

    /// The exact Smith masking of Beckmann (the rational fit's reference).
    fn beckmann_g1_exact(md: &Microfacet, v: Vec3, m: Vec3) -> f32 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy = ((md.alpha_u * v.x).powi(2) + (md.alpha_v * v.y).powi(2)) as f64;
        if xy == 0.0 {
            return 1.0;
        }
        let a = v.z as f64 / xy.sqrt();
        let lambda = (erf(a as f32) as f64 - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * std::f64::consts::PI.sqrt());
        (1.0 / (1.0 + lambda)) as f32
    }

    #[test]
    fn grid_sampling_equals_pointwise_sampling() {
        let us = [0.0, 1e-7, 0.013, 0.25, 0.5, 0.77, 0.999, 1.0];
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for visible in [true, false] {
                let md = Microfacet::new(kind, 0.3, 0.3, visible);
                for wi in dirs() {
                    let mut n = 0;
                    md.for_each_sampled_normal(wi, &us, &us[1..], |i, j, m| {
                        let expect = md.sample_normal(wi, Vec2::new(us[i], us[j + 1]));
                        assert_eq!(m.to_array().map(f32::to_bits), expect.to_array().map(f32::to_bits));
                        n += 1;
                    });
                    assert_eq!(n, us.len() * (us.len() - 1));
                }
            }
        }
    }

    #[test]
    fn erf_and_erfinv_are_accurate() {
        // Reference values of erf.
        for (x, e) in [
            (0.1, 0.112_462_916_018_284_9),
            (0.5, 0.520_499_877_813_046_5),
            (1.5, 0.966_105_146_475_310_7),
            (2.5, 0.999_593_047_982_555),
        ] {
            assert!((erf(x) as f64 - e).abs() < 3e-7, "erf({x}) = {}", erf(x));
            assert!((erf(-x) as f64 + e).abs() < 3e-7);
        }
        for y in [-0.999_999, -0.9, -0.3, 0.0, 1e-5, 0.42, 0.99, 0.999_99] {
            let x = erfinv(y);
            assert!((erf(x) - y).abs() < 6e-7, "erfinv({y}) = {x}");
        }
    }

    #[test]
    fn distributions_are_normalised() {
        // The projected normal density integrates to one; the visible-normal density too
        // (to within the Beckmann masking fit).
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for (au, av) in [(0.3, 0.3), (0.8, 0.8), (0.2, 0.6)] {
                let md = Microfacet::new(kind, au, av, true);
                let total = integrate_sphere(|m| md.d(m) * m.z.max(0.0));
                assert!((total - 1.0).abs() < 2e-3, "{kind:?} {au} {av}: {total}");
                for wi in dirs() {
                    let total = integrate_sphere(|m| md.pdf(wi, m));
                    assert!((total - 1.0).abs() < 5e-3, "{kind:?} {au} {av} {wi}: {total}");
                }
            }
        }
    }

    #[test]
    fn beckmann_masking_fit_is_close_to_exact() {
        let md = Microfacet::new(MicrofacetType::Beckmann, 0.5, 0.5, true);
        for i in 1..100 {
            let ct = i as f32 / 100.0;
            let v = Vec3::new((1.0 - ct * ct).sqrt(), 0.0, ct);
            let (a, b) = (md.smith_g1(v, Vec3::Z), beckmann_g1_exact(&md, v, Vec3::Z));
            assert!((a - b).abs() < 0.004 * b + 1e-6, "{ct}: {a} vs {b}");
        }
    }

    #[test]
    fn visible_normal_sampling_matches_its_density() {
        // Against the exact visible-normal density, so the sampling routine itself is checked.
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for (au, av) in [(0.15, 0.15), (0.7, 0.7), (0.1, 0.4)] {
                let md = Microfacet::new(kind, au, av, true);
                for wi in dirs() {
                    let pdf = |m: Vec3| match kind {
                        MicrofacetType::Beckmann => md.d(m) * beckmann_g1_exact(&md, wi, m) * wi.dot(m).max(0.0) / wi.z,
                        MicrofacetType::Ggx => md.pdf(wi, m),
                    };
                    let name = format!("vndf {kind:?} {au} {av} {wi}");
                    chi2_test(&name, |u, _| Some((md.sample(wi, u).0, false)), pdf, 200_000);
                }
            }
        }
    }

    #[test]
    fn all_normal_sampling_matches_its_density() {
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for (au, av) in [(0.2, 0.2), (0.1, 0.5)] {
                let md = Microfacet::new(kind, au, av, false);
                let (m, pdf) = md.sample(Vec3::Z, Vec2::new(0.3, 0.7));
                assert!((pdf - md.pdf(Vec3::Z, m)).abs() <= 1e-4 * pdf);
                let name = format!("all normals {kind:?} {au} {av}");
                chi2_test(&name, |u, _| Some((md.sample(Vec3::Z, u).0, false)), |m| md.pdf(Vec3::Z, m), 200_000);
            }
        }
    }
}
