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

/// A piecewise-constant density on \[0,1\]^2 over a `width x height` grid (rows are `v`).
#[derive(Clone, Debug)]
pub struct Distribution2D {
    marginal: Distribution1D,
    conditional: Vec<Distribution1D>,
    width: usize,
    height: usize,
}

impl Distribution2D {
    /// From row-major weights, `weights[y * width + x]`.
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        assert_eq!(weights.len(), width * height);
        let conditional: Vec<_> = weights.chunks(width).map(Distribution1D::new).collect();
        let row_sums: Vec<f32> = conditional.iter().map(|d| d.total() as f32).collect();
        Self { marginal: Distribution1D::new(&row_sums), conditional, width, height }
    }

    /// Samples a point in \[0,1\]^2; returns it and its density (w.r.t. area in \[0,1\]^2).
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (y, ry) = self.marginal.sample_reuse(u.y);
        let (x, rx) = self.conditional[y].sample_reuse(u.x);
        let pdf = self.marginal.pmf(y) * self.conditional[y].pmf(x) * (self.width * self.height) as f32;
        (Vec2::new((x as f32 + rx) / self.width as f32, (y as f32 + ry) / self.height as f32), pdf)
    }

    /// Density of the point `p` in \[0,1\]^2.
    #[inline]
    pub fn pdf(&self, p: Vec2) -> f32 {
        let x = ((p.x * self.width as f32) as usize).min(self.width - 1);
        let y = ((p.y * self.height as f32) as usize).min(self.height - 1);
        self.marginal.pmf(y) * self.conditional[y].pmf(x) * (self.width * self.height) as f32
    }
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
    fn zero_weights_become_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!(d.pmf(0), 0.5);
    }

    #[test]
    fn two_d_pdf_matches_sampling() {
        let w = [1.0, 2.0, 3.0, 4.0, 0.0, 6.0];
        let d = Distribution2D::new(&w, 3, 2);
        let (p, pdf) = d.sample(Vec2::new(0.5, 0.9));
        assert!((d.pdf(p) - pdf).abs() < 1e-5);
        // The density integrates to one over the square.
        let mut s = 0.0;
        for y in 0..2 {
            for x in 0..3 {
                s += d.pdf(Vec2::new((x as f32 + 0.5) / 3.0, (y as f32 + 0.5) / 2.0)) / 6.0;
            }
        }
        assert!((s - 1.0).abs() < 1e-5);
    }
}
