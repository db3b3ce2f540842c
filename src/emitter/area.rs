//! `area` emitter (placeholder until implemented).

use crate::error::Result;
use crate::scene::props::Props;

/// The `area` emitter.
#[derive(Debug)]
pub struct AreaLight;

impl AreaLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}

impl AreaLight {
    /// Reads a `<emitter type="area">` nested in shape number `mesh_index`.
    pub fn from_node(node: &crate::scene::node::Node, _mesh_index: usize, _mesh: &crate::shape::Mesh) -> Result<Self> {
        Self::from_props(&Props::new(node))
    }
}
