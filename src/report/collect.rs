//! Reading a dataset folder into the report's statistics: per sample, the labels (box, breed,
//! coat, clip, lights, keypoint visibility), the mask's area, the depth of the dog's pixels
//! (from the EXR's `Z` where `mask.Y` >= 0.5) and the composite's colour statistics, inside and
//! outside the mask.

use super::image_stats::{ColourHist, ImageSetStats, image_set_of_one, open_rgb, per_image};
use crate::dataset::files::read_labels;
use crate::dataset::manifest::finished_ids;
use crate::error::{Error, Result};
use crate::placement::prior::BoxPrior;
use rayon::prelude::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Bins of the depth histograms, equal in log depth over [`DEPTH_RANGE`].
pub const DEPTH_BINS: usize = 60;
/// Depths histogrammed, metres (values outside are clamped into the end bins).
pub const DEPTH_RANGE: [f64; 2] = [0.1, 100.0];

/// The bin of depth `z` (metres).
pub fn depth_bin(z: f64) -> usize {
    let [lo, hi] = DEPTH_RANGE;
    let t = (z.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln());
    ((t * DEPTH_BINS as f64) as usize).min(DEPTH_BINS - 1)
}

/// Visibility counts of one keypoint: visible, occluded, outside the frame.
pub type VisCounts = [u64; 3];

/// One sample's figures.
#[derive(Clone, Debug)]
struct Sample {
    width: u32,
    height: u32,
    breed: String,
    coat: String,
    clip: String,
    lighting: String,
    size: f64,
    centre: (f64, f64),
    area: f64,
    mask_area: f64,
    d_root: f64,
    /// Convention -> (names, visibility flags).
    keypoints: Vec<(String, Vec<String>, Vec<u8>)>,
    depth: Vec<u64>,
    colour: ImageSetStats,
    dog: ColourHist,
    background: ColourHist,
}

/// Everything the report shows about a dataset.
#[derive(Clone, Debug, Default)]
pub struct DatasetStats {
    /// Samples read.
    pub count: usize,
    /// Image size of the first sample.
    pub size: (u32, u32),
    /// Box longer side / frame side, per sample (the placement's size measure).
    pub box_sizes: Vec<f64>,
    /// Box area / frame area, per sample.
    pub box_areas: Vec<f64>,
    /// Box centres in fractions of the frame.
    pub centres: Vec<(f64, f64)>,
    /// Mask area (coverage >= 0.5) / frame, per sample.
    pub mask_areas: Vec<f64>,
    /// d_root per sample, metres.
    pub root_depths: Vec<f64>,
    /// Depth of every dog pixel, binned by [`depth_bin`].
    pub pixel_depths: Vec<u64>,
    /// Counts by breed ("free shape" for shapes drawn freely), coat, clip, lighting.
    pub coverage: BTreeMap<&'static str, BTreeMap<String, u64>>,
    /// Convention -> per keypoint (name, counts), in the labels' order.
    pub visibility: Vec<(String, Vec<(String, VisCounts)>)>,
    /// Colour statistics of the composites.
    pub colour: ImageSetStats,
    /// Colours of the pixels inside the mask.
    pub dog_colour: ColourHist,
    /// Colours outside the mask.
    pub background_colour: ColourHist,
    /// The placement prior the dataset was drawn from.
    pub prior: Option<BoxPrior>,
    /// The dataset's settings (its dataset.toml), when it has them.
    pub config: Option<crate::dataset::config::DatasetConfig>,
    /// Ids of the samples read, sorted.
    pub ids: Vec<u64>,
}

fn text(v: &Value) -> String {
    v.as_str().map(str::to_string).unwrap_or_else(|| "?".into())
}

