//! `envmap` emitter (placeholder until implemented).

use crate::error::Result;
use crate::scene::props::Props;

/// The `envmap` emitter.
#[derive(Debug)]
pub struct EnvMap;

impl EnvMap {
    /// Reads the plugin's parameters.
    pub fn from_props(props: &Props) -> Result<Self> {
        Err(props.error("not implemented yet"))
    }
}
