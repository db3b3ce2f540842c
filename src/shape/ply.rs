//! PLY reader: `ascii`, `binary_little_endian` and `binary_big_endian`.
//!
//! From the `vertex` element it takes `x y z`, `nx ny nz` and texture coordinates (`u v`,
//! `s t`, `texture_u texture_v` or `texture_s texture_t`); from the `face` element the list
//! `vertex_indices` (or `vertex_index`), of any integer types, fan-triangulating polygons.
//! Other properties and elements are skipped. `flip_tex_coords` maps v to 1 - v.
//!
//! Errors carry a line: in ASCII data the line of the offending value, in binary data the
//! header line declaring the element being read.

use super::mesh_data::MeshData;
use crate::error::{Error, Result};
use glam::{Vec2, Vec3};
use std::path::Path;

/// Headers longer than this are refused (a real one is a few hundred bytes).
const MAX_HEADER: usize = 1 << 20;

/// Polygons with more corners than this are taken for corrupt data.
const MAX_POLYGON: i64 = 1 << 16;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Type {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Type {
    fn parse(s: &str) -> Option<Type> {
        Some(match s {
            "char" | "int8" => Type::I8,
            "uchar" | "uint8" => Type::U8,
            "short" | "int16" => Type::I16,
            "ushort" | "uint16" => Type::U16,
            "int" | "int32" => Type::I32,
            "uint" | "uint32" => Type::U32,
            "long" | "int64" => Type::I64,
            "ulong" | "uint64" => Type::U64,
            "float" | "float32" => Type::F32,
            "double" | "float64" => Type::F64,
            _ => return None,
        })
    }

    fn is_int(self) -> bool {
        !matches!(self, Type::F32 | Type::F64)
    }
}

#[derive(Debug)]
enum Kind {
    Scalar(Type),
    List { count: Type, item: Type },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
    /// Header line of the declaration.
    line: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Ascii,
    Little,
    Big,
}

/// Where values come from: ASCII tokens or binary bytes.
trait Values {
    /// A value of a floating-point or integer property.
    fn float(&mut self, t: Type) -> std::result::Result<f64, String>;
    /// A value of an integer property (list counts, indices).
    fn int(&mut self, t: Type) -> std::result::Result<i64, String>;
    /// The line to report errors at.
    fn line(&self) -> u32;
    /// Starts reading an element declared at header line `line`.
    fn start_element(&mut self, line: u32);
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    big: bool,
    /// Header line of the element being read.
    line: u32,
}

impl Binary<'_> {
    #[inline]
    fn take<const N: usize>(&mut self) -> std::result::Result<[u8; N], String> {
        let bytes = self
            .data
            .get(self.pos..self.pos + N)
            .ok_or_else(|| "the binary data ends early: the file is truncated".to_string())?;
        self.pos += N;
        let mut a = [0u8; N];
        a.copy_from_slice(bytes);
        if self.big {
            a.reverse();
        }
        Ok(a)
    }
}

impl Values for Binary<'_> {
    #[inline]
    fn float(&mut self, t: Type) -> std::result::Result<f64, String> {
        Ok(match t {
            Type::F32 => f32::from_le_bytes(self.take()?) as f64,
            Type::F64 => f64::from_le_bytes(self.take()?),
            _ => self.int(t)? as f64,
        })
    }

    #[inline]
    fn int(&mut self, t: Type) -> std::result::Result<i64, String> {
        Ok(match t {
            Type::I8 => i8::from_le_bytes(self.take()?) as i64,
            Type::U8 => u8::from_le_bytes(self.take()?) as i64,
            Type::I16 => i16::from_le_bytes(self.take()?) as i64,
            Type::U16 => u16::from_le_bytes(self.take()?) as i64,
            Type::I32 => i32::from_le_bytes(self.take()?) as i64,
            Type::U32 => u32::from_le_bytes(self.take()?) as i64,
            Type::I64 => i64::from_le_bytes(self.take()?),
            Type::U64 => {
                let v = u64::from_le_bytes(self.take()?);
                i64::try_from(v).map_err(|_| format!("the value {v} is out of range"))?
            }
            Type::F32 | Type::F64 => return Err("an integer property is stored as a float".into()),
        })
    }

    fn line(&self) -> u32 {
        self.line
    }

    fn start_element(&mut self, line: u32) {
        // Binary data has no lines: report the element's declaration.
        self.line = line;
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    line: u32,
}

