//! The composite stage, last in the pipeline: photographic backgrounds, and the render
//! composited over them.

pub mod background;
pub mod over;
