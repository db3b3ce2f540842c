//! Small numeric building blocks shared by every stage: colours, frames, sampling warps and
//! discrete distributions.

pub mod blackbody;
pub mod distribution;
pub mod frame;
pub mod rounding;
pub mod sampling;
pub mod spectrum;
pub mod statistics;
pub mod trig;

pub use frame::Frame;

use glam::Vec3;

/// The axis-aligned bounds (min, max) of `points`; (+inf, -inf) when there are none.
pub fn bounds(points: &[Vec3]) -> (Vec3, Vec3) {
    points.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}
pub use spectrum::Rgb;
