//! Acceleration-structure benchmarks: BVH build time, and closest-hit and shadow rays per
//! second, on a ~5,000 and a ~500,000 triangle mesh (bumpy spheres, so that the BVH is not
//! trivially regular), with rays from a camera-like origin through the whole object.
//!
//! Run: `cargo bench --bench accel`. Criterion reports time per batch of rays; rays per second
//! is the batch size (4096) divided by that time.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use dynadog::accel::{Accel, ObvhsAccel, RaySegment};
use dynadog::bsdf::Absorber;
use dynadog::shape::Mesh;
use glam::Vec3;
use std::hint::black_box;
use std::sync::Arc;

/// A lat-long sphere of `2 * n * (n/2)` triangles with a deterministic bumpy radius.
fn bumpy_sphere(n: usize) -> Mesh {
    let (nu, nv) = (n, n / 2);
    let mut positions = Vec::new();
    for j in 0..=nv {
        let theta = std::f32::consts::PI * j as f32 / nv as f32;
        for i in 0..=nu {
            let phi = 2.0 * std::f32::consts::PI * i as f32 / nu as f32;
            let r = 1.0 + 0.08 * (7.0 * phi).sin() * (5.0 * theta).cos() + 0.03 * (23.0 * phi + 11.0 * theta).sin();
            positions.push(Vec3::new(r * theta.sin() * phi.cos(), r * theta.cos(), r * theta.sin() * phi.sin()));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let a = (j * (nu + 1) + i) as u32;
            let b = a + 1;
            let c = a + (nu + 1) as u32;
            let d = c + 1;
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    Mesh {
        id: None,
        positions,
        normals: vec![],
        uvs: vec![],
        triangles,
        bsdf: Arc::new(Absorber),
        emitter: None,
        analytic: None,
    }
}

/// Rays from a point outside the object towards random points of its bounding box.
fn rays(count: usize) -> Vec<RaySegment> {
    let mut state = 0x2545f4914f6cdd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let origin = Vec3::new(0.3, 0.5, 4.0);
    (0..count)
        .map(|_| {
            let target = Vec3::new(next() * 2.4 - 1.2, next() * 2.4 - 1.2, next() * 2.4 - 1.2);
            RaySegment { origin, dir: (target - origin).normalize(), t_min: 0.0, t_max: f32::INFINITY }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let batch = rays(4096);
    for (label, n) in [("5k", 72usize), ("500k", 708usize)] {
        let mesh = bumpy_sphere(n);
        let meshes = vec![mesh];
        let tris = meshes[0].triangles.len();
        let mut g = c.benchmark_group(format!("bvh_{label}_{tris}_tris"));
        g.sample_size(10);
        g.bench_function("build", |b| b.iter(|| black_box(ObvhsAccel::new(&meshes))));
        let accel = ObvhsAccel::new(&meshes);
        g.throughput(Throughput::Elements(batch.len() as u64));
        g.bench_with_input(BenchmarkId::new("closest_hit", batch.len()), &batch, |b, rays| {
            b.iter(|| rays.iter().filter(|r| accel.intersect(r).is_some()).count())
        });
        // Shadow rays ending halfway to the far side: a mix of occluded and free segments.
        let shadow: Vec<RaySegment> = batch.iter().map(|r| RaySegment { t_max: 3.0, ..*r }).collect();
        g.bench_with_input(BenchmarkId::new("shadow", shadow.len()), &shadow, |b, rays| {
            b.iter(|| rays.iter().filter(|r| accel.occluded(r)).count())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
