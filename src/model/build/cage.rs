//! The control cage of the template dog: a coarse, closed quad mesh built from the morphology
//! and its rest skeleton, with one fixed connectivity for every dog.
//!
//! The trunk, neck and head are one tube of [`AROUND`]-vertex rings lofted from the rump to
//! the nose and closed by a 4x4 grid at each end. Legs, tail, ears and eyes are extruded from
//! fixed patches of that tube (or of the rump cap): the patch's quads are replaced by a tube of
//! rings and a copy of the patch as the end cap. Every choice of which faces, rings and
//! patches is made without looking at the morphology, which only moves vertices, so all dogs
//! share vertex count and connectivity.
//!
//! UV charts come from the construction: each run of tube bands with one part is a cylinder cut
//! along a seam and unrolled by arc length; each cap is a grid chart.
//!
//! The anatomy's numbers are the named constants and tables below. Lengths on the body are in
//! *reference metres*: metres on the default, Labrador-sized dog, scaled with the dog's withers
//! height. Lengths along the skull are in *reference-head metres*, scaled with the head length,
//! and heights on the head in *reference-skull metres*, scaled with the skull's depth
//! ([`HeadFrame`]).

use super::morphology::Morphology;
use super::quad_mesh::{QuadMesh, Site};
use crate::model::parts::Part;
use crate::pose::joints::{JOINT_COUNT, joint_index};
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::f32::consts::TAU;

/// Vertices around the trunk/neck/head tube.
pub const AROUND: usize = 16;

/// The cage and the sites of its named landmarks.
#[derive(Clone, Debug)]
pub struct Cage {
    /// The quad mesh; corner UVs are in each chart's own metric coordinates (not packed).
    pub mesh: QuadMesh,
    /// Named landmark sites.
    pub landmarks: Vec<(&'static str, Site)>,
}

struct Face {
    v: [u32; 4],
    part: Part,
    chart: u32,
    uv: [Vec2; 4],
    alive: bool,
}

/// A rectangular patch of grid faces, to be extruded.
struct Patch {
    faces: Vec<usize>,
    /// Boundary loop, in the patch faces' orientation.
    boundary: Vec<u32>,
    /// Patch coordinates in [-1, 1]^2 of each boundary vertex (a across, b along).
    local: Vec<Vec2>,
    interior: Vec<u32>,
    interior_local: Vec<Vec2>,
    /// Cells across (a) and along (b).
    na: usize,
    nb: usize,
}

#[derive(Default)]
struct Builder {
    pos: Vec<Vec3>,
    faces: Vec<Face>,
    charts: u32,
}

/// Exactly mirror-symmetric unit circle samples: (sin, cos) of 2 pi k / n.
fn circle(k: usize, n: usize) -> (f32, f32) {
    let kk = if k > n / 2 { n - k } else { k };
    let (s, c) = (TAU * kk as f32 / n as f32).sin_cos();
    let s = if s.abs() < 1e-6 { 0.0 } else { s };
    let c = if c.abs() < 1e-6 { 0.0 } else { c };
    if k > n / 2 { (-s, c) } else { (s, c) }
}

/// Cumulative polyline lengths.
fn cumulative(points: &[Vec3]) -> Vec<f32> {
    let mut out = vec![0.0];
    for w in points.windows(2) {
        out.push(out[out.len() - 1] + (w[1] - w[0]).length());
    }
    out
}

impl Builder {
    fn vert(&mut self, p: Vec3) -> u32 {
        self.pos.push(p);
        (self.pos.len() - 1) as u32
    }

    fn new_chart(&mut self) -> u32 {
        self.charts += 1;
        self.charts - 1
    }

    fn face(&mut self, v: [u32; 4], part: Part, chart: u32, uv: [Vec2; 4]) -> usize {
        self.faces.push(Face { v, part, chart, uv, alive: true });
        self.faces.len() - 1
    }

    /// Quads between consecutive closed rings; `parts[j]` labels band j. Runs of bands with one
    /// part become one chart, cut before loop index `seam`. With `flip`, quads are wound
    /// (r_j[l], r_j+1[l], r_j+1[l+1], r_j[l+1]), else (r_j[l], r_j[l+1], r_j+1[l+1], r_j+1[l]).
    fn bands(&mut self, rings: &[Vec<u32>], parts: &[Part], seam: usize, flip: bool) -> Vec<Vec<usize>> {
        let n = rings[0].len();
        let mut out = Vec::new();
        let mut j0 = 0;
        while j0 < parts.len() {
            let mut j1 = j0 + 1;
            while j1 < parts.len() && parts[j1] == parts[j0] {
                j1 += 1;
            }
            // Chart of bands j0..j1: u by arc length along each ring from the seam (centred), v
            // by the mean distance between rings.
            let chart = self.new_chart();
            let mut u: Vec<Vec<f32>> = Vec::new();
            let mut v = vec![0.0f32];
            for j in j0..=j1 {
                let pts: Vec<Vec3> = (0..=n).map(|m| self.pos[rings[j][(seam + m) % n] as usize]).collect();
                let c = cumulative(&pts);
                let half = c[n] * 0.5;
                u.push(c.iter().map(|x| x - half).collect());
                if j > j0 {
                    let d: f32 = (0..n)
                        .map(|l| (self.pos[rings[j][l] as usize] - self.pos[rings[j - 1][l] as usize]).length())
                        .sum::<f32>()
                        / n as f32;
                    v.push(v[v.len() - 1] + d);
                }
            }
            for j in j0..j1 {
                let mut row = Vec::new();
                for l in 0..n {
                    let m = (l + n - seam) % n;
                    let (jj, l1) = (j - j0, (l + 1) % n);
                    let a = Vec2::new(u[jj][m], v[jj]);
                    let b = Vec2::new(u[jj][m + 1], v[jj]);
                    let c = Vec2::new(u[jj + 1][m + 1], v[jj + 1]);
                    let d = Vec2::new(u[jj + 1][m], v[jj + 1]);
                    let (r0, r1) = (&rings[j], &rings[j + 1]);
                    let f = if flip {
                        self.face([r0[l], r1[l], r1[l1], r0[l1]], parts[j], chart, [a, d, c, b])
                    } else {
                        self.face([r0[l], r0[l1], r1[l1], r1[l]], parts[j], chart, [a, b, c, d])
                    };
                    row.push(f);
                }
                out.push(row);
            }
            j0 = j1;
        }
        out
    }

    /// Grid faces over `grid[r][c]` (vertex ids) as one chart, by tensor-product arc length.
    /// With `flip`, quads are (g[r][c], g[r+1][c], g[r+1][c+1], g[r][c+1]).
    fn grid(&mut self, grid: &[Vec<u32>], part: Part, flip: bool) -> Vec<Vec<usize>> {
        let (rows, cols) = (grid.len(), grid[0].len());
        let at = |r: usize, c: usize| self.pos[grid[r][c] as usize];
        let mut u = vec![0.0f32; cols];
        for r in 0..rows {
            let c = cumulative(&(0..cols).map(|c| at(r, c)).collect::<Vec<_>>());
            for (k, x) in c.iter().enumerate() {
                u[k] += x / rows as f32;
            }
        }
        let mut v = vec![0.0f32; rows];
        for c in 0..cols {
            let cu = cumulative(&(0..rows).map(|r| at(r, c)).collect::<Vec<_>>());
            for (k, x) in cu.iter().enumerate() {
                v[k] += x / cols as f32;
            }
        }
        let chart = self.new_chart();
        let mut out = Vec::new();
        for r in 0..rows - 1 {
            let mut row = Vec::new();
            for c in 0..cols - 1 {
                let uv = |r: usize, c: usize| Vec2::new(u[c], v[r]);
                let g = |r: usize, c: usize| grid[r][c];
                let f = if flip {
                    self.face(
                        [g(r, c), g(r + 1, c), g(r + 1, c + 1), g(r, c + 1)],
                        part,
                        chart,
                        [uv(r, c), uv(r + 1, c), uv(r + 1, c + 1), uv(r, c + 1)],
                    )
                } else {
                    self.face(
                        [g(r, c), g(r, c + 1), g(r + 1, c + 1), g(r + 1, c)],
                        part,
                        chart,
                        [uv(r, c), uv(r, c + 1), uv(r + 1, c + 1), uv(r + 1, c)],
                    )
                };
                row.push(f);
            }
            out.push(row);
        }
        out
    }

