//! What every emitter shares: the sample it returns towards a reference point, and the
//! reading of its emitted quantity from its parameters.

use crate::error::Result;
use crate::math::Rgb;
use crate::params::props::Props;
use glam::Vec3;

/// A direction drawn towards an emitter from a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmitterSample {
    /// Unit world direction from the reference point towards the emitter.
    pub wi: Vec3,
    /// Distance to the sampled point (infinite for the environment and directional lights).
    pub dist: f32,
    /// The emitted quantity arriving along `wi`: radiance for area and environment
    /// emitters, irradiance (directional) or intensity / r^2 (point) for delta lights.
    pub value: Rgb,
    /// Solid-angle density of `wi` (1 for delta lights).
    pub pdf: f32,
    /// True for delta lights (no MIS counterpart).
    pub delta: bool,
}

/// Reads a non-negative, finite colour parameter.
pub(crate) fn emission_param(props: &Props, name: &str, default: f32) -> Result<Rgb> {
    let c = props.rgb(name, Rgb::splat(default))?;
    if !c.is_finite() || c.min_element() < 0.0 {
        return Err(props.error(format!("\"{name}\" must be finite and non-negative, got {c}")));
    }
    Ok(c)
}
