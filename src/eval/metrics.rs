//! Scores of a binary prediction against ground truth, from the confusion counts.
//!
//! - IoU = TP / (TP + FP + FN)
//! - Dice = F1 = 2 TP / (2 TP + FP + FN)
//! - F2 = F-beta with beta = 2 = 5 TP / (5 TP + 4 FN + FP), which weighs recall four times
//!   as much as precision. The paper's tables say "Dice/F2" in the text and "F2" in the
//!   headers, so both are reported.
//! - pixel accuracy = (TP + TN) / (TP + FP + FN + TN)
//!
//! When neither the prediction nor the ground truth has a foreground pixel, IoU, Dice and F2
//! are 0/0; they are taken as 1 (the prediction is exactly right), as is accuracy for an image
//! with no counted pixel (all of it ignored trimap border).
//!
//! A set of images is summarised two ways: the mean of the per-image scores (each image counts
//! the same) and the pooled scores of the summed counts (each pixel counts the same).

use serde::Serialize;

/// Pixel counts of one comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Confusion {
    /// Predicted foreground, truly foreground.
    pub tp: u64,
    /// Predicted foreground, truly background.
    pub fp: u64,
    /// Predicted background, truly foreground.
    #[serde(rename = "fn")]
    pub fn_: u64,
    /// Predicted background, truly background.
    pub tn: u64,
}

/// Ground truth of one pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Truth {
    /// Not the object.
    Background,
    /// The object.
    Object,
    /// Not counted (a trimap's border, when it is ignored).
    Ignore,
}

impl Confusion {
    /// Counts over pixels in step: `pred[i]` is foreground, `truth[i]` the ground truth.
    pub fn count(pred: &[bool], truth: &[Truth]) -> Confusion {
        debug_assert_eq!(pred.len(), truth.len());
        let mut c = Confusion::default();
        for (&p, &t) in pred.iter().zip(truth) {
            match (p, t) {
                (_, Truth::Ignore) => {}
                (true, Truth::Object) => c.tp += 1,
                (true, Truth::Background) => c.fp += 1,
                (false, Truth::Object) => c.fn_ += 1,
                (false, Truth::Background) => c.tn += 1,
            }
        }
        c
    }

    /// Counted pixels.
    pub fn total(&self) -> u64 {
        self.tp + self.fp + self.fn_ + self.tn
    }

    /// The sum of two sets of counts.
    pub fn add(&self, o: &Confusion) -> Confusion {
        Confusion { tp: self.tp + o.tp, fp: self.fp + o.fp, fn_: self.fn_ + o.fn_, tn: self.tn + o.tn }
    }

    /// F-beta: (1 + b^2) TP / ((1 + b^2) TP + b^2 FN + FP); 1 when there is no foreground.
    pub fn f_beta(&self, beta: f64) -> f64 {
        let b2 = beta * beta;
        let (tp, fp, fn_) = (self.tp as f64, self.fp as f64, self.fn_ as f64);
        let den = (1.0 + b2) * tp + b2 * fn_ + fp;
        if den == 0.0 { 1.0 } else { (1.0 + b2) * tp / den }
    }

    /// The four scores.
    pub fn scores(&self) -> Scores {
        let (tp, fp, fn_) = (self.tp as f64, self.fp as f64, self.fn_ as f64);
        let union = tp + fp + fn_;
        let n = self.total() as f64;
        Scores {
            iou: if union == 0.0 { 1.0 } else { tp / union },
            dice: self.f_beta(1.0),
            f2: self.f_beta(2.0),
            accuracy: if n == 0.0 { 1.0 } else { (self.tp + self.tn) as f64 / n },
        }
    }
}

/// The scores of one image or a set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Scores {
    /// Intersection over union.
    pub iou: f64,
    /// Dice coefficient = F1.
    pub dice: f64,
    /// F-beta with beta = 2.
    pub f2: f64,
    /// Pixel accuracy.
    pub accuracy: f64,
}