impl<'a> Ascii<'a> {
    fn token(&mut self) -> std::result::Result<&'a str, String> {
        let d = self.data;
        while self.pos < d.len() && d[self.pos].is_ascii_whitespace() {
            if d[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < d.len() && !d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err("the data ends early: the file is truncated".into());
        }
        std::str::from_utf8(&d[start..self.pos]).map_err(|_| "binary data in an ASCII PLY file".to_string())
    }
}

impl Values for Ascii<'_> {
    fn float(&mut self, t: Type) -> std::result::Result<f64, String> {
        if t.is_int() {
            return self.int(t).map(|v| v as f64);
        }
        let tok = self.token()?;
        tok.parse::<f64>().map_err(|_| format!("could not parse the number \"{tok}\""))
    }

    fn int(&mut self, _t: Type) -> std::result::Result<i64, String> {
        let tok = self.token()?;
        tok.parse::<i64>().map_err(|_| format!("could not parse the integer \"{tok}\""))
    }

    fn line(&self) -> u32 {
        self.line
    }

    fn start_element(&mut self, _line: u32) {}
}

/// Parses a PLY file's bytes; `file` names it in messages.
pub fn parse(data: &[u8], file: &Path, flip_tex_coords: bool) -> Result<MeshData> {
    let (format, elements, body, body_line) = parse_header(data, file)?;
    validate(&elements, file)?;
    let vertex_count = elements.iter().find(|e| e.name == "vertex").map(|e| e.count).unwrap_or(0);
    if vertex_count > u32::MAX as u64 {
        return Err(Error::file(file, format!("too many vertices ({vertex_count})")));
    }
    let mut out = MeshData::default();
    match format {
        Format::Ascii => {
            let mut r = Ascii { data: body, pos: 0, line: body_line };
            read_elements(&mut r, &elements, body.len(), vertex_count, flip_tex_coords, &mut out)
        }
        Format::Little | Format::Big => {
            let mut r = Binary { data: body, pos: 0, big: format == Format::Big, line: 0 };
            read_elements(&mut r, &elements, body.len(), vertex_count, flip_tex_coords, &mut out)
        }
    }
    .map_err(|(line, msg)| Error::line(file, line, msg))?;
    Ok(out)
}

/// Reads the header: the format, the elements, the data after `end_header`, and the line the
/// data starts on.
fn parse_header<'a>(data: &'a [u8], file: &Path) -> Result<(Format, Vec<Element>, &'a [u8], u32)> {
    let mut pos = 0;
    let mut line_no = 0u32;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        line_no += 1;
        let err = |msg: String| Error::line(file, line_no, msg);
        if pos >= data.len() || pos > MAX_HEADER {
            return Err(err(if line_no == 1 {
                "not a PLY file (it is empty)".into()
            } else {
                "the header does not end (no \"end_header\"): the file is truncated or corrupt".into()
            }));
        }
        let end = data[pos..].iter().position(|&b| b == b'\n').map(|i| pos + i).unwrap_or(data.len());
        let raw = &data[pos..end];
        pos = end + 1;
        let text = std::str::from_utf8(raw).ok().filter(|s| !s.contains('\0'));
        if end == data.len() && line_no > 1 && text.map(str::trim) != Some("end_header") {
            return Err(err("the header does not end (no \"end_header\"): the file is truncated".into()));
        }
        if line_no == 1 {
            if text.map(str::trim) != Some("ply") {
                return Err(err("not a PLY file (it does not start with \"ply\")".into()));
            }
            continue;
        }
        let text = text.ok_or_else(|| err("the header is not text: the file is corrupt".into()))?;
        let mut it = text.split_ascii_whitespace();
        let Some(keyword) = it.next() else { continue };
        let words: Vec<&str> = it.collect();
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                let f = match words.first().copied() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::Little,
                    Some("binary_big_endian") => Format::Big,
                    other => return Err(err(format!("unknown PLY format \"{}\"", other.unwrap_or("")))),
                };
                format = Some(f);
            }
            "element" => {
                let [name, count] = words.as_slice() else {
                    return Err(err("expected \"element NAME COUNT\"".into()));
                };
                let count: u64 =
                    count.parse().map_err(|_| err(format!("could not parse the element count \"{count}\"")))?;
                elements.push(Element { name: name.to_string(), count, props: Vec::new(), line: line_no });
            }
            "property" => {
                let el = elements.last_mut().ok_or_else(|| err("\"property\" before any \"element\"".into()))?;
                let ty = |s: &str| Type::parse(s).ok_or_else(|| err(format!("unknown property type \"{s}\"")));
                let prop = match words.as_slice() {
                    ["list", count, item, name] => {
                        let (count, item) = (ty(count)?, ty(item)?);
                        if !count.is_int() {
                            return Err(err("a list count must have an integer type".into()));
                        }
                        Property { name: name.to_string(), kind: Kind::List { count, item } }
                    }
                    [t, name] if *t != "list" => Property { name: name.to_string(), kind: Kind::Scalar(ty(t)?) },
                    _ => return Err(err("expected \"property TYPE NAME\" or \"property list TYPE TYPE NAME\"".into())),
                };
                el.props.push(prop);
            }
            "end_header" => break,
            other => return Err(err(format!("unknown header keyword \"{other}\""))),
        }
    }
    let format = format.ok_or_else(|| Error::line(file, line_no, "the header has no \"format\" line"))?;
    let body = data.get(pos..).unwrap_or(&[]);
    Ok((format, elements, body, line_no + 1))
}

