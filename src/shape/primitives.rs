//! rectangle, disk, cube, sphere (placeholder).
