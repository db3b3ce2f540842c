//! Forward kinematics: rest joint positions + a [`Pose`] + a root transform -> world transforms of
//! the 43 joints and the skinning matrices `world * inverse(rest)`.
//!
//! Rest joints have positions only (no rest rotation), so a joint's rest transform is a pure
//! translation and its skinning matrix is `world_j * translate(-rest_j)`. The skinning matrices
//! are built directly as `S_j = S_parent * (rotate R_j about rest_j)`, which for identity
//! rotations is exactly the identity (no rounding from summed offsets): skinning the rest pose
//! returns the rest mesh bit for bit.

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use crate::error::{Error, Result};
use crate::pose::clip::Pose;
use crate::pose::joints::{JOINT_COUNT, JOINT_PARENTS, joint_index, neutral_rest_joints};

/// Height of the hip joints above the lowest paw point in a rest skeleton: the length scale used
/// to retarget root translations between dogs of different builds.
pub fn hip_height(rest: &[Vec3; JOINT_COUNT]) -> f32 {
    let y = |name: &str| joint_index(name).map_or(0.0, |j| rest[j].y);
    let hips = 0.5 * (y("lLeg") + y("rLeg"));
    let lowest = ["lHand", "lFinger", "rHand", "rFinger", "lFoot", "lToe", "rFoot", "rToe"]
        .iter()
        .map(|n| y(n))
        .fold(f32::INFINITY, f32::min);
    hips - lowest
}

/// A dog's skeleton: its rest joint positions (model space, metres, neutral standing pose).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    rest: [Vec3; JOINT_COUNT],
    hip_height: f32,
}

impl Skeleton {
    /// A skeleton with the given rest joint positions (e.g. a breed's, from the shape model).
    /// Errors if a position is not finite or the hips are not above the paws.
    pub fn new(rest: [Vec3; JOINT_COUNT]) -> Result<Self> {
        if let Some(j) = rest.iter().position(|p| !p.is_finite()) {
            return Err(Error::msg(format!("skeleton: rest position of joint {j} is not finite")));
        }
        let hip_height = hip_height(&rest);
        if hip_height <= 0.0 {
            return Err(Error::msg(format!("skeleton: hips are not above the paws (hip height {hip_height})")));
        }
        Ok(Self { rest, hip_height })
    }

    /// The neutral medium dog of [`neutral_rest_joints`].
    pub fn neutral() -> Self {
        let rest = neutral_rest_joints();
        Self { hip_height: hip_height(&rest), rest }
    }

    /// Rest joint positions.
    pub fn rest(&self) -> &[Vec3; JOINT_COUNT] {
        &self.rest
    }

    /// Hip height (see [`hip_height`]).
    pub fn hip_height(&self) -> f32 {
        self.hip_height
    }

    /// Skinning matrices `world_j * inverse(rest_j)` for `pose`, with `root` (the dog's placement,
    /// theta_root and d_root) applied last: a rest-space point bound to joint `j` moves to
    /// `skinning[j].transform_point3(p)`.
    pub fn skinning_transforms(&self, pose: &Pose, root: Affine3A) -> [Affine3A; JOINT_COUNT] {
        let mut s = [Affine3A::IDENTITY; JOINT_COUNT];
        for j in 0..JOINT_COUNT {
            let r = Mat3A::from_quat(pose.rotations[j]);
            let c = Vec3A::from(self.rest[j]);
            // Rotation about the rest joint position: x -> R (x - c) + c.
            let about = Affine3A::from_mat3_translation(r.into(), (c - r * c).into());
            s[j] = match JOINT_PARENTS[j] {
                p if p >= 0 => s[p as usize] * about,
                _ => root * Affine3A::from_translation(pose.root_translation) * about,
            };
        }
        s
    }

    /// World transforms of the joints (rotation = the joint's world orientation relative to the
    /// model frame, translation = its world position).
    pub fn world_transforms(&self, pose: &Pose, root: Affine3A) -> [Affine3A; JOINT_COUNT] {
        let s = self.skinning_transforms(pose, root);
        let mut w = s;
        for j in 0..JOINT_COUNT {
            w[j].translation = s[j].transform_point3a(Vec3A::from(self.rest[j]));
        }
        w
    }

