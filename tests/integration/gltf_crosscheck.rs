//! The glTF reader against an independent reference: the project's own skinned, animated dog
//! (`tests/gltf/reference/dachshund_trot.glb`) posed at three times of its trot by
//! `tests/gltf/reference/make_references.py` (numpy: its own GLB parser, animation sampling,
//! node hierarchy and skinning, written out as OBJ) and rendered by Mitsuba 3.9.1; dynadog
//! renders the GLB itself at the same times with the same camera and light, and the two must
//! agree under the Mitsuba suite's statistical test ([`common::stats`]).
//!
//! The power check: the same view posed 0.05 s later must fail.
//!
//! ```text
//! cargo test --release --test integration gltf_crosscheck:: -- --show-output
//! ```

use crate::common;

use common::stats::{self, RgbImage, Thresholds};
use dynadog::output::exr::read_exr;
use dynadog::render::{RenderOptions, render};
use dynadog::scene::gltf::{Environment, GltfOptions, load};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// Samples per pixel of each of dynadog's two renders (the references have 4096 per half).
const SPP: u32 = 256;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/reference")
}

struct Manifest {
    width: u32,
    height: u32,
    origin: Vec3,
    target: Vec3,
    environment: f32,
    poses: Vec<(String, f32)>,
}

fn manifest() -> Manifest {
    let text = std::fs::read_to_string(dir().join("manifest.json")).expect("manifest.json");
    let j: serde_json::Value = serde_json::from_str(&text).expect("manifest.json parses");
    let v3 = |k: &str| {
        let a = j[k].as_array().unwrap_or_else(|| panic!("manifest: {k}"));
        Vec3::new(a[0].as_f64().unwrap() as f32, a[1].as_f64().unwrap() as f32, a[2].as_f64().unwrap() as f32)
    };
    assert_eq!(j["fov_y"].as_f64(), Some(40.0), "the default vertical fov of a glTF scene without a camera");
    Manifest {
        width: j["width"].as_u64().unwrap() as u32,
        height: j["height"].as_u64().unwrap() as u32,
        origin: v3("origin"),
        target: v3("target"),
        environment: j["environment"].as_f64().unwrap() as f32,
        poses: j["poses"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p["name"].as_str().unwrap().to_string(), p["time"].as_f64().unwrap() as f32))
            .collect(),
    }
}

fn rgb(img: &dynadog::film::FilmImage) -> RgbImage {
    let get = |n: &str| img.channel(n).unwrap_or_else(|| panic!("no channel {n}"));
    RgbImage::from_f32(img.width as usize, img.height as usize, get("R"), get("G"), get("B"))
}

/// dynadog's two renders of the GLB at `time`, the view of the manifest.
fn render_pose(m: &Manifest, time: f32, index: u64) -> [RgbImage; 2] {
    let opts = GltfOptions {
        time: Some(time),
        lookat: Some((m.origin, m.target)),
        environment: Some(Environment::Constant(Vec3::splat(m.environment))),
        width: m.width,
        height: Some(m.height),
        spp: SPP,
        ..Default::default()
    };
    let scene = load(&dir().join("dachshund_trot.glb"), &opts).expect("the GLB loads").scene;
    [0x9100_0000 + index, 0x9200_0000_0000 + index].map(|seed| {
        let img = render(&scene, &RenderOptions { seed: Some(seed), ..Default::default() }).expect("renders");
        rgb(&img)
    })
}

fn reference(name: &str) -> [RgbImage; 2] {
    ["a", "b"].map(|h| {
        let p = dir().join(format!("{name}.{h}.exr"));
        rgb(&read_exr(&p).unwrap_or_else(|e| panic!("{}: {e} (run make_references.py)", p.display())))
    })
}

#[test]
fn posed_dog_matches_mitsuba_on_the_independently_skinned_obj() {
    let m = manifest();
    assert_eq!(m.poses.len(), 3);
    let mut failures = Vec::new();
    for (i, (name, time)) in m.poses.iter().enumerate() {
        let d = render_pose(&m, *time, i as u64);
        let r = reference(name);
        let report = stats::compare(&d[0], &d[1], &r[0], &r[1], &Thresholds::default());
        println!("{name} (t = {time} s) {SPP} spp x2: {report}");
        if !report.passed() {
            failures.push(format!("{name}: {}", report.failures.join("; ")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join(" | "));
}

#[test]
fn a_pose_fifty_milliseconds_off_fails() {
    let m = manifest();
    let (name, time) = &m.poses[1];
    let d = render_pose(&m, time + 0.05, 1);
    let r = reference(name);
    let report = stats::compare(&d[0], &d[1], &r[0], &r[1], &Thresholds::default());
    println!("{name} posed at t = {} s instead of {time} s: {report}", time + 0.05);
    assert!(!report.passed(), "a pose 50 ms off went unnoticed: {report}");
}
