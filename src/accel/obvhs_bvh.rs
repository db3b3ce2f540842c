//! The obvhs backend: an 8-wide compressed BVH (CWBVH) over every triangle of the scene, built
//! with PLOC (`BvhBuildParams::medium_build`), traversed on the CPU. Analytic spheres and
//! disks get a second CWBVH over their bounding boxes and exact tests: ray-sphere in double
//! precision, as Mitsuba's scalar variants do, and ray-disk in the disk's object space.

use super::decoded_cwbvh::DecodedCwBvh;
use super::{Accel, Hit, RaySegment};
use crate::shape::{Analytic, Mesh};
use glam::{DVec3, Mat4, Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::builder::{build_cwbvh, build_cwbvh_from_tris};
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use std::time::Duration;

/// An analytic primitive and the mesh it belongs to.
#[derive(Clone, Copy, Debug)]
struct AnalyticPrim {
    kind: Kind,
    mesh: u32,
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
}

impl Boundable for AnalyticPrim {
    fn aabb(&self) -> Aabb {
        match self.kind {
            Kind::Sphere { center, radius } => {
                let r = Vec3A::splat(radius * (1.0 + 1e-5));
                Aabb::new(Vec3A::from(center) - r, Vec3A::from(center) + r)
            }
            Kind::Disk { to_world, .. } => {
                let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .map(|(x, y)| Vec3A::from(to_world.transform_point3(Vec3::new(x, y, 0.0))));
                let b = Aabb::from_points(&corners);
                // Pad so that a disk in an axis plane still has a volume.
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
            Kind::Disk { to_object, .. } => {
                // An affine map keeps the ray parameter: solve z = 0 in object space.
                let o = to_object.transform_point3(Vec3::from(ray.origin));
                let d = to_object.transform_vector3(Vec3::from(ray.direction));
                if d.z == 0.0 {
                    return f32::INFINITY;
                }
                let t = -o.z / d.z;
                let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                if t >= ray.tmin && t <= ray.tmax && x * x + y * y <= 1.0 { t } else { f32::INFINITY }
            }
        }
    }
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

/// A CWBVH with its triangles stored in BVH leaf order, and one over the analytic shapes.
pub struct ObvhsAccel {
    bvh: DecodedCwBvh,
    /// Triangles in the order of `bvh.primitive_indices`, so leaf ids index them directly.
    tris: Vec<RtTriangle>,
    /// (mesh, triangle) of each entry of `tris`.
    ids: Vec<(u32, u32)>,
    analytic_bvh: DecodedCwBvh,
    /// Analytic shapes in the order of `analytic_bvh.primitive_indices`.
    analytic: Vec<AnalyticPrim>,
}

impl ObvhsAccel {
    /// Builds the BVH over all triangles of `meshes`.
    pub fn new(meshes: &[Mesh]) -> Self {
        let mut tris = Vec::new();
        let mut ids = Vec::new();
        let mut analytic = Vec::new();
        for (m, mesh) in meshes.iter().enumerate() {
            match mesh.analytic {
                Some(Analytic::Sphere { center, radius, .. }) => {
                    analytic.push(AnalyticPrim { kind: Kind::Sphere { center, radius }, mesh: m as u32 });
                    continue;
                }
                Some(Analytic::Disk { to_object }) => {
                    let kind = Kind::Disk { to_object, to_world: to_object.inverse() };
                    analytic.push(AnalyticPrim { kind, mesh: m as u32 });
                    continue;
                }
                None => {}
            }
            for (t, _) in mesh.triangles.iter().enumerate() {
                let [a, b, c] = mesh.corners(t);
                tris.push(Triangle { v0: a.into(), v1: b.into(), v2: c.into() });
                ids.push((m as u32, t as u32));
            }
        }
        let empty = || DecodedCwBvh { nodes: Vec::new() };
        let (analytic_bvh, analytic) = if analytic.is_empty() {
            (empty(), Vec::new())
        } else {
            let bvh = build_cwbvh(&analytic, BvhBuildParams::medium_build(), &mut Duration::default());
            let ordered = bvh.primitive_indices.iter().map(|&i| analytic[i as usize]).collect();
            (DecodedCwBvh::new(&bvh), ordered)
        };
        if tris.is_empty() {
            return Self { bvh: empty(), tris: Vec::new(), ids: Vec::new(), analytic_bvh, analytic };
        }
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default());
        let ordered: Vec<RtTriangle> =
            bvh.primitive_indices.iter().map(|&i| RtTriangle::from(&tris[i as usize])).collect();
        let ordered_ids = bvh.primitive_indices.iter().map(|&i| ids[i as usize]).collect();
        Self { bvh: DecodedCwBvh::new(&bvh), tris: ordered, ids: ordered_ids, analytic_bvh, analytic }
    }

    /// Number of primitives (triangles and analytic shapes).
    pub fn len(&self) -> usize {
        self.tris.len() + self.analytic.len()
    }

    /// True when the scene has no primitives.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[inline]
fn to_ray(r: &RaySegment) -> Ray {
    Ray::new(Vec3A::from(r.origin), Vec3A::from(r.dir), r.t_min, r.t_max)
}

impl Accel for ObvhsAccel {
    fn intersect(&self, seg: &RaySegment) -> Option<Hit> {
        let mut ray = to_ray(seg);
        let mut best = None;
        if let Some((idx, t)) = self.bvh.closest(&ray, |r, id| self.tris[id].intersect(r)) {
            let bary = self.tris[idx as usize].compute_barycentric(&ray);
            let (mesh, triangle) = self.ids[idx as usize];
            best = Some(Hit { t, mesh, triangle, b1: bary.x, b2: bary.y });
            ray.tmax = t;
        }
        if let Some((idx, t)) = self.analytic_bvh.closest(&ray, |r, id| self.analytic[id].intersect(r)) {
            let s = &self.analytic[idx as usize];
            best = Some(Hit { t, mesh: s.mesh, triangle: 0, b1: 0.0, b2: 0.0 });
        }
        best
    }

    fn occluded(&self, seg: &RaySegment) -> bool {
        let ray = to_ray(seg);
        self.bvh.any(&ray, |r, id| self.tris[id].intersect(r))
            || self.analytic_bvh.any(&ray, |r, id| self.analytic[id].intersect(r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::Absorber;
    use glam::Vec3;
    use std::sync::Arc;

    fn quad_mesh(z: f32) -> Mesh {
        Mesh {
            id: None,
            positions: vec![
                Vec3::new(-1.0, -1.0, z),
                Vec3::new(1.0, -1.0, z),
                Vec3::new(1.0, 1.0, z),
                Vec3::new(-1.0, 1.0, z),
            ],
            normals: vec![],
            uvs: vec![],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            bsdf: Arc::new(Absorber),
            emitter: None,
            analytic: None,
        }
    }

    #[test]
    fn barycentrics_reconstruct_the_hit_point() {
        let meshes = vec![quad_mesh(2.0), quad_mesh(5.0)];
        let accel = ObvhsAccel::new(&meshes);
        for (x, y) in [(0.3, 0.2), (-0.7, 0.5), (0.1, -0.9)] {
            let seg = RaySegment { origin: Vec3::new(x, y, 0.0), dir: Vec3::Z, t_min: 0.0, t_max: f32::INFINITY };
            let h = accel.intersect(&seg).expect("hit");
            assert_eq!(h.mesh, 0);
            assert!((h.t - 2.0).abs() < 1e-5);
            let [a, b, c] = meshes[0].corners(h.triangle as usize);
            let p = a * (1.0 - h.b1 - h.b2) + b * h.b1 + c * h.b2;
            assert!((p - Vec3::new(x, y, 2.0)).length() < 1e-5, "{p}");
            assert!(accel.occluded(&seg));
            let short = RaySegment { t_max: 1.5, ..seg };
            assert!(!accel.occluded(&short) && accel.intersect(&short).is_none());
        }
    }
}
