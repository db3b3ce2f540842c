//! Scene description: the XML and glTF readers, the loader, the builder, and the assembled
//! [`Scene`] that the renderer consumes. Plugins read their parameters through the layer below,
//! [`crate::params`].

pub mod assembled;
pub mod builder;
pub mod gltf;
pub mod integrator;
pub mod loader;
#[cfg(test)]
mod plugin_tables;
pub mod xml;

pub use assembled::Scene;
pub use integrator::PathConfig;
pub use loader::{LoadOptions, load_file, load_string};
