//! glTF materials onto the renderer's BSDFs: metallic-roughness ([`MetalRough`]) with base
//! colour (sRGB-decoded texture times factor), metallic and roughness (linear texture times
//! factors), KHR_materials_specular's weight, doubleSided ([`TwoSided`]), emission
//! (emissiveFactor times KHR_materials_emissive_strength times emissiveTexture) for area
//! lights, alpha, and the normal texture (applied by the mesh, [`crate::shape::normal_map`]).

use super::document::Document;
use crate::bsdf::Bsdf;
use crate::bsdf::metal_rough::MetalRough;
use crate::bsdf::twosided::TwoSided;
use crate::error::Result;
use crate::math::Rgb;
use crate::shape::alpha::{AlphaMask, AlphaMode};
use crate::texture::bitmap::{Bitmap, FilterType, UvTransform, WrapMode};
use crate::texture::image::{RgbImage, decode_alpha, decode_rgb};
use crate::texture::{Constant, Texture};
use glam::{Mat4, Vec2};
use std::collections::HashMap;
use std::sync::Arc;

/// A material ready for the renderer.
#[derive(Clone, Debug)]
pub struct Material {
    /// The surface's BSDF.
    pub bsdf: Arc<dyn Bsdf>,
    /// Emitted radiance (zero: not an emitter), times `emission_texture` where there is one.
    pub emission: Rgb,
    /// The emissive texture (sRGB-decoded).
    pub emission_texture: Option<Arc<dyn Texture>>,
    /// Tangent-space normal map (linear texture) and its scale.
    pub normal: Option<(Arc<dyn Texture>, f32)>,
    /// Alpha testing (MASK, BLEND), `None` when opaque.
    pub alpha: Option<Arc<AlphaMask>>,
    /// Things the renderer does not reproduce, for a warning.
    pub ignored: Vec<&'static str>,
}

/// Which numbers of an image a texture reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Channels {
    /// Colour, sRGB-decoded.
    Colour,
    /// Data stored linearly (metallic, roughness, normals).
    Data,
    /// The alpha channel (1 where the image has none), in every channel.
    Alpha,
}

/// A texture multiplied by a constant colour.
#[derive(Debug)]
struct Scaled {
    texture: Arc<dyn Texture>,
    factor: Rgb,
}

impl Texture for Scaled {
    fn eval(&self, uv: Vec2) -> Rgb {
        self.texture.eval(uv) * self.factor
    }
    fn mean(&self) -> Rgb {
        self.texture.mean() * self.factor
    }
}

/// Builds materials, decoding each image once.
pub struct MaterialCache<'d> {
    doc: &'d Document,
    images: HashMap<(usize, Channels), Arc<RgbImage>>,
    built: HashMap<Option<usize>, Material>,
}

impl<'d> MaterialCache<'d> {
    /// An empty cache over `doc`.
    pub fn new(doc: &'d Document) -> Self {
        Self { doc, images: HashMap::new(), built: HashMap::new() }
    }

    /// Material `index` (`None`: the specification's default material, white, metallic 1,
    /// roughness 1).
    pub fn get(&mut self, index: Option<usize>) -> Result<Material> {
        if let Some(m) = self.built.get(&index) {
            return Ok(m.clone());
        }
        let m = match index {
            Some(i) => {
                let mat = self
                    .doc
                    .doc
                    .materials()
                    .nth(i)
                    .ok_or_else(|| self.doc.error(format!("material {i} does not exist")))?;
                self.build(&mat)?
            }
            None => Material {
                bsdf: Arc::new(MetalRough {
                    base_colour: Arc::new(Constant(Rgb::ONE)),
                    metal_rough: None,
                    metallic: 1.0,
                    roughness: 1.0,
                    specular: 1.0,
                }),
                emission: Rgb::ZERO,
                emission_texture: None,
                normal: None,
                alpha: None,
                ignored: Vec::new(),
            },
        };
        self.built.insert(index, m.clone());
        Ok(m)
    }

