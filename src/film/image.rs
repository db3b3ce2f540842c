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
use wide::f32x8;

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
    /// 1 when the primary ray hit the shadow catcher.
    pub catcher: f32,
    /// Direct light on the catcher with the scene's occluders (luminance).
    pub shadow_with: f32,
    /// Direct light on the catcher without them.
    pub shadow_without: f32,
}

/// One sample's values, packed in two 8-lane vectors so that splatting into a pixel is two
/// multiply-adds: `[R, G, B, weight 1, A, Z, mask.Y, catcher]` and then `[normal.XYZ,
/// albedo.RGB, shadow with, shadow without]`. The second half is all zero for a ray that hits
/// nothing (and the first but for the radiance and the weight), so its splat can skip it.
#[derive(Clone, Copy, Debug)]
pub struct SampleValues([f32x8; 2]);

/// Lane of the weight in [`SampleValues`] and [`PixelSum`].
const WEIGHT_LANE: usize = 3;
/// Lanes of the [`CHANNELS`] in [`SampleValues`] and [`PixelSum`].
const CHANNEL_LANES: [usize; 12] = [0, 1, 2, 4, 5, 6, 8, 9, 10, 11, 12, 13];
/// Lanes of the shadow catcher's coverage and of its light with and without the occluders.
const CATCHER_LANES: [usize; 3] = [7, 14, 15];

impl SampleValues {
    /// The 16 lanes as plain floats.
    #[inline]
    pub fn lanes(&self) -> &[f32; 16] {
        bytemuck::cast_ref(&self.0)
    }

    /// The values of a sample of radiance `l` with AOVs `a`.
    #[inline]
    pub fn new(l: Rgb, a: &Aov) -> Self {
        let (n, al) = (a.normal, a.albedo);
        Self([
            f32x8::from([l.x, l.y, l.z, 1.0, a.hit, a.depth, a.mask, a.catcher]),
            f32x8::from([n.x, n.y, n.z, al.x, al.y, al.z, a.shadow_with, a.shadow_without]),
        ])
    }

    /// True when lanes 8..16 are all zero (either sign), so that adding them times any finite
    /// weight changes no sum: a sum is never -0.0 (it starts at +0.0, and a sum that rounds to
    /// zero is +0.0), and x + (+-0.0) = x for every other x.
    #[inline]
    pub fn upper_is_zero(&self) -> bool {
        self.0[1].simd_eq(f32x8::ZERO).to_bitmask() == 0xff
    }
}

/// Filter-weighted sums for one pixel: weight x each channel, and the weights themselves.
///
/// f32, as Mitsuba's film accumulates: a tile's pixel sums at most a few thousand samples of
/// spp x filter footprint, far from where f32 sums lose accuracy that matters.
#[derive(Clone, Copy, Debug, Default)]
pub struct PixelSum([f32x8; 2]);

impl PixelSum {
    /// The 16 lanes as plain floats.
    #[inline]
    pub fn lanes(&self) -> &[f32; 16] {
        bytemuck::cast_ref(&self.0)
    }

    /// The 16 lanes as plain floats, to add into.
    #[inline]
    pub fn lanes_mut(&mut self) -> &mut [f32; 16] {
        bytemuck::cast_mut(&mut self.0)
    }

    /// Adds one sample with filter weight `w` (only its first 8 lanes when `FULL` is false,
    /// for a sample whose [`SampleValues::upper_is_zero`]).
    #[inline]
    pub fn add<const FULL: bool>(&mut self, w: f32, v: &SampleValues) {
        let w = f32x8::splat(w);
        self.0[0] += w * v.0[0];
        if FULL {
            self.0[1] += w * v.0[1];
        }
    }

    /// Adds another pixel's sums.
    #[inline]
    pub fn merge(&mut self, o: &PixelSum) {
        self.0[0] += o.0[0];
        self.0[1] += o.0[1];
    }

    /// Sum of filter weights.
    pub fn weight(&self) -> f32 {
        self.lanes()[WEIGHT_LANE]
    }

    /// The weighted sums of the channels, in the order of [`CHANNELS`].
    pub fn channels(&self) -> [f32; 12] {
        let lanes = self.lanes();
        CHANNEL_LANES.map(|i| lanes[i])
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
            let w = s.weight();
            let inv = if w > 0.0 { 1.0 / w } else { 0.0 };
            for (plane, v) in planes.iter_mut().zip(s.channels()) {
                let x = v * inv;
                plane[i] = if x.is_finite() { x } else { 0.0 };
            }
        }
        Self { width, height, names, planes }
    }

    /// Appends the shadow catcher's channels: `catcher.Y`, its coverage, and `shadow.Y`, the
    /// fraction of direct light the other shapes leave on it (1 where there is no catcher or
    /// no light), both filtered like the beauty.
    pub fn add_catcher_channels(&mut self, sums: &[PixelSum]) {
        let (mut cover, mut shadow) = (Vec::with_capacity(sums.len()), Vec::with_capacity(sums.len()));
        for s in sums {
            let [c, with, without] = CATCHER_LANES.map(|i| s.lanes()[i]);
            let w = s.weight();
            let c = if w > 0.0 { c / w } else { 0.0 };
            let ratio = if without > 0.0 { (with / without).clamp(0.0, 1.0) } else { 1.0 };
            cover.push(if c.is_finite() { c.clamp(0.0, 1.0) } else { 0.0 });
            shadow.push(if ratio.is_finite() { ratio } else { 1.0 });
        }
        self.names.push("catcher.Y".into());
        self.planes.push(cover);
        self.names.push("shadow.Y".into());
        self.planes.push(shadow);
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
