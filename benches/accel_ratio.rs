//! Rays per second of every backend of the build on the same workloads, measured interleaved,
//! and Embree's advantage over obvhs: `cargo bench --features embree --bench accel_ratio`.
//!
//! `accel` (criterion) measures one backend after the other, minutes apart, and on a shared
//! machine whose speed drifts by tens of percent within minutes their ratio drifts with it.
//! Here each round times every workload on every backend back to back (in alternating order:
//! obvhs first in even rounds, last in odd ones), so that a drift falls on all alike, and the
//! ratio is taken within each round. It reports, per workload, each backend's best round
//! (other work on the machine only ever slows a round down) and the median and range of the
//! per-round ratios. Options (after `--`): `--rounds N` (default 25), `--ms M`, the least time
//! of one timing (default 40).

mod accel_common;

use accel_common::{MESHES, bumpy_sphere, coherent_rays, incoherent_rays, shadow_rays};
use dynadog::accel::{Accel, Backend, RaySegment, build_with};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Rays per second of `trace` over `rays`, repeating the batch for at least `least`.
fn rate(rays: &[RaySegment], least: Duration, trace: &dyn Fn(&RaySegment) -> bool) -> f64 {
    let start = Instant::now();
    let mut traced = 0u64;
    loop {
        black_box(rays.iter().filter(|r| trace(r)).count());
        traced += rays.len() as u64;
        let t = start.elapsed();
        if t >= least {
            return traced as f64 / t.as_secs_f64();
        }
    }
}

/// The value of option `name` among the arguments, or `default`.
fn option(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(|v| v.parse().unwrap_or_else(|_| panic!("{name} wants a number, got {v}")))
        .unwrap_or(default)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds = option("--rounds", 25).max(1);
    let least = Duration::from_millis(option("--ms", 40) as u64);
    let backends = Backend::available();
    println!("{rounds} interleaved rounds, each timing at least {} ms; M rays/s of the best round", least.as_millis());
    if backends.len() < 2 {
        println!("(only {} in this build: `--features embree` adds Embree)", backends[0].name());
    }
    for (label, n) in MESHES {
        let meshes = vec![bumpy_sphere(n)];
        let accels: Vec<Box<dyn Accel>> = backends.iter().map(|&b| build_with(&meshes, b).unwrap()).collect();
        let coherent = coherent_rays();
        let incoherent = incoherent_rays();
        let (coherent_shadow, incoherent_shadow) = (shadow_rays(&coherent), shadow_rays(&incoherent));
        let workloads: [(&str, &[RaySegment], bool); 4] = [
            ("closest, coherent", &coherent, false),
            ("closest, incoherent", &incoherent, false),
            ("shadow, coherent", &coherent_shadow, true),
            ("shadow, incoherent", &incoherent_shadow, true),
        ];
        // rates[workload][backend][round]
        let mut rates = vec![vec![Vec::with_capacity(rounds); accels.len()]; workloads.len()];
        for round in 0..rounds {
            for (w, &(_, rays, shadow)) in workloads.iter().enumerate() {
                let order: Vec<usize> =
                    if round % 2 == 0 { (0..accels.len()).collect() } else { (0..accels.len()).rev().collect() };
                for b in order {
                    let a = accels[b].as_ref();
                    let r = if shadow {
                        rate(rays, least, &|r| a.occluded(r))
                    } else {
                        rate(rays, least, &|r| a.intersect(r).is_some())
                    };
                    rates[w][b].push(r);
                }
            }
        }
        println!("\n{label} mesh, {} triangles", meshes[0].triangles.len());
        let names: Vec<String> = backends.iter().map(|b| format!("{:>9}", b.name())).collect();
        let ratio_head = if accels.len() > 1 { "   embree/obvhs: median (range) of rounds, of bests" } else { "" };
        println!("{:<22}{}{ratio_head}", "workload", names.join(""));
        for (w, &(name, _, _)) in workloads.iter().enumerate() {
            let best: Vec<f64> = rates[w].iter().map(|r| r.iter().cloned().fold(0.0, f64::max)).collect();
            let cells: Vec<String> = best.iter().map(|b| format!("{:>9.2}", b / 1e6)).collect();
            let mut line = format!("{name:<22}{}", cells.join(""));
            if accels.len() > 1 {
                let mut ratios: Vec<f64> = (0..rounds).map(|i| rates[w][1][i] / rates[w][0][i]).collect();
                let (lo, hi) =
                    (ratios.iter().cloned().fold(f64::MAX, f64::min), ratios.iter().cloned().fold(0.0, f64::max));
                let m = median(&mut ratios);
                line += &format!("   {m:.2}x ({lo:.2}-{hi:.2}), {:.2}x", best[1] / best[0]);
            }
            println!("{line}");
        }
    }
}
