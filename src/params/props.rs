//! Typed access to a plugin's parameters. A plugin reads every parameter once at
//! construction; [`Props::finish`] then reports any parameter nobody read, as Mitsuba does, so
//! that a typo is an error and not a silently ignored setting.
//!
//! [`record_parameter_names`] lists the names plugins ask for while a closure runs, by
//! declaration; a test compares them with each plugin's documented parameters.

use super::node::{Node, Property, Value};
use crate::error::{Error, Location, Result};
use crate::math::Rgb;
use glam::{Mat4, Vec3};
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::Arc;

/// Parameter names asked for, by the declaration's (kind, plugin): `("bsdf", "diffuse")`.
pub type ParameterNames = BTreeMap<(String, String), BTreeSet<String>>;

thread_local! {
    /// What [`record_parameter_names`] is collecting on this thread; `None` when it is not.
    static RECORDED: RefCell<Option<ParameterNames>> = const { RefCell::new(None) };
}

/// Runs `f` and returns, with its result, every parameter name that any [`Props`] on this
/// thread was asked for while it ran (whether declared or not), by the (kind, plugin) of the
/// declaration asked. Recording changes nothing the plugins do; outside it, asking costs one
/// thread-local check. Calls may nest: the inner one records apart from the outer.
pub fn record_parameter_names<T>(f: impl FnOnce() -> T) -> (T, ParameterNames) {
    /// Puts back what the thread recorded before, even if `f` panics.
    struct Restore(Option<ParameterNames>);
    impl Drop for Restore {
        fn drop(&mut self) {
            RECORDED.with(|r| *r.borrow_mut() = self.0.take());
        }
    }
    let restore = Restore(RECORDED.with(|r| r.borrow_mut().replace(ParameterNames::new())));
    let out = f();
    let names = RECORDED.with(|r| r.borrow_mut().take()).unwrap_or_default();
    drop(restore);
    (out, names)
}

/// The parameters of one plugin declaration, with a record of which were read.
pub struct Props<'a> {
    node: &'a Node,
    used: RefCell<Vec<bool>>,
    children_used: RefCell<Vec<bool>>,
}

impl<'a> Props<'a> {
    /// Starts reading `node`'s parameters.
    pub fn new(node: &'a Node) -> Self {
        Self {
            node,
            used: RefCell::new(vec![false; node.props.len()]),
            children_used: RefCell::new(vec![false; node.children.len()]),
        }
    }

