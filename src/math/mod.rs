//! Small numeric building blocks shared by every stage: colours, frames, sampling warps and
//! discrete distributions.

pub mod blackbody;
pub mod distribution;
pub mod frame;
pub mod rounding;
pub mod sampling;
pub mod spectrum;
pub mod statistics;
pub mod transform;
pub mod trig;

pub use frame::Frame;
pub use spectrum::Rgb;

use glam::{Mat3, Vec3};

/// The axis-aligned bounds (min, max) of `points`; (+inf, -inf) when there are none.
pub fn bounds(points: &[Vec3]) -> (Vec3, Vec3) {
    points.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

/// True when `m` is orthonormal to within 1e-6 (every entry of m^T m within 1e-6 of the
/// identity's), so that it keeps unit vectors unit to about that and callers may skip
/// renormalising the directions it maps.
pub fn is_orthonormal(m: Mat3) -> bool {
    (m.transpose() * m - Mat3::IDENTITY).to_cols_array().iter().all(|e| e.abs() < 1e-6)
}
