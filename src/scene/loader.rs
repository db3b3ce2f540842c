//! Builds a [`Scene`] from a scene file (placeholder).

use super::Scene;
use crate::error::{Error, Result};
use std::path::Path;

/// Options that come from outside the file: `-D name=value` parameters.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `$name` substitutions, as Mitsuba's `-D name=value`.
    pub params: Vec<(String, String)>,
}

/// Loads a scene file.
pub fn load_file(path: &Path, _opts: &LoadOptions) -> Result<Scene> {
    Err(Error::file(path, "scene loading not implemented yet"))
}

/// Loads a scene from XML text; relative paths resolve against `base` (a file path).
pub fn load_string(_xml: &str, base: &Path, _opts: &LoadOptions) -> Result<Scene> {
    Err(Error::file(base, "scene loading not implemented yet"))
}
