//! glTF 2.0 binary (`.glb`) export of a skinned, textured mesh: the dog of `model sample`.
//!
//! The file holds one mesh (positions, normals, UVs, triangles), a skin over a joint hierarchy
//! whose bind pose is the rest pose (joints carry only translations there, so the inverse bind
//! matrices are pure translations), a base-colour texture, an optional pose (local joint
//! rotations on the nodes) and an optional animation (rotation channels per joint, translation
//! of the root). Extra data (part names, landmarks, the shape coefficients) go in `extras`.
//!
//! The JSON is built with serde_json; the binary chunk packs every accessor's data, each view
//! aligned to 4 bytes as the specification requires.

use crate::error::{Error, Result};
use glam::{Quat, Vec2, Vec3};
use serde_json::{Value, json};
use std::path::Path;

/// A keyframed clip: for each frame, every joint's local rotation and the root's translation
/// (relative to its rest position).
#[derive(Clone, Debug, Default)]
pub struct Animation {
    /// Name of the clip.
    pub name: String,
    /// Frame times in seconds, increasing.
    pub times: Vec<f32>,
    /// `rotations[frame][joint]`.
    pub rotations: Vec<Vec<Quat>>,
    /// Root translation offset per frame.
    pub root_offsets: Vec<Vec3>,
}

/// A skinned mesh to export.
#[derive(Clone, Debug, Default)]
pub struct SkinnedMesh {
    /// Name of the mesh and of the scene.
    pub name: String,
    /// Rest-pose vertex positions.
    pub positions: Vec<Vec3>,
    /// Rest-pose unit vertex normals.
    pub normals: Vec<Vec3>,
    /// Texture coordinates (v = 0 at the top of the image, as glTF reads it).
    pub uvs: Vec<Vec2>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Parent of each joint (`None` for a root); parents precede children.
    pub joint_parents: Vec<Option<usize>>,
    /// Rest-pose joint positions, model space.
    pub rest_joints: Vec<Vec3>,
    /// Up to four (joint, weight) pairs per vertex, weights summing to 1.
    pub skin: Vec<[(u16, f32); 4]>,
    /// Base colour texture as PNG bytes.
    pub base_colour_png: Option<Vec<u8>>,
    /// Local joint rotations to pose the skeleton with (rest pose when `None`).
    pub pose: Option<Vec<Quat>>,
    /// Root translation offset of the pose.
    pub pose_root_offset: Vec3,
    /// A clip to include as an animation.
    pub animation: Option<Animation>,
    /// Extra application data, stored as the scene's `extras`.
    pub extras: Value,
}

/// Accumulates the binary chunk and the accessor/view JSON.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

/// glTF component types.
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
/// Buffer view targets.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

impl Bin {
    /// Appends `bytes` as a new buffer view; returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// An accessor of `count` elements of `kind` ("VEC3", ...) over a new view of `bytes`.
    fn accessor(&mut self, bytes: &[u8], target: Option<u32>, component: u32, count: usize, kind: &str) -> Value {
        let view = self.view(bytes, target);
        json!({"bufferView": view, "componentType": component, "count": count, "type": kind})
    }

