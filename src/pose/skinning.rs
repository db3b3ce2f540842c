//! Linear blend skinning of vertex positions and normals, with up to four (joint, weight) pairs
//! per vertex.
//!
//! Each vertex blends its joints' skinning matrices `S = sum w_i S_i` and moves to `S p`. We blend
//! the *differences from identity* `D_i = S_i - I` and compute `p + (sum w_i D_i) p`: the same value,
//! but exactly `p` when every influencing joint is at rest, whatever rounding the weights have.
//! Normals go through the cofactor matrix of the blended 3x3 part (the inverse transpose up to a
//! scale, right even under non-uniform scaling) and keep their input length.

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use crate::error::{Error, Result};
use crate::pose::joints::JOINT_COUNT;

/// Maximum number of joints influencing one vertex.
pub const MAX_INFLUENCES: usize = 4;

/// The joints influencing one vertex and their weights (unused slots have weight 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Influences {
    /// Joint indices (into the 43-joint skeleton).
    pub joints: [u8; MAX_INFLUENCES],
    /// Weights, non-negative, summing to 1.
    pub weights: [f32; MAX_INFLUENCES],
}

impl Influences {
    /// A vertex bound rigidly to one joint.
    pub fn rigid(joint: usize) -> Result<Self> {
        Self::from_pairs(&[(joint, 1.0)])
    }

    /// From any number of (joint, weight) pairs: weights of a repeated joint add up, the four
    /// largest are kept and renormalised to sum to 1. Errors on a joint index out of range or a
    /// negative, non-finite or all-zero weight.
    pub fn from_pairs(pairs: &[(usize, f32)]) -> Result<Self> {
        let mut acc = [0.0f32; JOINT_COUNT];
        for &(j, w) in pairs {
            if j >= JOINT_COUNT {
                return Err(Error::msg(format!("skin weights: joint {j} out of range (0..{JOINT_COUNT})")));
            }
            if !w.is_finite() || w < 0.0 {
                return Err(Error::msg(format!("skin weights: bad weight {w} for joint {j}")));
            }
            acc[j] += w;
        }
        let mut order: Vec<usize> = (0..JOINT_COUNT).filter(|&j| acc[j] > 0.0).collect();
        // Largest first; ties by joint index so the result does not depend on the input order.
        order.sort_by(|&a, &b| acc[b].total_cmp(&acc[a]).then(a.cmp(&b)));
        order.truncate(MAX_INFLUENCES);
        let total: f32 = order.iter().map(|&j| acc[j]).sum();
        if order.is_empty() || total <= 0.0 {
            return Err(Error::msg("skin weights: a vertex has no positive weight"));
        }
        let mut out = Influences { joints: [0; MAX_INFLUENCES], weights: [0.0; MAX_INFLUENCES] };
        for (k, &j) in order.iter().enumerate() {
            out.joints[k] = j as u8;
            out.weights[k] = acc[j] / total;
        }
        Ok(out)
    }
}

/// A rest mesh bound to the skeleton: positions, normals and per-vertex influences.
#[derive(Clone, Debug)]
pub struct Skin {
    positions: Vec<Vec3A>,
    normals: Vec<Vec3A>,
    influences: Vec<Influences>,
}

