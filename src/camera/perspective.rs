//! `perspective`: a pinhole camera, with Mitsuba 3's conventions.
//!
//! Parameters of `perspective`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `fov` | float | 39.6 | The field of view along `fov_axis`, in degrees, in (0, 180). Absent, Mitsuba's default lens applies: a 50 mm focal length on a 36 mm wide frame (39.6 degrees along x). |
//! | `fov_axis` | string | `x` | `x`, `y`, `diagonal`, `smaller` or `larger`. |
//! | `near_clip` | float | 0.01 | A distance along the ray direction projected on the view axis, as Mitsuba measures it; 0 < `near_clip` < `far_clip`. |
//! | `far_clip` | float | 10000 | Likewise. |
//! | `to_world` | transform | identity | Camera to world; the camera looks down local +Z, local +X is the image's left and local +Y its top (what `lookat` builds). It must not scale. |
//! | `principal_point_offset_x` | float | 0 | The principal point's offset from the film's centre, in fractions of the film's width. As in Mitsuba 3.9.1, the image moves the other way: a positive offset moves it left. |
//! | `principal_point_offset_y` | float | 0 | Likewise in fractions of its height: a positive offset moves the image up. |
//! | nested `<film>` | film | `hdrfilm` | See [`crate::film::FilmConfig`]. |
//! | nested `<sampler>` | sampler | `independent` | See [`crate::sampler::SamplerConfig`]. |
//!
//! The renders of Mitsuba that showed the offset's convention are logged in `docs/benchmarks.md`.

use crate::error::Result;
use crate::film::FilmConfig;
use crate::params::node::Node;
use crate::params::props::Props;
use crate::sampler::SamplerConfig;
use glam::{Mat3, Mat4, Vec2, Vec3};
use wide::f32x4;

/// A pinhole camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Perspective {
    /// Camera to world (rigid). Set through [`Self::new`], which checks it for orthonormality.
    pub to_world: Mat4,
    /// tan(fov_x / 2).
    pub tan_half_x: f32,
    /// tan(fov_y / 2).
    pub tan_half_y: f32,
    /// Near clip distance.
    pub near_clip: f32,
    /// Far clip distance.
    pub far_clip: f32,
    /// Principal point offset in film units (fractions of width and height, x right, y down):
    /// the whole image moves by this much, exactly, as a shifted lens would move it. The
    /// dataset generator uses it to place the dog in the frame; scene files give it as the
    /// principal point offset (its negative).
    pub shift: Vec2,
    /// True when `to_world`'s linear part is orthonormal to within 1e-6, so that it keeps unit
    /// directions unit (to within about 1e-6) and [`Self::ray`] need not renormalise them.
    orthonormal: bool,
}

/// A primary ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRay {
    /// Origin (the camera position).
    pub origin: Vec3,
    /// Unit world direction.
    pub dir: Vec3,
    /// First valid distance along `dir`.
    pub t_min: f32,
    /// Last valid distance along `dir`.
    pub t_max: f32,
    /// cos of the angle between `dir` and the view axis: depth = t * `cos_view`.
    pub cos_view: f32,
}

impl Perspective {
    /// The camera for an image of `width x height` with field of view `fov_deg` along `axis`.
    pub fn new(to_world: Mat4, fov_deg: f32, axis: &str, width: u32, height: u32, near: f32, far: f32) -> Self {
        let aspect = width as f32 / height as f32;
        let t = (fov_deg.to_radians() * 0.5).tan();
        let axis = match axis {
            "smaller" => {
                if aspect > 1.0 {
                    "y"
                } else {
                    "x"
                }
            }
            "larger" => {
                if aspect > 1.0 {
                    "x"
                } else {
                    "y"
                }
            }
            a => a,
        };
        let tan_half_x = match axis {
            "y" => t * aspect,
            // The diagonal half-extent t splits into x and y in the ratio of the image.
            "diagonal" => t / (1.0 + 1.0 / (aspect * aspect)).sqrt(),
            _ => t,
        };
        let orthonormal = crate::math::is_orthonormal(Mat3::from_mat4(to_world));
        Self {
            to_world,
            tan_half_x,
            tan_half_y: tan_half_x / aspect,
            near_clip: near,
            far_clip: far,
            shift: Vec2::ZERO,
            orthonormal,
        }
    }

