//! The integration tests, gathered into one binary so that they are compiled and linked once.
//! Each file is a suite; run one with `cargo test --release --test integration SUITE::`, e.g.
//! `mitsuba_crosscheck::`. The data they read lives beside this folder, in `tests/`.

mod common;

mod analytic;
mod architecture;
mod backends;
mod cli;
mod dataset;
mod determinism;
mod doc_links;
mod eval;
mod furnace;
mod gltf_crosscheck;
mod gltf_scenes;
mod malformed_input;
mod mitsuba_crosscheck;
mod model;
mod model_mesh;
mod mutated_input;
mod pose_biovision;
mod pose_clips;
mod report;
