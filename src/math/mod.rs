//! Small numeric building blocks shared by every stage: colours, frames, sampling warps and
//! discrete distributions.

pub mod blackbody;
pub mod distribution;
pub mod frame;
pub mod rounding;
pub mod sampling;
pub mod spectrum;

pub use frame::Frame;
pub use spectrum::Rgb;