    /// The patch of cells (b0..b0+nb, a0..a0+na) of a grid with vertex ids `vid(b, a)` and face
    /// ids `fid(b, a)` (cell b, a spans vertices b..b+1, a..a+1).
    fn patch(
        &self,
        vid: impl Fn(usize, usize) -> u32,
        fid: impl Fn(usize, usize) -> usize,
        (b0, nb): (usize, usize),
        (a0, na): (usize, usize),
    ) -> Patch {
        let faces: Vec<usize> =
            (b0..b0 + nb).flat_map(|b| (a0..a0 + na).map(move |a| (b, a))).map(|(b, a)| fid(b, a)).collect();
        let mut local: HashMap<u32, Vec2> = HashMap::new();
        for b in b0..=b0 + nb {
            for a in a0..=a0 + na {
                let l = Vec2::new(2.0 * (a - a0) as f32 / na as f32 - 1.0, 2.0 * (b - b0) as f32 / nb as f32 - 1.0);
                local.insert(vid(b, a), l);
            }
        }
        // Boundary: directed patch edges whose reverse is not in the patch, chained from the
        // (b0, a0) corner.
        let mut directed: HashMap<(u32, u32), ()> = HashMap::new();
        for &f in &faces {
            let q = self.faces[f].v;
            for i in 0..4 {
                directed.insert((q[i], q[(i + 1) % 4]), ());
            }
        }
        let mut next: HashMap<u32, u32> = HashMap::new();
        for &f in &faces {
            let q = self.faces[f].v;
            for i in 0..4 {
                let (a, b) = (q[i], q[(i + 1) % 4]);
                if !directed.contains_key(&(b, a)) {
                    next.insert(a, b);
                }
            }
        }
        let start = vid(b0, a0);
        let mut boundary = vec![start];
        let mut cur = next[&start];
        while cur != start {
            boundary.push(cur);
            cur = next[&cur];
        }
        let on_loop: std::collections::HashSet<u32> = boundary.iter().copied().collect();
        let mut interior = Vec::new();
        for b in b0 + 1..b0 + nb {
            for a in a0 + 1..a0 + na {
                let v = vid(b, a);
                if !on_loop.contains(&v) {
                    interior.push(v);
                }
            }
        }
        Patch {
            local: boundary.iter().map(|v| local[v]).collect(),
            interior_local: interior.iter().map(|v| local[v]).collect(),
            faces,
            boundary,
            interior,
            na,
            nb,
        }
    }

    /// Replaces the patch by a tube through `rings` (positions per boundary vertex) and a copy
    /// of the patch as end cap (interior vertices at `cap_interior`). Returns the ring vertex
    /// ids (ring 0 is the patch boundary) and the cap faces and interior vertex ids.
    fn extrude(
        &mut self,
        patch: &Patch,
        rings: &[Vec<Vec3>],
        parts: &[Part],
        cap_part: Part,
        cap_interior: &[Vec3],
        seam: usize,
    ) -> (Vec<Vec<u32>>, Vec<usize>, Vec<u32>) {
        for &f in &patch.faces {
            self.faces[f].alive = false;
        }
        let mut ids = vec![patch.boundary.clone()];
        for ring in rings {
            ids.push(ring.iter().map(|&p| self.vert(p)).collect());
        }
        self.bands(&ids, parts, seam, false);
        let last = ids.last().expect("at least one ring").clone();
        let mut map: HashMap<u32, u32> = HashMap::new();
        let mut grid_of: HashMap<u32, (usize, usize)> = HashMap::new();
        let to_grid = |l: Vec2| {
            (
                ((l.x + 1.0) * 0.5 * patch.na as f32).round() as usize,
                ((l.y + 1.0) * 0.5 * patch.nb as f32).round() as usize,
            )
        };
        for (k, &v) in patch.boundary.iter().enumerate() {
            map.insert(v, last[k]);
            grid_of.insert(last[k], to_grid(patch.local[k]));
        }
        let mut interior_ids = Vec::new();
        for (k, &v) in patch.interior.iter().enumerate() {
            let id = self.vert(cap_interior[k]);
            map.insert(v, id);
            grid_of.insert(id, to_grid(patch.interior_local[k]));
            interior_ids.push(id);
        }
        // Cap chart: tensor-product arc length over the patch grid.
        let mut grid = vec![vec![0u32; patch.na + 1]; patch.nb + 1];
        for (&v, &(a, b)) in &grid_of {
            grid[b][a] = v;
        }
        let at = |b: usize, a: usize| self.pos[grid[b][a] as usize];
        let mut u = vec![0.0f32; patch.na + 1];
        for b in 0..=patch.nb {
            let c = cumulative(&(0..=patch.na).map(|a| at(b, a)).collect::<Vec<_>>());
            for (k, x) in c.iter().enumerate() {
                u[k] += x / (patch.nb + 1) as f32;
            }
        }
        let mut w = vec![0.0f32; patch.nb + 1];
        for a in 0..=patch.na {
            let c = cumulative(&(0..=patch.nb).map(|b| at(b, a)).collect::<Vec<_>>());
            for (k, x) in c.iter().enumerate() {
                w[k] += x / (patch.na + 1) as f32;
            }
        }
        let chart = self.new_chart();
        let mut cap = Vec::new();
        for &f in &patch.faces {
            let q = self.faces[f].v.map(|v| map[&v]);
            let uv = q.map(|v| {
                let (a, b) = grid_of[&v];
                Vec2::new(u[a], w[b])
            });
            cap.push(self.face(q, cap_part, chart, uv));
        }
        (ids, cap, interior_ids)
    }

    /// Outward (Newell) normal and centroid of a patch boundary.
    fn patch_frame(&self, patch: &Patch) -> (Vec3, Vec3) {
        let pts: Vec<Vec3> = patch.boundary.iter().map(|&v| self.pos[v as usize]).collect();
        let mut n = Vec3::ZERO;
        for i in 0..pts.len() {
            n += pts[i].cross(pts[(i + 1) % pts.len()]);
        }
        let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
        (n.normalize(), c)
    }

    /// Axis directions of the patch: from its a = -1 side to a = +1 and b = -1 to b = +1.
    fn patch_axes(&self, patch: &Patch) -> (Vec3, Vec3) {
        let mut da = Vec3::ZERO;
        let mut db = Vec3::ZERO;
        for (k, &v) in patch.boundary.iter().enumerate() {
            let p = self.pos[v as usize];
            da += p * patch.local[k].x;
            db += p * patch.local[k].y;
        }
        (da.normalize(), db.normalize())
    }

    /// An end cap's vertex grid: 5x5, its border the end ring `ring_ids` (k = 0 at the top
    /// centre, increasing towards +x), its interior a Coons patch of the border raised by
    /// `dome` in the middle.
    fn cap(&mut self, ring_ids: &[u32], dome: Vec3) -> Vec<Vec<u32>> {
        let p = |b: &Builder, r: usize, c: usize| b.pos[ring_ids[cap_border(r, c)] as usize];
        let mut g = vec![vec![0u32; 5]; 5];
        for r in 0..5 {
            for c in 0..5 {
                g[r][c] = if r == 0 || r == 4 || c == 0 || c == 4 {
                    ring_ids[cap_border(r, c)]
                } else {
                    let (u, v) = (c as f32 / 4.0, r as f32 / 4.0);
                    let lr = p(self, r, 0) * (1.0 - u) + p(self, r, 4) * u;
                    let tb = p(self, 0, c) * (1.0 - v) + p(self, 4, c) * v;
                    let corners = (p(self, 0, 0) * (1.0 - u) + p(self, 0, 4) * u) * (1.0 - v)
                        + (p(self, 4, 0) * (1.0 - u) + p(self, 4, 4) * u) * v;
                    let bump = (1.0 - (2.0 * u - 1.0).powi(2)) * (1.0 - (2.0 * v - 1.0).powi(2));
                    let q = lr + tb - corners + dome * bump;
                    self.vert(q)
                };
            }
        }
        g
    }

