//! Wavefront OBJ reader: `v`, `vt`, `vn` and `f` (`v`, `v/vt`, `v//vn`, `v/vt/vn`, negative
//! indices relative to the end of the list so far); polygons are fan-triangulated; every
//! other statement (`o`, `g`, `s`, `usemtl`, `mtllib`, `l`, ...) is ignored.
//!
//! As in Mitsuba, each distinct (position, uv, normal) triple becomes one vertex, in order of
//! first use; the mesh has uvs when the file has any `vt` and normals when it has any `vn`
//! (corners without one get zeros). `flip_tex_coords` maps v to 1 - v.

use super::mesh_data::MeshData;
use crate::error::{Error, Result};
use glam::{Vec2, Vec3};
use std::path::Path;

/// No vertex binding yet.
const NONE: u32 = u32::MAX;

/// One distinct (position, uv, normal) corner, chained per position.
struct Binding {
    vt: u32,
    vn: u32,
    out: u32,
    next: u32,
}

/// Parses OBJ text; `file` names it in messages.
pub fn parse(data: &[u8], file: &Path, flip_tex_coords: bool) -> Result<MeshData> {
    let mut obj = Reader::default();
    for (i, raw) in data.split(|&b| b == b'\n').enumerate() {
        let err = |msg: String| Error::line(file, (i + 1) as u32, msg);
        let mut it = text(raw).map_err(&err)?.split_ascii_whitespace();
        let Some(keyword) = it.next() else { continue };
        match keyword {
            "v" => obj.pos.push(vector(keyword, &mut it).map_err(&err)?),
            "vn" => obj.nrm.push(vector(keyword, &mut it).map_err(&err)?),
            "vt" => obj.tex.push(tex_coord(&mut it, flip_tex_coords).map_err(&err)?),
            "f" => obj.face(it).map_err(&err)?,
            _ => {}
        }
    }
    Ok(obj.mesh())
}

/// What the statements read so far make.
#[derive(Default)]
struct Reader {
    pos: Vec<Vec3>,
    nrm: Vec<Vec3>,
    tex: Vec<Vec2>,
    /// Per position, the first binding; bindings chain to the next one for that position.
    head: Vec<u32>,
    bindings: Vec<Binding>,
    /// Per output vertex: (position, uv, normal) indices (NONE when absent).
    corners: Vec<[u32; 3]>,
    triangles: Vec<[u32; 3]>,
    /// The output vertices of the face being read.
    face: Vec<u32>,
}

impl Reader {
    /// An `f` statement, its corners in `corners`.
    fn face<'a>(&mut self, corners: impl Iterator<Item = &'a str>) -> std::result::Result<(), String> {
        self.face.clear();
        for t in corners {
            let mut parts = t.split('/');
            let v = resolve(parts.next(), self.pos.len(), "vertex", t)?;
            let vt = resolve(parts.next(), self.tex.len(), "texture coordinate", t)?;
            let vn = resolve(parts.next(), self.nrm.len(), "normal", t)?;
            if parts.next().is_some() {
                return Err(format!("could not parse the face corner \"{t}\""));
            }
            let v = v.ok_or_else(|| format!("the face corner \"{t}\" has no vertex index"))?;
            let id = self.vertex(v, vt.unwrap_or(NONE), vn.unwrap_or(NONE))?;
            self.face.push(id);
        }
        // Mitsuba ignores faces of fewer than three corners.
        for k in 2..self.face.len() {
            self.triangles.push([self.face[0], self.face[k - 1], self.face[k]]);
        }
        Ok(())
    }

    /// The output vertex of corner (`v`, `vt`, `vn`): the one made at its first use, or a
    /// new one.
    fn vertex(&mut self, v: u32, vt: u32, vn: u32) -> std::result::Result<u32, String> {
        if self.head.len() < self.pos.len() {
            self.head.resize(self.pos.len(), NONE);
        }
        let bindings = &mut self.bindings;
        let mut b = self.head[v as usize];
        let mut last = NONE;
        while b != NONE && !(bindings[b as usize].vt == vt && bindings[b as usize].vn == vn) {
            last = b;
            b = bindings[b as usize].next;
        }
        if b != NONE {
            return Ok(bindings[b as usize].out);
        }
        let out = u32::try_from(self.corners.len()).ok().filter(|&o| o != NONE).ok_or("too many vertices")?;
        self.corners.push([v, vt, vn]);
        let nb = bindings.len() as u32;
        bindings.push(Binding { vt, vn, out, next: NONE });
        if last == NONE {
            self.head[v as usize] = nb
        } else {
            bindings[last as usize].next = nb
        }
        Ok(out)
    }

    /// The mesh: every output vertex's position, and its uv and normal if the file has any.
    fn mesh(self) -> MeshData {
        let corners = &self.corners;
        let positions = corners.iter().map(|c| self.pos[c[0] as usize]).collect();
        let uvs = if self.tex.is_empty() {
            Vec::new()
        } else {
            corners.iter().map(|c| self.tex.get(c[1] as usize).copied().unwrap_or(Vec2::ZERO)).collect()
        };
        let normals = if self.nrm.is_empty() {
            Vec::new()
        } else {
            corners.iter().map(|c| self.nrm.get(c[2] as usize).copied().unwrap_or(Vec3::ZERO)).collect()
        };
        MeshData { positions, normals, uvs, triangles: self.triangles }
    }
}

