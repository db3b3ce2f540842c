//! `directional` emitter (placeholder until implemented).

use crate::error::Result;
use crate::scene::props::Props;

/// The `directional` emitter.
#[derive(Debug)]
pub struct DirectionalLight;

impl DirectionalLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}
