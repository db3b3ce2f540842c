//! The rendered image: beauty and AOV channels, accumulated per pixel as filter-weighted means.
//!
//! Channels (the names they get in the EXR):
//! - `R G B`: linear HDR radiance; `A`: fraction of the filter-weighted primary rays that hit a
//!   surface.
//! - `Z`: distance along the camera's forward axis to the first surface; 0 where the ray hits
//!   nothing. Filtered like the beauty, so at a silhouette `Z` is coverage-weighted and `Z / A`
//!   is the mean depth of the covered part.
//! - `mask.Y`: coverage of the masked shapes (all shapes unless `--mask` names some).
//! - `normal.X normal.Y normal.Z`: world shading normal at the first hit (0 on a miss).
//! - `albedo.R albedo.G albedo.B`: the first hit's reflectance colour (0 on a miss).

use crate::math::Rgb;
use glam::Vec3;

/// What a primary sample saw, besides its radiance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Aov {
    /// 1 when the primary ray hit a surface.
    pub hit: f32,
    /// Depth along the view axis (0 on a miss).
    pub depth: f32,
    /// 1 when the hit surface is one of the masked shapes.
    pub mask: f32,
    /// World shading normal at the hit.
    pub normal: Vec3,
    /// Reflectance at the hit.
    pub albedo: Rgb,
}

/// Filter-weighted sums for one pixel.
#[derive(Clone, Copy, Debug, Default)]
pub struct PixelSum {
    /// Sum of weight x radiance.
    pub radiance: [f64; 3],
    /// Sum of weight x AOVs.
    pub aov: [f64; 9],
    /// Sum of weights.
    pub weight: f64,
}

impl PixelSum {
    /// Adds one sample with filter weight `w`.
    #[inline]
    pub fn add(&mut self, w: f32, l: Rgb, a: &Aov) {
        let w = w as f64;
        self.radiance[0] += w * l.x as f64;
        self.radiance[1] += w * l.y as f64;
        self.radiance[2] += w * l.z as f64;
        let v = [a.hit, a.depth, a.mask, a.normal.x, a.normal.y, a.normal.z, a.albedo.x, a.albedo.y, a.albedo.z];
        for (s, x) in self.aov.iter_mut().zip(v) {
            *s += w * x as f64;
        }
        self.weight += w;
    }

    /// Adds another pixel's sums.
    #[inline]
    pub fn merge(&mut self, o: &PixelSum) {
        for (a, b) in self.radiance.iter_mut().zip(&o.radiance) {
            *a += b;
        }
        for (a, b) in self.aov.iter_mut().zip(&o.aov) {
            *a += b;
        }
        self.weight += o.weight;
    }
}

/// A finished image: every channel a row-major `width x height` plane of finite f32.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Channel names, in the order of `planes`.
    pub names: Vec<String>,
    /// One plane per channel.
    pub planes: Vec<Vec<f32>>,
}

/// The channel names of a render, in storage order.
pub const CHANNELS: [&str; 12] =
    ["R", "G", "B", "A", "Z", "mask.Y", "normal.X", "normal.Y", "normal.Z", "albedo.R", "albedo.G", "albedo.B"];

impl FilmImage {
    /// Resolves per-pixel sums (row-major) into channel planes.
    pub fn from_sums(width: u32, height: u32, sums: &[PixelSum]) -> Self {
        let n = (width * height) as usize;
        assert_eq!(sums.len(), n);
        let names: Vec<String> = CHANNELS.iter().map(|s| s.to_string()).collect();
        let mut planes = vec![vec![0.0f32; n]; 12];
        for (i, s) in sums.iter().enumerate() {
            let inv = if s.weight > 0.0 { 1.0 / s.weight } else { 0.0 };
            let vals = s.radiance.iter().chain(&s.aov);
            for (plane, v) in planes.iter_mut().zip(vals) {
                let x = (v * inv) as f32;
                plane[i] = if x.is_finite() { x } else { 0.0 };
            }
        }
        Self { width, height, names, planes }
    }

    /// The plane of a named channel.
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.names.iter().position(|n| n == name).map(|i| self.planes[i].as_slice())
    }

    /// The beauty as linear RGB per pixel.
    pub fn rgb(&self) -> Vec<Rgb> {
        let (r, g, b) = (&self.planes[0], &self.planes[1], &self.planes[2]);
        (0..r.len()).map(|i| Rgb::new(r[i], g[i], b[i])).collect()
    }
}