    /// Reads a `<sensor type="perspective">` and its nested film and sampler.
    pub fn from_node(node: &Node) -> Result<(Self, FilmConfig, SamplerConfig)> {
        let props = Props::new(node);
        if node.plugin != "perspective" {
            return Err(props.error(format!("unknown sensor plugin \"{}\" (supported: perspective)", node.plugin)));
        }
        let films = props.children("film");
        let film = match films.as_slice() {
            [] => FilmConfig::default(),
            [f] => FilmConfig::from_node(f)?,
            [_, f, ..] => return Err(crate::error::Error::at(&f.loc, "a sensor takes only one film")),
        };
        let samplers = props.children("sampler");
        let sampler = match samplers.as_slice() {
            [] => SamplerConfig::default(),
            [s] => SamplerConfig::from_node(s)?,
            [_, s, ..] => return Err(crate::error::Error::at(&s.loc, "a sensor takes only one sampler")),
        };
        let (fov, default_axis) = match props.float_opt("fov")? {
            Some(f) => (f, "x"),
            None => (2.0 * (18.0f32 / 50.0).atan().to_degrees(), "x"),
        };
        if !(fov > 0.0 && fov < 180.0) {
            return Err(props.error(format!("fov must be in (0, 180) degrees, got {fov}")));
        }
        let axis = props.string("fov_axis", default_axis)?;
        if !["x", "y", "diagonal", "smaller", "larger"].contains(&axis.as_str()) {
            return Err(props.error(format!("unknown fov_axis \"{axis}\" (x, y, diagonal, smaller, larger)")));
        }
        let near = props.float("near_clip", 0.01)?;
        let far = props.float("far_clip", 10000.0)?;
        if !(near > 0.0 && far > near) {
            return Err(props.error(format!("need 0 < near_clip < far_clip, got {near} and {far}")));
        }
        let to_world = props.transform("to_world")?;
        let scale = Vec3::new(
            to_world.x_axis.truncate().length(),
            to_world.y_axis.truncate().length(),
            to_world.z_axis.truncate().length(),
        );
        if !to_world.is_finite() || (scale - Vec3::ONE).abs().max_element() > 1e-3 {
            return Err(props.error("to_world must be a finite rigid transform (no scaling)"));
        }
        // (Floats are finite: the parser refuses others.)
        let offset =
            Vec2::new(props.float("principal_point_offset_x", 0.0)?, props.float("principal_point_offset_y", 0.0)?);
        props.finish()?;
        let mut camera = Self::new(to_world, fov, &axis, film.width, film.height, near, far);
        camera.shift = -offset;
        Ok((camera, film, sampler))
    }

    /// The world position of the camera.
    pub fn origin(&self) -> Vec3 {
        self.to_world.w_axis.truncate()
    }

    /// The ray through film position `s` in \[0,1\]^2 (x to the right, y down).
    #[inline]
    pub fn ray(&self, s: Vec2) -> CameraRay {
        // Image left is local +X and the top row is local +Y.
        let s = s - self.shift;
        let d = Vec3::new((1.0 - 2.0 * s.x) * self.tan_half_x, (1.0 - 2.0 * s.y) * self.tan_half_y, 1.0);
        // d.z = 1, so the unit direction's z is 1 / |d| and the clip distances along it,
        // near / z and far / z, are near |d| and far |d|.
        let len = d.length();
        let inv_len = 1.0 / len;
        let local = d * inv_len;
        let dir = self.to_world.transform_vector3(local);
        let dir = if self.orthonormal { dir } else { dir.normalize() };
        CameraRay {
            origin: self.origin(),
            dir,
            t_min: self.near_clip * len,
            t_max: self.far_clip * len,
            cos_view: inv_len,
        }
    }

