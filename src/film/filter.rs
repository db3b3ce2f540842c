//! Reconstruction filters, with Mitsuba 3's definitions.
//!
//! Each sample is splatted into every pixel whose centre lies within the filter radius, with
//! weight f(dx) f(dy), and each pixel is normalised by its summed weight, as Mitsuba's film
//! does. Sharing samples between neighbouring pixels this way lowers each pixel's variance
//! (by about 3x for the default gaussian) at the same samples per pixel.
//!
//! Parameters of `gaussian`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `stddev` | float | 0.5 | The standard deviation in pixels, in (0, 4]; the radius is 4 `stddev`. |
//!
//! The gaussian is shifted down so it reaches zero at the radius, and, as in Mitsuba, evaluated
//! from a table of 32 values at `radius * i / 31` (a staircase, which is what Mitsuba actually
//! splats with).
//!
//! Parameters of `box`: none.
//!
//! With the box each sample counts only in the pixel it falls in.

use crate::error::Result;
use crate::math::rounding::{ceil_i64, floor_i64};
use crate::params::node::Node;
use crate::params::props::Props;
use wide::f32x4;

/// Entries of Mitsuba's filter lookup table (`MI_FILTER_RESOLUTION + 1`).
const TABLE: usize = 32;
/// The table's storage: its entries, then zeros up to a power of two, so that an index masked
/// with `TABLE_SLOTS - 1` needs no bounds check.
const TABLE_SLOTS: usize = 64;

/// The most pixels along one axis a sample can reach (radius 16 at the largest stddev, 4).
pub const FOOTPRINT: usize = 34;
/// [`FOOTPRINT`] rounded up to whole groups of 4 taps.
const TAP_SLOTS: usize = FOOTPRINT.div_ceil(4) * 4;

/// The pixels along one axis that one sample is splatted into: `first`, `first + 1`, ... with
/// `weights[..len]`. Taps at the ends may have weight 0 (adding them changes no sum), so that
/// a gaussian's tap count is the same for nearly every sample and the splat loops predict well.
#[derive(Clone, Copy, Debug)]
pub struct Taps {
    /// The first pixel reached.
    pub first: i64,
    /// How many pixels are reached.
    pub len: usize,
    /// Their weights (`weights[..len]`; the rest is scratch).
    pub weights: [f32; TAP_SLOTS],
}

impl Default for Taps {
    fn default() -> Self {
        Self { first: 0, len: 0, weights: [0.0; TAP_SLOTS] }
    }
}

impl Taps {
    /// The taps restricted to pixels in `lo..hi`: the first such pixel and the weights.
    #[inline]
    pub fn clipped(&self, lo: i64, hi: i64) -> (i64, &[f32]) {
        let len = self.len as i64;
        // (max then min: `clamp` would also check its bounds' order, which holds here.)
        let a = (lo - self.first).max(0).min(len);
        let b = (hi - self.first).max(a).min(len);
        (self.first + a, &self.weights[a as usize..b as usize])
    }
}

/// A separable pixel reconstruction filter.
// One per scene: keeping the gaussian's table inline (264 bytes) spares every sample a
// pointer load.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Filter {
    /// Uniform over the pixel.
    Box,
    /// Mitsuba's truncated, shifted gaussian, discretised as Mitsuba does.
    Gaussian {
        /// Standard deviation in pixels.
        stddev: f32,
        /// Profile values at `radius * i / 31`, then a 0 for every offset beyond the table
        /// (index `TABLE` and the padding after it).
        table: [f32; TABLE_SLOTS],
        /// 31 / radius: table index per pixel of offset.
        scale: f32,
    },
}

impl Default for Filter {
    fn default() -> Self {
        Filter::gaussian(0.5)
    }
}

impl Filter {
    /// Mitsuba's gaussian with the given standard deviation (radius 4 stddev).
    pub fn gaussian(stddev: f32) -> Self {
        let r = 4.0 * stddev;
        let mut table = [0.0f32; TABLE_SLOTS];
        for (i, v) in table[..TABLE].iter_mut().enumerate() {
            *v = gaussian_profile(r * i as f32 / (TABLE - 1) as f32, stddev);
        }
        Filter::Gaussian { stddev, table, scale: (TABLE - 1) as f32 / r }
    }

