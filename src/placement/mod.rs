//! Placement like real photos (DynaDog+T, section 3): the dog's distance comes from a prior of
//! real box sizes ([`prior`]), and its position in the frame from a Gaussian over the centres
//! of real boxes of similar size ([`centre`]).

pub mod centre;
pub mod distance;
pub mod prior;