    /// World joint positions for `pose` and `root`.
    pub fn joint_positions(&self, pose: &Pose, root: Affine3A) -> [Vec3; JOINT_COUNT] {
        let s = self.skinning_transforms(pose, root);
        std::array::from_fn(|j| s[j].transform_point3(self.rest[j]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::parent;
    use glam::Quat;

    #[test]
    fn rest_pose_gives_identity_skinning_and_rest_positions() {
        let sk = Skeleton::neutral();
        let s = sk.skinning_transforms(&Pose::REST, Affine3A::IDENTITY);
        assert!(s.iter().all(|m| *m == Affine3A::IDENTITY));
        assert_eq!(sk.joint_positions(&Pose::REST, Affine3A::IDENTITY), *sk.rest());
        assert!((sk.hip_height() - 0.49).abs() < 1e-6);
    }

    #[test]
    fn a_local_rotation_moves_descendants_rigidly_about_the_joint() {
        let sk = Skeleton::neutral();
        let rest = sk.rest();
        let elbow = joint_index("lForearm").unwrap();
        let mut pose = Pose::REST;
        pose.rotations[elbow] = Quat::from_rotation_x(-0.5);
        let w = sk.world_transforms(&pose, Affine3A::IDENTITY);
        let p = sk.joint_positions(&pose, Affine3A::IDENTITY);
        for j in 0..JOINT_COUNT {
            assert!((w[j].translation - Vec3A::from(p[j])).length() < 1e-6);
            let below = (elbow..=elbow + 3).contains(&j) && j > elbow;
            if below {
                // Bones keep their length and turn by the elbow's rotation.
                let q = parent(j).unwrap();
                let expect = Quat::from_rotation_x(-0.5) * (rest[j] - rest[q]);
                assert!(((p[j] - p[q]) - expect).length() < 1e-6, "{j}");
            } else {
                assert!((p[j] - rest[j]).length() < 1e-6, "{j} moved");
            }
        }
        // Flexion about -X swings the carpus forward.
        assert!(p[elbow + 1].z > rest[elbow + 1].z + 0.05);
    }

    #[test]
    fn world_transforms_compose_parent_offsets_and_the_root() {
        let sk = Skeleton::neutral();
        let rest = sk.rest();
        let mut pose = Pose::REST;
        for (j, r) in pose.rotations.iter_mut().enumerate() {
            *r = Quat::from_euler(glam::EulerRot::ZXY, 0.1 * j as f32, -0.05 * j as f32, 0.2);
        }
        pose.root_translation = Vec3::new(0.1, -0.2, 0.3);
        let root = Affine3A::from_rotation_translation(Quat::from_rotation_y(1.0), Vec3::new(1.0, 0.0, -2.0));
        let w = sk.world_transforms(&pose, root);
        // The textbook recursion: W_j = W_parent * T(offset_j) * R_j.
        for j in 0..JOINT_COUNT {
            let expect = match parent(j) {
                Some(q) => w[q] * Affine3A::from_rotation_translation(pose.rotations[j], rest[j] - rest[q]),
                None => root * Affine3A::from_rotation_translation(pose.rotations[0], rest[0] + pose.root_translation),
            };
            assert!(w[j].abs_diff_eq(expect, 1e-5), "{j}");
        }
        let s = sk.skinning_transforms(&pose, root);
        for j in 0..JOINT_COUNT {
            let expect = w[j] * Affine3A::from_translation(-rest[j]);
            assert!(s[j].abs_diff_eq(expect, 1e-5), "{j}");
        }
    }

    #[test]
    fn bad_rest_positions_are_errors() {
        let mut rest = neutral_rest_joints();
        rest[5].y = f32::NAN;
        assert!(Skeleton::new(rest).is_err());
        let upside_down = neutral_rest_joints().map(|p| Vec3::new(p.x, -p.y, p.z));
        assert!(Skeleton::new(upside_down).is_err());
        assert!(Skeleton::new(neutral_rest_joints()).is_ok());
    }
}