fn is_index_list(p: &Property) -> bool {
    matches!(p.kind, Kind::List { .. }) && (p.name == "vertex_indices" || p.name == "vertex_index")
}

/// Checks that the elements hold what a mesh needs, reporting at their header lines.
fn validate(elements: &[Element], file: &Path) -> Result<()> {
    let mut vertex = None;
    for el in elements {
        let err = |msg: String| Error::line(file, el.line, msg);
        match el.name.as_str() {
            "vertex" => {
                if vertex.is_some() {
                    return Err(err("a second \"vertex\" element".into()));
                }
                vertex = Some(el);
                for c in ["x", "y", "z"] {
                    if !el.props.iter().any(|p| p.name == c && matches!(p.kind, Kind::Scalar(_))) {
                        return Err(err(format!("the vertex element has no \"{c}\" property")));
                    }
                }
            }
            "face" => match el.props.iter().find(|p| is_index_list(p)) {
                None => return Err(err("the face element has no \"vertex_indices\" list".into())),
                Some(Property { kind: Kind::List { item, .. }, .. }) if !item.is_int() => {
                    return Err(err("vertex indices must have an integer type".into()));
                }
                _ => {}
            },
            _ => {}
        }
    }
    if vertex.is_none() {
        return Err(Error::file(file, "the file has no \"vertex\" element"));
    }
    Ok(())
}

/// Which vertex attribute a property fills.
#[derive(Clone, Copy)]
enum Slot {
    Pos(usize),
    Normal(usize),
    Uv(usize),
    Skip,
}

type ReadError = (u32, String);

fn read_elements<R: Values>(
    r: &mut R,
    elements: &[Element],
    body_len: usize,
    vertex_count: u64,
    flip_tex_coords: bool,
    out: &mut MeshData,
) -> std::result::Result<(), ReadError> {
    for el in elements {
        r.start_element(el.line);
        let at = |r: &R, msg: String| (r.line(), msg);
        // Never reserve more than the data could hold (a corrupt count must not allocate).
        let cap = el.count.min(body_len as u64) as usize;
        match el.name.as_str() {
            "vertex" => read_vertices(r, el, cap, flip_tex_coords, out).map_err(|m| at(r, m))?,
            "face" => read_faces(r, el, cap, vertex_count, out).map_err(|m| at(r, m))?,
            _ => {
                for _ in 0..el.count {
                    for p in &el.props {
                        skip(r, &p.kind).map_err(|m| at(r, format!("element \"{}\": {m}", el.name)))?;
                    }
                }
            }
        }
    }
    Ok(())
}

fn skip<R: Values>(r: &mut R, kind: &Kind) -> std::result::Result<(), String> {
    match *kind {
        Kind::Scalar(t) => {
            r.float(t)?;
        }
        Kind::List { count, item } => {
            let n = r.int(count)?;
            if !(0..=MAX_POLYGON).contains(&n) {
                return Err(format!("a list has {n} entries: the file is corrupt"));
            }
            for _ in 0..n {
                r.float(item)?;
            }
        }
    }
    Ok(())
}

