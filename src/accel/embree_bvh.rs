//! The Embree backend (cargo feature `embree`): Intel Embree 3's BVH over every triangle of
//! the scene, through the C API of the `embree` crate's bindings; spheres, disks, rectangles
//! and cubes stay with the exact tests of [`AnalyticShapes`], as in the obvhs backend, so that
//! both backends see the same analytic surfaces.
//!
//! The crate's safe wrappers tie a scene to a borrowed device by lifetimes, which a
//! `Box<dyn Accel>` cannot hold; this module owns the raw handles instead and releases them in
//! `Drop`. One Embree device serves the whole process (a device owns a thread pool, and making
//! one per dataset sample would spawn threads thousands of times).

use super::analytic::AnalyticShapes;
use super::interface::{Accel, Hit, RaySegment};
use super::obvhs_bvh::to_ray;
use crate::error::{Error, Result};
use crate::shape::Mesh;
use embree::sys::*;
use std::sync::OnceLock;

/// Embree's "no geometry" id (RTC_INVALID_GEOMETRY_ID).
const INVALID_ID: u32 = u32::MAX;

/// The process's Embree device.
struct Device(RTCDevice);

// SAFETY: an Embree device is thread-safe by Embree's API contract (scenes and geometries may be
// created from any thread); the handle is only passed to Embree calls and never released.
unsafe impl Send for Device {}
// SAFETY: as above.
unsafe impl Sync for Device {}

fn device() -> Result<RTCDevice> {
    static DEVICE: OnceLock<std::result::Result<Device, String>> = OnceLock::new();
    let d = DEVICE.get_or_init(|| {
        // SAFETY: a null config string asks for the default device.
        let d = unsafe { rtcNewDevice(std::ptr::null()) };
        if d.is_null() {
            // SAFETY: rtcGetDeviceError accepts a null device and reports the creation error.
            let e = unsafe { rtcGetDeviceError(std::ptr::null_mut()) };
            Err(format!("cannot start Embree: {e:?}"))
        } else {
            Ok(Device(d))
        }
    });
    match d {
        Ok(d) => Ok(d.0),
        Err(e) => Err(Error::msg(e.clone())),
    }
}

/// A committed Embree scene of the triangles, and the analytic shapes.
pub struct EmbreeAccel {
    scene: RTCScene,
    /// Mesh index of each Embree geometry id.
    mesh_of: Vec<u32>,
    analytic: AnalyticShapes,
}

// SAFETY: after rtcCommitScene an Embree scene may be traced from any number of threads at once
// (rtcIntersect1/rtcOccluded1 only read it); it is never modified after `new`, and released
// once, in Drop, when no reference can remain.
unsafe impl Send for EmbreeAccel {}
// SAFETY: as above.
unsafe impl Sync for EmbreeAccel {}

impl EmbreeAccel {
    /// Builds the scene (high build quality: the renders trace millions of rays per build).
    pub fn new(meshes: &[Mesh]) -> Result<Self> {
        let device = device()?;
        // SAFETY: `device` is a live device; every handle made here is either released below
        // or owned by `Self` (released in Drop); buffer pointers are written within the item
        // counts they were allocated for.
        unsafe {
            let scene = rtcNewScene(device);
            if scene.is_null() {
                return Err(Error::msg(format!("Embree cannot make a scene: {:?}", rtcGetDeviceError(device))));
            }
            rtcSetSceneBuildQuality(scene, RTCBuildQuality::HIGH);
            let mut accel = EmbreeAccel { scene, mesh_of: Vec::new(), analytic: AnalyticShapes::new(meshes) };
            for (m, mesh) in meshes.iter().enumerate() {
                if mesh.analytic.is_some() || mesh.triangles.is_empty() {
                    continue;
                }
                let geom = rtcNewGeometry(device, RTCGeometryType::TRIANGLE);
                let (nv, nt) = (mesh.positions.len(), mesh.triangles.len());
                let vb = rtcSetNewGeometryBuffer(geom, RTCBufferType::VERTEX, 0, RTCFormat::FLOAT3, 12, nv) as *mut f32;
                let ib = rtcSetNewGeometryBuffer(geom, RTCBufferType::INDEX, 0, RTCFormat::UINT3, 12, nt) as *mut u32;
                if vb.is_null() || ib.is_null() {
                    rtcReleaseGeometry(geom);
                    return Err(Error::msg(format!("Embree cannot allocate a mesh: {:?}", rtcGetDeviceError(device))));
                }
                let verts = std::slice::from_raw_parts_mut(vb, 3 * nv);
                for (i, p) in mesh.positions.iter().enumerate() {
                    verts[3 * i..3 * i + 3].copy_from_slice(&p.to_array());
                }
                let idx = std::slice::from_raw_parts_mut(ib, 3 * nt);
                for (i, t) in mesh.triangles.iter().enumerate() {
                    idx[3 * i..3 * i + 3].copy_from_slice(t);
                }
                rtcCommitGeometry(geom);
                let id = rtcAttachGeometry(scene, geom);
                rtcReleaseGeometry(geom);
                if accel.mesh_of.len() <= id as usize {
                    accel.mesh_of.resize(id as usize + 1, u32::MAX);
                }
                accel.mesh_of[id as usize] = m as u32;
            }
            rtcCommitScene(scene);
            match rtcGetDeviceError(device) {
                RTCError::NONE => Ok(accel),
                e => Err(Error::msg(format!("Embree cannot build the scene: {e:?}"))),
            }
        }
    }
}