impl Scores {
    /// The mean of per-image scores (zeros for no images).
    pub fn mean(all: &[Scores]) -> Scores {
        if all.is_empty() {
            return Scores::default();
        }
        let n = all.len() as f64;
        let sum = |f: fn(&Scores) -> f64| all.iter().map(f).sum::<f64>() / n;
        Scores { iou: sum(|s| s.iou), dice: sum(|s| s.dice), f2: sum(|s| s.f2), accuracy: sum(|s| s.accuracy) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Truth::{Background as B, Ignore as I, Object as O};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn known_overlap() {
        // 4 predicted, 5 true, 3 shared, 10 pixels: TP 3, FP 1, FN 2, TN 4.
        let pred = [true, true, true, true, false, false, false, false, false, false];
        let truth = [O, O, O, B, O, O, B, B, B, B];
        let c = Confusion::count(&pred, &truth);
        assert_eq!(c, Confusion { tp: 3, fp: 1, fn_: 2, tn: 4 });
        let s = c.scores();
        assert!(close(s.iou, 3.0 / 6.0));
        assert!(close(s.dice, 6.0 / 9.0));
        assert!(close(s.f2, 15.0 / (15.0 + 8.0 + 1.0)));
        assert!(close(s.accuracy, 0.7));
    }

    #[test]
    fn empty_and_full_cases() {
        // Empty prediction of a dog: everything 0 but accuracy.
        let s = Confusion::count(&[false; 4], &[O, O, B, B]).scores();
        assert_eq!((s.iou, s.dice, s.f2, s.accuracy), (0.0, 0.0, 0.0, 0.5));
        // A prediction where there is no dog.
        let s = Confusion::count(&[true, false, false, false], &[B; 4]).scores();
        assert_eq!((s.iou, s.dice, s.f2, s.accuracy), (0.0, 0.0, 0.0, 0.75));
        // Both empty: right everywhere.
        let s = Confusion::count(&[false; 4], &[B; 4]).scores();
        assert_eq!((s.iou, s.dice, s.f2, s.accuracy), (1.0, 1.0, 1.0, 1.0));
        // All ones against a half mask.
        let s = Confusion::count(&[true; 4], &[O, O, B, B]).scores();
        assert!(close(s.iou, 0.5) && close(s.dice, 2.0 / 3.0) && close(s.f2, 10.0 / 12.0) && close(s.accuracy, 0.5));
        // All ones against all ones.
        assert_eq!(Confusion::count(&[true; 3], &[O; 3]).scores().iou, 1.0);
    }

    #[test]
    fn ignored_pixels_count_nowhere() {
        let c = Confusion::count(&[true, false, true, false], &[I, I, O, B]);
        assert_eq!(c, Confusion { tp: 1, fp: 0, fn_: 0, tn: 1 });
        assert_eq!(Confusion::count(&[true], &[I]).scores().accuracy, 1.0);
    }

    #[test]
    fn f2_weighs_recall() {
        // Same errors, once as misses and once as false alarms: F2 punishes the misses more.
        let misses = Confusion { tp: 8, fp: 0, fn_: 2, tn: 0 };
        let alarms = Confusion { tp: 8, fp: 2, fn_: 0, tn: 0 };
        assert_eq!(misses.scores().dice, alarms.scores().dice);
        assert!(misses.scores().f2 < alarms.scores().f2);
    }

    #[test]
    fn mean_and_pooled_differ_as_they_should() {
        let small = Confusion { tp: 1, fp: 1, fn_: 0, tn: 98 };
        let big = Confusion { tp: 90, fp: 0, fn_: 10, tn: 0 };
        let mean = Scores::mean(&[small.scores(), big.scores()]);
        let pooled = small.add(&big).scores();
        assert!(close(mean.iou, (0.5 + 0.9) / 2.0));
        assert!(close(pooled.iou, 91.0 / 102.0));
    }
}
