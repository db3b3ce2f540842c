//! PLY reader (placeholder).
