//! Statistical comparison of a Monte Carlo render against a Monte Carlo reference: fails on
//! bias, not on noise.
//!
//! Inputs are four images of the same scene: two independent renders of the candidate (here
//! dynadog, different seeds) and two independent halves of the reference (Mitsuba, different
//! seeds). The candidate estimate is the mean `m` of its two renders, the reference the mean
//! `r` of its halves. For independent, identically distributed `x1, x2`,
//! `(x1 - x2)^2 / 4` is an unbiased estimate of the variance of `(x1 + x2) / 2`; this gives a
//! per-pixel noise estimate for both sides without any assumption about the noise's shape.
//!
//! Three tests, per channel:
//!
//! 1. **Block means** (local bias: wrong texture, orientation, normals, shadows). For every
//!    `block x block` tile, `z = |mean(m) - mean(r)| / SE`, where `SE^2` is the pooled
//!    per-pixel variance of both sides divided by `n^2`, times a correlation inflation factor
//!    `kappa` per side, plus a small relative floor (a bias below `block_rel_floor` of the
//!    reference mean is not an error). `kappa` corrects for noise that is correlated between
//!    neighbouring pixels (Mitsuba splats each sample into up to 4x4 pixels with its gaussian
//!    filter, so its block means are noisier than the sum of its pixel variances suggests); it
//!    is estimated from the half-difference image as
//!    `sum_blocks (sum_i d_i)^2 / sum_blocks sum_i d_i^2` (about 1 for independent pixels).
//!    The threshold is a Bonferroni bound: `z_thr = margin * Q(alpha / (2 * blocks * 3))`,
//!    with `Q` the upper standard-normal quantile and `alpha` the family-wise false-alarm rate
//!    of one image; `margin` allows for the SE itself being estimated.
//! 2. **Whole-image mean** (global brightness: light intensity, scale, Fresnel overall):
//!    `|mean(m) - mean(r)| <= sqrt((rel_tol * mean(r))^2 + (k * SE)^2) + abs_floor`.
//! 3. **MSE ratio** (filters, texture filtering, half-pixel shifts, anything that changes
//!    pixels without changing block means): `sum_i (m_i - r_i)^2 / sum_i (v_m,i + v_r,i)`,
//!    where the denominator is the MSE that noise alone explains (plus a tiny relative
//!    floor); it must not exceed `mse_ratio_max`. Under no bias its expectation is 1.

use std::fmt;

/// A linear RGB image as three row-major planes.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// R, G and B planes, each `width * height` long.
    pub planes: [Vec<f64>; 3],
}

impl RgbImage {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        let n = width * height;
        Self { width, height, planes: [vec![0.0; n], vec![0.0; n], vec![0.0; n]] }
    }

    /// An image from three f32 planes.
    pub fn from_f32(width: usize, height: usize, r: &[f32], g: &[f32], b: &[f32]) -> Self {
        let n = width * height;
        assert!(r.len() == n && g.len() == n && b.len() == n, "plane sizes do not match {width}x{height}");
        let conv = |p: &[f32]| p.iter().map(|&v| v as f64).collect::<Vec<f64>>();
        Self { width, height, planes: [conv(r), conv(g), conv(b)] }
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for an image without pixels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Applies `f` to every value.
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        let p = |c: &Vec<f64>| c.iter().map(|&v| f(v)).collect::<Vec<f64>>();
        Self {
            width: self.width,
            height: self.height,
            planes: [p(&self.planes[0]), p(&self.planes[1]), p(&self.planes[2])],
        }
    }

    /// Per-channel mean.
    pub fn mean(&self) -> [f64; 3] {
        let n = self.len().max(1) as f64;
        [0, 1, 2].map(|c| self.planes[c].iter().sum::<f64>() / n)
    }

    /// The pixel-wise mean of two images.
    pub fn average(a: &Self, b: &Self) -> Self {
        assert_eq!((a.width, a.height), (b.width, b.height));
        let p = |c: usize| a.planes[c].iter().zip(&b.planes[c]).map(|(x, y)| 0.5 * (x + y)).collect::<Vec<f64>>();
        Self { width: a.width, height: a.height, planes: [p(0), p(1), p(2)] }
    }

    /// Number of non-finite values.
    pub fn non_finite(&self) -> usize {
        self.planes.iter().flatten().filter(|v| !v.is_finite()).count()
    }
}

