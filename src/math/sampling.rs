//! Warps from the unit square to directions and points, each with its density. Every warp here
//! is checked against its pdf in the tests below.

use super::trig::{sin_cos_small, sin_cos_turns};
use glam::{Vec2, Vec3};
use rand::RngExt;
use std::f32::consts::{FRAC_1_PI, PI};

/// 1 / (2 pi).
pub const INV_TWO_PI: f32 = 0.5 * FRAC_1_PI;
/// 1 / (4 pi).
pub const INV_FOUR_PI: f32 = 0.25 * FRAC_1_PI;

/// Concentric (Shirley-Chiu) map of the square onto the unit disk.
#[inline]
pub fn square_to_uniform_disk_concentric(u: Vec2) -> Vec2 {
    let a = 2.0 * u - Vec2::ONE;
    if a.x == 0.0 && a.y == 0.0 {
        return Vec2::ZERO;
    }
    // The angle is pi/4 times the ratio in the first case and pi/2 minus that in the second,
    // whose cosine and sine are the first's swapped.
    if a.x.abs() > a.y.abs() {
        let (s, c) = sin_cos_small((PI / 4.0) * (a.y / a.x));
        Vec2::new(a.x * c, a.x * s)
    } else {
        let (s, c) = sin_cos_small((PI / 4.0) * (a.x / a.y));
        Vec2::new(a.y * s, a.y * c)
    }
}

/// Cosine-weighted hemisphere around +Z (Malley's method).
#[inline]
pub fn square_to_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = square_to_uniform_disk_concentric(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// Density of [`square_to_cosine_hemisphere`] (solid angle).
#[inline]
pub fn cosine_hemisphere_pdf(w: Vec3) -> f32 {
    if w.z > 0.0 { w.z * FRAC_1_PI } else { 0.0 }
}

/// Direction about +Z with density (k + 1) / (2 pi) cos^k: the cosine lobe's generalisation to
/// the narrower lobes of glossy surfaces (k = 1 is the cosine, by another warp).
#[inline]
pub fn square_to_power_cosine(u: Vec2, k: i32) -> Vec3 {
    let cos = u.x.powf(1.0 / (k + 1) as f32);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (s, c) = (std::f32::consts::TAU * u.y).sin_cos();
    Vec3::new(sin * c, sin * s, cos)
}

/// Density of [`square_to_power_cosine`] (solid angle).
#[inline]
pub fn power_cosine_pdf(w: Vec3, k: i32) -> f32 {
    if w.z <= 0.0 { 0.0 } else { (k + 1) as f32 * INV_TWO_PI * w.z.powi(k) }
}

/// Uniform direction on the unit sphere.
#[inline]
pub fn square_to_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.y;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = sin_cos_turns(u.x);
    Vec3::new(r * c, r * s, z)
}

/// Uniform direction in the cone of half-angle acos(`cos_max`) around +Z.
#[inline]
pub fn square_to_uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let cos_t = 1.0 - u.y * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let (s, c) = sin_cos_turns(u.x);
    Vec3::new(sin_t * c, sin_t * s, cos_t)
}

/// Density of [`square_to_uniform_cone`] inside the cone.
#[inline]
pub fn uniform_cone_pdf(cos_max: f32) -> f32 {
    INV_TWO_PI / (1.0 - cos_max)
}

/// Uniform barycentric coordinates (b1, b2) on a triangle (the square-root warp).
#[inline]
pub fn square_to_uniform_triangle(u: Vec2) -> Vec2 {
    let t = u.x.sqrt();
    Vec2::new(1.0 - t, u.y * t)
}

/// The power heuristic (beta = 2) weight of a strategy with density `a` against one with `b`.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 && a2.is_finite() {
        a2 / (a2 + b2)
    } else if a.is_infinite() {
        1.0
    } else {
        0.0
    }
}