    fn finish(self, landmarks: Vec<(&'static str, Site)>) -> Cage {
        // Drop removed faces and orphaned vertices, keeping creation order.
        let mut used = vec![false; self.pos.len()];
        for f in self.faces.iter().filter(|f| f.alive) {
            for &v in &f.v {
                used[v as usize] = true;
            }
        }
        let mut remap = vec![u32::MAX; self.pos.len()];
        let mut positions = Vec::new();
        for (i, p) in self.pos.iter().enumerate() {
            if used[i] {
                remap[i] = positions.len() as u32;
                positions.push(*p);
            }
        }
        let mut face_remap = vec![u32::MAX; self.faces.len()];
        let mut mesh = QuadMesh { positions, quads: vec![], parts: vec![], charts: vec![], corner_uvs: vec![] };
        for (i, f) in self.faces.iter().enumerate().filter(|(_, f)| f.alive) {
            face_remap[i] = mesh.quads.len() as u32;
            mesh.quads.push(f.v.map(|v| remap[v as usize]));
            mesh.parts.push(f.part);
            mesh.charts.push(f.chart);
            mesh.corner_uvs.push(f.uv);
        }
        let landmarks = landmarks
            .into_iter()
            .map(|(n, s)| {
                let s = match s {
                    Site::Vertex(v) => Site::Vertex(remap[v as usize]),
                    Site::Edge(a, b) => Site::Edge(remap[a as usize], remap[b as usize]),
                    Site::Face(f) => Site::Face(face_remap[f as usize]),
                };
                (n, s)
            })
            .collect();
        // Charts of faces wound clockwise in chart space (the flipped tubes and grids) are
        // mirrored so that every UV triangle is counter-clockwise.
        let mut winding = vec![0.0f32; mesh.chart_count()];
        for (f, uv) in mesh.corner_uvs.iter().enumerate() {
            winding[mesh.charts[f] as usize] +=
                (uv[1] - uv[0]).perp_dot(uv[2] - uv[0]) + (uv[2] - uv[0]).perp_dot(uv[3] - uv[0]);
        }
        for (f, uv) in mesh.corner_uvs.iter_mut().enumerate() {
            if winding[mesh.charts[f] as usize] < 0.0 {
                for p in uv.iter_mut() {
                    p.x = -p.x;
                }
            }
        }
        Cage { mesh, landmarks }
    }
}

/// Ring index of border vertex (r, c) of a 5x5 cap grid, columns along +x, rows downwards.
fn cap_border(r: usize, c: usize) -> usize {
    match (r, c) {
        (0, c) if c >= 2 => c - 2,
        (r, 4) => 2 + r,
        (4, c) => 6 + (4 - c),
        (r, 0) => 10 + (4 - r),
        (0, c) => 14 + c,
        _ => unreachable!("interior"),
    }
}

/// A cross-section of the main tube: dorsal and ventral midline points, half-width, narrowing
/// of the lower half (keel) and superellipse exponent (2 = ellipse, larger = boxier).
#[derive(Clone, Copy)]
struct Section {
    d: Vec3,
    v: Vec3,
    hw: f32,
    keel: f32,
    sq: f32,
}

impl Section {
    fn point(&self, k: usize) -> Vec3 {
        let (s, c) = circle(k, AROUND);
        let e = 2.0 / self.sq;
        let f = |t: f32| if t == 0.0 { 0.0 } else { t.signum() * t.abs().powf(e) };
        let centre = (self.d + self.v) * 0.5;
        let up = (self.d - self.v) * 0.5;
        let taper = 1.0 - self.keel * (-c).max(0.0);
        centre + up * f(c) + Vec3::X * (self.hw * taper * f(s))
    }
}

/// A ring of a limb tube: centre, radii along the patch's a and b axes, and the tube axis.
#[derive(Clone, Copy)]
struct LimbRing {
    c: Vec3,
    ra: f32,
    rb: f32,
    /// Turn of this ring's cross-section about the tube axis, radians.
    twist: f32,
}

impl LimbRing {
    fn untwisted(c: Vec3, ra: f32, rb: f32) -> Self {
        LimbRing { c, ra, rb, twist: 0.0 }
    }
}

/// Positions of limb rings around their centres: the patch's (a, b) axes are carried along
/// the tube by parallel transport, so the rings never twist.
fn limb_rings(
    port_centre: Vec3,
    axes: (Vec3, Vec3),
    local: &[Vec2],
    rings: &[LimbRing],
    square: f32,
) -> Vec<Vec<Vec3>> {
    let (mut a, mut b) = axes;
    let mut prev = port_centre;
    let mut out = Vec::new();
    for (j, r) in rings.iter().enumerate() {
        let next = rings.get(j + 1).map(|n| n.c).unwrap_or(r.c + (r.c - prev));
        let axis = ((r.c - prev).normalize_or_zero() + (next - r.c).normalize_or_zero()).normalize_or(Vec3::Y);
        // Transport: remove the axis component and re-orthogonalise.
        a = (a - axis * a.dot(axis)).normalize_or(a);
        b = (b - axis * b.dot(axis) - a * b.dot(a)).normalize_or(b);
        out.push(
            local
                .iter()
                .map(|l| {
                    let circ = l.normalize_or_zero();
                    let q = circ.lerp(*l / l.abs().max_element().max(1e-6), square);
                    let (st, ct) = r.twist.sin_cos();
                    let (ta, tb) = (a * ct + b * st, b * ct - a * st);
                    r.c + ta * (r.ra * q.x) + tb * (r.rb * q.y)
                })
                .collect(),
        );
        prev = r.c;
    }
    out
}

fn lerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    a + (b - a) * t
}

fn bezier(p0: Vec3, p1: Vec3, p2: Vec3, t: f32) -> Vec3 {
    let u = 1.0 - t;
    p0 * (u * u) + p1 * (2.0 * u * t) + p2 * (t * t)
}

/// Ring indices of the main tube, rump to nose.
mod ring {
    /// Rump (closed by the rump cap).
    pub const RUMP: usize = 0;
    /// First of the three rings of the hind-leg patches.
    pub const HIND: usize = 1;
    /// First of the three rings of the fore-leg patches.
    pub const FORE: usize = 7;
    /// First neck ring.
    pub const NECK: usize = 10;
    /// First head ring (the poll).
    pub const HEAD: usize = 14;
    /// First muzzle ring.
    pub const MUZZLE: usize = 19;
    /// Number of rings.
    pub const COUNT: usize = 22;
}

/// The joint called `name` of the rest skeleton `joints`.
fn joint(joints: &[Vec3; JOINT_COUNT], name: &str) -> Vec3 {
    joints[joint_index(name).expect("known joint")]
}

/// The point at height `y` and length `z` on the body's plane of symmetry.
fn midline(z: f32, y: f32) -> Vec3 {
    Vec3::new(0.0, y, z)
}

/// `p` on the side `side` (1 left, -1 right) of a left-side construction.
fn mirror(p: Vec3, side: f32) -> Vec3 {
    Vec3::new(p.x * side, p.y, p.z)
}

/// First index around the tube of a patch `na` faces wide: `a0` on the left, its mirror image
/// on the right.
fn around_start(left: bool, a0: usize, na: usize) -> usize {
    if left { a0 } else { AROUND - a0 - na }
}

/// Withers height of the reference dog, metres: the default morphology's. A dog's reference
/// metres are metres times its withers height over this.
const REFERENCE_WITHERS: f32 = 0.57;

/// Head length of the reference dog, metres (0.377 of its withers height). A dog's
/// reference-head metres are metres times its head length over this.
const REFERENCE_HEAD: f32 = 0.215;

/// Paw length of the reference dog, metres (0.123 of its withers height).
const REFERENCE_PAW: f32 = 0.07;

/// Chest width of the reference dog, as a ratio to its withers height.
const REFERENCE_CHEST_WIDTH: f32 = 0.47;

/// The part of the limbs' thickness that follows the dog's size alone.
const LIMB_SIZE_PART: f32 = 0.6;

/// The part of the limbs' thickness that also follows the chest width: a broad-chested dog has
/// heavy bones, a narrow one light bones. The two parts sum to 1 on the reference dog.
const LIMB_CHEST_PART: f32 = 0.4;

/// Skin and muscle over the spinous processes: the dorsal line's height above the spine joints.
const SKIN: f32 = 0.028;

/// The dog's measures that the cage is sized by, metres, from its morphology.
struct Measures {
    /// Body scale: the withers height over the reference dog's.
    s: f32,
    /// Head scale: the head length over the reference dog's.
    sh: f32,
    /// Chest depth, withers to brisket.
    depth: f32,
    /// Half-width of the ribcage.
    chest_hw: f32,
    /// Half-width at the loin.
    waist_hw: f32,
    /// Half-width over the hips.
    hip_hw: f32,
    /// Radius at mid-neck.
    neck_r: f32,
    /// Skull base to nose tip.
    head_len: f32,
    /// Half-width of the skull at the cheeks.
    head_hw: f32,
    /// Half-width of the muzzle.
    muzzle_hw: f32,
    /// Stop to nose tip, as a ratio to the head length.
    muzzle_length: f32,
    /// Drop from the forehead to the bridge of the muzzle.
    stop: f32,
    /// Radius of the tail at its root.
    tail_r: f32,
    /// Heel pad to toe tips.
    paw_len: f32,
    /// The limbs' radii scale: the body scale, heavier with a broader chest.
    limb: f32,
    /// Height of the dorsal line above the spine joints.
    skin: f32,
    /// Tuck-up of the belly under the loin, 0 to 1.
    tuck: f32,
    /// Ear carriage, 0 (erect) to 1 (drop).
    ear_droop: f32,
}

impl Measures {
    fn new(m: &Morphology) -> Self {
        let h = m.withers_height;
        let s = h / REFERENCE_WITHERS;
        let chest_hw = 0.5 * m.chest_width * h;
        let waist_hw = chest_hw * m.waist_width;
        let head_len = m.head_length * h;
        let head_hw = 0.5 * m.head_width * head_len;
        Measures {
            s,
            sh: head_len / REFERENCE_HEAD,
            depth: m.chest_depth * h,
            chest_hw,
            waist_hw,
            hip_hw: 0.5 * (chest_hw + waist_hw),
            neck_r: 0.5 * m.neck_thickness * h,
            head_len,
            head_hw,
            muzzle_hw: head_hw * m.muzzle_width,
            muzzle_length: m.muzzle_length,
            stop: m.stop_depth * head_len,
            tail_r: 0.5 * m.tail_thickness * h,
            paw_len: m.paw_size * h,
            limb: s * (LIMB_SIZE_PART + LIMB_CHEST_PART * m.chest_width / REFERENCE_CHEST_WIDTH),
            skin: SKIN * s,
            tuck: m.tuck_up,
            ear_droop: m.ear_droop,
        }
    }
}

/// The dorsal line over the back: through the spine joints from the tail base to the withers,
/// level beyond them, raised by the skin.
struct Dorsal {
    spine: [Vec3; 4],
    skin: f32,
}

impl Dorsal {
    fn new(joints: &[Vec3; JOINT_COUNT], skin: f32) -> Self {
        Dorsal { spine: ["tailBase", "root", "spine01", "spine02"].map(|n| joint(joints, n)), skin }
    }

