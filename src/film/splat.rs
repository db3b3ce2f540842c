//! Adding one sample into every pixel its filter reaches: `sums[start + row * stride + col]
//! += wys[row] * wxs[col] * values`, a block of up to 34 x 34 pixels.
//!
//! This is most of the film's cost (16 pixels per sample for the default gaussian, 64 for a
//! stddev of 1). Where the CPU has AVX (checked once, at run time), each pixel's 16 lanes are
//! two 8-wide multiply-adds instead of four 4-wide ones. The lanes are multiplied and added
//! with the same IEEE operations in the same order either way (no fused multiply-add), so the
//! image is byte-identical whichever path runs. (The default build already enables AVX2; the
//! check serves builds for baseline x86-64.)
//!
//! A sample whose upper 8 lanes are zero (a ray that hit nothing: no normal, albedo or shadow)
//! adds only its lower 8, which leaves every sum as it would be (see
//! [`SampleValues::upper_is_zero`]) at half the cost.

use super::image::{PixelSum, SampleValues};

/// Which splat loop this CPU runs.
#[derive(Clone, Copy, Debug)]
pub struct Splatter {
    avx: bool,
}

impl Splatter {
    /// The fastest loop this CPU supports.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            Self { avx: std::arch::is_x86_feature_detected!("avx") }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Self { avx: false }
        }
    }

    /// The portable loop, whatever the CPU (for the test comparing the two).
    #[cfg(test)]
    fn portable() -> Self {
        Self { avx: false }
    }

    /// Splats `v` into `sums` over the block `at`. Panics (bounds check) if the block does not
    /// fit in `sums`.
    #[inline]
    pub fn splat(&self, sums: &mut [PixelSum], at: &Block, v: &SampleValues) {
        let full = !v.upper_is_zero();
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is true only where the CPU reported AVX at run time.
            unsafe { if full { splat_avx::<true>(sums, at, v) } else { splat_avx::<false>(sums, at, v) } };
            return;
        }
        if full { splat_portable::<true>(sums, at, v) } else { splat_portable::<false>(sums, at, v) }
    }
}

/// The pixels one sample reaches: weights `wys[row] * wxs[col]` at `sums[start + row * stride
/// + col]`.
pub struct Block<'a> {
    /// Index of the block's first pixel.
    pub start: usize,
    /// Pixels from one row to the next.
    pub stride: usize,
    /// Weights along x.
    pub wxs: &'a [f32],
    /// Weights along y.
    pub wys: &'a [f32],
}

/// The splat in plain code, of all 16 lanes (`FULL`) or the lower 8.
#[inline(always)]
fn splat_portable<const FULL: bool>(sums: &mut [PixelSum], at: &Block, v: &SampleValues) {
    for (dy, &wy) in at.wys.iter().enumerate() {
        let row = &mut sums[at.start + dy * at.stride..][..at.wxs.len()];
        for (sum, &wx) in row.iter_mut().zip(at.wxs) {
            sum.add::<FULL>(wx * wy, v);
        }
    }
}

/// The splat in 8-wide AVX, of all 16 lanes (`FULL`) or the lower 8.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn splat_avx<const FULL: bool>(sums: &mut [PixelSum], at: &Block, v: &SampleValues) {
    let Block { start, stride, wxs, wys } = *at;
    use std::arch::x86_64::{
        __m256, _mm256_add_ps, _mm256_broadcast_ss, _mm256_loadu_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_storeu_ps,
    };
    let v: &[f32; 16] = v.lanes();
    // SAFETY (all the intrinsics below): AVX is enabled on this function and its caller
    // checked the CPU has it; every pointer is into a [f32; 16] and reads or writes 8 floats
    // at offset 0 or 8 of it.
    let (v0, v1) = unsafe { (_mm256_loadu_ps(v.as_ptr()), _mm256_loadu_ps(v.as_ptr().add(8))) };
    // sum += w * v: lanes 0..8 and, if FULL, 8..16.
    let add = |sum: &mut PixelSum, w: __m256| {
        let p = sum.lanes_mut().as_mut_ptr();
        unsafe {
            _mm256_storeu_ps(p, _mm256_add_ps(_mm256_loadu_ps(p), _mm256_mul_ps(w, v0)));
            if FULL {
                _mm256_storeu_ps(p.add(8), _mm256_add_ps(_mm256_loadu_ps(p.add(8)), _mm256_mul_ps(w, v1)));
            }
        }
    };
    // Four taps across, the default gaussian's footprint for nearly every sample: the row is
    // unrolled, which drops the loop's counters and a multiply per pixel. The same products
    // wx * wy, so the same bits as the general loop.
    if let Ok(wx4) = <&[f32; 4]>::try_from(wxs) {
        for (dy, &wy) in wys.iter().enumerate() {
            let row: &mut [PixelSum; 4] = (&mut sums[start + dy * stride..][..4]).try_into().unwrap();
            let w = wx4.map(|wx| wx * wy);
            for (sum, w) in row.iter_mut().zip(&w) {
                add(sum, _mm256_broadcast_ss(w));
            }
        }
        return;
    }
    for (dy, &wy) in wys.iter().enumerate() {
        let row = &mut sums[start + dy * stride..][..wxs.len()];
        for (sum, &wx) in row.iter_mut().zip(wxs) {
            add(sum, _mm256_set1_ps(wx * wy));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::image::Aov;
    use crate::math::Rgb;
    use crate::sampler::Sampler;
    use glam::Vec3;

    #[test]
    fn both_loops_give_the_same_bits_and_skipping_zero_lanes_changes_none() {
        let mut rng = Sampler::new(4, 0, 0);
        let blank = || vec![PixelSum::default(); 40 * 40];
        // The AVX loop, the portable loop, and every lane added whatever its value.
        let (mut a, mut b, mut all) = (blank(), blank(), blank());
        let mut skipped = 0;
        for k in 0..600 {
            let mut r = || rng.next_1d() * 3.0 - 1.0;
            let aov = match k % 3 {
                // A ray that hit nothing (its normal may come out as -0.0).
                0 => Aov { normal: Vec3::new(-0.0, 0.0, -0.0), ..Aov::default() },
                _ => Aov {
                    hit: 1.0,
                    depth: r(),
                    mask: r(),
                    normal: Vec3::new(r(), r(), r()),
                    albedo: Rgb::splat(r()),
                    ..Aov::default()
                },
            };
            let v = SampleValues::new(Rgb::new(r(), r() * 1e3, r() * 1e-3), &aov);
            skipped += v.upper_is_zero() as u32;
            let (nx, ny) = (1 + k % 34, 1 + (k / 7) % 34);
            // Weights of both signs and zero, as the clipped end taps have.
            let wxs: Vec<f32> = (0..nx).map(|i| if i == 0 { 0.0 } else { r() }).collect();
            let wys: Vec<f32> = (0..ny).map(|_| r()).collect();
            let start = (k % 5) * 41;
            let at = Block { start, stride: 40, wxs: &wxs, wys: &wys };
            Splatter::detect().splat(&mut a, &at, &v);
            Splatter::portable().splat(&mut b, &at, &v);
            for (dy, &wy) in wys.iter().enumerate() {
                for (dx, &wx) in wxs.iter().enumerate() {
                    all[start + dy * 40 + dx].add::<true>(wx * wy, &v);
                }
            }
        }
        let bits = |s: &[PixelSum]| s.iter().flat_map(|p| p.lanes().map(f32::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(bits(&a), bits(&all));
        assert_eq!(skipped, 200);
        assert!(a.iter().any(|p| p.weight() != 0.0));
    }
}
