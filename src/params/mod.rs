//! The parameter layer, below every plugin (as Mitsuba's `core/properties` and pbrt-v4's
//! `paramdict` sit below theirs): the parsed tree of declarations ([`node`]), typed reading of
//! a declaration's parameters in which every unread one is an error ([`props`]), and the state
//! one scene's construction shares between plugins ([`LoadContext`]). The readers that produce
//! the tree (XML, glTF) and the loader that walks it live above, in [`crate::scene`].

pub mod context;
pub mod node;
pub mod props;

pub use context::LoadContext;
pub use node::{Node, Property, Value};
pub use props::Props;
