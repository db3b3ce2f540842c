//! The parametric dog as a whole, on the committed model file: `model build` reproduces it,
//! breeds and random samples are plausible and free of self-intersections, every frame of
//! every clip skins without inverted or collapsed triangles, the rest pose skins to the rest
//! mesh, and sampled dogs export as glTF that reads back.

use dynadog::model::build::breeds::BreedLibrary;
use dynadog::model::build::build_model;
use dynadog::model::mesh_checks::self_intersections;
use dynadog::model::sample::{SampleOptions, draw, load_clip, to_gltf};
use dynadog::model::{DEFAULT_MODEL, DogModel};
use dynadog::pose::authoring::CLIP_NAMES;
use dynadog::pose::clip::{Pose, Wrap};
use dynadog::pose::kinematics::Skeleton;
use glam::{Affine3A, Mat3, Vec3};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use std::path::Path;

fn model_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_MODEL)
}

fn model() -> DogModel {
    DogModel::load(&model_path()).expect("the committed model file loads")
}

#[test]
fn model_build_reproduces_the_committed_file_bit_for_bit() {
    let (file, summary) = build_model(&BreedLibrary::bundled().unwrap()).unwrap();
    let committed = std::fs::read(model_path()).unwrap();
    assert!(
        file.to_bytes() == committed,
        "assets/model/dynadog.safetensors is stale: run `cargo run --release -- model build`"
    );
    assert_eq!(summary.dogs, 140);
}

#[test]
fn every_breed_and_a_thousand_samples_are_plausible_and_do_not_self_intersect() {
    let m = model();
    let guard = m.shape.guard.as_ref().expect("a guard");
    for (b, name) in m.shape.breeds.iter().enumerate() {
        let beta = &m.shape.breed_mean[b];
        let (v, j) = m.rest(beta);
        assert!(guard.accepts(&j), "{name}: {:?}", guard.reject_reason(&j));
        let hits = self_intersections(&v, &m.faces);
        assert!(hits.is_empty(), "{name}: {} intersecting triangle pairs", hits.len());
    }
    let mut rng = Pcg64::seed_from_u64(2021);
    let mut breeds_seen = std::collections::HashSet::new();
    let mut bad = Vec::new();
    for i in 0..1000 {
        // Mostly breed-conditioned, a fifth drawn freely.
        let opts = SampleOptions { free_sigma: (i % 5 == 4).then_some(1.0), ..Default::default() };
        let dog = draw(&m, &opts, &mut rng).unwrap();
        let (v, j) = m.rest(&dog.shape);
        assert!(guard.accepts(&j));
        breeds_seen.insert(dog.breed.clone());
        let hits = self_intersections(&v, &m.faces);
        if !hits.is_empty() {
            bad.push((i, dog.breed.clone(), hits.len()));
        }
    }
    assert!(bad.is_empty(), "{} of 1000 samples self-intersect: {:?}", bad.len(), &bad[..bad.len().min(10)]);
    assert!(breeds_seen.len() > 15);
}

/// Triangles that are inverted (the posed face normal points against the rest normal carried
/// by the face's blended skinning transform) or collapsed (under 5% of their rest area).
fn broken_triangles(m: &DogModel, rest: &[Vec3], posed: &[Vec3], skinning: &[Affine3A; 43]) -> Vec<usize> {
    let blended: Vec<Mat3> = m
        .skin_pairs
        .iter()
        .map(|w| w.iter().fold(Mat3::ZERO, |acc, &(j, wt)| acc + Mat3::from(skinning[j as usize].matrix3) * wt))
        .collect();
    let mut out = Vec::new();
    for (t, f) in m.faces.iter().enumerate() {
        let [a, b, c] = f.map(|i| posed[i as usize]);
        let n = (b - a).cross(c - a);
        let [ra, rb, rc] = f.map(|i| rest[i as usize]);
        let rest_n = (rb - ra).cross(rc - ra);
        let carry = f.iter().fold(Mat3::ZERO, |acc, &i| acc + blended[i as usize]);
        if n.dot(carry * rest_n) < 0.0 || n.length() < 0.05 * rest_n.length() {
            out.push(t);
        }
    }
    out
}

