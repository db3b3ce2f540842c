//! The parsed scene description: a tree of plugin declarations, independent of what the
//! plugins mean. The XML reader produces it; plugins read their parameters from it through
//! [`crate::params::props::Props`].

use crate::error::Location;
use glam::{Mat4, Vec3};
use std::sync::Arc;

/// A property value, as declared by `<float>`, `<rgb>`, `<transform>`, ... or a named nested
/// object (`<texture name="reflectance" .../>`).
#[derive(Clone, Debug)]
pub enum Value {
    /// `<float>`.
    Float(f64),
    /// `<integer>`.
    Integer(i64),
    /// `<boolean>`.
    Boolean(bool),
    /// `<string>`.
    String(String),
    /// `<rgb>`: linear RGB.
    Rgb(Vec3),
    /// `<point>`.
    Point(Vec3),
    /// `<vector>`.
    Vector(Vec3),
    /// `<transform>`: the composed matrix (object to world).
    Transform(Mat4),
    /// A nested or referenced object.
    Object(Arc<Node>),
}

impl Value {
    /// The XML tag that declares this kind of value (for error messages).
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Float(_) => "float",
            Value::Integer(_) => "integer",
            Value::Boolean(_) => "boolean",
            Value::String(_) => "string",
            Value::Rgb(_) => "rgb",
            Value::Point(_) => "point",
            Value::Vector(_) => "vector",
            Value::Transform(_) => "transform",
            Value::Object(_) => "object",
        }
    }
}

/// A named property with the place it was declared.
#[derive(Clone, Debug)]
pub struct Property {
    /// The `name` attribute.
    pub name: String,
    /// The value.
    pub value: Value,
    /// Where it was declared.
    pub loc: Location,
}

/// One plugin declaration: `<bsdf type="diffuse" id="white"> ... </bsdf>`.
#[derive(Clone, Debug)]
pub struct Node {
    /// The element: `scene`, `integrator`, `sensor`, `film`, `rfilter`, `sampler`, `shape`,
    /// `bsdf`, `texture`, `emitter`.
    pub kind: String,
    /// The `type` attribute (empty for `scene`).
    pub plugin: String,
    /// The `id` attribute, if any.
    pub id: Option<String>,
    /// Named properties, in document order (nested objects with a `name` are here too).
    pub props: Vec<Property>,
    /// Nested or referenced objects without a `name`, in document order.
    pub children: Vec<Arc<Node>>,
    /// Where the element starts.
    pub loc: Location,
}

impl Node {
    /// An empty node of the given kind and plugin.
    pub fn new(kind: &str, plugin: &str, loc: Location) -> Self {
        Self { kind: kind.into(), plugin: plugin.into(), id: None, props: Vec::new(), children: Vec::new(), loc }
    }

    /// Unnamed children of one kind (`shape`, `bsdf`, ...).
    pub fn children_of<'a>(&'a self, kind: &'a str) -> impl Iterator<Item = &'a Arc<Node>> + 'a {
        self.children.iter().filter(move |c| c.kind == kind)
    }

    /// A readable name for messages: `bsdf "diffuse"` or `bsdf "diffuse" (id "white")`.
    pub fn describe(&self) -> String {
        match &self.id {
            Some(id) => format!("{} \"{}\" (id \"{}\")", self.kind, self.plugin, id),
            None => format!("{} \"{}\"", self.kind, self.plugin),
        }
    }
}
