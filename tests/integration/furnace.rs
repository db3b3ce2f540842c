//! Analytic check of the whole light-transport loop: in a white furnace every pixel is 1.

use dynadog::render::{RenderOptions, render};
use dynadog::scene::{LoadOptions, load_file};
use std::path::Path;

#[test]
fn white_furnace_renders_one_within_half_a_percent() {
    let scene = load_file(Path::new("tests/data/furnace.xml"), &LoadOptions::default()).expect("load");
    let img = render(&scene, &RenderOptions { spp: Some(256), ..Default::default() }).expect("render");
    for ch in ["R", "G", "B"] {
        let plane = img.channel(ch).unwrap();
        let mean = plane.iter().map(|&v| v as f64).sum::<f64>() / plane.len() as f64;
        println!("{ch}: image mean {mean:.5}");
        assert!((mean - 1.0).abs() < 0.005, "{ch}: mean {mean} is not 1 within 0.5%");
        // Per pixel: the estimate's noise is small at 256 spp, and no pixel may be biased.
        let worst = plane.iter().map(|&v| (v - 1.0).abs()).fold(0.0f32, f32::max);
        println!("{ch}: worst pixel deviation {worst:.4}");
        assert!(worst < 0.15, "{ch}: a pixel deviates by {worst}");
    }
    assert!(img.planes.iter().all(|p| p.iter().all(|v| v.is_finite())));
}
