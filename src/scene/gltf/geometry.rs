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
    use gltf::mesh::Mode;
    let what = |attr: &str| format!("{attr} of mesh {} primitive {}", mesh.index(), p.index());
    let name = format!("mesh {} primitive {}", mesh.index(), p.index());
    let f = &doc.file;
    let b = &doc.buffers;
    let mode = p.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Ok(None);
    }
    let pos_acc = p.get(&gltf::Semantic::Positions).ok_or_else(|| doc.error(format!("{name}: no POSITION")))?;
    let positions = vec3s(read_f32(&pos_acc, b, f, &what("POSITION"))?);
    let n = positions.len();
    let check_len = |len: usize, attr: &str| {
        if len != n { Err(doc.error(format!("{name}: {attr} has {len} elements, POSITION has {n}"))) } else { Ok(()) }
    };
    let normals = match p.get(&gltf::Semantic::Normals) {
        Some(a) => {
            let v = vec3s(read_f32(&a, b, f, &what("NORMAL"))?);
            check_len(v.len(), "NORMAL")?;
            v
        }
        None => Vec::new(),
    };
    let uvs = match p.get(&gltf::Semantic::TexCoords(0)) {
        Some(a) => {
            let v: Vec<Vec2> = read_f32(&a, b, f, &what("TEXCOORD_0"))?.chunks_exact(2).map(Vec2::from_slice).collect();
            check_len(v.len(), "TEXCOORD_0")?;
            v
        }
        None => Vec::new(),
    };
    let tangents = match p.get(&gltf::Semantic::Tangents) {
        Some(a) => {
            let v: Vec<Vec4> = read_f32(&a, b, f, &what("TANGENT"))?.chunks_exact(4).map(Vec4::from_slice).collect();
            check_len(v.len(), "TANGENT")?;
            v
        }
        None => Vec::new(),
    };
    let indices: Vec<u32> = match p.indices() {
        Some(a) => read_u32(&a, b, f, &what("indices"))?,
        None => (0..n as u32).collect(),
    };
    if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(doc.error(format!("{name}: index {bad} is out of range ({n} vertices)")));
    }
    let triangles = match mode {
        Mode::Triangles => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        // Every other triangle of a strip is wound the other way round.
        Mode::TriangleStrip => (2..indices.len())
            .map(|i| {
                let (a, b, c) = (indices[i - 2], indices[i - 1], indices[i]);
                if i % 2 == 0 { [a, b, c] } else { [b, a, c] }
            })
            .collect(),
        _ => (2..indices.len()).map(|i| [indices[0], indices[i - 1], indices[i]]).collect(),
    };
    let skin = match (p.get(&gltf::Semantic::Joints(0)), p.get(&gltf::Semantic::Weights(0))) {
        (Some(j), Some(w)) => {
            let joints = read_u32(&j, b, f, &what("JOINTS_0"))?;
            let weights = read_f32(&w, b, f, &what("WEIGHTS_0"))?;
            check_len(joints.len() / 4, "JOINTS_0")?;
            check_len(weights.len() / 4, "WEIGHTS_0")?;
            let mut skin = Vec::with_capacity(n);
            for v in 0..n {
                let jv = [joints[4 * v], joints[4 * v + 1], joints[4 * v + 2], joints[4 * v + 3]];
                let wv = Vec4::from_slice(&weights[4 * v..4 * v + 4]);
                let sum = wv.x + wv.y + wv.z + wv.w;
                if wv.min_element() < 0.0 || sum.is_nan() || sum <= 0.0 {
                    return Err(doc.error(format!(
                        "{name}: vertex {v} has skin weights {:?} (they must be non-negative and not all zero)",
                        wv.to_array()
                    )));
                }
                skin.push((jv, wv / sum));
            }
            skin
        }
        (None, None) => Vec::new(),
        _ => return Err(doc.error(format!("{name}: JOINTS_0 and WEIGHTS_0 must come together"))),
    };
    let mut targets = Vec::new();
    for (k, t) in p.morph_targets().enumerate() {
        let dp = match t.positions() {
            Some(a) => vec3s(read_f32(&a, b, f, &what(&format!("morph target {k} POSITION")))?),
            None => Vec::new(),
        };
        let dn = match t.normals() {
            Some(a) => vec3s(read_f32(&a, b, f, &what(&format!("morph target {k} NORMAL")))?),
            None => Vec::new(),
        };
        for (len, attr) in [(dp.len(), "POSITION"), (dn.len(), "NORMAL")] {
            if len != 0 {
                check_len(len, &format!("morph target {k} {attr}"))?;
            }
        }
        targets.push((dp, dn));
    }
    Ok(Some(Primitive { positions, normals, uvs, tangents, triangles, skin, targets, material: p.material().index() }))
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
