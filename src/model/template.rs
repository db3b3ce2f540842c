//! The template mesh of the parametric dog: the cage of a morphology, subdivided, with parts,
//! UV atlas, skinning weights and landmarks.

use super::cage::build_cage;
use super::landmarks::Landmark;
use super::morphology::{Morphology, rest_joints};
use super::parts::Part;
use super::quad_mesh::Site;
use super::skeleton::JOINT_COUNT;
use super::subdivision::catmull_clark;
use super::weights::{VertexWeights, skinning_weights};
use crate::error::{Error, Result};
use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// Subdivision level of the base template (about 2,400 vertices, the paper's size).
pub const BASE_LEVEL: u32 = 1;
/// Subdivision level for close-ups (four times the triangles of the base).
pub const FINE_LEVEL: u32 = 2;
/// Highest level accepted by [`build_template`].
pub const MAX_LEVEL: u32 = 3;

/// A dog template: a closed genus-0 triangle mesh in the rest pose, with labels.
///
/// Every morphology at one level yields the same vertex count, triangles, UV triangles, parts,
/// charts and landmark triangles; only positions, UV coordinates, joints and weights differ.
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

/// Builds the template of morphology `m` at subdivision `level` ([`BASE_LEVEL`],
/// [`FINE_LEVEL`], or 0 for the cage; at most [`MAX_LEVEL`]).
pub fn build_template(m: &Morphology, level: u32) -> Result<Template> {
    if level > MAX_LEVEL {
        return Err(Error::msg(format!("template level {level} is above the maximum {MAX_LEVEL}")));
    }
    let joints = rest_joints(m)?;
    let cage = build_cage(m, &joints);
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
    let (triangles, owner) = mesh.triangles();
    let parts: Vec<Part> = owner.iter().map(|&f| mesh.parts[f as usize]).collect();
    let charts: Vec<u32> = owner.iter().map(|&f| mesh.charts[f as usize]).collect();
    // UV corners: quad corners (0, 1, 2) and (0, 2, 3), shared by value within a chart.
    let mut uvs: Vec<Vec2> = Vec::new();
    let mut uv_index: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut uv_triangles = Vec::with_capacity(triangles.len());
    for (f, uv) in mesh.corner_uvs.iter().enumerate() {
        let mut idx = [0u32; 4];
        for (i, p) in uv.iter().enumerate() {
            let key = (mesh.charts[f], p.x.to_bits(), p.y.to_bits());
            idx[i] = *uv_index.entry(key).or_insert_with(|| {
                uvs.push(*p);
                (uvs.len() - 1) as u32
            });
        }
        uv_triangles.push([idx[0], idx[1], idx[2]]);
        uv_triangles.push([idx[0], idx[2], idx[3]]);
    }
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
