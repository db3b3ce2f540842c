//! The model M(beta_shape, beta_tex, theta_pose, theta_root, d_root, W) of DynaDog+T, loaded
//! from its file: a dog of given coefficients, posed by linear blend skinning with the fixed
//! weights W, with its joints, landmarks and coat.

use super::parts::{PART_COUNT, Part};
use super::shape_space::ShapeSpace;
use super::tensor_file::TensorFile;
use super::texture_space::TextureSpace;
use crate::error::{Error, Result};
use crate::pose::clip::Pose;
use crate::pose::joints::{JOINT_COUNT, JOINT_NAMES};
use crate::pose::kinematics::Skeleton;
use crate::pose::skinning::{Influences, Skin};
use glam::{Affine3A, Vec2, Vec3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The model file `model build` writes by default.
pub const DEFAULT_MODEL: &str = "assets/model/dynadog.safetensors";

/// Version of the model file's layout: the one [`DogModel::load`] reads and `model build`
/// writes.
pub const FORMAT_VERSION: u32 = 1;

/// The default model file, found from the source tree (so `cargo run` works from any
/// directory of this checkout).
pub fn default_model_path() -> PathBuf {
    let p = PathBuf::from(DEFAULT_MODEL);
    if p.exists() { p } else { Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_MODEL) }
}

/// A named surface point.
#[derive(Clone, Debug, PartialEq)]
pub struct LandmarkDef {
    /// Name.
    pub name: String,
    /// Triangle of the template.
    pub face: usize,
    /// Barycentric weights of its corners.
    pub bary: [f32; 3],
}

/// The loaded model.
#[derive(Clone, Debug)]
pub struct DogModel {
    /// The shape space (with its guard).
    pub shape: ShapeSpace,
    /// The texture space.
    pub texture: TextureSpace,
    /// Triangles of the template.
    pub faces: Vec<[u32; 3]>,
    /// Atlas UVs.
    pub uvs: Vec<Vec2>,
    /// Per face, indices into `uvs`.
    pub uv_faces: Vec<[u32; 3]>,
    /// Part of each face.
    pub parts: Vec<Part>,
    /// Skinning weights W per vertex.
    pub influences: Vec<Influences>,
    /// The (joint, weight) pairs W, as stored.
    pub skin_pairs: Vec<[(u16, f32); 4]>,
    /// Landmarks.
    pub landmarks: Vec<LandmarkDef>,
    /// Library skeletons (the guard's training set).
    pub library_joints: Vec<[Vec3; JOINT_COUNT]>,
    /// Each breed's typical coats.
    pub breed_coats: std::collections::BTreeMap<String, Vec<String>>,
    /// Where the model was read from.
    pub path: PathBuf,
}

/// A mesh with one UV per vertex: the template's vertices split along the atlas seams.
#[derive(Clone, Debug)]
pub struct SeamSplit {
    /// For each split vertex, the template vertex it copies.
    pub source: Vec<u32>,
    /// For each split vertex, its atlas UV.
    pub uvs: Vec<Vec2>,
    /// Triangles over the split vertices (the template's, in order).
    pub triangles: Vec<[u32; 3]>,
}

/// A dog made by the model.
#[derive(Clone, Debug)]
pub struct PosedDog {
    /// Rest-pose vertices (before posing).
    pub rest_positions: Vec<Vec3>,
    /// Rest-pose joints.
    pub rest_joints: [Vec3; JOINT_COUNT],
    /// Posed vertices, world space.
    pub positions: Vec<Vec3>,
    /// Posed unit normals.
    pub normals: Vec<Vec3>,
    /// Posed joint positions.
    pub joints: [Vec3; JOINT_COUNT],
    /// Posed landmark positions, in the model's landmark order.
    pub landmarks: Vec<Vec3>,
}

fn tri(v: &[i32], n: usize, path: &Path, what: &str) -> Result<Vec<[u32; 3]>> {
    v.chunks_exact(3)
        .map(|c| {
            let t = [c[0], c[1], c[2]];
            if t.iter().all(|&i| i >= 0 && (i as usize) < n) {
                Ok(t.map(|i| i as u32))
            } else {
                Err(Error::file(path, format!("{what}: index out of range")))
            }
        })
        .collect()
}

