//! The film: image size, reconstruction filter, and the per-pixel accumulation of beauty and
//! AOV channels. The film plugin, `hdrfilm`, is read here ([`FilmConfig`]); the reconstruction
//! filters, `gaussian` and `box`, in [`filter`]. Each plugin documents its parameters in a
//! table, in the format [`crate::params`] describes.
//!
//! Parameters of `hdrfilm`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `width` | integer | 768 | The width in pixels. |
//! | `height` | integer | 576 | The height in pixels. Sizes up to [`MAX_FILM_SIDE`] a side and [`MAX_FILM_PIXELS`] in all are accepted. |
//! | `pixel_format` | string | - | Accepted and ignored: dynadog always writes 32-bit float EXR with named channels. |
//! | `component_format` | string | - | Likewise. |
//! | `file_format` | string | - | Likewise. |
//! | `banner` | boolean | false | Accepted and ignored. |
//! | `sample_border` | boolean | false | Accepted and ignored. |
//! | nested `<rfilter>` | rfilter | `gaussian` | At most one: `<rfilter type="gaussian">` or `<rfilter type="box"/>` ([`filter`]). |

pub mod filter;
pub mod image;
pub mod splat;

pub use filter::Filter;
pub use image::{Aov, FilmImage};

use crate::error::Result;
use crate::params::node::Node;
use crate::params::props::Props;

/// The largest film side accepted; beyond it an image cannot be stored sensibly.
pub const MAX_FILM_SIDE: u32 = 1 << 15;
/// The largest pixel count accepted (refused before anything is allocated).
pub const MAX_FILM_PIXELS: u64 = 1 << 28;

/// What a `<film type="hdrfilm">` declares (its parameters: the [module](self)'s table).
#[derive(Clone, Debug, PartialEq)]
pub struct FilmConfig {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Reconstruction filter.
    pub filter: Filter,
}

impl Default for FilmConfig {
    fn default() -> Self {
        Self { width: 768, height: 576, filter: Filter::default() }
    }
}

impl FilmConfig {
    /// Reads a `<film>` declaration, refusing absurd sizes before anything is allocated.
    pub fn from_node(node: &Node) -> Result<Self> {
        let props = Props::new(node);
        if node.plugin != "hdrfilm" {
            return Err(props.error(format!("unknown film plugin \"{}\" (supported: hdrfilm)", node.plugin)));
        }
        let width = props.int("width", 768)?;
        let height = props.int("height", 576)?;
        check_size(width, height).map_err(|m| props.error(m))?;
        for ignored in ["pixel_format", "component_format", "file_format"] {
            props.string_opt(ignored)?;
        }
        props.bool("banner", false)?;
        props.bool("sample_border", false)?;
        let filters = props.children("rfilter");
        let filter = match filters.as_slice() {
            [] => Filter::default(),
            [f] => Filter::from_node(f)?,
            [_, f, ..] => return Err(crate::error::Error::at(&f.loc, "a film takes only one rfilter")),
        };
        props.finish()?;
        Ok(Self { width: width as u32, height: height as u32, filter })
    }
}

/// Checks a film size against the limits; the message says what is wrong.
pub fn check_size(width: i64, height: i64) -> std::result::Result<(), String> {
    if width < 1 || height < 1 {
        return Err(format!("film size must be positive, got {width} x {height}"));
    }
    if width > MAX_FILM_SIDE as i64
        || height > MAX_FILM_SIDE as i64
        || (width as u64) * (height as u64) > MAX_FILM_PIXELS
    {
        return Err(format!(
            "film size {width} x {height} is too large (at most {MAX_FILM_SIDE} per side and {MAX_FILM_PIXELS} pixels)"
        ));
    }
    Ok(())
}
