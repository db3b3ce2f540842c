//! Dataset throughput at the default settings (455 x 256, 64 spp, max depth 4, bundled
//! backgrounds and prior): images per minute of the real `generate` pipeline on all cores, and
//! the time of each stage of a sample, measured one sample at a time.
//!
//!     cargo bench --bench dataset [-- COUNT]      (default 32 samples)
//!     DYNADOG_BACKEND=embree cargo bench --features embree --bench dataset
//!
//! Not a criterion bench: a sample takes about a second, and what matters is the whole
//! pipeline's rate over many samples, which a plain timed run measures directly.

use dynadog::accel::Backend;
use dynadog::dataset::config::DatasetConfig;
use dynadog::dataset::files::{prepare, write_sample};
use dynadog::dataset::run::{GenerateOptions, generate, generator};
use dynadog::dataset::sample::StageTimes;
use dynadog::dataset::shard::Shard;
use std::time::Instant;

fn main() {
    let count: u64 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(32);
    let cfg = DatasetConfig { count, ..DatasetConfig::default() };
    let backend = std::env::var("DYNADOG_BACKEND")
        .map(|b| <Backend as clap::ValueEnum>::from_str(&b, false).expect("DYNADOG_BACKEND: obvhs or embree"))
        .unwrap_or_default();
    println!("backend: {}", backend.name());
    let out = std::env::temp_dir().join(format!("dynadog-bench-dataset-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);

    // The pipeline as `dynadog generate` runs it.
    let t0 = Instant::now();
    let opts = GenerateOptions {
        out: out.join("run"),
        cfg: cfg.clone(),
        shard: Shard::ALL,
        threads: None,
        progress: false,
        backend,
    };
    let s = generate(&opts).expect("generate");
    let wall = t0.elapsed().as_secs_f64();
    let rate = s.made as f64 / s.seconds * 60.0;
    println!(
        "generate: {} samples at {}x{}, {} spp, max depth {} on {} threads: {:.1} s for the samples ({:.1} s with loading and the per-dataset files) = {:.1} images/min",
        s.made,
        cfg.width,
        cfg.height,
        cfg.spp,
        cfg.max_depth,
        rayon::current_num_threads(),
        s.seconds,
        wall,
        rate
    );
    println!("  30,000 images (the paper's set) would take {:.1} h", 30_000.0 / rate / 60.0);

    // Stage by stage, one sample at a time (each stage still uses every core where it can).
    let g = dynadog::dataset::sample::Generator { backend, ..generator(&cfg).expect("generator") };
    let dir = out.join("stages");
    prepare(&dir).expect("prepare");
    let (mut sum, mut write) = (StageTimes::default(), 0.0);
    let n = count.min(16);
    for id in 0..n {
        let (sample, t) = g.make_timed(id).expect("sample");
        let w0 = Instant::now();
        write_sample(&dir, &sample).expect("write");
        write += w0.elapsed().as_secs_f64();
        sum.draw += t.draw;
        sum.frame += t.frame;
        sum.bvh += t.bvh;
        sum.render += t.render;
        sum.labels += t.labels;
        sum.composite += t.composite;
    }
    let ms = |x: f64| 1000.0 * x / n as f64;
    let total = sum.draw + sum.frame + sum.bvh + sum.render + sum.labels + sum.composite + write;
    println!("per sample, mean of {n} (ms):");
    for (name, v) in [
        ("draw (parameters + shape guard)", sum.draw),
        ("frame (shape, texture, pose, skin, placement)", sum.frame),
        ("bvh", sum.bvh),
        ("render", sum.render),
        ("labels (part ids, visibility, document)", sum.labels),
        ("composite (background load + over)", sum.composite),
        ("write (PNG x3, EXR, JSON)", write),
    ] {
        println!("  {name:<48} {:>8.1}  ({:>4.1}%)", ms(v), 100.0 * v / total);
    }
    println!("  {:<48} {:>8.1}", "total, one at a time", ms(total));
    let _ = std::fs::remove_dir_all(&out);
}