/// Linear blend skinning folds the skin where a limb turns far against the trunk (lying,
/// sitting, the play bow, the reach of a gallop): there a few triangles at the shoulder and
/// hip creases (and at elbows and stifles folded flat) invert or collapse, as they do in any LBS rig without corrective shapes. This
/// test measures them on every frame of every clip for six breeds, prints the worst frame of
/// each clip, and fails if any frame has more than `MAX_BROKEN_FRACTION` of its triangles
/// broken or any clip breaks a triangle outside the trunk, neck, back of the head (where the
/// short necks of bulldogs and chihuahuas fold into the skull) and legs above the paws: the
/// muzzle, ears, eyes, tail and paws must stay intact.
const MAX_BROKEN_FRACTION: f64 = 0.03;

#[test]
fn every_frame_of_every_clip_skins_without_tearing_on_extreme_breeds() {
    use dynadog::model::parts::Part;
    let m = model();
    let crease = |p: Part| {
        matches!(
            p,
            Part::Torso
                | Part::Neck
                | Part::Head
                | Part::LfUpper
                | Part::RfUpper
                | Part::LhUpper
                | Part::RhUpper
                | Part::LfLower
                | Part::RfLower
                | Part::LhLower
                | Part::RhLower
        )
    };
    let mut frames_checked = 0;
    let mut worst_overall = 0.0f64;
    let mut elsewhere = Vec::new();
    for breed in ["labrador_retriever", "greyhound", "dachshund", "english_bulldog", "chihuahua", "great_dane"] {
        let b = m.shape.breed_index(breed).unwrap();
        let beta = m.shape.breed_mean[b].clone();
        let (rest, joints) = m.rest(&beta);
        let skeleton = Skeleton::new(joints).unwrap();
        let hip = skeleton.hip_height();
        for name in CLIP_NAMES {
            let clip = load_clip(name).unwrap();
            let mut worst = (0usize, 0usize);
            for f in 0..clip.len() {
                let pose = clip.sample_retargeted(f as f32 * clip.frame_time, Wrap::Clamp, hip);
                let posed = m.posed(&beta, &pose, Affine3A::IDENTITY).unwrap();
                let skinning = skeleton.skinning_transforms(&pose, Affine3A::IDENTITY);
                let broken = broken_triangles(&m, &rest, &posed.positions, &skinning);
                frames_checked += 1;
                if broken.len() > worst.0 {
                    worst = (broken.len(), f);
                }
                for t in broken {
                    if !crease(m.parts[t]) {
                        elsewhere.push(format!("{breed} {name} frame {f}: triangle {t} ({})", m.parts[t].name()));
                    }
                }
            }
            let frac = worst.0 as f64 / m.faces.len() as f64;
            worst_overall = worst_overall.max(frac);
            if worst.0 > 0 {
                println!(
                    "{breed:20} {name:18} worst frame {:3}: {:3} broken triangles ({:.2}%)",
                    worst.1,
                    worst.0,
                    100.0 * frac
                );
            }
        }
    }
    assert!(frames_checked > 5000);
    println!("{frames_checked} frames; worst {:.2}% of the triangles", 100.0 * worst_overall);
    assert!(
        elsewhere.is_empty(),
        "{} broken triangles outside the creases:\n{}",
        elsewhere.len(),
        elsewhere[..elsewhere.len().min(20)].join("\n")
    );
    assert!(worst_overall <= MAX_BROKEN_FRACTION, "worst frame breaks {:.2}% of the triangles", 100.0 * worst_overall);
}

#[test]
fn the_rest_pose_skins_to_the_rest_mesh() {
    let m = model();
    let beta = m.shape.breed_mean[0].clone();
    let posed = m.posed(&beta, &Pose::REST, Affine3A::IDENTITY).unwrap();
    assert_eq!(posed.positions, posed.rest_positions);
    assert_eq!(posed.joints, posed.rest_joints);
}

