//! `envmap`: environment radiance from an equirectangular (latitude-longitude) image.
//!
//! Parameters of `envmap`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `filename` | string | required | EXR, HDR, or an LDR image, which is linearised; relative to the file that declares it. |
//! | `scale` | float | 1 | Multiplies the image's radiance; not negative. |
//! | `to_world` | transform | identity | Emitter to world: a rotation (any finite, invertible transform is taken). |
//!
//! Conventions (Mitsuba 3.9.1): an emitter-space direction d maps to u = atan2(d.x, -d.z) / 2pi,
//! v = acos(d.y) / pi, so +Y is the top row and the image centre faces +Z. The lookup is
//! bilinear on a grid whose columns are texel centres ((i + 0.5) / width, wrapping around) and
//! whose rows run from the top pole (v = 0) to the bottom pole (v = 1) inclusive.
//!
//! Sampling follows the bilinear interpolation of a weight per grid point times sin(theta), as
//! Mitsuba's envmap does: a cell in proportion to the mean of its corners, then a point in it in
//! proportion to the bilinear density. Mitsuba's weight is the luminance (here, a point without
//! luminance but with colour counts its brightest channel), so that radiance over density is
//! nearly constant. Here the weights are MIS-compensated instead (Karlik, Sik, Vevoda, Skrivan,
//! Krivanek: *MIS compensation: optimizing sampling techniques in multiple importance
//! sampling*, SIGGRAPH Asia 2019): the luminance *above the map's mean*, so that
//! next-event estimation spends its rays on the bright part, and the dim rest, which the
//! BSDF-sampled ray finds as readily, is left to that ray (MIS with the same densities keeps
//! the estimate unbiased; what it gains is logged in `docs/benchmarks.md`). A map with nothing
//! above its mean (a uniform one) keeps the plain weights. An estimate with no BSDF-sampled
//! counterpart uses [`EnvMap::sample_covering`]. From a surface, the cells are weighted further
//! by a factor for their cosine to the surface's normal, or a power of their cosine to a glossy
//! lobe's axis, per bin of axes ([`super::envmap_bins`], [`super::aim`]).

use super::aim::{Aim, LOBES};
use super::constant::{pdf_about_normal, sample_about_normal};
use super::envmap_bins::{Blocks, NormalBins, bin_of};
use super::interface::EmitterSample;
use crate::error::{Error, Result};
use crate::math::Rgb;
use crate::math::distribution::{Distribution2D, bilinear, sample_bilinear};
use crate::math::trig::{atan2_x4, sin_cos_turns};
use crate::params::props::Props;
use crate::texture::image::load_rgb;
use glam::{Mat3, Vec2, Vec3};
use std::f32::consts::PI;
use std::sync::OnceLock;
use wide::f32x4;

/// The sampling tables from a surface, each built on first use: the blocks of the map's cells,
/// and per lobe of [`Aim`] the bins over them.
#[derive(Debug, Default)]
struct Bins {
    blocks: OnceLock<Option<Blocks>>,
    lobes: [OnceLock<Option<NormalBins>>; LOBES],
}

/// Reads an environment map's image: linear RGB, at least 2x3 pixels; the error names the file.
pub fn load_image(path: &std::path::Path) -> Result<crate::texture::image::RgbImage> {
    let mut img = load_rgb(path)?;
    if img.width < 2 || img.height < 3 {
        return Err(Error::file(path, "an environment map must be at least 2x3 pixels"));
    }
    img.linearize();
    Ok(img)
}

/// An image-based environment.
#[derive(Debug)]
pub struct EnvMap {
    /// Grid values, `(width + 1) x height`, the last column repeating the first.
    /// Per grid point: linear RGB in lanes 0-2 and the sampling weight (luminance times
    /// sin(theta) of its row) in lane 3, so that one 4-wide bilinear lookup gives a
    /// direction's radiance and density.
    texels: Vec<f32x4>,
    /// Image width (grid has one more column).
    width: usize,
    /// Image height.
    height: usize,
    /// `width` and `height - 1` as floats, and half a texel in u (`0.5 / width`), needed per
    /// lookup: converting a usize to f32 takes a branch and several instructions.
    width_f: f32,
    rows_f: f32,
    half_texel: f32,
    scale: f32,
    to_world: Mat3,
    to_local: Mat3,
    /// True when `to_local` (hence `to_world`) is a rotation (to rounding), so that it keeps
    /// unit vectors unit.
    rigid: bool,
    /// Cells in proportion to the mean of their corner weights.
    dist: Distribution2D,
    /// The same, times a factor for the cosine to the surface normal or a power of it to a
    /// glossy lobe's axis (see [`NormalBins`]), one table per lobe of [`Aim`], for samples from
    /// a surface; only for a rigid `to_world`, which keeps angles. Each is built on first use
    /// (their build times are in `docs/benchmarks.md`): an envmap that is only seen, never
    /// sampled, needs none, and scenes without rough metals need only the cosine's. Boxed: four tables' headers would make every
    /// emitter as large.
    bins: Box<Bins>,
    /// Integral of the bilinear weights over \[0,1\]^2 (0: a black map).
    norm: f32,
    /// See [`Self::effective_solid_angle`].
    spread: f32,
    /// See [`Self::mean_luminance`].
    mean_luminance: f32,
    /// Whether the sampling weights are MIS-compensated (see the module's notes), so that
    /// [`Self::sample`] never draws directions dimmer than the mean.
    compensated: bool,
}