/// The knobs of [`compare`]; the defaults are the ones the cross-check uses.
#[derive(Clone, Debug)]
pub struct Thresholds {
    /// Side of the tiles of the block test, in pixels.
    pub block: usize,
    /// Family-wise false-alarm probability of the block test over one image.
    pub family_alpha: f64,
    /// Factor on the Bonferroni z bound, allowing for the estimated standard errors.
    pub z_margin: f64,
    /// A block bias below this fraction of the reference block mean is accepted.
    pub block_rel_floor: f64,
    /// Relative tolerance of the whole-image mean.
    pub mean_rel_tol: f64,
    /// Noise allowance of the whole-image mean, in standard errors.
    pub mean_sigmas: f64,
    /// Absolute floor of the mean and block tests, as a fraction of the reference's mean over
    /// all channels (keeps dark channels and black regions from failing on nothing).
    pub abs_floor_frac: f64,
    /// Largest accepted ratio of the MSE to the MSE that noise explains.
    pub mse_ratio_max: f64,
    /// Per-pixel relative difference accepted by the MSE test regardless of noise.
    pub pixel_rel_floor: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            block: 8,
            family_alpha: 1e-3,
            z_margin: 1.1,
            block_rel_floor: 0.005,
            mean_rel_tol: 0.01,
            mean_sigmas: 4.0,
            abs_floor_frac: 2e-3,
            mse_ratio_max: 1.6,
            pixel_rel_floor: 0.002,
        }
    }
}

/// Whole-image mean of one channel.
#[derive(Clone, Copy, Debug, Default)]
pub struct ChannelMean {
    /// Candidate mean (both renders).
    pub candidate: f64,
    /// Reference mean (both halves).
    pub reference: f64,
    /// `(candidate - reference) / reference`.
    pub rel_diff: f64,
    /// Standard error of `candidate - reference`.
    pub se: f64,
    /// The accepted |difference|.
    pub tol: f64,
}

/// The outcome of [`compare`].
#[derive(Clone, Debug)]
pub struct Report {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// The block test's z threshold.
    pub z_threshold: f64,
    /// The largest block z over all blocks and channels.
    pub max_block_z: f64,
    /// Where it was: block column, block row, channel.
    pub worst_block: (usize, usize, usize),
    /// Candidate and reference mean of the worst block.
    pub worst_block_means: (f64, f64),
    /// Number of block/channel tests above the threshold.
    pub blocks_over: usize,
    /// Number of block/channel tests.
    pub block_tests: usize,
    /// Whole-image means per channel.
    pub means: [ChannelMean; 3],
    /// MSE / expected MSE per channel.
    pub mse_ratio: [f64; 3],
    /// The same without the outermost [`BORDER`] pixels (not tested; shown so that a mismatch
    /// confined to the image border, such as reconstruction-filter handling there, stands out).
    pub mse_ratio_interior: [f64; 3],
    /// Correlation inflation of the candidate's block noise.
    pub kappa_candidate: f64,
    /// Correlation inflation of the reference's block noise.
    pub kappa_reference: f64,
    /// Reference variance / candidate variance, summed over the image (how much of the
    /// comparison's noise the reference contributes).
    pub ref_noise_share: f64,
    /// Human-readable reasons for failing; empty when the comparison passed.
    pub failures: Vec<String>,
}

