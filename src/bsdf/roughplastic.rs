//! `roughplastic`: a diffuse base under a rough dielectric coating: a microfacet specular
//! lobe plus a diffuse lobe weighted by the coating's rough transmittance in and out; one-sided,
//! as Mitsuba's.
//!
//! Parameters of `roughplastic`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `diffuse_reflectance` | rgb, float or texture | 0.5 | As `plastic`'s. |
//! | `specular_reflectance` | rgb, float or texture | 1 | As `plastic`'s. |
//! | `int_ior` | float or material name | `polypropylene` (1.49) | As `plastic`'s; must differ from `ext_ior`. |
//! | `ext_ior` | float or material name | `air` (1.000277) | As `plastic`'s. |
//! | `nonlinear` | boolean | false | As `plastic`'s. |
//! | `distribution` | string | `beckmann` | The coating's microfacet distribution: `beckmann` or `ggx`. |
//! | `alpha` | float | 0.1 | The coating's roughness (isotropic only). |
//! | `alpha_u` | float | 0.1 | With `alpha_v`, instead of `alpha`: accepted when the two are equal; unequal (anisotropic) is an error. |
//! | `alpha_v` | float | 0.1 | See `alpha_u`. |
//! | `sample_visible` | boolean | true | Sample the coating's visible normals. |
//!
//! As Mitsuba does, the coating's external transmittance T(cos theta) is tabulated at 64
//! cosines and interpolated linearly, and its internal diffuse reflectance is
//! 2 mean(R_int(mu) mu) over the same 64 cosines; both are computed at construction by
//! Gauss-Legendre quadrature over the visible-normal sampling routine (32^2 nodes when the
//! relative index exceeds one, 128^2 otherwise) and cached per (distribution, alpha, eta).

use super::diffuse::reflectance_param;
use super::fresnel::{self, ior_param, reflect_about, refract_about};
use super::interface::{Bsdf, BsdfSample};
use super::microfacet::{Microfacet, MicrofacetType};
use super::plastic::{internal_scattering, specular_probability, specular_sampling_weight};
use crate::error::Result;
use crate::math::Rgb;
use crate::math::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::params::LoadContext;
use crate::params::props::Props;
use crate::texture::Texture;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::f32::consts::FRAC_1_PI;
use std::sync::{Arc, Mutex, OnceLock};

/// Number of tabulated cosines, as Mitsuba's `MI_ROUGH_TRANSMITTANCE_RES`.
const TABLE_RES: usize = 64;

/// The coating's precomputed rough transmittance and internal reflectance.
#[derive(Debug)]
pub struct CoatingTables {
    /// External transmittance at cos theta = max(1e-6, i / 63).
    pub external_transmittance: [f32; TABLE_RES],
    /// Diffuse reflectance of the coating seen from inside.
    pub internal_reflectance: f32,
}

impl CoatingTables {
    /// External transmittance at `cos_theta` in (0, 1], interpolated linearly.
    #[inline]
    pub fn transmittance(&self, cos_theta: f32) -> f32 {
        let x = cos_theta * (TABLE_RES - 1) as f32;
        let i = (x.max(0.0) as usize).min(TABLE_RES - 2);
        let t = x - i as f32;
        let (a, b) = (self.external_transmittance[i], self.external_transmittance[i + 1]);
        a + (b - a) * t
    }

