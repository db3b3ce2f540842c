//! Named surface landmarks: points on the template given as (triangle, barycentric), so that
//! they follow the surface through any change of shape or pose.

use glam::Vec3;

/// A named point on the template surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landmark {
    /// Name (`nose`, `left_eye`, `lf_paw`, ...).
    pub name: &'static str,
    /// Triangle index in the template.
    pub triangle: u32,
    /// Barycentric weights of the triangle's three corners (sum 1).
    pub bary: [f32; 3],
}

impl Landmark {
    /// The landmark sitting exactly on vertex `v`: the lowest-numbered triangle that uses `v`,
    /// with weight 1 on that corner. None when no triangle uses `v`.
    pub fn at_vertex(name: &'static str, v: u32, tris: &[[u32; 3]]) -> Option<Landmark> {
        tris.iter().enumerate().find_map(|(t, tri)| {
            tri.iter().position(|&x| x == v).map(|i| {
                let mut bary = [0.0; 3];
                bary[i] = 1.0;
                Landmark { name, triangle: t as u32, bary }
            })
        })
    }

    /// Position on a mesh with the template's triangles (any shape or pose).
    pub fn position(&self, positions: &[Vec3], tris: &[[u32; 3]]) -> Vec3 {
        let t = tris[self.triangle as usize];
        (0..3).map(|i| positions[t[i] as usize] * self.bary[i]).sum()
    }
}

/// Landmark names, in the order the template lists them.
pub const LANDMARK_NAMES: [&str; 24] = [
    "nose",
    "chin",
    "withers",
    "throat",
    "lf_paw",
    "lf_elbow",
    "lf_wrist",
    "rf_paw",
    "rf_elbow",
    "rf_wrist",
    "lh_paw",
    "lh_knee",
    "lh_hock",
    "rh_paw",
    "rh_knee",
    "rh_hock",
    "tail_base",
    "tail_tip",
    "left_ear_base",
    "left_ear_tip",
    "right_ear_base",
    "right_ear_tip",
    "left_eye",
    "right_eye",
];