    /// The dorsal line's height at `z`.
    fn y(&self, z: f32) -> f32 {
        let pts = &self.spine;
        let y = if z <= pts[0].z {
            pts[0].y
        } else if z >= pts[3].z {
            pts[3].y
        } else {
            let mut y = pts[3].y;
            for w in pts.windows(2) {
                if z >= w[0].z && z <= w[1].z {
                    let t = (z - w[0].z) / (w[1].z - w[0].z).max(1e-6);
                    y = w[0].y + (w[1].y - w[0].y) * t;
                }
            }
            y
        };
        y + self.skin
    }
}

/// The skull's depth scale is the mean of the head-length scale and of the skull's
/// half-width over this, metres: a broad skull is a deep one.
const SKULL_HALF_WIDTH_UNIT: f32 = 0.06;

/// The skull's depth scale is at most this times the neck's joint chain (neck01 to the head)
/// in reference metres.
const SKULL_PER_NECK_LENGTH: f32 = 10.0;

/// The skull's depth scale is at most this times the neck's radius in reference metres.
const SKULL_PER_NECK_RADIUS: f32 = 20.0;

/// The head's frame: the skull's axis from the head joint towards the nose, the direction up
/// across it, and the skull's depth scale (a dog's reference-skull metres are metres times
/// `depth`).
struct HeadFrame {
    origin: Vec3,
    dir: Vec3,
    up: Vec3,
    depth: f32,
}

impl HeadFrame {
    fn new(d: &Measures, joints: &[Vec3; JOINT_COUNT]) -> Self {
        let (head, nose) = (joint(joints, "head"), joint(joints, "nose"));
        let dir = (nose - head).normalize();
        let up = Vec3::new(0.0, dir.z, -dir.y).normalize();
        // Skull depth grows with head length and width, but a short or thin neck cannot carry a
        // skull much deeper than itself (the jaw would reach down through the throat).
        let neck_chain = (joint(joints, "head") - joint(joints, "neck01")).length();
        let depth = (0.5 * (d.sh + d.head_hw / SKULL_HALF_WIDTH_UNIT))
            .min(SKULL_PER_NECK_LENGTH * neck_chain / d.s)
            .min(SKULL_PER_NECK_RADIUS * d.neck_r / d.s);
        HeadFrame { origin: head, dir, up, depth }
    }

    /// The point `along` the skull's axis from the head joint and `up` above it.
    fn at(&self, along: f32, up: f32) -> Vec3 {
        self.origin + self.dir * along + self.up * up
    }
}

/// The brisket, the lowest point of the chest, just below the elbow: a chest "let down to the
/// elbow", as many breed standards ask.
const BRISKET_BELOW_ELBOW: f32 = 0.008;

/// The withers point, where the crest of the neck starts: forward of the spine02 joint and
/// above the dorsal line there, reference metres.
const WITHERS: (f32, f32) = (0.025, 0.012);

/// The crest curve's control point, in neck radii behind the middle of the neck: the arch of
/// the crest.
const CREST_ARCH: f32 = 1.45;

/// The poll end of the crest: along the skull (reference-head metres) and above its axis
/// (reference-skull metres), a little behind the first skull ring so that the rings of the bend
/// under the jaw do not overtake each other.
const POLL: (f32, f32) = (-0.06, 0.058);

/// The prosternum, where the throat curve starts: forward of the shoulder joint (lArm),
/// reference metres, and above the brisket, chest depths.
const PROSTERNUM: (f32, f32) = (0.045, 0.40);

/// The jaw end of the throat curve: along the skull and below its axis, as [`POLL`].
const JAW: (f32, f32) = (-0.055, -0.05);

/// Height of the throat's bend, as a fraction of the way from the prosternum up to the jaw.
const THROAT_BEND: f32 = 0.6;

/// How far the throat's bend lies forward of the prosternum or the jaw, reference metres.
const THROAT_FORWARD: f32 = 0.01;

/// The neck's outline in side view: Bézier curves along the crest, from the withers to the
/// poll, and along the throat, from the prosternum to the jaw.
struct Neck {
    crest: [Vec3; 3],
    throat: [Vec3; 3],
}

impl Neck {
    fn new(d: &Measures, joints: &[Vec3; JOINT_COUNT], dorsal: &Dorsal, head: &HeadFrame, brisket: f32) -> Self {
        let (neck01, skull) = (joint(joints, "neck01"), joint(joints, "head"));
        let (spine2, arm) = (joint(joints, "spine02"), joint(joints, "lArm"));
        let naxis = (skull - neck01).normalize();
        let nback = Vec3::new(0.0, naxis.z, -naxis.y).normalize();
        let nmid = lerp(neck01, skull, 0.5);
        let withers = midline(spine2.z + WITHERS.0 * d.s, dorsal.y(spine2.z) + WITHERS.1 * d.s);
        let poll = head.at(POLL.0 * d.sh, POLL.1 * head.depth);
        let prosternum = midline(arm.z + PROSTERNUM.0 * d.s, brisket + PROSTERNUM.1 * d.depth);
        let jaw = head.at(JAW.0 * d.sh, JAW.1 * head.depth);
        let throat_ctrl =
            Vec3::new(0.0, lerp(prosternum, jaw, THROAT_BEND).y, prosternum.z.max(jaw.z) + THROAT_FORWARD * d.s);
        Neck {
            crest: [withers, nmid + nback * d.neck_r * CREST_ARCH, poll],
            throat: [prosternum, throat_ctrl.lerp(nmid - nback * d.neck_r, 0.5), jaw],
        }
    }

    /// The top of the withers.
    fn withers(&self) -> Vec3 {
        self.crest[0]
    }

    /// The crest at `t` (0 at the withers, 1 at the poll).
    fn crest(&self, t: f32) -> Vec3 {
        bezier(self.crest[0], self.crest[1], self.crest[2], t)
    }

