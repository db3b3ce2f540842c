//! Closed-form checks of direct lighting: a point light over a diffuse plane.

use dynadog::render::{RenderOptions, render};
use dynadog::scene::{LoadOptions, load_file};
use glam::{Vec2, Vec3};
use std::path::Path;

#[test]
fn point_light_on_a_diffuse_plane_matches_the_closed_form() {
    let scene = load_file(Path::new("tests/data/point_plane.xml"), &LoadOptions::default()).expect("load");
    let img = render(&scene, &RenderOptions { spp: Some(64), ..Default::default() }).expect("render");
    let (w, h) = (img.width as usize, img.height as usize);
    let light = Vec3::new(0.5, 0.3, 1.2);
    let intensity = Vec3::new(2.0, 3.0, 4.0);
    let rho = Vec3::new(0.8, 0.5, 0.25);
    let (r, g, b) = (img.channel("R").unwrap(), img.channel("G").unwrap(), img.channel("B").unwrap());
    let mut worst = 0.0f32;
    for y in 0..h {
        for x in 0..w {
            // The box filter averages over the pixel: integrate the closed form over it too.
            let mut expected = Vec3::ZERO;
            let n = 8;
            for sy in 0..n {
                for sx in 0..n {
                    let s = Vec2::new(
                        (x as f32 + (sx as f32 + 0.5) / n as f32) / w as f32,
                        (y as f32 + (sy as f32 + 0.5) / n as f32) / h as f32,
                    );
                    let ray = scene.camera.ray(s);
                    let t = -ray.origin.z / ray.dir.z;
                    let p = ray.origin + ray.dir * t;
                    let d = light - p;
                    let cos = d.normalize().z.max(0.0);
                    expected += rho / std::f32::consts::PI * intensity * cos / d.length_squared();
                }
            }
            expected /= (n * n) as f32;
            let i = y * w + x;
            let got = Vec3::new(r[i], g[i], b[i]);
            let rel = ((got - expected).abs() / expected.max(Vec3::splat(1e-3))).max_element();
            worst = worst.max(rel);
        }
    }
    println!("worst relative pixel error {worst:.4}");
    // Only the pixel footprint is sampled (no noise from the light): errors are tiny.
    assert!(worst < 0.02, "worst relative error {worst}");
}
