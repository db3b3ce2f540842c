//! Rays through alpha-tested surfaces ([`crate::shape::alpha`]): wraps a backend and, where
//! the closest hit is on a surface that is absent at that point, continues the ray past it.
//! Shadow rays then walk the closest hits too (only in scenes with such surfaces; others keep
//! the backend's any-hit test).

use super::interface::{Accel, Hit, RaySegment};
use crate::shape::Mesh;
use crate::shape::alpha::AlphaMask;
use glam::Vec2;
use std::sync::Arc;

/// What the wrapper keeps of a mesh with alpha.
struct AlphaMesh {
    mask: Arc<AlphaMask>,
    uvs: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
}

/// A backend whose rays pass through absent parts of alpha-tested surfaces.
pub struct CutoutAccel {
    inner: Box<dyn Accel>,
    /// Per mesh of the scene, its alpha (`None`: opaque).
    meshes: Vec<Option<AlphaMesh>>,
}

/// Most surfaces a ray may pass through before it is taken as blocked (a safety bound against
/// a pathological stack of cut-out layers; each pass moves strictly forward anyway).
const MAX_PASSES: usize = 256;

/// Wraps `inner` when some mesh has alpha; returns it unchanged otherwise.
pub fn wrap(inner: Box<dyn Accel>, meshes: &[Mesh]) -> Box<dyn Accel> {
    if meshes.iter().all(|m| m.alpha.is_none()) {
        return inner;
    }
    let meshes = meshes
        .iter()
        .map(|m| {
            m.alpha.as_ref().map(|a| AlphaMesh { mask: a.clone(), uvs: m.uvs.clone(), triangles: m.triangles.clone() })
        })
        .collect();
    Box::new(CutoutAccel { inner, meshes })
}

/// A uniform number in [0, 1) from the ray and the triangle: the same ray always decides the
/// same way, different rays independently.
fn hash_uniform(ray: &RaySegment, hit: &Hit) -> f32 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for v in [ray.origin.x, ray.origin.y, ray.origin.z, ray.dir.x, ray.dir.y, ray.dir.z] {
        h = (h ^ v.to_bits() as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 31;
    }
    h = (h ^ ((hit.mesh as u64) << 32 | hit.triangle as u64)).wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^= h >> 29;
    (h >> 40) as f32 / (1u64 << 24) as f32
}

impl CutoutAccel {
    /// True when `hit` lands on a present part of its surface.
    fn solid(&self, ray: &RaySegment, hit: &Hit) -> bool {
        let Some(Some(m)) = self.meshes.get(hit.mesh as usize) else { return true };
        let Some(t) = m.triangles.get(hit.triangle as usize) else { return true };
        let uv = if m.uvs.is_empty() {
            Vec2::new(hit.b1, hit.b2)
        } else {
            let b0 = 1.0 - hit.b1 - hit.b2;
            m.uvs[t[0] as usize] * b0 + m.uvs[t[1] as usize] * hit.b1 + m.uvs[t[2] as usize] * hit.b2
        };
        m.mask.present(uv, hash_uniform(ray, hit))
    }
}

impl Accel for CutoutAccel {
    fn intersect(&self, ray: &RaySegment) -> Option<Hit> {
        let mut r = *ray;
        for _ in 0..MAX_PASSES {
            let hit = self.inner.intersect(&r)?;
            if self.solid(ray, &hit) {
                return Some(hit);
            }
            // Past this surface: the next representable distance, so the same triangle is not
            // found again.
            r.t_min = hit.t.next_up().max(r.t_min.next_up());
            if r.t_min >= r.t_max {
                return None;
            }
        }
        None
    }

    fn occluded(&self, ray: &RaySegment) -> bool {
        self.intersect(ray).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::alpha::AlphaMode;
    use crate::texture::Constant;
    use glam::Vec3;

    fn quad_with(alpha: f32, mode: AlphaMode) -> Vec<Mesh> {
        let mut m = crate::accel::testing::quad_mesh(2.0);
        m.alpha = Some(Arc::new(AlphaMask { alpha: Arc::new(Constant(Vec3::splat(alpha))), mode }));
        vec![m]
    }

    #[test]
    fn blend_lets_through_one_minus_alpha_of_the_rays() {
        let meshes = quad_with(0.25, AlphaMode::Blend);
        let accel = crate::accel::build(&meshes);
        let n = 20_000;
        let hits = (0..n)
            .filter(|&i| {
                // Distinct rays over the quad (a golden-ratio lattice of origins).
                let (x, y) = ((i as f32 * 0.618_034).fract() * 1.8 - 0.9, (i as f32 + 0.5) / n as f32 * 1.8 - 0.9);
                let seg = RaySegment { origin: Vec3::new(x, y, 0.0), dir: Vec3::Z, t_min: 0.0, t_max: f32::INFINITY };
                let hit = accel.intersect(&seg).is_some();
                assert_eq!(hit, accel.occluded(&seg), "the two queries decide alike");
                hit
            })
            .count();
        let p = hits as f64 / n as f64;
        let sigma = (0.25f64 * 0.75 / n as f64).sqrt();
        assert!((p - 0.25).abs() < 4.0 * sigma, "{hits} of {n} rays hit ({p:.4}), expected 0.25");
    }

    #[test]
    fn mask_drops_or_keeps_the_whole_uniform_surface() {
        let seg = RaySegment { origin: Vec3::new(0.2, -0.4, 0.0), dir: Vec3::Z, t_min: 0.0, t_max: f32::INFINITY };
        assert!(crate::accel::build(&quad_with(0.4, AlphaMode::Mask(0.5))).intersect(&seg).is_none());
        assert!(crate::accel::build(&quad_with(0.6, AlphaMode::Mask(0.5))).intersect(&seg).is_some());
    }
}