fn read_sample(dir: &Path, id: u64) -> Result<Sample> {
    let lp = crate::dataset::files::labels_path(dir, id);
    let l = read_labels(&lp)?;
    let bad = |what: &str| Error::file(&lp, format!("label file lacks {what}"));
    let (w, h) = (l["width"].as_f64().ok_or_else(|| bad("width"))?, l["height"].as_f64().ok_or_else(|| bad("height"))?);
    let b: Vec<f64> = l["bbox"].as_array().ok_or_else(|| bad("bbox"))?.iter().filter_map(Value::as_f64).collect();
    let [bx, by, bw, bh] = <[f64; 4]>::try_from(b).map_err(|_| bad("a bbox of 4 numbers"))?;
    let file = |key: &str| -> Result<std::path::PathBuf> {
        Ok(dir.join(l["files"][key].as_str().ok_or_else(|| bad(&format!("files.{key}")))?))
    };
    let breed = match l["dog"]["breed"].as_str() {
        Some(b) => b.to_string(),
        None => "free shape".into(),
    };
    let lights = &l["lights"];
    let mut lighting =
        if lights["envmap"].is_null() { "ambient + sun".to_string() } else { "envmap + sun".to_string() };
    if !lights["area"].is_null() {
        lighting += " + area";
    }
    let mut keypoints = Vec::new();
    let mut conventions: Vec<(String, &Value)> = vec![("joints (43)".into(), &l["joints"])];
    if let Some(k) = l["keypoints"].as_object() {
        conventions.extend(k.iter().map(|(n, v)| (n.clone(), v)));
    }
    for (name, list) in conventions {
        let list = list.as_array().ok_or_else(|| bad(&format!("keypoints of {name}")))?;
        let names = list.iter().map(|k| text(&k["name"])).collect();
        let vis = list.iter().map(|k| k["visibility"].as_u64().unwrap_or(0).min(2) as u8).collect();
        keypoints.push((name, names, vis));
    }
    // The composite and its mask.
    let img = open_rgb(&file("image")?)?;
    let mp = file("mask")?;
    let mask = crate::texture::image::open_image(&mp)?.into_luma8();
    if mask.dimensions() != img.dimensions() {
        return Err(Error::file(&mp, "the mask and the image differ in size"));
    }
    let (mut dog, mut background) = (ColourHist::default(), ColourHist::default());
    let mut inside = 0u64;
    for (p, m) in img.pixels().zip(mask.pixels()) {
        if m.0[0] >= crate::dataset::coco::COVERAGE_THRESHOLD {
            dog.add(p.0);
            inside += 1;
        } else {
            background.add(p.0);
        }
    }
    // Every pixel is either the dog's or the background's.
    let mut all = dog.clone();
    all.merge(&background);
    let colour = ImageSetStats { all, per_image: vec![per_image(&img, img.height())] };
    // Depth of the dog's pixels.
    let exr = crate::output::exr::read_exr(&file("aovs")?)?;
    let mut depth = vec![0u64; DEPTH_BINS];
    if let (Some(z), Some(m)) = (exr.channel("Z"), exr.channel("mask.Y")) {
        for (&z, &m) in z.iter().zip(m) {
            if m >= 0.5 && z > 0.0 && z.is_finite() {
                depth[depth_bin(z as f64)] += 1;
            }
        }
    }
    Ok(Sample {
        width: img.width(),
        height: img.height(),
        breed,
        coat: text(&l["dog"]["coat"]),
        clip: text(&l["pose"]["clip"]),
        lighting,
        size: (bw / w).max(bh / h),
        centre: ((bx + bw / 2.0) / w, (by + bh / 2.0) / h),
        area: bw * bh / (w * h),
        mask_area: inside as f64 / (w * h),
        d_root: l["d_root"].as_f64().unwrap_or(0.0),
        keypoints,
        depth,
        colour,
        dog,
        background,
    })
}

