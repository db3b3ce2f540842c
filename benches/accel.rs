//! Acceleration-structure benchmarks for every backend of the build (obvhs; Embree with
//! `--features embree`): BVH build time, and closest-hit and shadow rays per second, on the
//! meshes and rays of [`accel_common`].
//!
//! Run: `cargo bench --bench accel [--features embree]`. Criterion reports time per batch of
//! rays and, from the throughput, rays (elements) per second. Each backend is measured after
//! the other, minutes apart; on a machine whose speed drifts, `accel_ratio` compares them
//! interleaved.

mod accel_common;

use accel_common::{MESHES, bumpy_sphere, coherent_rays, incoherent_rays, shadow_rays};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use dynadog::accel::{Backend, build_with};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for (label, n) in MESHES {
        let meshes = vec![bumpy_sphere(n)];
        let tris = meshes[0].triangles.len();
        for backend in Backend::available() {
            let mut g = c.benchmark_group(format!("{}_{label}_{tris}_tris", backend.name()));
            g.sample_size(10);
            g.bench_function("build", |b| b.iter(|| black_box(build_with(&meshes, backend).unwrap())));
            let accel = build_with(&meshes, backend).unwrap();
            for (kind, batch) in [("coherent", coherent_rays()), ("incoherent", incoherent_rays())] {
                g.throughput(Throughput::Elements(batch.len() as u64));
                g.bench_with_input(BenchmarkId::new(format!("closest_hit_{kind}"), batch.len()), &batch, |b, rays| {
                    b.iter(|| rays.iter().filter(|r| accel.intersect(r).is_some()).count())
                });
                let shadow = shadow_rays(&batch);
                g.bench_with_input(BenchmarkId::new(format!("shadow_{kind}"), shadow.len()), &shadow, |b, rays| {
                    b.iter(|| rays.iter().filter(|r| accel.occluded(r)).count())
                });
            }
            g.finish();
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