impl Report {
    /// True when every test passed.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

const CH: [&str; 3] = ["R", "G", "B"];

/// Width of the border left out of [`Report::mse_ratio_interior`]: the radius of the widest
/// reconstruction filter in the scenes (gaussian, stddev 1).
pub const BORDER: usize = 4;

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (bx, by, c) = self.worst_block;
        write!(
            f,
            "{}x{} | max block z {:.2} (thr {:.2}, worst block ({bx},{by}) {} cand {:.4} ref {:.4}, {} of {} over) \
             | mean rel diff R {:+.2}% G {:+.2}% B {:+.2}% | MSE ratio R {:.2} G {:.2} B {:.2} \
             (interior {:.2} {:.2} {:.2}) | kappa cand {:.2} ref {:.2} | ref noise share {:.2}",
            self.width,
            self.height,
            self.max_block_z,
            self.z_threshold,
            CH[c],
            self.worst_block_means.0,
            self.worst_block_means.1,
            self.blocks_over,
            self.block_tests,
            100.0 * self.means[0].rel_diff,
            100.0 * self.means[1].rel_diff,
            100.0 * self.means[2].rel_diff,
            self.mse_ratio[0],
            self.mse_ratio[1],
            self.mse_ratio[2],
            self.mse_ratio_interior[0],
            self.mse_ratio_interior[1],
            self.mse_ratio_interior[2],
            self.kappa_candidate,
            self.kappa_reference,
            self.ref_noise_share,
        )?;
        if !self.passed() {
            write!(f, " | FAILED: {}", self.failures.join("; "))?;
        }
        Ok(())
    }
}

/// The tiles of the block test: (column, row, pixel indices).
fn blocks(width: usize, height: usize, block: usize) -> Vec<(usize, usize, Vec<usize>)> {
    let mut out = Vec::new();
    for by in 0..height.div_ceil(block) {
        for bx in 0..width.div_ceil(block) {
            let mut idx = Vec::with_capacity(block * block);
            for y in by * block..((by + 1) * block).min(height) {
                for x in bx * block..((bx + 1) * block).min(width) {
                    idx.push(y * width + x);
                }
            }
            out.push((bx, by, idx));
        }
    }
    out
}

/// How much more variance the block means of `(a + b) / 2` have than the sum of their
/// per-pixel variances suggests, estimated from `a - b` and pooled over blocks and channels;
/// clamped to [1, 16].
pub fn correlation_inflation(a: &RgbImage, b: &RgbImage, block: usize) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (_, _, idx) in blocks(a.width, a.height, block) {
        let n2 = (idx.len() * idx.len()) as f64;
        for c in 0..3 {
            let (mut s, mut s2) = (0.0, 0.0);
            for &i in &idx {
                let d = a.planes[c][i] - b.planes[c][i];
                s += d;
                s2 += d * d;
            }
            num += s * s / n2;
            den += s2 / n2;
        }
    }
    if den > 0.0 { (num / den).clamp(1.0, 16.0) } else { 1.0 }
}

/// The two estimates being compared, the candidate's mean `m` and the reference's `r`, with
/// their per-pixel variances and the correlation of each one's noise.
struct Estimates {
    m: RgbImage,
    r: RgbImage,
    vm: [Vec<f64>; 3],
    vr: [Vec<f64>; 3],
    kappa_c: f64,
    kappa_r: f64,
    /// The smallest difference worth failing on: a fraction of the image's level.
    abs_floor: f64,
}

impl Estimates {
    fn new(c1: &RgbImage, c2: &RgbImage, r1: &RgbImage, r2: &RgbImage, th: &Thresholds) -> Self {
        // Per-pixel variance estimates of the mean of two independent renders.
        let var_of = |a: &RgbImage, b: &RgbImage| -> [Vec<f64>; 3] {
            [0, 1, 2].map(|c| a.planes[c].iter().zip(&b.planes[c]).map(|(x, y)| 0.25 * (x - y) * (x - y)).collect())
        };
        let r = RgbImage::average(r1, r2);
        let level = (r.mean().iter().map(|v| v.abs()).sum::<f64>() / 3.0).max(1e-6);
        Self {
            m: RgbImage::average(c1, c2),
            r,
            vm: var_of(c1, c2),
            vr: var_of(r1, r2),
            kappa_c: correlation_inflation(c1, c2, th.block),
            kappa_r: correlation_inflation(r1, r2, th.block),
            abs_floor: th.abs_floor_frac * level,
        }
    }
}

/// What the block test found.
struct BlockTest {
    z_threshold: f64,
    max_z: f64,
    worst: (usize, usize, usize),
    worst_means: (f64, f64),
    over: usize,
    tests: usize,
}

