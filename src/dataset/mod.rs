//! Dataset generation (DynaDog+T, section 3): per sample, draw a dog, pose and lights
//! ([`draw`]), place it like a dog in a photo ([`frame`]), path-trace it, trace its labels
//! ([`labels`]), composite it over a photo ([`crate::composite`]) and write its files
//! ([`files`]); [`run`] drives samples in parallel, resumably and by shards, and
//! [`manifest`] builds the per-dataset files (manifest, [`coco`], [`sheet`]). A sample's scene
//! can also be written for Mitsuba ([`mitsuba_export`]).

pub mod coco;
pub mod config;
pub mod draw;
pub mod files;
pub mod frame;
pub mod joint_map;
pub mod labels;
pub mod manifest;
pub mod mitsuba_export;
pub mod run;
pub mod sample;
pub mod shard;
pub mod sheet;
pub mod subject;
pub mod toml_lines;
pub mod user_dog;
