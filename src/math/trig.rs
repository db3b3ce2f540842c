//! atan2, sine and cosine without a libm call, for the per-ray mappings between directions and
//! (u, v) or the unit square (envmap lookups and sampling, sphere and disk parametrisations,
//! the disk and hemisphere warps), where libm's `atan2f`, `acosf` and `sincosf` took a share
//! of the time of scenes lit by an environment worth saving (`docs/benchmarks.md`). Being plain
//! arithmetic, they also give the same bits on every machine whatever its libm.
//!
//! atan2: one division and a degree-9 odd polynomial on \[-tan(pi/8), tan(pi/8)\] (the
//! coefficients of Cephes' `atanf`), after reducing the argument by the octant. The error is
//! within a few 1e-7 radians (tested below), about one f32 step at pi.
//!
//! sin and cos: Taylor polynomials on \[-pi/4, pi/4\] (degree 9 and 8, truncation errors below
//! 2e-9 and 3e-8), after reducing the angle by quarter turns; within about one f32 step.

use super::rounding::floor;
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};
use wide::f32x4;

/// tan(pi / 8): above it, atan(lo / hi) is computed as pi/4 + atan((lo - hi) / (lo + hi)).
const TAN_PI_8: f32 = 0.414_213_57;

/// The angle of (x, y) in \[-pi, pi\], with the signs of zero and the quadrants of libm's
/// `atan2`. NaN in, NaN out.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    atan2_x4(f32x4::splat(y), f32x4::splat(x)).to_array()[0]
}

/// [`atan2`] of four (y, x) pairs at once, branch-free: the octant reduction and unfolding are
/// selects, which unlike branches do not mispredict on random directions.
#[inline]
pub fn atan2_x4(y: f32x4, x: f32x4) -> f32x4 {
    let c = |v: f32| f32x4::splat(v);
    let (ax, ay) = (x.abs(), y.abs());
    // atan(lo / hi) in [0, pi/4], lo the smaller magnitude ...
    let steep = ay.simd_gt(ax);
    let (lo, hi) = (steep.select(ax, ay), steep.select(ay, ax));
    let far = lo.simd_gt(c(TAN_PI_8) * hi);
    let n = far.select(lo - hi, lo);
    let d = far.select(lo + hi, hi);
    let offset = far.select(c(FRAC_PI_4), f32x4::ZERO);
    let t = n / d;
    let z = t * t;
    let poly =
        (((c(8.053_744_5e-2) * z - c(1.387_768_6e-1)) * z + c(1.997_771_1e-1)) * z - c(3.333_295e-1)) * z * t + t;
    let mut a = offset + poly;
    // ... then unfolded into the octant of (x, y).
    a = steep.select(c(FRAC_PI_2) - a, a);
    a = x.simd_lt(f32x4::ZERO).select(c(PI) - a, a);
    // Both zero (where t is NaN): 0 or pi by the sign of x, as libm.
    let at_origin = x.is_sign_negative().select(c(PI), f32x4::ZERO);
    a = hi.simd_eq(f32x4::ZERO).select(at_origin, a);
    // copysign(a, y): a's magnitude (a >= 0 or NaN), y's sign.
    a.abs() | (y & c(-0.0))
}

/// (sin a, cos a) for |a| <= pi/4 (larger angles lose accuracy: reduce them first).
#[inline]
pub fn sin_cos_small(a: f32) -> (f32, f32) {
    let z = a * a;
    // Coefficients (-1)^k / (2k + 1)! and (-1)^k / (2k)!.
    let s = (((2.755_732e-6 * z - 1.984_127e-4) * z + 8.333_333e-3) * z - 1.666_666_7e-1) * z * a + a;
    let c = (((2.480_158_7e-5 * z - 1.388_888_9e-3) * z + 4.166_666_8e-2) * z - 0.5) * z + 1.0;
    (s, c)
}