/// 1. Block means: every block and channel within the z bound of a Bonferroni family.
fn block_test(e: &Estimates, th: &Thresholds, failures: &mut Vec<String>) -> BlockTest {
    let (w, h) = (e.r.width, e.r.height);
    let tiles = blocks(w, h, th.block);
    let tests = tiles.len() * 3;
    let z_threshold =
        th.z_margin * dynadog::math::statistics::normal_upper_quantile(th.family_alpha / (2.0 * tests as f64));
    let mut t = BlockTest { z_threshold, max_z: 0.0, worst: (0, 0, 0), worst_means: (0.0, 0.0), over: 0, tests };
    for (bx, by, idx) in &tiles {
        let k = idx.len() as f64;
        for c in 0..3 {
            let (mut sm, mut sr, mut svm, mut svr) = (0.0, 0.0, 0.0, 0.0);
            for &i in idx {
                sm += e.m.planes[c][i];
                sr += e.r.planes[c][i];
                svm += e.vm[c][i];
                svr += e.vr[c][i];
            }
            let (mm, mr) = (sm / k, sr / k);
            let var = e.kappa_c * svm / (k * k)
                + e.kappa_r * svr / (k * k)
                + (th.block_rel_floor * mr).powi(2)
                + e.abs_floor * e.abs_floor;
            let z = (mm - mr).abs() / var.sqrt();
            if z > z_threshold {
                t.over += 1;
            }
            if z > t.max_z || !z.is_finite() {
                t.max_z = z;
                t.worst = (*bx, *by, c);
                t.worst_means = (mm, mr);
            }
        }
    }
    if t.max_z.is_nan() || t.max_z > z_threshold {
        let (bx, by, c) = t.worst;
        failures.push(format!(
            "block means: {} of {tests} block/channel tests above z {z_threshold:.2}; worst z {:.2} at block ({bx},{by}) \
             (pixels x {}..{}, y {}..{}) channel {}: candidate {:.5} vs reference {:.5}",
            t.over,
            t.max_z,
            bx * th.block,
            ((bx + 1) * th.block).min(w),
            by * th.block,
            ((by + 1) * th.block).min(h),
            CH[c],
            t.worst_means.0,
            t.worst_means.1
        ));
    }
    t
}

/// 2. Whole-image means: each channel's within a relative tolerance and its standard error.
fn mean_test(e: &Estimates, th: &Thresholds, failures: &mut Vec<String>) -> [ChannelMean; 3] {
    let n = (e.r.width * e.r.height) as f64;
    let (ref_mean, cand_mean) = (e.r.mean(), e.m.mean());
    let mut means = [ChannelMean::default(); 3];
    for c in 0..3 {
        let se = ((e.kappa_c * e.vm[c].iter().sum::<f64>() + e.kappa_r * e.vr[c].iter().sum::<f64>()) / (n * n)).sqrt();
        let d = cand_mean[c] - ref_mean[c];
        let tol = ((th.mean_rel_tol * ref_mean[c]).powi(2) + (th.mean_sigmas * se).powi(2)).sqrt() + e.abs_floor;
        let rel = if ref_mean[c].abs() > 0.0 { d / ref_mean[c] } else { 0.0 };
        means[c] = ChannelMean { candidate: cand_mean[c], reference: ref_mean[c], rel_diff: rel, se, tol };
        if d.is_nan() || d.abs() > tol {
            failures.push(format!(
                "image mean {}: candidate {:.5} vs reference {:.5} ({:+.2}%, allowed +-{:.5} = {:.2}%, SE {:.5})",
                CH[c],
                cand_mean[c],
                ref_mean[c],
                100.0 * rel,
                tol,
                100.0 * tol / ref_mean[c].abs().max(1e-12),
                se
            ));
        }
    }
    means
}

/// What the MSE test found: per channel, the MSE over what noise explains, on the whole image
/// and inside [`BORDER`]; and the summed variances of the candidate and the reference.
struct MseTest {
    ratio: [f64; 3],
    ratio_interior: [f64; 3],
    candidate_variance: f64,
    reference_variance: f64,
}