/// Reads every finished sample of the dataset in `dir`.
pub fn collect(dir: &Path, progress: bool) -> Result<DatasetStats> {
    if !dir.is_dir() {
        return Err(Error::file(dir, "no such dataset folder"));
    }
    if !dir.join("labels").is_dir() {
        return Err(Error::file(dir, "no labels/ folder: not a dynadog dataset"));
    }
    let ids = finished_ids(dir)?;
    if ids.is_empty() {
        return Err(Error::file(dir, "no samples (labels/*.json) in this folder: not a dynadog dataset?"));
    }
    let cfg_path = dir.join("dataset.toml");
    let config = if cfg_path.is_file() { Some(crate::dataset::config::DatasetConfig::read(&cfg_path)?) } else { None };
    let prior = match config.as_ref().map(|c| &c.placement.prior) {
        Some(Some(p)) => Some(BoxPrior::read(p)?),
        Some(None) => Some(BoxPrior::bundled()),
        None => None,
    };
    let bar = crate::progress::bar(ids.len() as u64, "reading samples", progress);
    let samples: Vec<Sample> = ids
        .par_iter()
        .map(|&id| {
            let s = read_sample(dir, id);
            bar.inc(1);
            s
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let mut st = DatasetStats {
        count: samples.len(),
        size: (samples[0].width, samples[0].height),
        pixel_depths: vec![0; DEPTH_BINS],
        prior,
        config,
        ids,
        ..Default::default()
    };
    for s in &samples {
        st.box_sizes.push(s.size);
        st.box_areas.push(s.area);
        st.centres.push(s.centre);
        st.mask_areas.push(s.mask_area);
        st.root_depths.push(s.d_root);
        for (a, b) in st.pixel_depths.iter_mut().zip(&s.depth) {
            *a += b;
        }
        for (what, v) in [("breed", &s.breed), ("coat", &s.coat), ("clip", &s.clip), ("lighting", &s.lighting)] {
            *st.coverage.entry(what).or_default().entry(v.clone()).or_default() += 1;
        }
        for (conv, names, vis) in &s.keypoints {
            let slot = match st.visibility.iter().position(|(c, _)| c == conv) {
                Some(i) => i,
                None => {
                    st.visibility.push((conv.clone(), names.iter().map(|n| (n.clone(), [0; 3])).collect()));
                    st.visibility.len() - 1
                }
            };
            for (k, &v) in vis.iter().enumerate() {
                if let Some((_, c)) = st.visibility[slot].1.get_mut(k) {
                    // COCO flags 2 visible, 1 occluded, 0 outside -> counts in that order.
                    c[2 - v as usize] += 1;
                }
            }
        }
        st.colour.merge(&s.colour);
        st.dog_colour.merge(&s.dog);
        st.background_colour.merge(&s.background);
    }
    Ok(st)
}

/// Statistics of real photos under `dir` (any folder of JPEG/PNG, or a SUN397 root), at most
/// `max` of them taken evenly through the sorted list, each resized to `height` rows for the
/// per-image figures. Returns the statistics, the photos used and how many were found.
pub fn real_photos(
    dir: &Path,
    max: usize,
    height: u32,
    progress: bool,
) -> Result<(ImageSetStats, Vec<std::path::PathBuf>, usize)> {
    let set = crate::composite::background::BackgroundSet::open(dir, None, None)?;
    let n = set.files.len();
    let take = max.min(n).max(1);
    let picked: Vec<std::path::PathBuf> = (0..take).filter_map(|i| set.path(i * n / take)).collect();
    let bar = crate::progress::bar(picked.len() as u64, "reading photos", progress);
    let parts: Vec<ImageSetStats> = picked
        .par_iter()
        .map(|p| {
            let img = open_rgb(p)?;
            bar.inc(1);
            Ok(image_set_of_one(&img, height))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let mut all = ImageSetStats::default();
    for p in &parts {
        all.merge(p);
    }
    Ok((all, picked, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_bins_are_log_spaced() {
        assert_eq!(depth_bin(0.01), 0);
        assert_eq!(depth_bin(1000.0), DEPTH_BINS - 1);
        // 1 m is a third of the way from 0.1 m to 100 m in log space.
        assert_eq!(depth_bin(1.0001), DEPTH_BINS / 3);
    }
}
