//! The obvhs backend: an 8-wide compressed BVH (CWBVH) over every triangle of the scene, built
//! with PLOC (`BvhBuildParams::medium_build`), traversed on the CPU.

use super::{Accel, Hit, RaySegment};
use crate::shape::Mesh;
use glam::Vec3A;
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use std::time::Duration;

/// A CWBVH with its triangles stored in BVH leaf order.
pub struct ObvhsAccel {
    bvh: Option<CwBvh>,
    /// Triangles in the order of `bvh.primitive_indices`, so leaf ids index them directly.
    tris: Vec<RtTriangle>,
    /// (mesh, triangle) of each entry of `tris`.
    ids: Vec<(u32, u32)>,
}

impl ObvhsAccel {
    /// Builds the BVH over all triangles of `meshes`.
    pub fn new(meshes: &[Mesh]) -> Self {
        let mut tris = Vec::new();
        let mut ids = Vec::new();
        for (m, mesh) in meshes.iter().enumerate() {
            for (t, _) in mesh.triangles.iter().enumerate() {
                let [a, b, c] = mesh.corners(t);
                tris.push(Triangle { v0: a.into(), v1: b.into(), v2: c.into() });
                ids.push((m as u32, t as u32));
            }
        }
        if tris.is_empty() {
            return Self { bvh: None, tris: Vec::new(), ids: Vec::new() };
        }
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default());
        let ordered: Vec<RtTriangle> =
            bvh.primitive_indices.iter().map(|&i| RtTriangle::from(&tris[i as usize])).collect();
        let ordered_ids = bvh.primitive_indices.iter().map(|&i| ids[i as usize]).collect();
        Self { bvh: Some(bvh), tris: ordered, ids: ordered_ids }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// True when the scene has no triangles.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }
}

#[inline]
fn to_ray(r: &RaySegment) -> Ray {
    Ray::new(Vec3A::from(r.origin), Vec3A::from(r.dir), r.t_min, r.t_max)
}

impl Accel for ObvhsAccel {
    fn intersect(&self, seg: &RaySegment) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let ray = to_ray(seg);
        let mut hit = RayHit::none();
        if !bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r)) {
            return None;
        }
        let idx = hit.primitive_id as usize;
        let bary = self.tris[idx].compute_barycentric(&ray);
        let (mesh, triangle) = self.ids[idx];
        Some(Hit { t: hit.t, mesh, triangle, b1: bary.x, b2: bary.y })
    }

    fn occluded(&self, seg: &RaySegment) -> bool {
        match &self.bvh {
            None => false,
            Some(bvh) => !bvh.ray_traverse_miss(to_ray(seg), |r, id| self.tris[id].intersect(r)),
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