/// 3. The MSE against the MSE that noise explains.
fn mse_test(e: &Estimates, th: &Thresholds, failures: &mut Vec<String>) -> MseTest {
    let (w, h) = (e.r.width, e.r.height);
    let n = (w * h) as f64;
    let pix_abs = e.abs_floor * 0.5;
    let mut t = MseTest { ratio: [0.0; 3], ratio_interior: [0.0; 3], candidate_variance: 0.0, reference_variance: 0.0 };
    for (c, channel) in CH.iter().enumerate() {
        let (mut err, mut v, mut ei, mut vi) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..w * h {
            let d = e.m.planes[c][i] - e.r.planes[c][i];
            let ev = e.vm[c][i] + e.vr[c][i] + (th.pixel_rel_floor * e.r.planes[c][i]).powi(2) + pix_abs * pix_abs;
            err += d * d;
            v += ev;
            let (x, y) = (i % w, i / w);
            if x >= BORDER && y >= BORDER && x + BORDER < w && y + BORDER < h {
                ei += d * d;
                vi += ev;
            }
            t.candidate_variance += e.vm[c][i];
            t.reference_variance += e.vr[c][i];
        }
        t.ratio[c] = if v > 0.0 { err / v } else { 0.0 };
        t.ratio_interior[c] = if vi > 0.0 { ei / vi } else { 0.0 };
        if t.ratio[c].is_nan() || t.ratio[c] > th.mse_ratio_max {
            failures.push(format!(
                "MSE {}: {:.3e} is {:.2}x the {:.3e} that noise explains (max {:.2}x)",
                channel,
                err / n,
                t.ratio[c],
                v / n,
                th.mse_ratio_max
            ));
        }
    }
    t
}

/// Compares the candidate renders `c1`, `c2` with the reference halves `r1`, `r2` (all four
/// independent); see the module documentation.
pub fn compare(c1: &RgbImage, c2: &RgbImage, r1: &RgbImage, r2: &RgbImage, th: &Thresholds) -> Report {
    let (w, h) = (r1.width, r1.height);
    for (name, img) in [("candidate 1", c1), ("candidate 2", c2), ("reference b", r2)] {
        assert_eq!((img.width, img.height), (w, h), "{name} is {}x{}, reference a {w}x{h}", img.width, img.height);
    }
    let mut failures = Vec::new();
    for (name, img) in [("candidate 1", c1), ("candidate 2", c2), ("reference a", r1), ("reference b", r2)] {
        let bad = img.non_finite();
        if bad > 0 {
            failures.push(format!("{name} has {bad} non-finite values"));
        }
    }
    let e = Estimates::new(c1, c2, r1, r2, th);
    let blocks = block_test(&e, th, &mut failures);
    let means = mean_test(&e, th, &mut failures);
    let mse = mse_test(&e, th, &mut failures);
    Report {
        width: w,
        height: h,
        z_threshold: blocks.z_threshold,
        max_block_z: blocks.max_z,
        worst_block: blocks.worst,
        worst_block_means: blocks.worst_means,
        blocks_over: blocks.over,
        block_tests: blocks.tests,
        means,
        mse_ratio: mse.ratio,
        mse_ratio_interior: mse.ratio_interior,
        kappa_candidate: e.kappa_c,
        kappa_reference: e.kappa_r,
        ref_noise_share: if mse.candidate_variance > 0.0 {
            mse.reference_variance / mse.candidate_variance
        } else {
            0.0
        },
        failures,
    }
}

#[cfg(test)]
mod tests {
    //! Synthetic renders: an analytic "scene" integrated over each pixel with a box or Mitsuba's
    //! gaussian filter (truncated at the image border, as Mitsuba does), plus unbiased noise
    //! of a chosen level: gaussian, with rare firefly spikes, and (for the reference) spatially
    //! correlated like Mitsuba's splatting.

    use super::*;

    const W: usize = 96;
    const H: usize = 72;

