//! The Mitsuba XML reader (placeholder).
