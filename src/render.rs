//! The parallel render loop (placeholder).
