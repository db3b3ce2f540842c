//! Reconstruction filters, with Mitsuba 3's definitions, and sampling proportional to them.
//!
//! Mitsuba splats each sample into every pixel the filter reaches and divides by the summed
//! weights. dynadog instead draws each pixel's sample offsets from the filter itself (filter
//! importance sampling): the same expected pixel value, each pixel independent of its
//! neighbours' samples, so tiles need no shared borders and any thread count gives the same
//! image.
//!
//! `<rfilter type="gaussian">`: `stddev` (float, 0.5); radius 4 stddev; the curve is shifted
//! down so it reaches zero at the radius. `<rfilter type="box">`: radius 0.5 (one pixel).

use crate::error::Result;
use crate::math::distribution::Distribution1D;
use crate::scene::node::Node;
use crate::scene::props::Props;
use glam::Vec2;
use std::sync::Arc;

/// A separable pixel reconstruction filter.
#[derive(Clone, Debug)]
pub enum Filter {
    /// Uniform over the pixel.
    Box,
    /// Mitsuba's truncated, shifted gaussian.
    Gaussian {
        /// Standard deviation in pixels.
        stddev: f32,
        /// Tabulated 1D sampling distribution over \[-radius, radius\].
        table: Arc<FilterTable>,
    },
}

impl PartialEq for Filter {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Filter::Box, Filter::Box) => true,
            (Filter::Gaussian { stddev: a, .. }, Filter::Gaussian { stddev: b, .. }) => a == b,
            _ => false,
        }
    }
}

impl Default for Filter {
    fn default() -> Self {
        Filter::gaussian(0.5)
    }
}

/// A 1D filter profile tabulated for sampling: piecewise constant in `n` bins over
/// \[-radius, radius\]; samples carry weight f(x) / pdf(x).
#[derive(Debug)]
pub struct FilterTable {
    radius: f32,
    dist: Distribution1D,
    /// Kept to weight each sample by the exact profile.
    stddev: f32,
}

const TABLE_BINS: usize = 1024;

impl Filter {
    /// Mitsuba's gaussian with the given standard deviation (radius 4 stddev).
    pub fn gaussian(stddev: f32) -> Self {
        let radius = 4.0 * stddev;
        let weights: Vec<f32> = (0..TABLE_BINS)
            .map(|i| {
                // Integral of the profile over the bin by a fine midpoint rule.
                let (a, b) = (
                    -radius + 2.0 * radius * i as f32 / TABLE_BINS as f32,
                    -radius + 2.0 * radius * (i + 1) as f32 / TABLE_BINS as f32,
                );
                (0..8).map(|k| gaussian_profile(a + (b - a) * (k as f32 + 0.5) / 8.0, stddev)).sum::<f32>()
            })
            .collect();
        let table = FilterTable { radius, dist: Distribution1D::new(&weights), stddev };
        Filter::Gaussian { stddev, table: Arc::new(table) }
    }

    /// Reads an `<rfilter>` declaration.
    pub fn from_node(node: &Node) -> Result<Self> {
        let props = Props::new(node);
        let f = match node.plugin.as_str() {
            "box" => Filter::Box,
            "gaussian" => {
                let s = props.float("stddev", 0.5)?;
                if !(s > 0.0 && s <= 16.0) {
                    return Err(props.error(format!("stddev must be in (0, 16], got {s}")));
                }
                Filter::gaussian(s)
            }
            other => return Err(props.error(format!("unknown rfilter plugin \"{other}\" (supported: box, gaussian)"))),
        };
        props.finish()?;
        Ok(f)
    }

    /// The filter's support radius in pixels.
    pub fn radius(&self) -> f32 {
        match self {
            Filter::Box => 0.5,
            Filter::Gaussian { table, .. } => table.radius,
        }
    }

    /// The 2D filter value at offset `d` from the pixel centre.
    pub fn eval(&self, d: Vec2) -> f32 {
        match self {
            Filter::Box => {
                if d.x.abs() <= 0.5 && d.y.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Filter::Gaussian { stddev, .. } => gaussian_profile(d.x, *stddev) * gaussian_profile(d.y, *stddev),
        }
    }

    /// Draws an offset from the pixel centre, roughly in proportion to the filter, for `u` in
    /// \[0,1)^2; returns it with its weight f(d) / pdf(d) (constant for an exact sampler).
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        self.sample_within(u, Vec2::splat(f32::NEG_INFINITY), Vec2::splat(f32::INFINITY))
    }

