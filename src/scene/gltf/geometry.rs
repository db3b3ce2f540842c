//! Mesh primitives: their vertex data read once, then posed (morph targets, then the skin, or
//! the node's world matrix) into world-space triangles.

use super::accessor::{read_f32, read_u32};
use super::document::Document;
use crate::error::Result;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// One primitive's vertex data in its mesh's space.
#[derive(Clone, Debug, Default)]
pub struct Primitive {
    /// Positions.
    pub positions: Vec<Vec3>,
    /// Normals (empty: flat shading, as the specification asks when they are missing).
    pub normals: Vec<Vec3>,
    /// Texture coordinates of set 0 (empty when absent).
    pub uvs: Vec<Vec2>,
    /// Tangents (xyz) with bitangent sign (w); empty when absent.
    pub tangents: Vec<Vec4>,
    /// Triangles (strips and fans unrolled), counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
    /// Four joint numbers (into the skin's joint list) per vertex, with renormalised weights.
    pub skin: Vec<([u32; 4], Vec4)>,
    /// Morph targets: position and normal displacements per vertex (empty when not given).
    pub targets: Vec<(Vec<Vec3>, Vec<Vec3>)>,
    /// Material index (`None`: the default material).
    pub material: Option<usize>,
}

fn vec3s(v: Vec<f32>) -> Vec<Vec3> {
    v.chunks_exact(3).map(Vec3::from_slice).collect()
}

/// Reads primitive `p` of `mesh`. Points and lines have no surface: `None`.
pub fn read_primitive(doc: &Document, mesh: &gltf::Mesh, p: &gltf::Primitive) -> Result<Option<Primitive>> {
    use gltf::Semantic;
    use gltf::mesh::Mode;
    let mode = p.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Ok(None);
    }
    let name = format!("mesh {} primitive {}", mesh.index(), p.index());
    let pos_acc = p.get(&Semantic::Positions).ok_or_else(|| doc.error(format!("{name}: no POSITION")))?;
    let r = Reader { doc, name };
    let positions = vec3s(r.f32s(&pos_acc, "POSITION")?);
    let n = positions.len();
    let normals = r.per_vertex(p.get(&Semantic::Normals), "NORMAL", n, 3, Vec3::from_slice)?;
    let uvs = r.per_vertex(p.get(&Semantic::TexCoords(0)), "TEXCOORD_0", n, 2, Vec2::from_slice)?;
    let tangents = r.per_vertex(p.get(&Semantic::Tangents), "TANGENT", n, 4, Vec4::from_slice)?;
    let indices: Vec<u32> = match p.indices() {
        Some(a) => r.u32s(&a, "indices")?,
        None => (0..n as u32).collect(),
    };
    if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(doc.error(format!("{}: index {bad} is out of range ({n} vertices)", r.name)));
    }
    let skin = match (p.get(&Semantic::Joints(0)), p.get(&Semantic::Weights(0))) {
        (Some(j), Some(w)) => r.skin(&j, &w, n)?,
        (None, None) => Vec::new(),
        _ => return Err(doc.error(format!("{}: JOINTS_0 and WEIGHTS_0 must come together", r.name))),
    };
    let mut targets = Vec::new();
    for (k, t) in p.morph_targets().enumerate() {
        let displacements = |a: Option<gltf::Accessor>, attr: &str| match a {
            Some(a) => r.f32s(&a, &format!("morph target {k} {attr}")).map(vec3s),
            None => Ok(Vec::new()),
        };
        let (dp, dn) = (displacements(t.positions(), "POSITION")?, displacements(t.normals(), "NORMAL")?);
        for (len, attr) in [(dp.len(), "POSITION"), (dn.len(), "NORMAL")] {
            if len != 0 {
                r.check_len(len, n, &format!("morph target {k} {attr}"))?;
            }
        }
        targets.push((dp, dn));
    }
    let triangles = unrolled(mode, &indices);
    Ok(Some(Primitive { positions, normals, uvs, tangents, triangles, skin, targets, material: p.material().index() }))
}