    /// The declaration being read.
    pub fn node(&self) -> &'a Node {
        self.node
    }

    /// Where the declaration starts.
    pub fn loc(&self) -> &'a Location {
        &self.node.loc
    }

    /// The plugin name (`type` attribute).
    pub fn plugin(&self) -> &'a str {
        &self.node.plugin
    }

    /// An error at the declaration.
    pub fn error(&self, msg: impl std::fmt::Display) -> Error {
        Error::at(&self.node.loc, format!("{}: {}", self.node.describe(), msg))
    }

    /// Notes, when [`record_parameter_names`] is recording, that `name` was asked for.
    fn asked(&self, name: &str) {
        RECORDED.with(|r| {
            if let Some(names) = r.borrow_mut().as_mut() {
                let key = (self.node.kind.clone(), self.node.plugin.clone());
                names.entry(key).or_default().insert(name.to_string());
            }
        });
    }

    /// The property `name`, marking it read. Declared twice is an error (Mitsuba refuses it).
    pub fn get(&self, name: &str) -> Result<Option<&'a Property>> {
        self.asked(name);
        let mut found: Option<usize> = None;
        for (i, p) in self.node.props.iter().enumerate() {
            if p.name == name {
                if found.is_some() {
                    return Err(Error::at(&p.loc, format!("property \"{name}\" is specified twice")));
                }
                found = Some(i);
            }
        }
        Ok(found.map(|i| {
            self.used.borrow_mut()[i] = true;
            &self.node.props[i]
        }))
    }

    /// True when the property was declared (does not mark it read).
    pub fn has(&self, name: &str) -> bool {
        self.asked(name);
        self.node.props.iter().any(|p| p.name == name)
    }

    fn wrong_type(p: &Property, want: &str) -> Error {
        Error::at(&p.loc, format!("property \"{}\" must be a {want}, not a {}", p.name, p.value.type_name()))
    }

    fn finite(p: &Property, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Error::at(&p.loc, format!("property \"{}\" is not a finite number", p.name)))
        }
    }

    /// A `float` (an `integer` is accepted too), or `default` when absent.
    pub fn float(&self, name: &str, default: f32) -> Result<f32> {
        Ok(self.float_opt(name)?.unwrap_or(default))
    }

    /// A `float` if declared.
    pub fn float_opt(&self, name: &str) -> Result<Option<f32>> {
        match self.get(name)? {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Float(v) => Ok(Some(Self::finite(p, v)? as f32)),
                Value::Integer(v) => Ok(Some(v as f32)),
                _ => Err(Self::wrong_type(p, "float")),
            },
        }
    }

    /// An `integer`, or `default` when absent.
    pub fn int(&self, name: &str, default: i64) -> Result<i64> {
        match self.get(name)? {
            None => Ok(default),
            Some(p) => match p.value {
                Value::Integer(v) => Ok(v),
                _ => Err(Self::wrong_type(p, "integer")),
            },
        }
    }

    /// A `boolean`, or `default` when absent.
    pub fn bool(&self, name: &str, default: bool) -> Result<bool> {
        match self.get(name)? {
            None => Ok(default),
            Some(p) => match p.value {
                Value::Boolean(v) => Ok(v),
                _ => Err(Self::wrong_type(p, "boolean")),
            },
        }
    }

    /// A `string`, or `default` when absent.
    pub fn string(&self, name: &str, default: &str) -> Result<String> {
        Ok(self.string_opt(name)?.unwrap_or_else(|| default.to_string()))
    }

    /// A `string` if declared.
    pub fn string_opt(&self, name: &str) -> Result<Option<String>> {
        match self.get(name)? {
            None => Ok(None),
            Some(p) => match &p.value {
                Value::String(v) => Ok(Some(v.clone())),
                _ => Err(Self::wrong_type(p, "string")),
            },
        }
    }

    /// A file name, resolved relative to the directory of the file that declared it.
    pub fn path(&self, name: &str) -> Result<Option<(PathBuf, &'a Location)>> {
        match self.get(name)? {
            None => Ok(None),
            Some(p) => match &p.value {
                Value::String(v) => {
                    let path = std::path::Path::new(v);
                    let full = if path.is_absolute() { path.to_path_buf() } else { p.loc.dir().join(path) };
                    Ok(Some((full, &p.loc)))
                }
                _ => Err(Self::wrong_type(p, "string")),
            },
        }
    }

    /// A colour: `rgb`, or a `float` meaning grey. `None` when absent. (A texture under this
    /// name is not a constant colour: see `texture::spectrum_param`.)
    pub fn rgb_opt(&self, name: &str) -> Result<Option<Rgb>> {
        match self.get(name)? {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Rgb(v) => Ok(Some(v)),
                Value::Float(v) => Ok(Some(Vec3::splat(Self::finite(p, v)? as f32))),
                Value::Integer(v) => Ok(Some(Vec3::splat(v as f32))),
                _ => Err(Self::wrong_type(p, "rgb")),
            },
        }
    }

    /// A colour, or `default` when absent.
    pub fn rgb(&self, name: &str, default: Rgb) -> Result<Rgb> {
        Ok(self.rgb_opt(name)?.unwrap_or(default))
    }

    /// A `point` (a `vector` is accepted too), or `default`.
    pub fn point(&self, name: &str, default: Vec3) -> Result<Vec3> {
        Ok(self.point_opt(name)?.unwrap_or(default))
    }

    /// A `point` or `vector` if declared.
    pub fn point_opt(&self, name: &str) -> Result<Option<Vec3>> {
        match self.get(name)? {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Point(v) | Value::Vector(v) => Ok(Some(v)),
                _ => Err(Self::wrong_type(p, "point")),
            },
        }
    }

    /// A `vector` (a `point` is accepted too), or `default`.
    pub fn vector(&self, name: &str, default: Vec3) -> Result<Vec3> {
        self.point(name, default)
    }

    /// A `transform`, or the identity when absent.
    pub fn transform(&self, name: &str) -> Result<Mat4> {
        Ok(self.transform_opt(name)?.unwrap_or(Mat4::IDENTITY))
    }

    /// A `transform` if declared.
    pub fn transform_opt(&self, name: &str) -> Result<Option<Mat4>> {
        match self.get(name)? {
            None => Ok(None),
            Some(p) => match p.value {
                Value::Transform(m) => Ok(Some(m)),
                _ => Err(Self::wrong_type(p, "transform")),
            },
        }
    }

    /// A named nested object (`<texture name="reflectance">`), if declared as one. A property
    /// of that name with a plain value is left unread so another accessor can take it.
    pub fn object(&self, name: &str) -> Result<Option<&'a Arc<Node>>> {
        self.asked(name);
        Ok(self.first_object(name))
    }

    /// The first nested object declared under `name`, marking it read.
    fn first_object(&self, name: &str) -> Option<&'a Arc<Node>> {
        for (i, p) in self.node.props.iter().enumerate() {
            if p.name == name
                && let Value::Object(o) = &p.value
            {
                self.used.borrow_mut()[i] = true;
                return Some(o);
            }
        }
        None
    }

    /// The nested objects of the given kinds declared with a name, for a plugin that ignores
    /// the names, as Mitsuba's shapes do (`<ref name="bsdf" id="grey"/>`), marking them read:
    /// for each such declaration in document order, its kind and the object its name reads (as
    /// [`Props::object`] reads it: the first object declared under that name). The names are
    /// the declaration's, not parameters: they are not recorded.
    pub fn named_objects(&self, kinds: &[&str]) -> Vec<(&'a str, &'a Arc<Node>)> {
        let mut out = Vec::new();
        for p in &self.node.props {
            if let Value::Object(o) = &p.value
                && kinds.contains(&o.kind.as_str())
                && let Some(first) = self.first_object(&p.name)
            {
                out.push((o.kind.as_str(), first));
            }
        }
        out
    }

    /// The unnamed nested objects of one kind, marking them read.
    pub fn children(&self, kind: &str) -> Vec<&'a Arc<Node>> {
        let mut out = Vec::new();
        for (i, c) in self.node.children.iter().enumerate() {
            if c.kind == kind {
                self.children_used.borrow_mut()[i] = true;
                out.push(c);
            }
        }
        out
    }

    /// Fails on the first property or nested object that was never read.
    pub fn finish(self) -> Result<()> {
        for (p, used) in self.node.props.iter().zip(self.used.borrow().iter()) {
            if !used {
                return Err(Error::at(
                    &p.loc,
                    format!("unreferenced property \"{}\" in {}", p.name, self.node.describe()),
                ));
            }
        }
        for (c, used) in self.node.children.iter().zip(self.children_used.borrow().iter()) {
            if !used {
                return Err(Error::at(
                    &c.loc,
                    format!("{} is not allowed inside {}", c.describe(), self.node.describe()),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(kind: &str, plugin: &str, props: &[(&str, Value)]) -> Node {
        let loc = Location::new(Arc::new(PathBuf::from("scene.xml")), 1);
        let mut n = Node::new(kind, plugin, loc.clone());
        for (name, value) in props {
            n.props.push(Property { name: (*name).into(), value: value.clone(), loc: loc.clone() });
        }
        n
    }

    /// Reads a few parameters as a plugin would; the outcome of each read and of `finish`.
    fn read(n: &Node) -> Vec<String> {
        let props = Props::new(n);
        let out = [
            format!("{:?}", props.float("alpha", 0.1)),
            format!("{}", props.has("alpha_u")),
            format!("{:?}", props.string_opt("distribution").map_err(|e| e.to_string())),
            format!("{:?}", props.object("t").map(|o| o.map(|o| o.describe()))),
            format!("{:?}", props.named_objects(&["bsdf"]).iter().map(|(k, o)| (*k, o.describe())).collect::<Vec<_>>()),
        ];
        let finished = props.finish().map_or_else(|e| e.to_string(), |()| "finished".to_string());
        out.into_iter().chain([finished]).collect()
    }

    #[test]
    fn records_the_names_asked_by_declaration_only_while_recording() {
        let texture = Value::Object(Arc::new(node("texture", "checkerboard", &[])));
        let bsdf = Value::Object(Arc::new(node("bsdf", "diffuse", &[])));
        let conductor = node("bsdf", "roughconductor", &[("alpha", Value::Float(0.2)), ("t", texture)]);
        // A misread parameter, one declared twice, and a named nested BSDF.
        let sphere = node(
            "shape",
            "sphere",
            &[("distribution", Value::Float(1.0)), ("b", bsdf), ("x", Value::Integer(1)), ("x", Value::Integer(2))],
        );
        let before = [read(&conductor), read(&sphere)];
        let (during, names) = record_parameter_names(|| {
            let outer = read(&conductor);
            let (inner, inner_names) = record_parameter_names(|| read(&sphere));
            // The nested recording keeps its names apart.
            assert_eq!(inner_names.keys().collect::<Vec<_>>(), [&("shape".to_string(), "sphere".to_string())]);
            [outer, inner]
        });
        // Recording changes no result and no message.
        assert_eq!(during, before);
        assert!(before[1][2].contains("must be a string") && before[1][5].contains("unreferenced property \"x\""));
        let key = ("bsdf".to_string(), "roughconductor".to_string());
        let want: BTreeSet<String> = ["alpha", "alpha_u", "distribution", "t"].map(String::from).into();
        assert_eq!(names, ParameterNames::from([(key, want)]));
        // Outside a recording nothing is kept.
        read(&sphere);
        assert!(record_parameter_names(|| ()).1.is_empty());
    }
}
