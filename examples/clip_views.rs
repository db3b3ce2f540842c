//! Stick-figure contact sheets of the bundled motion clips, for looking at the poses.
//!
//!     cargo run --release --example clip_views -- OUT_DIR [CLIP...] [--frames N] [--over SECONDS]
//!
//! One PNG per clip: columns are frames evenly spread over the clip (or its first SECONDS), rows are the side view
//! (dog facing right), the front view (dog facing the viewer, its left on the right) and the top
//! view (facing right, its left up). Left-side bones are red, right-side blue, the midline black;
//! the grey line is the ground (y = 0).

use std::path::PathBuf;

use dynadog::pose::authoring::{CLIP_NAMES, author};
use dynadog::pose::joints::{JOINT_COUNT, JOINT_NAMES, parent};
use dynadog::pose::{Skeleton, Wrap};
use glam::{Affine3A, Vec3};
use image::{Rgb, RgbImage};

const PANEL: u32 = 200;
/// Pixels per metre.
const SCALE: f32 = 150.0;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(out) = args.next().map(PathBuf::from) else {
        eprintln!("usage: clip_views OUT_DIR [CLIP...] [--frames N] [--over SECONDS]");
        std::process::exit(2);
    };
    let mut names = Vec::new();
    let mut columns = 4usize;
    let mut over = None;
    while let Some(a) = args.next() {
        if a == "--frames" {
            columns = args.next().and_then(|n| n.parse().ok()).unwrap_or(4).max(1);
        } else if a == "--over" {
            over = args.next().and_then(|n| n.parse::<f32>().ok());
        } else {
            names.push(a);
        }
    }
    if names.is_empty() {
        names = CLIP_NAMES.iter().map(|s| s.to_string()).collect();
    }
    std::fs::create_dir_all(&out).expect("create the output directory");
    let skeleton = Skeleton::neutral();
    for name in names {
        let Some(clip) = author(&name) else {
            eprintln!("unknown clip {name}");
            continue;
        };
        let mut img = RgbImage::from_pixel(PANEL * columns as u32, PANEL * 3, Rgb([255, 255, 255]));
        for c in 0..columns {
            let t = over.unwrap_or(clip.duration()) * c as f32 / columns as f32;
            let joints = skeleton.joint_positions(&clip.sample(t, Wrap::Loop), Affine3A::IDENTITY);
            for view in 0..3 {
                draw_panel(&mut img, c as u32 * PANEL, view as u32 * PANEL, view, &joints);
            }
        }
        let path = out.join(format!("{name}.png"));
        img.save(&path).expect("write the PNG");
        println!("{}", path.display());
    }
}

/// Projects to panel pixels: side (z, y), front (x, y), top (z, x).
fn project(view: usize, p: Vec3) -> (f32, f32) {
    let (u, v, v0) = match view {
        0 => (p.z, p.y, 0.15),
        1 => (-p.x, p.y, 0.15),
        _ => (p.z, p.x, 0.5),
    };
    (PANEL as f32 * 0.5 + u * SCALE, PANEL as f32 * (1.0 - v0) - v * SCALE)
}

fn draw_panel(img: &mut RgbImage, x0: u32, y0: u32, view: usize, joints: &[Vec3; JOINT_COUNT]) {
    // Frame and ground.
    for i in 0..PANEL {
        put(img, x0 + i, y0, Rgb([200, 200, 200]));
        put(img, x0, y0 + i, Rgb([200, 200, 200]));
    }
    if view < 2 {
        let (_, gy) = project(view, Vec3::ZERO);
        line(img, x0, y0, (0.0, gy), (PANEL as f32, gy), Rgb([160, 160, 160]));
    }
    for j in 1..JOINT_COUNT {
        let p = parent(j).unwrap();
        let colour = match JOINT_NAMES[j].as_bytes()[0] {
            b'l' => Rgb([220, 30, 30]),
            b'r' if JOINT_NAMES[j] != "root" => Rgb([30, 60, 220]),
            _ => Rgb([0, 0, 0]),
        };
        line(img, x0, y0, project(view, joints[p]), project(view, joints[j]), colour);
    }
}

fn put(img: &mut RgbImage, x: u32, y: u32, c: Rgb<u8>) {
    if x < img.width() && y < img.height() {
        img.put_pixel(x, y, c);
    }
}

/// A two-pixel-wide line clipped to the panel at (x0, y0).
fn line(img: &mut RgbImage, x0: u32, y0: u32, a: (f32, f32), b: (f32, f32), c: Rgb<u8>) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
    for s in 0..=steps {
        let t = s as f32 / steps as f32;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            let (px, py) = (x + dx - 0.5, y + dy - 0.5);
            if px >= 0.0 && py >= 0.0 && px < PANEL as f32 && py < PANEL as f32 {
                put(img, x0 + px as u32, y0 + py as u32, c);
            }
        }
    }
}
