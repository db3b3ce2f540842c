//! `area`: emission from the front side of the shape it is nested in.
//!
//! Parameters of `area`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `radiance` | rgb or float | 1 | Emitted radiance, finite and not negative. |
//!
//! The front side is the side the shading normal points to (Mitsuba's `cos_theta(si.wi) > 0`).
//!
//! Sampling a mesh picks a triangle in proportion to its area and a uniform point on it, so the
//! density is 1 / (total area) over the surface, converted to solid angle; an untextured
//! parallelogram of two triangles (a `rectangle`) is sampled directly, with the same density.
//! An analytic sphere seen from outside is sampled uniformly in the cone of directions it
//! subtends (as Mitsuba does); from inside, uniformly over its area.

use super::interface::{EmitterSample, emission_param};
use crate::error::{Error, Result};
use crate::math::Frame;
use crate::math::Rgb;
use crate::math::distribution::Distribution1D;
use crate::math::sampling::{INV_TWO_PI, square_to_uniform_sphere, square_to_uniform_triangle};
use crate::params::node::Node;
use crate::params::props::Props;
use crate::shape::{Analytic, Mesh};
use crate::texture::Texture;
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// How points on the emitting surface are drawn.
#[derive(Clone, Debug)]
enum Surface {
    /// Triangles by area, with their [`Mesh::face_normal`]s, and the parallelogram they form
    /// when they are two halves of one.
    Triangles { by_area: Distribution1D, normals: Vec<Vec3>, parallelogram: Option<Parallelogram> },
    /// An analytic sphere.
    Sphere { center: Vec3, radius: f32 },
}

/// A mesh of two triangles that make a parallelogram (a `rectangle`, a quad) and carries no
/// shading normals: sampled as `origin + u.x e1 + u.y e2`, uniform over the same surface as
/// picking a triangle by area and a point in it, without the pick, the square root of the
/// triangle warp and the lookup of the corners (Mitsuba samples its rectangle so too).
#[derive(Clone, Copy, Debug)]
struct Parallelogram {
    origin: Vec3,
    e1: Vec3,
    e2: Vec3,
    /// The triangles' (common) face normal.
    normal: Vec3,
}

impl Parallelogram {
    /// The parallelogram `mesh` is, if it is one: two triangles sharing an edge, whose other
    /// corners sum with it to the same point (to rounding), facing the same way, and no
    /// vertex normals or normal map to vary the shading normal over it.
    fn of(mesh: &Mesh) -> Option<Self> {
        if mesh.triangles.len() != 2 || !mesh.normals.is_empty() || mesh.normal_map.is_some() {
            return None;
        }
        let [t0, t1] = [mesh.triangles[0], mesh.triangles[1]];
        // t0's corner not in t1, and t1's not in t0; the other two are the shared diagonal.
        let lone = |a: [u32; 3], b: [u32; 3]| {
            let mut it = a.into_iter().filter(|i| !b.contains(i));
            (it.next(), it.next())
        };
        let ((Some(o0), None), (Some(o1), None)) = (lone(t0, t1), lone(t1, t0)) else { return None };
        let mut diagonal = t0.iter().filter(|&&i| i != o0).map(|&i| mesh.positions[i as usize]);
        let (x, y) = (diagonal.next()?, diagonal.next()?);
        let (a, b) = (mesh.positions[o0 as usize], mesh.positions[o1 as usize]);
        let scale = (x - a).abs().max((y - a).abs()).max((b - a).abs()).max_element();
        let (n0, n1) = (mesh.face_normal(0), mesh.face_normal(1));
        let flat = (x + y - a - b).abs().max_element() <= 1e-6 * scale && n0.dot(n1) >= 1.0 - 1e-6;
        (flat && scale > 0.0).then_some(Self { origin: a, e1: x - a, e2: y - a, normal: n0 })
    }
}

/// cos and 1 - cos of the half-angle of the cone a sphere of radius `r` subtends at squared
/// distance `d2` from its centre.
#[inline]
fn cone_of(r: f32, d2: f32) -> (f32, f32) {
    let sin2 = (r * r / d2).min(1.0);
    let cos = (1.0 - sin2).sqrt();
    (cos, sin2 / (1.0 + cos))
}

/// Density of uniform directions in a cone with the given 1 - cos(half-angle).
#[inline]
fn cone_pdf(one_minus_cos: f32) -> f32 {
    INV_TWO_PI / one_minus_cos
}

