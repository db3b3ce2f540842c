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

/// Builds the cage of the dog with morphology `m` and rest skeleton `joints`.
pub fn build_cage(m: &Morphology, joints: &[Vec3; JOINT_COUNT]) -> Cage {
    let jt = |name: &str| joints[joint_index(name).expect("known joint")];
    let h = m.withers_height;
    let s = h / 0.57;
    let depth = m.chest_depth * h;
    let chest_hw = 0.5 * m.chest_width * h;
    let waist_hw = chest_hw * m.waist_width;
    let hip_hw = 0.5 * (chest_hw + waist_hw);
    let neck_r = 0.5 * m.neck_thickness * h;
    let head_len = m.head_length * h;
    let sh = head_len / 0.215;
    let head_hw = 0.5 * m.head_width * head_len;
    let muzzle_hw = head_hw * m.muzzle_width;
    let stop = m.stop_depth * head_len;
    let tail_r = 0.5 * m.tail_thickness * h;
    let paw_len = m.paw_size * h;
    let limb = s * (0.6 + 0.4 * m.chest_width / 0.47);
    let skin = 0.028 * s;
    let tuck = m.tuck_up;

    let (root, spine1, spine2) = (jt("root"), jt("spine01"), jt("spine02"));
    let tail_base = jt("tailBase");
    let (arm, elbow) = (jt("lArm"), jt("lForearm"));
    let (hip, stifle) = (jt("lLeg"), jt("lLowerLeg"));
    let (head, nose) = (jt("head"), jt("nose"));
    let brisket = elbow.y - 0.008 * s;

    // Dorsal line over the back, from the spine joints.
    let spine_pts = [tail_base, root, spine1, spine2];
    let dorsal = |z: f32| -> f32 {
        let y = if z <= spine_pts[0].z {
            spine_pts[0].y
        } else if z >= spine_pts[3].z {
            spine_pts[3].y
        } else {
            let mut y = spine_pts[3].y;
            for w in spine_pts.windows(2) {
                if z >= w[0].z && z <= w[1].z {
                    let t = (z - w[0].z) / (w[1].z - w[0].z).max(1e-6);
                    y = w[0].y + (w[1].y - w[0].y) * t;
                }
            }
            y
        };
        y + skin
    };

    // Trunk ring positions along z, placed so that the leg patches sit over the legs.
    // The rump ends just behind the tail root, which sits at the surface.
    let z_rear = tail_base.z - 0.012 * s;
    let z_thigh = 0.5 * (hip.z + stifle.z) - 0.005 * s;
    // Centred nearer the elbow than the shoulder, so the elbow ring sits under its patch.
    let z_fore = elbow.z + 0.25 * (arm.z - elbow.z);
    let (span_h, span_f) = (0.062 * s, 0.06 * s);
    let mut zs = [0.0f32; 10];
    zs[0] = z_rear;
    zs[1] = z_thigh - span_h;
    zs[2] = z_thigh;
    zs[3] = z_thigh + span_h;
    zs[7] = z_fore - span_f;
    zs[8] = z_fore;
    zs[9] = z_fore + span_f;
    for k in 4..7 {
        zs[k] = zs[3] + (zs[7] - zs[3]) * (k - 3) as f32 / 4.0;
    }
    let at = |z: f32, y: f32| Vec3::new(0.0, y, z);

    // Head frame: along the skull to the nose, and up.
    let hdir = (nose - head).normalize();
    let hup = Vec3::new(0.0, hdir.z, -hdir.y).normalize();
    // Skull depth grows with head length and width, but a short or thin neck cannot carry a
    // skull much deeper than itself (the jaw would reach down through the throat).
    let neck_chain = (jt("head") - jt("neck01")).length();
    let hv = (0.5 * (sh + head_hw / 0.06)).min(10.0 * neck_chain / s).min(20.0 * neck_r / s);
    let head_pt = |sa: f32, u: f32| head + hdir * sa + hup * u;

    // Neck: crest and throat curves from the withers / prosternum to the poll / jaw.
    let neck01 = jt("neck01");
    let naxis = (head - neck01).normalize();
    let nback = Vec3::new(0.0, naxis.z, -naxis.y).normalize();
    let nmid = lerp(neck01, head, 0.5);
    let withers_pt = at(spine2.z + 0.025 * s, dorsal(spine2.z) + 0.012 * s);
    // The neck ends a little behind the first skull ring, so the rings of the bend under the
    // jaw do not overtake each other.
    let poll = head_pt(-0.06 * sh, 0.058 * hv);
    let crest = |t: f32| bezier(withers_pt, nmid + nback * neck_r * 1.45, poll, t);
    let prosternum = at(arm.z + 0.045 * s, brisket + 0.40 * depth);
    let jaw = head_pt(-0.055 * sh, -0.05 * hv);
    let throat_ctrl = Vec3::new(0.0, lerp(prosternum, jaw, 0.6).y, prosternum.z.max(jaw.z) + 0.01 * s);
    let throat = |t: f32| bezier(prosternum, throat_ctrl.lerp(nmid - nback * neck_r, 0.5), jaw, t);

    let mut sec: Vec<Section> = Vec::with_capacity(ring::COUNT);
    // Trunk: dorsal line, belly line (tuck-up at the loin), widths.
    let belly = [
        hip.y - 0.28 * depth,
        // Over the thighs the flank stays above the stifle, so the thigh hangs free of the
        // trunk and the stifle bends inside the leg, not at the belly.
        (hip.y - 0.42 * depth).max(stifle.y + 0.05 * s),
        (hip.y - (0.46 - 0.1 * tuck) * depth).max(stifle.y + 0.045 * s),
        (hip.y - (0.44 - 0.15 * tuck) * depth).max(stifle.y + 0.05 * s),
        brisket + (0.22 + 0.6 * tuck) * depth,
        brisket + (0.08 + 0.35 * tuck) * depth,
        brisket + 0.02 * depth,
        brisket,
        brisket,
        brisket + 0.08 * depth,
    ];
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
    for i in 0..10 {
        let z = zs[i];
        let d = match i {
            0 => at(z, dorsal(z) - 0.02 * s),
            8 => lerp(withers_pt, crest(0.1), 0.5),
            9 => crest(0.14),
            _ => at(z, dorsal(z)),
        };
        let d = if i == 7 { at(z.min(withers_pt.z - 0.01 * s), d.y) } else { d };
        // The chest narrows to a keel; the thighs make the rear wider below than above.
        let keel = if i >= 5 {
            0.28
        } else if (1..=3).contains(&i) {
            -0.12
        } else {
            0.12
        };
        sec.push(Section { d, v: at(z, belly[i]), hw: widths[i], keel, sq: 2.3 });
    }
    // Neck rings.
    for t in [0.28f32, 0.48, 0.68, 0.86] {
        // Wide where it meets the shoulders, narrowing under the skull.
        let hw = neck_r * (1.5 - 0.75 * t) * 0.92;
        sec.push(Section { d: crest(t), v: throat(t), hw, keel: 0.1, sq: 2.0 });
    }
    // Head rings: poll, ears, forehead, eyes, stop; then muzzle.
    let s_stop = head_len * (1.0 - m.muzzle_length);
    let s1 = 0.012 * sh;
    let skull = [
        (-0.022 * sh, 0.068, -0.062, 0.82 * head_hw),
        (s1, 0.086, -0.08, head_hw),
        (s1 + 0.32 * (s_stop - s1), 0.09, -0.08, head_hw),
        // The brow, still at forehead height, so the stop reads as a step.
        (s1 + 0.72 * (s_stop - s1), 0.086, -0.074, 0.86 * head_hw),
    ];
    for (sa, ut, ub, hw) in skull {
        sec.push(Section { d: head_pt(sa, ut * hv), v: head_pt(sa, ub * hv), hw, keel: 0.3, sq: 2.1 });
    }
    let top_skull = 0.086 * hv;
    let top_muzzle = top_skull - stop - 0.008 * hv;
    sec.push(Section {
        d: head_pt(s_stop, top_muzzle + 0.2 * stop),
        v: head_pt(s_stop, -0.066 * hv),
        hw: 0.55 * head_hw + 0.45 * muzzle_hw,
        keel: 0.3,
        sq: 2.2,
    });
    let mlen = head_len - s_stop;
    for (t, dt, ub, w) in [(0.3f32, 0.0f32, -0.062f32, 1.0f32), (0.65, 0.003, -0.058, 0.98), (0.93, 0.006, -0.05, 0.92)]
    {
        let sa = s_stop + t * mlen;
        sec.push(Section {
            d: head_pt(sa, top_muzzle - dt * hv),
            v: head_pt(sa, ub * hv),
            hw: w * muzzle_hw,
            keel: 0.15,
            // A boxy muzzle with a flat bridge.
            sq: 3.0,
        });
    }
    debug_assert_eq!(sec.len(), ring::COUNT);

    let mut b = Builder::default();
    let tube: Vec<Vec<u32>> = sec.iter().map(|sc| (0..AROUND).map(|k| b.vert(sc.point(k))).collect()).collect();
    let mut parts = vec![Part::Torso; ring::COUNT - 1];
    for (j, p) in parts.iter_mut().enumerate() {
        *p = if j + 1 < ring::NECK + 1 {
            Part::Torso
        } else if j + 1 < ring::HEAD {
            Part::Neck
        } else if j < ring::MUZZLE - 1 {
            Part::Head
        } else {
            Part::Muzzle
        };
    }
    let tube_faces = b.bands(&tube, &parts, AROUND / 2, true);

    // End caps: 5x5 grids whose border is the end ring (k = 0 at the top centre, increasing
    // towards +x), interior by bilinear blending of the border plus a dome.
    let border = |r: usize, c: usize| -> usize {
        // Ring index of border cell (r, c) of a 5x5 grid, columns along +x, rows downwards.
        match (r, c) {
            (0, c) if c >= 2 => c - 2,
            (r, 4) => 2 + r,
            (4, c) => 6 + (4 - c),
            (r, 0) => 10 + (4 - r),
            (0, c) => 14 + c,
            _ => unreachable!("interior"),
        }
    };
    let cap_grid = |b: &mut Builder, ring_ids: &[u32], dome: Vec3| -> Vec<Vec<u32>> {
        let p = |b: &Builder, r: usize, c: usize| b.pos[ring_ids[border(r, c)] as usize];
        let mut g = vec![vec![0u32; 5]; 5];
        for r in 0..5 {
            for c in 0..5 {
                g[r][c] = if r == 0 || r == 4 || c == 0 || c == 4 {
                    ring_ids[border(r, c)]
                } else {
                    let (u, v) = (c as f32 / 4.0, r as f32 / 4.0);
                    // Coons patch of the border.
                    let lr = p(b, r, 0) * (1.0 - u) + p(b, r, 4) * u;
                    let tb = p(b, 0, c) * (1.0 - v) + p(b, 4, c) * v;
                    let corners = (p(b, 0, 0) * (1.0 - u) + p(b, 0, 4) * u) * (1.0 - v)
                        + (p(b, 4, 0) * (1.0 - u) + p(b, 4, 4) * u) * v;
                    let bump = (1.0 - (2.0 * u - 1.0).powi(2)) * (1.0 - (2.0 * v - 1.0).powi(2));
                    let q = lr + tb - corners + dome * bump;
                    b.vert(q)
                };
            }
        }
        g
    };
    let rear_dir = (sec[0].point(0) - sec[1].point(0)).normalize();
    let rump =
        cap_grid(&mut b, &tube[ring::RUMP], Vec3::new(0.0, 0.0, -1.0).lerp(rear_dir, 0.3).normalize() * 0.025 * s);
    let rump_faces = b.grid(&rump, Part::Torso, false);
    let nose_dir = hdir;
    let nose_cap = cap_grid(&mut b, &tube[ring::COUNT - 1], nose_dir * 0.014 * sh);
    b.grid(&nose_cap, Part::Muzzle, true);

    let mut landmarks: Vec<(&'static str, Site)> = vec![
        ("nose", Site::Vertex(nose_cap[1][2])),
        ("chin", Site::Vertex(tube[ring::MUZZLE][AROUND / 2])),
        ("withers", Site::Vertex(tube[ring::FORE][0])),
        ("throat", Site::Vertex(tube[ring::NECK + 3][AROUND / 2])),
    ];

    let tv = |i: usize, k: usize| tube[i][k % AROUND];
    let tf = |i: usize, k: usize| tube_faces[i][k % AROUND];

    // Legs: 2x2 patches on the lower flanks (around 5..7 on the left, 9..11 on the right).
    let paw_scale = paw_len / 0.07;
    for (leg, fore, left) in [(0usize, true, true), (1, true, false), (2, false, true), (3, false, false)] {
        let side = if left { 1.0 } else { -1.0 };
        let a0 = if left { 5 } else { AROUND - 7 };
        let b0 = if fore { ring::FORE } else { ring::HIND };
        let patch = b.patch(tv, tf, (b0, 2), (a0, 2));
        let (_, centre) = b.patch_frame(&patch);
        let axes = b.patch_axes(&patch);
        let mir = |p: Vec3| Vec3::new(p.x * side, p.y, p.z);
        let (j_top, j_mid, j_pad, j_tip) = if fore {
            (jt("lForearm"), jt("lWrist"), jt("lHand"), jt("lFinger"))
        } else {
            (jt("lLowerLeg"), jt("lAnkle"), jt("lFoot"), jt("lToe"))
        };
        let heel_z = j_pad.z - 0.35 * paw_len;
        let paw_mid_z = 0.5 * (heel_z + j_tip.z);
        // Big paws on a narrow dog must not touch each other.
        let pw = (0.56 * paw_len).min(0.75 * j_pad.x);
        let pl = 0.6 * (j_tip.z - heel_z);
        let ring = |c: Vec3, ra: f32, rb: f32| LimbRing { c, ra, rb, twist: 0.0 };
        let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z) * s;
        // The paw: a flattened ring above the pads and a wide one at the toes, forward of the
        // pastern; the sole cap closes it on the ground.
        let paw_top = Vec3::new(j_pad.x, j_pad.y * 0.95 + 0.006 * paw_scale, paw_mid_z - 0.15 * pl);
        let paw_low = Vec3::new(j_pad.x, 0.35 * j_pad.y, paw_mid_z + 0.05 * pl);
        let rings: Vec<LimbRing> = if fore {
            vec![
                // Elbow (its point sticks out behind), forearm, carpus, pastern.
                ring(j_top + v(0.0, -0.012, -0.01), 0.042 * limb, 0.055 * limb),
                ring(lerp(j_top, j_mid, 0.5), 0.031 * limb, 0.035 * limb),
                ring(j_mid + v(0.0, 0.004, 0.0), 0.027 * limb, 0.028 * limb),
                ring(lerp(j_mid, j_pad, 0.5) + v(0.0, 0.0, 0.004), 0.026 * limb, 0.027 * limb),
                ring(paw_top, pw, pl * 0.9),
                ring(paw_low, pw * 1.05, pl * 1.05),
            ]
        } else {
            let hock = jt("lAnkle");
            vec![
                // Thigh, stifle, gaskin (calf behind), hock, metatarsus.
                ring(
                    lerp(mir(centre), j_top + v(0.004, -0.025, -0.012), 0.45) + v(0.008, 0.0, 0.0),
                    0.05 * limb,
                    0.068 * limb,
                ),
                ring(j_top + v(0.004, -0.025, -0.012), 0.04 * limb, 0.052 * limb),
                ring(lerp(j_top, hock, 0.55) + v(0.0, 0.0, -0.01), 0.031 * limb, 0.042 * limb),
                ring(hock + v(0.0, 0.003, 0.003), 0.025 * limb, 0.03 * limb),
                ring(lerp(hock, j_pad, 0.5), 0.024 * limb, 0.026 * limb),
                ring(paw_top, pw * 0.97, pl * 0.9),
                ring(paw_low, pw * 1.02, pl * 1.05),
            ]
        };
        // The top rings are no wider (across the patch) than the patch itself, so a thick leg
        // under a narrow chest does not fold under the belly.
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
        let rings: Vec<LimbRing> = rings
            .into_iter()
            .enumerate()
            .map(|(j, r)| {
                let (ra, rb) = if j < 2 { (r.ra.min(0.9 * half_a), r.rb.min(0.9 * half_b)) } else { (r.ra, r.rb) };
                LimbRing { c: mir(r.c), ra, rb, ..r }
            })
            .collect();
        let pos = limb_rings(centre, axes, &patch.local, &rings, 0.15);
        let (upper, lower, paw) = [
            (Part::LfUpper, Part::LfLower, Part::LfPaw),
            (Part::RfUpper, Part::RfLower, Part::RfPaw),
            (Part::LhUpper, Part::LhLower, Part::LhPaw),
            (Part::RhUpper, Part::RhLower, Part::RhPaw),
        ][leg];
        let parts: &[Part] =
            if fore { &[upper, lower, lower, lower, paw, paw] } else { &[upper, upper, lower, lower, lower, paw, paw] };
        let sole = mir(Vec3::new(j_pad.x, 0.0, paw_mid_z + 0.05 * pl));
        let seam = seam_index(&patch.local, Vec2::new(0.0, -1.0));
        let (ids, _, interior) = b.extrude(&patch, &pos, parts, paw, &[sole], seam);
        let name = |f: &'static str, r: &'static str| if left { f } else { r };
        let (lname, rname) = if fore {
            (("lf_paw", "rf_paw"), ("lf_elbow", "rf_elbow"))
        } else {
            (("lh_paw", "rh_paw"), ("lh_knee", "rh_knee"))
        };
        landmarks.push((name(lname.0, lname.1), Site::Vertex(interior[0])));
        // Elbow: back of the elbow ring; knee: front of the stifle ring.
        let (ring_j, dir) = if fore { (1, Vec2::new(0.0, -1.0)) } else { (2, Vec2::new(0.0, 1.0)) };
        landmarks.push((name(rname.0, rname.1), Site::Vertex(ids[ring_j][seam_index(&patch.local, dir)])));
        let (mname, mring, mdir) = if fore {
            (name("lf_wrist", "rf_wrist"), 3, Vec2::new(0.0, 1.0))
        } else {
            (name("lh_hock", "rh_hock"), 4, Vec2::new(0.0, -1.0))
        };
        landmarks.push((mname, Site::Vertex(ids[mring][seam_index(&patch.local, mdir)])));
    }

    // Tail: 2x2 patch at the top centre of the rump cap.
    {
        let patch = b.patch(|r, c| rump[r][c], |r, c| rump_faces[r][c], (0, 2), (1, 2));
        let (_, centre) = b.patch_frame(&patch);
        let axes = b.patch_axes(&patch);
        // The tail's path starts at the middle of its patch and follows the tail joints that lie
        // beyond it; rings are no thicker than the tail is long.
        let root_gap = (centre - joints[35]).length();
        let mut chain = vec![centre];
        chain.extend((36..43).map(|k| joints[k]).filter(|p| (*p - joints[35]).length() > root_gap * 1.2));
        if chain.len() < 2 {
            // A docked tail: a stub pointing the way the tail would.
            let dir = (joints[42] - joints[35]).normalize_or(Vec3::NEG_Z);
            chain.push(centre + dir * (0.02 * s).max((joints[42] - joints[35]).length() - root_gap));
        }
        let cum = cumulative(&chain);
        let total = cum[cum.len() - 1];
        let along = |t: f32| -> Vec3 {
            let d = t * total;
            for i in 0..chain.len() - 1 {
                if d <= cum[i + 1] || i == chain.len() - 2 {
                    let seg = (cum[i + 1] - cum[i]).max(1e-6);
                    return lerp(chain[i], chain[i + 1], ((d - cum[i]) / seg).clamp(0.0, 1.0));
                }
            }
            chain[chain.len() - 1]
        };
        let r_max = 0.2 * total;
        let rings: Vec<LimbRing> =
            [(0.08f32, 1.0f32), (0.22, 0.88), (0.37, 0.78), (0.52, 0.68), (0.67, 0.58), (0.82, 0.48), (0.95, 0.36)]
                .iter()
                .map(|&(t, r)| LimbRing {
                    c: along(t),
                    ra: (tail_r * r).min(r_max * r),
                    rb: (tail_r * r).min(r_max * r),
                    twist: 0.0,
                })
                .collect();
        let pos = limb_rings(centre, axes, &patch.local, &rings, 0.0);
        let tip = along(1.0);
        let seam = seam_index(&patch.local, Vec2::new(0.0, 1.0));
        let parts = [Part::Tail; 7];
        let (_, _, interior) = b.extrude(&patch, &pos, &parts, Part::Tail, &[tip], seam);
        landmarks.push(("tail_base", Site::Vertex(rump[0][2])));
        landmarks.push(("tail_tip", Site::Vertex(interior[0])));
    }

    // Ears: 1x2 patches on the skull (around 1..2 left, 14..15 right; rings poll..forehead).
    for left in [true, false] {
        let a0 = if left { 1 } else { AROUND - 2 };
        let patch = b.patch(tv, tf, (ring::HEAD, 2), (a0, 1));
        let (normal, centre) = b.patch_frame(&patch);
        let (ax_a, ax_b) = b.patch_axes(&patch);
        let (inner, outer) = if left { (jt("lEarInner"), jt("lEarOuter")) } else { (jt("rEarInner"), jt("rEarOuter")) };
        let ear_len = (outer - inner).length();
        let tip = centre + (outer - inner);
        // The ear leaves the skull along its normal, then turns to the tip; hanging ears are
        // kept clear of the cheek.
        let ctrl = centre + normal * (ear_len * (0.3 + 0.15 * m.ear_droop));
        let side = if left { 1.0 } else { -1.0 };
        let hang = ((m.ear_droop - 0.2) / 0.6).clamp(0.0, 1.0);
        let clear = (1.16 * head_hw + 0.013 * s) * hang * hang * (3.0 - 2.0 * hang);
        let base_len = (b.pos[tv(ring::HEAD + 2, a0) as usize] - b.pos[tv(ring::HEAD, a0) as usize]).length();
        let thick = 0.012 * s;
        let rings: Vec<LimbRing> = [(0.3f32, 0.95f32, 1.0f32), (0.62, 0.74, 0.8), (0.9, 0.36, 0.6)]
            .iter()
            .map(|&(t, w, th)| {
                let mut c = bezier(centre, ctrl, tip, t);
                c.x = side * (side * c.x).max(clear * (t / 0.62).min(1.0));
                // Erect ears turn their broad face forward above the base.
                let twist = side * (1.0 - m.ear_droop) * 1.2 * (t / 0.62).min(1.0);
                LimbRing { c, ra: thick * th, rb: 0.5 * base_len * w, twist }
            })
            .collect();
        let pos = limb_rings(centre, (ax_a, ax_b), &patch.local, &rings, 0.0);
        let part = if left { Part::LeftEar } else { Part::RightEar };
        let seam = seam_index(&patch.local, Vec2::new(0.0, -1.0));
        let (ids, _, _) = b.extrude(&patch, &pos, &[part; 3], part, &[], seam);
        let last = &ids[ids.len() - 1];
        let mid = |a: f32| last[seam_index(&patch.local, Vec2::new(a, 0.0))];
        let (base_name, tip_name) =
            if left { ("left_ear_base", "left_ear_tip") } else { ("right_ear_base", "right_ear_tip") };
        let lateral = if left { 1.0 } else { -1.0 };
        landmarks.push((base_name, Site::Vertex(ids[0][seam_index(&patch.local, Vec2::new(lateral, 0.0))])));
        landmarks.push((tip_name, Site::Edge(mid(-1.0), mid(1.0))));
    }

    // Eyes: 1x1 patches behind the stop (around 2..3 left, 13..14 right), inset twice: a lid
    // rim (head) and the eyeball (eye).
    for left in [true, false] {
        let a0 = if left { 2 } else { AROUND - 3 };
        let patch = b.patch(tv, tf, (ring::HEAD + 3, 1), (a0, 1));
        let (normal, centre) = b.patch_frame(&patch);
        let port: Vec<Vec3> = patch.boundary.iter().map(|&v| b.pos[v as usize]).collect();
        let lid: Vec<Vec3> = port.iter().map(|&p| lerp(p, centre, 0.35) + normal * 0.003 * sh).collect();
        let ball: Vec<Vec3> = port.iter().map(|&p| lerp(p, centre, 0.62) + normal * 0.002 * sh).collect();
        let part = if left { Part::LeftEye } else { Part::RightEye };
        let (_, cap, _) = b.extrude(&patch, &[lid, ball], &[Part::Head, part], part, &[], 0);
        landmarks.push((if left { "left_eye" } else { "right_eye" }, Site::Face(cap[0] as u32)));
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