    fn push(&mut self, accessor: Value) -> usize {
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn floats(&mut self, values: &[f32], width: usize, kind: &str, target: Option<u32>, bounds: bool) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut a = self.accessor(&bytes, target, FLOAT, values.len() / width, kind);
        if bounds {
            let (mut lo, mut hi) = (vec![f32::INFINITY; width], vec![f32::NEG_INFINITY; width]);
            for chunk in values.chunks(width) {
                for k in 0..width {
                    lo[k] = lo[k].min(chunk[k]);
                    hi[k] = hi[k].max(chunk[k]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.push(a)
    }
}

fn finite(values: impl IntoIterator<Item = f32>) -> bool {
    values.into_iter().all(f32::is_finite)
}

/// The GLB container: the 12-byte header, then the JSON chunk (padded with spaces) and the
/// binary chunk (`data`, already padded).
fn glb(mut json: Vec<u8>, data: &[u8]) -> std::result::Result<Vec<u8>, String> {
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + data.len();
    let total = u32::try_from(total).map_err(|_| "the model exceeds the 4 GB limit of GLB".to_string())?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(data);
    Ok(out)
}

impl SkinnedMesh {
    /// Checks the data for what would make an invalid file.
    fn validate(&self) -> std::result::Result<(), String> {
        let (nv, nj) = (self.positions.len(), self.joint_names.len());
        if nv == 0 || self.triangles.is_empty() {
            return Err("empty mesh".into());
        }
        if self.normals.len() != nv || self.uvs.len() != nv || self.skin.len() != nv {
            return Err("normals, uvs and skin weights must have one entry per vertex".into());
        }
        if nj == 0 || self.joint_parents.len() != nj || self.rest_joints.len() != nj || nj > u16::MAX as usize {
            return Err("joint names, parents and rest positions must agree".into());
        }
        for (j, p) in self.joint_parents.iter().enumerate() {
            if p.is_some_and(|p| p >= j) {
                return Err(format!("joint {j}'s parent does not precede it"));
            }
        }
        if self.triangles.iter().flatten().any(|&i| i as usize >= nv) {
            return Err("a triangle indexes past the vertices".into());
        }
        for s in &self.skin {
            if s.iter().any(|&(j, w)| j as usize >= nj || w.is_nan() || w < 0.0)
                || (s.iter().map(|p| p.1).sum::<f32>() - 1.0).abs() > 1e-3
            {
                return Err("skin weights must be non-negative, sum to 1 and name existing joints".into());
            }
        }
        let all = self.positions.iter().chain(&self.normals).chain(&self.rest_joints).flat_map(|v| v.to_array());
        if !finite(all.chain(self.uvs.iter().flat_map(|v| v.to_array()))) {
            return Err("non-finite geometry".into());
        }
        if let Some(p) = &self.pose
            && (p.len() != nj || !finite(p.iter().flat_map(|q| q.to_array())))
        {
            return Err("the pose needs one finite rotation per joint".into());
        }
        if let Some(a) = &self.animation {
            let n = a.times.len();
            if n == 0
                || a.rotations.len() != n
                || a.root_offsets.len() != n
                || a.rotations.iter().any(|r| r.len() != nj)
            {
                return Err("the animation needs a rotation per joint and a root offset per frame".into());
            }
            if a.times.windows(2).any(|w| w[1] <= w[0]) || !finite(a.times.iter().copied()) {
                return Err("animation times must increase".into());
            }
        }
        Ok(())
    }

    /// The GLB file's bytes.
    pub fn to_glb(&self) -> std::result::Result<Vec<u8>, String> {
        self.validate()?;
        let mut bin = Bin::default();
        let mut primitive = self.primitive(&mut bin);
        // Inverse bind matrices: the bind pose is the rest pose with unrotated joints.
        let ibm: Vec<f32> =
            self.rest_joints.iter().flat_map(|p| glam::Mat4::from_translation(-*p).to_cols_array()).collect();
        let inverse_bind = bin.floats(&ibm, 16, "MAT4", None, false);
        let (nodes, roots) = self.nodes();
        let nj = self.joint_names.len();
        let mut root = json!({
            "asset": {"version": "2.0", "generator": concat!("dynadog ", env!("CARGO_PKG_VERSION"))},
            "extensionsUsed": ["KHR_materials_specular"],
            "scene": 0,
            "scenes": [{"name": self.name, "nodes": roots, "extras": self.extras}],
            "nodes": nodes,
            "skins": [{"name": "skeleton", "joints": (0..nj).collect::<Vec<_>>(), "skeleton": 0,
                       "inverseBindMatrices": inverse_bind}],
        });
        self.material(&mut bin, &mut root);
        primitive["material"] = json!(0);
        root["meshes"] = json!([{"name": self.name, "primitives": [primitive]}]);
        if let Some(anim) = &self.animation {
            root["animations"] = json!([self.animation_json(&mut bin, anim)]);
        }
        while !bin.data.len().is_multiple_of(4) {
            bin.data.push(0);
        }
        root["buffers"] = json!([{"byteLength": bin.data.len()}]);
        root["bufferViews"] = json!(bin.views);
        root["accessors"] = json!(bin.accessors);
        let json_bytes = serde_json::to_vec(&root).map_err(|e| e.to_string())?;
        glb(json_bytes, &bin.data)
    }

    /// The mesh's one primitive, its vertex attributes and triangles packed into `bin`.
    fn primitive(&self, bin: &mut Bin) -> Value {
        let flat3 = |v: &[Vec3]| v.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>();
        let position = bin.floats(&flat3(&self.positions), 3, "VEC3", Some(ARRAY_BUFFER), true);
        let normal = bin.floats(&flat3(&self.normals), 3, "VEC3", Some(ARRAY_BUFFER), false);
        let uv: Vec<f32> = self.uvs.iter().flat_map(|p| p.to_array()).collect();
        let texcoord = bin.floats(&uv, 2, "VEC2", Some(ARRAY_BUFFER), false);
        let joints: Vec<u8> = self.skin.iter().flat_map(|s| s.iter().flat_map(|p| p.0.to_le_bytes())).collect();
        let a = bin.accessor(&joints, Some(ARRAY_BUFFER), UNSIGNED_SHORT, self.skin.len(), "VEC4");
        let joints0 = bin.push(a);
        let weights: Vec<f32> = self.skin.iter().flat_map(|s| s.map(|p| p.1)).collect();
        let weights0 = bin.floats(&weights, 4, "VEC4", Some(ARRAY_BUFFER), false);
        let idx: Vec<u8> = self.triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
        let a = bin.accessor(&idx, Some(ELEMENT_ARRAY_BUFFER), UNSIGNED_INT, self.triangles.len() * 3, "SCALAR");
        let indices = bin.push(a);
        json!({
            "attributes": {"POSITION": position, "NORMAL": normal, "TEXCOORD_0": texcoord,
                           "JOINTS_0": joints0, "WEIGHTS_0": weights0},
            "indices": indices,
            "mode": 4
        })
    }

    /// The nodes, joints first (node j = joint j) and then the mesh node, and the scene's roots.
    fn nodes(&self) -> (Vec<Value>, Vec<usize>) {
        let nj = self.joint_names.len();
        let mut nodes = Vec::new();
        for j in 0..nj {
            let offset = match self.joint_parents[j] {
                Some(p) => self.rest_joints[j] - self.rest_joints[p],
                None => self.rest_joints[j] + self.pose_root_offset,
            };
            let mut node = json!({"name": self.joint_names[j], "translation": offset.to_array()});
            if let Some(pose) = &self.pose {
                node["rotation"] = json!(pose[j].normalize().to_array());
            }
            let children: Vec<usize> = (0..nj).filter(|&c| self.joint_parents[c] == Some(j)).collect();
            if !children.is_empty() {
                node["children"] = json!(children);
            }
            nodes.push(node);
        }
        nodes.push(json!({"name": self.name, "mesh": 0, "skin": 0}));
        let roots: Vec<usize> = (0..nj).filter(|&j| self.joint_parents[j].is_none()).chain([nj]).collect();
        (nodes, roots)
    }

    /// The coat material into `root`, with its texture packed into `bin` when there is one.
    fn material(&self, bin: &mut Bin, root: &mut Value) {
        // The renderer shades fur as Lambertian; specularFactor 0 says so (without it glTF's
        // dielectric has a 4% specular layer), so the file renders as the dataset does.
        let mut material = json!({
            "name": "coat",
            "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}
        });
        if let Some(png) = &self.base_colour_png {
            let view = bin.view(png, None);
            root["images"] = json!([{"bufferView": view, "mimeType": "image/png"}]);
            root["samplers"] = json!([{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071}]);
            root["textures"] = json!([{"source": 0, "sampler": 0}]);
            material["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0, "texCoord": 0});
        }
        root["materials"] = json!([material]);
    }

    /// `anim` as a glTF animation: a rotation channel per joint, a translation channel per root.
    fn animation_json(&self, bin: &mut Bin, anim: &Animation) -> Value {
        let times = bin.floats(&anim.times, 1, "SCALAR", None, true);
        let (mut samplers, mut channels) = (Vec::new(), Vec::new());
        for j in 0..self.joint_names.len() {
            let q: Vec<f32> = anim.rotations.iter().flat_map(|f| f[j].normalize().to_array()).collect();
            let out = bin.floats(&q, 4, "VEC4", None, false);
            samplers.push(json!({"input": times, "output": out, "interpolation": "LINEAR"}));
            channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": j, "path": "rotation"}}));
        }
        for (j, parent) in self.joint_parents.iter().enumerate() {
            if parent.is_none() {
                let t: Vec<f32> =
                    anim.root_offsets.iter().flat_map(|o| (self.rest_joints[j] + *o).to_array()).collect();
                let out = bin.floats(&t, 3, "VEC3", None, false);
                samplers.push(json!({"input": times, "output": out, "interpolation": "LINEAR"}));
                channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": j, "path": "translation"}}));
            }
        }
        json!({"name": anim.name, "samplers": samplers, "channels": channels})
    }

    /// Writes the GLB file atomically (a temporary name, then a rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        let bytes = self.to_glb().map_err(|m| Error::file(path, m))?;
        super::atomic_write(path, |tmp| std::fs::write(tmp, &bytes).map_err(|e| Error::file(path, e.to_string())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-joint skinned quad bending at its middle.
    fn sample() -> SkinnedMesh {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
        ];
        let n = positions.len();
        SkinnedMesh {
            name: "strip".into(),
            uvs: positions.iter().map(|p| Vec2::new(p.x, p.y / 2.0)).collect(),
            normals: vec![Vec3::Z; n],
            triangles: vec![[0, 1, 3], [0, 3, 2], [2, 3, 5], [2, 5, 4]],
            joint_names: vec!["a".into(), "b".into()],
            joint_parents: vec![None, Some(0)],
            rest_joints: vec![Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.5, 1.0, 0.0)],
            skin: positions
                .iter()
                .map(|p| {
                    let w = (p.y / 2.0).clamp(0.0, 1.0);
                    [(0, 1.0 - w), (1, w), (0, 0.0), (0, 0.0)]
                })
                .collect(),
            positions,
            base_colour_png: None,
            pose: Some(vec![Quat::IDENTITY, Quat::from_rotation_z(0.5)]),
            pose_root_offset: Vec3::new(0.0, 0.1, 0.0),
            animation: Some(Animation {
                name: "bend".into(),
                times: vec![0.0, 0.5, 1.0],
                rotations: (0..3).map(|f| vec![Quat::IDENTITY, Quat::from_rotation_z(0.3 * f as f32)]).collect(),
                root_offsets: vec![Vec3::ZERO; 3],
            }),
            extras: json!({"parts": ["strip"]}),
        }
    }

    #[test]
    fn the_gltf_crate_reads_back_what_was_written() {
        let m = sample();
        let glb = m.to_glb().unwrap();
        let (doc, buffers, _) = gltf::import_slice(&glb).unwrap();
        let mesh = doc.meshes().next().unwrap();
        let prim = mesh.primitives().next().unwrap();
        let reader = prim.reader(|b| Some(&buffers[b.index()]));
        let pos: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
        assert_eq!(pos, m.positions.iter().map(|p| p.to_array()).collect::<Vec<_>>());
        let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
        assert_eq!(idx, m.triangles.iter().flatten().copied().collect::<Vec<_>>());
        let w: Vec<[f32; 4]> = reader.read_weights(0).unwrap().into_f32().collect();
        assert_eq!(w[4], [0.0, 1.0, 0.0, 0.0]);
        let skin = doc.skins().next().unwrap();
        assert_eq!(skin.joints().count(), 2);
        let ibm: Vec<[[f32; 4]; 4]> =
            skin.reader(|b| Some(&buffers[b.index()])).read_inverse_bind_matrices().unwrap().collect();
        assert_eq!(ibm[1][3][..3], [-0.5, -1.0, 0.0]);
        let node_b = doc.nodes().find(|n| n.name() == Some("b")).unwrap();
        let (t, r, _) = node_b.transform().decomposed();
        assert_eq!(t, [0.0, 1.0, 0.0]);
        assert!((Quat::from_array(r).angle_between(Quat::from_rotation_z(0.5))).abs() < 1e-6);
        let anim = doc.animations().next().unwrap();
        assert_eq!(anim.channels().count(), 3, "two rotations and the root translation");
        assert_eq!(doc.scenes().next().unwrap().extras().as_ref().unwrap().get(), r#"{"parts":["strip"]}"#);
        assert_eq!(glb.len() % 4, 0);
    }

    #[test]
    fn invalid_data_is_refused_with_a_reason() {
        let mut m = sample();
        m.skin[0] = [(0, 0.5), (1, 0.2), (0, 0.0), (0, 0.0)];
        assert!(m.to_glb().unwrap_err().contains("sum to 1"));
        let mut m = sample();
        m.triangles[0][1] = 99;
        assert!(m.to_glb().unwrap_err().contains("past the vertices"));
        let mut m = sample();
        m.positions[2].x = f32::NAN;
        assert!(m.to_glb().unwrap_err().contains("non-finite"));
        let mut m = sample();
        m.animation.as_mut().unwrap().times[2] = 0.2;
        assert!(m.to_glb().unwrap_err().contains("increase"));
    }
}
