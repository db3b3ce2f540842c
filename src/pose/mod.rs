//! Poses of the parametric dog (theta_pose and theta_root of DynaDog+T, section 3): motion clips
//! of per-joint rotations, read from and written to BVH, forward kinematics and linear blend
//! skinning, and the random root orientation that keeps a dog upright.
//!
//! The 43-joint skeleton itself (names, parents, the neutral rest joints) is [`joints`].
//!
//! Conventions (shared with [`crate::pose::joints`]): metres, +Y up, the dog faces +Z, its left
//! is +X. A pose is 43 *local rotations relative to the rest pose*: identity everywhere is the
//! neutral standing rest pose, whatever the dog's bone lengths. Rest joints carry no rotation of
//! their own, so a joint's rest frame is parallel to the model frame and a rotation about local +X
//! is a rotation about the dog's left-right axis in the rest pose.
//!
//! The pipeline for one dog: [`Clip::sample_retargeted`] gives a [`Pose`];
//! [`Skeleton::skinning_transforms`] turns it, with a root transform from [`RootSampler`], into 43
//! skinning matrices; [`Skin::apply`] moves the template mesh's vertices and normals.

pub mod authoring;
pub mod biovision;
pub mod clip;
pub mod joints;
pub mod kinematics;
pub mod root;
pub mod skinning;

pub use clip::{Clip, Pose, Wrap};
pub use kinematics::Skeleton;
pub use root::{RootOrientation, RootSampler};
pub use skinning::{Influences, Skin};
