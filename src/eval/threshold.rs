//! Binarising a heatmap. DynaDog+T follows Ranju et al. (2012), "Image segmentation using
//! histogram thresholding": the iterative intermeans scheme (Ridler and Calvard's ISODATA),
//! started from an initial estimate of 0.7 and run on each image separately:
//!
//! 1. T = the initial estimate;
//! 2. split the pixels into G1 = {v > T} and G2 = {v <= T};
//! 3. T' = (mean(G1) + mean(G2)) / 2;
//! 4. repeat from 2 with T = T' until the split no longer changes.
//!
//! The split determines T', so "the split no longer changes" is the exact fixed point (the usual
//! |T' - T| < epsilon test is a float approximation of it). The means are over the pixel values
//! themselves, which for 8- and 16-bit images is the same as over a histogram with one bin per
//! level. When one side of the split is empty (a heatmap entirely above or below T) the mean
//! of that side does not exist and T is kept: the image binarises to all foreground or all
//! background. A pixel is foreground when its value is strictly above the final T, for the
//! fixed threshold too.

use serde::Serialize;

/// How heatmaps become masks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum Binarize {
    /// Iterative intermeans thresholding per image, from this initial estimate.
    Isodata {
        /// The starting threshold (the paper's 0.7).
        initial: f32,
    },
    /// The same threshold for every image.
    Fixed {
        /// Foreground is `value > threshold`.
        threshold: f32,
    },
}

/// The outcome of binarising one image.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Threshold {
    /// The final threshold: foreground is `value > t`.
    pub t: f32,
    /// Updates of T made (0 for a fixed threshold or when one side was empty from the start).
    pub iterations: u32,
    /// False when the iteration stopped at [`MAX_ITERATIONS`] without reaching a fixed point.
    pub converged: bool,
}

/// A bound on the iterations. The intermeans iteration reaches its fixed point in a handful of
/// steps on real heatmaps (each step moves T monotonically towards it); the bound only guards
/// against pathological float inputs.
pub const MAX_ITERATIONS: u32 = 1000;

impl Binarize {
    /// The threshold for `values` (each in \[0, 1\]).
    pub fn threshold(&self, values: &[f32]) -> Threshold {
        match *self {
            Binarize::Fixed { threshold } => Threshold { t: threshold, iterations: 0, converged: true },
            Binarize::Isodata { initial } => isodata(values, initial),
        }
    }
}

/// The iterative intermeans threshold of `values` from `initial` (see the module docs).
pub fn isodata(values: &[f32], initial: f32) -> Threshold {
    let mut t = initial as f64;
    let mut above_prev = usize::MAX;
    for iterations in 0..MAX_ITERATIONS {
        let (mut s_hi, mut n_hi, mut s_lo, mut n_lo) = (0.0f64, 0usize, 0.0f64, 0usize);
        for &v in values {
            if v as f64 > t {
                s_hi += v as f64;
                n_hi += 1;
            } else {
                s_lo += v as f64;
                n_lo += 1;
            }
        }
        if n_hi == 0 || n_lo == 0 || n_hi == above_prev {
            // One side empty (T kept), or the same split as the last step: T is its fixed point.
            return Threshold { t: t as f32, iterations, converged: true };
        }
        above_prev = n_hi;
        t = 0.5 * (s_hi / n_hi as f64 + s_lo / n_lo as f64);
    }
    Threshold { t: t as f32, iterations: MAX_ITERATIONS, converged: false }
}

/// Foreground pixels of `values` at threshold `t`: `value > t`.
pub fn binarize(values: &[f32], t: f32) -> Vec<bool> {
    values.iter().map(|&v| v > t).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_levels_split_halfway() {
        // 0.1 and 0.9 in any proportion: T = 0.5 after one step, then the split repeats.
        let mut v = vec![0.1f32; 30];
        v.extend([0.9f32; 70]);
        let th = isodata(&v, 0.7);
        assert!((th.t - 0.5).abs() < 1e-6, "{th:?}");
        assert_eq!(th.iterations, 1);
        assert!(th.converged);
    }

    #[test]
    fn hand_worked_three_levels() {
        // Values 0.2 x2, 0.6 x1, 0.8 x1 from 0.7: G1 = {0.8}, G2 = {0.2, 0.2, 0.6}:
        // T1 = (0.8 + 1/3) / 2 = 0.5667. Now G1 = {0.6, 0.8} (mean 0.7), G2 = {0.2, 0.2}:
        // T2 = (0.7 + 0.2) / 2 = 0.45. Same split again: stop.
        let v = [0.2f32, 0.2, 0.6, 0.8];
        let th = isodata(&v, 0.7);
        assert!((th.t - 0.45).abs() < 1e-6, "{th:?}");
        assert_eq!(th.iterations, 2);
        assert_eq!(binarize(&v, th.t), vec![false, false, true, true]);
    }

    #[test]
    fn one_sided_heatmaps_keep_the_initial_threshold() {
        let all_high = [0.8f32; 10];
        assert_eq!(isodata(&all_high, 0.7), Threshold { t: 0.7, iterations: 0, converged: true });
        assert!(binarize(&all_high, 0.7).iter().all(|&b| b));
        let zeros = [0.0f32; 10];
        assert_eq!(isodata(&zeros, 0.7).t, 0.7);
        assert!(binarize(&zeros, 0.7).iter().all(|&b| !b));
        assert_eq!(isodata(&[], 0.7).t, 0.7);
    }

    #[test]
    fn the_start_matters_for_mask_rcnn_like_heatmaps() {
        // The paper's supplementary: Mask R-CNN's heatmaps peak near 0.525 and 0.725, so from
        // 0.5 the first split puts everything above T, and T stays at 0.5.
        let mut v = vec![0.525f32; 50];
        v.extend([0.725f32; 50]);
        assert!((isodata(&v, 0.7).t - 0.625).abs() < 1e-6);
        assert_eq!(isodata(&v, 0.5).t, 0.5);
    }

    #[test]
    fn fixed_threshold_is_strict() {
        let b = Binarize::Fixed { threshold: 0.5 };
        let th = b.threshold(&[0.5, 0.51]);
        assert_eq!(binarize(&[0.5, 0.51], th.t), vec![false, true]);
    }
}
