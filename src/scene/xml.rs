//! The Mitsuba 3 XML reader: turns a scene file into the [`Node`] tree of
//! [`crate::params::node`], with Mitsuba's semantics for `$parameters`, `<default>`, `<ref>`,
//! `<include>` and `<transform>`.
//!
//! What plugins mean is not decided here; this module only checks that the file is
//! well-formed: known tags, required attributes present, numbers that parse and are finite,
//! references that resolve, ids declared once.

use crate::error::{Error, Location, Result};
use crate::math::transform::look_at;
use crate::params::node::{Node, Property, Value};
use glam::{DMat3, DMat4, DVec3, Vec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Elements that declare plugin objects.
pub(super) const OBJECT_TAGS: [&str; 9] =
    ["integrator", "sensor", "film", "rfilter", "sampler", "shape", "bsdf", "texture", "emitter"];

/// Elements that declare properties.
const PROPERTY_TAGS: [&str; 10] =
    ["boolean", "integer", "float", "string", "rgb", "spectrum", "point", "vector", "transform", "ref"];

/// Elements allowed only inside `<transform>`.
const TRANSFORM_OPS: [&str; 5] = ["translate", "rotate", "scale", "matrix", "lookat"];

/// Mitsuba's limit on nested `<include>`s.
const MAX_INCLUDE_DEPTH: usize = 15;

/// Deeper element nesting than this is refused (no real scene comes close; it keeps the
/// recursive reader's stack bounded on hostile input).
const MAX_ELEMENT_DEPTH: usize = 100;

/// Reads a scene file. `params` are the `-D name=value` substitutions.
pub fn parse_file(path: &Path, params: &[(String, String)]) -> Result<Arc<Node>> {
    let text = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read scene file: {e}")))?;
    let text = String::from_utf8(text).map_err(|e| {
        let line = line_of_offset(e.as_bytes(), e.utf8_error().valid_up_to());
        Error::line(path, line, "the file is not valid UTF-8 text")
    })?;
    parse_str(&text, path, params)
}

/// Reads scene XML held in memory; `file` names it in messages and relative paths resolve
/// against its directory.
pub fn parse_str(xml: &str, file: &Path, params: &[(String, String)]) -> Result<Arc<Node>> {
    let root_dir = file.parent().unwrap_or_else(|| Path::new(".")).to_path_buf();
    let mut parser = Parser { params: Vec::new(), ids: HashMap::new(), include_stack: vec![canonical(file)], root_dir };
    for (k, v) in params {
        parser.add_param(k, v);
    }
    parser.parse_root(xml, file)
}

/// 1-based line of a byte offset.
fn line_of_offset(bytes: &[u8], offset: usize) -> u32 {
    let end = offset.min(bytes.len());
    (bytes[..end].iter().filter(|&&b| b == b'\n').count() + 1) as u32
}

/// The path used to recognise a file already being included (falls back to the path as given
/// for files that do not exist on disk, such as in-memory scenes).
fn canonical(p: &Path) -> PathBuf {
    p.canonicalize().unwrap_or_else(|_| p.to_path_buf())
}

/// One parsed document and how to map its byte offsets to lines.
struct Source<'a, 'input> {
    file: Arc<PathBuf>,
    doc: &'a roxmltree::Document<'input>,
    line_starts: Vec<usize>,
}

impl Source<'_, '_> {
    fn loc(&self, node: roxmltree::Node) -> Location {
        self.loc_at(node.range().start)
    }

    fn loc_at(&self, pos: usize) -> Location {
        let line = self.line_starts.partition_point(|&s| s <= pos);
        Location::new(self.file.clone(), line as u32)
    }
}

/// Blanks the dashes inside comments: XML forbids `--` there, but Mitsuba's parser (pugixml)
/// accepts it, and scene files use it (`<!-- render with --spp 64 -->`). Byte offsets and
/// lines are unchanged.
fn relax_comments(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("<!--") {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    let mut any_cdata = text.contains("<![CDATA[");
    loop {
        let comment = rest.find("<!--");
        let cdata = if any_cdata { rest.find("<![CDATA[") } else { None };
        any_cdata = cdata.is_some();
        match (comment, cdata) {
            // CDATA first: copied verbatim up to its end.
            (c, Some(d)) if c.is_none_or(|c| d < c) => {
                let end = rest[d..].find("]]>").map_or(rest.len(), |e| d + e + 3);
                out.push_str(&rest[..end]);
                rest = &rest[end..];
            }
            (Some(c), _) => {
                let body = c + 4;
                let end = rest[body..].find("-->").map_or(rest.len(), |e| body + e);
                out.push_str(&rest[..body]);
                out.extend(rest[body..end].chars().map(|ch| if ch == '-' { ' ' } else { ch }));
                rest = &rest[end..];
                if let Some(r) = rest.strip_prefix("-->") {
                    out.push_str("-->");
                    rest = r;
                }
            }
            _ => {
                out.push_str(rest);
                return std::borrow::Cow::Owned(out);
            }
        }
    }
}

/// Parses `text` as XML, turning syntax errors into one-line messages at the right line.
fn parse_document<'i>(text: &'i str, file: &Path) -> Result<roxmltree::Document<'i>> {
    let opts = roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() };
    roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
        use roxmltree::Error as X;
        let last_line = (text.bytes().filter(|&b| b == b'\n').count() + usize::from(!text.ends_with('\n'))).max(1);
        match e {
            X::NoRootNode => Error::line(file, 1, "the file contains no XML element (empty file?)"),
            X::UnclosedRootNode | X::UnexpectedEndOfStream => {
                Error::line(file, last_line as u32, "unexpected end of file: the XML is truncated")
            }
            other => Error::line(file, other.pos().row, format!("XML syntax error: {other}")),
        }
    })
}

