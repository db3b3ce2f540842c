//! Spheres, disks, rectangles and cubes intersected exactly, for every backend: their bounding
//! boxes (tested one by one for up to 2 shapes, 8 at a time for up to 8, through a CWBVH beyond)
//! and exact tests, ray-sphere in double precision as Mitsuba's scalar variants do, ray-disk,
//! ray-rectangle and ray-box in the shape's object space. A rectangle's two triangles or a cube's
//! twelve would cost a BVH of their own in scenes of a few such shapes, which then need no
//! triangle BVH at all. A cube's hit still names the triangle of its mesh that it falls on, with
//! barycentrics, so it is shaded as the mesh (Mitsuba's `cube` is one).

use super::decoded_cwbvh::{ChildBoxes, DecodedCwBvh, RayBoxes, set_bits};
use super::interface::Hit;
use crate::shape::{Analytic, Mesh};
use glam::{DVec3, Mat4, Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::builder::build_cwbvh;
use obvhs::ray::Ray;
use std::time::Duration;

/// An analytic primitive and the mesh it belongs to.
#[derive(Clone, Copy, Debug)]
struct AnalyticPrim {
    kind: Kind,
    mesh: u32,
    /// The mesh's triangle 0's [`Mesh::face_normal`] for the flat shapes, which hits report
    /// (they name triangle 0), so that shading need not load the corners and normalise.
    face_normal: Option<Vec3>,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Sphere {
        center: Vec3,
        radius: f32,
    },
    /// The unit disk at z = 0 of an object space.
    Disk {
        to_object: Mat4,
        to_world: Mat4,
    },
    /// The square \[-1, 1\]^2 at z = 0 of an object space.
    Rectangle {
        to_object: Mat4,
        to_world: Mat4,
    },
    /// The cube \[-1, 1\]^3 of an object space; `faces` indexes [`AnalyticShapes::cubes`].
    Cube {
        to_object: Mat4,
        to_world: Mat4,
        faces: u32,
    },
}

/// One triangle of a cube's mesh, for barycentrics of points on it.
#[derive(Clone, Copy, Debug, Default)]
struct CubeTriangle {
    /// Its index in the mesh.
    index: u32,
    /// Its first corner (world space).
    v0: Vec3,
    /// The dual basis of its edges: b1 = r1 . (p - v0), b2 = r2 . (p - v0) for p in its plane.
    r1: Vec3,
    r2: Vec3,
    /// Its unit normal ([`Mesh::face_normal`]).
    normal: Vec3,
}

impl CubeTriangle {
    fn new(mesh: &Mesh, index: usize) -> Self {
        let [v0, v1, v2] = mesh.corners(index);
        let (e1, e2) = (v1 - v0, v2 - v0);
        let (a, b, c) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let det = a * c - b * b;
        let inv = if det != 0.0 { 1.0 / det } else { 0.0 };
        Self {
            index: index as u32,
            v0,
            r1: (e1 * c - e2 * b) * inv,
            r2: (e2 * a - e1 * b) * inv,
            normal: mesh.face_normal(index),
        }
    }

    /// Barycentrics (b1, b2) of `p`, and the smallest of the three (negative outside).
    #[inline]
    fn barycentrics(&self, p: Vec3) -> (f32, f32, f32) {
        let q = p - self.v0;
        let (b1, b2) = (self.r1.dot(q), self.r2.dot(q));
        (b1, b2, b1.min(b2).min(1.0 - b1 - b2))
    }
}

/// A cube's triangles by face: face 2 a + s is the one at coordinate a = -1 (s = 0) or +1
/// (s = 1) of object space; each face holds its mesh's two triangles.
#[derive(Clone, Debug, Default)]
struct CubeFaces {
    faces: [Vec<CubeTriangle>; 6],
}

impl CubeFaces {
    /// The faces of `mesh`, a cube whose object space `to_object` maps into: each triangle
    /// goes to the face its centre lies on.
    fn new(mesh: &Mesh, to_object: &Mat4) -> Self {
        let mut faces: [Vec<CubeTriangle>; 6] = Default::default();
        for t in 0..mesh.triangles.len() {
            let [a, b, c] = mesh.corners(t);
            faces[Self::face_of(to_object.transform_point3((a + b + c) / 3.0))].push(CubeTriangle::new(mesh, t));
        }
        Self { faces }
    }

    /// The face (numbered as [`CubeFaces::faces`]) of the object-space point `q` on the cube
    /// (or, for a triangle's centre, of its triangle): the axis where |q| is largest, and its
    /// sign.
    #[inline]
    fn face_of(q: Vec3) -> usize {
        let axis = q.abs().max_position();
        2 * axis + (q[axis] > 0.0) as usize
    }
}

impl Boundable for AnalyticPrim {
    fn aabb(&self) -> Aabb {
        match self.kind {
            Kind::Sphere { center, radius } => {
                let r = Vec3A::splat(radius * (1.0 + 1e-5));
                Aabb::new(Vec3A::from(center) - r, Vec3A::from(center) + r)
            }
            Kind::Disk { to_world, .. } | Kind::Rectangle { to_world, .. } | Kind::Cube { to_world, .. } => {
                // The square's corners, at z = +-1 for the cube.
                let z: &[f32] = if matches!(self.kind, Kind::Cube { .. }) { &[-1.0, 1.0] } else { &[0.0] };
                let corners: Vec<Vec3A> = z
                    .iter()
                    .flat_map(|&z| {
                        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                            .map(|(x, y)| Vec3A::from(to_world.transform_point3(Vec3::new(x, y, z))))
                    })
                    .collect();
                let b = Aabb::from_points(&corners);
                // Pad so that a shape in an axis plane still has a volume.
                let pad = Vec3A::splat(1e-5 * (1.0 + b.max.abs().max_element().max(b.min.abs().max_element())));
                Aabb::new(b.min - pad, b.max + pad)
            }
        }
    }
}

impl AnalyticPrim {
    /// Nearest hit distance in \[t_min, t_max\], or infinity.
    #[inline]
    fn intersect(&self, ray: &Ray) -> f32 {
        match self.kind {
            Kind::Sphere { center, radius } => intersect_sphere(center, radius, ray),
            Kind::Disk { to_object, .. } => intersect_planar(&to_object, ray, |x, y| x * x + y * y <= 1.0),
            Kind::Rectangle { to_object, .. } => {
                intersect_planar(&to_object, ray, |x, y| x.abs() <= 1.0 && y.abs() <= 1.0)
            }
            Kind::Cube { to_object, .. } => intersect_box(&to_object, ray),
        }
    }
}

/// Distance along `ray`, within its \[tmin, tmax\], to the surface of the cube \[-1, 1\]^3 of the
/// object space `to_object` maps the world into (where it enters, or leaves for a ray from
/// inside); infinity if none.
#[inline]
fn intersect_box(to_object: &Mat4, ray: &Ray) -> f32 {
    // An affine map keeps the ray parameter: a slab test in object space.
    let o = to_object.transform_point3(Vec3::from(ray.origin));
    let d = to_object.transform_vector3(Vec3::from(ray.direction));
    let inv = d.recip();
    let (t0, t1) = ((Vec3::NEG_ONE - o) * inv, (Vec3::ONE - o) * inv);
    // f32::min and max drop a NaN (0 * inf, a ray in a face's plane along it), so that axis
    // does not bound the interval.
    let (lo, hi) = (t0.min(t1), t0.max(t1));
    let near = lo.x.max(lo.y).max(lo.z);
    let far = hi.x.min(hi.y).min(hi.z);
    if near > far {
        f32::INFINITY
    } else if near >= ray.tmin && near <= ray.tmax {
        near
    } else if far >= ray.tmin && far <= ray.tmax {
        far
    } else {
        f32::INFINITY
    }
}

/// Distance along `ray`, within its \[tmin, tmax\], to the point of the plane z = 0 of the
/// object space `to_object` maps the world into where `inside(x, y)`; infinity if none.
#[inline]
fn intersect_planar(to_object: &Mat4, ray: &Ray, inside: impl Fn(f32, f32) -> bool) -> f32 {
    // An affine map keeps the ray parameter: solve z = 0 in object space.
    let o = to_object.transform_point3(Vec3::from(ray.origin));
    let d = to_object.transform_vector3(Vec3::from(ray.direction));
    if d.z == 0.0 {
        return f32::INFINITY;
    }
    let t = -o.z / d.z;
    let (x, y) = (o.x + t * d.x, o.y + t * d.y);
    if t >= ray.tmin && t <= ray.tmax && inside(x, y) { t } else { f32::INFINITY }
}

/// Ray-sphere distance, solved in double precision with the numerically stable form of the
/// quadratic.
#[inline]
fn intersect_sphere(center: Vec3, radius: f32, ray: &Ray) -> f32 {
    let o = DVec3::from(Vec3::from(ray.origin)) - DVec3::from(center);
    let d = DVec3::from(Vec3::from(ray.direction));
    let a = d.length_squared();
    let b = 2.0 * o.dot(d);
    let r = radius as f64;
    let c = o.length_squared() - r * r;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || a == 0.0 {
        return f32::INFINITY;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    let (near, far) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
    let (tmin, tmax) = (ray.tmin as f64, ray.tmax as f64);
    if near >= tmin && near <= tmax {
        near as f32
    } else if far >= tmin && far <= tmax {
        far as f32
    } else {
        f32::INFINITY
    }
}

/// Up to this many shapes sit in one flat node: their boxes are tested together (one 8-wide
/// slab test, no branch per box) and the shapes entered tested one after another, which costs
/// less than a BVH's traversal.
const LINEAR_MAX: usize = 8;

/// Up to this many shapes, each box is tested on its own instead: for one or two, that is
/// cheaper than the 8-wide test (measured on the one-sphere scenes; `docs/benchmarks.md`).
const SINGLE_MAX: usize = 2;

/// The analytic shapes of a scene.
pub struct AnalyticShapes {
    bvh: DecodedCwBvh,
    /// Shapes in the order of the BVH's primitive indices.
    prims: Vec<AnalyticPrim>,
    /// The cubes' triangles, by face.
    cubes: Vec<CubeFaces>,
    /// How the shapes are searched.
    search: Search,
}

/// How [`AnalyticShapes`] finds the shapes a ray meets.
enum Search {
    /// Through the BVH.
    Bvh,
    /// Each shape behind its own box (at most [`SINGLE_MAX`]).
    Boxes(Vec<Aabb>),
    /// All boxes in one 8-wide slab test, box i in slot i (at most [`LINEAR_MAX`]).
    Flat(Box<ChildBoxes>),
}

impl Search {
    /// Without a BVH: bit i set for each shape whose box the ray enters within its
    /// \[tmin, tmax\].
    #[inline]
    fn entered(&self, ray: &Ray) -> Option<u32> {
        match self {
            Search::Bvh => None,
            Search::Boxes(boxes) => Some(
                boxes.iter().enumerate().fold(0, |m, (i, b)| m | (((b.intersect_ray(ray) <= ray.tmax) as u32) << i)),
            ),
            Search::Flat(boxes) => Some(boxes.hit(&RayBoxes::new(ray), ray.tmax)),
        }
    }
}

impl AnalyticShapes {
    /// The spheres, disks, rectangles and cubes among `meshes` (the meshes with an exact shape).
    pub fn new(meshes: &[Mesh]) -> Self {
        let (mut prims, mut cubes) = (Vec::new(), Vec::new());
        for (m, mesh) in meshes.iter().enumerate() {
            let kind = match mesh.analytic {
                Some(Analytic::Sphere { center, radius, .. }) => Kind::Sphere { center, radius },
                Some(Analytic::Disk { to_object }) => Kind::Disk { to_object, to_world: to_object.inverse() },
                Some(Analytic::Rectangle { to_object }) => Kind::Rectangle { to_object, to_world: to_object.inverse() },
                Some(Analytic::Cube { to_object }) => {
                    cubes.push(CubeFaces::new(mesh, &to_object));
                    Kind::Cube { to_object, to_world: to_object.inverse(), faces: cubes.len() as u32 - 1 }
                }
                None => continue,
            };
            let flat = matches!(kind, Kind::Disk { .. } | Kind::Rectangle { .. }) && !mesh.triangles.is_empty();
            prims.push(AnalyticPrim { kind, mesh: m as u32, face_normal: flat.then(|| mesh.face_normal(0)) });
        }
        Self::from_prims(prims, cubes)
    }

    /// The shapes `prims`, whose cubes' faces are `cubes`.
    fn from_prims(prims: Vec<AnalyticPrim>, cubes: Vec<CubeFaces>) -> Self {
        if prims.len() <= LINEAR_MAX {
            let boxes: Vec<Aabb> = prims.iter().map(|p| p.aabb()).collect();
            let search = if prims.len() <= SINGLE_MAX {
                Search::Boxes(boxes)
            } else {
                Search::Flat(Box::new(ChildBoxes::new(&boxes)))
            };
            return Self { bvh: DecodedCwBvh::default(), prims, cubes, search };
        }
        let bvh = build_cwbvh(&prims, BvhBuildParams::medium_build(), &mut Duration::default());
        let ordered = bvh.primitive_indices.iter().map(|&i| prims[i as usize]).collect();
        Self { bvh: DecodedCwBvh::new(&bvh), prims: ordered, cubes, search: Search::Bvh }
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.prims.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.prims.is_empty()
    }

    /// The closest hit within the ray's \[tmin, tmax\] (surface coordinates are recomputed from
    /// the shape, so the barycentrics are 0). Without shapes (scenes of meshes alone, the
    /// dataset's) a backend pays this test, not a call.
    #[inline(always)]
    pub fn closest(&self, ray: &Ray) -> Option<Hit> {
        if self.prims.is_empty() { None } else { self.search_closest(ray) }
    }

    /// True when a shape blocks the ray.
    #[inline(always)]
    pub fn any(&self, ray: &Ray) -> bool {
        !self.prims.is_empty() && self.search_any(ray)
    }

    #[inline]
    fn search_closest(&self, ray: &Ray) -> Option<Hit> {
        let (idx, t) = match self.search.entered(ray) {
            None => self.bvh.closest(ray, |r, id| self.prims[id].intersect(r))?,
            Some(entered) => {
                let mut r = *ray;
                let mut best = None;
                for i in set_bits(entered) {
                    let t = self.prims[i as usize].intersect(&r);
                    if t < r.tmax {
                        best = Some((i, t));
                        r.tmax = t;
                    }
                }
                best?
            }
        };
        let prim = &self.prims[idx as usize];
        if let Kind::Cube { to_object, faces, .. } = prim.kind {
            return Some(cube_hit(prim.mesh, &self.cubes[faces as usize], &to_object, ray, t));
        }
        Some(Hit { t, mesh: prim.mesh, triangle: 0, b1: 0.0, b2: 0.0, face_normal: prim.face_normal })
    }

    #[inline]
    fn search_any(&self, ray: &Ray) -> bool {
        match self.search.entered(ray) {
            None => self.bvh.any(ray, |r, id| self.prims[id].intersect(r)),
            Some(entered) => set_bits(entered).any(|i| self.prims[i as usize].intersect(ray) < ray.tmax),
        }
    }
}

/// The hit at distance `t` along `ray` on a cube: the triangle of the face it lies on
/// that holds it (the one it is least outside of, at an edge), and its barycentrics.
fn cube_hit(mesh: u32, cube: &CubeFaces, to_object: &Mat4, ray: &Ray, t: f32) -> Hit {
    let p = Vec3::from(ray.origin) + Vec3::from(ray.direction) * t;
    let face = &cube.faces[CubeFaces::face_of(to_object.transform_point3(p))];
    let best = face
        .iter()
        .map(|tri| (tri, tri.barycentrics(p)))
        .max_by(|a, b| a.1.2.total_cmp(&b.1.2))
        .map(|(tri, (b1, b2, _))| (*tri, b1, b2));
    // (A face always holds its two triangles: a cube is analytic only with all 12.)
    let (tri, b1, b2) = best.unwrap_or((CubeTriangle::default(), 0.0, 0.0));
    Hit { t, mesh, triangle: tri.index, b1, b2, face_normal: Some(tri.normal) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Sampler;

    /// `n` random spheres, disks and rectangles in the box [-5, 5]^3 (shape i is mesh i).
    fn shapes(n: usize, rng: &mut Sampler) -> Vec<AnalyticPrim> {
        let mut p = |s: f32| (Vec3::new(rng.next_1d(), rng.next_1d(), rng.next_1d()) - 0.5) * s;
        (0..n)
            .map(|i| {
                let kind = if i % 3 == 0 {
                    Kind::Sphere { center: p(10.0), radius: 0.2 + p(1.0).x.abs() }
                } else {
                    let axis = p(1.0).normalize_or(Vec3::Z);
                    // Disks scaled uniformly, rectangles by axis.
                    let scale =
                        if i % 3 == 1 { Vec3::splat(0.3 + p(1.0).x.abs()) } else { Vec3::splat(0.3) + p(1.0).abs() };
                    let to_world =
                        Mat4::from_translation(p(10.0)) * Mat4::from_axis_angle(axis, 1.3) * Mat4::from_scale(scale);
                    let to_object = to_world.inverse();
                    if i % 3 == 1 {
                        Kind::Disk { to_object, to_world }
                    } else {
                        Kind::Rectangle { to_object, to_world }
                    }
                };
                AnalyticPrim { kind, mesh: i as u32, face_normal: None }
            })
            .collect()
    }

    /// Distance along `ray` to triangle `v` (Moller-Trumbore in double precision), if within
    /// its \[tmin, tmax\].
    fn triangle_distance(v: [Vec3; 3], ray: &Ray) -> Option<f64> {
        let [a, b, c] = v.map(|p| p.as_dvec3());
        let (o, d) = (Vec3::from(ray.origin).as_dvec3(), Vec3::from(ray.direction).as_dvec3());
        let (e1, e2) = (b - a, c - a);
        let pv = d.cross(e2);
        let det = e1.dot(pv);
        if det.abs() < 1e-12 {
            return None;
        }
        let tv = o - a;
        let u = tv.dot(pv) / det;
        let qv = tv.cross(e1);
        let w = d.dot(qv) / det;
        let t = e2.dot(qv) / det;
        (u >= 0.0 && w >= 0.0 && u + w <= 1.0 && t >= ray.tmin as f64 && t <= ray.tmax as f64).then_some(t)
    }

    #[test]
    fn a_rectangle_is_hit_where_its_two_triangles_are() {
        let mut rng = Sampler::new(5, 0, 0);
        let to_world = Mat4::from_translation(Vec3::new(0.4, -1.0, 2.0))
            * Mat4::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 0.9)
            * Mat4::from_scale(Vec3::new(1.5, 0.6, 1.0));
        let to_object = to_world.inverse();
        let rect = AnalyticPrim { kind: Kind::Rectangle { to_object, to_world }, mesh: 0, face_normal: None };
        let square = crate::shape::primitives::rectangle();
        let corners: Vec<Vec3> = square.positions.iter().map(|&p| to_world.transform_point3(p)).collect();
        let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
        let tris: Vec<[Vec3; 3]> = square.triangles.iter().map(|t| t.map(|i| corners[i as usize])).collect();
        let (mut hits, mut edge) = (0, 0);
        for _ in 0..20_000 {
            let mut u = || rng.next_1d();
            let o = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 12.0;
            let target = to_world.transform_point3(Vec3::new(2.4 * u() - 1.2, 2.4 * u() - 1.2, 0.0));
            let tmax = if u() < 0.8 { f32::INFINITY } else { 10.0 * u() };
            let ray = Ray::new(Vec3A::from(o), Vec3A::from((target - o).normalize()), 0.0, tmax);
            let exact = tris.iter().filter_map(|&v| triangle_distance(v, &ray)).reduce(f64::min);
            let t = rect.intersect(&ray);
            // Hit and miss agree but within a hair of the outline or of tmax.
            let local = to_object.transform_point3(target);
            let near_edge = (local.x.abs().max(local.y.abs()) - 1.0).abs() < 1e-4;
            // Rounding in the object-space origin's height above the plane (a few ulps of
            // its distance) moves the hit along the ray in proportion to 1 / cos.
            let cos = ray.direction.dot(Vec3A::from(normal)).abs() as f64;
            match exact {
                Some(te) => {
                    if t.is_finite() {
                        let tol = 1e-6 * (1.0 + o.length() as f64) / cos;
                        assert!((t as f64 - te).abs() <= tol, "t {t} against {te} (cos {cos})");
                        hits += 1;
                    } else {
                        assert!(near_edge || (te - tmax as f64).abs() < 1e-4, "missed at {te}: {ray:?}");
                        edge += 1;
                    }
                }
                None => assert!(t.is_infinite() || near_edge, "hit at {t} what the triangles miss: {ray:?}"),
            }
        }
        assert!(hits > 8_000 && edge < 20, "{hits} hits, {edge} misses at an edge");
        // Its box holds it.
        let b = rect.aabb();
        assert!(corners.iter().all(|&c| b.contains_point(Vec3A::from(c))));
    }

    #[test]
    fn a_cube_is_hit_where_its_twelve_triangles_are_and_names_the_triangle() {
        // A rotated, unevenly scaled cube, once as is and once with its normals flipped; rays
        // from outside at it and from inside it.
        for flip in [false, true] {
            let xml = format!(
                r#"<scene version="3.0.0"><sensor type="perspective"/><shape type="cube"><boolean name="flip_normals" value="{flip}"/>
                    <transform name="to_world"><scale value="0.7, 1.3, 0.4"/>
                    <rotate x="1" y="2" z="-0.5" angle="50"/><translate value="0.4, -1, 2"/></transform>
                </shape></scene>"#
            );
            let path = std::path::Path::new("/virtual/cube.xml");
            let scene = crate::scene::load_string(&xml, path, &Default::default()).unwrap();
            let mesh = &scene.meshes[0];
            let Some(Analytic::Cube { to_object }) = mesh.analytic else { panic!("the cube is not analytic") };
            let shapes = AnalyticShapes::new(&scene.meshes);
            let to_world = to_object.inverse();
            let mut rng = Sampler::new(9, 0, 0);
            let (mut hits, mut edge) = (0, 0);
            for k in 0..20_000 {
                let mut u = || rng.next_1d();
                let inside = k % 4 == 0;
                let o = if inside {
                    to_world.transform_point3(Vec3::new(u(), u(), u()) * 1.8 - 0.9)
                } else {
                    Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 12.0
                };
                let target = to_world.transform_point3(Vec3::new(u(), u(), u()) * 2.4 - 1.2);
                let ray = Ray::new(Vec3A::from(o), Vec3A::from((target - o).normalize()), 0.0, f32::INFINITY);
                let exact = (0..mesh.triangles.len())
                    .filter_map(|t| triangle_distance(mesh.corners(t), &ray).map(|d| (d, t)))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let hit = shapes.closest(&ray);
                match (exact, hit) {
                    (Some((te, tri)), Some(h)) => {
                        let tol = 1e-5 * (1.0 + o.length() as f64);
                        assert!((h.t as f64 - te).abs() <= tol, "t {} against {te}", h.t);
                        let p = o + Vec3::from(ray.direction) * h.t;
                        let [a, b, c] = mesh.corners(h.triangle as usize);
                        let back = a * (1.0 - h.b1 - h.b2) + b * h.b1 + c * h.b2;
                        assert!((back - p).length() < 1e-4 * (1.0 + p.length()), "{back} against {p}");
                        assert_eq!(h.face_normal, Some(mesh.face_normal(h.triangle as usize)));
                        // The same triangle, but where the point is on a shared edge.
                        if h.triangle as usize != tri {
                            assert!(h.b1.min(h.b2).min(1.0 - h.b1 - h.b2) < 1e-4, "triangle {} for {tri}", h.triangle);
                            edge += 1;
                        }
                        hits += 1;
                    }
                    (None, None) => {}
                    // Hit and miss agree but within a hair of the box's outline.
                    (e, h) => {
                        let local = to_object.transform_point3(target);
                        assert!(local.abs().max_element() > 0.999, "{e:?} against {h:?} for {ray:?}");
                        edge += 1;
                    }
                }
            }
            assert!(hits > 12_000 && edge < 100, "{hits} hits, {edge} at an edge");
            // Its box holds it.
            let b = shapes.prims[0].aabb();
            assert!(mesh.positions.iter().all(|&c| b.contains_point(Vec3A::from(c))));
        }
    }

    #[test]
    fn closest_and_any_agree_with_testing_every_shape_with_and_without_the_bvh() {
        let mut rng = Sampler::new(21, 0, 0);
        for n in [1, 2, 3, LINEAR_MAX, LINEAR_MAX + 1, 40] {
            let prims = shapes(n, &mut rng);
            let set = AnalyticShapes::from_prims(prims.clone(), Vec::new());
            let expected = if n <= SINGLE_MAX {
                matches!(set.search, Search::Boxes(_))
            } else if n <= LINEAR_MAX {
                matches!(set.search, Search::Flat(_))
            } else {
                matches!(set.search, Search::Bvh)
            };
            assert!(expected, "{n} shapes searched the wrong way");
            let mut hits = 0;
            for _ in 0..3000 {
                let o = (Vec3::new(rng.next_1d(), rng.next_1d(), rng.next_1d()) - 0.5) * 14.0;
                // Aimed near a random shape, so that about half the rays hit something.
                let aim = Vec3::from(prims[(rng.next_1d() * n as f32) as usize % n].aabb().center());
                let target = aim + (Vec3::new(rng.next_1d(), rng.next_1d(), rng.next_1d()) - 0.5) * 1.2;
                let tmax = if rng.next_1d() < 0.5 { f32::INFINITY } else { 12.0 * rng.next_1d() };
                let ray = Ray::new(Vec3A::from(o), Vec3A::from((target - o).normalize()), 1e-3, tmax);
                let brute = prims.iter().map(|p| (p.intersect(&ray), p.mesh)).min_by(|a, b| a.0.total_cmp(&b.0));
                let brute = brute.filter(|h| h.0.is_finite());
                let got = set.closest(&ray).map(|h| (h.t, h.mesh));
                assert_eq!(got, brute, "{n} shapes, ray from {o} to {target}, tmax {tmax}");
                assert_eq!(set.any(&ray), brute.is_some());
                hits += brute.is_some() as usize;
            }
            assert!(hits > 600, "{n} shapes: only {hits} of 3000 rays hit, the test checks too little");
        }
    }
}
