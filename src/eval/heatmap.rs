//! Predictions: one heatmap per image, values in \[0, 1\] (the paper adds a sigmoid to every
//! model for this).
//!
//! - PNG (or JPEG), 8 or 16 bit, grey (or colour with equal channels): level / 255 or / 65535;
//!   an alpha channel is ignored.
//! - EXR, float: the channel `Y`, else `mask.Y` (a dynadog AOV file), else the only channel,
//!   else `R` when `R`, `G` and `B` are equal.
//! - NPY: a 2-D array (or H x W x 1, or 1 x H x W) of float32/float64 in \[0, 1\], uint8 (/ 255),
//!   uint16 (/ 65535) or bool, C or Fortran order.
//!
//! Float values outside \[0, 1\] or not finite are an error, not clamped: they mean the model's
//! logits were saved instead of its probabilities.

use crate::error::{Error, Result};
use std::path::Path;

/// Extensions read as predictions.
pub const EXTENSIONS: [&str; 5] = ["png", "jpg", "jpeg", "exr", "npy"];

/// A heatmap, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Heatmap {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// `width * height` values in \[0, 1\].
    pub values: Vec<f32>,
}

/// Reads a prediction file (by extension).
pub fn read_heatmap(path: &Path) -> Result<Heatmap> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or_default().to_ascii_lowercase();
    let h = match ext.as_str() {
        "exr" => read_exr(path)?,
        "npy" => read_npy(path)?,
        "png" | "jpg" | "jpeg" => read_image(path)?,
        _ => return Err(Error::file(path, "not a heatmap (PNG, JPEG, EXR or NPY)")),
    };
    if h.width == 0 || h.height == 0 {
        return Err(Error::file(path, "the heatmap has no pixels"));
    }
    check_range(path, &h)?;
    Ok(h)
}

fn check_range(path: &Path, h: &Heatmap) -> Result<()> {
    match h.values.iter().position(|v| !(0.0..=1.0).contains(v)) {
        None => Ok(()),
        Some(i) => Err(Error::file(
            path,
            format!(
                "value {} at pixel ({}, {}) is outside [0, 1]: heatmaps must be probabilities (apply a sigmoid to logits)",
                h.values[i],
                i as u32 % h.width,
                i as u32 / h.width
            ),
        )),
    }
}

/// The grey levels of an image file, divided by the largest level of its bit depth.
fn read_image(path: &Path) -> Result<Heatmap> {
    let img = crate::texture::image::open_image(path)?;
    let (width, height) = (img.width(), img.height());
    let (channels, scale, samples): (usize, f32, Vec<f32>) = match &img {
        image::DynamicImage::ImageLuma8(b) => (1, 255.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageLumaA8(b) => (2, 255.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageRgb8(b) => (3, 255.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageRgba8(b) => (4, 255.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageLuma16(b) => (1, 65535.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageLumaA16(b) => (2, 65535.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageRgb16(b) => (3, 65535.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        image::DynamicImage::ImageRgba16(b) => (4, 65535.0, b.as_raw().iter().map(|&v| v as f32).collect()),
        _ => return Err(Error::file(path, "unsupported pixel format for a heatmap")),
    };
    let colour = channels >= 3;
    let mut values = Vec::with_capacity((width * height) as usize);
    for px in samples.chunks_exact(channels) {
        if colour && (px[0] != px[1] || px[1] != px[2]) {
            return Err(Error::file(path, "a colour image: a heatmap must be grey (equal R, G and B)"));
        }
        values.push(px[0] / scale);
    }
    Ok(Heatmap { width, height, values })
}

fn read_exr(path: &Path) -> Result<Heatmap> {
    let img = crate::output::exr::read_exr(path)?;
    let pick = if let Some(c) = img.channel("Y").or_else(|| img.channel("mask.Y")) {
        c.to_vec()
    } else if img.planes.len() == 1 {
        img.planes[0].clone()
    } else {
        match (img.channel("R"), img.channel("G"), img.channel("B")) {
            (Some(r), Some(g), Some(b)) if r == g && g == b => r.to_vec(),
            _ => {
                return Err(Error::file(
                    path,
                    format!(
                        "no heatmap channel: expected Y, mask.Y, a single channel or equal R G B, found {}",
                        img.names.join(" ")
                    ),
                ));
            }
        }
    };
    Ok(Heatmap { width: img.width, height: img.height, values: pick })
}

fn read_npy(path: &Path) -> Result<Heatmap> {
    use npyz::{DType, Order, TypeChar};
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
    let bad = |m: String| Error::file(path, m);
    let npy = npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not an NPY file: {e}")))?;
    let shape: Vec<u64> = npy.shape().to_vec();
    let (h, w) = match shape.as_slice() {
        [h, w] | [h, w, 1] | [1, h, w] => (*h, *w),
        _ => return Err(bad(format!("array of shape {shape:?}: a heatmap is H x W"))),
    };
    if h > u32::MAX as u64 || w > u32::MAX as u64 || h.saturating_mul(w) > 1 << 31 {
        return Err(bad(format!("array of {h} x {w} is too large")));
    }
    let fortran = npy.order() == Order::Fortran;
    let DType::Plain(ts) = npy.dtype() else {
        return Err(bad("structured arrays are not heatmaps".into()));
    };
    let read_err = |e: std::io::Error| Error::file(path, format!("cannot read the array: {e}"));
    let flat: Vec<f32> = match (ts.type_char(), ts.size_field()) {
        (TypeChar::Float, 4) => npy.into_vec::<f32>().map_err(read_err)?,
        (TypeChar::Float, 8) => npy.into_vec::<f64>().map_err(read_err)?.into_iter().map(|v| v as f32).collect(),
        (TypeChar::Uint, 1) => npy.into_vec::<u8>().map_err(read_err)?.into_iter().map(|v| v as f32 / 255.0).collect(),
        (TypeChar::Uint, 2) => {
            npy.into_vec::<u16>().map_err(read_err)?.into_iter().map(|v| v as f32 / 65535.0).collect()
        }
        (TypeChar::Bool, 1) => {
            npy.into_vec::<bool>().map_err(read_err)?.into_iter().map(|v| if v { 1.0 } else { 0.0 }).collect()
        }
        _ => return Err(bad(format!("dtype {ts}: expected float32, float64, uint8, uint16 or bool"))),
    };
    let (wu, hu) = (w as usize, h as usize);
    if flat.len() != wu * hu {
        return Err(bad(format!("{} values for a {h} x {w} array", flat.len())));
    }
    let values = if fortran {
        // Column-major: element (y, x) is at x * h + y.
        (0..hu).flat_map(|y| (0..wu).map(move |x| (x, y))).map(|(x, y)| flat[x * hu + y]).collect()
    } else {
        flat
    };
    Ok(Heatmap { width: w as u32, height: h as u32, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("dynadog-heatmap-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn sixteen_bit_png_keeps_its_levels() {
        let d = dir("png");
        let p = d.join("h16.png");
        let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(2, 1, vec![0, 65535]).unwrap();
        img.save(&p).unwrap();
        assert_eq!(read_heatmap(&p).unwrap().values, vec![0.0, 1.0]);
        let p = d.join("colour.png");
        image::RgbImage::from_raw(1, 1, vec![255, 0, 0]).unwrap().save(&p).unwrap();
        assert!(read_heatmap(&p).unwrap_err().to_string().contains("grey"));
        std::fs::remove_dir_all(&d).ok();
    }
}
