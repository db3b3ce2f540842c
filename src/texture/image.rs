//! Reading images (PNG, JPEG, OpenEXR, Radiance HDR) into float RGB, with a note of whether the
//! values are sRGB-encoded (8- and 16-bit formats) or already linear (EXR, HDR).

use crate::error::{Error, Result};
use crate::math::Rgb;
use crate::math::spectrum::srgb_to_linear;
use std::path::Path;

/// A decoded image, row-major from the top row.
#[derive(Clone, Debug)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Pixel values as stored (see `srgb`).
    pub pixels: Vec<Rgb>,
    /// True when the values are sRGB-encoded in \[0,1\] (integer formats).
    pub srgb: bool,
}

impl RgbImage {
    /// Converts sRGB-encoded values to linear in place (no-op for linear images).
    pub fn linearize(&mut self) {
        if self.srgb {
            for p in &mut self.pixels {
                *p = Rgb::new(srgb_to_linear(p.x), srgb_to_linear(p.y), srgb_to_linear(p.z));
            }
            self.srgb = false;
        }
    }

    /// The pixel at column `x`, row `y` (from the top).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> Rgb {
        self.pixels[y * self.width + x]
    }
}

/// Decodes an image file of any format the `image` crate reads (by content, not extension);
/// the error names the file and says what is wrong with it.
pub fn open_image(path: &Path) -> Result<image::DynamicImage> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| Error::file(path, format!("cannot open image: {e}")))?
        .with_guessed_format()
        .map_err(|e| Error::file(path, format!("cannot read image: {e}")))?;
    reader.decode().map_err(|e| Error::file(path, format!("cannot decode image: {e}")))
}

/// Reads an image file as linear-or-sRGB float RGB; the error names the file.
pub fn load_rgb(path: &Path) -> Result<RgbImage> {
    to_rgb(open_image(path)?).map_err(|m| Error::file(path, m))
}

/// Decodes an image held in memory (a glTF buffer view or data URI); errors name `file` and
/// say which image (`what`).
pub fn decode_rgb(bytes: &[u8], file: &Path, what: &str) -> Result<RgbImage> {
    to_rgb(decode_memory(bytes, file, what)?).map_err(|m| Error::file(file, format!("{what}: {m}")))
}

/// Decodes an image held in memory, whatever its format.
fn decode_memory(bytes: &[u8], file: &Path, what: &str) -> Result<image::DynamicImage> {
    image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::file(file, format!("{what}: cannot read image: {e}")))?
        .decode()
        .map_err(|e| Error::file(file, format!("{what}: cannot decode image: {e}")))
}

/// The alpha channel of an image held in memory, in all three channels (1 where the image
/// has no alpha); linear.
pub fn decode_alpha(bytes: &[u8], file: &Path, what: &str) -> Result<RgbImage> {
    let img = decode_memory(bytes, file, what)?;
    let (width, height) = (img.width() as usize, img.height() as usize);
    if width == 0 || height == 0 {
        return Err(Error::file(file, format!("{what}: image has no pixels")));
    }
    let pixels = img.into_rgba32f().pixels().map(|p| Rgb::splat(p.0[3].clamp(0.0, 1.0))).collect();
    Ok(RgbImage { width, height, pixels, srgb: false })
}

/// Float RGB of a decoded image; integer formats are marked sRGB-encoded.
fn to_rgb(img: image::DynamicImage) -> std::result::Result<RgbImage, String> {
    let srgb = !matches!(img.color(), image::ColorType::Rgb32F | image::ColorType::Rgba32F);
    let (width, height) = (img.width() as usize, img.height() as usize);
    if width == 0 || height == 0 {
        return Err("image has no pixels".into());
    }
    let rgb = img.into_rgb32f();
    let mut pixels = Vec::with_capacity(width * height);
    for p in rgb.pixels() {
        let c = Rgb::new(p.0[0], p.0[1], p.0[2]);
        if !c.is_finite() {
            return Err("image contains NaN or infinite values".into());
        }
        pixels.push(c);
    }
    Ok(RgbImage { width, height, pixels, srgb })
}
