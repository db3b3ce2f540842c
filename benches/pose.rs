//! Posing one dog: sample a clip, forward kinematics, and linear blend skinning of a mesh the
//! size of the DynaDog template (2,426 vertices, up to four joints each).

use criterion::{Criterion, criterion_group, criterion_main};
use dynadog::pose::authoring::author;
use dynadog::pose::joints::JOINT_COUNT;
use dynadog::pose::{Influences, RootOrientation, Skeleton, Skin, Wrap};
use glam::Vec3;
use std::hint::black_box;

/// A deterministic stand-in mesh: vertices scattered around the joints, each bound to its nearest
/// joint and up to three neighbours.
fn mesh(n: usize, rest: &[Vec3; JOINT_COUNT]) -> (Vec<Vec3>, Vec<Vec3>, Vec<Influences>) {
    let mut pos = Vec::with_capacity(n);
    let mut nrm = Vec::with_capacity(n);
    let mut inf = Vec::with_capacity(n);
    for v in 0..n {
        let j = v % JOINT_COUNT;
        let a = v as f32 * 2.399;
        let offset = Vec3::new(a.cos(), (0.7 * a).sin(), a.sin()) * 0.04;
        pos.push(rest[j] + offset);
        nrm.push(offset.normalize());
        let pairs: Vec<(usize, f32)> = (0..4).map(|k| ((j + k * 5) % JOINT_COUNT, 1.0 / (k + 1) as f32)).collect();
        inf.push(Influences::from_pairs(&pairs).expect("valid weights"));
    }
    (pos, nrm, inf)
}

fn pose_and_skin(c: &mut Criterion) {
    let skeleton = Skeleton::neutral();
    let clip = author("gallop").expect("bundled clip");
    let (pos, nrm, inf) = mesh(2426, skeleton.rest());
    let skin = Skin::new(&pos, &nrm, &inf).expect("valid mesh");
    let root = RootOrientation { yaw: 1.0, pitch: 0.05, roll: -0.03 }.transform(Vec3::new(0.2, 0.0, -1.0));
    let (mut p, mut n) = (Vec::new(), Vec::new());
    let mut t = 0.0f32;
    c.bench_function("pose: sample + kinematics (43 joints)", |b| {
        b.iter(|| {
            t += 0.013;
            let pose = clip.sample_retargeted(black_box(t), Wrap::Loop, 0.45);
            black_box(skeleton.skinning_transforms(&pose, root))
        })
    });
    c.bench_function("pose: sample + kinematics + skin 2426 vertices", |b| {
        b.iter(|| {
            t += 0.013;
            let pose = clip.sample_retargeted(black_box(t), Wrap::Loop, 0.45);
            let s = skeleton.skinning_transforms(&pose, root);
            skin.apply(&s, &mut p, &mut n);
            black_box(p[0])
        })
    });
}

criterion_group!(benches, pose_and_skin);
criterion_main!(benches);
