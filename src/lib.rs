//! dynadog: photorealistic synthetic images of dogs with exact labels, rendered by a physically
//! based path tracer.
//!
//! The dog: the parametric model ([`model`]) is posed ([`pose`]) and placed like a dog in a
//! photo ([`placement`]). The renderer: a scene description ([`scene`]) of shapes ([`shape`]),
//! materials ([`bsdf`], [`texture`]), emitters ([`emitter`]) and a camera ([`camera`]) goes into
//! an acceleration structure ([`accel`]); the integrator ([`integrator`]) estimates radiance per
//! pixel into a film of beauty and AOV channels ([`film`]), which the writers ([`output`]) store
//! as EXR and tonemapped PNG; [`render`] drives it all in parallel. Then [`composite`] lays the
//! render over photographic backgrounds, and [`dataset`] runs the whole pipeline per sample. For the
//! users of the datasets, [`eval`] scores segmentation models as the paper does and [`report`]
//! shows a dataset (and its gap to real photos) at a glance.
#![warn(missing_docs)]

pub mod accel;
pub mod bsdf;
pub mod camera;
pub mod composite;
pub mod cpu;
pub mod dataset;
pub mod draw;
pub mod emitter;
pub mod error;
pub mod eval;
pub mod film;
pub mod integrator;
pub mod math;
pub mod model;
pub mod output;
pub mod params;
pub mod placement;
pub mod pose;
pub mod progress;
pub mod render;
pub mod report;
pub mod sampler;
pub mod scene;
pub mod shape;
pub mod texture;
pub mod threads;

pub use error::{Error, Result};
