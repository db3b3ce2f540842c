//! Typed access to a plugin's parameters. A plugin reads every parameter once at
//! construction; [`Props::finish`] then reports any parameter nobody read, as Mitsuba does, so
//! that a typo is an error and not a silently ignored setting.

use super::node::{Node, Property, Value};
use crate::error::{Error, Location, Result};
use crate::math::Rgb;
use glam::{Mat4, Vec3};
use std::cell::RefCell;
use std::path::PathBuf;
use std::sync::Arc;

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

    /// The property `name`, marking it read. Declared twice is an error (Mitsuba refuses it).
    pub fn get(&self, name: &str) -> Result<Option<&'a Property>> {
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
        for (i, p) in self.node.props.iter().enumerate() {
            if p.name == name
                && let Value::Object(o) = &p.value
            {
                self.used.borrow_mut()[i] = true;
                return Ok(Some(o));
            }
        }
        Ok(None)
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