/// Area-weighted unit vertex normals of a triangle mesh.
pub fn vertex_normals(positions: &[Vec3], faces: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in faces {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let f = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += f;
        }
    }
    n.into_iter().map(|v| v.normalize_or_zero()).collect()
}

impl DogModel {
    /// Reads a model file.
    pub fn load(path: &Path) -> Result<Self> {
        let file = TensorFile::read(path)?;
        let version = file.metadata["format_version"].as_u64();
        if version != Some(FORMAT_VERSION as u64) {
            return Err(Error::file(
                path,
                format!("model format {version:?}, expected {}: rebuild it with `dynadog model build`", FORMAT_VERSION),
            ));
        }
        let mut shape = ShapeSpace::load(&file, path)?;
        let texture = TextureSpace::load(&file, path)?;
        let nv = shape.vertex_count;
        let faces = tri(file.i32s("template.faces", &[0, 3], path)?, nv, path, "template.faces")?;
        let uvv = file.f32s("template.uvs", &[0, 2], path)?;
        let uvs: Vec<Vec2> = uvv.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect();
        let uv_faces =
            tri(file.i32s("template.uv_faces", &[faces.len(), 3], path)?, uvs.len(), path, "template.uv_faces")?;
        let parts = file
            .u8s("template.parts", &[faces.len()], path)?
            .iter()
            .map(|&p| {
                Part::ALL.get(p as usize).copied().ok_or_else(|| Error::file(path, "template.parts: unknown part"))
            })
            .collect::<Result<Vec<_>>>()?;
        let joints = file.u16s("template.skin_joints", &[nv, 4], path)?;
        let weights = file.f32s("template.skin_weights", &[nv, 4], path)?;
        let mut influences = Vec::with_capacity(nv);
        let mut skin_pairs = Vec::with_capacity(nv);
        for (j, w) in joints.chunks_exact(4).zip(weights.chunks_exact(4)) {
            let pairs: Vec<(usize, f32)> = j.iter().zip(w).map(|(&j, &w)| (j as usize, w)).collect();
            influences.push(Influences::from_pairs(&pairs).map_err(|e| Error::file(path, e.message))?);
            skin_pairs.push(std::array::from_fn(|k| (j[k], w[k])));
        }
        let names: Vec<String> = file.metadata["landmark_names"]
            .as_array()
            .map(|a| a.iter().filter_map(|v| v.as_str().map(String::from)).collect())
            .unwrap_or_default();
        let lf = file.i32s("template.landmark_faces", &[names.len()], path)?;
        let lb = file.f32s("template.landmark_bary", &[names.len(), 3], path)?;
        let landmarks = names
            .into_iter()
            .zip(lf)
            .zip(lb.chunks_exact(3))
            .map(|((name, &f), b)| {
                if f < 0 || f as usize >= faces.len() {
                    return Err(Error::file(path, format!("landmark {name}: face out of range")));
                }
                Ok(LandmarkDef { name, face: f as usize, bary: [b[0], b[1], b[2]] })
            })
            .collect::<Result<Vec<_>>>()?;
        let lj = file.f32s("library.joints", &[0, JOINT_COUNT, 3], path)?;
        let library_joints: Vec<[Vec3; JOINT_COUNT]> = lj
            .chunks_exact(JOINT_COUNT * 3)
            .map(|c| std::array::from_fn(|i| Vec3::new(c[3 * i], c[3 * i + 1], c[3 * i + 2])))
            .collect();
        shape.refit_guard(&library_joints);
        let breed_coats = file.metadata["breed_coats"]
            .as_object()
            .map(|o| {
                o.iter()
                    .map(|(b, c)| {
                        (
                            b.clone(),
                            c.as_array()
                                .map(|a| a.iter().filter_map(|v| v.as_str().map(String::from)).collect())
                                .unwrap_or_default(),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        Ok(Self {
            shape,
            texture,
            faces,
            uvs,
            uv_faces,
            parts,
            influences,
            skin_pairs,
            landmarks,
            library_joints,
            breed_coats,
            path: path.to_path_buf(),
        })
    }

    /// The template split along its UV seams (the same for every dog).
    pub fn seam_split(&self) -> SeamSplit {
        let mut index = std::collections::HashMap::new();
        let (mut source, mut uvs, mut triangles) = (Vec::new(), Vec::new(), Vec::with_capacity(self.faces.len()));
        for (f, uvf) in self.faces.iter().zip(&self.uv_faces) {
            let mut t = [0u32; 3];
            for k in 0..3 {
                t[k] = *index.entry((f[k], uvf[k])).or_insert_with(|| {
                    source.push(f[k]);
                    uvs.push(self.uvs[uvf[k] as usize]);
                    (source.len() - 1) as u32
                });
            }
            triangles.push(t);
        }
        SeamSplit { source, uvs, triangles }
    }

    /// The typical coats of `breed`.
    pub fn breed_coats(&self, breed: &str) -> Option<Vec<String>> {
        self.breed_coats.get(breed).cloned()
    }

    /// The rest-pose dog of shape coefficients `beta`: vertices and joints.
    pub fn rest(&self, beta: &[f32]) -> (Vec<Vec3>, [Vec3; JOINT_COUNT]) {
        self.shape.synthesize(beta)
    }

    /// The dog of shape `beta` in `pose`, placed by `root` (theta_root and d_root).
    pub fn posed(&self, beta: &[f32], pose: &Pose, root: Affine3A) -> Result<PosedDog> {
        let (rest_positions, rest_joints) = self.rest(beta);
        let normals = vertex_normals(&rest_positions, &self.faces);
        let skeleton = Skeleton::new(rest_joints)?;
        let skin = Skin::new(&rest_positions, &normals, &self.influences)?;
        let m = skeleton.skinning_transforms(pose, root);
        let (mut positions, mut posed_normals) = (Vec::new(), Vec::new());
        skin.apply(&m, &mut positions, &mut posed_normals);
        let joints = skeleton.joint_positions(pose, root);
        let landmarks = self
            .landmarks
            .iter()
            .map(|l| {
                let [a, b, c] = self.faces[l.face].map(|i| positions[i as usize]);
                a * l.bary[0] + b * l.bary[1] + c * l.bary[2]
            })
            .collect();
        Ok(PosedDog { rest_positions, rest_joints, positions, normals: posed_normals, joints, landmarks })
    }

    /// The model's summary, as `model info` prints it.
    pub fn info(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "model: {}", self.path.display());
        let _ = writeln!(
            s,
            "template: {} vertices, {} triangles, {} atlas UVs, {} parts, {} landmarks",
            self.shape.vertex_count,
            self.faces.len(),
            self.uvs.len(),
            PART_COUNT,
            self.landmarks.len()
        );
        let cum = |e: &[f32]| {
            let mut acc = 0.0;
            e.iter()
                .map(|x| {
                    acc += x;
                    acc
                })
                .collect::<Vec<f32>>()
        };
        let sc = cum(&self.shape.pca.explained);
        let _ = writeln!(
            s,
            "shape space: {} components over {} library dogs of {} breeds",
            self.shape.len(),
            self.library_joints.len(),
            self.shape.breeds.len()
        );
        for (k, (e, c)) in self.shape.pca.explained.iter().zip(&sc).enumerate().take(10) {
            let _ =
                writeln!(s, "  component {k:2}: {:5.1}% of the variance ({:5.1}% cumulative)", 100.0 * e, 100.0 * c);
        }
        let tc = cum(&self.texture.explained);
        let _ = writeln!(
            s,
            "texture space: {} components over {} coats, atlas {}^2",
            self.texture.len(),
            self.texture.coats.len(),
            self.texture.size
        );
        for (k, (e, c)) in self.texture.explained.iter().zip(&tc).enumerate() {
            let _ = writeln!(s, "  component {k:2}: {:5.1}% ({:5.1}% cumulative)", 100.0 * e, 100.0 * c);
        }
        let _ = writeln!(s, "breeds: {}", self.shape.breeds.join(", "));
        let _ =
            writeln!(s, "coats: {}", self.texture.coats.iter().map(|(c, _)| c.as_str()).collect::<Vec<_>>().join(", "));
        let _ = writeln!(s, "joints ({JOINT_COUNT}): {}", JOINT_NAMES.join(" "));
        let _ = writeln!(s, "parts: {}", Part::ALL.iter().map(|p| p.name()).collect::<Vec<_>>().join(" "));
        let _ =
            writeln!(s, "landmarks: {}", self.landmarks.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(" "));
        let _ = writeln!(s, "clips: {}", crate::pose::authoring::CLIP_NAMES.join(" "));
        s
    }
}
