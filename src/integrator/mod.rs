//! Light transport: the unidirectional path tracer.

pub mod path;

pub use path::PathConfig;