    /// The throat at `t` (0 at the prosternum, 1 at the jaw).
    fn throat(&self, t: f32) -> Vec3 {
        bezier(self.throat[0], self.throat[1], self.throat[2], t)
    }
}

/// Number of trunk rings.
const TRUNK_RINGS: usize = ring::NECK;

/// How far the rump ring lies behind the tail root (which sits at the surface), reference
/// metres.
const RUMP_BEHIND_TAIL: f32 = 0.012;

/// How far the hind-leg patch's middle ring lies behind the middle of the thigh (hip to
/// stifle), reference metres.
const THIGH_BEHIND: f32 = 0.005;

/// The fore-leg patch's middle ring, as a fraction of the way from the elbow to the shoulder
/// joint: nearer the elbow, so that the elbow ring sits under its patch.
const FORE_TOWARDS_SHOULDER: f32 = 0.25;

/// Spacing of the rings over the hind-leg patch, reference metres.
const HIND_SPAN: f32 = 0.062;

/// Spacing of the rings over the fore-leg patch, reference metres.
const FORE_SPAN: f32 = 0.06;

/// The rump ring's top, below the dorsal line, reference metres.
const RUMP_DROP: f32 = 0.02;

/// The first fore-leg ring's top lies at least this far behind the withers point, reference
/// metres.
const SHOULDER_BEHIND_WITHERS: f32 = 0.01;

/// Where the tops of the last two trunk rings lie on the crest (0 at the withers): the
/// shoulders rise into the neck.
const SHOULDER_CREST: [f32; 2] = [0.1, 0.14];

/// Keel of each trunk ring, rump to withers: the thighs make the rear wider below than above;
/// the chest narrows to a keel.
const TRUNK_KEEL: [f32; TRUNK_RINGS] = [0.12, -0.12, -0.12, -0.12, 0.12, 0.28, 0.28, 0.28, 0.28, 0.28];

/// Superellipse exponent of the trunk rings: a little boxier than an ellipse.
const TRUNK_SQUARENESS: f32 = 2.3;

/// The z of each trunk ring, rump to withers: three rings over each leg's patch, placed so that
/// the patch sits over the leg, and evenly spaced loin rings between.
fn trunk_stations(d: &Measures, joints: &[Vec3; JOINT_COUNT]) -> [f32; TRUNK_RINGS] {
    let (tail_base, arm, elbow) = (joint(joints, "tailBase"), joint(joints, "lArm"), joint(joints, "lForearm"));
    let (hip, stifle) = (joint(joints, "lLeg"), joint(joints, "lLowerLeg"));
    let z_rear = tail_base.z - RUMP_BEHIND_TAIL * d.s;
    let z_thigh = 0.5 * (hip.z + stifle.z) - THIGH_BEHIND * d.s;
    let z_fore = elbow.z + FORE_TOWARDS_SHOULDER * (arm.z - elbow.z);
    let (span_h, span_f) = (HIND_SPAN * d.s, FORE_SPAN * d.s);
    let mut zs = [0.0f32; TRUNK_RINGS];
    zs[ring::RUMP] = z_rear;
    zs[ring::HIND] = z_thigh - span_h;
    zs[ring::HIND + 1] = z_thigh;
    zs[ring::HIND + 2] = z_thigh + span_h;
    zs[ring::FORE] = z_fore - span_f;
    zs[ring::FORE + 1] = z_fore;
    zs[ring::FORE + 2] = z_fore + span_f;
    let (last_hind, first_fore) = (ring::HIND + 2, ring::FORE);
    for k in last_hind + 1..first_fore {
        zs[k] =
            zs[last_hind] + (zs[first_fore] - zs[last_hind]) * (k - last_hind) as f32 / (first_fore - last_hind) as f32;
    }
    zs
}

/// The height of each trunk ring's ventral midline, rump to withers: below the hip (in chest
/// depths, less some of the tuck-up) over the hind quarters, above the brisket (in chest
/// depths, more some of the tuck-up) from the loin on.
fn belly_line(d: &Measures, joints: &[Vec3; JOINT_COUNT], brisket: f32) -> [f32; TRUNK_RINGS] {
    let (hip, stifle) = (joint(joints, "lLeg"), joint(joints, "lLowerLeg"));
    let (depth, tuck, s) = (d.depth, d.tuck, d.s);
    [
        hip.y - 0.28 * depth,
        // Over the thighs the flank stays above the stifle (reference metres), so the thigh
        // hangs free of the trunk and the stifle bends inside the leg, not at the belly.
        (hip.y - 0.42 * depth).max(stifle.y + 0.05 * s),
        (hip.y - (0.46 - 0.1 * tuck) * depth).max(stifle.y + 0.045 * s),
        (hip.y - (0.44 - 0.15 * tuck) * depth).max(stifle.y + 0.05 * s),
        brisket + (0.22 + 0.6 * tuck) * depth,
        brisket + (0.08 + 0.35 * tuck) * depth,
        brisket + 0.02 * depth,
        brisket,
        brisket,
        brisket + 0.08 * depth,
    ]
}

/// The trunk's sections, rump to withers.
fn trunk_sections(
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
    dorsal: &Dorsal,
    neck: &Neck,
    brisket: f32,
) -> Vec<Section> {
    let zs = trunk_stations(d, joints);
    let belly = belly_line(d, joints, brisket);
    let (hip_hw, waist_hw, chest_hw) = (d.hip_hw, d.waist_hw, d.chest_hw);
    // Half-widths: the thighs, the loin, the ribcage (widest behind the elbows), the shoulders.
    let widths = [
        0.55 * hip_hw,
        0.95 * hip_hw,
        1.08 * hip_hw,
        1.0 * hip_hw,
        waist_hw,
        0.92 * chest_hw,
        0.98 * chest_hw,
        1.05 * chest_hw,
        1.02 * chest_hw,
        0.85 * chest_hw,
    ];
    let withers = neck.withers();
    (0..TRUNK_RINGS)
        .map(|i| {
            let z = zs[i];
            let top = if i == ring::RUMP {
                midline(z, dorsal.y(z) - RUMP_DROP * d.s)
            } else if i == ring::FORE {
                midline(z.min(withers.z - SHOULDER_BEHIND_WITHERS * d.s), dorsal.y(z))
            } else if i == ring::FORE + 1 {
                lerp(withers, neck.crest(SHOULDER_CREST[0]), 0.5)
            } else if i == ring::FORE + 2 {
                neck.crest(SHOULDER_CREST[1])
            } else {
                midline(z, dorsal.y(z))
            };
            Section { d: top, v: midline(z, belly[i]), hw: widths[i], keel: TRUNK_KEEL[i], sq: TRUNK_SQUARENESS }
        })
        .collect()
}

/// Where the neck rings lie on the crest and throat curves (0 at the withers, 1 at the poll).
const NECK_STATIONS: [f32; 4] = [0.28, 0.48, 0.68, 0.86];

/// The neck's half-width where it meets the shoulders, in neck radii.
const NECK_BASE_WIDTH: f32 = 1.5;

/// How much of [`NECK_BASE_WIDTH`] the neck loses from the shoulders to the poll.
const NECK_TAPER: f32 = 0.75;

/// The neck is a little narrower than it is deep: its half-width over its tapered radius.
const NECK_FLATTENING: f32 = 0.92;

/// Keel of the neck rings: the throat a little narrower than the crest.
const NECK_KEEL: f32 = 0.1;

/// Superellipse exponent of the neck rings: ellipses.
const NECK_SQUARENESS: f32 = 2.0;

/// The neck's sections, withers to poll: wide where it meets the shoulders, narrowing under the
/// skull.
fn neck_sections(d: &Measures, neck: &Neck) -> Vec<Section> {
    NECK_STATIONS
        .iter()
        .map(|&t| {
            let hw = d.neck_r * (NECK_BASE_WIDTH - NECK_TAPER * t) * NECK_FLATTENING;
            Section { d: neck.crest(t), v: neck.throat(t), hw, keel: NECK_KEEL, sq: NECK_SQUARENESS }
        })
        .collect()
}

/// The poll ring, along the skull from the head joint, reference-head metres.
const POLL_RING: f32 = -0.022;

/// The ear ring (the ears sit on the band from the poll ring to the forehead ring), along the
/// skull from the head joint, reference-head metres.
const EAR_RING: f32 = 0.012;

/// The forehead ring, as a fraction of the way from the ear ring to the stop.
const FOREHEAD_RING: f32 = 0.32;

/// The brow ring, as a fraction of the way from the ear ring to the stop.
const BROW_RING: f32 = 0.72;

/// The top of the skull behind the stop, above the skull's axis, reference-skull metres.
const SKULL_TOP: f32 = 0.086;

/// The bridge of the muzzle lies the stop and this much more below [`SKULL_TOP`],
/// reference-skull metres.
const MUZZLE_DROP: f32 = 0.008;

/// The stop ring's top stands this fraction of the stop above the bridge of the muzzle.
const STOP_RISE: f32 = 0.2;

/// The stop ring's bottom, below the skull's axis, reference-skull metres.
const STOP_BOTTOM: f32 = -0.066;

/// The stop ring's half-width: this part of the skull's, the rest the muzzle's.
const STOP_SKULL_WIDTH: f32 = 0.55;

/// The stop ring's half-width: this part of the muzzle's, the rest the skull's.
const STOP_MUZZLE_WIDTH: f32 = 0.45;

/// The muzzle rings: where along the muzzle (0 at the stop, 1 at the nose tip), how far the
/// bridge falls below its height at the stop and the bottom lies below the skull's axis
/// (reference-skull metres), and the half-width as a fraction of the muzzle's.
const MUZZLE_RINGS: [(f32, f32, f32, f32); 3] =
    [(0.3, 0.0, -0.062, 1.0), (0.65, 0.003, -0.058, 0.98), (0.93, 0.006, -0.05, 0.92)];

/// Keel of the skull rings: the jaws narrower than the cranium.
const SKULL_KEEL: f32 = 0.3;

/// Superellipse exponents of the skull rings and of the stop ring.
const SKULL_SQUARENESS: (f32, f32) = (2.1, 2.2);

/// Keel of the muzzle rings.
const MUZZLE_KEEL: f32 = 0.15;

/// Superellipse exponent of the muzzle rings: a boxy muzzle with a flat bridge.
const MUZZLE_SQUARENESS: f32 = 3.0;

/// The head's sections: poll, ears, forehead, brow (at the eyes), stop; then the muzzle.
fn head_sections(d: &Measures, head: &HeadFrame) -> Vec<Section> {
    let (sh, hv, head_hw) = (d.sh, head.depth, d.head_hw);
    let s_stop = d.head_len * (1.0 - d.muzzle_length);
    let s1 = EAR_RING * sh;
    // Along the skull, top and bottom (reference-skull metres), half-width.
    let skull = [
        (POLL_RING * sh, 0.068, -0.062, 0.82 * head_hw),
        (s1, SKULL_TOP, -0.08, head_hw),
        (s1 + FOREHEAD_RING * (s_stop - s1), 0.09, -0.08, head_hw),
        // The brow, still at forehead height, so the stop reads as a step.
        (s1 + BROW_RING * (s_stop - s1), SKULL_TOP, -0.074, 0.86 * head_hw),
    ];
    let mut sec: Vec<Section> = skull
        .iter()
        .map(|&(sa, ut, ub, hw)| Section {
            d: head.at(sa, ut * hv),
            v: head.at(sa, ub * hv),
            hw,
            keel: SKULL_KEEL,
            sq: SKULL_SQUARENESS.0,
        })
        .collect();
    let top_skull = SKULL_TOP * hv;
    let top_muzzle = top_skull - d.stop - MUZZLE_DROP * hv;
    sec.push(Section {
        d: head.at(s_stop, top_muzzle + STOP_RISE * d.stop),
        v: head.at(s_stop, STOP_BOTTOM * hv),
        hw: STOP_SKULL_WIDTH * head_hw + STOP_MUZZLE_WIDTH * d.muzzle_hw,
        keel: SKULL_KEEL,
        sq: SKULL_SQUARENESS.1,
    });
    let mlen = d.head_len - s_stop;
    for (t, dt, ub, w) in MUZZLE_RINGS {
        let sa = s_stop + t * mlen;
        sec.push(Section {
            d: head.at(sa, top_muzzle - dt * hv),
            v: head.at(sa, ub * hv),
            hw: w * d.muzzle_hw,
            keel: MUZZLE_KEEL,
            sq: MUZZLE_SQUARENESS,
        });
    }
    sec
}

/// How far the rump cap's dome turns from straight back towards the top of the rump.
const RUMP_DOME_TILT: f32 = 0.3;

/// Height of the rump cap's dome, reference metres.
const RUMP_DOME: f32 = 0.025;

/// Height of the nose cap's dome, reference-head metres.
const NOSE_DOME: f32 = 0.014;

/// The main tube, rump to nose, and its two end caps.
struct Body {
    /// Vertex ids: `rings[i][k]` is vertex k around ring i.
    rings: Vec<Vec<u32>>,
    /// Face ids: `bands[i][k]` joins rings i and i + 1 from vertex k to k + 1 around.
    bands: Vec<Vec<usize>>,
    /// The rump cap's vertex grid.
    rump: Vec<Vec<u32>>,
    /// The rump cap's faces.
    rump_faces: Vec<Vec<usize>>,
    /// The nose cap's vertex grid.
    nose: Vec<Vec<u32>>,
}

impl Body {
    /// Lofts the tube through `sections` and closes it: the rump cap domed backwards, the nose
    /// cap forwards along `nose_dir`.
    fn new(b: &mut Builder, sections: &[Section], d: &Measures, nose_dir: Vec3) -> Self {
        let rings: Vec<Vec<u32>> =
            sections.iter().map(|sc| (0..AROUND).map(|k| b.vert(sc.point(k))).collect()).collect();
        // Band j joins rings j and j + 1.
        let parts: Vec<Part> = (0..ring::COUNT - 1)
            .map(|j| {
                if j + 1 < ring::NECK + 1 {
                    Part::Torso
                } else if j + 1 < ring::HEAD {
                    Part::Neck
                } else if j < ring::MUZZLE - 1 {
                    Part::Head
                } else {
                    Part::Muzzle
                }
            })
            .collect();
        let bands = b.bands(&rings, &parts, AROUND / 2, true);
        let rear_dir = (sections[ring::RUMP].point(0) - sections[ring::RUMP + 1].point(0)).normalize();
        let rump_dome = Vec3::new(0.0, 0.0, -1.0).lerp(rear_dir, RUMP_DOME_TILT).normalize() * RUMP_DOME * d.s;
        let rump = b.cap(&rings[ring::RUMP], rump_dome);
        let rump_faces = b.grid(&rump, Part::Torso, false);
        let nose = b.cap(&rings[ring::COUNT - 1], nose_dir * NOSE_DOME * d.sh);
        b.grid(&nose, Part::Muzzle, true);
        Body { rings, bands, rump, rump_faces, nose }
    }

