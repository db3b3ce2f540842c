//! `twosided`: makes one-sided reflection models reflect on both sides. The back side sees
//! its directions mirrored through the surface (z negated), as Mitsuba's adapter does.
//!
//! Parameters of `twosided`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | nested `<bsdf>` | bsdf, unnamed | required | One: used for both sides; or two: the first for the front, the second for the back. Transmissive models (`dielectric`) cannot be nested, as in Mitsuba. |

use super::interface::{Bsdf, BsdfSample};
use crate::error::{Error, Result};
use crate::math::Rgb;
use crate::params::LoadContext;
use crate::params::node::Node;
use crate::params::props::Props;
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// Builds the BSDF a nested declaration describes.
pub type BuildBsdf = fn(&Arc<Node>, &mut LoadContext) -> Result<Arc<dyn Bsdf>>;

/// The `twosided` BSDF.
#[derive(Debug)]
pub struct TwoSided {
    front: Arc<dyn Bsdf>,
    back: Arc<dyn Bsdf>,
}

/// Mirrors a direction through the surface plane.
#[inline]
fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

impl TwoSided {
    /// Reads the plugin's parameters; the nested BSDFs are built by `build`, the family's
    /// factory ([`super::from_node`]), which is passed in because it is what calls this.
    pub fn from_props(props: &Props, ctx: &mut LoadContext, build: BuildBsdf) -> Result<Self> {
        let nested = props.children("bsdf");
        if nested.is_empty() {
            return Err(props.error("a nested one-sided <bsdf> is required"));
        }
        if nested.len() > 2 {
            return Err(Error::at(&nested[2].loc, format!("{}: at most two nested BSDFs", props.node().describe())));
        }
        for n in &nested {
            if n.plugin == "dielectric" {
                return Err(Error::at(&n.loc, "only materials without transmission can be made two-sided"));
            }
        }
        let front = build(nested[0], ctx)?;
        let back = match nested.get(1) {
            Some(n) => build(n, ctx)?,
            None => front.clone(),
        };
        Ok(Self { front, back })
    }

    /// The adapter around explicit front and back models.
    pub fn new(front: Arc<dyn Bsdf>, back: Arc<dyn Bsdf>) -> Self {
        Self { front, back }
    }
}

impl Bsdf for TwoSided {
    fn sample(&self, uv: Vec2, wi: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wi.z > 0.0 {
            self.front.sample(uv, wi, u_lobe, u)
        } else if wi.z < 0.0 {
            let mut s = self.back.sample(uv, flip(wi), u_lobe, u)?;
            s.wo = flip(s.wo);
            Some(s)
        } else {
            None
        }
    }

    fn eval(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> Rgb {
        if wi.z > 0.0 {
            self.front.eval(uv, wi, wo)
        } else if wi.z < 0.0 {
            self.back.eval(uv, flip(wi), flip(wo))
        } else {
            Rgb::ZERO
        }
    }

    fn pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z > 0.0 {
            self.front.pdf(uv, wi, wo)
        } else if wi.z < 0.0 {
            self.back.pdf(uv, flip(wi), flip(wo))
        } else {
            0.0
        }
    }

    fn eval_pdf(&self, uv: Vec2, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        if wi.z > 0.0 {
            self.front.eval_pdf(uv, wi, wo)
        } else if wi.z < 0.0 {
            self.back.eval_pdf(uv, flip(wi), flip(wo))
        } else {
            (Rgb::ZERO, 0.0)
        }
    }

    fn uses_uv(&self) -> bool {
        self.front.uses_uv() || self.back.uses_uv()
    }

    fn has_smooth(&self) -> bool {
        self.front.has_smooth() || self.back.has_smooth()
    }

    fn has_delta_lobe(&self) -> bool {
        self.front.has_delta_lobe() || self.back.has_delta_lobe()
    }

    fn albedo(&self, uv: Vec2, wi: Vec3) -> Rgb {
        if wi.z >= 0.0 { self.front.albedo(uv, wi) } else { self.back.albedo(uv, flip(wi)) }
    }

    fn glossy_lobe(&self, uv: Vec2, wi: Vec3) -> Option<(Vec3, f32)> {
        self.by_side(wi, |bsdf, wi| bsdf.glossy_lobe(uv, wi))
    }

    fn delta_lobe(&self, uv: Vec2, wi: Vec3) -> Option<(Vec3, Rgb)> {
        self.by_side(wi, |bsdf, wi| bsdf.delta_lobe(uv, wi))
    }
}

