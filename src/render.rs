//! The render driver: tiles of pixels in parallel, each pixel's samples from its own random
//! streams (see [`crate::sampler`]), so the image is byte-identical for any thread count.

use crate::accel;
use crate::error::{Error, Result};
use crate::film::FilmImage;
use crate::film::image::PixelSum;
use crate::integrator::path::PathTracer;
use crate::sampler::{MAX_SPP, Sampler};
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
}

/// Side of the square tiles the image is cut into.
const TILE: u32 = 16;

/// Renders `scene` into a film of beauty and AOV channels.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<FilmImage> {
    let spp = opts.spp.unwrap_or(scene.sampler.spp);
    if spp == 0 || spp > MAX_SPP {
        return Err(Error::msg(format!("spp must be in 1..={MAX_SPP}, got {spp}")));
    }
    let seed = opts.seed.unwrap_or(scene.sampler.seed);
    let masked = match &opts.mask {
        None => vec![true; scene.meshes.len()],
        Some(ids) => {
            for id in ids {
                if !scene.meshes.iter().any(|m| m.id.as_deref() == Some(id.as_str())) {
                    return Err(Error::msg(format!("--mask: no shape has id \"{id}\"")));
                }
            }
            scene.meshes.iter().map(|m| m.id.as_ref().is_some_and(|i| ids.contains(i))).collect()
        }
    };
    let accel = accel::build(&scene.meshes);
    let tracer = PathTracer::new(scene, accel.as_ref(), masked);
    let (w, h) = (scene.film.width, scene.film.height);
    let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new((tx * ty) as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} rendering [{bar:40}] {percent}% {elapsed_precise} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let filter = &scene.film.filter;
    let inv = Vec2::new(1.0 / w as f32, 1.0 / h as f32);
    let render_tile = |t: u32| -> Vec<(u32, PixelSum)> {
        let (x0, y0) = ((t % tx) * TILE, (t / tx) * TILE);
        let mut out = Vec::with_capacity((TILE * TILE) as usize);
        for y in y0..(y0 + TILE).min(h) {
            for x in x0..(x0 + TILE).min(w) {
                let pixel = y * w + x;
                let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                // Samples stay on the film, as Mitsuba's (sample_border = false).
                let (lo, hi) = (-centre, Vec2::new(w as f32, h as f32) - centre);
                let mut sum = PixelSum::default();
                for s in 0..spp {
                    let mut sampler = Sampler::new(seed, pixel as u64, s as u64);
                    let (offset, fw) = filter.sample_within(sampler.next_2d(), lo, hi);
                    let film_pos = (centre + offset) * inv;
                    let ray = scene.camera.ray(film_pos);
                    let (l, aov) = tracer.li(&ray, &mut sampler);
                    sum.add(fw, l, &aov);
                }
                out.push((pixel, sum));
            }
        }
        bar.inc(1);
        out
    };
    let run = || -> Vec<Vec<(u32, PixelSum)>> { (0..tx * ty).into_par_iter().map(render_tile).collect() };
    let tiles = match opts.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| Error::msg(format!("cannot start {n} threads: {e}")))?
            .install(run),
        None => run(),
    };
    bar.finish_and_clear();
    let mut sums = vec![PixelSum::default(); (w * h) as usize];
    for (pixel, s) in tiles.into_iter().flatten() {
        sums[pixel as usize] = s;
    }
    Ok(FilmImage::from_sums(w, h, &sums))
}