/// A line's text, without its comment.
fn text(raw: &[u8]) -> std::result::Result<&str, String> {
    if raw.contains(&0) {
        return Err("binary data in an OBJ file (NUL byte)".into());
    }
    let line = std::str::from_utf8(raw).map_err(|_| "not valid UTF-8 text: is this really an OBJ file?")?;
    Ok(line.split('#').next().unwrap_or(""))
}

/// The three coordinates of a `v` or `vn` (`keyword`) statement.
fn vector<'a>(keyword: &str, it: &mut impl Iterator<Item = &'a str>) -> std::result::Result<Vec3, String> {
    let mut v = [0.0f32; 3];
    for c in &mut v {
        let t = it.next().ok_or_else(|| format!("\"{keyword}\" needs three numbers"))?;
        *c = number(t)?;
    }
    let v = Vec3::from_array(v);
    if !v.is_finite() {
        return Err(format!("\"{keyword}\" has a non-finite coordinate"));
    }
    Ok(v)
}

/// The texture coordinates of a `vt` statement (v defaults to 0).
fn tex_coord<'a>(it: &mut impl Iterator<Item = &'a str>, flip: bool) -> std::result::Result<Vec2, String> {
    let u = number(it.next().ok_or("\"vt\" needs at least one number")?)?;
    let v = it.next().map_or(Ok(0.0), number)?;
    if !(u.is_finite() && v.is_finite()) {
        return Err("\"vt\" has a non-finite coordinate".into());
    }
    Ok(Vec2::new(u, if flip { 1.0 - v } else { v }))
}

fn number(t: &str) -> std::result::Result<f32, String> {
    t.parse::<f32>().map_err(|_| format!("could not parse the number \"{t}\""))
}

