//! Linear-blend-skinning weights from the skeleton: at most four joints per vertex, summing
//! to one.
//!
//! Each vertex starts from inverse-distance weights to the bones (joint to child segments)
//! of its own part and the skeleton-adjacent bones of the parts next to it, so a leg never
//! takes weight from the other legs or the far side of the trunk. The weights are then
//! diffused over the mesh edges, which widens and smooths the blend across each joint (a
//! narrow blend is what collapses the inside of a bent elbow), and finally cut to the four
//! largest and renormalised.

use crate::model::parts::Part;
use crate::pose::joints::{JOINT_COUNT, joint_index, parent};
use glam::Vec3;

/// Up to four (joint, weight) pairs; unused slots are (0, 0.0). Weights sum to 1.
pub type VertexWeights = [(u8, f32); 4];

/// The child whose segment is joint j's bone, or None for end joints (which carry no skin).
pub fn bone_child(j: usize) -> Option<usize> {
    // spine02's bone runs up to the neck, not to a shoulder blade.
    if Some(j) == joint_index("spine02") {
        return joint_index("neck01");
    }
    (j + 1..JOINT_COUNT).find(|&c| parent(c) == Some(j))
}

fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Skinning weights for the vertices of `tris` (with part `tri_parts[t]` per triangle), from
/// the rest joints. `smoothing` is the number of diffusion steps over the mesh graph.
pub fn skinning_weights(
    positions: &[Vec3],
    tris: &[[u32; 3]],
    tri_parts: &[Part],
    joints: &[Vec3; JOINT_COUNT],
    smoothing: usize,
) -> Vec<VertexWeights> {
    let (allowed, neighbours) = mesh_graph(positions.len(), tris, tri_parts);
    let mut w = inverse_distance_weights(positions, &allowed, joints);
    for _ in 0..smoothing {
        w = diffuse(&w, &neighbours, &allowed);
    }
    w.iter().map(four_largest).collect()
}

/// The joints a vertex of part `p` may take weight from, as a bit mask: the part's own bones,
/// and from each neighbouring part only the bones joined to its own in the skeleton (parent or
/// child): the trunk may follow the first neck joint but not the head, a lower leg its upper
/// arm but not the shoulder blade.
fn part_mask(p: Part) -> u64 {
    let own = p.bones();
    let mut m = 0u64;
    for &j in &own {
        m |= 1 << j;
    }
    for q in p.neighbours() {
        for j in q.bones() {
            let joined = own.iter().any(|&o| parent(j) == Some(o) || parent(o) == Some(j));
            if joined {
                m |= 1 << j;
            }
        }
    }
    m
}

/// Per vertex of `n`: the joints it may take weight from (those of the parts of its
/// triangles, [`part_mask`]) and its neighbours along the mesh edges.
fn mesh_graph(n: usize, tris: &[[u32; 3]], tri_parts: &[Part]) -> (Vec<u64>, Vec<Vec<u32>>) {
    let masks: Vec<u64> = Part::ALL.iter().map(|&p| part_mask(p)).collect();
    let mut allowed = vec![0u64; n];
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (t, tri) in tris.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            allowed[a as usize] |= masks[tri_parts[t].index()];
            // Each undirected edge appears twice on a closed mesh; record it once per end.
            if a < b {
                neighbours[a as usize].push(b);
                neighbours[b as usize].push(a);
            }
        }
    }
    (allowed, neighbours)
}

/// Normalised inverse-cube distances from each vertex to the allowed bones.
fn inverse_distance_weights(
    positions: &[Vec3],
    allowed: &[u64],
    joints: &[Vec3; JOINT_COUNT],
) -> Vec<[f32; JOINT_COUNT]> {
    let bones: Vec<(usize, Vec3, Vec3)> =
        (0..JOINT_COUNT).filter_map(|j| bone_child(j).map(|c| (j, joints[j], joints[c]))).collect();
    // A floor on the distance keeps weights finite on the bone and sets the blend sharpness.
    let scale = (joints[joint_index("spine02").expect("joint")].y).max(0.05);
    let d_min = 0.01 * scale;
    let mut w = vec![[0.0f32; JOINT_COUNT]; positions.len()];
    for v in 0..positions.len() {
        let mut sum = 0.0;
        for &(j, a, b) in &bones {
            if allowed[v] & (1 << j) == 0 {
                continue;
            }
            let d = segment_distance(positions[v], a, b).max(d_min) / scale;
            let x = 1.0 / (d * d * d);
            w[v][j] = x;
            sum += x;
        }
        if sum > 0.0 {
            for x in w[v].iter_mut() {
                *x /= sum;
            }
        }
    }
    w
}

/// One diffusion step: each vertex's weights become the mean of its own and its neighbours',
/// keeping only allowed joints.
fn diffuse(prev: &[[f32; JOINT_COUNT]], neighbours: &[Vec<u32>], allowed: &[u64]) -> Vec<[f32; JOINT_COUNT]> {
    let mut w = prev.to_vec();
    for v in 0..prev.len() {
        let k = neighbours[v].len() as f32;
        let mut acc = prev[v];
        for &u in &neighbours[v] {
            for (a, b) in acc.iter_mut().zip(&prev[u as usize]) {
                *a += b;
            }
        }
        let mut sum = 0.0;
        for (j, a) in acc.iter_mut().enumerate() {
            *a = if allowed[v] & (1 << j) != 0 { *a / (k + 1.0) } else { 0.0 };
            sum += *a;
        }
        if sum > 0.0 {
            for x in acc.iter_mut() {
                *x /= sum;
            }
            w[v] = acc;
        }
    }
    w
}

/// The four largest weights of `wv` (ties to the lower joint), renormalised.
fn four_largest(wv: &[f32; JOINT_COUNT]) -> VertexWeights {
    let mut order: Vec<usize> = (0..JOINT_COUNT).collect();
    order.sort_by(|&a, &b| wv[b].total_cmp(&wv[a]).then(a.cmp(&b)));
    let top: Vec<usize> = order.into_iter().take(4).filter(|&j| wv[j] > 0.0).collect();
    let sum: f32 = top.iter().map(|&j| wv[j]).sum();
    let mut out = [(0u8, 0.0f32); 4];
    for (slot, &j) in top.iter().enumerate() {
        out[slot] = (j as u8, wv[j] / sum);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bone_has_a_child_except_the_end_joints() {
        let ends: Vec<&str> = (0..JOINT_COUNT)
            .filter(|&j| bone_child(j).is_none())
            .map(|j| crate::pose::joints::JOINT_NAMES[j])
            .collect();
        assert_eq!(ends, ["lFinger", "rFinger", "nose", "lEarOuter", "rEarOuter", "lToe", "rToe", "tailEnd"]);
        assert_eq!(bone_child(2), joint_index("neck01"));
        assert_eq!(bone_child(0), Some(1));
    }
}