/// The substituted attributes of one element.
struct Attrs {
    tag: String,
    items: Vec<(String, String)>,
    loc: Location,
}

impl Attrs {
    fn get(&self, name: &str) -> Option<&str> {
        self.items.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }

    fn req(&self, name: &str) -> Result<&str> {
        self.get(name)
            .ok_or_else(|| Error::at(&self.loc, format!("<{}> is missing the attribute \"{name}\"", self.tag)))
    }

    /// Fails on any attribute not in `allowed`.
    fn check(&self, allowed: &[&str]) -> Result<()> {
        for (k, _) in &self.items {
            if !allowed.contains(&k.as_str()) {
                return Err(Error::at(&self.loc, format!("unexpected attribute \"{k}\" in <{}>", self.tag)));
            }
        }
        Ok(())
    }

    fn err(&self, msg: impl std::fmt::Display) -> Error {
        Error::at(&self.loc, format!("<{}>: {msg}", self.tag))
    }

    /// A finite float.
    fn float(&self, text: &str) -> Result<f64> {
        let t = text.trim();
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.err(format!("the value \"{text}\" is not a finite number"))),
            Err(_) => Err(self.err(format!("could not parse the number \"{text}\""))),
        }
    }

    /// A list of finite floats separated by commas and/or white space.
    fn floats(&self, text: &str) -> Result<Vec<f64>> {
        tokens(text).map(|t| self.float(t)).collect()
    }

    /// `value="v"` or `value="x y z"`, or separate `x`, `y`, `z` (missing ones `default`;
    /// with `all`, all three are required).
    fn xyz(&self, default: f64, all: bool) -> Result<DVec3> {
        if let Some(v) = self.get("value") {
            if self.get("x").is_some() || self.get("y").is_some() || self.get("z").is_some() {
                return Err(self.err("cannot mix the \"value\" and \"x\"/\"y\"/\"z\" attributes"));
            }
            return match self.floats(v)?.as_slice() {
                [a] => Ok(DVec3::splat(*a)),
                [a, b, c] => Ok(DVec3::new(*a, *b, *c)),
                _ => Err(self.err(format!("\"value\" must hold 1 or 3 numbers, got \"{v}\""))),
            };
        }
        let mut out = [default; 3];
        for (i, k) in ["x", "y", "z"].iter().enumerate() {
            match self.get(k) {
                Some(v) => out[i] = self.float(v)?,
                None if all => return Err(self.err(format!("missing the attribute \"{k}\" (or \"value\")"))),
                None => {}
            }
        }
        Ok(DVec3::from_array(out))
    }

    /// A named attribute holding exactly three numbers.
    fn vec3(&self, name: &str) -> Result<DVec3> {
        let v = self.req(name)?;
        match self.floats(v)?.as_slice() {
            [a, b, c] => Ok(DVec3::new(*a, *b, *c)),
            _ => Err(self.err(format!("\"{name}\" must hold exactly 3 numbers, got \"{v}\""))),
        }
    }
}

/// Splits a list of numbers on commas and white space.
fn tokens(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| c == ',' || c.is_whitespace()).filter(|t| !t.is_empty())
}

struct Parser {
    /// `$name` substitutions, longest name first.
    params: Vec<(String, String)>,
    /// Objects declared with an `id`, so far.
    ids: HashMap<String, Arc<Node>>,
    /// Files being read, outermost first (to refuse include cycles).
    include_stack: Vec<PathBuf>,
    /// Directory of the scene file, where Mitsuba looks for included files.
    root_dir: PathBuf,
}

impl Parser {
    /// Adds a parameter unless one of that name exists (a `-D` value beats a `<default>`).
    fn add_param(&mut self, name: &str, value: &str) {
        if name.is_empty() || self.params.iter().any(|(k, _)| k == name) {
            return;
        }
        self.params.push((name.to_string(), value.to_string()));
        // Longest first, so that "$spp" does not eat the start of "$spp_max".
        self.params.sort_by_key(|(k, _)| std::cmp::Reverse(k.len()));
    }

