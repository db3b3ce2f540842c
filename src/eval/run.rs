//! `dynadog eval`: every prediction matched by stem with its ground truth, binarised, scored;
//! the summary as a terminal table, JSON and a per-image CSV.
//!
//! Nothing is skipped silently: a prediction without ground truth, or (for a folder of ground
//! truth) an image without a prediction, stops the evaluation with a list of them unless
//! `allow_unmatched` is set, and then they are listed in the report. Files of other types in
//! the prediction folder are listed too.

use super::ground_truth::{GroundTruth, GtOptions, files_by_stem};
use super::heatmap::{EXTENSIONS, read_heatmap};
use super::metrics::{Confusion, Scores};
use super::threshold::{Binarize, Threshold, binarize};
use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// What to evaluate and how.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// Folder of heatmaps.
    pub pred: PathBuf,
    /// Folder of masks/trimaps, or a COCO / StanfordExtra JSON file.
    pub gt: PathBuf,
    /// How ground-truth PNGs are read.
    pub gt_opts: GtOptions,
    /// How heatmaps become masks.
    pub binarize: Binarize,
    /// Evaluate the matched images even when some files have no partner.
    pub allow_unmatched: bool,
    /// Show a progress bar.
    pub progress: bool,
}

/// The result for one image.
#[derive(Clone, Debug, Serialize)]
pub struct ImageResult {
    /// The image's stem.
    pub stem: String,
    /// The threshold used.
    pub threshold: Threshold,
    /// Pixel counts.
    pub confusion: Confusion,
    /// Scores.
    pub scores: Scores,
}

/// The evaluation of a set.
#[derive(Clone, Debug)]
pub struct EvalReport {
    /// Per image, by stem.
    pub images: Vec<ImageResult>,
    /// Mean of the per-image scores.
    pub mean: Scores,
    /// Scores of the summed counts.
    pub pooled: Scores,
    /// Predictions without ground truth.
    pub unmatched_predictions: Vec<String>,
    /// Ground-truth images without a prediction (for a folder of ground truth).
    pub missing_predictions: Vec<String>,
    /// Images of a ground-truth JSON that were not predicted (not an error: such files cover
    /// whole datasets).
    pub not_predicted: usize,
    /// Files in the prediction folder that are not heatmaps.
    pub ignored_files: Vec<PathBuf>,
    /// The options.
    pub opts: EvalOptions,
}

fn list(names: &[String]) -> String {
    const SHOWN: usize = 5;
    let mut s = names.iter().take(SHOWN).map(|n| format!("\"{n}\"")).collect::<Vec<_>>().join(", ");
    if names.len() > SHOWN {
        s += &format!(" and {} more", names.len() - SHOWN);
    }
    s
}

/// Runs the evaluation.
pub fn evaluate(opts: &EvalOptions) -> Result<EvalReport> {
    if !opts.pred.is_dir() {
        return Err(Error::file(&opts.pred, "not a folder of predictions"));
    }
    let (preds, ignored_files) = files_by_stem(&opts.pred, &EXTENSIONS)?;
    if preds.is_empty() {
        return Err(Error::file(&opts.pred, "no predictions (PNG, JPEG, EXR or NPY) in this folder"));
    }
    let gt = GroundTruth::open(&opts.gt, opts.gt_opts)?;
    let gt_stems = gt.stems();
    let gt_set: std::collections::BTreeSet<&String> = gt_stems.iter().collect();
    let unmatched_predictions: Vec<String> = preds.keys().filter(|s| !gt_set.contains(s)).cloned().collect();
    let absent: Vec<String> = gt_stems.iter().filter(|s| !preds.contains_key(*s)).cloned().collect();
    let (missing_predictions, not_predicted) = if gt.is_folder() { (absent, 0) } else { (Vec::new(), absent.len()) };
    if !opts.allow_unmatched {
        if !unmatched_predictions.is_empty() {
            return Err(Error::file(
                gt.source(),
                format!(
                    "no ground truth for {} of the predictions: {} (--allow-unmatched evaluates the rest)",
                    unmatched_predictions.len(),
                    list(&unmatched_predictions)
                ),
            ));
        }
        if !missing_predictions.is_empty() {
            return Err(Error::file(
                &opts.pred,
                format!(
                    "no prediction for {} of the ground-truth images: {} (--allow-unmatched evaluates the rest)",
                    missing_predictions.len(),
                    list(&missing_predictions)
                ),
            ));
        }
    }
    let pairs: Vec<(&String, &PathBuf)> = preds.iter().filter(|(s, _)| gt_set.contains(s)).collect();
    if pairs.is_empty() {
        return Err(Error::file(&opts.pred, "no prediction has a ground-truth image of the same name"));
    }
    let bar = crate::progress::bar(pairs.len() as u64, "evaluating", opts.progress);
    let images = pairs
        .par_iter()
        .map(|(stem, path)| {
            let r = evaluate_one(stem, path, &gt, opts.binarize);
            bar.inc(1);
            r
        })
        .collect::<Result<Vec<_>>>()?;
    bar.finish_and_clear();
    let mean = Scores::mean(&images.iter().map(|r| r.scores).collect::<Vec<_>>());
    let pooled = images.iter().fold(Confusion::default(), |c, r| c.add(&r.confusion)).scores();
    Ok(EvalReport {
        images,
        mean,
        pooled,
        unmatched_predictions,
        missing_predictions,
        not_predicted,
        ignored_files,
        opts: opts.clone(),
    })
}