impl Drop for EmbreeAccel {
    fn drop(&mut self) {
        // SAFETY: the scene was made in `new` and is released exactly once.
        unsafe { rtcReleaseScene(self.scene) }
    }
}

fn context() -> RTCIntersectContext {
    RTCIntersectContext { flags: RTCIntersectContextFlags::INCOHERENT, filter: None, instID: [INVALID_ID] }
}

fn embree_ray(r: &RaySegment) -> RTCRay {
    RTCRay {
        org_x: r.origin.x,
        org_y: r.origin.y,
        org_z: r.origin.z,
        tnear: r.t_min,
        dir_x: r.dir.x,
        dir_y: r.dir.y,
        dir_z: r.dir.z,
        time: 0.0,
        tfar: r.t_max,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

impl Accel for EmbreeAccel {
    fn intersect(&self, seg: &RaySegment) -> Option<Hit> {
        let mut rh = RTCRayHit {
            ray: embree_ray(seg),
            hit: RTCHit {
                Ng_x: 0.0,
                Ng_y: 0.0,
                Ng_z: 0.0,
                u: 0.0,
                v: 0.0,
                primID: INVALID_ID,
                geomID: INVALID_ID,
                instID: [INVALID_ID],
            },
        };
        let mut ctx = context();
        // SAFETY: the scene is committed and alive for &self; ctx and rh are valid for the call.
        unsafe { rtcIntersect1(self.scene, &mut ctx, &mut rh) };
        let mut best = None;
        let mut ray = to_ray(seg);
        if rh.hit.geomID != INVALID_ID {
            let t = rh.ray.tfar;
            let mesh = self.mesh_of[rh.hit.geomID as usize];
            best = Some(Hit { t, mesh, triangle: rh.hit.primID, b1: rh.hit.u, b2: rh.hit.v, face_normal: None });
            ray.tmax = t;
        }
        self.analytic.closest(&ray).or(best)
    }

    fn occluded(&self, seg: &RaySegment) -> bool {
        let mut r = embree_ray(seg);
        let mut ctx = context();
        // SAFETY: as in `intersect`.
        unsafe { rtcOccluded1(self.scene, &mut ctx, &mut r) };
        // Embree marks a blocked ray by setting tfar to -infinity.
        r.tfar == f32::NEG_INFINITY || self.analytic.any(&to_ray(seg))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::ObvhsAccel;
    use glam::Vec3;

    #[test]
    fn hits_agree_with_obvhs() {
        let meshes = vec![crate::accel::testing::quad_mesh(2.0), crate::accel::testing::quad_mesh(5.0)];
        let e = EmbreeAccel::new(&meshes).unwrap();
        let o = ObvhsAccel::new(&meshes);
        // Not on the quads' diagonal: a ray exactly through the shared edge is where the two
        // triangle tests may disagree (obvhs' is not watertight and can miss it; Embree's hits).
        for (x, y) in [(0.3, 0.2), (-0.7, 0.5), (0.1, -0.9), (0.9, 0.7)] {
            let seg = RaySegment { origin: Vec3::new(x, y, 0.0), dir: Vec3::Z, t_min: 0.0, t_max: f32::INFINITY };
            let (a, b) = (
                e.intersect(&seg).expect("embree hit"),
                o.intersect(&seg).unwrap_or_else(|| panic!("obvhs misses at {x} {y}")),
            );
            assert_eq!((a.mesh, a.triangle), (b.mesh, b.triangle));
            assert!(
                (a.t - b.t).abs() < 1e-6 && (a.b1 - b.b1).abs() < 1e-6 && (a.b2 - b.b2).abs() < 1e-6,
                "{a:?} {b:?}"
            );
            assert!(e.occluded(&seg));
            let short = RaySegment { t_max: 1.5, ..seg };
            assert!(!e.occluded(&short) && e.intersect(&short).is_none());
            let behind = RaySegment { t_min: 3.0, ..seg };
            assert_eq!(e.intersect(&behind).map(|h| h.mesh), Some(1));
        }
    }
}