    /// SplitMix64.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
            z ^ (z >> 31)
        }
        fn uniform(&mut self) -> f64 {
            ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn normal(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    /// The analytic scene, in pixel coordinates.
    fn radiance(x: f64, y: f64) -> [f64; 3] {
        let mut c = [0.2 + 0.3 * x / W as f64, 0.25, 0.3 + 0.2 * y / H as f64];
        if (20.3..41.7).contains(&x) && (10.2..30.9).contains(&y) {
            c = [2.0, 1.5, 0.8];
        }
        if (50.0..90.0).contains(&x) && (8.0..40.0).contains(&y) {
            let k = ((x / 3.3).floor() as i64 + (y / 3.3).floor() as i64).rem_euclid(2);
            c = if k == 0 { [0.8, 0.8, 0.75] } else { [0.05, 0.05, 0.06] };
        }
        if (x - 30.0).powi(2) + (y - 52.0).powi(2) < 144.0 {
            c = [0.1, 0.6, 0.9];
        }
        if ((x - 0.8 * y - 40.0) / 1.28).abs() < 0.6 && y > 44.0 {
            c = [4.0, 3.0, 1.0];
        }
        c
    }

    enum Recon {
        Box,
        /// The exact truncated, shifted gaussian.
        Gaussian(f64),
        /// Mitsuba 3's splatting weights: the gaussian read from a 31-step table over
        /// [0, radius], each step holding the value at its inner end.
        GaussianTable(f64),
    }

    /// The expected image under a reconstruction filter, from `SUB x SUB` samples per pixel.
    fn expected(recon: Recon) -> RgbImage {
        const SUB: usize = 8;
        let (sw, sh) = (W * SUB, H * SUB);
        let mut fine = [vec![0.0; sw * sh], vec![0.0; sw * sh], vec![0.0; sw * sh]];
        for j in 0..sh {
            for i in 0..sw {
                let v = radiance((i as f64 + 0.5) / SUB as f64, (j as f64 + 0.5) / SUB as f64);
                for c in 0..3 {
                    fine[c][j * sw + i] = v[c];
                }
            }
        }
        // 1D weights of the sub-samples around a pixel centre, and their index range.
        let weights = |centre: f64, len: usize| -> Vec<(usize, f64)> {
            match recon {
                Recon::Box => {
                    let p = centre.floor() as usize;
                    (p * SUB..(p + 1) * SUB).map(|i| (i, 1.0)).collect()
                }
                Recon::Gaussian(s) | Recon::GaussianTable(s) => {
                    let r = 4.0 * s;
                    let cut = (-r * r / (2.0 * s * s)).exp();
                    let table = matches!(recon, Recon::GaussianTable(_));
                    (0..len * SUB)
                        .filter_map(|i| {
                            let mut d = (i as f64 + 0.5) / SUB as f64 - centre;
                            if table {
                                d = r * (d.abs() * 31.0 / r).floor() / 31.0;
                            }
                            (d.abs() < r).then(|| (i, ((-d * d / (2.0 * s * s)).exp() - cut).max(0.0)))
                        })
                        .collect()
                }
            }
        };
        let mut img = RgbImage::new(W, H);
        for py in 0..H {
            let wy = weights(py as f64 + 0.5, H);
            for px in 0..W {
                let wx = weights(px as f64 + 0.5, W);
                let mut acc = [0.0; 3];
                let mut wsum = 0.0;
                for &(j, a) in &wy {
                    for &(i, b) in &wx {
                        let wgt = a * b;
                        wsum += wgt;
                        for c in 0..3 {
                            acc[c] += wgt * fine[c][j * sw + i];
                        }
                    }
                }
                for (plane, v) in img.planes.iter_mut().zip(acc) {
                    plane[py * W + px] = v / wsum;
                }
            }
        }
        img
    }

    /// `truth` plus unbiased noise with standard deviation `rel * truth + abs`: gaussian, plus
    /// (if `fireflies`) rare spikes of 40 sigma (their mean subtracted), optionally blurred
    /// with a [1 2 1]^2 kernel (renormalised to the same variance) like splatted samples.
    fn noisy(truth: &RgbImage, rel: f64, abs: f64, fireflies: bool, correlated: bool, rng: &mut Rng) -> RgbImage {
        let (w, h) = (truth.width, truth.height);
        let mut out = truth.clone();
        for c in 0..3 {
            let mut field: Vec<f64> = (0..w * h).map(|_| rng.normal()).collect();
            if correlated {
                let k = [1.0, 2.0, 1.0];
                let norm = 1.0 / 6.0; // the 3x3 kernel's sum of squares is 36: unit variance
                let mut blurred = vec![0.0; w * h];
                for y in 0..h {
                    for x in 0..w {
                        let mut s = 0.0;
                        for (dy, ky) in k.iter().enumerate() {
                            for (dx, kx) in k.iter().enumerate() {
                                let (xx, yy) = (x + dx, y + dy);
                                if xx >= 1 && yy >= 1 && xx - 1 < w && yy - 1 < h {
                                    s += ky * kx * field[(yy - 1) * w + xx - 1];
                                } else {
                                    s += ky * kx * field[y * w + x];
                                }
                            }
                        }
                        blurred[y * w + x] = s * norm;
                    }
                }
                field = blurred;
            }
            for (i, f) in field.iter().enumerate() {
                let t = truth.planes[c][i];
                let sigma = rel * t.abs() + abs;
                let mut v = t + sigma * f;
                if fireflies {
                    let (p, spike) = (0.002, 40.0 * sigma);
                    v -= p * spike;
                    if rng.uniform() < p {
                        v += spike;
                    }
                }
                out.planes[c][i] = v;
            }
        }
        out
    }

    struct Setup {
        gauss: RgbImage,
        boxed: RgbImage,
    }

    fn setup() -> &'static Setup {
        static S: std::sync::OnceLock<Setup> = std::sync::OnceLock::new();
        S.get_or_init(|| Setup { gauss: expected(Recon::Gaussian(0.5)), boxed: expected(Recon::Box) })
    }

    /// Candidate noise: a render of a few hundred spp; reference halves: 4x less noise
    /// (16x the samples), correlated between neighbours.
    fn four(cand: &RgbImage, reference: &RgbImage, rel: f64, seed: u64) -> [RgbImage; 4] {
        let mut rng = Rng(seed);
        [
            noisy(cand, rel, 0.01 * rel, true, false, &mut rng),
            noisy(cand, rel, 0.01 * rel, true, false, &mut rng),
            noisy(reference, rel / 4.0, 0.0025 * rel, true, true, &mut rng),
            noisy(reference, rel / 4.0, 0.0025 * rel, true, true, &mut rng),
        ]
    }

    fn run(cand: &RgbImage, reference: &RgbImage, rel: f64, seed: u64) -> Report {
        let [a, b, c, d] = four(cand, reference, rel, seed);
        compare(&a, &b, &c, &d, &Thresholds::default())
    }

    #[test]
    fn kappa_sees_correlated_noise() {
        let s = setup();
        let mut rng = Rng(7);
        let iid = [0, 1].map(|_| noisy(&s.gauss, 0.1, 0.01, false, false, &mut rng));
        let cor = [0, 1].map(|_| noisy(&s.gauss, 0.1, 0.01, false, true, &mut rng));
        let k_iid = correlation_inflation(&iid[0], &iid[1], 8);
        let k_cor = correlation_inflation(&cor[0], &cor[1], 8);
        println!("kappa iid {k_iid:.2}, correlated {k_cor:.2}");
        assert!(k_iid < 1.3, "{k_iid}");
        // (sum k)^2 / sum k^2 = 256 / 36 = 7.1 for the [1 2 1]^2 kernel, less at block edges.
        assert!(k_cor > 4.0 && k_cor < 9.0, "{k_cor}");
    }

    #[test]
    fn passes_on_independent_renders_of_the_same_image() {
        let s = setup();
        for (trial, rel) in [0.3, 0.15, 0.05, 0.01, 0.001].iter().cycle().take(25).enumerate() {
            let rep = run(&s.gauss, &s.gauss, *rel, 1000 + trial as u64);
            println!("same image, noise {rel}: {rep}");
            assert!(rep.passed(), "false alarm at noise {rel}: {rep}");
        }
    }

    #[test]
    fn fails_on_three_percent_brighter() {
        let s = setup();
        let brighter = s.gauss.map(|v| 1.03 * v);
        for (trial, rel) in [0.15, 0.05, 0.01].into_iter().enumerate() {
            let rep = run(&brighter, &s.gauss, rel, 2000 + trial as u64);
            println!("3% brighter, noise {rel}: {rep}");
            assert!(!rep.passed(), "missed a 3% brightness change at noise {rel}: {rep}");
            assert!(rep.failures.iter().any(|f| f.starts_with("image mean")), "{rep}");
        }
    }

    #[test]
    fn fails_on_box_instead_of_gaussian_filter() {
        let s = setup();
        // A filter change only moves pixels at edges, so it needs the per-pixel noise of the
        // mean of both renders to be below ~5% of the signal (per render ~7%): true of the
        // low-noise scenes made to catch it (filter_*, textures_*, mesh_uv, envmap_direct,
        // direct_delta). At 15% per render it drowns in the noise:
        let rep = run(&s.boxed, &s.gauss, 0.15, 2999);
        println!("box vs gaussian, noise 0.15 (not detectable, for information): {rep}");
        for (trial, rel) in [0.05, 0.03, 0.01].into_iter().enumerate() {
            let rep = run(&s.boxed, &s.gauss, rel, 3000 + trial as u64);
            println!("box vs gaussian, noise {rel}: {rep}");
            assert!(!rep.passed(), "missed box vs gaussian at noise {rel}: {rep}");
            assert!(rep.failures.iter().any(|f| f.starts_with("MSE")), "{rep}");
        }
        // And the other way round: a wider gaussian than the reference's.
        let wide = expected(Recon::Gaussian(1.0));
        let rep = run(&wide, &s.gauss, 0.07, 3100);
        println!("gaussian 1.0 vs 0.5, noise 0.07: {rep}");
        assert!(!rep.passed(), "{rep}");
    }

    #[test]
    fn sees_the_exact_gaussian_instead_of_mitsubas_table_only_at_low_noise() {
        // Mitsuba 3.9.1 splats with a 31-step tabulated gaussian; the exact curve differs from
        // it by a few percent of an edge's contrast, near edges only. At the suite's noise
        // levels that is within the MSE test's 1.6x (it shows as ratios of 1.1-1.3); only
        // nearly noise-free images fail on it.
        let s = setup();
        let table = expected(Recon::GaussianTable(0.5));
        for (rel, seed) in [(0.05, 6000), (0.01, 6001)] {
            let rep = run(&s.gauss, &table, rel, seed);
            println!("exact vs tabulated gaussian, noise {rel}: {rep}");
        }
        let rep = run(&s.gauss, &table, 0.002, 6002);
        println!("exact vs tabulated gaussian, noise 0.002: {rep}");
        assert!(rep.failures.iter().any(|f| f.starts_with("MSE")), "{rep}");
        let rep = run(&table, &table, 0.002, 6003);
        assert!(rep.passed(), "{rep}");
    }

    #[test]
    fn fails_on_a_local_bias_the_mean_misses() {
        let s = setup();
        // 8% too bright in one 12x12 patch (a mis-oriented texture or a wrong normal, say).
        let mut patched = s.gauss.clone();
        for y in 40..52 {
            for x in 60..72 {
                for c in 0..3 {
                    patched.planes[c][y * W + x] *= 1.08;
                }
            }
        }
        let rep = run(&patched, &s.gauss, 0.05, 4000);
        println!("local 8% patch, noise 0.05: {rep}");
        assert!(rep.failures.iter().any(|f| f.starts_with("block means")), "{rep}");
        assert!(!rep.failures.iter().any(|f| f.starts_with("image mean")), "{rep}");
    }

    #[test]
    fn fails_on_a_one_pixel_shift() {
        let s = setup();
        let mut shifted = s.gauss.clone();
        for y in 0..H {
            for x in 1..W {
                for c in 0..3 {
                    shifted.planes[c][y * W + x] = s.gauss.planes[c][y * W + x - 1];
                }
            }
        }
        let rep = run(&shifted, &s.gauss, 0.05, 5000);
        println!("one-pixel shift, noise 0.05: {rep}");
        assert!(!rep.passed(), "{rep}");
    }
}