fn evaluate_one(stem: &str, path: &Path, gt: &GroundTruth, how: Binarize) -> Result<ImageResult> {
    let heat = read_heatmap(path)?;
    let truth = gt.load(stem)?;
    if (heat.width, heat.height) != (truth.width, truth.height) {
        return Err(Error::file(
            path,
            format!(
                "prediction is {} x {} but its ground truth {} is {} x {}: predict at the image's size",
                heat.width,
                heat.height,
                gt.file_of(stem).display(),
                truth.width,
                truth.height
            ),
        ));
    }
    let threshold = how.threshold(&heat.values);
    let confusion = Confusion::count(&binarize(&heat.values, threshold.t), &truth.truth);
    Ok(ImageResult { stem: stem.to_string(), threshold, confusion, scores: confusion.scores() })
}

impl EvalReport {
    fn binarize_text(&self) -> String {
        match self.opts.binarize {
            Binarize::Isodata { initial } => format!("iterative intermeans (ISODATA) from {initial}"),
            Binarize::Fixed { threshold } => format!("fixed threshold {threshold}"),
        }
    }

    /// The summary table for the terminal.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let ts: Vec<f32> = self.images.iter().map(|r| r.threshold.t).collect();
        let (lo, hi) = ts.iter().fold((f32::MAX, f32::MIN), |(a, b), &t| (a.min(t), b.max(t)));
        let mut sorted = ts.clone();
        sorted.sort_by(f32::total_cmp);
        s += &format!(
            "{} images; {}; thresholds median {:.3}, range {:.3} .. {:.3}\n",
            self.images.len(),
            self.binarize_text(),
            sorted[sorted.len() / 2],
            lo,
            hi
        );
        s += "            IoU     Dice(F1)  F2      Acc\n";
        for (name, sc) in [("mean", self.mean), ("pooled", self.pooled)] {
            s += &format!("{name:<10}  {:.4}  {:.4}    {:.4}  {:.4}\n", sc.iou, sc.dice, sc.f2, sc.accuracy);
        }
        s += "(mean: of the per-image scores; pooled: of the pixel counts summed over the set. The paper's\n\"Dice/F2\" column is F2 = F-beta with beta = 2; Dice is F1.)\n";
        let unconverged = self.images.iter().filter(|r| !r.threshold.converged).count();
        if unconverged > 0 {
            s += &format!("warning: the threshold did not settle on {unconverged} images\n");
        }
        if !self.unmatched_predictions.is_empty() {
            s += &format!(
                "left out: {} predictions without ground truth: {}\n",
                self.unmatched_predictions.len(),
                list(&self.unmatched_predictions)
            );
        }
        if !self.missing_predictions.is_empty() {
            s += &format!(
                "left out: {} ground-truth images without a prediction: {}\n",
                self.missing_predictions.len(),
                list(&self.missing_predictions)
            );
        }
        if self.not_predicted > 0 {
            s += &format!("({} images of the annotation file were not predicted)\n", self.not_predicted);
        }
        if !self.ignored_files.is_empty() {
            let names: Vec<String> =
                self.ignored_files.iter().map(|p| p.file_name().unwrap_or_default().to_string_lossy().into()).collect();
            s += &format!("ignored: {} files that are not heatmaps: {}\n", names.len(), list(&names));
        }
        s
    }

    /// Everything as JSON.
    pub fn to_json(&self) -> Value {
        json!({
            "predictions": self.opts.pred.display().to_string(),
            "ground_truth": self.opts.gt.display().to_string(),
            "binarize": self.opts.binarize,
            "trimap_border": self.opts.gt_opts.border,
            "images": self.images.len(),
            "mean": self.mean,
            "pooled": self.pooled,
            "f2_note": "f2 is F-beta with beta = 2; dice is F1",
            "unmatched_predictions": self.unmatched_predictions,
            "missing_predictions": self.missing_predictions,
            "not_predicted": self.not_predicted,
            "ignored_files": self.ignored_files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "per_image": self.images,
        })
    }

    /// One row per image.
    pub fn csv(&self) -> String {
        let mut s = String::from("stem,threshold,iterations,converged,tp,fp,fn,tn,iou,dice,f2,accuracy\n");
        for r in &self.images {
            let c = &r.confusion;
            let stem = if r.stem.contains([',', '"', '\n']) {
                format!("\"{}\"", r.stem.replace('"', "\"\""))
            } else {
                r.stem.clone()
            };
            s += &format!(
                "{stem},{},{},{},{},{},{},{},{},{},{},{}\n",
                r.threshold.t,
                r.threshold.iterations,
                r.threshold.converged,
                c.tp,
                c.fp,
                c.fn_,
                c.tn,
                r.scores.iou,
                r.scores.dice,
                r.scores.f2,
                r.scores.accuracy
            );
        }
        s
    }
}