    /// Like [`Self::sample`], restricted to offsets in the box \[`lo`, `hi`\]. The weights of
    /// one pixel's samples share a common factor, which the per-pixel normalisation cancels.
    ///
    /// The film is only sampled inside the image (Mitsuba's `sample_border = false`), so a
    /// pixel near the border averages over the part of its filter that lies in the image.
    #[inline]
    pub fn sample_within(&self, u: Vec2, lo: Vec2, hi: Vec2) -> (Vec2, f32) {
        match self {
            Filter::Box => (u - Vec2::splat(0.5), 1.0),
            Filter::Gaussian { table, .. } => {
                let (x, wx) = table.sample_within(u.x, lo.x, hi.x);
                let (y, wy) = table.sample_within(u.y, lo.y, hi.y);
                (Vec2::new(x, y), wx * wy)
            }
        }
    }
}

impl FilterTable {
    #[inline]
    #[cfg(test)]
    fn sample(&self, u: f32) -> (f32, f32) {
        self.sample_within(u, f32::NEG_INFINITY, f32::INFINITY)
    }

    /// Samples the profile restricted to \[lo, hi\] by remapping `u` into that part of the CDF.
    #[inline]
    fn sample_within(&self, u: f32, lo: f32, hi: f32) -> (f32, f32) {
        let to_t = |x: f32| ((x + self.radius) / (2.0 * self.radius)).clamp(0.0, 1.0);
        let u = if lo <= -self.radius && hi >= self.radius {
            u
        } else {
            let (c0, c1) = (self.dist.cdf_at(to_t(lo)), self.dist.cdf_at(to_t(hi)));
            (c0 + u * (c1 - c0)).min(c1)
        };
        let (i, r) = self.dist.sample_reuse(u);
        let bin = 2.0 * self.radius / TABLE_BINS as f32;
        let x = -self.radius + (i as f32 + r) * bin;
        let pdf = self.dist.pmf(i) / bin;
        (x, gaussian_profile(x, self.stddev) / pdf)
    }
}

/// Mitsuba's 1D gaussian: exp(-x^2 / 2s^2) minus its value at the radius 4s, clamped at 0.
#[inline]
pub fn gaussian_profile(x: f32, stddev: f32) -> f32 {
    let alpha = -1.0 / (2.0 * stddev * stddev);
    let r = 4.0 * stddev;
    ((alpha * x * x).exp() - (alpha * r * r).exp()).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_sampling_weights_estimate_the_filter_integral() {
        // E[f/pdf] over samples = integral of f; the weights must be nearly constant too.
        let f = Filter::gaussian(0.5);
        let n = 4096;
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        for i in 0..n {
            let u = (i as f32 + 0.5) / n as f32;
            let (x, w) = match &f {
                Filter::Gaussian { table, .. } => table.sample(u),
                _ => unreachable!(),
            };
            assert!(x.abs() <= 2.0);
            sum += w as f64;
            sum2 += (w as f64) * (w as f64);
        }
        let integral: f64 = (0..200_000)
            .map(|k| gaussian_profile(-2.0 + 4.0 * (k as f32 + 0.5) / 200_000.0, 0.5) as f64 * 4.0 / 200_000.0)
            .sum();
        let mean = sum / n as f64;
        assert!((mean - integral).abs() < 1e-3 * integral, "{mean} vs {integral}");
        // Near-exact sampling: the weights hardly vary, so the filter adds almost no noise.
        let cv = (sum2 / n as f64 - mean * mean).max(0.0).sqrt() / mean;
        assert!(cv < 0.05, "weights vary too much: cv {cv}");
    }

    #[test]
    fn restricted_sampling_stays_in_range() {
        let f = Filter::gaussian(0.5);
        for k in 0..1000 {
            let u = Vec2::new((k as f32 + 0.5) / 1000.0, ((k * 7 % 1000) as f32 + 0.5) / 1000.0);
            let (d, w) = f.sample_within(u, Vec2::new(-0.5, -2.0), Vec2::new(2.0, 0.7));
            assert!(d.x >= -0.5 - 1e-3 && d.y <= 0.7 + 1e-3 && w > 0.0, "{d}");
        }
    }

    #[test]
    fn box_stays_in_pixel() {
        let (d, w) = Filter::Box.sample(Vec2::new(0.99, 0.0));
        assert!(d.x < 0.5 && d.y >= -0.5 && w == 1.0);
    }
}