impl Skin {
    /// Binds a rest mesh. Errors if the three lists differ in length, a value is not finite, or a
    /// joint index is out of range.
    pub fn new(positions: &[Vec3], normals: &[Vec3], influences: &[Influences]) -> Result<Self> {
        if positions.len() != normals.len() || positions.len() != influences.len() {
            return Err(Error::msg(format!(
                "skin: {} positions, {} normals and {} influence sets differ in number",
                positions.len(),
                normals.len(),
                influences.len()
            )));
        }
        for (v, (p, n)) in positions.iter().zip(normals).enumerate() {
            if !p.is_finite() || !n.is_finite() {
                return Err(Error::msg(format!("skin: vertex {v} has a non-finite position or normal")));
            }
        }
        for (v, inf) in influences.iter().enumerate() {
            let bad_joint = inf.joints.iter().any(|&j| j as usize >= JOINT_COUNT);
            let bad_weight = inf.weights.iter().any(|w| !w.is_finite() || *w < 0.0);
            if bad_joint || bad_weight {
                return Err(Error::msg(format!("skin: vertex {v} has a bad joint index or weight")));
            }
        }
        Ok(Self {
            positions: positions.iter().map(|&p| p.into()).collect(),
            normals: normals.iter().map(|&n| n.into()).collect(),
            influences: influences.to_vec(),
        })
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True for a mesh without vertices.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Skins the mesh with the skeleton's skinning matrices
    /// ([`crate::pose::Skeleton::skinning_transforms`]) into `positions` and `normals` (resized).
    pub fn apply(&self, skinning: &[Affine3A; JOINT_COUNT], positions: &mut Vec<Vec3>, normals: &mut Vec<Vec3>) {
        let delta: [Affine3A; JOINT_COUNT] = std::array::from_fn(|j| Affine3A {
            matrix3: skinning[j].matrix3 - Mat3A::IDENTITY,
            translation: skinning[j].translation,
        });
        positions.clear();
        normals.clear();
        positions.reserve(self.len());
        normals.reserve(self.len());
        for ((&p, &n), inf) in self.positions.iter().zip(&self.normals).zip(&self.influences) {
            let mut m = Mat3A::ZERO;
            let mut t = Vec3A::ZERO;
            for k in 0..MAX_INFLUENCES {
                let w = inf.weights[k];
                if w != 0.0 {
                    let d = &delta[inf.joints[k] as usize];
                    m += d.matrix3 * w;
                    t += d.translation * w;
                }
            }
            positions.push((p + (m * p + t)).into());
            let full = m + Mat3A::IDENTITY;
            let cof = Mat3A::from_cols(
                full.y_axis.cross(full.z_axis),
                full.z_axis.cross(full.x_axis),
                full.x_axis.cross(full.y_axis),
            );
            let tn = cof * n;
            let len = tn.length();
            let scaled = if len > 0.0 { tn * (n.length() / len) } else { n };
            normals.push(scaled.into());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::{Pose, Skeleton};
    use glam::Quat;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg32;

    /// A cloud of vertices around the skeleton, each bound to up to four random joints.
    fn random_mesh(n: usize, seed: u64) -> (Vec<Vec3>, Vec<Vec3>, Vec<Influences>) {
        let mut rng = Pcg32::seed_from_u64(seed);
        let rest = Skeleton::neutral().rest().to_owned();
        let mut pos = Vec::new();
        let mut nrm = Vec::new();
        let mut inf = Vec::new();
        for _ in 0..n {
            let j = rng.random_range(0..JOINT_COUNT);
            let jitter = Vec3::new(rng.random(), rng.random(), rng.random()) * 0.1 - 0.05;
            pos.push(rest[j] + jitter);
            nrm.push(Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, 0.3).normalize());
            let k = rng.random_range(1..=MAX_INFLUENCES);
            let pairs: Vec<(usize, f32)> =
                (0..k).map(|_| (rng.random_range(0..JOINT_COUNT), rng.random::<f32>() + 0.01)).collect();
            inf.push(Influences::from_pairs(&pairs).unwrap());
        }
        (pos, nrm, inf)
    }

    #[test]
    fn rest_pose_returns_the_rest_mesh_exactly() {
        let (pos, nrm, inf) = random_mesh(3000, 1);
        let skin = Skin::new(&pos, &nrm, &inf).unwrap();
        let s = Skeleton::neutral().skinning_transforms(&Pose::REST, Affine3A::IDENTITY);
        let (mut p, mut n) = (Vec::new(), Vec::new());
        skin.apply(&s, &mut p, &mut n);
        assert_eq!(p, pos);
        assert_eq!(n, nrm);
    }

    #[test]
    fn rigid_vertices_follow_their_joint_and_blends_interpolate() {
        let sk = Skeleton::neutral();
        let mut pose = Pose::REST;
        pose.rotations[5] = Quat::from_rotation_x(-1.0);
        pose.rotations[0] = Quat::from_rotation_y(0.3);
        let root = Affine3A::from_translation(Vec3::new(0.0, 0.1, 0.0));
        let s = sk.skinning_transforms(&pose, root);
        let p = Vec3::new(0.08, 0.2, 0.21);
        let nrm = Vec3::new(0.0, 0.0, 2.0);
        let inf = [Influences::rigid(5).unwrap(), Influences::from_pairs(&[(5, 0.5), (4, 0.5)]).unwrap()];
        let skin = Skin::new(&[p, p], &[nrm, nrm], &inf).unwrap();
        let (mut out, mut on) = (Vec::new(), Vec::new());
        skin.apply(&s, &mut out, &mut on);
        assert!(out[0].abs_diff_eq(s[5].transform_point3(p), 1e-6));
        let mid = 0.5 * (s[5].transform_point3(p) + s[4].transform_point3(p));
        assert!(out[1].abs_diff_eq(mid, 1e-6));
        // A rigid normal turns with its joint and keeps its length.
        assert!(on[0].abs_diff_eq(s[5].transform_vector3(nrm), 1e-5));
        assert!((on[1].length() - 2.0).abs() < 1e-5);
    }

    #[test]
    fn normals_stay_perpendicular_to_tangents_under_nonuniform_scale() {
        let m = Affine3A::from_scale(Vec3::new(2.0, 0.5, 1.0)) * Affine3A::from_rotation_z(0.4);
        let s = [m; JOINT_COUNT];
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        let tangent = Vec3::new(1.0, -1.0, 0.3);
        let skin = Skin::new(&[Vec3::ZERO], &[n], &[Influences::rigid(0).unwrap()]).unwrap();
        let (mut p, mut out) = (Vec::new(), Vec::new());
        skin.apply(&s, &mut p, &mut out);
        assert!(out[0].dot(m.transform_vector3(tangent)).abs() < 1e-5);
    }

    #[test]
    fn influences_keep_the_four_largest_and_normalise() {
        let inf = Influences::from_pairs(&[(1, 1.0), (2, 5.0), (3, 2.0), (4, 4.0), (5, 3.0), (2, 1.0)]).unwrap();
        assert_eq!(inf.joints, [2, 4, 5, 3]);
        let sum: f32 = inf.weights.iter().sum();
        assert!((sum - 1.0).abs() < 1e-6);
        assert!((inf.weights[0] - 6.0 / 15.0).abs() < 1e-6);
        assert!(Influences::from_pairs(&[(43, 1.0)]).is_err());
        assert!(Influences::from_pairs(&[(1, -1.0)]).is_err());
        assert!(Influences::from_pairs(&[(1, f32::NAN)]).is_err());
        assert!(Influences::from_pairs(&[(1, 0.0)]).is_err());
        assert!(Influences::from_pairs(&[]).is_err());
    }

    #[test]
    fn mismatched_or_bad_meshes_are_errors() {
        let i = Influences::rigid(0).unwrap();
        assert!(Skin::new(&[Vec3::ZERO], &[], &[i]).is_err());
        assert!(Skin::new(&[Vec3::NAN], &[Vec3::Y], &[i]).is_err());
        let bad = Influences { joints: [50, 0, 0, 0], weights: [1.0, 0.0, 0.0, 0.0] };
        assert!(Skin::new(&[Vec3::ZERO], &[Vec3::Y], &[bad]).is_err());
    }
}
