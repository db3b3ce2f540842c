//! Wavefront OBJ reader (placeholder).
