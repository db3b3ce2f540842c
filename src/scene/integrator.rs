//! `<integrator type="path">`: the settings a scene gives the path tracer
//! ([`crate::integrator::path`]), read here so that the scene layer stays below the integrator
//! that renders it.
//!
//! Parameters of `path`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `max_depth` | integer | -1 | The longest path in vertices: -1 = unbounded; 1 = only emitters seen directly, 2 = direct lighting. |
//! | `rr_depth` | integer | 5 | From this depth a path survives with probability min(max(throughput) * eta^2, 0.95); positive. |
//! | `hide_emitters` | boolean | false | When true, emitters seen directly by the camera are black. |

use crate::error::Result;
use crate::params::node::Node;
use crate::params::props::Props;

/// Path tracer settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathConfig {
    /// Longest path in vertices (-1: unbounded).
    pub max_depth: i32,
    /// Depth from which Russian roulette starts.
    pub rr_depth: i32,
    /// Hide directly visible emitters.
    pub hide_emitters: bool,
}

impl Default for PathConfig {
    fn default() -> Self {
        Self { max_depth: -1, rr_depth: 5, hide_emitters: false }
    }
}

impl PathConfig {
    /// Reads an `<integrator>` declaration.
    pub fn from_node(node: &Node) -> Result<Self> {
        let props = Props::new(node);
        if node.plugin != "path" {
            return Err(props.error(format!("unknown integrator plugin \"{}\" (supported: path)", node.plugin)));
        }
        let max_depth = props.int("max_depth", -1)?;
        let rr_depth = props.int("rr_depth", 5)?;
        if max_depth < -1 || max_depth > i32::MAX as i64 {
            return Err(props.error(format!("max_depth must be -1 or a non-negative integer, got {max_depth}")));
        }
        if rr_depth < 1 || rr_depth > i32::MAX as i64 {
            return Err(props.error(format!("rr_depth must be positive, got {rr_depth}")));
        }
        let hide_emitters = props.bool("hide_emitters", false)?;
        props.finish()?;
        Ok(Self { max_depth: max_depth as i32, rr_depth: rr_depth as i32, hide_emitters })
    }
}
