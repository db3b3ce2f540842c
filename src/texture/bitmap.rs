//! `bitmap`: an image texture, looked up as Mitsuba 3's bitmap plugin does.
//!
//! XML parameters:
//! - `filename` (string, required): PNG, JPEG, OpenEXR or Radiance HDR, relative to the file
//!   that declares it.
//! - `filter_type` (string): `bilinear` (default) or `nearest`.
//! - `wrap_mode` (string): `repeat` (default), `mirror` or `clamp`.
//! - `raw` (boolean, default false): keep stored values; otherwise sRGB-encoded (8/16-bit)
//!   images are linearised.
//! - `to_uv` (transform, default identity): applied to (u, v) before the lookup; of a 4x4
//!   matrix only the upper-left 2x2 block and the x/y translation are used (Mitsuba's
//!   `Transform4f::extract`).
//!
//! Texel (i, j) has its centre at ((i + 0.5) / width, (j + 0.5) / height), and v = 0 is the
//! top row of the file. Bilinear lookups interpolate the four texels around
//! (u width - 0.5, v height - 0.5); wrapping applies to texel indices.

use super::image::{RgbImage, load_rgb};
use super::interface::Texture;
use crate::error::Result;
use crate::math::Rgb;
use crate::math::rounding::floor;
use crate::params::LoadContext;
use crate::params::props::Props;
use glam::{Mat4, Vec2};
use std::path::PathBuf;
use std::sync::Arc;

/// How lookups between texel centres are filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterType {
    /// The texel the point falls in.
    Nearest,
    /// Bilinear interpolation of the four nearest texel centres.
    Bilinear,
}

/// How texel indices outside the image are mapped back into it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMode {
    /// Tile the image.
    Repeat,
    /// Tile with every other copy mirrored (edge texels repeat at the seams).
    Mirror,
    /// Repeat the edge texels.
    Clamp,
}

impl WrapMode {
    /// Maps texel index `i` into `0..n`.
    #[inline]
    pub fn apply(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        // Every mode keeps an index inside the image, the common case: it skips the 64-bit
        // divisions of the remainders (tens of cycles each, four texels a lookup).
        if (0..n).contains(&i) {
            return i as usize;
        }
        // One period out, as bilinear lookups at an edge and tiled uvs mostly are: an add or
        // a subtract instead of the division.
        let j = match self {
            WrapMode::Repeat if (-n..2 * n).contains(&i) => i - n * i.signum(),
            WrapMode::Repeat => i.rem_euclid(n),
            WrapMode::Clamp => i.clamp(0, n - 1),
            WrapMode::Mirror if (-n..0).contains(&i) => -1 - i,
            WrapMode::Mirror if (n..2 * n).contains(&i) => 2 * n - 1 - i,
            WrapMode::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m < n { m } else { 2 * n - 1 - m }
            }
        };
        j as usize
    }
}

/// An affine map of texture coordinates, (u, v) -> A (u, v) + t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Rows of the 2x3 matrix `[A | t]`.
    pub rows: [[f32; 3]; 2],
}

impl UvTransform {
    /// The identity.
    pub const IDENTITY: Self = Self { rows: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] };

    /// Reads the `to_uv` transform: the upper-left 2x2 block of the 4x4 matrix with its x/y
    /// translation, as Mitsuba reduces a 4x4 to the 3x3 it applies to (u, v).
    pub fn from_props(props: &Props) -> Result<Self> {
        let Some(m) = props.transform_opt("to_uv")? else {
            return Ok(Self::IDENTITY);
        };
        let t = Self::from_mat4(m);
        if !t.rows.iter().flatten().all(|v| v.is_finite()) {
            return Err(props.error("\"to_uv\" is not finite"));
        }
        Ok(t)
    }

    /// From a matrix as the scene parser stores transforms.
    pub fn from_mat4(m: Mat4) -> Self {
        let e = |r: usize, c: usize| m.col(c)[r];
        Self { rows: [[e(0, 0), e(0, 1), e(0, 3)], [e(1, 0), e(1, 1), e(1, 3)]] }
    }

    /// Applies the map.
    #[inline]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b] = self.rows;
        Vec2::new(a[0] * uv.x + a[1] * uv.y + a[2], b[0] * uv.x + b[1] * uv.y + b[2])
    }
}