    /// The tables for a coating, computed once per (distribution, alpha, eta) per process.
    pub fn get(kind: MicrofacetType, alpha: f32, eta: f32) -> Arc<Self> {
        type Cache = Mutex<HashMap<(MicrofacetType, u32, u32), Arc<CoatingTables>>>;
        static CACHE: OnceLock<Cache> = OnceLock::new();
        let cache = CACHE.get_or_init(Default::default);
        let key = (kind, alpha.to_bits(), eta.to_bits());
        if let Some(t) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return t.clone();
        }
        // Computed outside the lock: a rare duplicate computation beats serialising loads.
        let tables = Arc::new(Self::compute(kind, alpha, eta));
        cache.lock().unwrap_or_else(|e| e.into_inner()).entry(key).or_insert(tables).clone()
    }

    fn compute(kind: MicrofacetType, alpha: f32, eta: f32) -> Self {
        let distr = Microfacet::new(kind, alpha, alpha, true);
        let mus: Vec<f32> = (0..TABLE_RES).map(|i| (i as f32 / (TABLE_RES - 1) as f32).max(1e-6)).collect();
        let rows: Vec<(f32, f32)> = mus
            .par_iter()
            .map(|&mu| {
                let wi = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
                (rough_transmittance(&distr, wi, eta), rough_reflectance(&distr, wi, 1.0 / eta))
            })
            .collect();
        let mut external_transmittance = [0.0; TABLE_RES];
        let mut sum = 0.0f64;
        for (i, &(t, r)) in rows.iter().enumerate() {
            external_transmittance[i] = t;
            sum += (r * mus[i]) as f64;
        }
        Self { external_transmittance, internal_reflectance: (2.0 * sum / TABLE_RES as f64) as f32 }
    }
}

/// Gauss-Legendre nodes and weights on \[-1, 1\].
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            // Newton's method on P_n from the Chebyshev-like initial guess.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-15 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// Mitsuba's quadrature resolution: coarser when light enters the denser medium. The nodes
/// are computed once per process.
fn quadrature_nodes(eta: f32) -> &'static [(f64, f64)] {
    static COARSE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    static FINE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    if eta > 1.0 { COARSE.get_or_init(|| gauss_legendre(32)) } else { FINE.get_or_init(|| gauss_legendre(128)) }
}

/// Mean over visible normals of `f(m)`, by tensor Gauss-Legendre quadrature of the sampling
/// routine's unit square. `wi` lies in the x-z plane and `f` is symmetric about it (it is for
/// the coating's Fresnel and shadowing terms, the distribution being isotropic), so the nodes
/// of [`Microfacet::mirror_coordinate`] above 1/2 stand for their mirror images too: half the
/// evaluations for the same quadrature (the node sets are symmetric about 0).
fn visible_normal_mean(distr: &Microfacet, wi: Vec3, eta: f32, f: impl Fn(Vec3) -> f32) -> f32 {
    assert!(wi.y == 0.0 && distr.is_isotropic(), "the mirror symmetry needs wi in the x-z plane");
    let nodes = quadrature_nodes(eta);
    let full: Vec<(f32, f64)> = nodes.iter().map(|&(x, w)| ((0.5 * x + 0.5) as f32, w)).collect();
    // Gauss-Legendre nodes come in descending order: the first half lies above 1/2.
    let half: Vec<(f32, f64)> = full[..full.len() / 2].iter().map(|&(u, w)| (u, 2.0 * w)).collect();
    let (xs, ys) = if distr.mirror_coordinate() == 0 { (&half, &full) } else { (&full, &half) };
    let us = |v: &[(f32, f64)]| v.iter().map(|&(u, _)| u).collect::<Vec<f32>>();
    // Summed row by row in u.y whatever order the normals come in, so the rounding of the
    // sum does not depend on how they are sampled.
    let mut terms = vec![0.0f64; xs.len() * ys.len()];
    distr.for_each_sampled_normal(wi, &us(xs), &us(ys), |i, j, m| {
        terms[j * xs.len() + i] = f(m) as f64 * xs[i].1 * ys[j].1;
    });
    (terms.iter().sum::<f64>() * 0.25) as f32
}

/// Fraction of light from `wi` that the rough interface (relative index `eta`) transmits.
fn rough_transmittance(distr: &Microfacet, wi: Vec3, eta: f32) -> f32 {
    visible_normal_mean(distr, wi, eta, transmitted(distr, wi, eta))
}

/// Fraction of light from `wi` that the rough interface (relative index `eta`) reflects.
fn rough_reflectance(distr: &Microfacet, wi: Vec3, eta: f32) -> f32 {
    visible_normal_mean(distr, wi, eta, reflected(distr, wi, eta))
}

/// The share of light from `wi` that a microfacet of normal `m` transmits and that leaves
/// unshadowed: the integrand of [`rough_transmittance`].
fn transmitted(distr: &Microfacet, wi: Vec3, eta: f32) -> impl Fn(Vec3) -> f32 + '_ {
    move |m| {
        let fr = fresnel::dielectric(wi.dot(m), eta);
        let wo = refract_about(wi, m, fr.cos_theta_t, fr.eta_ti);
        if wo.z * wi.z >= 0.0 { 0.0 } else { distr.smith_g1(wo, m) * (1.0 - fr.f) }
    }
}

