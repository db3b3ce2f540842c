//! `point`: an isotropic point light.
//!
//! Parameters of `point`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `intensity` | rgb or float | 1 | Power per unit solid angle, finite and not negative. |
//! | `position` | point | origin | The light's position; or give `to_world` instead. |
//! | `to_world` | transform | identity | Instead of `position`: its translation is the position. |

use super::interface::{EmitterSample, emission_param};
use crate::error::Result;
use crate::math::Rgb;
use crate::params::props::Props;
use glam::Vec3;

/// A point light.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLight {
    /// Radiant intensity.
    pub intensity: Rgb,
    /// World position.
    pub position: Vec3,
}

impl PointLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        let intensity = emission_param(props, "intensity", 1.0)?;
        let position = match props.point_opt("position")? {
            Some(p) => {
                if props.has("to_world") {
                    return Err(props.error("give either \"position\" or \"to_world\", not both"));
                }
                p
            }
            None => props.transform("to_world")?.transform_point3(Vec3::ZERO),
        };
        if !position.is_finite() {
            return Err(props.error("the light's position must be finite"));
        }
        Ok(Self { intensity, position })
    }

    /// The direction towards the light, with intensity / r^2.
    pub fn sample(&self, p: Vec3) -> Option<EmitterSample> {
        let d = self.position - p;
        let d2 = d.length_squared();
        if d2 <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        Some(EmitterSample { wi: d / dist, dist, value: self.intensity / d2, pdf: 1.0, delta: true })
    }
}
