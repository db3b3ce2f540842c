//! Helpers shared by the integration tests.

#![allow(dead_code)]

pub mod stats;

use std::path::PathBuf;
use std::process::Command;

/// The dynadog binary built for the tests.
pub fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dynadog"))
}

/// A fresh, empty scratch folder for test `name` of `suite`.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynadog-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