/// Reads the accessors of one primitive, naming it in messages.
struct Reader<'a> {
    doc: &'a Document,
    /// "mesh M primitive P".
    name: String,
}

impl Reader<'_> {
    fn f32s(&self, a: &gltf::Accessor, attr: &str) -> Result<Vec<f32>> {
        read_f32(a, &self.doc.buffers, &self.doc.file, &format!("{attr} of {}", self.name))
    }

    fn u32s(&self, a: &gltf::Accessor, attr: &str) -> Result<Vec<u32>> {
        read_u32(a, &self.doc.buffers, &self.doc.file, &format!("{attr} of {}", self.name))
    }

    /// Checks that attribute `attr`, of `len` elements, has one per vertex (`n`).
    fn check_len(&self, len: usize, n: usize, attr: &str) -> Result<()> {
        if len != n {
            return Err(self.doc.error(format!("{}: {attr} has {len} elements, POSITION has {n}", self.name)));
        }
        Ok(())
    }

    /// Per-vertex attribute `attr` of `width` floats an element, made by `make`; empty when
    /// the primitive does not have it.
    fn per_vertex<T>(
        &self,
        a: Option<gltf::Accessor>,
        attr: &str,
        n: usize,
        width: usize,
        make: fn(&[f32]) -> T,
    ) -> Result<Vec<T>> {
        let Some(a) = a else { return Ok(Vec::new()) };
        let v: Vec<T> = self.f32s(&a, attr)?.chunks_exact(width).map(make).collect();
        self.check_len(v.len(), n, attr)?;
        Ok(v)
    }

    /// The skin of `n` vertices: four joints (accessor `j`) and weights (`w`) each, the
    /// weights renormalised.
    fn skin(&self, j: &gltf::Accessor, w: &gltf::Accessor, n: usize) -> Result<Vec<([u32; 4], Vec4)>> {
        let joints = self.u32s(j, "JOINTS_0")?;
        let weights = self.f32s(w, "WEIGHTS_0")?;
        self.check_len(joints.len() / 4, n, "JOINTS_0")?;
        self.check_len(weights.len() / 4, n, "WEIGHTS_0")?;
        let mut skin = Vec::with_capacity(n);
        for v in 0..n {
            let jv = [joints[4 * v], joints[4 * v + 1], joints[4 * v + 2], joints[4 * v + 3]];
            let wv = Vec4::from_slice(&weights[4 * v..4 * v + 4]);
            let sum = wv.x + wv.y + wv.z + wv.w;
            if wv.min_element() < 0.0 || sum.is_nan() || sum <= 0.0 {
                return Err(self.doc.error(format!(
                    "{}: vertex {v} has skin weights {:?} (they must be non-negative and not all zero)",
                    self.name,
                    wv.to_array()
                )));
            }
            skin.push((jv, wv / sum));
        }
        Ok(skin)
    }
}

/// The triangles of `indices` drawn in `mode` (a list, a strip or a fan), counter-clockwise.
fn unrolled(mode: gltf::mesh::Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    use gltf::mesh::Mode;
    match mode {
        Mode::Triangles => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        // Every other triangle of a strip is wound the other way round.
        Mode::TriangleStrip => (2..indices.len())
            .map(|i| {
                let (a, b, c) = (indices[i - 2], indices[i - 1], indices[i]);
                if i % 2 == 0 { [a, b, c] } else { [b, a, c] }
            })
            .collect(),
        _ => (2..indices.len()).map(|i| [indices[0], indices[i - 1], indices[i]]).collect(),
    }
}

/// World-space positions and normals of a primitive.
pub struct Posed {
    /// Positions.
    pub positions: Vec<Vec3>,
    /// Unit normals (empty for flat shading).
    pub normals: Vec<Vec3>,
    /// Unit tangents with bitangent sign (empty when the primitive has none).
    pub tangents: Vec<Vec4>,
    /// Triangles, wound counter-clockwise in world space.
    pub triangles: Vec<[u32; 3]>,
}