impl TwoSided {
    /// What `query` of the side `wi` is on answers, a direction and a value (none for `wi` in
    /// the surface's plane): the back's directions mirrored in and out.
    fn by_side<T>(&self, wi: Vec3, query: impl Fn(&dyn Bsdf, Vec3) -> Option<(Vec3, T)>) -> Option<(Vec3, T)> {
        if wi.z > 0.0 {
            query(&*self.front, wi)
        } else if wi.z < 0.0 {
            query(&*self.back, flip(wi)).map(|(d, v)| (flip(d), v))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::testing::*;
    use crate::params::node::Node;

    fn twosided(children: Vec<Arc<Node>>) -> Result<Arc<dyn Bsdf>> {
        let mut n = (*node("bsdf", "twosided", vec![])).clone();
        n.children = children;
        build(&Arc::new(n))
    }

    #[test]
    fn both_sides_reflect() {
        let one = twosided(vec![node("bsdf", "diffuse", vec![rgb("reflectance", 0.3, 0.6, 0.9)])]).unwrap();
        let two = twosided(vec![
            node("bsdf", "diffuse", vec![float("reflectance", 0.25)]),
            node("bsdf", "roughconductor", vec![string("distribution", "ggx"), float("alpha", 0.4)]),
        ])
        .unwrap();
        for (i, wi) in incident_dirs().into_iter().enumerate() {
            for (side, w) in [("front", wi), ("back", flip(wi))] {
                let r = check_bsdf(&format!("twosided {side} {i}"), one.as_ref(), Vec2::ZERO, w);
                assert!((r.albedo - Rgb::new(0.3, 0.6, 0.9)).abs().max_element() < 1e-5);
                let r = check_bsdf(&format!("twosided pair {side} {i}"), two.as_ref(), Vec2::ZERO, w);
                if side == "front" {
                    assert!((r.albedo - Rgb::splat(0.25)).abs().max_element() < 1e-5);
                } else {
                    assert!(r.albedo.x > 0.5, "the metal is on the back: {}", r.albedo);
                }
            }
        }
        // Reflection stays on the side it came from.
        let s = one.sample(Vec2::ZERO, Vec3::new(0.0, 0.6, -0.8), 0.5, Vec2::new(0.3, 0.6)).unwrap();
        assert!(s.wo.z < 0.0);
        assert_eq!(one.eval(Vec2::ZERO, -Vec3::Z, Vec3::Z), Rgb::ZERO);
        assert_eq!(two.albedo(Vec2::ZERO, -Vec3::Z), Rgb::ONE);
        assert_eq!(two.albedo(Vec2::ZERO, Vec3::Z), Rgb::splat(0.25));
    }

    #[test]
    fn the_back_of_a_twosided_coating_has_the_front_delta_lobe_mirrored() {
        let coated = twosided(vec![node("bsdf", "plastic", vec![])]).unwrap();
        let front = bsdf("plastic", vec![]);
        for wi in incident_dirs() {
            let (wo, w) = coated.delta_lobe(Vec2::ZERO, wi).unwrap();
            assert_eq!((wo, w), front.delta_lobe(Vec2::ZERO, wi).unwrap());
            let (back_wo, back_w) = coated.delta_lobe(Vec2::ZERO, flip(wi)).unwrap();
            assert_eq!((back_wo, back_w), (flip(wo), w));
            // The back's coating sample (u_lobe 0 picks it) goes exactly that way.
            let s = coated.sample(Vec2::ZERO, flip(wi), 0.0, Vec2::splat(0.5)).unwrap();
            assert!(s.delta && s.wo == back_wo, "{wi}");
        }
        assert!(coated.delta_lobe(Vec2::ZERO, Vec3::X).is_none(), "grazing: neither side");
        assert!(coated.has_delta_lobe());
        assert!(!twosided(vec![node("bsdf", "diffuse", vec![])]).unwrap().has_delta_lobe());
    }

    #[test]
    fn twosided_errors() {
        assert!(twosided(vec![]).unwrap_err().to_string().contains("required"));
        let d = || node("bsdf", "diffuse", vec![]);
        assert!(twosided(vec![d(), d(), d()]).unwrap_err().to_string().contains("at most two"));
        assert!(twosided(vec![node("bsdf", "dielectric", vec![])]).unwrap_err().to_string().contains("transmission"));
    }
}
