//! The report's gallery: samples with their labels drawn over, as a person checking a dataset
//! wants to see them. Per sample two pictures: the composite with the silhouette's outline,
//! the box and the keypoints joined by the convention's limbs (green visible, red occluded,
//! outside-the-frame points left out), and the composite under the part segmentation.

use super::image_stats::open_rgb;
use crate::dataset::files::read_labels;
use crate::draw::canvas::{disc, line};
use crate::error::{Error, Result};
use crate::model::keypoints::Convention;
use rayon::prelude::*;
use std::path::Path;

/// One sample of the gallery.
pub struct Tile {
    /// File stem of the sample.
    pub stem: String,
    /// Caption: breed, coat, clip.
    pub caption: String,
    /// JPEG of the composite with outline, box and keypoints.
    pub labels_jpeg: Vec<u8>,
    /// JPEG of the composite under the parts.
    pub parts_jpeg: Vec<u8>,
}

const VISIBLE: [u8; 3] = [40, 230, 60];
const OCCLUDED: [u8; 3] = [240, 50, 40];
const OUTLINE: [u8; 3] = [80, 170, 255];
const BOX: [u8; 3] = [255, 220, 60];

/// JPEG quality of the gallery pictures: small enough to embed dozens in one page.
const QUALITY: u8 = 85;

fn jpeg(rgb: &image::RgbImage, path: &Path) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, QUALITY)
        .encode_image(rgb)
        .map_err(|e| Error::file(path, format!("cannot encode the gallery picture: {e}")))?;
    Ok(out)
}

/// The gallery tiles of samples `ids` of the dataset in `dir`, keypoints of `conv`.
pub fn tiles(dir: &Path, ids: &[u64], conv: Convention) -> Result<Vec<Tile>> {
    ids.par_iter().map(|&id| tile(dir, id, conv)).collect()
}

fn tile(dir: &Path, id: u64, conv: Convention) -> Result<Tile> {
    let lp = crate::dataset::files::labels_path(dir, id);
    let l = read_labels(&lp)?;
    let file = |key: &str| dir.join(l["files"][key].as_str().unwrap_or_default());
    let img = open_rgb(&file("image"))?;
    let (w, h) = img.dimensions();
    let mp = file("mask");
    let mask = crate::texture::image::open_image(&mp)?.into_luma8();
    let parts = open_rgb(&file("parts"))?;
    if mask.dimensions() != (w, h) || parts.dimensions() != (w, h) {
        return Err(Error::file(&lp, "image, mask and parts differ in size"));
    }
    let inside = |x: u32, y: u32| mask.get_pixel(x, y).0[0] >= crate::dataset::coco::COVERAGE_THRESHOLD;
    // Labels: outline where the thresholded mask changes between 4-neighbours.
    let mut lab = img.clone().into_raw();
    for y in 0..h {
        for x in 0..w {
            let here = inside(x, y);
            let edge = (x + 1 < w && inside(x + 1, y) != here) || (y + 1 < h && inside(x, y + 1) != here);
            if edge {
                let i = ((y * w + x) * 3) as usize;
                lab[i..i + 3].copy_from_slice(&OUTLINE);
            }
        }
    }
    let b: Vec<f32> = l["bbox"].as_array().into_iter().flatten().filter_map(|v| v.as_f64()).map(|v| v as f32).collect();
    if let [x, y, bw, bh] = b[..] {
        let c = [[x, y], [x + bw, y], [x + bw, y + bh], [x, y + bh]];
        for k in 0..4 {
            line(&mut lab, w, h, c[k], c[(k + 1) % 4], 1.5, BOX, 0.9);
        }
    }
    let kps = l["keypoints"][conv.name()].as_array().cloned().unwrap_or_default();
    let point = |k: &serde_json::Value| -> ([f32; 2], u64) {
        let px = [k["pixel"][0].as_f64().unwrap_or(0.0) as f32, k["pixel"][1].as_f64().unwrap_or(0.0) as f32];
        (px, k["visibility"].as_u64().unwrap_or(0))
    };
    for [a, b] in conv.limbs() {
        let (Some(ka), Some(kb)) = (kps.get(a), kps.get(b)) else { continue };
        let ((pa, va), (pb, vb)) = (point(ka), point(kb));
        if va > 0 && vb > 0 {
            let colour = if va == 2 && vb == 2 { VISIBLE } else { OCCLUDED };
            line(&mut lab, w, h, pa, pb, 2.0, colour, 0.6);
        }
    }
    for k in &kps {
        let (p, v) = point(k);
        if v > 0 {
            disc(&mut lab, w, h, p[0], p[1], 2.5, if v == 2 { VISIBLE } else { OCCLUDED });
        }
    }
    // Parts: the part colour at 60% over the composite where the dog is.
    let mut par = img.clone().into_raw();
    for (i, p) in parts.pixels().enumerate() {
        if p.0 != [0, 0, 0] {
            for k in 0..3 {
                par[i * 3 + k] = (0.4 * par[i * 3 + k] as f32 + 0.6 * p.0[k] as f32).round() as u8;
            }
        }
    }
    let to_img = |v: Vec<u8>| image::RgbImage::from_raw(w, h, v).expect("buffer of the image's size");
    let caption = format!(
        "{} · {} · {} · {}",
        crate::dataset::sample::file_stem(id),
        l["dog"]["breed"].as_str().unwrap_or("free shape"),
        l["dog"]["coat"].as_str().unwrap_or("?"),
        l["pose"]["clip"].as_str().unwrap_or("?")
    );
    Ok(Tile {
        stem: crate::dataset::sample::file_stem(id),
        caption,
        labels_jpeg: jpeg(&to_img(lab), &lp)?,
        parts_jpeg: jpeg(&to_img(par), &lp)?,
    })
}

/// A small JPEG of a real photo for the report, `height` rows high.
pub fn thumbnail(path: &Path, height: u32) -> Result<Vec<u8>> {
    let img = open_rgb(path)?;
    let w = ((img.width() as f64 * height as f64 / img.height().max(1) as f64).round() as u32).max(1);
    let small = image::imageops::resize(&img, w, height, image::imageops::FilterType::Triangle);
    jpeg(&small, path)
}
