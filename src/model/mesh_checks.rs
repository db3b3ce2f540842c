//! Checks of a triangle mesh: closed, manifold, consistently wound outwards, genus 0, no
//! degenerate triangles, no self-intersections (triangle-triangle tests over a uniform grid).

use crate::error::{Error, Result};
use glam::Vec3;
use std::collections::HashMap;

/// Topological facts about a closed triangle mesh.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topology {
    /// Vertices used by some triangle.
    pub vertices: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Triangles.
    pub faces: usize,
    /// Connected components.
    pub components: usize,
    /// V - E + F.
    pub euler: i64,
}

/// Checks that `tris` form a closed, edge- and vertex-manifold, consistently oriented surface,
/// and returns its counts. An error names the first defect.
pub fn topology(tris: &[[u32; 3]], vertex_count: usize) -> Result<Topology> {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 3);
    for (t, tri) in tris.iter().enumerate() {
        if tri.iter().any(|&v| v as usize >= vertex_count) || tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(Error::msg(format!("triangle {t} has bad or repeated vertex indices {tri:?}")));
        }
        for i in 0..3 {
            if directed.insert((tri[i], tri[(i + 1) % 3]), t as u32).is_some() {
                return Err(Error::msg(format!(
                    "edge {}->{} appears twice with one direction: non-manifold or inconsistently wound",
                    tri[i],
                    tri[(i + 1) % 3]
                )));
            }
        }
    }
    for &(a, b) in directed.keys() {
        if !directed.contains_key(&(b, a)) {
            return Err(Error::msg(format!("edge {a}-{b} has only one triangle: the mesh is open")));
        }
    }
    // Vertex manifoldness: the triangles around each vertex form one fan. Walk it via the
    // "next edge" around the vertex and compare with the incidence count.
    let mut incident = vec![0u32; vertex_count];
    let mut any_tri = vec![u32::MAX; vertex_count];
    for (t, tri) in tris.iter().enumerate() {
        for &v in tri {
            incident[v as usize] += 1;
            any_tri[v as usize] = t as u32;
        }
    }
    for v in 0..vertex_count {
        if incident[v] == 0 {
            continue;
        }
        let start = any_tri[v] as usize;
        let mut t = start;
        let mut steps = 0;
        loop {
            let tri = tris[t];
            let i = tri.iter().position(|&x| x as usize == v).expect("incident");
            // The edge leaving v in t is (v, next); the neighbour across (prev, v) continues the fan.
            let prev = tri[(i + 2) % 3];
            t = directed[&(v as u32, prev)] as usize;
            steps += 1;
            if t == start || steps > incident[v] {
                break;
            }
        }
        if steps != incident[v] {
            return Err(Error::msg(format!("vertex {v} is non-manifold (its triangles form more than one fan)")));
        }
    }
    // Components by union-find over edges.
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for &(a, b) in directed.keys() {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    }
    let used: Vec<usize> = (0..vertex_count).filter(|&v| incident[v] > 0).collect();
    let mut roots: Vec<u32> = used.iter().map(|&v| find(&mut parent, v as u32)).collect();
    roots.sort_unstable();
    roots.dedup();
    let (v, e, f) = (used.len(), directed.len() / 2, tris.len());
    Ok(Topology { vertices: v, edges: e, faces: f, components: roots.len(), euler: v as i64 - e as i64 + f as i64 })
}

/// Signed enclosed volume (positive when the triangles wind counter-clockwise seen from
/// outside).
pub fn signed_volume(positions: &[Vec3], tris: &[[u32; 3]]) -> f64 {
    tris.iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Triangle area.
pub fn triangle_area(positions: &[Vec3], t: [u32; 3]) -> f32 {
    let [a, b, c] = t.map(|i| positions[i as usize]);
    0.5 * (b - a).cross(c - a).length()
}

/// Smallest triangle quality over the mesh: 4 sqrt(3) area / (sum of squared edge lengths),
/// 1 for equilateral, 0 for degenerate.
pub fn min_quality(positions: &[Vec3], tris: &[[u32; 3]]) -> f32 {
    tris.iter()
        .map(|&t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let l = (b - a).length_squared() + (c - b).length_squared() + (a - c).length_squared();
            if l > 0.0 { 4.0 * 3f32.sqrt() * triangle_area(positions, t) / l } else { 0.0 }
        })
        .fold(1.0, f32::min)
}

