//! Writers: EXR and PNG (placeholder).