/// The same for reflection: the integrand of [`rough_reflectance`].
fn reflected(distr: &Microfacet, wi: Vec3, eta: f32) -> impl Fn(Vec3) -> f32 + '_ {
    move |m| {
        let wo = reflect_about(wi, m);
        if wo.z <= 0.0 || wi.z <= 0.0 { 0.0 } else { distr.smith_g1(wo, m) * fresnel::dielectric(wi.dot(m), eta).f }
    }
}

/// The `roughplastic` BSDF.
#[derive(Debug)]
pub struct RoughPlastic {
    distr: Microfacet,
    eta: f32,
    inv_eta2: f32,
    tables: Arc<CoatingTables>,
    diffuse_reflectance: Arc<dyn Texture>,
    specular_reflectance: Arc<dyn Texture>,
    nonlinear: bool,
    specular_sampling_weight: f32,
}

impl RoughPlastic {
    /// Reads the plugin's parameters and looks up (or computes) the coating tables.
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        let int_ior = ior_param(props, "int_ior", "polypropylene")?;
        let ext_ior = ior_param(props, "ext_ior", "air")?;
        if int_ior == ext_ior {
            return Err(props.error("\"int_ior\" and \"ext_ior\" must differ"));
        }
        let eta = int_ior / ext_ior;
        let diffuse_reflectance = reflectance_param(props, "diffuse_reflectance", 0.5, ctx)?;
        let specular_reflectance = reflectance_param(props, "specular_reflectance", 1.0, ctx)?;
        let nonlinear = props.bool("nonlinear", false)?;
        let distr = Microfacet::from_props(props)?;
        if !distr.is_isotropic() {
            return Err(props.error("anisotropic roughness is not supported by roughplastic"));
        }
        Ok(Self {
            tables: CoatingTables::get(distr.kind, distr.alpha_u, eta),
            distr,
            eta,
            inv_eta2: 1.0 / (eta * eta),
            specular_sampling_weight: specular_sampling_weight(
                diffuse_reflectance.as_ref(),
                specular_reflectance.as_ref(),
            ),
            diffuse_reflectance,
            specular_reflectance,
            nonlinear,
        })
    }

    /// Probability of sampling the specular lobe for incident cosine `cos_i`.
    #[inline]
    fn specular_probability(&self, cos_i: f32) -> f32 {
        specular_probability(1.0 - self.tables.transmittance(cos_i), self.specular_sampling_weight)
    }
}

impl Bsdf for RoughPlastic {
    fn sample(&self, uv: Vec2, wi: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wi.z <= 0.0 {
            return None;
        }
        let wo = if u_lobe < self.specular_probability(wi.z) {
            reflect_about(wi, self.distr.sample(wi, u).0)
        } else {
            square_to_cosine_hemisphere(u)
        };
        let (value, pdf) = self.eval_pdf(uv, wi, wo);
        if !(pdf > 0.0 && pdf.is_finite()) {
            return None;
        }
        Some(BsdfSample { wo, pdf, weight: value / pdf, eta: 1.0, delta: false })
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
        let h = (wi + wo).normalize();
        let d = self.distr.d(h);
        let g1_i = self.distr.smith_g1(wi, h);
        let f = fresnel::dielectric(wi.dot(h), self.eta).f;
        let specular =
            self.specular_reflectance.eval(uv) * (f * d * (g1_i * self.distr.smith_g1(wo, h)) / (4.0 * wi.z));
        let (t_i, t_o) = (self.tables.transmittance(wi.z), self.tables.transmittance(wo.z));
        let base =
            internal_scattering(self.diffuse_reflectance.eval(uv), self.tables.internal_reflectance, self.nonlinear);
        let value = specular + base * (FRAC_1_PI * self.inv_eta2 * wo.z * t_i * t_o);
        let p_spec = specular_probability(1.0 - t_i, self.specular_sampling_weight);
        let spec_pdf =
            if self.distr.sample_visible { d * g1_i / (4.0 * wi.z) } else { self.distr.pdf(wi, h) / (4.0 * wo.dot(h)) };
        (value, p_spec * spec_pdf + (1.0 - p_spec) * cosine_hemisphere_pdf(wo))
    }