fn read_vertices<R: Values>(
    r: &mut R,
    el: &Element,
    cap: usize,
    flip_tex_coords: bool,
    out: &mut MeshData,
) -> std::result::Result<(), String> {
    let slots: Vec<Slot> = el
        .props
        .iter()
        .map(|p| match (&p.kind, p.name.as_str()) {
            (Kind::Scalar(_), "x") => Slot::Pos(0),
            (Kind::Scalar(_), "y") => Slot::Pos(1),
            (Kind::Scalar(_), "z") => Slot::Pos(2),
            (Kind::Scalar(_), "nx") => Slot::Normal(0),
            (Kind::Scalar(_), "ny") => Slot::Normal(1),
            (Kind::Scalar(_), "nz") => Slot::Normal(2),
            (Kind::Scalar(_), "u" | "s" | "texture_u" | "texture_s") => Slot::Uv(0),
            (Kind::Scalar(_), "v" | "t" | "texture_v" | "texture_t") => Slot::Uv(1),
            _ => Slot::Skip,
        })
        .collect();
    let has = |f: &dyn Fn(Slot) -> bool| slots.iter().any(|s| f(*s));
    let has_normals = (0..3).all(|i| has(&|s| matches!(s, Slot::Normal(j) if j == i)));
    let has_uvs = (0..2).all(|i| has(&|s| matches!(s, Slot::Uv(j) if j == i)));
    out.positions.reserve(cap);
    if has_normals {
        out.normals.reserve(cap);
    }
    if has_uvs {
        out.uvs.reserve(cap);
    }
    for v in 0..el.count {
        let (mut p, mut n, mut uv) = ([0.0f32; 3], [0.0f32; 3], [0.0f32; 2]);
        for (prop, slot) in el.props.iter().zip(&slots) {
            match (slot, &prop.kind) {
                (Slot::Pos(i), Kind::Scalar(t)) => p[*i] = r.float(*t)? as f32,
                (Slot::Normal(i), Kind::Scalar(t)) => n[*i] = r.float(*t)? as f32,
                (Slot::Uv(i), Kind::Scalar(t)) => uv[*i] = r.float(*t)? as f32,
                (_, kind) => skip(r, kind)?,
            }
        }
        let p = Vec3::from_array(p);
        if !p.is_finite() {
            return Err(format!("vertex {v} has a non-finite position"));
        }
        out.positions.push(p);
        if has_normals {
            let n = Vec3::from_array(n);
            if !n.is_finite() {
                return Err(format!("vertex {v} has a non-finite normal"));
            }
            out.normals.push(n);
        }
        if has_uvs {
            if !(uv[0].is_finite() && uv[1].is_finite()) {
                return Err(format!("vertex {v} has non-finite texture coordinates"));
            }
            out.uvs.push(Vec2::new(uv[0], if flip_tex_coords { 1.0 - uv[1] } else { uv[1] }));
        }
    }
    Ok(())
}