/// Whether segment p-q crosses triangle (a, b, c) (Moller-Trumbore).
fn segment_hits(p: Vec3, q: Vec3, [a, b, c]: [Vec3; 3]) -> bool {
    let d = q - p;
    let (e1, e2) = (b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-12 {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - a;
    let u = s.dot(h) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(e1);
    let v = d.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let t = e2.dot(qv) * inv;
    (0.0..=1.0).contains(&t)
}

/// Whether two triangles intersect: some edge of one crosses the other. Triangles sharing an
/// edge are not tested. For triangles sharing one vertex only the edges opposite it can cross
/// the other triangle (an edge from the shared vertex meets the other's plane only there), so
/// only those are tested: this keeps nearly coplanar fans around a vertex from reading as hits.
fn tri_tri(p: &[Vec3], t: [u32; 3], u: [u32; 3]) -> bool {
    let shared = t.iter().filter(|v| u.contains(v)).count();
    if shared >= 2 {
        return false;
    }
    let (tp, up) = (t.map(|i| p[i as usize]), u.map(|i| p[i as usize]));
    let edges_cross = |a: [u32; 3], ap: [Vec3; 3], other: [u32; 3], op: [Vec3; 3]| {
        (0..3).any(|i| {
            let touches = other.contains(&a[i]) || other.contains(&a[(i + 1) % 3]);
            !touches && segment_hits(ap[i], ap[(i + 1) % 3], op)
        })
    };
    edges_cross(t, tp, u, up) || edges_cross(u, up, t, tp)
}

/// Pairs of triangles (t < u) that intersect, found over a uniform grid of triangle bounds.
pub fn self_intersections(positions: &[Vec3], tris: &[[u32; 3]]) -> Vec<(u32, u32)> {
    if tris.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    // About two triangles per cell along each axis of the mean edge length.
    let extent = (hi - lo).max(Vec3::splat(1e-6));
    let per_axis = (tris.len() as f32).cbrt().ceil() * 2.0;
    let cell = extent.max_element() / per_axis;
    let dims = ((extent / cell).ceil().as_uvec3()).max(glam::UVec3::ONE);
    let idx = |p: Vec3| ((p - lo) / cell).as_uvec3().min(dims - 1);
    let mut grid: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut boxes = Vec::with_capacity(tris.len());
    for (t, tri) in tris.iter().enumerate() {
        let pts = tri.map(|i| positions[i as usize]);
        let (a, b) = (pts[0].min(pts[1]).min(pts[2]), pts[0].max(pts[1]).max(pts[2]));
        boxes.push((a, b));
        let (ia, ib) = (idx(a), idx(b));
        for z in ia.z..=ib.z {
            for y in ia.y..=ib.y {
                for x in ia.x..=ib.x {
                    grid.entry((z * dims.y + y) * dims.x + x).or_default().push(t as u32);
                }
            }
        }
    }
    let mut keys: Vec<u32> = grid.keys().copied().collect();
    keys.sort_unstable();
    let mut found = std::collections::BTreeSet::new();
    for k in keys {
        let list = &grid[&k];
        for (i, &a) in list.iter().enumerate() {
            for &b in &list[i + 1..] {
                let (ba, bb) = (boxes[a as usize], boxes[b as usize]);
                if ba.0.cmpgt(bb.1).any() || bb.0.cmpgt(ba.1).any() {
                    continue;
                }
                let key = (a.min(b), a.max(b));
                if found.contains(&key) {
                    continue;
                }
                if tri_tri(positions, tris[a as usize], tris[b as usize]) {
                    found.insert(key);
                }
            }
        }
    }
    found.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        (p, t)
    }

    #[test]
    fn tetrahedron_is_a_closed_sphere() {
        let (p, t) = tetra();
        let top = topology(&t, p.len()).unwrap();
        assert_eq!((top.euler, top.components), (2, 1));
        assert!(signed_volume(&p, &t) > 0.0);
        assert!(self_intersections(&p, &t).is_empty());
        let mut open = t.clone();
        open.pop();
        assert!(topology(&open, p.len()).is_err());
        let mut flipped = t.clone();
        flipped[0] = [0, 1, 2];
        assert!(topology(&flipped, p.len()).is_err());
    }

    #[test]
    fn crossing_triangles_are_found() {
        // Two tetrahedra, one pushed through the other.
        let (mut p, mut t) = tetra();
        let (q, u) = tetra();
        p.extend(q.iter().map(|v| *v + Vec3::new(0.2, 0.2, 0.2)));
        t.extend(u.iter().map(|f| f.map(|i| i + 4)));
        assert!(!self_intersections(&p, &t).is_empty());
        // Far apart: none.
        for v in p.iter_mut().skip(4) {
            *v += Vec3::splat(5.0);
        }
        assert!(self_intersections(&p, &t).is_empty());
    }
}