/// Poses `prim`: morph targets with `weights`, then either linear blend skinning with
/// `joint_matrices` (world matrix of each joint times its inverse bind matrix; the node's own
/// transform is then ignored, as the specification says) or the node's `world` matrix.
pub fn pose(prim: &Primitive, weights: &[f32], joint_matrices: Option<&[Mat4]>, world: Mat4) -> Posed {
    let mut positions = prim.positions.clone();
    let mut normals = prim.normals.clone();
    for ((dp, dn), &w) in prim.targets.iter().zip(weights) {
        if w == 0.0 {
            continue;
        }
        for (p, d) in positions.iter_mut().zip(dp) {
            *p += w * *d;
        }
        for (n, d) in normals.iter_mut().zip(dn) {
            *n += w * *d;
        }
    }
    let mut triangles = prim.triangles.clone();
    let mut tangents = prim.tangents.clone();
    // Tangents are directions on the surface: carried by the linear part; the bitangent sign
    // flips with a mirroring transform so that B = sign * N x T stays the carried bitangent.
    let carry = |t: &mut Vec4, m: Mat4| {
        let d = m.transform_vector3(t.truncate()).normalize_or_zero();
        let sign = if Mat3::from_mat4(m).determinant() < 0.0 { -t.w } else { t.w };
        *t = d.extend(sign);
    };
    match joint_matrices {
        Some(joints) if !prim.skin.is_empty() => {
            for (v, &(j, w)) in prim.skin.iter().enumerate() {
                let m = joints[j[0] as usize] * w.x
                    + joints[j[1] as usize] * w.y
                    + joints[j[2] as usize] * w.z
                    + joints[j[3] as usize] * w.w;
                positions[v] = m.transform_point3(positions[v]);
                if let Some(n) = normals.get_mut(v) {
                    *n = normal_matrix(m) * *n;
                }
                if let Some(t) = tangents.get_mut(v) {
                    carry(t, m);
                }
            }
        }
        _ => {
            for p in &mut positions {
                *p = world.transform_point3(*p);
            }
            let nm = normal_matrix(world);
            for n in &mut normals {
                *n = nm * *n;
            }
            for t in &mut tangents {
                carry(t, world);
            }
            // A mirroring transform turns the winding over (the specification's rule).
            if world.determinant() < 0.0 {
                for t in &mut triangles {
                    t.swap(1, 2);
                }
            }
        }
    }
    for n in &mut normals {
        *n = n.normalize_or_zero();
    }
    Posed { positions, normals, tangents, triangles }
}

/// The matrix that carries normals through `m`: the inverse transpose of its linear part.
fn normal_matrix(m: Mat4) -> Mat3 {
    let a = Mat3::from_mat4(m);
    let det = a.determinant();
    if det.abs() > 1e-30 { a.inverse().transpose() } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skinning_blends_joint_matrices_and_morphs_come_first() {
        let prim = Primitive {
            positions: vec![Vec3::new(1.0, 0.0, 0.0)],
            normals: vec![Vec3::Y],
            triangles: vec![],
            skin: vec![([0, 1, 0, 0], Vec4::new(0.5, 0.5, 0.0, 0.0))],
            targets: vec![(vec![Vec3::new(1.0, 0.0, 0.0)], vec![])],
            ..Default::default()
        };
        let joints = [Mat4::IDENTITY, Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0))];
        // Morph weight 0.5 moves x to 1.5; the skin then averages identity and +2 y.
        let p = pose(&prim, &[0.5], Some(&joints), Mat4::from_scale(Vec3::splat(10.0)));
        assert_eq!(p.positions[0], Vec3::new(1.5, 1.0, 0.0));
        assert_eq!(p.normals[0], Vec3::Y);
    }

    #[test]
    fn a_mirroring_node_keeps_triangles_facing_out() {
        let prim = Primitive {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        };
        let p = pose(&prim, &[], None, Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        let [a, b, c] = p.triangles[0].map(|i| p.positions[i as usize]);
        // The geometric normal of the re-wound triangle agrees with the carried normal.
        assert!((b - a).cross(c - a).dot(p.normals[0]) > 0.0);
    }
}