    /// Reads an element's attributes, substituting `$parameters` in every value.
    fn attrs(&self, src: &Source, e: roxmltree::Node) -> Result<Attrs> {
        let loc = src.loc(e);
        let mut items = Vec::new();
        for a in e.attributes() {
            let mut value = a.value().to_string();
            if value.contains('$') {
                for (k, v) in &self.params {
                    let key = format!("${k}");
                    if value.contains(&key) {
                        value = value.replace(&key, v);
                    }
                }
                if let Some(i) = value.find('$') {
                    let name: String =
                        value[i + 1..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                    return Err(Error::at(
                        &loc,
                        format!(
                            "undefined parameter \"${name}\" in attribute \"{}\" of <{}> (pass it with -D {name}=... or declare a <default>)",
                            a.name(),
                            e.tag_name().name()
                        ),
                    ));
                }
            }
            items.push((a.name().to_string(), value));
        }
        Ok(Attrs { tag: e.tag_name().name().to_string(), items, loc })
    }

    fn parse_root(&mut self, text: &str, file: &Path) -> Result<Arc<Node>> {
        let text = relax_comments(text);
        let text = text.as_ref();
        let doc = parse_document(text, file)?;
        let src = Source { file: Arc::new(file.to_path_buf()), doc: &doc, line_starts: line_starts(text) };
        let root = src.doc.root_element();
        let a = self.attrs(&src, root)?;
        if a.tag != "scene" {
            return Err(Error::at(&a.loc, format!("the root element must be <scene>, not <{}>", a.tag)));
        }
        a.check(&["version"])?;
        check_version(&a, a.req("version")?)?;
        let mut node = Node::new("scene", "", a.loc.clone());
        self.parse_children(&src, root, &mut node, 1)?;
        Ok(Arc::new(node))
    }

    /// Reads the content of an object element into `target`.
    fn parse_children(&mut self, src: &Source, e: roxmltree::Node, target: &mut Node, depth: usize) -> Result<()> {
        if depth > MAX_ELEMENT_DEPTH {
            return Err(Error::at(&src.loc(e), format!("elements are nested more than {MAX_ELEMENT_DEPTH} deep")));
        }
        for c in e.children() {
            match c.node_type() {
                roxmltree::NodeType::Element => self.parse_element(src, c, target, depth)?,
                roxmltree::NodeType::Text => check_blank(src, c)?,
                _ => {}
            }
        }
        Ok(())
    }

    fn parse_element(&mut self, src: &Source, e: roxmltree::Node, target: &mut Node, depth: usize) -> Result<()> {
        let a = self.attrs(src, e)?;
        let tag = a.tag.as_str();
        if OBJECT_TAGS.contains(&tag) {
            a.check(&["type", "id", "name"])?;
            let plugin = a.req("type")?;
            let mut node = Node::new(tag, plugin, a.loc.clone());
            if let Some(id) = a.get("id") {
                self.check_new_id(&a, id)?;
                node.id = Some(id.to_string());
            }
            self.parse_children(src, e, &mut node, depth + 1)?;
            let node = Arc::new(node);
            if let Some(id) = &node.id {
                self.check_new_id(&a, id)?;
                self.ids.insert(id.clone(), node.clone());
            }
            return add_object(target, &a, node);
        }
        if PROPERTY_TAGS.contains(&tag) {
            if tag == "transform" {
                a.check(&["name"])?;
                let name = property_name(&a)?;
                let m = self.parse_transform(src, e)?;
                target.props.push(Property { name, value: Value::Transform(m), loc: a.loc.clone() });
                return Ok(());
            }
            no_element_children(src, e, &a)?;
            if tag == "ref" {
                a.check(&["id", "name"])?;
                let id = a.req("id")?;
                let node = self.ids.get(id).cloned().ok_or_else(|| {
                    a.err(format!(
                        "undefined reference to id \"{id}\" (objects must be declared before they are referenced)"
                    ))
                })?;
                return add_object(target, &a, node);
            }
            let value = property_value(&a)?;
            let name = property_name(&a)?;
            target.props.push(Property { name, value, loc: a.loc.clone() });
            return Ok(());
        }
        match tag {
            "default" => {
                no_element_children(src, e, &a)?;
                a.check(&["name", "value"])?;
                let name = a.req("name")?;
                if name.is_empty() {
                    return Err(a.err("the name must not be empty"));
                }
                let value = a.req("value")?.to_string();
                self.add_param(name, &value);
                Ok(())
            }
            "alias" => {
                no_element_children(src, e, &a)?;
                a.check(&["id", "as"])?;
                let from = a.req("id")?;
                let to = a.req("as")?;
                let node = self
                    .ids
                    .get(from)
                    .cloned()
                    .ok_or_else(|| a.err(format!("undefined reference to id \"{from}\"")))?;
                self.check_new_id(&a, to)?;
                self.ids.insert(to.to_string(), node);
                Ok(())
            }
            "include" => {
                no_element_children(src, e, &a)?;
                a.check(&["filename"])?;
                self.include(&a, target, depth)
            }
            "scene" => Err(a.err("<scene> can only be the root element")),
            t if TRANSFORM_OPS.contains(&t) => Err(a.err("transform operations can only occur inside a <transform>")),
            t => Err(Error::at(&a.loc, format!("unknown tag <{t}>"))),
        }
    }

    fn check_new_id(&self, a: &Attrs, id: &str) -> Result<()> {
        if id.is_empty() {
            return Err(a.err("an id must not be empty"));
        }
        if id.starts_with('_') {
            return Err(a.err(format!("invalid id \"{id}\": leading underscores are reserved")));
        }
        if let Some(prev) = self.ids.get(id) {
            return Err(a.err(format!("duplicate id \"{id}\" (first declared at {})", prev.loc)));
        }
        Ok(())
    }

    /// `<include filename="..."/>`: the included `<scene>`'s content joins `target`.
    fn include(&mut self, a: &Attrs, target: &mut Node, depth: usize) -> Result<()> {
        let name = a.req("filename")?;
        let rel = Path::new(name);
        let mut path = if rel.is_absolute() { rel.to_path_buf() } else { a.loc.dir().join(rel) };
        // Mitsuba resolves against the scene file's directory: accept that too.
        if !path.exists() && self.root_dir.join(rel).exists() {
            path = self.root_dir.join(rel);
        }
        if self.include_stack.len() > MAX_INCLUDE_DEPTH {
            return Err(a.err(format!("includes are nested more than {MAX_INCLUDE_DEPTH} deep")));
        }
        let bytes = std::fs::read(&path)
            .map_err(|e| a.err(format!("cannot read the included file \"{}\": {e}", path.display())))?;
        let canon = canonical(&path);
        if self.include_stack.contains(&canon) {
            return Err(a.err(format!("include cycle: \"{}\" is already being read", path.display())));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            let line = line_of_offset(e.as_bytes(), e.utf8_error().valid_up_to());
            Error::line(&path, line, "the file is not valid UTF-8 text")
        })?;
        self.include_stack.push(canon);
        let r = self.parse_included(&text, &path, target, depth);
        self.include_stack.pop();
        r
    }

