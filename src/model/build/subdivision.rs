//! Catmull–Clark subdivision of a closed quad mesh (Catmull and Clark 1978), carrying parts,
//! charts and UVs to the children.
//!
//! New vertices are numbered old vertices first (same indices), then one per edge (in order of
//! first appearance), then one per face (in face order), so that the numbering depends on the
//! connectivity alone and every dog's mesh has the same topology.

use super::quad_mesh::{QuadMesh, Site};
use crate::error::{Error, Result};
use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// One subdivision step's result, with what is needed to follow cage points through it.
#[derive(Clone, Debug)]
pub struct Subdivided {
    /// The refined mesh: four quads per quad.
    pub mesh: QuadMesh,
    /// Index of each undirected edge `(min, max)` of the coarse mesh.
    edges: HashMap<(u32, u32), u32>,
    /// Vertex count of the coarse mesh.
    coarse_vertices: u32,
}

impl Subdivided {
    /// The refined vertex that sits at `site` of the coarse mesh.
    pub fn site_vertex(&self, site: Site) -> Option<u32> {
        let e = self.edges.len() as u32;
        match site {
            Site::Vertex(v) => (v < self.coarse_vertices).then_some(v),
            Site::Edge(a, b) => self.edges.get(&(a.min(b), a.max(b))).map(|&i| self.coarse_vertices + i),
            Site::Face(f) => {
                let f_count = self.mesh.quads.len() as u32 / 4;
                (f < f_count).then_some(self.coarse_vertices + e + f)
            }
        }
    }
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// One Catmull–Clark step. The mesh must be closed and manifold (every edge in exactly two
/// quads); otherwise an error.
pub fn catmull_clark(m: &QuadMesh) -> Result<Subdivided> {
    let nv = m.positions.len();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    // Per edge: its two endpoints and the faces on either side.
    let mut edge_ends: Vec<(u32, u32)> = Vec::new();
    let mut edge_faces: Vec<Vec<u32>> = Vec::new();
    let mut face_edges: Vec<[u32; 4]> = Vec::with_capacity(m.quads.len());
    for (f, q) in m.quads.iter().enumerate() {
        let mut fe = [0u32; 4];
        for i in 0..4 {
            let (a, b) = (q[i], q[(i + 1) % 4]);
            if a as usize >= nv || b as usize >= nv || a == b {
                return Err(Error::msg(format!("subdivision: quad {f} has a bad vertex index")));
            }
            let id = *edges.entry(key(a, b)).or_insert_with(|| {
                edge_ends.push(key(a, b));
                edge_faces.push(Vec::new());
                (edge_ends.len() - 1) as u32
            });
            edge_faces[id as usize].push(f as u32);
            fe[i] = id;
        }
        face_edges.push(fe);
    }
    if let Some(i) = edge_faces.iter().position(|fs| fs.len() != 2) {
        return Err(Error::msg(format!(
            "subdivision: edge {:?} is in {} faces; the mesh must be closed and manifold",
            edge_ends[i],
            edge_faces[i].len()
        )));
    }

    let p = &m.positions;
    let face_pts: Vec<Vec3> = m
        .quads
        .iter()
        .map(|q| (p[q[0] as usize] + p[q[1] as usize] + p[q[2] as usize] + p[q[3] as usize]) * 0.25)
        .collect();
    let edge_pts: Vec<Vec3> = edge_ends
        .iter()
        .zip(&edge_faces)
        .map(|(&(a, b), fs)| {
            (p[a as usize] + p[b as usize] + face_pts[fs[0] as usize] + face_pts[fs[1] as usize]) * 0.25
        })
        .collect();

    // Vertex points: (F + 2R + (n - 3) P) / n, with F the mean of the adjacent face points and R
    // the mean of the adjacent edge midpoints; sums taken in face order for determinism.
    let mut f_sum = vec![Vec3::ZERO; nv];
    let mut valence = vec![0u32; nv];
    let mut r_sum = vec![Vec3::ZERO; nv];
    for (f, q) in m.quads.iter().enumerate() {
        for &v in q {
            f_sum[v as usize] += face_pts[f];
            valence[v as usize] += 1;
        }
    }
    for &(a, b) in &edge_ends {
        let mid = (p[a as usize] + p[b as usize]) * 0.5;
        r_sum[a as usize] += mid;
        r_sum[b as usize] += mid;
    }
    let mut positions = Vec::with_capacity(nv + edge_pts.len() + face_pts.len());
    for v in 0..nv {
        let n = valence[v] as f32;
        if valence[v] < 3 {
            return Err(Error::msg(format!("subdivision: vertex {v} has valence {}", valence[v])));
        }
        positions.push((f_sum[v] / n + 2.0 * r_sum[v] / n + (n - 3.0) * p[v]) / n);
    }
    positions.extend_from_slice(&edge_pts);
    positions.extend_from_slice(&face_pts);

    let (ev, fv) = (nv as u32, (nv + edge_pts.len()) as u32);
    let mut quads = Vec::with_capacity(m.quads.len() * 4);
    let mut parts = Vec::with_capacity(m.quads.len() * 4);
    let mut charts = Vec::with_capacity(m.quads.len() * 4);
    let mut corner_uvs = Vec::with_capacity(m.quads.len() * 4);
    for (f, q) in m.quads.iter().enumerate() {
        let fe = face_edges[f];
        let uv = m.corner_uvs[f];
        let centre: Vec2 = (uv[0] + uv[1] + uv[2] + uv[3]) * 0.25;
        for i in 0..4 {
            let prev = (i + 3) % 4;
            quads.push([q[i], ev + fe[i], fv + f as u32, ev + fe[prev]]);
            corner_uvs.push([uv[i], (uv[i] + uv[(i + 1) % 4]) * 0.5, centre, (uv[prev] + uv[i]) * 0.5]);
            parts.push(m.parts[f]);
            charts.push(m.charts[f]);
        }
    }
    Ok(Subdivided { mesh: QuadMesh { positions, quads, parts, charts, corner_uvs }, edges, coarse_vertices: nv as u32 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::parts::Part;

    /// A unit cube as six quads, outward.
    fn cube() -> QuadMesh {
        let positions: Vec<Vec3> =
            (0..8).map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32) - 0.5).collect();
        let quads = vec![[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let n = quads.len();
        QuadMesh {
            positions,
            quads,
            parts: vec![Part::Torso; n],
            charts: (0..n as u32).collect(),
            corner_uvs: vec![[Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]; n],
        }
    }

    #[test]
    fn cube_subdivides_to_the_known_rule() {
        let s = catmull_clark(&cube()).unwrap();
        assert_eq!(s.mesh.positions.len(), 8 + 12 + 6);
        assert_eq!(s.mesh.quads.len(), 24);
        // A cube corner (valence 3): F = mean of three face centres = (1/6, 1/6, 1/6), R = mean
        // of three edge midpoints = (1/3, 1/3, 1/3), so (F + 2R) / 3 = 5/18 on each axis.
        let c = s.mesh.positions[7];
        assert!((c - Vec3::splat(5.0 / 18.0)).abs().max_element() < 1e-6, "{c}");
        // Face point of face 1 (z = +0.5) stays at its centre; edge points at (F1+F2+A+B)/4.
        assert_eq!(s.site_vertex(Site::Face(1)), Some(8 + 12 + 1));
        let e = s.site_vertex(Site::Edge(5, 7)).unwrap();
        assert!((s.mesh.positions[e as usize] - Vec3::new(0.375, 0.0, 0.375)).length() < 1e-6);
    }

    #[test]
    fn open_mesh_is_an_error() {
        let mut m = cube();
        m.quads.pop();
        m.parts.pop();
        m.charts.pop();
        m.corner_uvs.pop();
        assert!(catmull_clark(&m).is_err());
    }
}
