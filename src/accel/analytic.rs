//! Spheres and disks intersected exactly, for every backend: a CWBVH over their bounding boxes
//! (there are few of them) and exact tests, ray-sphere in double precision as Mitsuba's scalar
//! variants do, and ray-disk in the disk's object space.

use super::Hit;
use super::decoded_cwbvh::DecodedCwBvh;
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

/// The analytic shapes of a scene.
pub struct AnalyticShapes {
    bvh: DecodedCwBvh,
    /// Shapes in the order of the BVH's primitive indices.
    prims: Vec<AnalyticPrim>,
}

impl AnalyticShapes {
    /// The spheres and disks among `meshes` (the meshes with an exact shape).
    pub fn new(meshes: &[Mesh]) -> Self {
        let mut prims = Vec::new();
        for (m, mesh) in meshes.iter().enumerate() {
            let kind = match mesh.analytic {
                Some(Analytic::Sphere { center, radius, .. }) => Kind::Sphere { center, radius },
                Some(Analytic::Disk { to_object }) => Kind::Disk { to_object, to_world: to_object.inverse() },
                None => continue,
            };
            prims.push(AnalyticPrim { kind, mesh: m as u32 });
        }
        if prims.is_empty() {
            return Self { bvh: DecodedCwBvh::default(), prims };
        }
        let bvh = build_cwbvh(&prims, BvhBuildParams::medium_build(), &mut Duration::default());
        let ordered = bvh.primitive_indices.iter().map(|&i| prims[i as usize]).collect();
        Self { bvh: DecodedCwBvh::new(&bvh), prims: ordered }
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
    /// the shape, so the barycentrics are 0).
    #[inline]
    pub fn closest(&self, ray: &Ray) -> Option<Hit> {
        if self.prims.is_empty() {
            return None;
        }
        let (idx, t) = self.bvh.closest(ray, |r, id| self.prims[id].intersect(r))?;
        Some(Hit { t, mesh: self.prims[idx as usize].mesh, triangle: 0, b1: 0.0, b2: 0.0 })
    }

    /// True when a shape blocks the ray.
    #[inline]
    pub fn any(&self, ray: &Ray) -> bool {
        !self.prims.is_empty() && self.bvh.any(ray, |r, id| self.prims[id].intersect(r))
    }
}