    fn parse_included(&mut self, text: &str, path: &Path, target: &mut Node, depth: usize) -> Result<()> {
        let text = relax_comments(text);
        let text = text.as_ref();
        let doc = parse_document(text, path)?;
        let src = Source { file: Arc::new(path.to_path_buf()), doc: &doc, line_starts: line_starts(text) };
        let root = src.doc.root_element();
        if root.tag_name().name() == "scene" {
            let a = self.attrs(&src, root)?;
            a.check(&["version"])?;
            if let Some(v) = a.get("version") {
                check_version(&a, v)?;
            }
            self.parse_children(&src, root, target, depth + 1)
        } else {
            self.parse_element(&src, root, target, depth + 1)
        }
    }

    /// Composes the operations of a `<transform>` in document order, each applied after the
    /// ones before it. Done in double precision, as Mitsuba's parser does.
    fn parse_transform(&self, src: &Source, e: roxmltree::Node) -> Result<glam::Mat4> {
        let mut m = DMat4::IDENTITY;
        let loc = src.loc(e);
        for c in e.children() {
            match c.node_type() {
                roxmltree::NodeType::Element => {}
                roxmltree::NodeType::Text => {
                    check_blank(src, c)?;
                    continue;
                }
                _ => continue,
            }
            let a = self.attrs(src, c)?;
            no_element_children(src, c, &a)?;
            let op = match a.tag.as_str() {
                "translate" => {
                    a.check(&["value", "x", "y", "z"])?;
                    DMat4::from_translation(a.xyz(0.0, false)?)
                }
                "scale" => {
                    a.check(&["value", "x", "y", "z"])?;
                    DMat4::from_scale(a.xyz(1.0, false)?)
                }
                "rotate" => {
                    a.check(&["value", "x", "y", "z", "angle"])?;
                    let axis = a.xyz(0.0, false)?;
                    let angle = a.float(a.req("angle")?)?;
                    if axis.length_squared() == 0.0 {
                        return Err(a.err("the rotation axis is zero"));
                    }
                    DMat4::from_axis_angle(axis.normalize(), angle.to_radians())
                }
                "matrix" => {
                    a.check(&["value"])?;
                    let v = a.floats(a.req("value")?)?;
                    match v.len() {
                        // Row-major in the file; glam is column-major.
                        16 => DMat4::from_cols_slice(&v).transpose(),
                        9 => DMat4::from_mat3(DMat3::from_cols_slice(&v).transpose()),
                        n => return Err(a.err(format!("expected 16 or 9 numbers, got {n}"))),
                    }
                }
                "lookat" => {
                    a.check(&["origin", "target", "up"])?;
                    let origin = a.vec3("origin")?;
                    let target = a.vec3("target")?;
                    let up = if a.get("up").is_some() { a.vec3("up")? } else { DVec3::ZERO };
                    look_at(origin, target, up).ok_or_else(|| {
                        a.err("invalid lookat transformation (origin equals target, or up is parallel to the view direction)")
                    })?
                }
                t if OBJECT_TAGS.contains(&t) || PROPERTY_TAGS.contains(&t) => {
                    return Err(a.err("a <transform> can only contain transform operations"));
                }
                t => return Err(Error::at(&a.loc, format!("unknown tag <{t}>"))),
            };
            m = op * m;
            if !m.is_finite() {
                return Err(a.err("the transform is not finite"));
            }
        }
        let f = m.as_mat4();
        if !f.is_finite() {
            return Err(Error::at(&loc, "<transform>: the transform overflows single precision"));
        }
        Ok(f)
    }
}

/// Byte offsets at which lines start.
fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0).chain(text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i + 1)).collect()
}

