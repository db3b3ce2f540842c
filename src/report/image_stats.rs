//! Image statistics for a first look at the domain gap: per-channel histograms of 8-bit sRGB
//! values, and per-image brightness, contrast, saturation, colourfulness and sharpness.
//! Computed the same way for the dataset's composites and for a folder of real photos, so the
//! two can be laid side by side.
//!
//! - brightness: mean luma Y' = 0.299 R' + 0.587 G' + 0.114 B' (Rec. 601 weights on the sRGB
//!   values), in \[0, 1\];
//! - contrast: the standard deviation of Y' (RMS contrast);
//! - saturation: mean HSV saturation (max - min) / max;
//! - colourfulness: Hasler and Suesstrunk (2003), sqrt(s_rg^2 + s_yb^2) + 0.3 sqrt(m_rg^2 +
//!   m_yb^2) with rg = R - G, yb = (R + G) / 2 - B on 0..255 values;
//! - sharpness: the variance of the 4-neighbour Laplacian of Y'. It depends on scale, so every
//!   image is first resized to a common height (the dataset's), which is what a training
//!   pipeline would feed a network.

use crate::error::Result;

/// Levels of an 8-bit channel.
pub const LEVELS: usize = 256;

/// Per-channel histograms of 8-bit values.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourHist {
    /// `counts[channel][level]`.
    pub counts: [[u64; LEVELS]; 3],
}

impl Default for ColourHist {
    fn default() -> Self {
        Self { counts: [[0; LEVELS]; 3] }
    }
}

impl ColourHist {
    /// Counts one pixel.
    pub fn add(&mut self, px: [u8; 3]) {
        for (c, &v) in px.iter().enumerate() {
            self.counts[c][v as usize] += 1;
        }
    }

    /// Adds another histogram.
    pub fn merge(&mut self, o: &ColourHist) {
        for c in 0..3 {
            for l in 0..LEVELS {
                self.counts[c][l] += o.counts[c][l];
            }
        }
    }

    /// Pixels counted.
    pub fn pixels(&self) -> u64 {
        self.counts[0].iter().sum()
    }

    /// Channel `c` in `bins` coarser bins (LEVELS must be a multiple of `bins`).
    pub fn coarse(&self, c: usize, bins: usize) -> Vec<u64> {
        let per = LEVELS / bins;
        self.counts[c].chunks(per).map(|b| b.iter().sum()).collect()
    }

    /// Mean of channel `c`, in \[0, 1\].
    pub fn mean(&self, c: usize) -> f64 {
        let n = self.pixels();
        if n == 0 {
            return 0.0;
        }
        self.counts[c].iter().enumerate().map(|(l, &k)| l as f64 * k as f64).sum::<f64>() / n as f64 / 255.0
    }
}

/// The per-image figures (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerImage {
    /// Mean luma.
    pub brightness: f64,
    /// Standard deviation of luma.
    pub contrast: f64,
    /// Mean HSV saturation.
    pub saturation: f64,
    /// Hasler-Suesstrunk colourfulness.
    pub colourfulness: f64,
    /// Variance of the Laplacian of luma at the common height.
    pub sharpness: f64,
}

/// Reads one figure of a [`PerImage`].
pub type Figure = fn(&PerImage) -> f64;

/// The names and accessors of [`PerImage`]'s figures, in display order.
pub const FIGURES: [(&str, Figure); 5] = [
    ("brightness", |p| p.brightness),
    ("contrast", |p| p.contrast),
    ("saturation", |p| p.saturation),
    ("colourfulness", |p| p.colourfulness),
    ("sharpness", |p| p.sharpness),
];

fn luma(p: [u8; 3]) -> f64 {
    (0.299 * p[0] as f64 + 0.587 * p[1] as f64 + 0.114 * p[2] as f64) / 255.0
}

