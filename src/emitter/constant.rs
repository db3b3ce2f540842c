//! `constant` emitter (placeholder until implemented).

use crate::error::Result;
use crate::scene::props::Props;

/// The `constant` emitter.
#[derive(Debug)]
pub struct ConstantLight;

impl ConstantLight {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}
