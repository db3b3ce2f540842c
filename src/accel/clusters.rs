//! Triangle clusters: a CWBVH whose primitives are groups of up to eight neighbouring
//! triangles, each tested in one 8-wide SIMD block ([`super::triangle_block`]).
//!
//! A CWBVH built over single triangles (obvhs' `build_cwbvh_from_tris`) keeps at most three
//! in a leaf, and its collapse prices a triangle at 0.3 of a node test, so its leaves average
//! 1.5 triangles: most of a SIMD test is wasted, and rays visit more nodes than they need (on
//! a 500,000-triangle mesh: 335,454 leaves). So the build runs obvhs' steps in two stages:
//!
//! 1. obvhs' BVH2 over the triangles (`build_bvh2_from_tris`: PLOC, reinsertion, and its SAH
//!    leaf collapse with at most [`CLUSTER_SIZE`] primitives per leaf, then reinsertion
//!    again). Its traversal cost is set to the block's width, so that two sibling leaves
//!    merge whenever they fit in one block: a block costs one test however full it is.
//! 2. each leaf of that BVH2 becomes one cluster, and obvhs converts the BVH2 over clusters
//!    into a CWBVH (`bvh2_to_cwbvh`, as `build_cwbvh_from_tris` does), with
//!    [`CLUSTERS_PER_LEAF`] cluster in a leaf.
//!
//! Against clusters of up to four, rays visit about as many nodes but test fewer clusters,
//! since fuller clusters leave fewer to test: the counts and what they did to the speed are in
//! `docs/benchmarks.md` (a368d2a).

use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::triangle::Triangle;
use std::time::Duration;

/// Most triangles in a cluster: the lanes of a block.
pub const CLUSTER_SIZE: u32 = super::triangle_block::LANES as u32;

/// Most clusters in a CWBVH leaf: one (two or three made leaves the nodes would otherwise
/// separate, and rays tested more clusters).
pub const CLUSTERS_PER_LEAF: u32 = 1;

/// A CWBVH over triangle clusters.
pub struct ClusteredBvh {
    /// The CWBVH; its primitives are clusters, numbered in its leaf order (primitive `p` is
    /// cluster `p`).
    pub bvh: CwBvh,
    /// Per cluster, in the CWBVH's leaf order: its first triangle in [`Self::triangles`] and
    /// how many it holds (1 to [`CLUSTER_SIZE`]).
    pub clusters: Vec<(u32, u32)>,
    /// Indices of the input triangles, cluster after cluster.
    pub triangles: Vec<u32>,
}

impl ClusteredBvh {
    /// Builds the clusters and their CWBVH over `tris` (not empty).
    pub fn new(tris: &[Triangle]) -> Self {
        // The collapse merges two leaves when area(parent) * (count - cost) is at most the
        // children's area * count: with the cost at the block's width, always when they fit.
        let params = BvhBuildParams {
            max_prims_per_leaf: CLUSTER_SIZE,
            collapse_traversal_cost: CLUSTER_SIZE as f32,
            ..BvhBuildParams::medium_build()
        };
        let bvh2 = build_bvh2_from_tris(tris, params, &mut Duration::default());
        let (over_clusters, members) = one_cluster_per_leaf(&bvh2);
        let bvh = bvh2_to_cwbvh(&over_clusters, CLUSTERS_PER_LEAF, true, false);
        let mut clusters = Vec::with_capacity(members.len());
        let mut triangles = Vec::with_capacity(tris.len());
        for &c in &bvh.primitive_indices {
            let (first, n) = members[c as usize];
            clusters.push((triangles.len() as u32, n));
            triangles.extend_from_slice(&bvh2.primitive_indices[first as usize..(first + n) as usize]);
        }
        Self { bvh, clusters, triangles }
    }
}

/// The BVH2 with each leaf holding one primitive, its cluster (numbered in the order leaves
/// are reached from the root), and per cluster the range of `bvh2.primitive_indices` it holds.
fn one_cluster_per_leaf(bvh2: &Bvh2) -> (Bvh2, Vec<(u32, u32)>) {
    let mut nodes = bvh2.nodes.clone();
    let mut members = Vec::new();
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        let node = &mut nodes[i];
        if node.is_leaf() {
            members.push((node.first_index, node.prim_count));
            node.first_index = members.len() as u32 - 1;
            node.prim_count = 1;
        } else {
            stack.extend([node.first_index as usize, node.first_index as usize + 1]);
        }
    }
    let primitive_indices = (0..members.len() as u32).collect();
    (Bvh2 { nodes, primitive_indices, ..Bvh2::default() }, members)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Sampler;
    use glam::Vec3A;

    #[test]
    fn every_triangle_is_in_exactly_one_cluster_of_at_most_a_block() {
        let mut rng = Sampler::new(21, 0, 0);
        let mut next = || rng.next_1d() * 2.0 - 1.0;
        for count in [1usize, 2, 3, 5, 9, 40, 2000] {
            let tris: Vec<Triangle> = (0..count)
                .map(|_| {
                    let c = Vec3A::new(next(), next(), next()) * 3.0;
                    Triangle {
                        v0: c,
                        v1: c + Vec3A::new(0.1, next() * 0.1, 0.0),
                        v2: c + Vec3A::new(0.0, 0.1, next() * 0.1),
                    }
                })
                .collect();
            let c = ClusteredBvh::new(&tris);
            let mut seen = vec![0u32; count];
            for &t in &c.triangles {
                seen[t as usize] += 1;
            }
            assert!(seen.iter().all(|&s| s == 1), "{count} triangles: {seen:?}");
            let mut next_first = 0;
            for &(first, n) in &c.clusters {
                assert!(first == next_first && (1..=CLUSTER_SIZE).contains(&n));
                next_first += n;
            }
            assert_eq!(next_first as usize, count);
            assert_eq!(c.bvh.primitive_indices.len(), c.clusters.len());
            if count >= 2000 {
                let mean = count as f32 / c.clusters.len() as f32;
                // Siblings merge whenever they fit in a block, so clusters are well over half
                // full (5.6 triangles when this was written).
                assert!(mean > 4.5, "{mean} triangles per cluster");
            }
        }
    }
}
