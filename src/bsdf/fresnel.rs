//! Fresnel equations (placeholder).