/// The `bitmap` texture.
#[derive(Debug)]
pub struct Bitmap {
    /// Pixel values as looked up (linear unless `raw`), shared between textures of one file.
    image: Arc<RgbImage>,
    filter: FilterType,
    wrap: WrapMode,
    to_uv: UvTransform,
    mean: Rgb,
}

impl Bitmap {
    /// Reads the plugin's parameters and loads the image (once per file and `raw` setting
    /// per scene).
    pub fn from_props(props: &Props, ctx: &mut LoadContext) -> Result<Self> {
        let (path, _loc) = props.path("filename")?.ok_or_else(|| props.error("missing \"filename\""))?;
        let filter = match props.string("filter_type", "bilinear")?.as_str() {
            "bilinear" => FilterType::Bilinear,
            "nearest" => FilterType::Nearest,
            other => {
                return Err(
                    props.error(format!("invalid filter_type \"{other}\", must be \"bilinear\" or \"nearest\""))
                );
            }
        };
        let wrap = match props.string("wrap_mode", "repeat")?.as_str() {
            "repeat" => WrapMode::Repeat,
            "mirror" => WrapMode::Mirror,
            "clamp" => WrapMode::Clamp,
            other => {
                return Err(
                    props.error(format!("invalid wrap_mode \"{other}\", must be \"repeat\", \"mirror\" or \"clamp\""))
                );
            }
        };
        let raw = props.bool("raw", false)?;
        let to_uv = UvTransform::from_props(props)?;
        let key = (path.clone(), raw);
        let image = match ctx.get::<(PathBuf, bool), Arc<RgbImage>>(&key) {
            Some(img) => img,
            None => {
                let mut img = load_rgb(&path)?;
                if !raw {
                    img.linearize();
                }
                let img = Arc::new(img);
                ctx.insert(key, img.clone());
                img
            }
        };
        Ok(Self::new(image, filter, wrap, to_uv))
    }

    /// A texture over an already decoded image (values used as stored).
    pub fn new(image: Arc<RgbImage>, filter: FilterType, wrap: WrapMode, to_uv: UvTransform) -> Self {
        let sum =
            image.pixels.iter().fold([0.0f64; 3], |s, p| [s[0] + p.x as f64, s[1] + p.y as f64, s[2] + p.z as f64]);
        let n = image.pixels.len().max(1) as f64;
        let mean = Rgb::new((sum[0] / n) as f32, (sum[1] / n) as f32, (sum[2] / n) as f32);
        Self { image, filter, wrap, to_uv, mean }
    }

    #[inline]
    fn texel(&self, x: i64, y: i64) -> Rgb {
        self.image.at(self.wrap.apply(x, self.image.width), self.wrap.apply(y, self.image.height))
    }
}

/// Floor to an integer texel index. Absurd coordinates are clamped so that index arithmetic
/// cannot overflow; NaN becomes 0.
#[inline]
fn floor_index(v: f32) -> i64 {
    floor(v).clamp(-1e15, 1e15) as i64
}

impl Texture for Bitmap {
    fn eval(&self, uv: Vec2) -> Rgb {
        let uv = self.to_uv.apply(uv);
        let (w, h) = (self.image.width as f32, self.image.height as f32);
        match self.filter {
            FilterType::Nearest => self.texel(floor_index(uv.x * w), floor_index(uv.y * h)),
            FilterType::Bilinear => {
                let p = Vec2::new(uv.x * w - 0.5, uv.y * h - 0.5);
                let (x, y) = (floor_index(p.x), floor_index(p.y));
                let (fx, fy) = (p.x - floor(p.x), p.y - floor(p.y));
                // Each column and row wrapped once, not once per texel.
                let (x0, x1) = (self.wrap.apply(x, self.image.width), self.wrap.apply(x + 1, self.image.width));
                let (y0, y1) = (self.wrap.apply(y, self.image.height), self.wrap.apply(y + 1, self.image.height));
                let at = |x, y| self.image.at(x, y);
                let top = at(x0, y0) * (1.0 - fx) + at(x1, y0) * fx;
                let bottom = at(x0, y1) * (1.0 - fx) + at(x1, y1) * fx;
                top * (1.0 - fy) + bottom * fy
            }
        }
    }