/// An area light bound to one mesh.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Emitted radiance.
    pub radiance: Rgb,
    /// Index of the mesh in `Scene::meshes`.
    pub mesh: usize,
    surface: Surface,
    /// 1 / total surface area.
    inv_area: f32,
    /// A colour over the surface's (u, v) that multiplies `radiance` (glTF's emissiveTexture);
    /// points are still sampled uniformly by area.
    pub texture: Option<Arc<dyn Texture>>,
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
        Self::new(radiance, mesh_index, mesh)
            .ok_or_else(|| Error::at(&node.loc, "an area emitter's shape has no surface area"))
    }

    /// An emitter of uniform `radiance` over mesh number `mesh_index` (`None` if the mesh has
    /// no surface area).
    pub fn new(radiance: Rgb, mesh_index: usize, mesh: &Mesh) -> Option<Self> {
        let (surface, total) = match mesh.analytic {
            Some(Analytic::Sphere { center, radius, .. }) => {
                (Surface::Sphere { center, radius }, 4.0 * std::f64::consts::PI * (radius as f64).powi(2))
            }
            _ => {
                let areas: Vec<f32> = (0..mesh.triangles.len()).map(|i| mesh.triangle_area(i)).collect();
                let by_area = Distribution1D::new(&areas);
                let total = by_area.total();
                let normals = (0..mesh.triangles.len()).map(|i| mesh.face_normal(i)).collect();
                (Surface::Triangles { by_area, normals, parallelogram: Parallelogram::of(mesh) }, total)
            }
        };
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        Some(Self { radiance, mesh: mesh_index, surface, inv_area: (1.0 / total) as f32, texture: None })
    }

    /// Radiance leaving the surface at `uv` towards `-d` (ray direction `d`), given the
    /// shading normal.
    #[inline]
    pub fn eval(&self, ns: Vec3, d: Vec3, uv: Vec2) -> Rgb {
        if ns.dot(d) >= 0.0 {
            return Rgb::ZERO;
        }
        match &self.texture {
            Some(t) => self.radiance * t.eval(uv),
            None => self.radiance,
        }
    }

    /// Draws a point on the surface and returns the direction to it from `p`.
    pub fn sample(&self, mesh: &Mesh, p: Vec3, u: Vec2) -> Option<EmitterSample> {
        let (q, tri, b, ng) = match &self.surface {
            // Untextured, so the radiance needs no uv, and flat: the shading normal is the
            // face normal.
            Surface::Triangles { parallelogram: Some(pg), .. } if self.texture.is_none() => {
                return self.towards(p, pg.origin + pg.e1 * u.x + pg.e2 * u.y, pg.normal, pg.normal, Vec2::ZERO);
            }
            Surface::Triangles { by_area, normals, .. } => {
                let (tri, ux) = by_area.sample_reuse(u.x);
                let b = square_to_uniform_triangle(Vec2::new(ux, u.y));
                let [a, bb, c] = mesh.corners(tri);
                (a * (1.0 - b.x - b.y) + bb * b.x + c * b.y, tri, b, Some(normals[tri]))
            }
            &Surface::Sphere { center, radius } => {
                let to_c = center - p;
                let d2c = to_c.length_squared();
                if d2c > radius * radius * (1.0 + 1e-4) {
                    return self.sample_sphere_cone(mesh, p, to_c, d2c, radius, u);
                }
                (center + radius * square_to_uniform_sphere(u), 0, Vec2::ZERO, None)
            }
        };
        let sp = mesh.surface_with_normal(tri, b.x, b.y, q, ng);
        self.towards(p, q, sp.ng, sp.ns, sp.uv)
    }

    /// The sample at surface point `q` (normals `ng`, `ns`, texture coordinates `uv`) of a
    /// density uniform over the surface, seen from `p`.
    #[inline]
    fn towards(&self, p: Vec3, q: Vec3, ng: Vec3, ns: Vec3, uv: Vec2) -> Option<EmitterSample> {
        let d = q - p;
        let d2 = d.length_squared();
        if d2 <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        let wi = d / dist;
        let cos_light = ng.dot(wi).abs();
        let value = self.eval(ns, wi, uv);
        if cos_light <= 0.0 || value == Rgb::ZERO {
            return None;
        }
        Some(EmitterSample { wi, dist, value, pdf: self.inv_area * d2 / cos_light, delta: false })
    }

    /// Cone sampling of a sphere seen from outside: the direction, then the near intersection.
    fn sample_sphere_cone(&self, mesh: &Mesh, p: Vec3, to_c: Vec3, d2c: f32, r: f32, u: Vec2) -> Option<EmitterSample> {
        let dc = d2c.sqrt();
        let (_, one_minus_cos) = cone_of(r, d2c);
        let frame = Frame::from_normal(to_c / dc);
        // The cone warp, with 1 - cos computed without cancellation for small, far spheres.
        let cos_t = 1.0 - u.y * one_minus_cos;
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let (s, c) = crate::math::trig::sin_cos_turns(u.x);
        // Unit to rounding: a unit local vector in an orthonormal frame.
        let wi = frame.to_world(Vec3::new(sin_t * c, sin_t * s, cos_t));
        // Distance to the near intersection along wi (clamped onto the tangent at the rim).
        let b = wi.dot(to_c);
        let disc = (r * r - (d2c - b * b)).max(0.0);
        let dist = b - disc.sqrt();
        if dist <= 0.0 {
            return None;
        }
        let q = p + wi * dist;
        let sp = mesh.surface(0, 0.0, 0.0, q);
        let value = self.eval(sp.ns, wi, sp.uv);
        if value == Rgb::ZERO {
            return None;
        }
        Some(EmitterSample { wi, dist, value, pdf: cone_pdf(one_minus_cos), delta: false })
    }

    /// Solid-angle density of [`Self::sample`] for a ray from `origin` that hit the surface at
    /// distance `t` with direction `d`, where the geometric normal is `ng`.
    #[inline]
    pub fn pdf_hit(&self, origin: Vec3, t: f32, d: Vec3, ng: Vec3) -> f32 {
        if let Surface::Sphere { center, radius } = self.surface {
            let d2c = (center - origin).length_squared();
            if d2c > radius * radius * (1.0 + 1e-4) {
                return cone_pdf(cone_of(radius, d2c).1);
            }
        }
        let c = ng.dot(d).abs();
        if c <= 0.0 { 0.0 } else { self.inv_area * t * t / c }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::bitmap::{Bitmap, FilterType, UvTransform, WrapMode};
    use crate::texture::image::RgbImage;

    #[test]
    fn a_textured_emitter_sends_the_texel_under_each_sampled_point() {
        // The quad [-1, 1]^2 at z = 0 facing +z, u along +x; texels 0.25 (left), 1 (right).
        let mut mesh = crate::accel::testing::quad_mesh(0.0);
        mesh.uvs = vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
        mesh.emitter = Some(0);
        let image = RgbImage { width: 2, height: 1, pixels: vec![Rgb::splat(0.25), Rgb::ONE], srgb: false };
        let texture = Bitmap::new(Arc::new(image), FilterType::Nearest, WrapMode::Clamp, UvTransform::IDENTITY);
        let mut light = AreaLight::new(Rgb::splat(4.0), 0, &mesh).unwrap();
        light.texture = Some(Arc::new(texture));
        let p = Vec3::new(0.1, 0.2, 3.0);
        let mut seen = [0usize; 2];
        for i in 0..64 {
            let u = Vec2::new((i as f32 + 0.5) / 64.0, ((i * 37) % 64) as f32 / 64.0 + 0.007);
            let s = light.sample(&mesh, p, u).expect("the quad faces p");
            let q = p + s.wi * s.dist;
            let want = if q.x < 0.0 { 1.0 } else { 4.0 };
            assert!((s.value - Rgb::splat(want)).abs().max_element() < 1e-6, "at {q}: {}", s.value);
            seen[usize::from(q.x >= 0.0)] += 1;
        }
        assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
        // Seen along a ray, the same texel.
        assert_eq!(light.eval(Vec3::Z, Vec3::NEG_Z, Vec2::new(0.2, 0.5)), Rgb::ONE);
        assert_eq!(light.eval(Vec3::Z, Vec3::Z, Vec2::new(0.2, 0.5)), Rgb::ZERO, "one-sided");
    }

    /// A sheared, rotated and moved copy of the test quad with the given triangles.
    fn skewed_quad(triangles: Vec<[u32; 3]>) -> Mesh {
        let m = glam::Mat4::from_translation(Vec3::new(0.3, -0.2, 1.0))
            * glam::Mat4::from_rotation_x(0.4)
            * glam::Mat4::from_cols_array(&[
                1.5, 0.0, 0.0, 0.0, 0.6, 0.8, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ]);
        let mut mesh = crate::accel::testing::quad_mesh(0.0);
        mesh.positions.iter_mut().for_each(|p| *p = m.transform_point3(*p));
        mesh.triangles = triangles;
        mesh
    }

    #[test]
    fn quads_are_sampled_as_parallelograms_with_the_density_of_their_triangles() {
        // The layouts of quad_mesh, of `rectangle` and a rotated one.
        for layout in [[[0, 1, 2], [0, 2, 3]], [[0, 1, 2], [2, 3, 0]], [[1, 2, 3], [3, 0, 1]]] {
            let mesh = skewed_quad(layout.to_vec());
            let light = AreaLight::new(Rgb::ONE, 0, &mesh).unwrap();
            let Surface::Triangles { parallelogram: Some(pg), .. } = light.surface.clone() else {
                panic!("{layout:?}: not taken for a parallelogram")
            };
            let mut by_triangles = light.clone();
            if let Surface::Triangles { parallelogram, .. } = &mut by_triangles.surface {
                *parallelogram = None;
            }
            let p = Vec3::new(0.1, 0.4, 4.0);
            let (mut solid_angle, mut solid_angle_tri) = (0.0f64, 0.0f64);
            let n = 96;
            for i in 0..n * n {
                let u = Vec2::new(((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32);
                let (s, t) = (light.sample(&mesh, p, u), by_triangles.sample(&mesh, p, u));
                let (s, t) = (s.expect("the quad faces p"), t.expect("the quad faces p"));
                solid_angle += 1.0 / (s.pdf as f64 * (n * n) as f64);
                solid_angle_tri += 1.0 / (t.pdf as f64 * (n * n) as f64);
                // On the quad: in its plane, inside its edges.
                let q = p + s.wi * s.dist - pg.origin;
                assert!(q.dot(pg.normal).abs() < 1e-5, "{layout:?}: off the plane");
                let (e1, e2) = (pg.e1, pg.e2);
                let det = e1.cross(e2).dot(pg.normal);
                let (a, b) = (q.cross(e2).dot(pg.normal) / det, e1.cross(q).dot(pg.normal) / det);
                assert!((-1e-5..=1.0 + 1e-5).contains(&a) && (-1e-5..=1.0 + 1e-5).contains(&b), "{a} {b}");
                // The density of the same point as the triangle path gives it.
                let d2 = s.dist * s.dist;
                assert!((s.pdf - light.inv_area * d2 / pg.normal.dot(s.wi).abs()).abs() <= 1e-5 * s.pdf);
                assert_eq!(s.value, Rgb::ONE);
            }
            assert!((solid_angle / solid_angle_tri - 1.0).abs() < 1e-3, "{layout:?}: {solid_angle} {solid_angle_tri}");
        }
    }

    #[test]
    fn other_two_triangle_meshes_are_sampled_by_triangle() {
        let not = |mesh: &Mesh| {
            let light = AreaLight::new(Rgb::ONE, 0, mesh).unwrap();
            matches!(light.surface, Surface::Triangles { parallelogram: None, .. })
        };
        let mut kite = skewed_quad(vec![[0, 1, 2], [0, 2, 3]]);
        kite.positions[3] += Vec3::new(0.05, 0.0, 0.0);
        let mut folded = skewed_quad(vec![[0, 1, 2], [0, 2, 3]]);
        folded.positions[3] += kite.face_normal(0) * 0.05;
        let mut apart = skewed_quad(vec![[0, 1, 2], [0, 2, 3]]);
        apart.positions.push(Vec3::new(3.0, 3.0, 3.0));
        apart.triangles[1] = [0, 4, 3];
        let mut shaded = skewed_quad(vec![[0, 1, 2], [0, 2, 3]]);
        shaded.normals = vec![Vec3::Z; 4];
        for (name, mesh) in [("kite", &kite), ("folded", &folded), ("apart", &apart), ("shaded", &shaded)] {
            assert!(not(mesh), "{name} taken for a parallelogram");
        }
        let mut tri = skewed_quad(vec![[0, 1, 2]]);
        tri.positions.truncate(3);
        assert!(not(&tri));
    }
}