/// The figures of an RGB8 image, `height` rows after resizing (a no-op when it already has
/// them).
pub fn per_image(img: &image::RgbImage, height: u32) -> PerImage {
    let scaled;
    let img = if img.height() != height && height > 0 {
        let w = ((img.width() as f64 * height as f64 / img.height() as f64).round() as u32).max(1);
        scaled = image::imageops::resize(img, w, height, image::imageops::FilterType::Triangle);
        &scaled
    } else {
        img
    };
    let n = (img.width() * img.height()) as f64;
    if n == 0.0 {
        return PerImage::default();
    }
    // Two passes (means, then squared deviations), so a flat image has exactly zero spread.
    let px: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    let y: Vec<f64> = px.iter().map(|&p| luma(p)).collect();
    let rg: Vec<f64> = px.iter().map(|p| p[0] as f64 - p[1] as f64).collect();
    let yb: Vec<f64> = px.iter().map(|p| 0.5 * (p[0] as f64 + p[1] as f64) - p[2] as f64).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let var = |v: &[f64], m: f64| v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64;
    let (my, mrg, myb) = (mean(&y), mean(&rg), mean(&yb));
    let saturation = px
        .iter()
        .map(|p| {
            let (mx, mn) = (p.iter().max().copied().unwrap_or(0), p.iter().min().copied().unwrap_or(0));
            if mx == 0 { 0.0 } else { (mx - mn) as f64 / mx as f64 }
        })
        .sum::<f64>()
        / n;
    let colourfulness = (var(&rg, mrg) + var(&yb, myb)).sqrt() + 0.3 * (mrg * mrg + myb * myb).sqrt();
    // Laplacian over the interior.
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut lap = Vec::new();
    if w >= 3 && h >= 3 {
        for r in 1..h - 1 {
            for c in 1..w - 1 {
                let i = r * w + c;
                lap.push(y[i - 1] + y[i + 1] + y[i - w] + y[i + w] - 4.0 * y[i]);
            }
        }
    }
    let sharpness = if lap.is_empty() { 0.0 } else { var(&lap, mean(&lap)) };
    PerImage { brightness: my, contrast: var(&y, my).sqrt(), saturation, colourfulness, sharpness }
}

/// Statistics of a set of images.
#[derive(Clone, Debug, Default)]
pub struct ImageSetStats {
    /// Every pixel.
    pub all: ColourHist,
    /// One entry per image.
    pub per_image: Vec<PerImage>,
}

impl ImageSetStats {
    /// Adds another set's images.
    pub fn merge(&mut self, o: &ImageSetStats) {
        self.all.merge(&o.all);
        self.per_image.extend_from_slice(&o.per_image);
    }
}

/// Opens an image file as RGB8, with the error naming it.
pub fn open_rgb(path: &std::path::Path) -> Result<image::RgbImage> {
    Ok(crate::texture::image::open_image(path)?.into_rgb8())
}

/// The statistics of one image, for merging into a set.
pub fn image_set_of_one(img: &image::RgbImage, height: u32) -> ImageSetStats {
    let mut all = ColourHist::default();
    for p in img.pixels() {
        all.add(p.0);
    }
    ImageSetStats { all, per_image: vec![per_image(img, height)] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_grey_has_no_contrast_colour_or_detail() {
        let img = image::RgbImage::from_pixel(8, 6, image::Rgb([128, 128, 128]));
        let p = per_image(&img, 6);
        assert!((p.brightness - 128.0 / 255.0).abs() < 1e-12);
        assert!(p.contrast < 1e-12 && p.sharpness < 1e-24 && p.saturation == 0.0, "{p:?}");
        assert!(p.colourfulness.abs() < 1e-12);
    }

    #[test]
    fn checkerboard_is_sharp_and_half_bright() {
        let img =
            image::RgbImage::from_fn(
                8,
                8,
                |x, y| if (x + y) % 2 == 0 { image::Rgb([255; 3]) } else { image::Rgb([0; 3]) },
            );
        let p = per_image(&img, 8);
        assert!((p.brightness - 0.5).abs() < 1e-12);
        assert!((p.contrast - 0.5).abs() < 1e-12);
        // Interior Laplacian is +-4, mean 0 over the interior's equal counts of each sign.
        assert!((p.sharpness - 16.0).abs() < 1e-9, "{}", p.sharpness);
        let red = image::RgbImage::from_pixel(4, 4, image::Rgb([255, 0, 0]));
        let q = per_image(&red, 4);
        assert_eq!(q.saturation, 1.0);
        // rg = 255, yb = 127.5, no spread: 0.3 * sqrt(255^2 + 127.5^2).
        assert!((q.colourfulness - 0.3 * (255.0f64.powi(2) + 127.5f64.powi(2)).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn histograms_count_and_coarsen() {
        let mut h = ColourHist::default();
        h.add([0, 10, 255]);
        h.add([3, 10, 255]);
        assert_eq!(h.pixels(), 2);
        assert_eq!(h.coarse(0, 64)[0], 2);
        assert_eq!(h.coarse(2, 64)[63], 2);
        assert!((h.mean(1) - 10.0 / 255.0).abs() < 1e-12);
    }
}
