//! The shape space: as DynaDog does, one PCA over stacked vertex and joint positions of the
//! library's dogs (every dog shares the template's topology), so the skeleton follows the
//! shape.
//!
//! Sampling is either free, beta ~ N(0, sigma^2) per component (coefficients in standard
//! deviations of the library), or breed-conditioned: the breed's mean coefficients plus noise
//! with the spread of the breed's own individuals, like SMAL's family clusters. Either way the
//! plausibility guard ([`super::plausibility`]) refuses dogs outside the library's proportions.

use super::pca::Pca;
use super::plausibility::Guard;
use super::tensor_file::{Data, TensorFile};
use crate::error::{Error, Result};
use crate::math::sampling::standard_normal;
use crate::pose::joints::JOINT_COUNT;
use glam::Vec3;
use rand::RngExt;
use std::path::Path;

/// A fitted shape space.
#[derive(Clone, Debug)]
pub struct ShapeSpace {
    /// Vertices of the template's base level.
    pub vertex_count: usize,
    /// The PCA over `[vertices; joints]` (x, y, z each).
    pub pca: Pca,
    /// Breed names.
    pub breeds: Vec<String>,
    /// Per breed: mean coefficients of its dogs.
    pub breed_mean: Vec<Vec<f32>>,
    /// Per breed: per-component standard deviation of its dogs' coefficients.
    pub breed_spread: Vec<Vec<f32>>,
    /// The guard, fitted to the library's skeletons.
    pub guard: Option<Guard>,
}

/// How to draw a dog's shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShapeSampling {
    /// beta ~ N(0, sigma^2) per component.
    Free {
        /// Standard deviation, in the library's standard deviations.
        sigma: f32,
    },
    /// The breed's mean plus noise of `spread` times the breed's own spread.
    Breed {
        /// Index into [`ShapeSpace::breeds`].
        breed: usize,
        /// Scale of the within-breed noise (1 = as varied as the library's individuals).
        spread: f32,
    },
}

/// Flattens a dog's vertices and joints into one vector.
pub fn stack(vertices: &[Vec3], joints: &[Vec3; JOINT_COUNT]) -> Vec<f32> {
    vertices.iter().chain(joints.iter()).flat_map(|p| p.to_array()).collect()
}

impl ShapeSpace {
    /// Fits the space to the library's dogs: `(breed index, vertices, joints)` each.
    pub fn fit(dogs: &[(usize, Vec<Vec3>, [Vec3; JOINT_COUNT])], breeds: Vec<String>, max_components: usize) -> Self {
        let vertex_count = dogs.first().map_or(0, |d| d.1.len());
        let samples: Vec<Vec<f32>> = dogs.iter().map(|(_, v, j)| stack(v, j)).collect();
        let pca = Pca::fit(&samples, max_components);
        let coeffs: Vec<Vec<f32>> = samples.iter().map(|s| pca.project(s)).collect();
        let k = pca.components.len();
        let (mut breed_mean, mut breed_spread) = (Vec::new(), Vec::new());
        for b in 0..breeds.len() {
            let mine: Vec<&Vec<f32>> = dogs.iter().zip(&coeffs).filter(|(d, _)| d.0 == b).map(|(_, c)| c).collect();
            let n = mine.len().max(1) as f32;
            let mean: Vec<f32> = (0..k).map(|i| mine.iter().map(|c| c[i]).sum::<f32>() / n).collect();
            let spread: Vec<f32> = (0..k)
                .map(|i| (mine.iter().map(|c| (c[i] - mean[i]).powi(2)).sum::<f32>() / (n - 1.0).max(1.0)).sqrt())
                .collect();
            breed_mean.push(mean);
            breed_spread.push(spread);
        }
        let skeletons: Vec<[Vec3; JOINT_COUNT]> = dogs.iter().map(|d| d.2).collect();
        Self { vertex_count, pca, breeds, breed_mean, breed_spread, guard: Guard::fit(&skeletons) }
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.pca.components.len()
    }

    /// True when the space has no components.
    pub fn is_empty(&self) -> bool {
        self.pca.components.is_empty()
    }