/// Text between elements must be white space.
fn check_blank(src: &Source, t: roxmltree::Node) -> Result<()> {
    match t.text() {
        Some(s) if !s.trim().is_empty() => {
            let shown: String = s.trim().chars().take(40).collect();
            // Point at the text itself, not at the line break before it.
            let r = t.range();
            let raw = src.doc.input_text().get(r.clone()).unwrap_or("");
            // (Text merged with a CDATA section may cover only the blank part.)
            let skip = raw.find(|c: char| !c.is_whitespace()).unwrap_or(raw.len());
            Err(Error::at(&src.loc_at(r.start + skip), format!("unexpected text \"{shown}\"")))
        }
        _ => Ok(()),
    }
}

fn no_element_children(src: &Source, e: roxmltree::Node, a: &Attrs) -> Result<()> {
    for c in e.children() {
        if c.is_element() {
            return Err(Error::at(&src.loc(c), format!("<{}> cannot occur inside <{}>", c.tag_name().name(), a.tag)));
        }
        if c.is_text() {
            check_blank(src, c)?;
        }
    }
    Ok(())
}

fn check_version(a: &Attrs, v: &str) -> Result<()> {
    let parts: Vec<&str> = v.split(['.', ' ']).filter(|p| !p.is_empty()).collect();
    if parts.len() != 3 || parts.iter().any(|p| p.parse::<u32>().is_err()) {
        return Err(a.err(format!("could not parse the version number \"{v}\" (expected e.g. \"3.0.0\")")));
    }
    Ok(())
}

fn property_name(a: &Attrs) -> Result<String> {
    let name = a.req("name")?;
    if name.is_empty() {
        return Err(a.err("the name must not be empty"));
    }
    if name.starts_with('_') {
        return Err(a.err(format!("invalid name \"{name}\": leading underscores are reserved")));
    }
    Ok(name.to_string())
}

/// Adds an object under its `name` (a property) or, unnamed, as a child.
fn add_object(target: &mut Node, a: &Attrs, node: Arc<Node>) -> Result<()> {
    if a.get("name").is_some() {
        let name = property_name(a)?;
        target.props.push(Property { name, value: Value::Object(node), loc: a.loc.clone() });
    } else {
        target.children.push(node);
    }
    Ok(())
}

