//! Discrete and piecewise-constant distributions: picking triangles by area, emitters by
//! weight, and envmap texels by luminance.

use glam::Vec2;

/// A discrete distribution over `n` items with non-negative weights.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    /// Normalised cumulative sums; `cdf[0] = 0`, `cdf[n] = 1`.
    cdf: Vec<f32>,
    /// The (unnormalised) sum of all weights.
    total: f64,
}

impl Distribution1D {
    /// Builds the distribution; all-zero (or empty) weights give a uniform one so that sampling
    /// never divides by zero.
    pub fn new(weights: &[f32]) -> Self {
        let n = weights.len().max(1);
        let mut sums = Vec::with_capacity(n + 1);
        sums.push(0.0f64);
        let mut acc = 0.0f64;
        for &w in weights {
            acc += if w.is_finite() && w > 0.0 { w as f64 } else { 0.0 };
            sums.push(acc);
        }
        let total = acc;
        let cdf = if total > 0.0 {
            sums.iter().map(|&s| (s / total) as f32).collect()
        } else {
            (0..=n).map(|i| i as f32 / n as f32).collect()
        };
        Self { cdf, total }
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.cdf.len() - 1
    }

    /// True when the distribution has no items.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sum of the weights it was built from.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Probability of item `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f32 {
        self.cdf[i + 1] - self.cdf[i]
    }

    /// Picks an item for `u` in \[0,1); returns it and `u` rescaled to \[0,1) within the item.
    #[inline]
    pub fn sample_reuse(&self, u: f32) -> (usize, f32) {
        let n = self.len();
        // First index with cdf[i+1] > u.
        let i = self.cdf[1..].partition_point(|&c| c <= u).min(n - 1);
        // Skip zero-probability items that a rounding of the cdf could select.
        let mut i = i;
        while self.pmf(i) <= 0.0 && i + 1 < n {
            i += 1;
        }
        let p = self.pmf(i);
        let r = if p > 0.0 { ((u - self.cdf[i]) / p).clamp(0.0, 1.0 - f32::EPSILON / 2.0) } else { 0.0 };
        (i, r)
    }
}

/// A discrete distribution over the cells of a `width x height` grid (rows are `v`): a row
/// by its total weight, then a cell of the row.
#[derive(Clone, Debug)]
pub struct Distribution2D {
    marginal: Distribution1D,
    conditional: Vec<Distribution1D>,
}

impl Distribution2D {
    /// From row-major weights, `weights[y * width + x]`.
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        assert_eq!(weights.len(), width * height);
        let conditional: Vec<_> = weights.chunks(width).map(Distribution1D::new).collect();
        let row_sums: Vec<f32> = conditional.iter().map(|d| d.total() as f32).collect();
        Self { marginal: Distribution1D::new(&row_sums), conditional }
    }

    /// Picks a cell for `u`: its (column, row) and `u` rescaled to \[0,1)^2 within it.
    #[inline]
    pub fn sample_cell(&self, u: Vec2) -> ((usize, usize), Vec2) {
        let (y, ry) = self.marginal.sample_reuse(u.y);
        let (x, rx) = self.conditional[y].sample_reuse(u.x);
        ((x, y), Vec2::new(rx, ry))
    }
}

/// Inverts the CDF of the linear density on \[0,1\] that runs from `a` at 0 to `b` at 1
/// (both non-negative): x with (a x + (b - a) x^2 / 2) / ((a + b) / 2) = u. Written as
/// u (a + b) / (a + sqrt((1 - u) a^2 + u b^2)), which has no cancellation for a near b.
#[inline]
pub fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    if a + b <= 0.0 {
        return u;
    }
    let x = u * (a + b) / (a + ((1.0 - u) * a * a + u * b * b).sqrt());
    x.min(1.0 - f32::EPSILON / 2.0)
}

/// Bilinear interpolation of corner values `[top-left, top-right, bottom-left, bottom-right]`
/// at (x, y) in \[0,1\]^2 (y down).
#[inline]
pub fn bilinear(c: [f32; 4], x: f32, y: f32) -> f32 {
    (1.0 - y) * ((1.0 - x) * c[0] + x * c[1]) + y * ((1.0 - x) * c[2] + x * c[3])
}

