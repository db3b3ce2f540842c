//! The paper's segmentation evaluation (DynaDog+T section 4): heatmaps from a segmentation model
//! ([`heatmap`]) are binarised per image by iterative histogram thresholding started from 0.7
//! ([`threshold`]), compared with ground-truth masks, Oxford-IIIT Pet trimaps or COCO /
//! StanfordExtra RLE ([`ground_truth`]), and scored by IoU, Dice, F2 and pixel accuracy
//! ([`metrics`]); [`run`] matches the files by stem and writes the table, JSON and CSV.

pub mod ground_truth;
pub mod heatmap;
pub mod metrics;
pub mod run;
pub mod threshold;
