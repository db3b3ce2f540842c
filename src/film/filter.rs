//! Reconstruction filters, with Mitsuba 3's definitions.
//!
//! Each sample is splatted into every pixel whose centre lies within the filter radius, with
//! weight f(dx) f(dy), and each pixel is normalised by its summed weight, as Mitsuba's film
//! does. Sharing samples between neighbouring pixels this way lowers each pixel's variance
//! (by about 3x for the default gaussian) at the same samples per pixel.
//!
//! `<rfilter type="gaussian">`: `stddev` (float, 0.5); radius 4 stddev; the curve is shifted
//! down so it reaches zero at the radius, and, as in Mitsuba, evaluated from a table of 32
//! values at `radius * i / 31` (a staircase, which is what Mitsuba actually splats with).
//! `<rfilter type="box">`: each sample counts only in the pixel it falls in.

use crate::error::Result;
use crate::math::rounding::{ceil_i64, floor_i64};
use crate::scene::node::Node;
use crate::scene::props::Props;

/// Entries of Mitsuba's filter lookup table (`MI_FILTER_RESOLUTION + 1`).
const TABLE: usize = 32;

/// The most pixels along one axis a sample can reach (radius 16 at the largest stddev, 4).
pub const FOOTPRINT: usize = 34;

/// A separable pixel reconstruction filter.
#[derive(Clone, Debug, PartialEq)]
pub enum Filter {
    /// Uniform over the pixel.
    Box,
    /// Mitsuba's truncated, shifted gaussian, discretised as Mitsuba does.
    Gaussian {
        /// Standard deviation in pixels.
        stddev: f32,
        /// Profile values at `radius * i / 31`.
        table: [f32; TABLE],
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
        let mut table = [0.0f32; TABLE];
        for (i, v) in table.iter_mut().enumerate() {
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
            Filter::Gaussian { table, scale, .. } => {
                let i = (x.abs() * scale) as usize;
                if i < TABLE { table[i] } else { 0.0 }
            }
        }
    }

    /// The pixels (along one axis) a sample at continuous position `pos` contributes to, with
    /// their weights: pixel `i` has its centre at `i + 0.5`. The box filter gives exactly the
    /// pixel the sample lies in.
    #[inline]
    pub fn footprint(&self, pos: f32, out: &mut [(i64, f32); FOOTPRINT]) -> usize {
        if let Filter::Box = self {
            out[0] = (floor_i64(pos), 1.0);
            return 1;
        }
        let r = self.radius();
        let lo = ceil_i64(pos - 0.5 - r);
        let hi = floor_i64(pos - 0.5 + r);
        let mut n = 0;
        for i in lo..=hi {
            let w = self.eval_1d(i as f32 + 0.5 - pos);
            if w > 0.0 && n < out.len() {
                out[n] = (i, w);
                n += 1;
            }
        }
        n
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
    fn footprint_covers_the_pixels_within_the_radius() {
        let f = Filter::gaussian(0.5);
        let mut out = [(0i64, 0.0f32); FOOTPRINT];
        // A sample at 10.3 reaches the centres 8.5 .. 11.5 (distance < 2).
        let n = f.footprint(10.3, &mut out);
        let pixels: Vec<i64> = out[..n].iter().map(|p| p.0).collect();
        assert_eq!(pixels, vec![8, 9, 10, 11]);
        let n = Filter::Box.footprint(10.3, &mut out);
        assert_eq!((n, out[0]), (1, (10, 1.0)));
    }
}
