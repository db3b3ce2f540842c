//! KHR_lights_punctual: point, spot (the extension's smooth cone falloff) and directional
//! lights at their nodes (shining down the node's -Z). Intensities are taken as radiometric
//! (W/sr for point and spot, W/m^2 for directional; no 683 lm/W conversion); `range` is
//! ignored, with a warning: light falls off with the inverse square.

use super::document::Document;
use super::nodes::PosedNodes;
use crate::emitter::{Emitter, PointLight, SpotLight};
use crate::error::Result;
use crate::math::Rgb;
use crate::scene::builder::SceneBuilder;
use glam::Vec3;

/// Adds the lights of the drawn nodes to `b`; returns how many there were.
pub fn add(doc: &Document, nodes: &PosedNodes, b: &mut SceneBuilder, warn: &mut dyn FnMut(String)) -> Result<usize> {
    let mut lights = 0;
    for &ni in &nodes.drawn {
        let node = doc.doc.nodes().nth(ni).expect("drawn nodes exist");
        let Some(light) = node.light() else { continue };
        lights += 1;
        let c = light.color();
        let value = Rgb::new(c[0], c[1], c[2]) * light.intensity();
        if !value.is_finite() || value.min_element() < 0.0 {
            return Err(
                doc.error(format!("light {}: colour and intensity must be finite and non-negative", light.index()))
            );
        }
        let m = nodes.world[ni];
        let position = m.transform_point3(Vec3::ZERO);
        let direction = m.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        if light.range().is_some() {
            warn(format!("light {}: range is ignored (inverse-square falloff)", light.index()));
        }
        use gltf::khr_lights_punctual::Kind;
        match light.kind() {
            Kind::Directional => {
                if direction == Vec3::ZERO {
                    return Err(doc.error(format!("light {}: its node has no direction", light.index())));
                }
                b.directional_light(direction, value);
            }
            Kind::Point => b.push_emitter(Emitter::Point(PointLight { intensity: value, position })),
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                if !(0.0 <= inner_cone_angle
                    && inner_cone_angle < outer_cone_angle
                    && outer_cone_angle <= std::f32::consts::FRAC_PI_2)
                {
                    return Err(doc
                        .error(format!("light {}: need 0 <= innerConeAngle < outerConeAngle <= pi/2", light.index())));
                }
                b.push_emitter(Emitter::Spot(SpotLight {
                    intensity: value,
                    position,
                    direction,
                    cos_inner: inner_cone_angle.cos(),
                    cos_outer: outer_cone_angle.cos(),
                }));
            }
        }
    }
    Ok(lights)
}