    /// Vertex `k` (taken around) of ring `i`.
    fn vertex(&self, i: usize, k: usize) -> u32 {
        self.rings[i][k % AROUND]
    }

    /// The patch of `rings.1` bands from ring `rings.0` and `around.1` faces from `around.0`.
    fn patch(&self, b: &Builder, rings: (usize, usize), around: (usize, usize)) -> Patch {
        b.patch(|i, k| self.vertex(i, k), |i, k| self.bands[i][k % AROUND], rings, around)
    }

    /// The landmarks on the tube and caps.
    fn landmarks(&self) -> Vec<(&'static str, Site)> {
        vec![
            ("nose", Site::Vertex(self.nose[1][2])),
            ("chin", Site::Vertex(self.rings[ring::MUZZLE][AROUND / 2])),
            ("withers", Site::Vertex(self.rings[ring::FORE][0])),
            ("throat", Site::Vertex(self.rings[ring::NECK + 3][AROUND / 2])),
        ]
    }
}

/// A leg: fore or hind, which side, its parts and its landmarks.
struct Leg {
    fore: bool,
    left: bool,
    /// Upper leg, lower leg, paw.
    parts: [Part; 3],
    /// The paw; the elbow or knee; the wrist or hock.
    landmarks: [&'static str; 3],
}

/// The four legs, in the order they are built.
const LEGS: [Leg; 4] = [
    Leg {
        fore: true,
        left: true,
        parts: [Part::LfUpper, Part::LfLower, Part::LfPaw],
        landmarks: ["lf_paw", "lf_elbow", "lf_wrist"],
    },
    Leg {
        fore: true,
        left: false,
        parts: [Part::RfUpper, Part::RfLower, Part::RfPaw],
        landmarks: ["rf_paw", "rf_elbow", "rf_wrist"],
    },
    Leg {
        fore: false,
        left: true,
        parts: [Part::LhUpper, Part::LhLower, Part::LhPaw],
        landmarks: ["lh_paw", "lh_knee", "lh_hock"],
    },
    Leg {
        fore: false,
        left: false,
        parts: [Part::RhUpper, Part::RhLower, Part::RhPaw],
        landmarks: ["rh_paw", "rh_knee", "rh_hock"],
    },
];

/// First face around the tube of a left leg's 2x2 patch, on the lower flank.
const LEG_AROUND: usize = 5;

/// How far the leg rings' cross-sections go from circles towards their patch's square.
const LEG_SQUARENESS: f32 = 0.15;

/// The top leg rings are at most this fraction of their patch's width.
const LEG_TOP_FILL: f32 = 0.9;

/// How many of a leg's rings, from the top, [`LEG_TOP_FILL`] applies to.
const LEG_TOP_RINGS: usize = 2;

/// Fore-leg rings above the paw: elbow, forearm, carpus, pastern. Radii across and along the
/// body, in reference metres scaled with the limbs ([`Measures::limb`]); the elbow ring is deep
/// because the elbow's point sticks out behind.
const FORE_RADII: [(f32, f32); 4] = [(0.042, 0.055), (0.031, 0.035), (0.027, 0.028), (0.026, 0.027)];

/// The elbow ring, from the elbow joint, reference metres.
const ELBOW_RING: Vec3 = Vec3::new(0.0, -0.012, -0.01);

/// The carpus ring, from the wrist joint, reference metres.
const CARPUS_RING: Vec3 = Vec3::new(0.0, 0.004, 0.0);

/// The pastern ring, from the middle of the pastern (wrist to pad joint), reference metres.
const PASTERN_RING: Vec3 = Vec3::new(0.0, 0.0, 0.004);

/// Hind-leg rings above the paw: thigh, stifle, gaskin, hock, metatarsus. Radii as
/// [`FORE_RADII`]; the gaskin ring is deep for the calf behind.
const HIND_RADII: [(f32, f32); 5] = [(0.05, 0.068), (0.04, 0.052), (0.031, 0.042), (0.025, 0.03), (0.024, 0.026)];

/// The stifle ring, from the stifle joint: out, down and back, reference metres.
const STIFLE_RING: Vec3 = Vec3::new(0.004, -0.025, -0.012);

/// The thigh ring, as a fraction of the way from the patch's centre to the stifle ring.
const THIGH_RING: f32 = 0.45;

/// The thigh ring's bulge outwards, reference metres.
const THIGH_OUT: Vec3 = Vec3::new(0.008, 0.0, 0.0);

/// The gaskin ring, as a fraction of the way from the stifle joint to the hock.
const GASKIN_RING: f32 = 0.55;

/// The gaskin ring's shift back, towards the calf, reference metres.
const GASKIN_BACK: Vec3 = Vec3::new(0.0, 0.0, -0.01);

/// The hock ring, from the hock joint, reference metres.
const HOCK_RING: Vec3 = Vec3::new(0.0, 0.003, 0.003);

/// The heel pad, behind the pad joint, in paw lengths.
const PAW_HEEL: f32 = 0.35;

/// The paw's width, in paw lengths.
const PAW_WIDTH: f32 = 0.56;

/// The paw's widest, as a fraction of the pad joint's distance from the midline: big paws on a
/// narrow dog must not touch each other.
const PAW_MAX_WIDTH: f32 = 0.75;

/// The paw's length over the heel-to-toe distance.
const PAW_LENGTH: f32 = 0.6;

/// The paw's top ring, above the pads: its height as a fraction of the pad joint's, its rise
/// (reference-paw metres) and how far it lies behind the paw's middle (paw lengths).
const PAW_TOP: (f32, f32, f32) = (0.95, 0.006, 0.15);

/// The paw's low ring, at the toes: its height as a fraction of the pad joint's and how far it
/// lies forward of the paw's middle (paw lengths).
const PAW_LOW: (f32, f32) = (0.35, 0.05);

/// Lengths of the paw's top and low rings, in paw lengths.
const PAW_RING_LENGTH: [f32; 2] = [0.9, 1.05];

/// Widths of the fore paw's low ring (its toes spread), in paw widths.
const FORE_TOE_SPREAD: f32 = 1.05;

/// Widths of the hind paw's top and low rings, in paw widths: a little narrower than the fore.
const HIND_PAW_WIDTH: [f32; 2] = [0.97, 1.02];

/// A left paw: flattened, its top ring above the pads and its low ring at the toes, forward of
/// the pastern; the sole cap closes it on the ground.
struct Paw {
    top: Vec3,
    low: Vec3,
    width: f32,
    length: f32,
}

impl Paw {
    /// The paw of the leg whose pad and toe joints are `pad` and `tip`.
    fn new(d: &Measures, pad: Vec3, tip: Vec3) -> Self {
        let heel_z = pad.z - PAW_HEEL * d.paw_len;
        let mid_z = 0.5 * (heel_z + tip.z);
        let width = (PAW_WIDTH * d.paw_len).min(PAW_MAX_WIDTH * pad.x);
        let length = PAW_LENGTH * (tip.z - heel_z);
        let scale = d.paw_len / REFERENCE_PAW;
        Paw {
            top: Vec3::new(pad.x, pad.y * PAW_TOP.0 + PAW_TOP.1 * scale, mid_z - PAW_TOP.2 * length),
            low: Vec3::new(pad.x, PAW_LOW.0 * pad.y, mid_z + PAW_LOW.1 * length),
            width,
            length,
        }
    }

