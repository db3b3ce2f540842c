//! Tonemapping the linear HDR beauty to an 8-bit sRGB PNG. This is a separate step over the
//! beauty channels: the EXR always keeps the unmodified linear radiance.

use crate::error::{Error, Result};
use crate::math::Rgb;
use crate::math::spectrum::linear_to_srgb;
use std::path::Path;

/// How linear radiance is compressed into \[0, 1\] before sRGB encoding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Tonemap {
    /// Clip at 1 (what Mitsuba does when it writes an 8-bit image).
    #[default]
    #[value(alias = "linear", alias = "none")]
    Clamp,
    /// The ACES filmic curve, Narkowicz's fit (2015) of the ACES reference rendering transform.
    Aces,
    /// Hable's filmic curve (the "Uncharted 2" operator), white point 11.2.
    #[value(alias = "hable")]
    Filmic,
}

#[inline]
fn hable(x: f32) -> f32 {
    let (a, b, c, d, e, f) = (0.15, 0.50, 0.10, 0.20, 0.02, 0.30);
    ((x * (a * x + c * b) + d * e) / (x * (a * x + b) + d * f)) - e / f
}

impl Tonemap {
    /// Maps one linear value to \[0, 1\].
    #[inline]
    pub fn apply(self, x: f32) -> f32 {
        let x = x.max(0.0);
        match self {
            Tonemap::Clamp => x.min(1.0),
            Tonemap::Aces => ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0),
            Tonemap::Filmic => (hable(2.0 * x) / hable(11.2)).clamp(0.0, 1.0),
        }
    }
}

/// Tonemaps linear RGB pixels (scaled by 2^`exposure`) to 8-bit sRGB.
pub fn tonemap_to_srgb8(pixels: &[Rgb], exposure: f32, op: Tonemap) -> Vec<u8> {
    let k = exposure.exp2();
    let mut out = Vec::with_capacity(pixels.len() * 3);
    for p in pixels {
        for c in [p.x, p.y, p.z] {
            let v = if c.is_finite() { c * k } else { 0.0 };
            out.push((linear_to_srgb(op.apply(v)) * 255.0 + 0.5) as u8);
        }
    }
    out
}

/// PNG bytes of 8-bit RGB pixels (row-major).
pub fn encode_rgb8(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec())
        .ok_or_else(|| Error::msg("image size does not match its pixels"))?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).map_err(|e| Error::msg(format!("cannot encode PNG: {e}")))?;
    Ok(out.into_inner())
}

/// Writes 8-bit RGB pixels (row-major) as a PNG, atomically.
pub fn write_rgb8(rgb: &[u8], width: u32, height: u32, path: &Path) -> Result<()> {
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec())
        .ok_or_else(|| Error::file(path, "image size does not match its pixels"))?;
    super::atomic_write(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| Error::file(path, format!("cannot write PNG: {e}")))
    })
}

/// Writes the tonemapped beauty as an sRGB PNG, atomically.
pub fn write_png(pixels: &[Rgb], width: u32, height: u32, path: &Path, exposure: f32, op: Tonemap) -> Result<()> {
    let bytes = tonemap_to_srgb8(pixels, exposure, op);
    let img = image::RgbImage::from_raw(width, height, bytes)
        .ok_or_else(|| Error::file(path, "image size does not match its pixels"))?;
    super::atomic_write(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| Error::file(path, format!("cannot write PNG: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_are_monotone_and_bounded() {
        for op in [Tonemap::Clamp, Tonemap::Aces, Tonemap::Filmic] {
            let mut last = -1.0;
            for i in 0..1000 {
                let v = op.apply(i as f32 * 0.02);
                assert!((0.0..=1.0).contains(&v) && v >= last, "{op:?}");
                last = v;
            }
        }
        assert_eq!(tonemap_to_srgb8(&[Rgb::new(0.0, 1.0, 0.5)], 0.0, Tonemap::Clamp), vec![0, 255, 188]);
        assert_eq!(
            tonemap_to_srgb8(&[Rgb::splat(0.25)], 1.0, Tonemap::Clamp),
            tonemap_to_srgb8(&[Rgb::splat(0.5)], 0.0, Tonemap::Clamp)
        );
    }
}
