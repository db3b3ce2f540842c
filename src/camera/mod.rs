//! Cameras: from a film position to a primary ray.

pub mod perspective;

pub use perspective::Perspective;
