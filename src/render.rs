//! The render driver: tiles of pixels in parallel; each pixel's samples come from their own
//! random streams (see [`crate::sampler`]) and are splatted into a tile-local buffer with a
//! margin for the filter; finished tiles are added into the film in tile order. So the image is
//! byte-identical for any thread count.

use crate::accel;
use crate::error::{Error, Result};
use crate::film::Aov;
use crate::film::FilmImage;
use crate::film::filter::Taps;
use crate::film::image::{PixelSum, SampleValues};
use crate::film::splat::{Block, Splatter};
use crate::integrator::path::{BATCH, PathTracer};
use crate::math::Rgb;
use crate::sampler::{MAX_SPP, PixelStreams, Sampler};
use crate::scene::Scene;
use glam::Vec2;
use rayon::prelude::*;

/// Options that override or extend the scene file.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Samples per pixel, overriding the sampler's `sample_count`.
    pub spp: Option<u32>,
    /// Seed, overriding the sampler's `seed`.
    pub seed: Option<u64>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Shape ids whose coverage goes into `mask.Y` (all shapes when `None`).
    pub mask: Option<Vec<String>>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Id of a shape to render as a shadow catcher: invisible to camera rays, it records the
    /// shadows of the other shapes in the `catcher.Y` and `shadow.Y` channels.
    pub catcher: Option<String>,
    /// The acceleration structure to build.
    pub backend: accel::Backend,
}

/// Side of the square tiles the image is cut into.
const TILE: u32 = 16;

/// A tile's splat buffer: the tile plus a margin of `m` pixels on every side.
struct TileBuffer {
    x0: i64,
    y0: i64,
    side: i64,
    sums: Vec<PixelSum>,
}

/// Renders `scene` into a film of beauty and AOV channels.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<FilmImage> {
    let accel = accel::build_with(&scene.meshes, opts.backend)?;
    render_with(scene, accel.as_ref(), opts)
}

/// [`render`] with an acceleration structure already built over `scene.meshes` (callers that
/// also trace their own rays, such as the dataset's label pass, build it once).
pub fn render_with(scene: &Scene, accel: &dyn accel::Accel, opts: &RenderOptions) -> Result<FilmImage> {
    let spp = opts.spp.unwrap_or(scene.sampler.spp);
    if spp == 0 || spp > MAX_SPP {
        return Err(Error::msg(format!("spp must be in 1..={MAX_SPP}, got {spp}")));
    }
    let (masked, catcher) = named_meshes(scene, opts)?;
    let tracer = PathTracer::new(scene, accel, masked).with_catcher(catcher);
    let tiles = Tiles::new(scene, &tracer, spp, opts.seed.unwrap_or(scene.sampler.seed));
    let (w, h) = (scene.film.width, scene.film.height);
    let count = tiles.across * h.div_ceil(TILE);
    let bar = crate::progress::bar(count as u64, "rendering tiles", opts.progress);
    let mut sums = vec![PixelSum::default(); (w * h) as usize];
    // Tiles are rendered in parallel a batch at a time (bounding the memory of tile buffers)
    // and merged in tile order, so the floating-point sums never depend on scheduling.
    // Batches are large because every batch ends with a wait for its slowest tile (see
    // docs/benchmarks.md).
    let run = |sums: &mut Vec<PixelSum>| {
        let batch = (rayon::current_num_threads() * 64).max(1024) as u32;
        let mut start = 0;
        while start < count {
            let end = (start + batch).min(count);
            let buffers: Vec<TileBuffer> = (start..end)
                .into_par_iter()
                .map(|t| {
                    let buf = tiles.render(t);
                    bar.inc(1);
                    buf
                })
                .collect();
            for tile in buffers {
                merge(sums, &tile, w as i64, h as i64);
            }
            start = end;
        }
    };
    crate::threads::with_threads(opts.threads, || run(&mut sums))?;
    bar.finish_and_clear();
    let mut img = FilmImage::from_sums(w, h, &sums);
    if catcher.is_some() {
        img.add_catcher_channels(&sums);
    }
    Ok(img)
}

/// The meshes the options name: which count towards `mask.Y`, and the shadow catcher.
fn named_meshes(scene: &Scene, opts: &RenderOptions) -> Result<(Vec<bool>, Option<u32>)> {
    // The mesh called `id`, for the options that name shapes.
    let mesh_index = |id: &str, option: &str| {
        scene
            .meshes
            .iter()
            .position(|m| m.id.as_deref() == Some(id))
            .ok_or_else(|| Error::msg(format!("{option}: no shape has id \"{id}\"")))
    };
    let masked = match &opts.mask {
        None => vec![true; scene.meshes.len()],
        Some(ids) => {
            for id in ids {
                mesh_index(id, "--mask")?;
            }
            scene.meshes.iter().map(|m| m.id.as_ref().is_some_and(|i| ids.contains(i))).collect()
        }
    };
    let catcher = opts.catcher.as_deref().map(|id| mesh_index(id, "catcher")).transpose()?.map(|i| i as u32);
    Ok((masked, catcher))
}

/// What rendering a tile needs, the same for every tile.
struct Tiles<'a> {
    scene: &'a Scene,
    tracer: &'a PathTracer<'a>,
    spp: u32,
    seed: u64,
    /// Tiles across the image.
    across: u32,
    /// The filter's reach beyond a pixel, in whole pixels: the margin of a tile's buffer.
    margin: i64,
    /// One over the image's width and height.
    inv: Vec2,
    splatter: Splatter,
}

