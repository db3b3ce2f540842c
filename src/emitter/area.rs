//! `area`: emission from the front side of the shape it is nested in.
//!
//! Parameters: `radiance` (rgb or float, 1). The front side is the side the shading normal
//! points to (Mitsuba's `cos_theta(si.wi) > 0`).
//!
//! Sampling picks a triangle in proportion to its area and a uniform point on it, so the
//! density is 1 / (total area) over the surface, converted to solid angle.

use super::{EmitterSample, emission_param};
use crate::error::{Error, Result};
use crate::math::Rgb;
use crate::math::distribution::Distribution1D;
use crate::math::sampling::square_to_uniform_triangle;
use crate::scene::node::Node;
use crate::scene::props::Props;
use crate::shape::Mesh;
use glam::{Vec2, Vec3};

/// An area light bound to one mesh.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Emitted radiance.
    pub radiance: Rgb,
    /// Index of the mesh in `Scene::meshes`.
    pub mesh: usize,
    /// Triangles by area.
    triangles: Distribution1D,
    /// 1 / total surface area.
    inv_area: f32,
}

impl AreaLight {
    /// Reads a `<emitter type="area">` nested in shape number `mesh_index`.
    pub fn from_node(node: &Node, mesh_index: usize, mesh: &Mesh) -> Result<Self> {
        let props = Props::new(node);
        if node.plugin != "area" {
            return Err(props.error("only an area emitter can be nested in a shape"));
        }
        let radiance = emission_param(&props, "radiance", 1.0)?;
        props.finish()?;
        let areas: Vec<f32> = (0..mesh.triangles.len()).map(|i| mesh.triangle_area(i)).collect();
        let triangles = Distribution1D::new(&areas);
        let total = triangles.total();
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::at(&node.loc, "an area emitter's shape has no surface area"));
        }
        Ok(Self { radiance, mesh: mesh_index, triangles, inv_area: (1.0 / total) as f32 })
    }

    /// Radiance leaving the surface towards `-d` (ray direction `d`), given the shading normal.
    #[inline]
    pub fn eval(&self, ns: Vec3, d: Vec3) -> Rgb {
        if ns.dot(d) < 0.0 { self.radiance } else { Rgb::ZERO }
    }

    /// Draws a point on the mesh and returns the direction to it from `p`.
    pub fn sample(&self, mesh: &Mesh, p: Vec3, u: Vec2) -> Option<EmitterSample> {
        let (tri, ux) = self.triangles.sample_reuse(u.x);
        let b = square_to_uniform_triangle(Vec2::new(ux, u.y));
        let [a, bb, c] = mesh.corners(tri);
        let q = a * (1.0 - b.x - b.y) + bb * b.x + c * b.y;
        let sp = mesh.surface(tri, b.x, b.y, q);
        let d = q - p;
        let d2 = d.length_squared();
        if d2 <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        let wi = d / dist;
        let cos_light = sp.ng.dot(wi).abs();
        let value = self.eval(sp.ns, wi);
        if cos_light <= 0.0 || value == Rgb::ZERO {
            return None;
        }
        Some(EmitterSample { wi, dist, value, pdf: self.inv_area * d2 / cos_light, delta: false })
    }

    /// Solid-angle density of [`Self::sample`] for a ray that hit the surface at distance `t`
    /// with direction `d`, where the geometric normal is `ng`.
    #[inline]
    pub fn pdf_hit(&self, t: f32, d: Vec3, ng: Vec3) -> f32 {
        let c = ng.dot(d).abs();
        if c <= 0.0 { 0.0 } else { self.inv_area * t * t / c }
    }
}
