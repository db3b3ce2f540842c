//! `contact_sheet.png`: the first samples of a dataset at half size, each with its silhouette
//! tinted and outlined and its keypoints drawn (green visible, red occluded), so a person can
//! check the labels at a glance.

use super::files::labels_path;
use crate::draw::canvas::{disc, paste_tile};
use crate::draw::text::draw_text;
use crate::error::{Error, Result};
use crate::model::keypoints::Convention;
use std::path::Path;

/// Samples shown at most.
pub const SHEET_SAMPLES: usize = 64;
/// Tiles per row.
const COLUMNS: usize = 8;

/// Writes `out/contact_sheet.png` from the first samples of `ids`.
pub fn write_contact_sheet(out: &Path, ids: &[u64], conv: Convention) -> Result<()> {
    let ids = &ids[..ids.len().min(SHEET_SAMPLES)];
    if ids.is_empty() {
        return Ok(());
    }
    let mut tiles = Vec::new();
    for &id in ids {
        let lp = labels_path(out, id);
        let labels = super::files::read_labels(&lp)?;
        let open = |key: &str| {
            let p = out.join(labels["files"][key].as_str().unwrap_or_default());
            image::open(&p).map_err(|e| Error::file(&p, format!("cannot read: {e}")))
        };
        let img = open("image")?.into_rgb8();
        let mask = open("mask")?.into_luma8();
        let (w, h) = img.dimensions();
        if mask.dimensions() != (w, h) {
            return Err(Error::file(&lp, "image and mask sizes differ"));
        }
        let (tw, th) = (w / 2, h / 2);
        let mut tile = vec![0u8; (tw * th * 3) as usize];
        let m = |x: u32, y: u32| mask.get_pixel(x.min(w - 1), y.min(h - 1)).0[0] as f32 / 255.0;
        for y in 0..th {
            for x in 0..tw {
                // 2x2 box filter of the composite, then the tint where the mask covers.
                let mut c = [0.0f32; 3];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let p = img.get_pixel((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1)).0;
                    for k in 0..3 {
                        c[k] += p[k] as f32 / 4.0;
                    }
                }
                let a = (m(2 * x, 2 * y) + m(2 * x + 1, 2 * y) + m(2 * x, 2 * y + 1) + m(2 * x + 1, 2 * y + 1)) / 4.0;
                let edge = a > 0.05 && a < 0.95;
                let tint = [60.0, 140.0, 255.0];
                for k in 0..3 {
                    let v = if edge { tint[k] } else { c[k] * (1.0 - 0.3 * a) + tint[k] * 0.3 * a };
                    tile[((y * tw + x) * 3 + k as u32) as usize] = v.clamp(0.0, 255.0) as u8;
                }
            }
        }
        if let Some(kps) = labels["keypoints"][conv.name()].as_array() {
            for k in kps {
                let v = k["visibility"].as_u64().unwrap_or(0);
                if v == 0 {
                    continue;
                }
                let (x, y) = (k["pixel"][0].as_f64().unwrap_or(0.0) / 2.0, k["pixel"][1].as_f64().unwrap_or(0.0) / 2.0);
                let colour = if v == 2 { [40, 230, 60] } else { [240, 50, 40] };
                disc(&mut tile, tw, th, x as f32, y as f32, 2.2, colour);
            }
        }
        draw_text(&mut tile, tw, th, 3, 3, &super::sample::file_stem(id), [255, 255, 255]);
        tiles.push((tw, th, tile));
    }
    let (tw, th) = (tiles[0].0, tiles[0].1);
    let cols = COLUMNS.min(tiles.len()) as u32;
    let rows = tiles.len().div_ceil(COLUMNS) as u32;
    let (sw, sh) = (cols * tw, rows * th);
    let mut sheet = vec![255u8; (sw * sh * 3) as usize];
    for (i, (_, _, t)) in tiles.iter().enumerate() {
        let (c, r) = ((i % COLUMNS) as u32, (i / COLUMNS) as u32);
        paste_tile(&mut sheet, sw, t, tw, th, c * tw, r * th);
    }
    crate::output::png::write_rgb8(&sheet, sw, sh, &out.join("contact_sheet.png"))
}
