//! Light transport: the unidirectional path tracer.

pub mod emitter_selection;
pub mod path;