/// Warps `u` in \[0,1\]^2 to a point distributed in proportion to [`bilinear`] with corners
/// `c`: x from the marginal (linear from c0 + c2 to c1 + c3), then y given x.
#[inline]
pub fn sample_bilinear(u: Vec2, c: [f32; 4]) -> Vec2 {
    let x = sample_linear(u.x, c[0] + c[2], c[1] + c[3]);
    let y = sample_linear(u.y, (1.0 - x) * c[0] + x * c[1], (1.0 - x) * c[2] + x * c[3]);
    Vec2::new(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_sampling_follows_weights() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0]);
        assert_eq!(d.pmf(1), 0.0);
        assert!((d.pmf(2) - 0.75).abs() < 1e-6);
        let mut counts = [0usize; 3];
        for k in 0..1000 {
            counts[d.sample_reuse((k as f32 + 0.5) / 1000.0).0] += 1;
        }
        assert_eq!(counts, [250, 0, 750]);
        let (i, r) = d.sample_reuse(0.625);
        assert_eq!(i, 2);
        assert!((r - 0.5).abs() < 1e-5);
    }

    #[test]
    fn bilinear_warp_follows_its_density() {
        // The warp's histogram on a 16 x 16 grid against the density integrated over each
        // bin (midpoint rule on a finer grid), for corners with a zero, and equal corners.
        for c in [[0.0f32, 2.0, 1.0, 5.0], [1.0, 1.0, 1.0, 1.0], [3.0, 0.5, 0.0, 0.0]] {
            let mean = c.iter().sum::<f32>() / 4.0;
            let n = 400_000usize;
            let mut hist = [[0u32; 16]; 16];
            let mut rng = crate::sampler::Sampler::new(17, 0, 0);
            let mut next = || rng.next_1d();
            for _ in 0..n {
                let p = sample_bilinear(Vec2::new(next(), next()), c);
                assert!((0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y), "{p}");
                hist[(p.y * 16.0) as usize][(p.x * 16.0) as usize] += 1;
            }
            let mut chi2 = 0.0f64;
            for (j, row) in hist.iter().enumerate() {
                for (i, &count) in row.iter().enumerate() {
                    let mut mass = 0.0f64;
                    for s in 0..8 {
                        for t in 0..8 {
                            let (x, y) = (
                                (i as f32 + (s as f32 + 0.5) / 8.0) / 16.0,
                                (j as f32 + (t as f32 + 0.5) / 8.0) / 16.0,
                            );
                            mass += (bilinear(c, x, y) / mean) as f64 / (64.0 * 256.0);
                        }
                    }
                    let expect = mass * n as f64;
                    if expect > 0.0 {
                        chi2 += (count as f64 - expect).powi(2) / expect;
                    } else {
                        assert_eq!(count, 0);
                    }
                }
            }
            // 255 degrees of freedom: the 99.9% point is about 330.
            assert!(chi2 < 330.0, "{c:?}: chi2 {chi2}");
        }
        assert_eq!(sample_linear(0.3, 0.0, 0.0), 0.3);
        assert!((sample_linear(0.25, 1.0, 1.0) - 0.25).abs() < 1e-6);
        // Linear from 0 to 1: CDF x^2, so u = 0.25 lands at 0.5.
        assert!((sample_linear(0.25, 0.0, 1.0) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn zero_weights_become_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!(d.pmf(0), 0.5);
    }

    #[test]
    fn cells_are_picked_in_proportion_to_their_weights() {
        let w = [1.0, 2.0, 3.0, 4.0, 0.0, 6.0];
        let d = Distribution2D::new(&w, 3, 2);
        // A stratified sweep of u: each cell's share within a fraction of a percent.
        let (nx, ny) = (300, 200);
        let mut counts = [0usize; 6];
        for j in 0..ny {
            for i in 0..nx {
                let u = Vec2::new((i as f32 + 0.5) / nx as f32, (j as f32 + 0.5) / ny as f32);
                let ((x, y), r) = d.sample_cell(u);
                assert!((0.0..1.0).contains(&r.x) && (0.0..1.0).contains(&r.y), "{r}");
                counts[y * 3 + x] += 1;
            }
        }
        assert_eq!(counts[4], 0, "a cell of weight 0 was picked");
        for (c, w) in counts.iter().zip(w) {
            assert!((*c as f32 / (nx * ny) as f32 - w / 16.0).abs() < 0.005, "{counts:?}");
        }
    }
}
