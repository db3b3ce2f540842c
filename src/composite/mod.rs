//! The composite stage, the last step of the pipeline: photographic backgrounds are listed and
//! loaded ([`background`]), then the render is composited over them.

pub mod background;