    /// The dog of coefficients `beta`: its vertices and joints.
    pub fn synthesize(&self, beta: &[f32]) -> (Vec<Vec3>, [Vec3; JOINT_COUNT]) {
        let x = self.pca.synthesize(beta);
        let p: Vec<Vec3> = x.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let mut joints = [Vec3::ZERO; JOINT_COUNT];
        joints.copy_from_slice(&p[self.vertex_count..self.vertex_count + JOINT_COUNT]);
        (p[..self.vertex_count].to_vec(), joints)
    }

    /// Just the joints of coefficients `beta` (cheap: 43 rows of the space).
    pub fn joints(&self, beta: &[f32]) -> [Vec3; JOINT_COUNT] {
        let base = self.vertex_count * 3;
        let mut j = [Vec3::ZERO; JOINT_COUNT];
        for (i, p) in j.iter_mut().enumerate() {
            let mut v = [0.0f32; 3];
            for (a, x) in v.iter_mut().enumerate() {
                let idx = base + 3 * i + a;
                *x = self.pca.mean[idx]
                    + self
                        .pca
                        .components
                        .iter()
                        .zip(&self.pca.stddev)
                        .zip(beta)
                        .map(|((u, s), b)| b * s * u[idx])
                        .sum::<f32>();
            }
            *p = Vec3::from_array(v);
        }
        j
    }

    /// The breed called `name`.
    pub fn breed_index(&self, name: &str) -> Option<usize> {
        self.breeds.iter().position(|b| b == name)
    }

    /// Draws coefficients, redrawing (up to `tries` times) until the guard accepts the dog;
    /// `None` if it never does.
    pub fn sample<R: RngExt>(&self, rng: &mut R, how: ShapeSampling, tries: usize) -> Option<Vec<f32>> {
        for _ in 0..tries.max(1) {
            let beta: Vec<f32> = match how {
                ShapeSampling::Free { sigma } => (0..self.len()).map(|_| sigma * standard_normal(rng)).collect(),
                ShapeSampling::Breed { breed, spread } => (0..self.len())
                    .map(|i| self.breed_mean[breed][i] + spread * self.breed_spread[breed][i] * standard_normal(rng))
                    .collect(),
            };
            let accepted = self.guard.as_ref().is_none_or(|g| g.accepts(&self.joints(&beta)));
            if accepted {
                return Some(beta);
            }
        }
        None
    }

    /// Stores the space in `file` under `shape.*` names.
    pub fn store(&self, file: &mut TensorFile) {
        let (k, d) = (self.len(), self.pca.mean.len());
        file.insert("shape.mean", vec![d / 3, 3], Data::F32(self.pca.mean.clone()));
        file.insert("shape.components", vec![k, d / 3, 3], Data::F32(self.pca.components.concat()));
        file.insert("shape.stddev", vec![k], Data::F32(self.pca.stddev.clone()));
        file.insert("shape.explained", vec![k], Data::F32(self.pca.explained.clone()));
        file.insert("shape.breed_mean", vec![self.breeds.len(), k], Data::F32(self.breed_mean.concat()));
        file.insert("shape.breed_spread", vec![self.breeds.len(), k], Data::F32(self.breed_spread.concat()));
        file.metadata["breeds"] = serde_json::json!(self.breeds);
        file.metadata["shape_vertex_count"] = serde_json::json!(self.vertex_count);
    }