/// Resolves one OBJ index (1-based, or negative from the end) against `len` entries so far.
/// `None` for an absent or empty field.
fn resolve(field: Option<&str>, len: usize, what: &str, corner: &str) -> std::result::Result<Option<u32>, String> {
    let Some(f) = field.filter(|f| !f.is_empty()) else { return Ok(None) };
    let i: i64 = f.parse().map_err(|_| format!("could not parse the face corner \"{corner}\""))?;
    let idx = if i > 0 { i - 1 } else { len as i64 + i };
    if i == 0 || idx < 0 || idx >= len as i64 {
        return Err(format!(
            "{what} index {i} is out of range ({len} {what}{} defined so far)",
            if len == 1 { "" } else { "s" }
        ));
    }
    Ok(Some(idx as u32))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(s: &str) -> Result<MeshData> {
        parse(s.as_bytes(), Path::new("m.obj"), true)
    }

    #[test]
    fn corners_are_shared_and_polygons_fanned() {
        let m = parse_str(
            "# a quad and a triangle\no thing\ng g\ns 1\nusemtl x\nmtllib x.mtl\n\
             v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0.25\nvt 1 0\nvn 0 0 1\n\
             f 1 2 3 4\nf -4 -2 -1\n",
        )
        .unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
        // uvs exist because the file has vt; corners without one are zero.
        assert_eq!(m.uvs, vec![Vec2::ZERO; 4]);
        assert!(m.normals.iter().all(|n| *n == Vec3::ZERO));
    }

    #[test]
    fn index_forms_and_flip() {
        let m = parse_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0.25\nvn 0 0 1\nf 1/1/1 2//1 3/1\nf 1/1/1 2/1/1 3/1/1\n")
            .unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 3, 4]]);
        // v -> 1 - v.
        assert_eq!(m.uvs[0], Vec2::new(0.0, 0.75));
        assert_eq!(m.normals[0], Vec3::Z);
        assert_eq!(m.normals[2], Vec3::ZERO);
        let m = parse("v 0 0 0\nvt 0 0.25\nf 1/1 1/1 1/1\n".as_bytes(), Path::new("m.obj"), false).unwrap();
        assert_eq!(m.uvs[0], Vec2::new(0.0, 0.25));
        assert!(m.normals.is_empty());
    }

    #[test]
    fn errors_carry_the_line() {
        let cases = [
            ("v 0 0 0\nv 1 0 0\n\nf 1 2 3\n", "m.obj:4: vertex index 3 is out of range"),
            ("v 0 0 0\nf 1 -2 1\n", "m.obj:2: vertex index -2 is out of range"),
            ("v 0 0 0\nf 0 1 1\n", "m.obj:2:"),
            ("v 0 0 0\nf 1/2 1 1\n", "m.obj:2: texture coordinate index 2"),
            ("v 0 0 0\nf 1//1 1 1\n", "m.obj:2: normal index 1"),
            ("v 0 0\n", "m.obj:1: \"v\" needs three numbers"),
            ("v 0 x 0\n", "m.obj:1: could not parse the number \"x\""),
            ("v 0 0 nan\n", "m.obj:1:"),
            ("v 0 0 0\nf 1/a 1 1\n", "m.obj:2:"),
            ("v 0 0 0\x00\n", "m.obj:1: binary"),
        ];
        for (src, want) in cases {
            let e = parse_str(src).unwrap_err().to_string();
            assert!(e.contains(want), "{src:?}: {e}");
        }
        let e = parse(&[b'v', b' ', 0xff, 0xfe, b'\n'], Path::new("m.obj"), true).unwrap_err().to_string();
        assert!(e.contains("m.obj:1:"), "{e}");
    }

    #[test]
    fn large_files_load_fast() {
        let n = 300u32;
        let mut s = String::new();
        for y in 0..=n {
            for x in 0..=n {
                s.push_str(&format!("v {} {} 0.5\nvt {} {}\n", x, y, x as f32 / n as f32, y as f32 / n as f32));
            }
        }
        for y in 0..n {
            for x in 0..n {
                let a = y * (n + 1) + x + 1;
                s.push_str(&format!(
                    "f {a}/{a} {}/{} {}/{} {}/{}\n",
                    a + 1,
                    a + 1,
                    a + n + 2,
                    a + n + 2,
                    a + n + 1,
                    a + n + 1
                ));
            }
        }
        assert!(s.len() > 4_000_000);
        let t = std::time::Instant::now();
        let m = parse_str(&s).unwrap();
        assert_eq!(m.triangles.len(), (2 * n * n) as usize);
        assert_eq!(m.positions.len(), ((n + 1) * (n + 1)) as usize);
        assert!(t.elapsed().as_secs_f32() < 2.0, "{:?}", t.elapsed());
    }
}
