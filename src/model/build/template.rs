//! The template mesh of the parametric dog: the cage of a morphology, subdivided, with parts,
//! UV atlas, skinning weights and landmarks.

use super::cage::build_cage;
use super::morphology::{Morphology, rest_joints};
use super::quad_mesh::{QuadMesh, Site};
use super::subdivision::catmull_clark;
use super::weights::{VertexWeights, skinning_weights};
use crate::error::{Error, Result};
use crate::model::landmarks::Landmark;
use crate::model::parts::Part;
use crate::pose::joints::JOINT_COUNT;
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::sync::OnceLock;

/// Subdivision level of the base template (about 2,400 vertices, the paper's size).
pub const BASE_LEVEL: u32 = 1;
/// Subdivision level for close-ups (four times the triangles of the base).
pub const FINE_LEVEL: u32 = 2;
/// Highest level accepted by [`build_template`].
pub const MAX_LEVEL: u32 = 3;

/// A dog template: a closed genus-0 triangle mesh in the rest pose, with labels.
///
/// Every morphology at one level yields the same vertex count, triangles, UV atlas (UVs and
/// UV triangles, laid out on the default dog), parts, charts and landmark triangles; only
/// positions, joints and weights differ.
#[derive(Clone, Debug, PartialEq)]
pub struct Template {
    /// The morphology it was built from.
    pub morphology: Morphology,
    /// Subdivision level (0 = the cage itself).
    pub level: u32,
    /// Rest joint positions ([`rest_joints`]).
    pub joints: [Vec3; JOINT_COUNT],
    /// Vertex positions, metres, model space.
    pub positions: Vec<Vec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// UV coordinates in [0, 1]^2 (seams duplicate UVs, not positions).
    pub uvs: Vec<Vec2>,
    /// Per triangle, indices into `uvs` for its corners.
    pub uv_triangles: Vec<[u32; 3]>,
    /// Part of each triangle.
    pub parts: Vec<Part>,
    /// UV chart of each triangle.
    pub charts: Vec<u32>,
    /// Skinning weights per vertex.
    pub weights: Vec<VertexWeights>,
    /// Named surface landmarks.
    pub landmarks: Vec<Landmark>,
}

impl Template {
    /// The landmark called `name`.
    pub fn landmark(&self, name: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.name == name)
    }

    /// Triangle indices of `part`.
    pub fn part_triangles(&self, part: Part) -> Vec<u32> {
        (0..self.triangles.len() as u32).filter(|&t| self.parts[t as usize] == part).collect()
    }

    /// Per-vertex unit normals (area-weighted).
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut n = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let fnrm = (b - a).cross(c - a);
            for &i in t {
                n[i as usize] += fnrm;
            }
        }
        n.into_iter().map(|v| v.normalize_or_zero()).collect()
    }
}

/// The UV atlas of one level, shared by every morphology so that one texture fits all dogs.
struct Atlas {
    uvs: Vec<Vec2>,
    uv_triangles: Vec<[u32; 3]>,
}

static ATLAS: [OnceLock<Atlas>; MAX_LEVEL as usize + 1] = [const { OnceLock::new() }; MAX_LEVEL as usize + 1];

