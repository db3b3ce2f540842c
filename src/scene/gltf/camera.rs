//! The camera of a glTF scene: one of the file's perspective cameras (by `--camera`, else the
//! first), a `--lookat` camera, or, without either, a view of everything from +Z (glTF's front
//! of an asset) with a 40 degree vertical field of view. glTF cameras look down their -Z with
//! +Y up; the image is `GltfOptions::width` wide and, unless given, as high as the camera's
//! aspect ratio (else 4:3) makes it.

use super::document::Document;
use super::nodes::PosedNodes;
use super::options::GltfOptions;
use crate::camera::Perspective;
use crate::error::Result;
use crate::shape::Mesh;
use glam::Vec3;

/// The camera and the image size.
pub fn choose(
    doc: &Document,
    opts: &GltfOptions,
    nodes: &PosedNodes,
    meshes: &[&Mesh],
) -> Result<(Perspective, u32, u32)> {
    let cameras: Vec<(usize, gltf::Camera)> = nodes
        .drawn
        .iter()
        .filter_map(|&ni| doc.doc.nodes().nth(ni).and_then(|n| n.camera().map(|c| (ni, c))))
        .collect();
    let chosen = match opts.camera {
        Some(i) => Some(cameras.get(i).ok_or_else(|| {
            doc.error(format!(
                "--camera {i}: the scene has {} camera{}",
                cameras.len(),
                if cameras.len() == 1 { "" } else { "s" }
            ))
        })?),
        None => cameras.first(),
    };
    let mut yfov = 40f32.to_radians();
    let mut aspect = None;
    let mut clip = (0.01f32, 1.0e4f32);
    if let Some((_, cam)) = chosen {
        match cam.projection() {
            gltf::camera::Projection::Perspective(p) => {
                yfov = p.yfov();
                aspect = p.aspect_ratio();
                clip = (p.znear(), p.zfar().unwrap_or(1.0e4));
            }
            gltf::camera::Projection::Orthographic(_) => {
                return Err(doc.error(format!("camera {}: orthographic cameras are not supported", cam.index())));
            }
        }
        if !(yfov > 0.0 && yfov < std::f32::consts::PI) || aspect.is_some_and(|a| !(a > 0.0 && a.is_finite())) {
            return Err(doc.error(format!("camera {}: yfov must be in (0, pi) and aspectRatio positive", cam.index())));
        }
        if !(clip.0 > 0.0 && clip.1 > clip.0) {
            return Err(doc.error(format!("camera {}: need 0 < znear < zfar", cam.index())));
        }
    }
    let width = opts.width;
    let height =
        opts.height.unwrap_or_else(|| ((width as f32 / aspect.unwrap_or(4.0 / 3.0)).round() as u32).clamp(1, 16384));
    let (origin, target, up) = match (opts.lookat, chosen) {
        (Some((o, t)), _) => {
            let dir = (t - o).normalize_or_zero();
            (o, t, if dir.cross(Vec3::Y).length() < 1e-4 { Vec3::Z } else { Vec3::Y })
        }
        (None, Some((ni, _))) => {
            let m = nodes.world[*ni];
            let o = m.transform_point3(Vec3::ZERO);
            let fwd = m.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
            let up = m.transform_vector3(Vec3::Y).normalize_or_zero();
            (o, o + fwd, up)
        }
        (None, None) => {
            // Frame everything from the front (+Z, glTF's front of an asset).
            let all: Vec<Vec3> = meshes.iter().flat_map(|m| m.positions.iter().copied()).collect();
            if all.is_empty() {
                return Err(doc.error("the scene has no triangles to frame (give --lookat)"));
            }
            let (lo, hi) = crate::math::bounds(&all);
            let c = (lo + hi) * 0.5;
            let r = ((hi - lo).length() * 0.5).max(1e-3);
            let d = r / (yfov * 0.5).sin();
            clip = (d * 1e-3, d * 10.0 + r);
            (c + Vec3::new(0.0, 0.0, d), c, Vec3::Y)
        }
    };
    let to_world = crate::math::transform::look_at(origin.as_dvec3(), target.as_dvec3(), up.as_dvec3())
        .filter(|m| m.is_finite() && (target - origin).length() > 0.0)
        .ok_or_else(|| doc.error("the camera's position, direction and up do not give a view"))?
        .as_mat4();
    let camera = Perspective::new(to_world, yfov.to_degrees(), "y", width, height, clip.0, clip.1);

    Ok((camera, width, height))
}