    /// [`Self::ray`] through four film positions at once, in 4-wide SIMD (one square root and
    /// one division for the four): lane by lane the same operations, so the same rays.
    #[inline]
    pub fn rays_x4(&self, s: [Vec2; 4]) -> [CameraRay; 4] {
        if !self.orthonormal {
            return s.map(|s| self.ray(s));
        }
        let c = f32x4::splat;
        let sx = f32x4::from(s.map(|s| s.x)) - c(self.shift.x);
        let sy = f32x4::from(s.map(|s| s.y)) - c(self.shift.y);
        let dx = (c(1.0) - c(2.0) * sx) * c(self.tan_half_x);
        let dy = (c(1.0) - c(2.0) * sy) * c(self.tan_half_y);
        // Vec3::length with z = 1: sqrt((x x + y y) + 1 x 1).
        let len = (dx * dx + dy * dy + c(1.0)).sqrt();
        let inv_len = c(1.0) / len;
        let (lx, ly, lz) = (dx * inv_len, dy * inv_len, inv_len);
        // Mat4::transform_vector3, component by component: (c0 x + c1 y) + c2 z.
        let m = &self.to_world;
        let axis = |i: usize| (c(m.x_axis[i]) * lx + c(m.y_axis[i]) * ly + c(m.z_axis[i]) * lz).to_array();
        let (x, y, z) = (axis(0), axis(1), axis(2));
        let (len, inv_len) = (len.to_array(), inv_len.to_array());
        std::array::from_fn(|k| CameraRay {
            origin: self.origin(),
            dir: Vec3::new(x[k], y[k], z[k]),
            t_min: self.near_clip * len[k],
            t_max: self.far_clip * len[k],
            cos_view: inv_len[k],
        })
    }

