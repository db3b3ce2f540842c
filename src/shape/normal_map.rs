//! Tangent-space normal maps (glTF's normalTexture): per-vertex tangents (given, or MikkTSpace
//! as the glTF specification asks) and the perturbed shading
//! normal n' = normalize(T x + B y + N z), with (x, y, z) = (2 c - 1) (scale, scale, 1).
//! MikkTSpace comes from `bevy_mikktspace` (safe Rust, no dependencies, byte-identical to the
//! reference C implementation on x86).

use crate::texture::Texture;
use glam::{Vec2, Vec3, Vec4};
use std::sync::Arc;

/// A normal map on one mesh.
#[derive(Debug)]
pub struct NormalMap {
    /// Linear RGB texture of encoded tangent-space normals.
    pub texture: Arc<dyn Texture>,
    /// glTF's `scale`: multiplies the x and y of the decoded normal.
    pub scale: f32,
    /// Per vertex: unit tangent (xyz) and bitangent sign (w).
    pub tangents: Vec<Vec4>,
}

impl NormalMap {
    /// The shading normal at a point with interpolated normal `n` (unit), interpolated
    /// tangent `t` and texture coordinates `uv`. Falls back to `n` where the frame degenerates.
    pub fn perturb(&self, n: Vec3, t: Vec4, uv: Vec2) -> Vec3 {
        // Gram-Schmidt: the interpolated tangent is not quite orthogonal to the normal.
        let tangent = (t.truncate() - n * n.dot(t.truncate())).normalize_or_zero();
        if tangent == Vec3::ZERO {
            return n;
        }
        let sign = if t.w < 0.0 { -1.0 } else { 1.0 };
        let bitangent = n.cross(tangent) * sign;
        let c = self.texture.eval(uv) * 2.0 - Vec3::ONE;
        let m = (tangent * (c.x * self.scale) + bitangent * (c.y * self.scale) + n * c.z).normalize_or_zero();
        if m == Vec3::ZERO { n } else { m }
    }
}

/// MikkTSpace tangents of an indexed triangle mesh with normals and uvs (`None` when the
/// algorithm finds the geometry unsuitable).
pub fn mikktspace_tangents(
    positions: &[Vec3],
    normals: &[Vec3],
    uvs: &[Vec2],
    triangles: &[[u32; 3]],
) -> Option<Vec<Vec4>> {
    struct Geometry<'a> {
        positions: &'a [Vec3],
        normals: &'a [Vec3],
        uvs: &'a [Vec2],
        triangles: &'a [[u32; 3]],
        tangents: Vec<Vec4>,
    }
    impl bevy_mikktspace::Geometry for Geometry<'_> {
        fn num_faces(&self) -> usize {
            self.triangles.len()
        }
        fn num_vertices_of_face(&self, _face: usize) -> usize {
            3
        }
        fn position(&self, face: usize, vert: usize) -> [f32; 3] {
            self.positions[self.triangles[face][vert] as usize].to_array()
        }
        fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
            self.normals[self.triangles[face][vert] as usize].to_array()
        }
        fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
            self.uvs[self.triangles[face][vert] as usize].to_array()
        }
        fn set_tangent(&mut self, tangent: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
            // Vertices shared by triangles get the same tangent from MikkTSpace unless their
            // uvs or normals differ, which an indexed mesh cannot express: the last one wins.
            if let Some(t) = tangent {
                self.tangents[self.triangles[face][vert] as usize] = Vec4::from_array(t.tangent_encoded());
            }
        }
    }
    if normals.len() != positions.len() || uvs.len() != positions.len() || triangles.is_empty() {
        return None;
    }
    let mut g =
        Geometry { positions, normals, uvs, triangles, tangents: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); positions.len()] };
    bevy_mikktspace::generate_tangents(&mut g).ok()?;
    Some(g.tangents)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::Constant;

    #[test]
    fn a_flat_texel_keeps_the_normal_and_a_tilted_one_tilts_it() {
        let flat = NormalMap { texture: Arc::new(Constant(Vec3::new(0.5, 0.5, 1.0))), scale: 1.0, tangents: vec![] };
        let n = flat.perturb(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, 1.0), Vec2::ZERO);
        assert!((n - Vec3::Z).length() < 1e-6);
        // (x, y, z) = (sin 30, 0, cos 30) encoded: tilts the normal 30 degrees towards +T.
        let (s, c) = (30f32.to_radians().sin(), 30f32.to_radians().cos());
        let tex = Arc::new(Constant(Vec3::new(0.5 + 0.5 * s, 0.5, 0.5 + 0.5 * c)));
        let tilted = NormalMap { texture: tex.clone(), scale: 1.0, tangents: vec![] };
        let n = tilted.perturb(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, 1.0), Vec2::ZERO);
        assert!((n - Vec3::new(s, 0.0, c)).length() < 1e-6, "{n}");
        // A bitangent sign of -1 mirrors the y axis only; scale 0 removes the tilt.
        let tex_y = Arc::new(Constant(Vec3::new(0.5, 0.5 + 0.5 * s, 0.5 + 0.5 * c)));
        let m = NormalMap { texture: tex_y, scale: 1.0, tangents: vec![] };
        let up = m.perturb(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, 1.0), Vec2::ZERO);
        let down = m.perturb(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, -1.0), Vec2::ZERO);
        assert!((up - Vec3::new(0.0, s, c)).length() < 1e-6 && (down - Vec3::new(0.0, -s, c)).length() < 1e-6);
        let none = NormalMap { texture: tex, scale: 0.0, tangents: vec![] };
        assert!((none.perturb(Vec3::Z, Vec4::new(1.0, 0.0, 0.0, 1.0), Vec2::ZERO) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn mikktspace_tangents_follow_u() {
        // A quad in the xy plane with u along +x and v along -y (glTF's v runs down the image).
        let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let uv = [Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
        let t = mikktspace_tangents(&p, &[Vec3::Z; 4], &uv, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        for t in t {
            assert!((t.truncate() - Vec3::X).length() < 1e-5, "{t}");
        }
    }
}