impl EnvMap {
    /// Reads the plugin's parameters and the image.
    pub fn from_props(props: &Props) -> Result<Self> {
        let (path, _) = props.path("filename")?.ok_or_else(|| props.error("missing \"filename\""))?;
        let scale = props.float("scale", 1.0)?;
        if scale < 0.0 {
            return Err(props.error(format!("scale must be non-negative, got {scale}")));
        }
        let m = props.transform("to_world")?;
        let to_world = Mat3::from_mat4(m);
        if !to_world.is_finite() || to_world.determinant().abs() < 1e-12 {
            return Err(props.error("to_world must be an invertible, finite transform"));
        }
        let img = load_image(&path)?;
        Ok(Self::from_pixels(&img.pixels, img.width, img.height, scale, to_world))
    }

    /// An environment from linear RGB pixels (row-major from the top row).
    pub fn from_pixels(pixels: &[Rgb], width: usize, height: usize, scale: f32, to_world: Mat3) -> Self {
        let gw = width + 1;
        let mut data = Vec::with_capacity(gw * height);
        for row in pixels.chunks(width) {
            data.extend_from_slice(row);
            data.push(row[0]);
        }
        // Per grid point: its luminance (a point without luminance but with colour counts its
        // brightest channel) and the sin(theta) of its row.
        let lum_sin: Vec<(f32, f32)> = data
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let lum = crate::math::spectrum::luminance(*v);
                let lum = if lum > 0.0 { lum } else { v.max_element().max(0.0) };
                (lum, ((k / gw) as f32 / (height - 1) as f32 * PI).sin().max(0.0))
            })
            .collect();
        // Sums over the image's pixels (not the repeated column) of sin(theta), L sin(theta)
        // and L^2 sin(theta): the mean and the spread of the radiance over the sphere.
        let (mut s0, mut s1, mut s2) = (0.0f64, 0.0f64, 0.0f64);
        for (_, &(l, st)) in lum_sin.iter().enumerate().filter(|(k, _)| k % gw != width) {
            let (l, st) = (l as f64, st as f64);
            (s0, s1, s2) = (s0 + st, s1 + l * st, s2 + l * l * st);
        }
        let spread =
            if s2 > 0.0 && s0 > 0.0 { (4.0 * std::f64::consts::PI * s1 * s1 / (s2 * s0)) as f32 } else { 4.0 * PI };
        let mean = if s0 > 0.0 { (s1 / s0) as f32 } else { 0.0 };
        // MIS compensation: the luminance above the mean (what is within rounding of it, as in
        // a uniform map, counts as not above), unless that leaves nothing to sample.
        let above: Vec<f32> =
            lum_sin.iter().map(|&(l, st)| if l - mean > 1e-4 * mean { (l - mean) * st } else { 0.0 }).collect();
        let compensated = above.iter().any(|&w| w > 0.0);
        let weights = if compensated { above } else { lum_sin.iter().map(|&(l, st)| l * st).collect() };
        // Cells lie between grid columns i, i+1 and rows j, j+1.
        let (cw, ch) = (width, height - 1);
        let mut cells = vec![0.0f32; cw * ch];
        for j in 0..ch {
            for i in 0..cw {
                let k = j * gw + i;
                cells[j * cw + i] = 0.25 * (weights[k] + weights[k + 1] + weights[k + gw] + weights[k + gw + 1]);
            }
        }
        let norm = (cells.iter().map(|&w| w as f64).sum::<f64>() / (cw * ch) as f64) as f32;
        let dist = Distribution2D::new(&cells, cw, ch);
        let to_local = to_world.inverse();
        let rigid = crate::math::is_orthonormal(to_local);
        let texels = data.iter().zip(&weights).map(|(v, &w)| f32x4::from([v.x, v.y, v.z, w])).collect();
        let (width_f, rows_f) = (width as f32, (height - 1) as f32);
        let half_texel = 0.5 / width_f;
        let mean_luminance = mean * scale;
        Self {
            texels,
            width,
            height,
            width_f,
            rows_f,
            half_texel,
            scale,
            to_world,
            to_local,
            rigid,
            dist,
            bins: Box::default(),
            norm,
            spread,
            mean_luminance,
            compensated,
        }
    }

    /// The corner weights of the cell at grid point (xi, yi).
    #[inline]
    fn corners(&self, xi: usize, yi: usize) -> [f32; 4] {
        let (gw, k) = (self.width + 1, yi * (self.width + 1) + xi);
        [k, k + 1, k + gw, k + gw + 1].map(|k| self.texels[k].as_array()[3])
    }

    /// The cell holding grid coordinates (x, y) and the position inside it, as [`Self::lookup`]
    /// splits them.
    #[inline]
    fn cell_of(&self, x: f32, y: f32) -> (usize, usize, f32, f32) {
        // Through u32, whose conversions to and from f32 take fewer instructions than usize's
        // (which need a branch for values beyond 2^63); grid coordinates are far below 2^32,
        // and NaN becomes 0 either way.
        let xi = (x as u32).min(self.width as u32 - 1);
        let yi = (y as u32).min(self.height as u32 - 2);
        (xi as usize, yi as usize, x - xi as f32, y - yi as f32)
    }

    /// Bilinear lookup at grid coordinates (x in \[0, width\], y in \[0, height - 1\]):
    /// the radiance and the interpolated sampling weight (the same bits as [`bilinear`] of
    /// [`Self::corners`] gives, lane by lane the same operations).
    #[inline]
    fn lookup(&self, x: f32, y: f32) -> (Rgb, f32) {
        let (value, weight, _) = self.lookup_cell(x, y);
        (value, weight)
    }

    /// [`Self::lookup`], and the cell (column, row) the point falls in.
    #[inline]
    fn lookup_cell(&self, x: f32, y: f32) -> (Rgb, f32, (usize, usize)) {
        let gw = self.width + 1;
        let (xi, yi, fx, fy) = self.cell_of(x, y);
        let i = yi * gw + xi;
        let t = &self.texels[i..i + gw + 2];
        let (fx, gx) = (f32x4::splat(fx), f32x4::splat(1.0 - fx));
        let top = gx * t[0] + fx * t[1];
        let bottom = gx * t[gw] + fx * t[gw + 1];
        let [r, g, b, w] = (f32x4::splat(1.0 - fy) * top + f32x4::splat(fy) * bottom).to_array();
        (Rgb::new(r, g, b) * self.scale, w, (xi, yi))
    }

    /// The tables of an aim's lobe and the bin of its world-space axis, or `None` for no
    /// surface (a zero axis) or a map without bins.
    #[inline]
    fn bin(&self, aim: &Aim) -> Option<(&NormalBins, usize)> {
        if aim.axis == Vec3::ZERO {
            return None;
        }
        let lobe = aim.lobe as usize % LOBES;
        Some((self.bins.lobes[lobe].get_or_init(|| self.build_bins(lobe as u32)).as_ref()?, bin_of(aim.axis)))
    }

    /// The bins of the lobe cos^(2^lobe) over the map's blocks, or `None` when `to_world` is
    /// not a rotation.
    fn build_bins(&self, lobe: u32) -> Option<NormalBins> {
        Some(NormalBins::new(self.bins.blocks.get_or_init(|| self.build_blocks()).as_ref()?, lobe))
    }

    /// The blocks of the map's cells (the mean of each cell's corner weights), or `None` when
    /// `to_world` is not a rotation.
    fn build_blocks(&self) -> Option<Blocks> {
        if !self.rigid {
            return None;
        }
        let (cw, ch) = (self.width, self.height - 1);
        // (The same sums, in the same order, as the unbinned distribution's cells.)
        let cells: Vec<f32> = (0..cw * ch).map(|c| self.corners(c % cw, c / cw).iter().sum::<f32>() * 0.25).collect();
        // The bins hold world-space normals, so that a lookup needs no rotation.
        Some(Blocks::new(&cells, cw, ch, |x, y| (self.to_world * self.direction_at(x, y).0).normalize()))
    }

    /// What the interpolated weight in cell (xi, yi) is multiplied by to give the density on
    /// the unit square of [`Self::sample`] aimed by `aim`.
    #[inline]
    fn density_scale(&self, aim: &Aim, xi: usize, yi: usize) -> f32 {
        match self.bin(aim) {
            Some((bins, k)) => bins.scale(k, xi, yi),
            None => 1.0 / self.norm,
        }
    }

    /// The emitter-space unit direction of world direction `d` (unit, as ray directions are).
    #[inline]
    fn local(&self, d: Vec3) -> Vec3 {
        let l = self.to_local * d;
        // A rotation of a unit vector needs no normalising (a sqrt and a division per lookup).
        if self.rigid { l } else { l.normalize_or_zero() }
    }

    /// Grid coordinates of an emitter-space unit direction, and its sin(theta).
    #[inline]
    fn grid_coords(&self, d: Vec3) -> (Vec2, f32) {
        let sin_theta = (d.x * d.x + d.z * d.z).sqrt();
        // phi = atan2(d.x, -d.z) and theta = acos(d.y) = atan2(sin_theta, d.y) together.
        let [phi, theta, ..] =
            atan2_x4(f32x4::from([d.x, sin_theta, 0.0, 0.0]), f32x4::from([-d.z, d.y, 1.0, 1.0])).to_array();
        let u = phi * (0.5 / PI) - self.half_texel;
        let v = theta / PI;
        // u - floor(u): u is in [-1/2 - half a texel, 1/2), so that is u or u + 1 (the same
        // IEEE operation as u - (-1)), without a floor.
        let x = if u < 0.0 { u + 1.0 } else { u } * self.width_f;
        (Vec2::new(x.min(self.width_f), v * self.rows_f), sin_theta)
    }

    /// The emitter-space unit direction at grid coordinates (x, y), and its sin(theta): the
    /// inverse of [`Self::grid_coords`].
    #[inline]
    fn direction_at(&self, x: f32, y: f32) -> (Vec3, f32) {
        let (st, ct) = sin_cos_turns(0.5 * (y / self.rows_f));
        let (sp, cp) = sin_cos_turns(x / self.width_f + self.half_texel);
        (Vec3::new(sp * st, ct, -cp * st), st)
    }

    /// Mean luminance of the radiance over the sphere of directions (over the pixels, each
    /// weighing the sin(theta) of its row).
    pub fn mean_luminance(&self) -> f32 {
        self.mean_luminance
    }

    /// The solid angle its radiance is spread over, (integral of L)^2 / integral of L^2 over
    /// the sphere (luminance): 4 pi for a uniform map, about the sun's disk for a map that is
    /// all sun.
    pub fn effective_solid_angle(&self) -> f32 {
        self.spread
    }

    /// Radiance arriving from world direction `d` (pointing away from the scene).
    #[inline]
    pub fn eval(&self, d: Vec3) -> Rgb {
        let l = self.local(d);
        let (g, _) = self.grid_coords(l);
        self.lookup(g.x, g.y).0
    }

    /// [`Self::eval`] of four directions at once: the mapping to grid coordinates runs in
    /// 4-wide SIMD (two `atan2_x4` for the four instead of one each), lane by lane the same
    /// operations as [`Self::eval`], so the same bits; then four lookups. For the camera rays
    /// of a batch of samples that leave the scene, whose mappings would otherwise be four
    /// chains of dependent square roots and divisions one after another.
    #[inline]
    pub fn eval_x4(&self, d: [Vec3; 4]) -> [Rgb; 4] {
        if !self.rigid {
            return d.map(|d| self.eval(d));
        }
        let s = f32x4::splat;
        let (x, y, z) = (f32x4::from(d.map(|v| v.x)), f32x4::from(d.map(|v| v.y)), f32x4::from(d.map(|v| v.z)));
        // glam's Mat3 * Vec3, component by component: (c0 x + c1 y) + c2 z.
        let m = &self.to_local;
        let lx = s(m.x_axis.x) * x + s(m.y_axis.x) * y + s(m.z_axis.x) * z;
        let ly = s(m.x_axis.y) * x + s(m.y_axis.y) * y + s(m.z_axis.y) * z;
        let lz = s(m.x_axis.z) * x + s(m.y_axis.z) * y + s(m.z_axis.z) * z;
        // Self::grid_coords, lane by lane.
        let sin_theta = (lx * lx + lz * lz).sqrt();
        let phi = atan2_x4(lx, -lz);
        let theta = atan2_x4(sin_theta, ly);
        let u = phi * s(0.5 / PI) - s(self.half_texel);
        let v = theta / s(PI);
        let gx = (u.simd_lt(f32x4::ZERO).select(u + s(1.0), u) * s(self.width_f)).to_array();
        let gy = (v * s(self.rows_f)).to_array();
        std::array::from_fn(|k| self.lookup(gx[k].min(self.width_f), gy[k]).0)
    }

    /// Radiance from world direction `d` and the density of [`Self::sample`] aimed by `aim`
    /// for it, sharing the direction-to-texel mapping.
    #[inline]
    pub fn eval_pdf(&self, aim: &Aim, d: Vec3) -> (Rgb, f32) {
        let l = self.local(d);
        let (g, sin_theta) = self.grid_coords(l);
        let (value, weight, (xi, yi)) = self.lookup_cell(g.x, g.y);
        (value, self.pdf_of(weight * self.density_scale(aim, xi, yi), sin_theta))
    }

    /// Solid-angle density at a direction of sin(theta) `st` whose density on the unit square
    /// is `density`.
    #[inline]
    fn pdf_of(&self, density: f32, st: f32) -> f32 {
        if st <= 1e-7 || self.norm <= 0.0 {
            return 0.0;
        }
        density / (2.0 * PI * PI * st)
    }

    /// Draws a direction in proportion to the sampling weights (the brightness above the
    /// map's mean, see the module's notes, or the brightness when nothing is above it) and,
    /// from a surface ([`Aim::NONE`] for none), to a factor for the cosine to its normal, which
    /// leaves out nearly all that is below the surface's horizon, or for a power of the cosine
    /// to a glossy lobe's axis (see [`NormalBins`]).
    pub fn sample(&self, aim: &Aim, u: Vec2) -> Option<EmitterSample> {
        if self.norm <= 0.0 {
            return None;
        }
        let ((xi, yi), r, scale) = match self.bin(aim) {
            Some((bins, k)) => bins.sample_cell(k, u)?,
            None => {
                let (cell, r) = self.dist.sample_cell(u);
                (cell, r, 1.0 / self.norm)
            }
        };
        let corners = self.corners(xi, yi);
        let f = sample_bilinear(r, corners);
        let (x, y) = (xi as u32 as f32 + f.x, yi as u32 as f32 + f.y);
        let (local, st) = self.direction_at(x, y);
        let density = bilinear(corners, f.x, f.y) * scale;
        if st <= 1e-7 || density <= 0.0 {
            return None;
        }
        let wi = self.to_world * local;
        let wi = if self.rigid { wi } else { wi.normalize() };
        let pdf = density / (2.0 * PI * PI * st);
        let value = self.lookup(x, y).0;
        Some(EmitterSample { wi, dist: f32::INFINITY, value, pdf, delta: false })
    }

    /// A direction for an estimate that has no BSDF-sampled counterpart to cover what MIS
    /// compensation leaves out (the shadow catcher's): half the time [`Self::sample`], half
    /// the time cosine-weighted about `n` (uniform over the sphere when `n` is zero), with the
    /// mixture's density, positive wherever radiance arrives from above the surface. Without
    /// compensation, just [`Self::sample`].
    pub fn sample_covering(&self, n: Vec3, u: Vec2) -> Option<EmitterSample> {
        let aim = Aim::surface(n);
        if !self.compensated {
            return self.sample(&aim, u);
        }
        let wi = if u.x < 0.5 {
            self.sample(&aim, Vec2::new(u.x * 2.0, u.y))?.wi
        } else {
            sample_about_normal(n, Vec2::new(u.x * 2.0 - 1.0, u.y)).0
        };
        let (value, pdf_env) = self.eval_pdf(&aim, wi);
        let pdf = 0.5 * (pdf_env + pdf_about_normal(n, wi));
        (pdf > 0.0 && pdf.is_finite()).then_some(EmitterSample { wi, dist: f32::INFINITY, value, pdf, delta: false })
    }

    /// Solid-angle density of [`Self::sample`] aimed by `aim` for world direction `d`.
    pub fn pdf(&self, aim: &Aim, d: Vec3) -> f32 {
        self.eval_pdf(aim, d).1
    }

    /// The radiance scale it was built with.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// The map's orientation: image directions to world directions.
    pub fn to_world(&self) -> Mat3 {
        self.to_world
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sampling::tests::{check_warp_against_pdf, integrate_over_sphere};

    fn test_map() -> EnvMap {
        // A non-symmetric map: a bright patch right of centre, a dark band, a zero corner.
        let (w, h) = (16, 9);
        let mut px = vec![Rgb::splat(0.2); w * h];
        px[3 * w + 10] = Rgb::new(20.0, 10.0, 5.0);
        for x in 0..w {
            px[6 * w + x] = Rgb::new(0.0, 0.05, 0.0);
        }
        px[0] = Rgb::ZERO;
        let rot = Mat3::from_rotation_y(0.7) * Mat3::from_rotation_x(0.3);
        EnvMap::from_pixels(&px, w, h, 1.5, rot)
    }

    #[test]
    fn four_lookups_at_once_give_the_bits_of_four_one_by_one() {
        let rigid = test_map();
        let skewed = EnvMap::from_pixels(&[Rgb::splat(0.5), Rgb::ONE, Rgb::splat(2.0)].repeat(12), 6, 6, 1.0, {
            Mat3::from_cols(Vec3::new(1.0, 0.2, 0.0), Vec3::Y, Vec3::new(0.0, 0.0, 2.0))
        });
        assert!(rigid.rigid && !skewed.rigid);
        let mut rng = crate::sampler::Sampler::new(9, 0, 0);
        for map in [&rigid, &skewed] {
            for k in 0..5_000 {
                let mut d: [Vec3; 4] =
                    std::array::from_fn(|_| crate::math::sampling::square_to_uniform_sphere(rng.next_2d()));
                // The poles, the seam behind the map (phi = +-pi) and the axes, now and then.
                if k % 50 == 0 {
                    let seam = |x: f32| map.to_world * Vec3::new(x, 0.1, 1.0).normalize();
                    d = [map.to_world * Vec3::Y, -Vec3::Y, seam(-1e-7), seam(0.0)];
                }
                let one_by_one = d.map(|d| map.eval(d));
                let bits = |v: [Rgb; 4]| v.map(|c| c.to_array().map(f32::to_bits));
                assert_eq!(bits(map.eval_x4(d)), bits(one_by_one), "{d:?}");
            }
        }
    }

    #[test]
    fn mean_luminance_is_the_average_over_the_sphere() {
        let e = test_map();
        let lum = crate::math::spectrum::luminance;
        let mean = integrate_over_sphere(|d| lum(e.eval(d)), 400_000) / (4.0 * PI);
        assert!((e.mean_luminance() / mean - 1.0).abs() < 0.02, "{} vs {mean}", e.mean_luminance());
        let uniform = EnvMap::from_pixels(&vec![Rgb::splat(0.3); 64 * 65], 64, 65, 2.0, Mat3::IDENTITY);
        assert!((uniform.mean_luminance() / 0.6 - 1.0).abs() < 1e-3, "{}", uniform.mean_luminance());
    }

    #[test]
    fn effective_solid_angle_is_the_sphere_for_a_uniform_map_and_small_for_a_sun() {
        let (w, h) = (64, 33);
        let uniform = EnvMap::from_pixels(&vec![Rgb::splat(0.3); w * h], w, h, 1.0, Mat3::IDENTITY);
        assert!((uniform.effective_solid_angle() / (4.0 * PI) - 1.0).abs() < 1e-5);
        // One bright texel on the horizon over a faint sky: about that texel's solid angle,
        // (2 pi / w) (pi / (h - 1)).
        let mut px = vec![Rgb::splat(1e-4); w * h];
        px[16 * w + 20] = Rgb::splat(1e4);
        let sun = EnvMap::from_pixels(&px, w, h, 1.0, Mat3::IDENTITY).effective_solid_angle();
        let texel = (2.0 * PI / w as f32) * (PI / (h - 1) as f32);
        assert!(sun > 0.5 * texel && sun < 2.0 * texel, "{sun} vs a texel's {texel}");
        // The rows above the horizon lit, the rest black: the share of the sphere those rows
        // stand for (each row's pixels weigh sin(theta) of the row).
        let lit_rows = h / 2;
        let sky: Vec<Rgb> = (0..w * h).map(|k| if k < w * lit_rows { Rgb::ONE } else { Rgb::ZERO }).collect();
        let sky = EnvMap::from_pixels(&sky, w, h, 1.0, Mat3::IDENTITY).effective_solid_angle();
        let row_weight = |j: usize| (j as f64 / (h - 1) as f64 * std::f64::consts::PI).sin();
        let share = (0..lit_rows).map(row_weight).sum::<f64>() / (0..h).map(row_weight).sum::<f64>();
        assert!((sky as f64 / (4.0 * std::f64::consts::PI * share) - 1.0).abs() < 1e-5, "{sky} vs share {share}");
    }

    #[test]
    fn image_centre_faces_plus_z_and_top_is_plus_y() {
        let (w, h) = (8, 5);
        let mut px = vec![Rgb::ZERO; w * h];
        // Texel centres of columns 3 and 4 straddle u = 0.5; the middle row is the horizon.
        px[2 * w + 3] = Rgb::ONE;
        px[2 * w + 4] = Rgb::ONE;
        px[..w].fill(Rgb::new(0.0, 0.0, 7.0));
        let e = EnvMap::from_pixels(&px, w, h, 1.0, Mat3::IDENTITY);
        assert!((e.eval(Vec3::Z) - Rgb::ONE).length() < 1e-5);
        assert!(e.eval(-Vec3::Z).length() < 1e-6);
        assert!((e.eval(Vec3::Y) - Rgb::new(0.0, 0.0, 7.0)).length() < 1e-5);
    }

    /// A larger map, whose normal bins group its cells in blocks of 4 x 4: a smooth sky, a sun
    /// and a lit patch below the horizon.
    fn blocked_map() -> EnvMap {
        let (w, h) = (80, 41);
        let px: Vec<Rgb> = (0..w * h)
            .map(|k| {
                let (x, y) = ((k % w) as f32, (k / w) as f32);
                let sky = if y < 20.0 { Rgb::new(0.3, 0.5, 0.9) * (1.0 + 0.02 * x) } else { Rgb::splat(0.05) };
                let sun = if (x - 13.0).abs() < 2.0 && (y - 9.0).abs() < 2.0 { Rgb::splat(40.0) } else { Rgb::ZERO };
                let patch =
                    if (50.0..58.0).contains(&x) && (28.0..31.0).contains(&y) { Rgb::splat(3.0) } else { Rgb::ZERO };
                sky + sun + patch
            })
            .collect();
        let e = EnvMap::from_pixels(&px, w, h, 1.0, Mat3::from_rotation_y(0.4) * Mat3::from_rotation_z(0.2));
        let bins = e.bins.lobes[0].get_or_init(|| e.build_bins(0)).as_ref().expect("a rigid map has bins");
        assert_eq!(bins.scale(0, 0, 0), bins.scale(0, 3, 3), "one block");
        e
    }

    /// The integral of `f` over the sphere by the midpoint rule on the map's grid, 16 x 16 points
    /// a cell: nearly exact for the densities, bilinear in each cell (times a factor per block
    /// of the normal bins) over sin(theta).
    fn integrate_over_grid(e: &EnvMap, f: impl Fn(Vec3) -> f32) -> f64 {
        let (nx, ny) = (e.width * 16, (e.height - 1) * 16);
        let mut sum = 0.0f64;
        for j in 0..ny {
            let y = (j as f32 + 0.5) / 16.0;
            let sin_theta = (PI * y / (e.height - 1) as f32).sin() as f64;
            for i in 0..nx {
                let d = e.to_world * e.direction_at((i as f32 + 0.5) / 16.0, y).0;
                sum += f(d) as f64 * sin_theta;
            }
        }
        sum * 2.0 * std::f64::consts::PI * std::f64::consts::PI / (nx * ny) as f64
    }

    /// Normals to sample from: none, and surfaces facing several ways.
    const NORMALS: [Vec3; 4] = [Vec3::ZERO, Vec3::Y, Vec3::new(0.36, -0.48, 0.8), Vec3::NEG_X];

    /// Aims to sample with: none, about each normal, and about glossy lobes' axes of every
    /// width.
    fn aims() -> Vec<Aim> {
        let mut aims: Vec<Aim> =
            NORMALS.iter().map(|&n| if n == Vec3::ZERO { Aim::NONE } else { Aim::surface(n) }).collect();
        let (n, axis) = (NORMALS[2], Vec3::new(0.8, 0.1, 0.59).normalize());
        aims.extend((0..LOBES as u8).map(|lobe| Aim { normal: n, axis, lobe }));
        aims.push(Aim { normal: Vec3::Y, axis: Vec3::new(-0.2, 0.9, 0.1).normalize(), lobe: 3 });
        aims
    }

    #[test]
    fn sampling_matches_pdf_and_pdf_integrates_to_one() {
        for e in [test_map(), blocked_map()] {
            for aim in aims() {
                let total = integrate_over_grid(&e, |d| e.pdf(&aim, d));
                assert!((total - 1.0).abs() < 1e-3, "{aim:?}: {total}");
                check_warp_against_pdf(|u| e.sample(&aim, u).map(|s| s.wi).unwrap_or(Vec3::Z), |d| e.pdf(&aim, d));
            }
        }
    }

    #[test]
    fn samples_from_a_surface_stay_above_its_horizon_and_mis_with_a_cosine_lobe_is_unbiased() {
        let lum = crate::math::spectrum::luminance;
        let count = 1_000_000;
        for e in [test_map(), blocked_map()] {
            for n in NORMALS.into_iter().skip(1) {
                let mut rng = crate::sampler::Sampler::new(21, 0, 0);
                let (mut below, mut below_unbinned, mut sum) = (0, 0, 0.0f64);
                // The irradiance, estimated as a path tracer does at a diffuse surface: a light
                // sample and a cosine-weighted one, each weighed by the power heuristic.
                let frame = crate::math::Frame::from_normal(n);
                let power = |a: f32, b: f32| a * a / (a * a + b * b);
                for _ in 0..count {
                    if let Some(s) = e.sample(&Aim::NONE, rng.next_2d()) {
                        below_unbinned += (s.wi.dot(n) < -0.2) as usize;
                    }
                    if let Some(s) = e.sample(&Aim::surface(n), rng.next_2d()) {
                        below += (s.wi.dot(n) < -0.2) as usize;
                        let cos = n.dot(s.wi).max(0.0);
                        sum += (lum(s.value) * cos / s.pdf * power(s.pdf, cos / PI)) as f64;
                    }
                    let l = crate::math::sampling::square_to_cosine_hemisphere(rng.next_2d());
                    let (value, pdf) = e.eval_pdf(&Aim::surface(n), frame.to_world(l));
                    let bsdf_pdf = l.z / PI;
                    if bsdf_pdf > 0.0 {
                        sum += (lum(value) * l.z / bsdf_pdf * power(bsdf_pdf, pdf)) as f64;
                    }
                }
                // Samples land below the horizon only from blocks that straddle it: at most a
                // tenth as often as without the bins (or 0.1% of them, for the coarse map whose
                // light is nearly all above).
                assert!(
                    10 * below <= below_unbinned.max(count / 1000),
                    "n {n}: {below} well below the horizon, unbinned {below_unbinned}"
                );
                let exact = integrate_over_grid(&e, |d| lum(e.eval(d)) * n.dot(d).max(0.0));
                let estimate = sum / count as f64;
                assert!((estimate / exact - 1.0).abs() < 0.01, "n {n}: {estimate} vs {exact}");
            }
        }
    }

    #[test]
    fn covering_samples_reach_every_lit_direction_above_the_surface() {
        let e = test_map();
        assert!(e.compensated, "the test map has light above its mean");
        let n = Vec3::new(0.3, 0.8, 0.2).normalize();
        let mixture = |d: Vec3| 0.5 * (e.pdf(&Aim::surface(n), d) + n.dot(d).max(0.0) / PI);
        check_warp_against_pdf(|u| e.sample_covering(n, u).map(|s| s.wi).unwrap_or(Vec3::Z), mixture);
        // On their own, the covering samples estimate the irradiance; the compensated ones
        // alone would miss the light from below the mean.
        let lum = crate::math::spectrum::luminance;
        let exact = integrate_over_sphere(|d| lum(e.eval(d)) * n.dot(d).max(0.0), 1_000_000);
        let k = 512;
        let estimate = |f: &dyn Fn(Vec2) -> Option<EmitterSample>| {
            let mut sum = 0.0f64;
            for i in 0..k * k {
                let u = Vec2::new(((i % k) as f32 + 0.5) / k as f32, ((i / k) as f32 + 0.5) / k as f32);
                if let Some(s) = f(u) {
                    sum += (lum(s.value) * n.dot(s.wi).max(0.0) / s.pdf) as f64;
                }
            }
            (sum / (k * k) as f64) as f32
        };
        let covering = estimate(&|u| e.sample_covering(n, u));
        assert!((covering / exact - 1.0).abs() < 0.01, "{covering} vs {exact}");
        let compensated = estimate(&|u| e.sample(&Aim::surface(n), u));
        assert!(compensated < 0.9 * exact, "{compensated} vs {exact}");
    }

    #[test]
    fn sample_reports_the_radiance_and_pdf_of_its_direction() {
        for (e, aim) in [test_map(), blocked_map()].iter().flat_map(|e| aims().into_iter().map(move |a| (e, a))) {
            for k in 0..200 {
                let u = Vec2::new((k as f32 * 0.618).fract(), (k as f32 * 0.377 + 0.1).fract());
                if let Some(s) = e.sample(&aim, u) {
                    assert!((s.value - e.eval(s.wi)).length() <= 1e-3 * (1.0 + s.value.length()));
                    // On a cell's edge, the sample's density is its cell's, and the normal bins
                    // scale two cells (of two blocks) by different factors. Those points have
                    // no area, but a sample can land there by rounding (an f of 1 - 2^-24).
                    let (g, _) = e.grid_coords(e.local(s.wi));
                    if [g.x, g.y].iter().any(|c| (c - c.round()).abs() < 1e-3) {
                        continue;
                    }
                    let p = e.pdf(&aim, s.wi);
                    assert!((p - s.pdf).abs() <= 1e-2 * s.pdf, "{aim:?}: {p} vs {}", s.pdf);
                }
            }
        }
    }

    #[test]
    fn samples_aimed_at_a_glossy_lobe_gather_near_its_axis_and_mis_with_them_is_unbiased() {
        // The integral of L times a Phong-like lobe cos^8 about an axis, above a surface, by
        // MIS (power heuristic) of a sample aimed at the lobe and a uniform one over the sphere;
        // and how near the axis the aimed samples fall, for each lobe width.
        let lum = crate::math::spectrum::luminance;
        let e = blocked_map();
        let (n, axis) = (Vec3::new(0.1, 0.9, 0.3).normalize(), Vec3::new(-0.5, 0.75, 0.1).normalize());
        let lobe = |d: Vec3| if n.dot(d) > 0.0 { axis.dot(d).max(0.0).powi(8) } else { 0.0 };
        let exact = integrate_over_grid(&e, |d| lum(e.eval(d)) * lobe(d));
        let power = |a: f32, b: f32| a * a / (a * a + b * b);
        let uniform_pdf = 1.0 / (4.0 * PI);
        let mut mean_cos = Vec::new();
        for lobe_index in 0..LOBES as u8 {
            let aim = Aim { normal: n, axis, lobe: lobe_index };
            let mut rng = crate::sampler::Sampler::new(31, lobe_index as u64, 0);
            let count = 400_000;
            let (mut sum, mut cos_sum, mut drawn) = (0.0f64, 0.0f64, 0usize);
            for _ in 0..count {
                if let Some(s) = e.sample(&aim, rng.next_2d()) {
                    sum += (lum(s.value) * lobe(s.wi) / s.pdf * power(s.pdf, uniform_pdf)) as f64;
                    cos_sum += axis.dot(s.wi) as f64;
                    drawn += 1;
                }
                let d = crate::math::sampling::square_to_uniform_sphere(rng.next_2d());
                let (value, pdf) = e.eval_pdf(&aim, d);
                sum += (lum(value) * lobe(d) / uniform_pdf * power(uniform_pdf, pdf)) as f64;
            }
            let estimate = sum / count as f64;
            assert!((estimate / exact - 1.0).abs() < 0.01, "{aim:?}: {estimate} vs {exact}");
            mean_cos.push(cos_sum / drawn as f64);
        }
        assert!(mean_cos.windows(2).all(|w| w[1] > w[0]), "{mean_cos:?}");
    }
}
