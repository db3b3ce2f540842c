//! (authoring: in progress)
