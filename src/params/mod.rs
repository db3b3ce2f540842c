//! The parameter layer, below every plugin (as Mitsuba's `core/properties` and pbrt-v4's
//! `paramdict` sit below theirs): the parsed tree of declarations ([`node`]), typed reading of
//! a declaration's parameters in which every unread one is an error ([`props`]), and the state
//! one scene's construction shares between plugins ([`LoadContext`]). The readers that produce
//! the tree (XML, glTF) and the loader that walks it live above, in [`crate::scene`].
//!
//! # How a plugin documents its parameters
//!
//! Every plugin (the `type` of a declaration, as in Mitsuba 3) lists its parameters in its
//! file's module doc, in one Markdown table, as Mitsuba's documentation does, under a title
//! line that names the plugin or plugins it applies to:
//!
//! ```text
//! //! Parameters of `roughconductor`:
//! //!
//! //! | Parameter | Type | Default | Description |
//! //! |---|---|---|---|
//! //! | `distribution` | string | `beckmann` | Microfacet distribution: `beckmann` or `ggx`. |
//! //! | `alpha` | float | 0.1 | Roughness; or give `alpha_u` and `alpha_v` instead. |
//! ```
//!
//! A row names one parameter, in backticks, in its first cell. A title may name several
//! plugins that share parameters (``Parameters of every shape (`obj`, `ply`, ...):``), and a
//! plugin's parameters are those of every table whose title names it; a plugin without any
//! says so in a title line of its own (``Parameters of `box`: none.``). Unnamed nested objects
//! (`twosided`'s `<bsdf>`, a shape's `<bsdf>` and `<emitter>`) are rows whose first cell is not
//! one name in backticks (``nested `<bsdf>` ``). What the table cannot hold (conventions, how
//! Mitsuba differs) goes in prose after it.
//!
//! A test in the scene layer keeps the tables exact: it builds every plugin from declarations
//! that take each branch of its constructor, records the names it asks for
//! ([`props::record_parameter_names`]) and fails on any name read but not in its tables, or in
//! its tables but never read.

pub mod context;
pub mod node;
pub mod props;

pub use context::LoadContext;
pub use node::{Node, Property, Value};
pub use props::Props;