    fn mean(&self) -> Rgb {
        self.mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::node::{Node, Property, Value};
    use std::path::PathBuf;

    /// A 3x2 image: row 0 (top) is red, green, blue; row 1 is black, white, grey.
    fn tiny() -> Arc<RgbImage> {
        let pixels = vec![
            Rgb::new(1.0, 0.0, 0.0),
            Rgb::new(0.0, 1.0, 0.0),
            Rgb::new(0.0, 0.0, 1.0),
            Rgb::ZERO,
            Rgb::ONE,
            Rgb::splat(0.5),
        ];
        Arc::new(RgbImage { width: 3, height: 2, pixels, srgb: false })
    }

    fn near(a: Rgb, b: Rgb) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn nearest_lookup_finds_texels_with_v_down_from_the_top() {
        let t = Bitmap::new(tiny(), FilterType::Nearest, WrapMode::Repeat, UvTransform::IDENTITY);
        assert_eq!(t.eval(Vec2::new(0.1, 0.1)), Rgb::new(1.0, 0.0, 0.0));
        assert_eq!(t.eval(Vec2::new(0.5, 0.2)), Rgb::new(0.0, 1.0, 0.0));
        assert_eq!(t.eval(Vec2::new(0.9, 0.9)), Rgb::splat(0.5));
        assert_eq!(t.eval(Vec2::new(0.4, 0.6)), Rgb::ONE);
        // Repeat: one period on.
        assert_eq!(t.eval(Vec2::new(1.1, -0.9)), Rgb::new(1.0, 0.0, 0.0));
        assert!(near(t.mean(), Rgb::new(2.5, 2.5, 2.5) / 6.0));
    }

    #[test]
    fn bilinear_interpolates_between_texel_centres() {
        let t = Bitmap::new(tiny(), FilterType::Bilinear, WrapMode::Clamp, UvTransform::IDENTITY);
        // At a texel centre: the texel.
        assert!(near(t.eval(Vec2::new(0.5 / 3.0, 0.25)), Rgb::new(1.0, 0.0, 0.0)));
        // Half-way between the centres of (0,0) and (1,0).
        assert!(near(t.eval(Vec2::new(1.0 / 3.0, 0.25)), Rgb::new(0.5, 0.5, 0.0)));
        // Centre of the four texels (0,0) (1,0) (0,1) (1,1).
        assert!(near(t.eval(Vec2::new(1.0 / 3.0, 0.5)), Rgb::new(0.5, 0.5, 0.25)));
        // Clamp: beyond the left edge stays the edge texel's value.
        assert!(near(t.eval(Vec2::new(-0.5, 0.25)), Rgb::new(1.0, 0.0, 0.0)));
    }

    #[test]
    fn wrap_modes_map_indices_like_mitsuba() {
        let n = 3;
        let repeat: Vec<usize> = (-4..7).map(|i| WrapMode::Repeat.apply(i, n)).collect();
        assert_eq!(repeat, [2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0]);
        let clamp: Vec<usize> = (-4..7).map(|i| WrapMode::Clamp.apply(i, n)).collect();
        assert_eq!(clamp, [0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2]);
        // Mirror repeats the edge texel at each seam: ... 1 0 | 0 1 2 | 2 1 0 | 0 ...
        let mirror: Vec<usize> = (-4..7).map(|i| WrapMode::Mirror.apply(i, n)).collect();
        assert_eq!(mirror, [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0]);
        // Bilinear with repeat blends the last and first columns across the seam.
        let t = Bitmap::new(tiny(), FilterType::Bilinear, WrapMode::Repeat, UvTransform::IDENTITY);
        assert!(near(t.eval(Vec2::new(0.0, 0.25)), Rgb::new(0.5, 0.0, 0.5)));
        let m = Bitmap::new(tiny(), FilterType::Bilinear, WrapMode::Mirror, UvTransform::IDENTITY);
        assert!(near(m.eval(Vec2::new(0.0, 0.25)), Rgb::new(1.0, 0.0, 0.0)));
        assert!(near(m.eval(Vec2::new(1.0 + 0.5 / 3.0, 0.25)), Rgb::new(0.0, 0.0, 1.0)));
    }

    #[test]
    fn wrap_shortcuts_agree_with_the_remainders() {
        for n in 1..6usize {
            let m = n as i64;
            for i in -4 * m..5 * m {
                let mirror = i.rem_euclid(2 * m);
                let mirror = if mirror < m { mirror } else { 2 * m - 1 - mirror };
                assert_eq!(WrapMode::Repeat.apply(i, n) as i64, i.rem_euclid(m), "repeat {i} of {n}");
                assert_eq!(WrapMode::Mirror.apply(i, n) as i64, mirror, "mirror {i} of {n}");
            }
        }
    }

    #[test]
    fn to_uv_uses_the_2x2_block_and_translation() {
        let m = Mat4::from_cols_array_2d(&[
            [2.0, 0.0, 0.0, 0.0],
            [0.0, 3.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.25, 0.5, 0.0, 1.0],
        ]);
        let t = UvTransform::from_mat4(m);
        assert_eq!(t.apply(Vec2::new(1.0, 1.0)), Vec2::new(2.25, 3.5));
    }

    fn loc() -> crate::error::Location {
        crate::error::Location::new(Arc::new(PathBuf::from("scene.xml")), 3)
    }

    fn bitmap_node(dir: &std::path::Path, file: &str, extra: Vec<Property>) -> Arc<Node> {
        let mut n = Node::new("texture", "bitmap", loc());
        n.props.push(Property {
            name: "filename".into(),
            value: Value::String(dir.join(file).to_string_lossy().into_owned()),
            loc: loc(),
        });
        n.props.extend(extra);
        Arc::new(n)
    }

    fn string(name: &str, v: &str) -> Property {
        Property { name: name.into(), value: Value::String(v.into()), loc: loc() }
    }

    #[test]
    fn loads_png_linearised_and_exr_as_is_and_shares_images() {
        let dir = std::env::temp_dir().join(format!("dynadog-bitmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // 2x2 PNG: top row (188, 0, 0) (0, 255, 0); bottom row black, white.
        let mut png = image::RgbImage::new(2, 2);
        png.put_pixel(0, 0, image::Rgb([188, 0, 0]));
        png.put_pixel(1, 0, image::Rgb([0, 255, 0]));
        png.put_pixel(1, 1, image::Rgb([255, 255, 255]));
        png.save(dir.join("t.png")).unwrap();
        let mut exr = image::Rgb32FImage::new(2, 1);
        exr.put_pixel(0, 0, image::Rgb([2.5, 0.25, 0.0]));
        exr.put_pixel(1, 0, image::Rgb([0.0, 0.0, 1.0]));
        exr.save(dir.join("t.exr")).unwrap();

        // Nodes stay alive while the context caches by their addresses, as in a loader.
        let mut ctx = LoadContext::default();
        let nearest = || string("filter_type", "nearest");
        let raw_flag = || Property { name: "raw".into(), value: Value::Boolean(true), loc: loc() };
        let nodes = [
            bitmap_node(&dir, "t.png", vec![nearest()]),
            bitmap_node(&dir, "t.png", vec![nearest(), raw_flag()]),
            bitmap_node(&dir, "t.png", vec![]),
            bitmap_node(&dir, "t.exr", vec![nearest()]),
        ];
        let [lin, raw, again, hdr] = nodes.each_ref().map(|n| crate::texture::from_node(n, &mut ctx).unwrap());
        let expect = crate::math::spectrum::srgb_to_linear(188.0 / 255.0);
        assert!((lin.eval(Vec2::new(0.25, 0.25)).x - expect).abs() < 1e-5);
        assert_eq!(lin.eval(Vec2::new(0.75, 0.75)), Rgb::ONE);
        assert!((raw.eval(Vec2::new(0.25, 0.25)).x - 188.0 / 255.0).abs() < 1e-5);
        // The third texture on the PNG reuses the decoded, linearised image.
        assert!(near(again.mean(), lin.mean()));
        assert_eq!(ctx.count::<(PathBuf, bool), Arc<RgbImage>>(), 3);
        assert!(near(hdr.eval(Vec2::new(0.2, 0.5)), Rgb::new(2.5, 0.25, 0.0)));

        let missing = bitmap_node(&dir, "nope.png", vec![]);
        let err = crate::texture::from_node(&missing, &mut ctx).unwrap_err();
        assert!(err.to_string().contains("nope.png"), "{err}");
        let bad = bitmap_node(&dir, "t.png", vec![string("wrap_mode", "wrap")]);
        let err = crate::texture::from_node(&bad, &mut ctx).unwrap_err();
        assert!(err.to_string().contains("wrap_mode"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    type Lookup = (&'static str, &'static str, bool, bool, [f32; 2], [f32; 3]);

    /// Lookups computed with Mitsuba 3.9.1 (`scalar_rgb`, `bitmap` plugin) on the 3x2 PNG
    /// below: (filter, wrap, raw, to_uv = translate(0.25, 0.5) * scale(2, 3), uv, value).
    #[rustfmt::skip]
    const MITSUBA: &[Lookup] = &[
        ("nearest", "repeat", false, true, [0.0, 0.25], [1.0, 0.0, 0.0]),
        ("nearest", "repeat", false, true, [0.33333334, 0.5], [0.0, 0.0, 1.0]),
        ("nearest", "repeat", false, true, [-0.3, 1.7], [1.0, 1.0, 1.0]),
        ("nearest", "repeat", false, true, [2.51, -3.26], [0.0, 0.0, 0.0]),
        ("nearest", "mirror", false, true, [0.0, 0.25], [0.0, 0.0, 0.0]),
        ("nearest", "mirror", false, true, [0.33333334, 0.5], [0.0, 0.0, 1.0]),
        ("nearest", "mirror", false, true, [-0.3, 1.7], [0.0, 1.0, 0.0]),
        ("nearest", "mirror", false, true, [2.51, -3.26], [0.21586041, 0.05126944, 0.01444387]),
        ("nearest", "clamp", false, true, [0.0, 0.25], [0.0, 0.0, 0.0]),
        ("nearest", "clamp", false, true, [0.33333334, 0.5], [0.21586041, 0.05126944, 0.01444387]),
        ("nearest", "clamp", false, true, [-0.3, 1.7], [0.0, 0.0, 0.0]),
        ("nearest", "clamp", false, true, [2.51, -3.26], [0.0, 0.0, 1.0]),
        ("bilinear", "repeat", false, false, [0.0, 0.25], [0.5, 0.0, 0.5]),
        ("bilinear", "repeat", false, false, [0.33333334, 0.5], [0.5, 0.5, 0.25]),
        ("bilinear", "repeat", false, false, [-0.3, 1.7], [0.47656474, 0.4276856, 0.42779976]),
        ("bilinear", "repeat", false, false, [2.51, -3.26], [0.9569465, 0.97150755, 0.9516249]),
        ("bilinear", "repeat", false, true, [0.0, 0.25], [0.75, 0.25, 0.0]),
        ("bilinear", "repeat", false, true, [0.33333334, 0.5], [0.20594765, 0.01922604, 0.38041645]),
        ("bilinear", "repeat", false, true, [-0.3, 1.7], [0.45299655, 0.56614995, 0.5245499]),
        ("bilinear", "repeat", false, true, [2.51, -3.26], [0.33279932, 0.30999947, 0.29139966]),
        ("bilinear", "repeat", true, false, [0.0, 0.25], [0.5, 0.0, 0.5]),
        ("bilinear", "repeat", true, false, [0.33333334, 0.5], [0.5, 0.5, 0.25]),
        ("bilinear", "repeat", true, false, [-0.3, 1.7], [0.63105893, 0.5355295, 0.48776478]),
        ("bilinear", "repeat", true, false, [2.51, -3.26], [0.9653578, 0.977379, 0.95488966]),
        ("bilinear", "mirror", false, false, [0.0, 0.25], [1.0, 0.0, 0.0]),
        ("bilinear", "mirror", false, false, [0.33333334, 0.5], [0.5, 0.5, 0.25]),
        ("bilinear", "mirror", false, false, [-0.3, 1.7], [0.5799999, 0.4000001, 0.039999973]),
        ("bilinear", "mirror", false, false, [2.51, -3.26], [0.9569465, 0.97150755, 0.9516249]),
        ("bilinear", "mirror", false, true, [0.0, 0.25], [0.25, 0.25, 0.25]),
        ("bilinear", "mirror", false, true, [0.33333334, 0.5], [0.0, 0.0, 1.0]),
        ("bilinear", "mirror", false, true, [-0.3, 1.7], [0.4799999, 0.5500001, 0.1649996]),
        ("bilinear", "mirror", false, true, [2.51, -3.26], [0.43140692, 0.34325287, 0.34216762]),
        ("bilinear", "mirror", true, false, [0.0, 0.25], [1.0, 0.0, 0.0]),
        ("bilinear", "mirror", true, false, [0.33333334, 0.5], [0.5, 0.5, 0.25]),
        ("bilinear", "mirror", true, false, [-0.3, 1.7], [0.5799999, 0.4000001, 0.039999973]),
        ("bilinear", "mirror", true, false, [2.51, -3.26], [0.9653578, 0.977379, 0.95488966]),
        ("bilinear", "clamp", false, false, [0.0, 0.25], [1.0, 0.0, 0.0]),
        ("bilinear", "clamp", false, false, [0.33333334, 0.5], [0.5, 0.5, 0.25]),
        ("bilinear", "clamp", false, false, [-0.3, 1.7], [0.0, 0.0, 0.0]),
        ("bilinear", "clamp", false, false, [2.51, -3.26], [0.0, 0.0, 1.0]),
        ("bilinear", "clamp", false, true, [0.0, 0.25], [0.25, 0.25, 0.25]),
        ("bilinear", "clamp", false, true, [0.33333334, 0.5], [0.21586041, 0.05126944, 0.01444387]),
        ("bilinear", "clamp", false, true, [-0.3, 1.7], [0.0, 0.0, 0.0]),
        ("bilinear", "clamp", false, true, [2.51, -3.26], [0.0, 0.0, 1.0]),
        ("bilinear", "clamp", true, false, [0.0, 0.25], [1.0, 0.0, 0.0]),
        ("bilinear", "clamp", true, false, [0.33333334, 0.5], [0.5, 0.5, 0.25]),
        ("bilinear", "clamp", true, false, [-0.3, 1.7], [0.0, 0.0, 0.0]),
        ("bilinear", "clamp", true, false, [2.51, -3.26], [0.0, 0.0, 1.0]),
    ];

    #[test]
    fn lookups_match_mitsuba() {
        let dir = std::env::temp_dir().join(format!("dynadog-bitmap-mi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let px = [[[255u8, 0, 0], [0, 255, 0], [0, 0, 255]], [[0, 0, 0], [255, 255, 255], [128, 64, 32]]];
        let mut png = image::RgbImage::new(3, 2);
        for (y, row) in px.iter().enumerate() {
            for (x, p) in row.iter().enumerate() {
                png.put_pixel(x as u32, y as u32, image::Rgb(*p));
            }
        }
        png.save(dir.join("t.png")).unwrap();
        let to_uv =
            Mat4::from_translation(glam::Vec3::new(0.25, 0.5, 0.0)) * Mat4::from_scale(glam::Vec3::new(2.0, 3.0, 1.0));
        let mut nodes = Vec::new();
        for &(filter, wrap, raw, transformed, uv, value) in MITSUBA {
            let mut extra = vec![
                string("filter_type", filter),
                string("wrap_mode", wrap),
                Property { name: "raw".into(), value: Value::Boolean(raw), loc: loc() },
            ];
            if transformed {
                extra.push(Property { name: "to_uv".into(), value: Value::Transform(to_uv), loc: loc() });
            }
            let n = bitmap_node(&dir, "t.png", extra);
            let t = crate::texture::from_node(&n, &mut LoadContext::default()).unwrap();
            let got = t.eval(Vec2::from(uv));
            assert!(
                near(got, Rgb::from(value)),
                "{filter} {wrap} raw {raw} to_uv {transformed} {uv:?}: {got} vs {value:?}"
            );
            nodes.push(n);
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
