//! The obvhs backend: an 8-wide compressed BVH (CWBVH) over every triangle of the scene, built
//! with PLOC (`BvhBuildParams::medium_build`), traversed on the CPU. Analytic spheres get a
//! second CWBVH over their bounding boxes and an exact (double precision) ray-sphere test, as
//! Mitsuba's scalar variants do.

use super::{Accel, Hit, RaySegment};
use crate::shape::{Analytic, Mesh};
use glam::{DVec3, Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::{build_cwbvh, build_cwbvh_from_tris};
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use std::time::Duration;

/// An analytic sphere and the mesh it belongs to.
#[derive(Clone, Copy, Debug)]
struct Sphere {
    center: Vec3,
    radius: f32,
    mesh: u32,
}

impl Boundable for Sphere {
    fn aabb(&self) -> Aabb {
        let r = Vec3A::splat(self.radius * (1.0 + 1e-5));
        Aabb::new(Vec3A::from(self.center) - r, Vec3A::from(self.center) + r)
    }
}

impl Sphere {
    /// Nearest hit distance in \[t_min, t_max\], or infinity. Solved in double precision with
    /// the numerically stable form of the quadratic.
    #[inline]
    fn intersect(&self, ray: &Ray) -> f32 {
        let o = DVec3::from(Vec3::from(ray.origin)) - DVec3::from(self.center);
        let d = DVec3::from(Vec3::from(ray.direction));
        let a = d.length_squared();
        let b = 2.0 * o.dot(d);
        let r = self.radius as f64;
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
}

/// A CWBVH with its triangles stored in BVH leaf order, and one over the analytic spheres.
pub struct ObvhsAccel {
    bvh: Option<CwBvh>,
    /// Triangles in the order of `bvh.primitive_indices`, so leaf ids index them directly.
    tris: Vec<RtTriangle>,
    /// (mesh, triangle) of each entry of `tris`.
    ids: Vec<(u32, u32)>,
    sphere_bvh: Option<CwBvh>,
    /// Spheres in the order of `sphere_bvh.primitive_indices`.
    spheres: Vec<Sphere>,
}

impl ObvhsAccel {
    /// Builds the BVH over all triangles of `meshes`.
    pub fn new(meshes: &[Mesh]) -> Self {
        let mut tris = Vec::new();
        let mut ids = Vec::new();
        let mut spheres = Vec::new();
        for (m, mesh) in meshes.iter().enumerate() {
            if let Some(Analytic::Sphere { center, radius, .. }) = mesh.analytic {
                spheres.push(Sphere { center, radius, mesh: m as u32 });
                continue;
            }
            for (t, _) in mesh.triangles.iter().enumerate() {
                let [a, b, c] = mesh.corners(t);
                tris.push(Triangle { v0: a.into(), v1: b.into(), v2: c.into() });
                ids.push((m as u32, t as u32));
            }
        }
        let (sphere_bvh, spheres) = if spheres.is_empty() {
            (None, Vec::new())
        } else {
            let bvh = build_cwbvh(&spheres, BvhBuildParams::medium_build(), &mut Duration::default());
            let ordered = bvh.primitive_indices.iter().map(|&i| spheres[i as usize]).collect();
            (Some(bvh), ordered)
        };
        if tris.is_empty() {
            return Self { bvh: None, tris: Vec::new(), ids: Vec::new(), sphere_bvh, spheres };
        }
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default());
        let ordered: Vec<RtTriangle> =
            bvh.primitive_indices.iter().map(|&i| RtTriangle::from(&tris[i as usize])).collect();
        let ordered_ids = bvh.primitive_indices.iter().map(|&i| ids[i as usize]).collect();
        Self { bvh: Some(bvh), tris: ordered, ids: ordered_ids, sphere_bvh, spheres }
    }

    /// Number of primitives (triangles and spheres).
    pub fn len(&self) -> usize {
        self.tris.len() + self.spheres.len()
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
        if let Some(bvh) = &self.bvh {
            let mut hit = RayHit::none();
            if bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r)) {
                let idx = hit.primitive_id as usize;
                let bary = self.tris[idx].compute_barycentric(&ray);
                let (mesh, triangle) = self.ids[idx];
                best = Some(Hit { t: hit.t, mesh, triangle, b1: bary.x, b2: bary.y });
                ray.tmax = hit.t;
            }
        }
        if let Some(bvh) = &self.sphere_bvh {
            let mut hit = RayHit::none();
            if bvh.ray_traverse(ray, &mut hit, |r, id| self.spheres[id].intersect(r)) {
                let s = &self.spheres[hit.primitive_id as usize];
                best = Some(Hit { t: hit.t, mesh: s.mesh, triangle: 0, b1: 0.0, b2: 0.0 });
            }
        }
        best
    }

    fn occluded(&self, seg: &RaySegment) -> bool {
        let ray = to_ray(seg);
        if let Some(bvh) = &self.bvh
            && !bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
        {
            return true;
        }
        match &self.sphere_bvh {
            None => false,
            Some(bvh) => !bvh.ray_traverse_miss(ray, |r, id| self.spheres[id].intersect(r)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::{Bsdf, BsdfSample};
    use crate::math::Rgb;
    use glam::{Vec2, Vec3};
    use std::sync::Arc;

    /// A BSDF that is never evaluated: these tests only intersect.
    #[derive(Debug)]
    struct Unused;
    impl Bsdf for Unused {
        fn sample(&self, _: Vec2, _: Vec3, _: f32, _: Vec2) -> Option<BsdfSample> {
            None
        }
        fn eval(&self, _: Vec2, _: Vec3, _: Vec3) -> Rgb {
            Rgb::ZERO
        }
        fn pdf(&self, _: Vec2, _: Vec3, _: Vec3) -> f32 {
            0.0
        }
        fn has_smooth(&self) -> bool {
            false
        }
        fn albedo(&self, _: Vec2, _: Vec3) -> Rgb {
            Rgb::ZERO
        }
    }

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
            bsdf: Arc::new(Unused),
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
