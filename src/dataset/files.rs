//! The dataset's layout on disk and the writing of one sample's files. Every file is written
//! under a temporary name and renamed into place, and the label file goes last: a sample whose
//! `labels/ID.json` exists is complete, which is what resuming relies on.
//!
//! ```text
//! OUT/dataset.toml                 the resolved config
//! OUT/images/ID.png                composite, 8-bit sRGB
//! OUT/masks/ID.png                 silhouette coverage, 8-bit grey (255 = fully covered)
//! OUT/parts/ID.png                 part id + 1 per pixel (0 = background), indexed PNG
//! OUT/aovs/ID.exr                  R G B A Z mask.Y normal.* albedo.* part, before compositing
//! OUT/labels/ID.json               every sampled parameter and every label
//! OUT/manifest.jsonl               one line per finished sample, in id order
//! OUT/coco.json                    COCO keypoints + instance segmentation (RLE)
//! OUT/contact_sheet.png            the first samples with masks and keypoints drawn over
//! ```

use super::sample::{SampleOutput, file_stem};
use crate::error::{Error, Result};
use crate::model::parts::PART_COUNT;
use crate::output::atomic_write;
use std::path::{Path, PathBuf};

/// The resolved config's file name in the output.
pub const CONFIG_FILE: &str = "dataset.toml";

/// The per-sample folders.
pub const FOLDERS: [&str; 5] = ["images", "masks", "parts", "aovs", "labels"];

/// Path of sample `id`'s label file.
pub fn labels_path(out: &Path, id: u64) -> PathBuf {
    out.join("labels").join(format!("{}.json", file_stem(id)))
}

/// Reads a label file.
pub fn read_labels(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
    serde_json::from_str(&text).map_err(|e| Error::line(path, e.line() as u32, format!("not a label file: {e}")))
}

/// Creates the folders of a dataset and removes temporary files an interrupted run left.
pub fn prepare(out: &Path) -> Result<()> {
    for f in FOLDERS {
        let dir = out.join(f);
        std::fs::create_dir_all(&dir).map_err(|e| Error::file(&dir, format!("cannot create: {e}")))?;
        let entries = std::fs::read_dir(&dir).map_err(|e| Error::file(&dir, format!("cannot list: {e}")))?;
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') && name.contains(".tmp-") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(())
}

/// A colour per part id for the indexed part PNG: black background, then well-separated hues.
pub fn part_palette() -> Vec<[u8; 3]> {
    let mut p = vec![[0u8, 0, 0]];
    for k in 0..PART_COUNT {
        // Golden-angle hues at two lightness levels, so neighbours in the list differ.
        let h = (k as f32 * 0.618_034).fract() * 6.0;
        let v = if k % 2 == 0 { 230.0 } else { 160.0 };
        let x = v * (1.0 - ((h % 2.0) - 1.0).abs());
        let (r, g, b) = match h as u32 {
            0 => (v, x, 0.0),
            1 => (x, v, 0.0),
            2 => (0.0, v, x),
            3 => (0.0, x, v),
            4 => (x, 0.0, v),
            _ => (v, 0.0, x),
        };
        p.push([r as u8, g as u8, b as u8]);
    }
    p
}

fn png_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::file(path, format!("cannot write PNG: {e}"))
}

/// Writes 8-bit pixels as a PNG, grey or (with `palette`) indexed, atomically.
fn write_png8(path: &Path, w: u32, h: u32, data: &[u8], palette: Option<&[[u8; 3]]>) -> Result<()> {
    atomic_write(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| png_error(path, e))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
        enc.set_depth(png::BitDepth::Eight);
        match palette {
            Some(p) => {
                enc.set_color(png::ColorType::Indexed);
                enc.set_palette(p.concat());
            }
            None => enc.set_color(png::ColorType::Grayscale),
        }
        let mut writer = enc.write_header().map_err(|e| png_error(path, e))?;
        writer.write_image_data(data).map_err(|e| png_error(path, e))?;
        writer.finish().map_err(|e| png_error(path, e))
    })
}

pub use crate::output::write_text;

/// Writes sample `s` into `out`, label file last.
pub fn write_sample(out: &Path, s: &SampleOutput) -> Result<()> {
    let stem = file_stem(s.id);
    let (w, h) = (s.aovs.width, s.aovs.height);
    crate::output::png::write_rgb8(&s.image, w, h, &out.join("images").join(format!("{stem}.png")))?;
    write_png8(&out.join("masks").join(format!("{stem}.png")), w, h, &s.mask, None)?;
    write_png8(&out.join("parts").join(format!("{stem}.png")), w, h, &s.parts, Some(&part_palette()))?;
    crate::output::exr::write_exr(&s.aovs, &out.join("aovs").join(format!("{stem}.exr")))?;
    let path = labels_path(out, s.id);
    crate::output::write_json(&path, &s.labels)
}