    fn build(&mut self, mat: &gltf::Material) -> Result<Material> {
        let what = format!("material {}", mat.index().unwrap_or(0));
        let pbr = mat.pbr_metallic_roughness();
        let bc = pbr.base_color_factor();
        let base_factor = Rgb::new(bc[0], bc[1], bc[2]);
        let mut ignored = Vec::new();
        let base_colour: Arc<dyn Texture> = match pbr.base_color_texture() {
            Some(info) => {
                let t = self.texture_info(&info, Channels::Colour, &what, &mut ignored)?;
                Arc::new(Scaled { texture: t, factor: base_factor })
            }
            None => Arc::new(Constant(base_factor)),
        };
        let metal_rough: Option<Arc<dyn Texture>> = match pbr.metallic_roughness_texture() {
            Some(info) => {
                let t = self.texture_info(&info, Channels::Data, &what, &mut ignored)?;
                Some(Arc::new(Scaled {
                    texture: t,
                    factor: Rgb::new(1.0, pbr.roughness_factor(), pbr.metallic_factor()),
                }))
            }
            None => None,
        };
        let specular = mat.specular().map_or(1.0, |s| {
            if s.specular_texture().is_some() || s.specular_color_texture().is_some() {
                ignored.push("specular textures");
            }
            s.specular_factor()
        });
        let numbers =
            [base_factor.x, base_factor.y, base_factor.z, pbr.metallic_factor(), pbr.roughness_factor(), specular];
        if numbers.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(self.doc.error(format!("{what}: factors must be finite and non-negative")));
        }
        let front: Arc<dyn Bsdf> = Arc::new(MetalRough {
            base_colour,
            metal_rough,
            metallic: pbr.metallic_factor(),
            roughness: pbr.roughness_factor(),
            specular,
        });
        let bsdf: Arc<dyn Bsdf> =
            if mat.double_sided() { Arc::new(TwoSided::new(front.clone(), front)) } else { front };
        let e = mat.emissive_factor();
        let strength = mat.emissive_strength().unwrap_or(1.0);
        let emission = Rgb::new(e[0], e[1], e[2]) * strength;
        if !emission.is_finite() || emission.min_element() < 0.0 {
            return Err(self.doc.error(format!("{what}: emission must be finite and non-negative")));
        }
        let emission_texture = match mat.emissive_texture() {
            Some(info) if emission.max_element() > 0.0 => {
                Some(self.texture_info(&info, Channels::Colour, &what, &mut ignored)?)
            }
            _ => None,
        };
        let normal = match mat.normal_texture() {
            Some(nt) => {
                let t = self.texture(nt.texture(), nt.tex_coord(), None, Channels::Data, &what, &mut ignored)?;
                Some((t, nt.scale()))
            }
            None => None,
        };
        if mat.occlusion_texture().is_some() {
            // Ambient occlusion is what a path tracer computes; the baked map is not needed.
        }
        let mode = match mat.alpha_mode() {
            gltf::material::AlphaMode::Opaque => None,
            gltf::material::AlphaMode::Mask => Some(AlphaMode::Mask(mat.alpha_cutoff().unwrap_or(0.5))),
            gltf::material::AlphaMode::Blend => Some(AlphaMode::Blend),
        };
        let alpha = match (mode, pbr.base_color_texture()) {
            (None, _) => None,
            (Some(mode), Some(info)) => {
                let t = self.texture_info(&info, Channels::Alpha, &what, &mut ignored)?;
                let alpha: Arc<dyn Texture> = Arc::new(Scaled { texture: t, factor: Rgb::splat(bc[3]) });
                Some(Arc::new(AlphaMask { alpha, mode }))
            }
            // A uniform alpha: a mask either keeps or drops the whole surface.
            (Some(mode), None) => {
                let mask = AlphaMask { alpha: Arc::new(Constant(Rgb::splat(bc[3]))), mode };
                (!mask.present(Vec2::ZERO, 1.0 - f32::EPSILON) || mode == AlphaMode::Blend && bc[3] < 1.0)
                    .then(|| Arc::new(mask))
            }
        };
        Ok(Material { bsdf, emission, emission_texture, normal, alpha, ignored })
    }

    /// A texture reference as a bilinear bitmap with the sampler's wrap modes and
    /// KHR_texture_transform; sRGB-decoded for colours.
    fn texture_info(
        &mut self,
        info: &gltf::texture::Info,
        channels: Channels,
        what: &str,
        ignored: &mut Vec<&'static str>,
    ) -> Result<Arc<dyn Texture>> {
        self.texture(info.texture(), info.tex_coord(), info.texture_transform(), channels, what, ignored)
    }

    /// [`Self::texture_info`] from its parts (normal textures are not `Info`s).
    fn texture(
        &mut self,
        tex: gltf::Texture,
        tex_coord: u32,
        transform: Option<gltf::texture::TextureTransform>,
        channels: Channels,
        what: &str,
        ignored: &mut Vec<&'static str>,
    ) -> Result<Arc<dyn Texture>> {
        if tex_coord != 0 {
            ignored.push("texture coordinate sets other than 0");
        }
        let source = tex.source();
        let key = (source.index(), channels);
        let image = match self.images.get(&key) {
            Some(i) => i.clone(),
            None => {
                let bytes = self.doc.image_bytes(&source)?;
                let name = format!("{what}: image {}", source.index());
                let mut img = match channels {
                    Channels::Alpha => decode_alpha(&bytes, &self.doc.file, &name)?,
                    _ => decode_rgb(&bytes, &self.doc.file, &name)?,
                };
                if channels == Channels::Colour {
                    img.linearize();
                } else {
                    // Data and alpha are stored linearly: take the numbers as they are.
                    img.srgb = false;
                }
                let img = Arc::new(img);
                self.images.insert(key, img.clone());
                img
            }
        };
        let sampler = tex.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => WrapMode::Clamp,
            gltf::texture::WrappingMode::MirroredRepeat => WrapMode::Mirror,
            gltf::texture::WrappingMode::Repeat => WrapMode::Repeat,
        };
        let (ws, wt) = (wrap(sampler.wrap_s()), wrap(sampler.wrap_t()));
        if ws != wt {
            ignored.push("different wrap modes in s and t (s is used)");
        }
        let filter = match sampler.mag_filter() {
            Some(gltf::texture::MagFilter::Nearest) => FilterType::Nearest,
            _ => FilterType::Bilinear,
        };
        let to_uv = match transform {
            Some(t) => {
                // uv' = T * R * S * uv, with the extension's rotation (counter-clockwise in
                // the image, which has v down).
                let (o, r, s) = (t.offset(), t.rotation(), t.scale());
                let (sin, cos) = r.sin_cos();
                let m = Mat4::from_cols_array(&[
                    cos * s[0],
                    -sin * s[0],
                    0.0,
                    0.0,
                    sin * s[1],
                    cos * s[1],
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    1.0,
                    0.0,
                    o[0],
                    o[1],
                    0.0,
                    1.0,
                ]);
                UvTransform::from_mat4(m)
            }
            None => UvTransform::IDENTITY,
        };
        Ok(Arc::new(Bitmap::new(image, filter, ws, to_uv)))
    }
}