    fn uses_uv(&self) -> bool {
        !(self.diffuse_reflectance.is_constant() && self.specular_reflectance.is_constant())
    }

    fn has_smooth(&self) -> bool {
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
    fn gauss_legendre_integrates_polynomials() {
        for n in [2usize, 5, 32, 128] {
            let nodes = gauss_legendre(n);
            let w: f64 = nodes.iter().map(|&(_, w)| w).sum();
            assert!((w - 2.0).abs() < 1e-12, "{n}: {w}");
            // x^(2n-2) integrates to 2 / (2n - 1) exactly.
            let k = 2 * n as i32 - 2;
            let s: f64 = nodes.iter().map(|&(x, w)| w * x.powi(k)).sum();
            assert!((s - 2.0 / (k as f64 + 1.0)).abs() < 1e-10, "{n}: {s}");
        }
    }

    #[test]
    fn gauss_legendre_nodes_descend_in_mirror_pairs() {
        for n in [32usize, 128] {
            let nodes = gauss_legendre(n);
            assert!(nodes.windows(2).all(|p| p[0].0 > p[1].0), "{n}: not descending");
            for i in 0..n / 2 {
                let (a, b) = (nodes[i], nodes[n - 1 - i]);
                assert!((a.0 + b.0).abs() < 1e-14 && (a.1 - b.1).abs() < 1e-14, "{n}, {i}: {a:?} {b:?}");
            }
        }
    }

    #[test]
    fn mirroring_the_mirror_coordinate_mirrors_the_visible_normal() {
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for alpha in [0.05f32, 0.3, 1.0] {
                let d = Microfacet::new(kind, alpha, alpha, true);
                let k = d.mirror_coordinate();
                for mu in [0.02f32, 0.4, 0.95] {
                    let wi = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
                    for (a, b) in [(0.1f32, 0.3f32), (0.7, 0.2), (0.93, 0.6), (0.35, 0.88)] {
                        let u = Vec2::new(a, b);
                        let mut v = u;
                        v[k] = 1.0 - u[k];
                        let (m, n) = (d.sample_normal(wi, u), d.sample_normal(wi, v));
                        let mirrored = Vec3::new(m.x, -m.y, m.z);
                        assert!((n - mirrored).length() < 2e-5, "{kind:?} {alpha} {mu} {u}: {m} vs {n}");
                    }
                }
            }
        }
    }