    /// Reads an `<rfilter>` declaration.
    pub fn from_node(node: &Node) -> Result<Self> {
        let props = Props::new(node);
        let f = match node.plugin.as_str() {
            "box" => Filter::Box,
            "gaussian" => {
                let s = props.float("stddev", 0.5)?;
                if !(s > 0.0 && s <= 4.0) {
                    return Err(props.error(format!("stddev must be in (0, 4] pixels, got {s}")));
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
            Filter::Gaussian { stddev, .. } => 4.0 * stddev,
        }
    }

    /// The 1D weight at offset `x` (pixel centre minus sample position).
    #[inline]
    pub fn eval_1d(&self, x: f32) -> f32 {
        match self {
            Filter::Box => {
                if x.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            Filter::Gaussian { table, scale, .. } => table[table_index(x, *scale)],
        }
    }

    /// The pixels (along one axis) a sample at continuous position `pos` contributes to, with
    /// their weights: pixel `i` has its centre at `i + 0.5`. The box filter gives exactly the
    /// pixel the sample lies in; the gaussian every pixel whose centre is within the radius.
    #[inline]
    pub fn taps(&self, pos: f32, out: &mut Taps) {
        match self {
            Filter::Box => {
                out.first = floor_i64(pos);
                out.len = 1;
                out.weights[0] = 1.0;
            }
            Filter::Gaussian { table, scale, .. } => {
                let r = self.radius();
                out.first = ceil_i64(pos - 0.5 - r);
                let last = floor_i64(pos - 0.5 + r);
                out.len = (last - out.first + 1).clamp(0, FOOTPRINT as i64) as usize;
                // Four taps at a time, branch-free (the end taps' weights are often 0, and
                // unpredictable). Lane k's offset, (first + k + 0.5) - pos, rounds exactly
                // as eval_1d's does: pixel indices are far below 2^23.
                let base = f32x4::splat(out.first as f32) + f32x4::from([0.0, 1.0, 2.0, 3.0]);
                let (scale, pos) = (f32x4::splat(*scale), f32x4::splat(pos));
                for c in 0..out.len.div_ceil(4) {
                    let x = (base + f32x4::splat(4.0 * c as f32) + f32x4::splat(0.5)) - pos;
                    // In 0..=TABLE (min returns the bound for a NaN), so the truncation is exact
                    // and the mask changes nothing.
                    let idx = (x.abs() * scale).min(f32x4::splat(TABLE as f32)).fast_trunc_int().to_array();
                    for (w, i) in out.weights[4 * c..4 * c + 4].iter_mut().zip(idx) {
                        *w = table[i as usize & (TABLE_SLOTS - 1)];
                    }
                }
            }
        }
    }
}

/// The gaussian table's entry for offset `x`: offsets beyond the radius (and a NaN) map to the
/// trailing 0.
#[inline]
fn table_index(x: f32, scale: f32) -> usize {
    // `min` returns the bound for a NaN, so the index is always in 0..=TABLE.
    (x.abs() * scale).min(TABLE as f32) as usize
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
    fn gaussian_is_mitsubas_staircase() {
        let f = Filter::gaussian(0.5);
        // Constant within each of the 31 steps of width radius / 31, zero from the radius on.
        let step = 2.0 / 31.0;
        assert_eq!(f.eval_1d(0.0), gaussian_profile(0.0, 0.5));
        assert_eq!(f.eval_1d(0.999 * step), gaussian_profile(0.0, 0.5));
        assert_eq!(f.eval_1d(-1.5 * step), gaussian_profile(step, 0.5));
        assert_eq!(f.eval_1d(2.0), 0.0);
        assert!(f.eval_1d(1.99) > 0.0);
    }

    #[test]
    fn taps_cover_the_pixels_within_the_radius() {
        let f = Filter::gaussian(0.5);
        let mut t = Taps::default();
        // A sample at 10.3 reaches the centres 8.5 .. 11.5 (distance < 2).
        f.taps(10.3, &mut t);
        assert_eq!((t.first, t.len), (8, 4));
        for k in 0..4 {
            assert_eq!(t.weights[k], f.eval_1d((8 + k) as f32 + 0.5 - 10.3));
            assert!(t.weights[k] > 0.0);
        }
        Filter::Box.taps(10.3, &mut t);
        assert_eq!((t.first, t.len, t.weights[0]), (10, 1, 1.0));
        // Clipped to pixels 9..10: the second tap only.
        f.taps(10.3, &mut t);
        let (first, w) = t.clipped(9, 10);
        assert_eq!((first, w), (9, &t.weights[1..2]));
        assert!(t.clipped(20, 30).1.is_empty());
    }

    #[test]
    fn every_pixel_with_weight_is_a_tap() {
        // Against eval_1d over a window, for several widths and many positions.
        for stddev in [0.3, 0.375, 0.5, 1.0, 2.7] {
            let f = Filter::gaussian(stddev);
            let mut t = Taps::default();
            let on_grid = [50.0, 50.5, 50.25, 50.375];
            for pos in (0..2000).map(|i| 50.0 + i as f32 * 0.000_731 * 997.0 % 1.0).chain(on_grid) {
                f.taps(pos, &mut t);
                for p in 20..80i64 {
                    let w = f.eval_1d(p as f32 + 0.5 - pos);
                    let k = p - t.first;
                    let tap = if (0..t.len as i64).contains(&k) { t.weights[k as usize] } else { 0.0 };
                    assert_eq!(tap, w, "stddev {stddev}, pos {pos}, pixel {p}");
                }
            }
        }
    }
}