fn read_faces<R: Values>(
    r: &mut R,
    el: &Element,
    cap: usize,
    vertex_count: u64,
    out: &mut MeshData,
) -> std::result::Result<(), String> {
    let index_prop =
        el.props.iter().position(is_index_list).ok_or("the face element has no \"vertex_indices\" list")?;
    out.triangles.reserve(cap);
    for f in 0..el.count {
        for (k, prop) in el.props.iter().enumerate() {
            let Kind::List { count, item } = prop.kind else {
                skip(r, &prop.kind)?;
                continue;
            };
            if k != index_prop {
                skip(r, &prop.kind)?;
                continue;
            }
            let n = r.int(count)?;
            if !(0..=MAX_POLYGON).contains(&n) {
                return Err(format!("face {f} has {n} corners: the file is corrupt"));
            }
            let (mut first, mut prev) = (0u32, 0u32);
            for c in 0..n {
                let i = r.int(item)?;
                if i < 0 || i as u64 >= vertex_count {
                    return Err(format!("face {f} refers to vertex {i}, but there are {vertex_count} vertices"));
                }
                let i = i as u32;
                match c {
                    0 => first = i,
                    1 => {}
                    _ => out.triangles.push([first, prev, i]),
                }
                prev = i;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(format: &str, nv: usize, nf: usize, extra_vertex_props: &str) -> String {
        format!(
            "ply\nformat {format} 1.0\ncomment hi\nelement vertex {nv}\nproperty float x\nproperty float y\n\
             property float z\n{extra_vertex_props}element face {nf}\nproperty list uchar int vertex_indices\n\
             property uchar flags\nend_header\n"
        )
    }

    #[test]
    fn ascii_with_normals_uvs_and_quads() {
        let text = format!(
            "{}0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n4 0 1 2 3 7\n3 0 1 2 0\n",
            header(
                "ascii",
                4,
                2,
                "property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\n"
            )
        );
        let m = parse(text.as_bytes(), Path::new("m.ply"), false).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert_eq!(m.normals[3], Vec3::Z);
        assert_eq!(m.uvs[3], Vec2::new(0.0, 1.0));
        let m = parse(text.as_bytes(), Path::new("m.ply"), true).unwrap();
        assert_eq!(m.uvs[3], Vec2::new(0.0, 0.0));
    }

    fn binary(big: bool, skip_last_bytes: usize, bad_index: bool) -> Vec<u8> {
        let mut d =
            header(if big { "binary_big_endian" } else { "binary_little_endian" }, 3, 1, "property uchar red\n")
                .into_bytes();
        let f = |v: f32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        let i = |v: i32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        for p in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            for c in p {
                d.extend(f(c));
            }
            d.push(200);
        }
        d.push(3);
        for v in [0, 1, if bad_index { 3 } else { 2 }] {
            d.extend(i(v));
        }
        d.push(0);
        d.truncate(d.len() - skip_last_bytes);
        d
    }

    #[test]
    fn binary_both_endians() {
        for big in [false, true] {
            let m = parse(&binary(big, 0, false), Path::new("m.ply"), false).unwrap();
            assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
            assert_eq!(m.triangles, vec![[0, 1, 2]]);
            assert!(m.normals.is_empty() && m.uvs.is_empty());
        }
    }

    #[test]
    fn errors() {
        let e = parse(&binary(false, 3, false), Path::new("m.ply"), false).unwrap_err().to_string();
        assert!(e.starts_with("m.ply:9: ") && e.contains("truncated"), "{e}");
        let e = parse(&binary(true, 0, true), Path::new("m.ply"), false).unwrap_err().to_string();
        assert!(e.starts_with("m.ply:9: ") && e.contains("vertex 3"), "{e}");
        let bad_ascii = format!("{}0 0 0\n1 0 0\n0 1 0\n3 0 1 -1 0\n", header("ascii", 3, 1, ""));
        let e = parse(bad_ascii.as_bytes(), Path::new("m.ply"), false).unwrap_err().to_string();
        assert!(e.starts_with("m.ply:15: ") && e.contains("vertex -1"), "{e}");
        let short_ascii = format!("{}0 0 0\n1 0 0\n0 1", header("ascii", 3, 1, ""));
        let e = parse(short_ascii.as_bytes(), Path::new("m.ply"), false).unwrap_err().to_string();
        assert!(e.starts_with("m.ply:14: ") && e.contains("truncated"), "{e}");
        for (data, want) in [
            (&b""[..], "m.ply:1: not a PLY file"),
            (&b"\x89PNG\r\n\x1a\n\x00\x00"[..], "m.ply:1: not a PLY file"),
            (&b"ply\nformat ascii 1.0\nelement vertex 3\n"[..], "m.ply:4: the header does not end"),
            (&b"ply\nformat ascii 1.0\nelement vertex x\n"[..], "m.ply:3: could not parse"),
            (&b"ply\nformat ascii 1.0\nproperty float x\n"[..], "m.ply:3:"),
            (&b"ply\nformat text 1.0\n"[..], "m.ply:2: unknown PLY format"),
            (&b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n"[..], "m.ply:4: unknown property type"),
            (&b"ply\nformat ascii 1.0\nwhatever\n"[..], "m.ply:3: unknown header keyword"),
            (&b"ply\nelement vertex 1\nend_header\n"[..], "no \"format\""),
            (
                &b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"[..],
                "m.ply:3: the vertex element has no \"y\"",
            ),
            (
                &b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\x00\x00"[..],
                "m.ply:3: the binary data ends early",
            ),
        ] {
            let e = parse(data, Path::new("m.ply"), false).unwrap_err().to_string();
            assert!(e.contains(want), "{data:?}: {e}");
        }
    }

    #[test]
    fn large_binary_loads_fast() {
        let n = 400_000u32;
        let mut d = format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
            n - 2
        )
        .into_bytes();
        for i in 0..n {
            for c in [i as f32, (i % 7) as f32, 1.0] {
                d.extend(c.to_le_bytes());
            }
        }
        for i in 0..n - 2 {
            d.push(3);
            for v in [i, i + 1, i + 2] {
                d.extend(v.to_le_bytes());
            }
        }
        let t = std::time::Instant::now();
        let m = parse(&d, Path::new("m.ply"), false).unwrap();
        assert_eq!(m.triangles.len(), (n - 2) as usize);
        assert!(t.elapsed().as_secs_f32() < 1.0, "{:?}", t.elapsed());
    }
}