    /// The paw's two rings.
    fn rings(&self, fore: bool) -> [LimbRing; 2] {
        let (top_w, low_w) = if fore {
            (self.width, self.width * FORE_TOE_SPREAD)
        } else {
            (self.width * HIND_PAW_WIDTH[0], self.width * HIND_PAW_WIDTH[1])
        };
        [
            LimbRing::untwisted(self.top, top_w, self.length * PAW_RING_LENGTH[0]),
            LimbRing::untwisted(self.low, low_w, self.length * PAW_RING_LENGTH[1]),
        ]
    }

    /// The middle of the sole, on the ground under the low ring.
    fn sole(&self) -> Vec3 {
        Vec3::new(self.low.x, 0.0, self.low.z)
    }
}

/// Rings of a leg above its paw, from `centres` and `radii` (as [`FORE_RADII`]).
fn leg_rings(d: &Measures, centres: &[Vec3], radii: &[(f32, f32)], paw: [LimbRing; 2]) -> Vec<LimbRing> {
    let mut rings: Vec<LimbRing> =
        centres.iter().zip(radii).map(|(&c, &(ra, rb))| LimbRing::untwisted(c, ra * d.limb, rb * d.limb)).collect();
    rings.extend(paw);
    rings
}

/// The left fore leg's rings, elbow to toes.
fn fore_rings(d: &Measures, joints: &[Vec3; JOINT_COUNT], paw: &Paw) -> Vec<LimbRing> {
    let (elbow, wrist, pad) = (joint(joints, "lForearm"), joint(joints, "lWrist"), joint(joints, "lHand"));
    let s = d.s;
    let centres = [
        elbow + ELBOW_RING * s,
        lerp(elbow, wrist, 0.5),
        wrist + CARPUS_RING * s,
        lerp(wrist, pad, 0.5) + PASTERN_RING * s,
    ];
    leg_rings(d, &centres, &FORE_RADII, paw.rings(true))
}

/// The left hind leg's rings, thigh to toes; the thigh ring starts from the patch's centre
/// `patch_centre` (on the left side).
fn hind_rings(d: &Measures, joints: &[Vec3; JOINT_COUNT], paw: &Paw, patch_centre: Vec3) -> Vec<LimbRing> {
    let (stifle, hock, pad) = (joint(joints, "lLowerLeg"), joint(joints, "lAnkle"), joint(joints, "lFoot"));
    let s = d.s;
    let stifle_ring = stifle + STIFLE_RING * s;
    let centres = [
        lerp(patch_centre, stifle_ring, THIGH_RING) + THIGH_OUT * s,
        stifle_ring,
        lerp(stifle, hock, GASKIN_RING) + GASKIN_BACK * s,
        hock + HOCK_RING * s,
        lerp(hock, pad, 0.5),
    ];
    leg_rings(d, &centres, &HIND_RADII, paw.rings(false))
}

/// Left-side leg `rings` moved to `side`, the top ones no wider than `patch`: a thick leg under
/// a narrow chest must not fold under the belly.
fn fit_leg_rings(b: &Builder, patch: &Patch, rings: Vec<LimbRing>, side: f32) -> Vec<LimbRing> {
    // Half the distance between the patch's two sides across `axis` (each side's 3 vertices
    // averaged).
    let half = |axis: usize| {
        let (mut lo, mut hi) = (Vec3::ZERO, Vec3::ZERO);
        for (k, l) in patch.local.iter().enumerate() {
            let p = b.pos[patch.boundary[k] as usize];
            if l[axis] < -0.5 {
                lo += p / 3.0;
            } else if l[axis] > 0.5 {
                hi += p / 3.0;
            }
        }
        0.5 * (hi - lo).length()
    };
    let (half_a, half_b) = (half(0), half(1));
    rings
        .into_iter()
        .enumerate()
        .map(|(j, r)| {
            let (ra, rb) = if j < LEG_TOP_RINGS {
                (r.ra.min(LEG_TOP_FILL * half_a), r.rb.min(LEG_TOP_FILL * half_b))
            } else {
                (r.ra, r.rb)
            };
            LimbRing { c: mirror(r.c, side), ra, rb, ..r }
        })
        .collect()
}

/// Extrudes `leg` from its 2x2 patch on the lower flank (around 5..7 on the left, 9..11 on the
/// right; over the three rings from [`ring::FORE`] or [`ring::HIND`]); returns its landmarks.
fn add_leg(
    b: &mut Builder,
    body: &Body,
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
    leg: &Leg,
) -> [(&'static str, Site); 3] {
    let side = if leg.left { 1.0 } else { -1.0 };
    let a0 = around_start(leg.left, LEG_AROUND, 2);
    let b0 = if leg.fore { ring::FORE } else { ring::HIND };
    let patch = body.patch(b, (b0, 2), (a0, 2));
    let (_, centre) = b.patch_frame(&patch);
    let axes = b.patch_axes(&patch);
    let (pad, tip) = if leg.fore { ("lHand", "lFinger") } else { ("lFoot", "lToe") };
    let paw = Paw::new(d, joint(joints, pad), joint(joints, tip));
    let rings = if leg.fore { fore_rings(d, joints, &paw) } else { hind_rings(d, joints, &paw, mirror(centre, side)) };
    let rings = fit_leg_rings(b, &patch, rings, side);
    let pos = limb_rings(centre, axes, &patch.local, &rings, LEG_SQUARENESS);
    let [upper, lower, paw_part] = leg.parts;
    let parts: &[Part] = if leg.fore {
        &[upper, lower, lower, lower, paw_part, paw_part]
    } else {
        &[upper, upper, lower, lower, lower, paw_part, paw_part]
    };
    let seam = seam_index(&patch.local, Vec2::new(0.0, -1.0));
    let (ids, _, interior) = b.extrude(&patch, &pos, parts, paw_part, &[mirror(paw.sole(), side)], seam);
    // The elbow at the back of the elbow ring, the knee at the front of the stifle ring; the
    // wrist at the front of the carpus ring, the hock at the back of the hock ring (ring 0 of
    // `ids` is the patch boundary).
    let (joint_ring, joint_dir, end_ring, end_dir) = if leg.fore { (1, -1.0, 3, 1.0) } else { (2, 1.0, 4, -1.0) };
    let at = |j: usize, dir: f32| Site::Vertex(ids[j][seam_index(&patch.local, Vec2::new(0.0, dir))]);
    let [paw_name, joint_name, end_name] = leg.landmarks;
    [(paw_name, Site::Vertex(interior[0])), (joint_name, at(joint_ring, joint_dir)), (end_name, at(end_ring, end_dir))]
}

/// Skeleton index of the tail's base joint; the tail's joints follow it to [`TAIL_END`].
const TAIL_BASE: usize = 35;

/// Skeleton index of the tail's end joint.
const TAIL_END: usize = 42;

/// Tail joints nearer the tail base than this many times the patch's distance from it are
/// skipped: the tail's path starts at the patch and must not turn back to them.
const TAIL_SKIP: f32 = 1.2;

/// The shortest stub of a docked tail, reference metres.
const DOCKED_STUB: f32 = 0.02;

/// The tail rings' largest radius, as a fraction of the tail's length: no thicker than the tail
/// is long.
const TAIL_MAX_RADIUS: f32 = 0.2;

/// The tail rings: where along the tail (0 at its patch, 1 at the tip) and their radius as a
/// fraction of the root's.
const TAIL_RINGS: [(f32, f32); 7] =
    [(0.08, 1.0), (0.22, 0.88), (0.37, 0.78), (0.52, 0.68), (0.67, 0.58), (0.82, 0.48), (0.95, 0.36)];

/// A polyline, walked by arc length.
struct Path {
    points: Vec<Vec3>,
    cum: Vec<f32>,
}

impl Path {
    fn new(points: Vec<Vec3>) -> Self {
        let cum = cumulative(&points);
        Path { points, cum }
    }

    fn length(&self) -> f32 {
        self.cum[self.cum.len() - 1]
    }

    /// The point a fraction `t` of the way along.
    fn at(&self, t: f32) -> Vec3 {
        let (chain, cum) = (&self.points, &self.cum);
        let d = t * self.length();
        for i in 0..chain.len() - 1 {
            if d <= cum[i + 1] || i == chain.len() - 2 {
                let seg = (cum[i + 1] - cum[i]).max(1e-6);
                return lerp(chain[i], chain[i + 1], ((d - cum[i]) / seg).clamp(0.0, 1.0));
            }
        }
        chain[chain.len() - 1]
    }
}

/// The tail's path: from the middle of its patch, `centre`, along the tail joints that lie
/// beyond it.
fn tail_path(centre: Vec3, joints: &[Vec3; JOINT_COUNT], s: f32) -> Path {
    let base = joints[TAIL_BASE];
    let root_gap = (centre - base).length();
    let mut chain = vec![centre];
    chain.extend((TAIL_BASE + 1..=TAIL_END).map(|k| joints[k]).filter(|p| (*p - base).length() > root_gap * TAIL_SKIP));
    if chain.len() < 2 {
        // A docked tail: a stub pointing the way the tail would.
        let dir = (joints[TAIL_END] - base).normalize_or(Vec3::NEG_Z);
        chain.push(centre + dir * (DOCKED_STUB * s).max((joints[TAIL_END] - base).length() - root_gap));
    }
    Path::new(chain)
}

/// Extrudes the tail from the 2x2 patch at the top centre of the rump cap; returns its
/// landmarks.
fn add_tail(b: &mut Builder, body: &Body, d: &Measures, joints: &[Vec3; JOINT_COUNT]) -> [(&'static str, Site); 2] {
    let patch = b.patch(|r, c| body.rump[r][c], |r, c| body.rump_faces[r][c], (0, 2), (1, 2));
    let (_, centre) = b.patch_frame(&patch);
    let axes = b.patch_axes(&patch);
    let path = tail_path(centre, joints, d.s);
    let r_max = TAIL_MAX_RADIUS * path.length();
    let rings: Vec<LimbRing> = TAIL_RINGS
        .iter()
        .map(|&(t, r)| LimbRing {
            c: path.at(t),
            ra: (d.tail_r * r).min(r_max * r),
            rb: (d.tail_r * r).min(r_max * r),
            twist: 0.0,
        })
        .collect();
    let pos = limb_rings(centre, axes, &patch.local, &rings, 0.0);
    let tip = path.at(1.0);
    let seam = seam_index(&patch.local, Vec2::new(0.0, 1.0));
    let parts = [Part::Tail; TAIL_RINGS.len()];
    let (_, _, interior) = b.extrude(&patch, &pos, &parts, Part::Tail, &[tip], seam);
    [("tail_base", Site::Vertex(body.rump[0][2])), ("tail_tip", Site::Vertex(interior[0]))]
}

/// First face around the tube of the left ear's 1x2 patch on the skull.
const EAR_AROUND: usize = 1;

/// How far the ear's curve leaves the skull along its normal before it turns to the tip, in ear
/// lengths: [`EAR_LIFT`] plus [`EAR_LIFT_DROOP`] times the droop.
const EAR_LIFT: f32 = 0.3;

/// See [`EAR_LIFT`]: hanging ears stand further off the skull.
const EAR_LIFT_DROOP: f32 = 0.15;

/// The droop at which ears start to be held clear of the cheek.
const EAR_HANG_FROM: f32 = 0.2;

/// The range of droop over which ears come to be held fully clear of the cheek.
const EAR_HANG_OVER: f32 = 0.6;

/// A hanging ear's least distance from the midline: this many skull half-widths, plus
/// [`EAR_CHEEK_GAP`].
const EAR_CLEARANCE: f32 = 1.16;

/// See [`EAR_CLEARANCE`]: a gap beyond the cheek, reference metres.
const EAR_CHEEK_GAP: f32 = 0.013;

/// The ear flap's thickness at its base, reference metres.
const EAR_THICKNESS: f32 = 0.012;

/// Along the ear, where it is fully turned and held clear: its middle ring.
const EAR_TURNED: f32 = 0.62;

/// How far an erect ear turns its broad face forward above the base, radians.
const EAR_TWIST: f32 = 1.2;

/// The ear rings: where along the ear's curve, their width in base lengths and their
/// thickness as a fraction of [`EAR_THICKNESS`].
const EAR_RINGS: [(f32, f32, f32); 3] = [(0.3, 0.95, 1.0), (0.62, 0.74, 0.8), (0.9, 0.36, 0.6)];

/// Extrudes an ear from its 1x2 patch on the skull (around 1..2 on the left, 14..15 on the
/// right; the rings from the poll to the forehead); returns its landmarks.
fn add_ear(
    b: &mut Builder,
    body: &Body,
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
    left: bool,
) -> [(&'static str, Site); 2] {
    let a0 = around_start(left, EAR_AROUND, 1);
    let patch = body.patch(b, (ring::HEAD, 2), (a0, 1));
    let (normal, centre) = b.patch_frame(&patch);
    let axes = b.patch_axes(&patch);
    let (inner, outer) = if left { ("lEarInner", "lEarOuter") } else { ("rEarInner", "rEarOuter") };
    let (inner, outer) = (joint(joints, inner), joint(joints, outer));
    let ear_len = (outer - inner).length();
    let tip = centre + (outer - inner);
    // The ear leaves the skull along its normal, then turns to the tip; hanging ears are kept
    // clear of the cheek.
    let ctrl = centre + normal * (ear_len * (EAR_LIFT + EAR_LIFT_DROOP * d.ear_droop));
    let side = if left { 1.0 } else { -1.0 };
    let hang = ((d.ear_droop - EAR_HANG_FROM) / EAR_HANG_OVER).clamp(0.0, 1.0);
    let clear = (EAR_CLEARANCE * d.head_hw + EAR_CHEEK_GAP * d.s) * hang * hang * (3.0 - 2.0 * hang);
    let base_len =
        (b.pos[body.vertex(ring::HEAD + 2, a0) as usize] - b.pos[body.vertex(ring::HEAD, a0) as usize]).length();
    let thick = EAR_THICKNESS * d.s;
    let rings: Vec<LimbRing> = EAR_RINGS
        .iter()
        .map(|&(t, w, th)| {
            let mut c = bezier(centre, ctrl, tip, t);
            c.x = side * (side * c.x).max(clear * (t / EAR_TURNED).min(1.0));
            // Erect ears turn their broad face forward above the base.
            let twist = side * (1.0 - d.ear_droop) * EAR_TWIST * (t / EAR_TURNED).min(1.0);
            LimbRing { c, ra: thick * th, rb: 0.5 * base_len * w, twist }
        })
        .collect();
    let pos = limb_rings(centre, axes, &patch.local, &rings, 0.0);
    let part = if left { Part::LeftEar } else { Part::RightEar };
    let seam = seam_index(&patch.local, Vec2::new(0.0, -1.0));
    let (ids, _, _) = b.extrude(&patch, &pos, &[part; EAR_RINGS.len()], part, &[], seam);
    let last = &ids[ids.len() - 1];
    let mid = |a: f32| last[seam_index(&patch.local, Vec2::new(a, 0.0))];
    let (base_name, tip_name) =
        if left { ("left_ear_base", "left_ear_tip") } else { ("right_ear_base", "right_ear_tip") };
    [
        (base_name, Site::Vertex(ids[0][seam_index(&patch.local, Vec2::new(side, 0.0))])),
        (tip_name, Site::Edge(mid(-1.0), mid(1.0))),
    ]
}

/// First face around the tube of the left eye's 1x1 patch, behind the stop.
const EYE_AROUND: usize = 2;

/// The eyelid's rim: how far in from the patch's boundary towards its centre, and how far out
/// along its normal, reference-head metres.
const EYELID: (f32, f32) = (0.35, 0.003);

/// The eyeball, inside the lid: as [`EYELID`].
const EYEBALL: (f32, f32) = (0.62, 0.002);

/// Insets an eye into its patch (around 2..3 on the left, 13..14 on the right; the band from
/// the brow ring to the stop) twice: a lid rim (head) and the eyeball (eye). Returns its
/// landmark.
fn add_eye(b: &mut Builder, body: &Body, d: &Measures, left: bool) -> (&'static str, Site) {
    let a0 = around_start(left, EYE_AROUND, 1);
    let patch = body.patch(b, (ring::HEAD + 3, 1), (a0, 1));
    let (normal, centre) = b.patch_frame(&patch);
    let port: Vec<Vec3> = patch.boundary.iter().map(|&v| b.pos[v as usize]).collect();
    let inset = |(t, out): (f32, f32)| -> Vec<Vec3> {
        port.iter().map(|&p| lerp(p, centre, t) + normal * out * d.sh).collect()
    };
    let part = if left { Part::LeftEye } else { Part::RightEye };
    let (_, cap, _) = b.extrude(&patch, &[inset(EYELID), inset(EYEBALL)], &[Part::Head, part], part, &[], 0);
    (if left { "left_eye" } else { "right_eye" }, Site::Face(cap[0] as u32))
}

/// Builds the cage of the dog with morphology `m` and rest skeleton `joints`.
pub fn build_cage(m: &Morphology, joints: &[Vec3; JOINT_COUNT]) -> Cage {
    let d = Measures::new(m);
    let dorsal = Dorsal::new(joints, d.skin);
    let head = HeadFrame::new(&d, joints);
    let brisket = joint(joints, "lForearm").y - BRISKET_BELOW_ELBOW * d.s;
    let neck = Neck::new(&d, joints, &dorsal, &head, brisket);
    let mut sections = trunk_sections(&d, joints, &dorsal, &neck, brisket);
    sections.extend(neck_sections(&d, &neck));
    sections.extend(head_sections(&d, &head));
    debug_assert_eq!(sections.len(), ring::COUNT);

    let mut b = Builder::default();
    let body = Body::new(&mut b, &sections, &d, head.dir);
    let mut landmarks = body.landmarks();
    for leg in &LEGS {
        landmarks.extend(add_leg(&mut b, &body, &d, joints, leg));
    }
    landmarks.extend(add_tail(&mut b, &body, &d, joints));
    for left in [true, false] {
        landmarks.extend(add_ear(&mut b, &body, &d, joints, left));
    }
    for left in [true, false] {
        landmarks.push(add_eye(&mut b, &body, &d, left));
    }
    b.finish(landmarks)
}

/// The boundary index whose patch coordinates are nearest `want`.
fn seam_index(local: &[Vec2], want: Vec2) -> usize {
    let mut best = 0;
    for (k, l) in local.iter().enumerate() {
        if (*l - want).length_squared() < (local[best] - want).length_squared() - 1e-6 {
            best = k;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_indices_are_the_tail_joints() {
        assert_eq!(joint_index("tailBase"), Some(TAIL_BASE));
        assert_eq!(joint_index("tailEnd"), Some(TAIL_END));
    }
}