/// (sin, cos) of `t` turns, i.e. of the angle 2 pi t, for any finite t; reduced exactly to
/// within an eighth of a turn of the nearest quarter. NaN or infinite t gives NaN.
#[inline]
pub fn sin_cos_turns(t: f32) -> (f32, f32) {
    let q = floor(4.0 * t + 0.5);
    let (s, c) = sin_cos_small((t - 0.25 * q) * TAU);
    // Rotate by q quarter turns (q is integer-valued; the cast saturates only for |t| beyond
    // 2^61, where every f32 is a whole number of turns anyway).
    match (q as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Sampler;

    #[test]
    fn atan2_is_within_4e_7_radians_everywhere() {
        let mut rng = Sampler::new(3, 0, 0);
        for i in 0..400_000 {
            // Directions all round the circle, at scales from tiny to huge.
            let a = rng.next_1d() as f64 * std::f64::consts::TAU;
            let r = 10f64.powf(rng.next_1d() as f64 * 40.0 - 20.0);
            let (y, x) = if i % 7 == 0 {
                // Near the octant boundaries and the axes.
                let k = (i / 7 % 16) as f64 * std::f64::consts::FRAC_PI_8;
                ((k + (rng.next_1d() as f64 - 0.5) * 1e-3).sin() * r, (k).cos() * r)
            } else {
                (a.sin() * r, a.cos() * r)
            };
            let (y, x) = (y as f32, x as f32);
            let exact = (y as f64).atan2(x as f64);
            let err = (atan2(y, x) as f64 - exact).abs();
            assert!(err < 4e-7, "atan2({y}, {x}) = {} vs {exact}", atan2(y, x));
        }
    }

    #[test]
    fn atan2_has_libms_special_values() {
        for (y, x) in [(0.0f32, 0.0f32), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0)]
        {
            let (ours, libm) = (atan2(y, x), y.atan2(x));
            assert_eq!(ours.to_bits(), libm.to_bits(), "atan2({y}, {x}): {ours} vs {libm}");
        }
        assert!(atan2(f32::NAN, 1.0).is_nan() && atan2(1.0, f32::NAN).is_nan());
    }

    #[test]
    fn atan2_x4_lanes_are_independent() {
        let mut rng = Sampler::new(9, 0, 0);
        let special = [0.0, -0.0, 1.0, -1.0, 1e-30, -1e-30, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, TAN_PI_8];
        let mut value = |i: usize| match i % 4 {
            0 => special[(rng.next_1d() * special.len() as f32) as usize % special.len()],
            _ => (rng.next_1d() - 0.5) * 10f32.powf(rng.next_1d() * 20.0 - 10.0),
        };
        for i in 0..100_000 {
            let y = [value(i), value(i + 1), value(i + 2), value(i + 3)];
            let x = [value(i + 1), value(i), value(i + 3), value(i + 2)];
            let got = atan2_x4(f32x4::from(y), f32x4::from(x)).to_array();
            for k in 0..4 {
                let want = atan2(y[k], x[k]);
                assert!(
                    got[k].to_bits() == want.to_bits() || (got[k].is_nan() && want.is_nan()),
                    "atan2({}, {}): {} vs {want}",
                    y[k],
                    x[k],
                    got[k]
                );
            }
        }
    }

    #[test]
    fn acos_as_atan2_of_the_other_components_matches_acos() {
        // acos(y) of a unit vector as atan2(sqrt(1 - y^2), y), as the envmap and the sphere's
        // uv compute theta: accurate near y = +-1, where acos is not.
        for i in 0..=2000 {
            let y = -1.0 + i as f32 / 1000.0;
            let s = (1.0 - (y as f64) * (y as f64)).max(0.0).sqrt() as f32;
            let err = (atan2(s, y) as f64 - (y as f64).acos()).abs();
            assert!(err < 4e-7, "acos({y}): {err}");
        }
    }

    #[test]
    fn sin_cos_turns_is_within_one_step_of_f64() {
        let mut rng = Sampler::new(5, 0, 0);
        for i in 0..400_000 {
            // Mostly the unit interval the warps use, some beyond it and negative.
            let t = if i % 5 == 0 { (rng.next_1d() - 0.5) * 40.0 } else { rng.next_1d() };
            let a = t as f64 * std::f64::consts::TAU;
            let (s, c) = sin_cos_turns(t);
            // The reduction is exact, so the error is the polynomials' and the rounding of
            // the reduced angle's, whatever |t| is.
            let tol = 1e-7;
            assert!((s as f64 - a.sin()).abs() < tol, "sin of {t} turns: {s} vs {}", a.sin());
            assert!((c as f64 - a.cos()).abs() < tol, "cos of {t} turns: {c} vs {}", a.cos());
        }
        assert_eq!(sin_cos_turns(0.0), (0.0, 1.0));
        assert_eq!(sin_cos_turns(0.25), (1.0, 0.0));
        assert_eq!(sin_cos_turns(0.5), (0.0, -1.0));
        assert!(sin_cos_turns(f32::NAN).0.is_nan() && sin_cos_turns(f32::INFINITY).1.is_nan());
    }
}
