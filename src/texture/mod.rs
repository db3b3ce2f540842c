//! Textures: colours that vary over a surface's (u, v), usable wherever a colour parameter is.
//! Each plugin file (`bitmap`, `checkerboard`) lists its XML parameters in a table at the top,
//! in the format [`crate::params`] describes.

use crate::error::Result;
use crate::math::Rgb;
use crate::params::context::{LoadContext, NodeKey};
use crate::params::props::Props;
use std::sync::Arc;

pub mod bitmap;
pub mod checkerboard;
pub mod image;
pub mod interface;

pub use interface::{Constant, Texture};

/// Reads a colour-valued parameter: an `<rgb>`/`<float>` value, or a nested or referenced
/// `<texture>` (bitmap, checkerboard). Absent: the grey `default`.
pub fn spectrum_param(props: &Props, name: &str, default: f32, ctx: &mut LoadContext) -> Result<Arc<dyn Texture>> {
    if let Some(node) = props.object(name)? {
        if node.kind != "texture" {
            return Err(crate::error::Error::at(
                &node.loc,
                format!("\"{name}\" must be a colour or a texture, not a {}", node.kind),
            ));
        }
        return from_node(node, ctx);
    }
    Ok(Arc::new(Constant(props.rgb(name, Rgb::splat(default))?)))
}

/// Builds the texture a `<texture>` declaration describes (cached by node identity).
pub fn from_node(node: &Arc<crate::params::node::Node>, ctx: &mut LoadContext) -> Result<Arc<dyn Texture>> {
    let key = NodeKey::of(node);
    if let Some(t) = ctx.get::<NodeKey, Arc<dyn Texture>>(&key) {
        return Ok(t);
    }
    let props = Props::new(node);
    let tex: Arc<dyn Texture> = match node.plugin.as_str() {
        "bitmap" => Arc::new(bitmap::Bitmap::from_props(&props, ctx)?),
        "checkerboard" => Arc::new(checkerboard::Checkerboard::from_props(&props, ctx, spectrum_param)?),
        other => return Err(props.error(format!("unknown texture plugin \"{other}\""))),
    };
    props.finish()?;
    ctx.insert(key, tex.clone());
    Ok(tex)
}
