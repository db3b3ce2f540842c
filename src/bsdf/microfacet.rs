//! Microfacet distributions (placeholder).
