//! `point` emitter (placeholder until implemented).

use crate::error::Result;
use crate::scene::props::Props;

/// The `point` emitter.
#[derive(Debug)]
pub struct PointLight;

impl PointLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}
