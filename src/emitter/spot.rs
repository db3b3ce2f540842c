//! A spot light: a point light whose intensity falls off inside a cone, with glTF's
//! (KHR_lights_punctual) falloff: full inside the inner cone, zero outside the outer one, and
//! between them the square of the linear ramp in cos(angle) that the extension's reference
//! implementation uses.
//!
//! Not an XML plugin: built by the glTF reader.

use super::interface::EmitterSample;
use super::point::PointLight;
use crate::math::Rgb;
use glam::Vec3;

/// A spot light.
#[derive(Clone, Debug, PartialEq)]
pub struct SpotLight {
    /// Radiant intensity on the axis.
    pub intensity: Rgb,
    /// World position.
    pub position: Vec3,
    /// Unit direction the light shines along.
    pub direction: Vec3,
    /// Cosine of the inner cone's half-angle (full intensity within).
    pub cos_inner: f32,
    /// Cosine of the outer cone's half-angle (no light beyond); below `cos_inner`.
    pub cos_outer: f32,
}

impl SpotLight {
    /// The fraction of the axial intensity sent along unit direction `d` (from the light).
    pub fn falloff(&self, d: Vec3) -> f32 {
        let c = d.dot(self.direction);
        let span = (self.cos_inner - self.cos_outer).max(1e-4);
        let t = ((c - self.cos_outer) / span).clamp(0.0, 1.0);
        t * t
    }

    /// The direction towards the light, with intensity x falloff / r^2.
    pub fn sample(&self, p: Vec3) -> Option<EmitterSample> {
        let mut e = PointLight { intensity: self.intensity, position: self.position }.sample(p)?;
        let f = self.falloff(-e.wi);
        if f <= 0.0 {
            return None;
        }
        e.value *= f;
        Some(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn falloff_is_full_inside_zero_outside_and_squared_between() {
        let (inner, outer) = (20f32.to_radians(), 40f32.to_radians());
        let s = SpotLight {
            intensity: Rgb::ONE,
            position: Vec3::ZERO,
            direction: Vec3::NEG_Z,
            cos_inner: inner.cos(),
            cos_outer: outer.cos(),
        };
        let at = |deg: f32| s.falloff(Vec3::new(deg.to_radians().sin(), 0.0, -deg.to_radians().cos()));
        assert_eq!(at(0.0), 1.0);
        assert_eq!(at(19.0), 1.0);
        assert_eq!(at(41.0), 0.0);
        let c = 30f32.to_radians().cos();
        let t = (c - outer.cos()) / (inner.cos() - outer.cos());
        assert!((at(30.0) - t * t).abs() < 1e-6);
        // Two units straight ahead: 1/4 of the intensity; behind: nothing.
        let e = s.sample(Vec3::new(0.0, 0.0, -2.0)).unwrap();
        assert!((e.value - Rgb::splat(0.25)).abs().max_element() < 1e-7 && e.delta);
        assert!(s.sample(Vec3::new(0.0, 0.0, 2.0)).is_none());
    }
}