#[test]
fn texture_samples_are_the_clamped_linear_model() {
    let m = model();
    let t = &m.texture;
    let mut rng = Pcg64::seed_from_u64(3);
    let beta: Vec<f32> = (0..t.len()).map(|_| 3.0 * dynadog::math::sampling::standard_normal(&mut rng)).collect();
    let img = t.synthesize(&beta);
    let mut clamped = 0;
    for i in (0..img.len()).step_by(997) {
        let mut v = t.mean[i] as f32 / 65535.0;
        for (k, b) in beta.iter().enumerate() {
            v += b * t.stddev[k] * t.scales[k] / 127.0 * (t.components[k][i] as f32 - 128.0);
        }
        if !(0.0..=1.0).contains(&v) {
            clamped += 1;
        }
        let expect = (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
        assert!((img[i] as i32 - expect as i32).abs() <= 1, "texel {i}: {} vs {expect}", img[i]);
    }
    assert!(clamped > 0, "3-sigma coefficients should push some texels past [0, 1]");
}

#[test]
fn a_sampled_dog_exports_as_gltf_that_reads_back() {
    let m = model();
    let mut rng = Pcg64::seed_from_u64(9);
    let dog = draw(&m, &SampleOptions { breed: Some("beagle".into()), ..Default::default() }, &mut rng).unwrap();
    let clip = load_clip("trot").unwrap();
    let pose = clip.sample(0.3, Wrap::Loop);
    let glb = to_gltf(&m, &dog, Some((&pose, "trot:0.3")), Some(&clip)).unwrap().to_glb().unwrap();
    let (doc, buffers, images) = gltf::import_slice(&glb).unwrap();
    assert_eq!(doc.skins().next().unwrap().joints().count(), 43);
    assert_eq!(doc.animations().count(), 1);
    assert_eq!(images.len(), 1);
    assert_eq!((images[0].width, images[0].height), (m.texture.size as u32, m.texture.size as u32));
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let n = prim.reader(|b| Some(&buffers[b.index()])).read_positions().unwrap().count();
    assert!(n >= m.shape.vertex_count);
}

#[test]
fn keypoints_of_every_convention_resolve_and_mirror() {
    use dynadog::model::keypoints::{Convention, keypoints};
    let m = model();
    let b = m.shape.breed_index("beagle").unwrap();
    let dog = m.posed(&m.shape.breed_mean[b], &Pose::REST, Affine3A::IDENTITY).unwrap();
    for conv in [Convention::StanfordExtra, Convention::AnimalPose, Convention::Ap10k] {
        let kp = keypoints(&m, &dog, conv);
        assert_eq!(kp.len(), [24, 20, 17][conv as usize]);
        for (name, p) in &kp {
            let p = p.unwrap_or_else(|| panic!("{conv:?} {name} has no source"));
            assert!(p.is_finite());
        }
        // Left keypoints are on the dog's left (+x), right ones mirror them.
        for (name, p) in &kp {
            let lower = name.to_lowercase();
            let x = p.unwrap().x;
            if lower.starts_with("left") || lower.starts_with("l_") {
                assert!(x > 0.0, "{conv:?} {name} at x = {x}");
            } else if lower.starts_with("right") || lower.starts_with("r_") {
                assert!(x < 0.0, "{conv:?} {name} at x = {x}");
            }
        }
    }
    // StanfordExtra: paws on the ground, the nose in front of the eyes, the tail behind.
    let se = keypoints(&m, &dog, Convention::StanfordExtra);
    let at = |n: &str| se.iter().find(|(k, _)| *k == n).unwrap().1.unwrap();
    let ground = dog.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    assert!(at("left_front_paw").y - ground < 0.05 * m.rest(&m.shape.breed_mean[b]).1[2].y);
    assert!(at("nose").z > at("left_eye").z && at("tail_start").z < at("withers").z);
}