    #[test]
    fn half_of_the_mirror_coordinate_gives_the_whole_quadrature() {
        // The whole square, every node, as the tables were first computed.
        let whole = |d: &Microfacet, wi: Vec3, eta: f32, f: &dyn Fn(Vec3) -> f32| {
            let nodes = quadrature_nodes(eta);
            let us: Vec<f32> = nodes.iter().map(|&(x, _)| (0.5 * x + 0.5) as f32).collect();
            let mut sum = 0.0f64;
            d.for_each_sampled_normal(wi, &us, &us, |i, j, m| sum += f(m) as f64 * nodes[i].1 * nodes[j].1);
            (sum * 0.25) as f32
        };
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            for alpha in [0.05f32, 0.3, 1.0] {
                let d = Microfacet::new(kind, alpha, alpha, true);
                for mu in [1e-6f32, 0.2, 0.7, 1.0] {
                    let wi = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
                    for eta in [1.5f32, 1.0 / 1.5] {
                        let (a, b) = (rough_transmittance(&d, wi, eta), whole(&d, wi, eta, &transmitted(&d, wi, eta)));
                        assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-3), "T {kind:?} {alpha} {mu} {eta}: {a} {b}");
                        let (a, b) = (rough_reflectance(&d, wi, eta), whole(&d, wi, eta, &reflected(&d, wi, eta)));
                        assert!((a - b).abs() <= 1e-6 * b.abs().max(1e-3), "R {kind:?} {alpha} {mu} {eta}: {a} {b}");
                    }
                }
            }
        }
    }

    #[test]
    fn coating_tables_approach_smooth_fresnel_and_conserve_energy() {
        // Nearly smooth: transmittance is 1 - F and the internal reflectance is close to the
        // diffuse Fresnel fit.
        let eta = 1.5f32;
        let t = CoatingTables::get(MicrofacetType::Ggx, 0.001, eta);
        for i in [10usize, 32, 63] {
            let mu = i as f32 / 63.0;
            let expect = 1.0 - fresnel::dielectric(mu, eta).f;
            assert!((t.external_transmittance[i] - expect).abs() < 5e-3, "{mu}: {}", t.external_transmittance[i]);
        }
        assert!(
            (t.internal_reflectance - fresnel::diffuse_reflectance(1.0 / eta)).abs() < 0.03,
            "{}",
            t.internal_reflectance
        );
        // Rough: transmittance plus the reflected energy cannot exceed one.
        for kind in [MicrofacetType::Beckmann, MicrofacetType::Ggx] {
            let t = CoatingTables::get(kind, 0.5, eta);
            let d = Microfacet::new(kind, 0.5, 0.5, true);
            for i in [5usize, 30, 63] {
                let mu = (i as f32 / 63.0).max(1e-6);
                let wi = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
                let r = rough_reflectance(&d, wi, eta);
                assert!(t.external_transmittance[i] + r <= 1.0 + 1e-3, "{kind:?} {mu}");
                assert!(t.external_transmittance[i] > 0.5);
            }
            assert!(t.internal_reflectance > 0.2 && t.internal_reflectance < 0.8, "{}", t.internal_reflectance);
        }
    }

    /// Sampling, weights and energy for low and high roughness at all test angles.
    fn check_distribution(dist: &str) {
        {
            for alpha in [0.05, 0.6] {
                let b = bsdf(
                    "roughplastic",
                    vec![
                        string("distribution", dist),
                        float("alpha", alpha),
                        rgb("diffuse_reflectance", 0.7, 0.4, 0.2),
                    ],
                );
                for (i, wi) in incident_dirs().into_iter().enumerate() {
                    let r = check_bsdf(&format!("roughplastic {dist} {alpha} {i}"), b.as_ref(), Vec2::ZERO, wi);
                    let direct = integrate_sphere(|wo| b.eval(Vec2::ZERO, wi, wo).y);
                    assert!((r.albedo.y - direct).abs() < 4.0 * r.albedo_err.y + 2e-3, "{} vs {direct}", r.albedo.y);
                }
            }
        }
    }

    #[test]
    fn rough_plastic_beckmann() {
        check_distribution("beckmann");
    }

    #[test]
    fn rough_plastic_ggx() {
        check_distribution("ggx");
    }

    #[test]
    fn rough_plastic_variants_and_errors() {
        let wi = incident_dirs()[2];
        let textured = bsdf(
            "roughplastic",
            vec![
                checker("diffuse_reflectance", 0.9, 0.1),
                prop("nonlinear", Value::Boolean(true)),
                float("int_ior", 1.7),
                prop("sample_visible", Value::Boolean(false)),
            ],
        );
        check_bsdf("roughplastic textured", textured.as_ref(), Vec2::new(0.2, 0.2), wi);
        check_bsdf("roughplastic textured other check", textured.as_ref(), Vec2::new(0.7, 0.2), incident_dirs()[1]);
        // A white base keeps most energy (the internal-scattering normalisation), never more.
        let white = bsdf("roughplastic", vec![float("diffuse_reflectance", 1.0), float("alpha", 0.3)]);
        for wi in incident_dirs() {
            let a = integrate_sphere(|wo| white.eval(Vec2::ZERO, wi, wo).x);
            assert!(a < 1.0 && a > 0.8, "{a}");
        }
        assert!(bsdf_error("roughplastic", vec![float("int_ior", 1.2), float("ext_ior", 1.2)]).contains("differ"));
        assert!(bsdf_error("roughplastic", vec![float("alpha_u", 0.1), float("alpha_v", 0.2)]).contains("anisotropic"));
        assert!(bsdf_error("roughplastic", vec![float("alpha", -1.0)]).contains("negative"));
    }
}