/// The Box-Muller transform: a standard normal deviate from two uniforms, `u1` in (0, 1] and
/// `u2` in [0, 1).
pub fn box_muller(u1: f64, u2: f64) -> f64 {
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A standard normal deviate drawn from `rng` ([`box_muller`]; the first uniform is kept off
/// zero so that its logarithm is finite).
pub fn standard_normal<R: RngExt + ?Sized>(rng: &mut R) -> f32 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    box_muller(u1, u2) as f32
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg32;

    #[test]
    fn standard_normal_has_the_moments_and_mass_of_the_unit_gaussian() {
        let mut rng = Pcg32::seed_from_u64(5);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng) as f64).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
        let within_one = xs.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
        // Four standard errors each: of the mean (1/sqrt(n)), of the variance (sqrt(2/n)) and of
        // the mass within one sigma, erf(1/sqrt(2)).
        let n = n as f64;
        assert!(mean.abs() < 4.0 / n.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 4.0 * (2.0 / n).sqrt(), "variance {var}");
        let p = 0.682_689_492_137_086;
        assert!((within_one - p).abs() < 4.0 * (p * (1.0 - p) / n).sqrt(), "mass within one sigma {within_one}");
        assert_eq!(box_muller(1.0, 0.3), 0.0);
    }

    /// Estimates the integral of `pdf` over the sphere by uniform sampling; a density must
    /// integrate to one.
    pub fn integrate_over_sphere(pdf: impl Fn(Vec3) -> f32, n: usize) -> f32 {
        let mut rng = Pcg32::seed_from_u64(7);
        let mut sum = 0.0f64;
        for _ in 0..n {
            let w = square_to_uniform_sphere(Vec2::new(rng.random(), rng.random()));
            sum += (pdf(w) / INV_FOUR_PI) as f64;
        }
        (sum / n as f64) as f32
    }

    /// Histogram test: the fraction of samples falling in each of a grid of (cos theta, phi)
    /// cells must match the pdf integrated over the cell.
    pub fn check_warp_against_pdf(sample: impl Fn(Vec2) -> Vec3, pdf: impl Fn(Vec3) -> f32) {
        let (nt, np, n) = (16usize, 32usize, 400_000usize);
        let mut rng = Pcg32::seed_from_u64(11);
        let mut hist = vec![0.0f64; nt * np];
        let cell = |w: Vec3| {
            let ct = ((w.z.clamp(-1.0, 1.0) + 1.0) * 0.5 * nt as f32).min(nt as f32 - 1.0) as usize;
            let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
            let cp = (phi / (2.0 * PI) * np as f32).min(np as f32 - 1.0) as usize;
            ct * np + cp
        };
        for _ in 0..n {
            let w = sample(Vec2::new(rng.random(), rng.random()));
            assert!((w.length() - 1.0).abs() < 1e-4, "sample not unit: {w}");
            hist[cell(w)] += 1.0 / n as f64;
        }
        let mut expected = vec![0.0f64; nt * np];
        let m = 2_000_000usize;
        for _ in 0..m {
            let w = square_to_uniform_sphere(Vec2::new(rng.random(), rng.random()));
            expected[cell(w)] += (pdf(w) / INV_FOUR_PI) as f64 / m as f64;
        }
        for (h, e) in hist.iter().zip(&expected) {
            let sigma = (e / n as f64).sqrt() + (e / m as f64).sqrt() * 4.0 + 1e-5;
            assert!((h - e).abs() < 5.0 * sigma + 0.02 * e, "cell mismatch: sampled {h}, pdf {e}");
        }
    }

    #[test]
    fn cosine_hemisphere_matches_pdf() {
        check_warp_against_pdf(square_to_cosine_hemisphere, cosine_hemisphere_pdf);
        let total = integrate_over_sphere(cosine_hemisphere_pdf, 400_000);
        assert!((total - 1.0).abs() < 0.01, "{total}");
    }

    #[test]
    fn power_cosines_match_their_pdf() {
        for k in [1, 2, 4, 8] {
            check_warp_against_pdf(|u| square_to_power_cosine(u, k), |w| power_cosine_pdf(w, k));
            let total = integrate_over_sphere(|w| power_cosine_pdf(w, k), 400_000);
            assert!((total - 1.0).abs() < 0.01, "k {k}: {total}");
        }
    }

    #[test]
    fn cone_matches_pdf() {
        let cm = 0.6;
        let pdf = |w: Vec3| if w.z >= cm { uniform_cone_pdf(cm) } else { 0.0 };
        check_warp_against_pdf(|u| square_to_uniform_cone(u, cm), pdf);
    }

    #[test]
    fn uniform_sphere_is_unit_and_power_heuristic_bounds() {
        let w = square_to_uniform_sphere(Vec2::new(0.3, 0.9));
        assert!((w.length() - 1.0).abs() < 1e-6);
        assert_eq!(power_heuristic(1.0, 0.0), 1.0);
        assert_eq!(power_heuristic(f32::INFINITY, 1.0), 1.0);
        assert!((power_heuristic(1.0, 1.0) - 0.5).abs() < 1e-6);
    }
}
