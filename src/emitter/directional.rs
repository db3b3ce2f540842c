//! `directional`: parallel light, as from a very distant sun.
//!
//! Parameters of `directional`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `irradiance` | rgb or float | 1 | Power per unit area perpendicular to the light, finite and not negative. |
//! | `direction` | vector | +Z | The direction the light travels, in world space (finite, not zero); or give `to_world` instead. |
//! | `to_world` | transform | identity | Instead of `direction`: its local +Z is that direction. |

use super::interface::{EmitterSample, emission_param};
use crate::error::Result;
use crate::math::Rgb;
use crate::params::props::Props;
use glam::Vec3;

/// A directional light.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Irradiance on a surface facing the light.
    pub irradiance: Rgb,
    /// Unit direction the light travels.
    pub direction: Vec3,
}

impl DirectionalLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        let irradiance = emission_param(props, "irradiance", 1.0)?;
        let dir = match props.point_opt("direction")? {
            Some(d) => {
                if props.has("to_world") {
                    return Err(props.error("give either \"direction\" or \"to_world\", not both"));
                }
                d
            }
            None => props.transform("to_world")?.transform_vector3(Vec3::Z),
        };
        if !dir.is_finite() || dir.length() < 1e-12 {
            return Err(props.error("the light's direction must be a finite, non-zero vector"));
        }
        Ok(Self { irradiance, direction: dir.normalize() })
    }

    /// The one direction towards the light.
    pub fn sample(&self) -> EmitterSample {
        EmitterSample { wi: -self.direction, dist: f32::INFINITY, value: self.irradiance, pdf: 1.0, delta: true }
    }
}