/// Per lane of a batch of samples: the filter taps (x, y), and what the path tracer found.
struct Lanes {
    taps: [(Taps, Taps); BATCH],
    out: [(Rgb, Aov); BATCH],
}

impl<'a> Tiles<'a> {
    fn new(scene: &'a Scene, tracer: &'a PathTracer<'a>, spp: u32, seed: u64) -> Self {
        let (w, h) = (scene.film.width, scene.film.height);
        Self {
            scene,
            tracer,
            spp,
            seed,
            across: w.div_ceil(TILE),
            margin: (scene.film.filter.radius() - 0.5).ceil().max(0.0) as i64,
            inv: Vec2::new(1.0 / w as f32, 1.0 / h as f32),
            splatter: Splatter::detect(),
        }
    }

    /// Renders tile `t` (in raster order) into its own buffer.
    fn render(&self, t: u32) -> TileBuffer {
        let (w, h) = (self.scene.film.width, self.scene.film.height);
        let (x0, y0) = ((t % self.across) * TILE, (t / self.across) * TILE);
        let side = TILE as i64 + 2 * self.margin;
        let mut buf = TileBuffer {
            x0: x0 as i64 - self.margin,
            y0: y0 as i64 - self.margin,
            side,
            sums: vec![PixelSum::default(); (side * side) as usize],
        };
        let mut lanes =
            Lanes { taps: [(Taps::default(), Taps::default()); BATCH], out: [(Rgb::ZERO, Aov::default()); BATCH] };
        // Pixels both in the image and in the buffer (the margin covers every tap that
        // carries weight; the clip keeps zero-weight end taps from reaching past it).
        let clip = [(buf.x0.max(0), (buf.x0 + side).min(w as i64)), (buf.y0.max(0), (buf.y0 + side).min(h as i64))];
        for y in y0..(y0 + TILE).min(h) {
            for x in x0..(x0 + TILE).min(w) {
                self.pixel(x, y, &mut buf, clip, &mut lanes);
            }
        }
        buf
    }

    /// Renders the samples of pixel (`x`, `y`) into `buf`, splatting only into the pixels
    /// within `clip` (x and y ranges).
    #[inline]
    fn pixel(&self, x: u32, y: u32, buf: &mut TileBuffer, clip: [(i64, i64); 2], lanes: &mut Lanes) {
        let Lanes { taps, out } = lanes;
        let filter = &self.scene.film.filter;
        let streams = PixelStreams::new(self.seed, (y * self.scene.film.width + x) as u64);
        let corner = Vec2::new(x as f32, y as f32);
        // x + u can round up to x + 1 in f32; keep the sample inside its pixel.
        let far = Vec2::new((x as f32 + 1.0).next_down(), (y as f32 + 1.0).next_down());
        // Samples go through the path tracer a batch at a time (see PathTracer::li_batch),
        // then into the film in their order: the same sums as one at a time. A sample's
        // stream, film position (uniform in the pixel: the film is sampled inside the image
        // only, as Mitsuba's, sample_border = false) and camera ray.
        let mut s0 = 0;
        while s0 < self.spp {
            let n = (self.spp - s0).min(BATCH as u32) as usize;
            let mut samplers: [Sampler; BATCH] = std::array::from_fn(|k| streams.sampler((s0 as usize + k) as u64));
            // (Lanes beyond the samples left get a ray that is never traced.)
            let mut film = [Vec2::ZERO; BATCH];
            for k in 0..n {
                let pos = (corner + samplers[k].next_2d()).min(far);
                film[k] = pos * self.inv;
                // The filter taps before the paths, so that they run alongside them rather
                // than stall the splats.
                filter.taps(pos.x, &mut taps[k].0);
                filter.taps(pos.y, &mut taps[k].1);
            }
            let cams = self.scene.camera.rays_x4(film);
            self.tracer.li_batch(&cams[..n], &mut samplers[..n], &mut out[..n]);
            for ((fx, fy), (l, aov)) in taps.iter().zip(&out[..n]) {
                let values = SampleValues::new(*l, aov);
                let (px, wxs) = fx.clipped(clip[0].0, clip[0].1);
                let (py, wys) = fy.clipped(clip[1].0, clip[1].1);
                let start = (py - buf.y0) * buf.side + px - buf.x0;
                let at = Block { start: start as usize, stride: buf.side as usize, wxs, wys };
                self.splatter.splat(&mut buf.sums, &at, &values);
            }
            s0 += n as u32;
        }
    }
}

/// Adds a tile's buffer into the film, dropping the parts outside the image.
fn merge(sums: &mut [PixelSum], tile: &TileBuffer, w: i64, h: i64) {
    for ty in 0..tile.side {
        let y = tile.y0 + ty;
        if y < 0 || y >= h {
            continue;
        }
        for tx in 0..tile.side {
            let x = tile.x0 + tx;
            if x < 0 || x >= w {
                continue;
            }
            sums[(y * w + x) as usize].merge(&tile.sums[(ty * tile.side + tx) as usize]);
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    #[test]
    fn a_sample_never_rounds_into_the_next_pixel() {
        // The largest uniform value the sampler yields, added to a large pixel index.
        let u = 1.0f32 - 1.0 / 16_777_216.0;
        let x = 3000u32;
        let raw = x as f32 + u;
        assert_eq!(raw, 3001.0, "the rounding this guards against");
        let far = (x as f32 + 1.0).next_down();
        let pos = (Vec2::splat(x as f32) + Vec2::splat(u)).min(Vec2::splat(far));
        assert_eq!(pos.x.floor() as u32, x);
    }
}