/// The value of a plain property element.
fn property_value(a: &Attrs) -> Result<Value> {
    let tag = a.tag.as_str();
    Ok(match tag {
        "string" => {
            a.check(&["name", "value"])?;
            Value::String(a.req("value")?.to_string())
        }
        "float" => {
            a.check(&["name", "value"])?;
            Value::Float(a.float(a.req("value")?)?)
        }
        "integer" => {
            a.check(&["name", "value"])?;
            let v = a.req("value")?;
            Value::Integer(v.trim().parse::<i64>().map_err(|_| a.err(format!("could not parse the integer \"{v}\"")))?)
        }
        "boolean" => {
            a.check(&["name", "value"])?;
            let v = a.req("value")?;
            match v.trim().to_ascii_lowercase().as_str() {
                "true" => Value::Boolean(true),
                "false" => Value::Boolean(false),
                _ => return Err(a.err(format!("could not parse the boolean \"{v}\" (must be \"true\" or \"false\")"))),
            }
        }
        "rgb" => {
            a.check(&["name", "value"])?;
            let v = a.req("value")?;
            match a.floats(v)?.as_slice() {
                [g] => Value::Rgb(Vec3::splat(*g as f32)),
                [r, g, b] => Value::Rgb(Vec3::new(*r as f32, *g as f32, *b as f32)),
                _ => return Err(a.err(format!("expected one or three values, got \"{v}\""))),
            }
        }
        "spectrum" => {
            a.check(&["name", "value", "filename"])?;
            if a.get("filename").is_some() {
                return Err(a.err("spectra from files are not supported (dynadog renders in RGB)"));
            }
            let v = a.req("value")?;
            match a.floats(v) {
                // A constant spectrum is a uniform grey in RGB mode.
                Ok(list) if list.len() == 1 => Value::Rgb(Vec3::splat(list[0] as f32)),
                _ => {
                    return Err(a.err(format!("only constant spectra (a single value) are supported, got \"{v}\"")));
                }
            }
        }
        "point" | "vector" => {
            a.check(&["name", "value", "x", "y", "z"])?;
            let v = a.xyz(0.0, true)?.as_vec3();
            if !v.is_finite() {
                return Err(a.err("the value overflows single precision"));
            }
            if tag == "point" { Value::Point(v) } else { Value::Vector(v) }
        }
        _ => return Err(Error::at(&a.loc, format!("unknown tag <{tag}>"))),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat4;

    fn parse(xml: &str) -> Result<Arc<Node>> {
        parse_str(xml, Path::new("/virtual/scene.xml"), &[])
    }

    fn parse_p(xml: &str, params: &[(&str, &str)]) -> Result<Arc<Node>> {
        let p: Vec<(String, String)> = params.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        parse_str(xml, Path::new("/virtual/scene.xml"), &p)
    }

    fn err(xml: &str) -> String {
        parse(xml).expect_err("expected an error").to_string()
    }

    fn transform_of(xml_ops: &str) -> Mat4 {
        let xml = format!(
            "<scene version=\"3.0.0\"><shape type=\"obj\"><transform name=\"to_world\">{xml_ops}</transform></shape></scene>"
        );
        let root = parse(&xml).unwrap();
        match &root.children[0].props[0].value {
            Value::Transform(m) => *m,
            v => panic!("not a transform: {v:?}"),
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn properties_and_nesting() {
        let root = parse(
            r#"<?xml version="1.0"?>
            <!-- comment -->
            <scene version="3.0.0">
                <bsdf type="diffuse" id="white">
                    <rgb name="reflectance" value="0.1, 0.2 0.3"/>
                </bsdf>
                <shape type="sphere">
                    <float name="radius" value="2.5"/>
                    <integer name="n" value="-3"/>
                    <boolean name="flip_normals" value="TRUE"/>
                    <string name="s" value="hello"/>
                    <point name="center" x="1" y="2" z="3"/>
                    <vector name="v" value="4"/>
                    <rgb name="grey" value="0.5"/>
                    <texture name="reflectance" type="checkerboard"/>
                    <ref id="white"/>
                    <ref name="named" id="white"/>
                </shape>
            </scene>"#,
        )
        .unwrap();
        assert_eq!(root.kind, "scene");
        assert_eq!(root.children.len(), 2);
        let bsdf = &root.children[0];
        assert_eq!((bsdf.kind.as_str(), bsdf.plugin.as_str(), bsdf.id.as_deref()), ("bsdf", "diffuse", Some("white")));
        assert!(matches!(bsdf.props[0].value, Value::Rgb(v) if close(v, Vec3::new(0.1, 0.2, 0.3))));
        let shape = &root.children[1];
        assert_eq!(shape.loc.line, 7);
        let p = |n: &str| &shape.props.iter().find(|p| p.name == n).unwrap().value;
        assert!(matches!(p("radius"), Value::Float(v) if *v == 2.5));
        assert!(matches!(p("n"), Value::Integer(-3)));
        assert!(matches!(p("flip_normals"), Value::Boolean(true)));
        assert!(matches!(p("s"), Value::String(s) if s == "hello"));
        assert!(matches!(p("center"), Value::Point(v) if *v == Vec3::new(1.0, 2.0, 3.0)));
        assert!(matches!(p("v"), Value::Vector(v) if *v == Vec3::splat(4.0)));
        assert!(matches!(p("grey"), Value::Rgb(v) if *v == Vec3::splat(0.5)));
        assert!(matches!(p("reflectance"), Value::Object(o) if o.plugin == "checkerboard"));
        // The reference is the very same node, shared.
        assert_eq!(shape.children.len(), 1);
        assert!(Arc::ptr_eq(&shape.children[0], bsdf));
        assert!(matches!(p("named"), Value::Object(o) if Arc::ptr_eq(o, bsdf)));
    }

    #[test]
    fn transforms_compose_in_document_order() {
        // translate then scale: the scale applies after, so it scales the translation too.
        let m = transform_of(r#"<translate x="1"/><scale value="2"/>"#);
        assert!(close(m.transform_point3(Vec3::ZERO), Vec3::new(2.0, 0.0, 0.0)));
        let m = transform_of(r#"<scale value="2"/><translate x="1"/>"#);
        assert!(close(m.transform_point3(Vec3::ZERO), Vec3::new(1.0, 0.0, 0.0)));
        // Missing components: 0 for translate, 1 for scale.
        let m = transform_of(r#"<translate y="3"/><scale z="4"/>"#);
        assert!(close(m.transform_point3(Vec3::ONE), Vec3::new(1.0, 4.0, 4.0)));
        let m = transform_of(r#"<translate value="1 2 3"/><scale value="1, 2, 3"/>"#);
        assert!(close(m.transform_point3(Vec3::ZERO), Vec3::new(1.0, 4.0, 9.0)));
    }

    #[test]
    fn rotate_is_counter_clockwise() {
        let m = transform_of(r#"<rotate z="1" angle="90"/>"#);
        assert!(close(m.transform_point3(Vec3::X), Vec3::Y));
        let m = transform_of(r#"<rotate value="0 2 0" angle="90"/>"#);
        assert!(close(m.transform_point3(Vec3::Z), Vec3::X));
        let m = transform_of(r#"<rotate x="1" angle="90"/><translate x="5"/>"#);
        assert!(close(m.transform_point3(Vec3::Y), Vec3::new(5.0, 0.0, 1.0)));
    }

    #[test]
    fn matrix_is_row_major() {
        let m = transform_of(r#"<matrix value="1 0 0 7  0 1 0 8  0 0 1 9  0 0 0 1"/>"#);
        assert!(close(m.transform_point3(Vec3::ZERO), Vec3::new(7.0, 8.0, 9.0)));
        let m = transform_of(r#"<matrix value="0 -1 0  1 0 0  0 0 1"/>"#);
        assert!(close(m.transform_point3(Vec3::X), Vec3::Y));
        assert!(close(m.transform_point3(Vec3::ZERO), Vec3::ZERO));
    }

    #[test]
    fn lookat_matches_mitsuba() {
        let m = transform_of(r#"<lookat origin="0, 0, -5" target="0 0 0" up="0 1 0"/>"#);
        // Columns: left = cross(up, dir), up, dir, origin.
        assert!(close(m.z_axis.truncate(), Vec3::Z));
        assert!(close(m.y_axis.truncate(), Vec3::Y));
        assert!(close(m.x_axis.truncate(), Vec3::Y.cross(Vec3::Z)));
        assert!(close(m.w_axis.truncate(), Vec3::new(0.0, 0.0, -5.0)));
        let m = transform_of(r#"<lookat origin="1 2 3" target="1 2 10"/>"#);
        assert!(close(m.z_axis.truncate(), Vec3::Z));
        assert!((m.x_axis.truncate().dot(Vec3::Z)).abs() < 1e-6);
        let e = err(r#"<scene version="3.0.0"><sensor type="perspective"><transform name="to_world">
            <lookat origin="1 1 1" target="1 1 1"/></transform></sensor></scene>"#);
        assert!(e.contains("scene.xml:2:") && e.contains("lookat"), "{e}");
    }

    #[test]
    fn parameters_substitute_longest_first_and_defaults_yield() {
        let xml = r#"<scene version="3.0.0">
            <default name="spp" value="16"/>
            <default name="spp_x" value="99"/>
            <sampler type="independent">
                <integer name="a" value="$spp"/>
                <integer name="b" value="$spp_x"/>
                <string name="c" value="pre$spp-$spp_x"/>
            </sampler></scene>"#;
        let get =
            |root: &Arc<Node>, n: &str| root.children[0].props.iter().find(|p| p.name == n).unwrap().value.clone();
        let root = parse(xml).unwrap();
        assert!(matches!(get(&root, "a"), Value::Integer(16)));
        assert!(matches!(get(&root, "b"), Value::Integer(99)));
        let root = parse_p(xml, &[("spp", "4")]).unwrap();
        assert!(matches!(get(&root, "a"), Value::Integer(4)));
        assert!(matches!(get(&root, "b"), Value::Integer(99)));
        assert!(matches!(get(&root, "c"), Value::String(s) if s == "pre4-99"));
    }

    #[test]
    fn include_merges_and_is_relative_to_the_including_file() {
        let dir = std::env::temp_dir().join(format!("dynadog-xml-include-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(
            dir.join("sub/part.xml"),
            "<scene version=\"3.0.0\">\n<bsdf type=\"diffuse\" id=\"m\"/>\n<include filename=\"leaf.xml\"/>\n\
             <include filename=\"sub/leaf2.xml\"/>\n</scene>",
        )
        .unwrap();
        std::fs::write(dir.join("sub/leaf.xml"), "<shape type=\"cube\"/>").unwrap();
        // Relative to the scene file's directory, as Mitsuba resolves it.
        std::fs::write(dir.join("sub/leaf2.xml"), "<shape type=\"disk\"/>").unwrap();
        std::fs::write(
            dir.join("main.xml"),
            "<scene version=\"3.0.0\">\n<include filename=\"sub/part.xml\"/>\n<shape type=\"sphere\"><ref id=\"m\"/></shape>\n</scene>",
        )
        .unwrap();
        let root = parse_file(&dir.join("main.xml"), &[]).unwrap();
        let kinds: Vec<&str> = root.children.iter().map(|c| c.plugin.as_str()).collect();
        assert_eq!(kinds, ["diffuse", "cube", "disk", "sphere"]);
        assert!(Arc::ptr_eq(&root.children[3].children[0], &root.children[0]));
        assert!(root.children[1].loc.file.ends_with("sub/leaf.xml"));

        // A cycle is refused with the line of the include.
        std::fs::write(dir.join("a.xml"), "<scene version=\"3.0.0\">\n<include filename=\"b.xml\"/></scene>").unwrap();
        std::fs::write(dir.join("b.xml"), "<scene version=\"3.0.0\">\n\n<include filename=\"a.xml\"/></scene>")
            .unwrap();
        let e = parse_file(&dir.join("a.xml"), &[]).unwrap_err().to_string();
        assert!(e.contains("b.xml:3:") && e.contains("cycle"), "{e}");
        // A missing include names the including file and line.
        std::fs::write(dir.join("c.xml"), "<scene version=\"3.0.0\">\n<include filename=\"nope.xml\"/></scene>")
            .unwrap();
        let e = parse_file(&dir.join("c.xml"), &[]).unwrap_err().to_string();
        assert!(e.contains("c.xml:2:") && e.contains("nope.xml"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn errors_name_file_and_line() {
        let cases: &[(&str, &str)] = &[
            ("", "scene.xml:1:"),
            ("<scene version=\"3.0.0\">\n<shape type=\"cube\">\n", "scene.xml:2: unexpected end of file"),
            ("<scene version=\"3.0.0\">\n<shape type=\"cube\"></bsdf></scene>", "scene.xml:2:"),
            ("<shape type=\"cube\"/>", "must be <scene>"),
            ("<scene>\n</scene>", "version"),
            ("<scene version=\"3.0.0\">\n<foo/></scene>", "scene.xml:2: unknown tag <foo>"),
            ("<scene version=\"3.0.0\">\n<shape/></scene>", "scene.xml:2: <shape> is missing the attribute \"type\""),
            ("<scene version=\"3.0.0\">\n<shape type=\"cube\" colour=\"x\"/></scene>", "unexpected attribute"),
            ("<scene version=\"3.0.0\">\n<float value=\"1\"/></scene>", "scene.xml:2:"),
            (
                "<scene version=\"3.0.0\">\n<shape type=\"cube\">\n<float name=\"x\" value=\"1.2.3\"/></shape></scene>",
                "scene.xml:3: <float>: could not parse the number \"1.2.3\"",
            ),
            ("<scene version=\"3.0.0\">\n<float name=\"x\" value=\"nan\"/></scene>", "not a finite number"),
            ("<scene version=\"3.0.0\">\n<float name=\"x\" value=\"inf\"/></scene>", "not a finite number"),
            ("<scene version=\"3.0.0\">\n<integer name=\"x\" value=\"3.5\"/></scene>", "could not parse the integer"),
            ("<scene version=\"3.0.0\">\n<boolean name=\"x\" value=\"yes\"/></scene>", "boolean"),
            ("<scene version=\"3.0.0\">\n<rgb name=\"x\" value=\"1 2\"/></scene>", "one or three"),
            ("<scene version=\"3.0.0\">\n<point name=\"x\" x=\"1\" y=\"2\"/></scene>", "\"z\""),
            (
                "<scene version=\"3.0.0\">\n<string name=\"x\" value=\"$nope\"/></scene>",
                "scene.xml:2: undefined parameter \"$nope\"",
            ),
            (
                "<scene version=\"3.0.0\">\n<ref id=\"nope\"/></scene>",
                "scene.xml:2: <ref>: undefined reference to id \"nope\"",
            ),
            (
                "<scene version=\"3.0.0\">\n<bsdf type=\"diffuse\" id=\"a\"/>\n<bsdf type=\"diffuse\" id=\"a\"/></scene>",
                "scene.xml:3: <bsdf>: duplicate id \"a\" (first declared at /virtual/scene.xml:2)",
            ),
            (
                "<scene version=\"3.0.0\">\n<transform name=\"t\">\n<translate x=\"nan\"/></transform></scene>",
                "scene.xml:3: <translate>: the value \"nan\" is not a finite number",
            ),
            (
                "<scene version=\"3.0.0\">\n<transform name=\"t\">\n<scale x=\"1e300\"/><scale x=\"1e300\"/></transform></scene>",
                "not finite",
            ),
            (
                "<scene version=\"3.0.0\">\n<transform name=\"t\"><matrix value=\"1 2 3\"/></transform></scene>",
                "16 or 9",
            ),
            (
                "<scene version=\"3.0.0\">\n<transform name=\"t\"><rotate angle=\"3\"/></transform></scene>",
                "axis is zero",
            ),
            ("<scene version=\"3.0.0\">\n<transform name=\"t\"><rotate x=\"1\"/></transform></scene>", "\"angle\""),
            ("<scene version=\"3.0.0\">\n<translate x=\"1\"/></scene>", "only occur inside a <transform>"),
            (
                "<scene version=\"3.0.0\">\n<transform name=\"t\"><float name=\"a\" value=\"1\"/></transform></scene>",
                "transform operations",
            ),
            (
                "<scene version=\"3.0.0\">\n<float name=\"a\" value=\"1\"><float name=\"b\" value=\"1\"/></float></scene>",
                "cannot occur inside",
            ),
            ("<scene version=\"3.0.0\">\nhello</scene>", "unexpected text"),
            ("<scene version=\"3.0.0\">\n<scene version=\"3.0.0\"/></scene>", "root element"),
        ];
        for (xml, want) in cases {
            let e = err(xml);
            assert!(e.contains(want), "for {xml:?}: got {e:?}, want {want:?}");
            assert!(!e.contains('\n'));
        }
    }

    #[test]
    fn double_dashes_in_comments_are_accepted_as_by_mitsuba() {
        let root = parse(
            "<scene version=\"3.0.0\">\n<!-- run with --spp 4 --->\n<![CDATA[<!-- x]]>\n<shape type=\"cube\"/></scene>",
        );
        // CDATA is text, which is refused, but at the right line.
        let e = root.unwrap_err().to_string();
        assert!(e.contains("scene.xml:3: unexpected text"), "{e}");
        let root =
            parse("<scene version=\"3.0.0\">\n<!-- run with --spp 4 -->\n<shape type=\"cube\"/></scene>").unwrap();
        assert_eq!(root.children[0].loc.line, 3);
    }

    #[test]
    fn deep_nesting_is_refused_without_overflowing() {
        let mut xml = String::from("<scene version=\"3.0.0\">");
        for _ in 0..5000 {
            xml.push_str("<shape type=\"x\">");
        }
        for _ in 0..5000 {
            xml.push_str("</shape>");
        }
        xml.push_str("</scene>");
        assert!(err(&xml).contains("nested"));
    }
}
