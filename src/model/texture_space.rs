//! The texture space of DynaDog+T: the coats of [`super::build::coat`] baked into the shared UV atlas,
//! a PCA over them, and new coats T' = clamp(E beta_tex + mean, 0, 1) exactly as the paper
//! forms them (E's columns are the components scaled by their standard deviations, so
//! beta_tex ~ N(0, 1) spreads like the library).
//!
//! Stored compactly: the mean as 16-bit and each component as 8-bit texels with one scale per
//! component (a component's largest magnitude maps to 127), about 1 byte per texel channel per
//! component. Everything downstream (sampling, the model files, the tests) uses the stored,
//! quantised space, so what is written is what is used.

use super::pca::Pca;
use super::tensor_file::{Data, TensorFile};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::path::Path;

/// Side of the UV atlas in texels.
pub const ATLAS_SIZE: usize = 512;

/// A quantised texture PCA.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureSpace {
    /// Atlas side in texels.
    pub size: usize,
    /// Mean texture, sRGB in \[0, 1\] scaled to 0..65535, row-major RGB.
    pub mean: Vec<u16>,
    /// Components as signed bytes offset by 128: value = (q - 128) / 127 * scale.
    pub components: Vec<Vec<u8>>,
    /// Per component: the magnitude that byte 127 stands for.
    pub scales: Vec<f32>,
    /// Per component: standard deviation of the library's coats along it.
    pub stddev: Vec<f32>,
    /// Per component: fraction of the library's variance.
    pub explained: Vec<f32>,
    /// The coats the space was fitted to, and each one's coefficients.
    pub coats: Vec<(String, Vec<f32>)>,
}

impl TextureSpace {
    /// Fits the space to baked coats: `names[i]`'s flat sRGB atlas of `size^2` texels is
    /// `baked[i]`.
    pub fn fit(names: &[&str], baked: &[Vec<f32>], size: usize) -> Self {
        let pca = Pca::fit(baked, baked.len());
        let mean = pca.mean.iter().map(|&m| (m.clamp(0.0, 1.0) * 65535.0).round() as u16).collect();
        let mut components = Vec::new();
        let mut scales = Vec::new();
        for u in &pca.components {
            let scale = u.iter().fold(0.0f32, |a, x| a.max(x.abs())).max(1e-12);
            components.push(u.iter().map(|&x| ((x / scale * 127.0).round() + 128.0).clamp(1.0, 255.0) as u8).collect());
            scales.push(scale);
        }
        let mut space = Self {
            size,
            mean,
            components,
            scales,
            stddev: pca.stddev.clone(),
            explained: pca.explained.clone(),
            coats: Vec::new(),
        };
        // Each coat's coefficients in the quantised space, so that synthesising them gives the
        // closest stored texture.
        space.coats = names.iter().zip(baked).map(|(name, t)| (name.to_string(), space.project(t))).collect();
        space
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.components.len()
    }

    /// True when the space has no components.
    pub fn is_empty(&self) -> bool {
        self.components.is_empty()
    }

    /// Coefficients (in standard deviations) of a flat sRGB atlas.
    pub fn project(&self, texels: &[f32]) -> Vec<f32> {
        (0..self.len())
            .map(|k| {
                let w = self.scales[k] / 127.0;
                let dot: f64 = self.components[k]
                    .iter()
                    .zip(texels.iter().zip(&self.mean))
                    .map(|(&q, (&x, &m))| (q as f64 - 128.0) * w as f64 * (x as f64 - m as f64 / 65535.0))
                    .sum();
                let norm2: f64 = self.components[k].iter().map(|&q| ((q as f64 - 128.0) * w as f64).powi(2)).sum();
                (dot / norm2.max(1e-30) / self.stddev[k] as f64) as f32
            })
            .collect()
    }

    /// T' = clamp(E beta + mean, 0, 1) as 8-bit sRGB texels (row-major RGB), for
    /// coefficients in standard deviations (missing ones zero).
    pub fn synthesize(&self, beta: &[f32]) -> Vec<u8> {
        let weights: Vec<f32> = (0..self.len())
            .map(|k| beta.get(k).copied().unwrap_or(0.0) * self.stddev[k] * self.scales[k] / 127.0)
            .collect();
        let mut out = vec![0u8; self.mean.len()];
        const CHUNK: usize = 4096;
        out.par_chunks_mut(CHUNK).enumerate().for_each(|(c, dst)| {
            let start = c * CHUNK;
            let mut acc = [0.0f32; CHUNK];
            let acc = &mut acc[..dst.len()];
            for (a, &m) in acc.iter_mut().zip(&self.mean[start..]) {
                *a = m as f32 * (1.0 / 65535.0);
            }
            for (k, &w) in weights.iter().enumerate() {
                if w == 0.0 {
                    continue;
                }
                for (a, &q) in acc.iter_mut().zip(&self.components[k][start..]) {
                    *a += w * (q as f32 - 128.0);
                }
            }
            for (d, &a) in dst.iter_mut().zip(acc.iter()) {
                *d = (a.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
            }
        });
        out
    }

    /// Stores the space in `file` under `texture.*` names.
    pub fn store(&self, file: &mut TensorFile) {
        let (n, s) = (self.len(), self.size);
        file.insert("texture.mean", vec![s, s, 3], Data::U16(self.mean.clone()));
        file.insert("texture.components", vec![n, s, s, 3], Data::U8(self.components.concat()));
        file.insert("texture.scales", vec![n], Data::F32(self.scales.clone()));
        file.insert("texture.stddev", vec![n], Data::F32(self.stddev.clone()));
        file.insert("texture.explained", vec![n], Data::F32(self.explained.clone()));
        let betas: Vec<f32> = self.coats.iter().flat_map(|(_, b)| b.clone()).collect();
        file.insert("texture.coat_coefficients", vec![self.coats.len(), n], Data::F32(betas));
        file.metadata["coats"] = serde_json::json!(self.coats.iter().map(|(c, _)| c).collect::<Vec<_>>());
    }

    /// Reads the space stored by [`TextureSpace::store`].
    pub fn load(file: &TensorFile, path: &Path) -> Result<Self> {
        let mean = file.u16s("texture.mean", &[0, 0, 3], path)?.to_vec();
        let size = file.tensors["texture.mean"].shape[0];
        let n = file.f32s("texture.scales", &[0], path)?.len();
        let texels = size * size * 3;
        let comps = file.u8s("texture.components", &[n, size, size, 3], path)?;
        let components = comps.chunks(texels).map(<[u8]>::to_vec).collect();
        let names: Vec<String> = file.metadata["coats"]
            .as_array()
            .map(|a| a.iter().filter_map(|v| v.as_str().map(String::from)).collect())
            .unwrap_or_default();
        let betas = file.f32s("texture.coat_coefficients", &[names.len(), n], path)?;
        if names.is_empty() && n > 0 {
            return Err(Error::file(path, "the texture space lists no coats"));
        }
        Ok(Self {
            size,
            mean,
            components,
            scales: file.f32s("texture.scales", &[n], path)?.to_vec(),
            stddev: file.f32s("texture.stddev", &[n], path)?.to_vec(),
            explained: file.f32s("texture.explained", &[n], path)?.to_vec(),
            coats: names.into_iter().zip(betas.chunks(n.max(1)).map(<[f32]>::to_vec)).collect(),
        })
    }

    /// The coefficients of the library coat called `name`.
    pub fn coat(&self, name: &str) -> Option<&[f32]> {
        self.coats.iter().find(|(c, _)| c == name).map(|(_, b)| b.as_slice())
    }
}