    /// Reads the space stored by [`ShapeSpace::store`]; the guard is refitted to the breed
    /// means and their individuals' spread by the caller ([`ShapeSpace::refit_guard`]).
    pub fn load(file: &TensorFile, path: &Path) -> Result<Self> {
        let vertex_count = file.metadata["shape_vertex_count"]
            .as_u64()
            .ok_or_else(|| Error::file(path, "metadata lacks shape_vertex_count"))? as usize;
        let rows = vertex_count + JOINT_COUNT;
        let mean = file.f32s("shape.mean", &[rows, 3], path)?.to_vec();
        let k = file.f32s("shape.stddev", &[0], path)?.len();
        let comps = file.f32s("shape.components", &[k, rows, 3], path)?;
        let breeds: Vec<String> = file.metadata["breeds"]
            .as_array()
            .map(|a| a.iter().filter_map(|v| v.as_str().map(String::from)).collect())
            .unwrap_or_default();
        let nb = breeds.len();
        let split = |v: &[f32]| v.chunks(k.max(1)).map(<[f32]>::to_vec).collect::<Vec<_>>();
        Ok(Self {
            vertex_count,
            pca: Pca {
                mean,
                components: comps.chunks(rows * 3).map(<[f32]>::to_vec).collect(),
                stddev: file.f32s("shape.stddev", &[k], path)?.to_vec(),
                explained: file.f32s("shape.explained", &[k], path)?.to_vec(),
            },
            breed_mean: split(file.f32s("shape.breed_mean", &[nb, k], path)?),
            breed_spread: split(file.f32s("shape.breed_spread", &[nb, k], path)?),
            breeds,
            guard: None,
        })
    }

    /// Fits the guard to given library skeletons (those the space was built from).
    pub fn refit_guard(&mut self, skeletons: &[[Vec3; JOINT_COUNT]]) {
        self.guard = Guard::fit(skeletons);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::neutral_rest_joints;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// Three "breeds" of stretched neutral skeletons with a few stand-in vertices.
    fn dogs() -> Vec<(usize, Vec<Vec3>, [Vec3; JOINT_COUNT])> {
        let mut out = Vec::new();
        for b in 0..3 {
            for i in 0..8 {
                let leg = 0.8 + 0.2 * b as f32 + 0.02 * i as f32;
                let body = 1.0 + 0.3 * b as f32 + 0.01 * ((i * 5) % 8) as f32;
                let j = neutral_rest_joints().map(|p| {
                    let y = if p.y < 0.3 { p.y * leg } else { p.y - 0.3 + 0.3 * leg };
                    Vec3::new(p.x, y, p.z * body)
                });
                let v = vec![j[0] + Vec3::Y * 0.1, j[2] + Vec3::Y * 0.1, j[19] + Vec3::Z * 0.05];
                out.push((b, v, j));
            }
        }
        out
    }

    #[test]
    fn the_skeleton_follows_the_shape_and_breeds_cluster() {
        let d = dogs();
        let space = ShapeSpace::fit(&d, vec!["a".into(), "b".into(), "c".into()], 10);
        assert!(space.len() >= 2);
        // Every library dog is reproduced from its coefficients, joints included.
        for (_, v, j) in &d {
            let beta = space.pca.project(&stack(v, j));
            let (v2, j2) = space.synthesize(&beta);
            assert!(v.iter().zip(&v2).all(|(a, b)| (*a - *b).length() < 1e-4));
            assert!(j.iter().zip(&j2).all(|(a, b)| (*a - *b).length() < 1e-4));
            assert!(j2.iter().zip(&space.joints(&beta)).all(|(a, b)| (*a - *b).length() < 1e-5));
        }
        // Breed-conditioned draws stay closer to their breed's mean than to the others'.
        let mut rng = Pcg64::seed_from_u64(5);
        for b in 0..3 {
            let beta = space.sample(&mut rng, ShapeSampling::Breed { breed: b, spread: 1.0 }, 50).unwrap();
            let dist = |m: &Vec<f32>| beta.iter().zip(m).map(|(x, y)| (x - y).powi(2)).sum::<f32>();
            let mine = dist(&space.breed_mean[b]);
            assert!(space.breed_mean.iter().all(|m| dist(m) >= mine - 1e-6));
        }
        // Free draws far out are refused by the guard.
        assert!(space.sample(&mut rng, ShapeSampling::Free { sigma: 40.0 }, 5).is_none());
        // Store and load.
        let mut f = TensorFile { metadata: serde_json::json!({}), ..Default::default() };
        space.store(&mut f);
        let g = TensorFile::from_bytes(&f.to_bytes(), Path::new("m")).unwrap();
        let loaded = ShapeSpace::load(&g, Path::new("m")).unwrap();
        assert_eq!(loaded.pca, space.pca);
        assert_eq!(loaded.breed_mean, space.breed_mean);
    }
}