/// The cage of `m` subdivided `level` times, with its landmark sites followed through.
fn subdivided(
    m: &Morphology,
    joints: &[Vec3; JOINT_COUNT],
    level: u32,
) -> Result<(QuadMesh, Vec<(&'static str, Site)>)> {
    let cage = build_cage(m, joints);
    let mut mesh = cage.mesh;
    let mut sites: Vec<(&'static str, Site)> = cage.landmarks;
    for _ in 0..level {
        let sub = catmull_clark(&mesh)?;
        for (name, site) in sites.iter_mut() {
            let v =
                sub.site_vertex(*site).ok_or_else(|| Error::msg(format!("landmark {name} is lost in subdivision")))?;
            *site = Site::Vertex(v);
        }
        mesh = sub.mesh;
    }
    Ok((mesh, sites))
}

/// Scales each chart of `mesh` so that its UV area equals its surface area (equal texel
/// density for all charts on the default dog), packs them, and indexes the corner UVs.
fn make_atlas(mesh: &QuadMesh) -> Atlas {
    let mut m = mesh.clone();
    let n = m.chart_count();
    let (mut uv_area, mut xyz_area) = (vec![0.0f64; n], vec![0.0f64; n]);
    for (f, q) in m.quads.iter().enumerate() {
        let uv = m.corner_uvs[f];
        let p = q.map(|v| m.positions[v as usize]);
        let c = m.charts[f] as usize;
        uv_area[c] +=
            0.5 * ((uv[1] - uv[0]).perp_dot(uv[2] - uv[0]) + (uv[2] - uv[0]).perp_dot(uv[3] - uv[0])).abs() as f64;
        xyz_area[c] +=
            0.5 * ((p[1] - p[0]).cross(p[2] - p[0]).length() + (p[2] - p[0]).cross(p[3] - p[0]).length()) as f64;
    }
    let scale: Vec<f32> =
        (0..n).map(|c| if uv_area[c] > 0.0 { (xyz_area[c] / uv_area[c]).sqrt() as f32 } else { 1.0 }).collect();
    for (f, uv) in m.corner_uvs.iter_mut().enumerate() {
        for p in uv.iter_mut() {
            *p *= scale[m.charts[f] as usize];
        }
    }
    super::uv::pack_charts(&mut m);
    // Corners (0, 1, 2) and (0, 2, 3) of each quad, shared by value within a chart.
    let mut uvs: Vec<Vec2> = Vec::new();
    let mut index: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut uv_triangles = Vec::with_capacity(m.quads.len() * 2);
    for (f, uv) in m.corner_uvs.iter().enumerate() {
        let mut idx = [0u32; 4];
        for (i, p) in uv.iter().enumerate() {
            let key = (m.charts[f], p.x.to_bits(), p.y.to_bits());
            idx[i] = *index.entry(key).or_insert_with(|| {
                uvs.push(*p);
                (uvs.len() - 1) as u32
            });
        }
        uv_triangles.push([idx[0], idx[1], idx[2]]);
        uv_triangles.push([idx[0], idx[2], idx[3]]);
    }
    Atlas { uvs, uv_triangles }
}

/// The shared atlas of `level`, made once from the default dog.
fn atlas(level: u32) -> Result<&'static Atlas> {
    let slot = &ATLAS[level as usize];
    if let Some(a) = slot.get() {
        return Ok(a);
    }
    let d = Morphology::default();
    let (mesh, _) = subdivided(&d, &rest_joints(&d)?, level)?;
    Ok(slot.get_or_init(|| make_atlas(&mesh)))
}

/// Builds the template of morphology `m` at subdivision `level` ([`BASE_LEVEL`],
/// [`FINE_LEVEL`], or 0 for the cage; at most [`MAX_LEVEL`]).
pub fn build_template(m: &Morphology, level: u32) -> Result<Template> {
    if level > MAX_LEVEL {
        return Err(Error::msg(format!("template level {level} is above the maximum {MAX_LEVEL}")));
    }
    let joints = rest_joints(m)?;
    let (mesh, sites) = subdivided(m, &joints, level)?;
    let (triangles, owner) = mesh.triangles();
    let parts: Vec<Part> = owner.iter().map(|&f| mesh.parts[f as usize]).collect();
    let charts: Vec<u32> = owner.iter().map(|&f| mesh.charts[f as usize]).collect();
    let atlas = atlas(level)?;
    let (uvs, uv_triangles) = (atlas.uvs.clone(), atlas.uv_triangles.clone());
    let mut landmarks = Vec::with_capacity(sites.len());
    for (name, site) in sites {
        let v = match site {
            Site::Vertex(v) => v,
            // Only at level 0 can a site still be an edge or face centre: take a corner of it.
            Site::Edge(a, _) => a,
            Site::Face(f) => mesh.quads[f as usize][0],
        };
        landmarks.push(
            Landmark::at_vertex(name, v, &triangles)
                .ok_or_else(|| Error::msg(format!("landmark {name} has no triangle")))?,
        );
    }
    // Diffusion steps grow with the level so that the blend has the same width on the surface.
    let smoothing = 20 * 4usize.pow(level.saturating_sub(1));
    let weights = skinning_weights(&mesh.positions, &triangles, &parts, &joints, smoothing);
    Ok(Template {
        morphology: *m,
        level,
        joints,
        positions: mesh.positions,
        triangles,
        uvs,
        uv_triangles,
        parts,
        charts,
        weights,
        landmarks,
    })
}
