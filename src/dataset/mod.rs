//! Dataset generation: many rendered dogs written as images, masks and labels.

pub mod coco;
