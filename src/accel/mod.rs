//! The acceleration structure (placeholder).
