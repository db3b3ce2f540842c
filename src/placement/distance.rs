//! d_root: how far the dog stands from the camera. DynaDog+T draws the size of the dog's box
//! from real photos (a big box means a near dog) and moves the dog along the camera's axis
//! until its box has that size; we solve for that distance on the projected mesh.
//!
//! The size is the box's longer side as a fraction of the frame along that side
//! (max(w / W, h / H)). Box area would be the other reading, but a real box's area is often out
//! of reach in our 16:9 frame for a dog of another aspect (a sitting dog seen from the front
//! cannot cover 40% of a wide frame): with area, a good share of the draws from the bundled
//! prior could not reach their size (`docs/benchmarks.md`); with the longer side every size up
//! to the frame is reachable.

use super::centre::Rect;
use crate::camera::Perspective;
use glam::{Vec2, Vec3};

/// The box, in normalised image coordinates (0..1, y down), of `points` seen by `cam`; `None`
/// if a point is behind the camera.
pub fn projected_box(cam: &Perspective, points: &[Vec3]) -> Option<Rect> {
    let mut r = Rect { min: Vec2::splat(f32::INFINITY), max: Vec2::splat(f32::NEG_INFINITY) };
    for p in points {
        let q = cam.project(*p)?;
        r.min = r.min.min(q);
        r.max = r.max.max(q);
    }
    (r.min.x <= r.max.x).then_some(r)
}

/// Largest box side, as a fraction of the frame, that a dog may take: keeps a margin so that
/// the placement can still move it and the filter's footprint stays inside.
pub const MAX_SIDE: f32 = 0.96;

/// The longer side of a box as a fraction of the frame.
pub fn box_size(r: &Rect) -> f32 {
    (r.max - r.min).max_element()
}

/// The distance in `bounds` at which the box of `points`, seen by `camera_at(distance)`, has
/// [`box_size`] `size` (clamped to [`MAX_SIDE`]). The size falls as 1/distance for a far
/// object; a few fixed-point steps take care of perspective.
pub fn distance_for_size(camera_at: impl Fn(f32) -> Perspective, points: &[Vec3], size: f32, bounds: [f32; 2]) -> f32 {
    let measure = |d: f32| projected_box(&camera_at(d), points).map(|r| box_size(&r));
    let size = size.clamp(1e-4, MAX_SIDE);
    let mut d = bounds[1].min(bounds[0].max(3.0));
    for _ in 0..12 {
        let Some(s) = measure(d) else {
            // A point behind the camera: step back.
            d = (d * 2.0).min(bounds[1]);
            continue;
        };
        let next = (d * s.max(1e-9) / size).clamp(bounds[0], bounds[1]);
        let done = (next - d).abs() <= 1e-5 * d;
        d = next;
        if done {
            break;
        }
    }
    // Perspective can leave the box a hair too big near the camera: step back until it fits.
    for _ in 0..64 {
        match measure(d) {
            Some(s) if s <= MAX_SIDE => break,
            _ if d >= bounds[1] => break,
            _ => d = (d * 1.01).min(bounds[1]),
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(d: f32) -> Perspective {
        // Looks down -z at the origin from (0, 0, d).
        let to_world =
            crate::math::transform::look_at(glam::DVec3::new(0.0, 0.0, d as f64), glam::DVec3::ZERO, glam::DVec3::Y)
                .unwrap()
                .as_mat4();
        Perspective::new(to_world, 60.0, "x", 455, 256, 0.01, 1e4)
    }

    #[test]
    fn the_box_gets_the_asked_size_and_stays_in_frame() {
        let cube: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32 - 0.5, ((i >> 1) & 1) as f32 - 0.5, ((i >> 2) & 1) as f32 - 0.5) * 0.6)
            .collect();
        for size in [0.05f32, 0.2, 0.5, 0.9] {
            let d = distance_for_size(camera, &cube, size, [0.3, 100.0]);
            let got = box_size(&projected_box(&camera(d), &cube).unwrap());
            assert!((got - size).abs() < 1e-3 * size, "size {size}: got {got} at {d}");
        }
        // More than the frame holds gives the nearest distance that fits.
        let d = distance_for_size(camera, &cube, 1.5, [0.3, 100.0]);
        assert!(box_size(&projected_box(&camera(d), &cube).unwrap()) <= MAX_SIDE + 1e-4);
        // Bounds win.
        assert_eq!(distance_for_size(camera, &cube, 1e-4, [0.3, 5.0]), 5.0);
    }
}
