//! `checkerboard`: a procedural two-colour checkerboard with 2x2 checks per unit of (u, v),
//! as Mitsuba 3's.
//!
//! Parameters of `checkerboard`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `color0` | rgb, float or texture | 0.4 | The checks where frac(u) and frac(v) are on the same side of 0.5 (including the one at the origin). |
//! | `color1` | rgb, float or texture | 0.2 | The others. |
//! | `to_uv` | transform | identity | Applied to (u, v) first (as `bitmap`'s). Nested textures are looked up at the untransformed (u, v), as Mitsuba does. |

use super::bitmap::UvTransform;
use super::interface::Texture;
use crate::error::Result;
use crate::math::Rgb;
use crate::math::rounding::floor;
use crate::params::LoadContext;
use crate::params::props::Props;
use glam::Vec2;
use std::sync::Arc;

/// Reads a colour-valued parameter that may be a nested texture ([`super::spectrum_param`]).
pub type ColourParam = fn(&Props, &str, f32, &mut LoadContext) -> Result<Arc<dyn Texture>>;

/// The `checkerboard` texture.
#[derive(Debug)]
pub struct Checkerboard {
    color0: Arc<dyn Texture>,
    color1: Arc<dyn Texture>,
    to_uv: UvTransform,
}

impl Checkerboard {
    /// Reads the plugin's parameters; the colours, which may be textures themselves, are read by
    /// `colour`, the family's reader, passed in because the factory that calls this provides it.
    pub fn from_props(props: &Props, ctx: &mut LoadContext, colour: ColourParam) -> Result<Self> {
        Ok(Self {
            color0: colour(props, "color0", 0.4, ctx)?,
            color1: colour(props, "color1", 0.2, ctx)?,
            to_uv: UvTransform::from_props(props)?,
        })
    }
}

impl Texture for Checkerboard {
    fn eval(&self, uv: Vec2) -> Rgb {
        let p = self.to_uv.apply(uv);
        let upper_u = p.x - floor(p.x) > 0.5;
        let upper_v = p.y - floor(p.y) > 0.5;
        if upper_u == upper_v { self.color0.eval(uv) } else { self.color1.eval(uv) }
    }

    fn mean(&self) -> Rgb {
        0.5 * (self.color0.mean() + self.color1.mean())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::node::{Node, Property, Value};
    use glam::Mat4;
    use std::path::PathBuf;

    fn loc() -> crate::error::Location {
        crate::error::Location::new(Arc::new(PathBuf::from("scene.xml")), 1)
    }

    fn build(props: Vec<Property>) -> Arc<dyn Texture> {
        let mut n = Node::new("texture", "checkerboard", loc());
        n.props = props;
        crate::texture::from_node(&Arc::new(n), &mut LoadContext::default()).unwrap()
    }

    #[test]
    fn checks_alternate_with_color0_at_the_origin() {
        let t = build(vec![]);
        let (c0, c1) = (Rgb::splat(0.4), Rgb::splat(0.2));
        assert_eq!(t.eval(Vec2::new(0.25, 0.25)), c0);
        assert_eq!(t.eval(Vec2::new(0.75, 0.75)), c0);
        assert_eq!(t.eval(Vec2::new(0.75, 0.25)), c1);
        assert_eq!(t.eval(Vec2::new(0.25, 0.75)), c1);
        // Period one in both directions, also for negative coordinates.
        assert_eq!(t.eval(Vec2::new(-0.75, 1.25)), c0);
        assert_eq!(t.eval(Vec2::new(-0.25, 0.25)), c1);
        assert!((t.mean() - Rgb::splat(0.3)).abs().max_element() < 1e-6);
    }

    #[test]
    fn colours_and_to_uv_are_read() {
        let scale = Mat4::from_scale(glam::Vec3::new(2.0, 2.0, 1.0));
        let t = build(vec![
            Property { name: "color0".into(), value: Value::Rgb(Rgb::new(1.0, 0.0, 0.0)), loc: loc() },
            Property { name: "color1".into(), value: Value::Float(0.9), loc: loc() },
            Property { name: "to_uv".into(), value: Value::Transform(scale), loc: loc() },
        ]);
        // (0.3, 0.1) becomes (0.6, 0.2): a color1 check; (0.1, 0.1) stays in color0.
        assert_eq!(t.eval(Vec2::new(0.3, 0.1)), Rgb::splat(0.9));
        assert_eq!(t.eval(Vec2::new(0.1, 0.1)), Rgb::new(1.0, 0.0, 0.0));
        // Values from Mitsuba 3.9.1 with to_uv = translate(0.25, 0.5) * scale(2, 3).
        let mi = build(vec![
            Property { name: "color0".into(), value: Value::Rgb(Rgb::new(1.0, 0.0, 0.0)), loc: loc() },
            Property { name: "color1".into(), value: Value::Float(0.9), loc: loc() },
            Property {
                name: "to_uv".into(),
                value: Value::Transform(
                    Mat4::from_translation(glam::Vec3::new(0.25, 0.5, 0.0))
                        * Mat4::from_scale(glam::Vec3::new(2.0, 3.0, 1.0)),
                ),
                loc: loc(),
            },
        ]);
        #[rustfmt::skip]
        let expected: [([f32; 2], [f32; 3]); 8] = [
        ([0.1, 0.1], [0.9, 0.9, 0.9]),
        ([0.5, 0.2], [1.0, 0.0, 0.0]),
        ([0.0, 0.25], [1.0, 0.0, 0.0]),
        ([0.33333334, 0.5], [0.9, 0.9, 0.9]),
        ([-0.3, 1.7], [1.0, 0.0, 0.0]),
        ([1.2, -0.4], [0.9, 0.9, 0.9]),
        ([0.99, 0.99], [1.0, 0.0, 0.0]),
        ([2.51, -3.26], [0.9, 0.9, 0.9]),
        ];
        for (uv, v) in expected {
            assert!((mi.eval(Vec2::from(uv)) - Rgb::from(v)).abs().max_element() < 1e-6, "{uv:?}");
        }
        // Mitsuba's scalar mean (0.6167) is the channel average of this.
        assert!((mi.mean() - Rgb::new(0.95, 0.45, 0.45)).abs().max_element() < 1e-6);
    }
}