    /// The film position in \[0,1\]^2 of world point `p`, if it is in front of the camera.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let l = self.to_world.inverse().transform_point3(p);
        if l.z <= 0.0 {
            return None;
        }
        Some(
            Vec2::new(0.5 * (1.0 - l.x / (l.z * self.tan_half_x)), 0.5 * (1.0 - l.y / (l.z * self.tan_half_y)))
                + self.shift,
        )
    }

    /// The pinhole intrinsics K = \[\[fx, 0, cx\], \[0, fy, cy\], \[0, 0, 1\]\] in pixels of a
    /// `width x height` image, for the OpenCV camera frame (x right, y down, z forward), whose
    /// world-to-camera transform is [`Self::world_to_opencv`]. Pixel centres are at +0.5.
    pub fn intrinsics(&self, width: u32, height: u32) -> [[f64; 3]; 3] {
        let (w, h) = (width as f64, height as f64);
        let fx = w / (2.0 * self.tan_half_x as f64);
        let fy = h / (2.0 * self.tan_half_y as f64);
        let cx = w * (0.5 + self.shift.x as f64);
        let cy = h * (0.5 + self.shift.y as f64);
        [[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]]
    }

    /// World to the OpenCV camera frame (x right, y down, z forward) as a 4x4 row-major matrix.
    pub fn world_to_opencv(&self) -> [[f64; 4]; 4] {
        // Local +X is the image's left and +Y its top: flip both for OpenCV's right and down.
        let flip = Mat4::from_scale(Vec3::new(-1.0, -1.0, 1.0));
        let m = (flip * self.to_world.inverse()).as_dmat4().transpose();
        m.to_cols_array_2d()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_rays_at_once_are_the_bits_of_four_one_by_one() {
        let to_world = crate::math::transform::look_at(
            glam::DVec3::new(1.0, 2.0, 3.0),
            glam::DVec3::new(-0.3, 0.1, 0.0),
            glam::DVec3::Y,
        )
        .unwrap()
        .as_mat4();
        let mut shifted = Perspective::new(to_world, 50.0, "x", 64, 48, 0.01, 100.0);
        shifted.shift = Vec2::new(0.1, -0.05);
        let mut rng = crate::sampler::Sampler::new(2, 0, 0);
        for cam in [Perspective::new(to_world, 73.0, "diagonal", 31, 17, 0.5, 1e4), shifted] {
            assert!(cam.orthonormal);
            for _ in 0..2_000 {
                let s: [Vec2; 4] = std::array::from_fn(|_| rng.next_2d());
                let bits = |r: CameraRay| {
                    [r.origin.to_array(), r.dir.to_array(), [r.t_min, r.t_max, r.cos_view]].map(|v| v.map(f32::to_bits))
                };
                assert_eq!(cam.rays_x4(s).map(bits), s.map(|s| bits(cam.ray(s))), "{s:?}");
            }
        }
    }

    #[test]
    fn a_shift_moves_the_image_and_k_agrees_with_project() {
        let (w, h) = (455, 256);
        let to_world = crate::math::transform::look_at(
            glam::DVec3::new(0.5, 1.0, 3.0),
            glam::DVec3::new(0.0, 0.3, 0.0),
            glam::DVec3::Y,
        )
        .unwrap()
        .as_mat4();
        let mut cam = Perspective::new(to_world, 40.0, "x", w, h, 0.01, 1e4);
        let p = Vec3::new(0.2, 0.5, -0.3);
        let before = cam.project(p).unwrap();
        cam.shift = Vec2::new(0.1, -0.05);
        let after = cam.project(p).unwrap();
        assert!((after - before - cam.shift).length() < 1e-6);
        // The ray through the shifted projection passes through p.
        let r = cam.ray(after);
        let along = (p - r.origin).dot(r.dir);
        assert!((r.origin + r.dir * along - p).length() < 1e-5);
        // K [R|t] p gives the same pixel.
        let (k, m) = (cam.intrinsics(w, h), cam.world_to_opencv());
        let c: Vec<f64> =
            (0..3).map(|i| m[i][0] * p.x as f64 + m[i][1] * p.y as f64 + m[i][2] * p.z as f64 + m[i][3]).collect();
        let (u, v) = (k[0][0] * c[0] / c[2] + k[0][2], k[1][1] * c[1] / c[2] + k[1][2]);
        assert!((u - after.x as f64 * w as f64).abs() < 1e-3 && (v - after.y as f64 * h as f64).abs() < 1e-3);
    }

    #[test]
    fn a_principal_point_offset_moves_the_image_the_other_way_as_in_mitsuba() {
        let xml = |extra: &str| {
            format!(
                r#"<scene version="3.0.0"><sensor type="perspective"><float name="fov" value="40"/>{extra}
                    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
                    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/></film>
                </sensor></scene>"#
            )
        };
        let camera = |extra: &str| {
            let path = std::path::Path::new("/virtual/scene.xml");
            crate::scene::load_string(&xml(extra), path, &Default::default()).map(|s| s.camera)
        };
        let centre = camera("").unwrap().project(Vec3::ZERO).unwrap();
        assert!((centre - Vec2::splat(0.5)).length() < 1e-6);
        let shifted = camera(
            r#"<float name="principal_point_offset_x" value="0.1"/><float name="principal_point_offset_y" value="0.1"/>"#,
        )
        .unwrap();
        assert_eq!(shifted.shift, Vec2::new(-0.1, -0.1));
        // Left by 0.1 of the width (6.4 pixels of 64) and up by 0.1 of the height, as Mitsuba
        // moved its sphere (see the module's notes).
        let moved = shifted.project(Vec3::ZERO).unwrap();
        assert!((moved - Vec2::new(0.4, 0.4)).length() < 1e-6, "{moved}");
        let err = camera(r#"<float name="principal_point_offset_x" value="inf"/>"#).unwrap_err().to_string();
        assert!(err.contains("scene.xml:1") && err.contains("not a finite number"), "{err}");
    }

    #[test]
    fn fov_axes_agree_with_their_definitions() {
        let (w, h) = (400, 200);
        let x = Perspective::new(Mat4::IDENTITY, 60.0, "x", w, h, 0.01, 1e4);
        assert!((x.tan_half_x - 30f32.to_radians().tan()).abs() < 1e-6);
        let y = Perspective::new(Mat4::IDENTITY, 60.0, "y", w, h, 0.01, 1e4);
        assert!((y.tan_half_y - 30f32.to_radians().tan()).abs() < 1e-6);
        let d = Perspective::new(Mat4::IDENTITY, 60.0, "diagonal", w, h, 0.01, 1e4);
        let diag = (d.tan_half_x.powi(2) + d.tan_half_y.powi(2)).sqrt();
        assert!((diag - 30f32.to_radians().tan()).abs() < 1e-6);
        let s = Perspective::new(Mat4::IDENTITY, 60.0, "smaller", w, h, 0.01, 1e4);
        assert_eq!(s, y);
        let l = Perspective::new(Mat4::IDENTITY, 60.0, "larger", w, h, 0.01, 1e4);
        assert_eq!(l, x);
    }

    #[test]
    fn centre_ray_looks_down_z_and_projection_inverts() {
        let c = Perspective::new(Mat4::IDENTITY, 45.0, "x", 64, 48, 0.01, 1e4);
        let r = c.ray(Vec2::splat(0.5));
        assert!((r.dir - Vec3::Z).length() < 1e-6);
        let s = Vec2::new(0.2, 0.7);
        let r = c.ray(s);
        let p = r.origin + r.dir * 3.0;
        assert!((c.project(p).unwrap() - s).length() < 1e-5);
        // Top-left of the image is +X, +Y in camera space.
        let tl = c.ray(Vec2::ZERO).dir;
        assert!(tl.x > 0.0 && tl.y > 0.0);
    }
}
