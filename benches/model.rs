//! One dog of the parametric model, end to end at the base level: shape synthesis (PCA over
//! vertices and joints), the coat texture T' = clamp(E beta + mean), a pose sampled from a clip,
//! and linear blend skinning with normals. Target: under 2 ms per dog.
//!
//! Run: `cargo bench --bench model` (needs assets/model/dynadog.safetensors: `model build`).

use criterion::{Criterion, criterion_group, criterion_main};
use dynadog::model::DogModel;
use dynadog::model::sample::load_clip;
use dynadog::pose::Wrap;
use glam::Affine3A;
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(dynadog::model::DEFAULT_MODEL);
    let model = DogModel::load(&path).expect("model file (run `dynadog model build`)");
    let clip = load_clip("trot").unwrap();
    let shape: Vec<f32> = (0..model.shape.len()).map(|k| 0.3 * ((k as f32) * 1.7).sin()).collect();
    let texture: Vec<f32> = (0..model.texture.len()).map(|k| 0.5 * ((k as f32) * 2.3).cos()).collect();
    let mut g = c.benchmark_group("dog");
    g.bench_function("shape_pose_skin", |b| {
        b.iter(|| {
            let pose = clip.sample(0.37, Wrap::Loop);
            black_box(model.posed(black_box(&shape), &pose, Affine3A::IDENTITY).unwrap())
        })
    });
    g.bench_function("texture_512", |b| b.iter(|| black_box(model.texture.synthesize(black_box(&texture)))));
    g.bench_function("whole_dog", |b| {
        b.iter(|| {
            let pose = clip.sample(0.37, Wrap::Loop);
            let dog = model.posed(black_box(&shape), &pose, Affine3A::IDENTITY).unwrap();
            let tex = model.texture.synthesize(black_box(&texture));
            black_box((dog, tex))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
