//! Cameras: from a film position to a primary ray. The one sensor plugin, `perspective`, lists
//! its XML parameters in a table in [`perspective`], in the format [`crate::params`] describes.

pub mod perspective;

pub use perspective::Perspective;
