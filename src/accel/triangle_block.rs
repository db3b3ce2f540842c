//! The triangles of a cluster ([`super::clusters`]) stored side by side, structure-of-arrays,
//! so that one ray is tested against the whole cluster (at most 8 triangles) in one 8-wide
//! SIMD test (one AVX register a value in the default x86-64 build); a BVH leaf holds one
//! cluster.
//!
//! The arithmetic is obvhs' `RtTriangle::intersect` (e1 = v0 - v1, e2 = v2 - v0, ng = e1 x e2,
//! the same products, sums and division in the same order), lane by lane, so a leaf reports
//! bit for bit the distances the scalar test gives: images do not change, only their cost.

use super::decoded_cwbvh::{DecodedNode, set_bits};
use super::huge_pages::HugeVec;
use glam::Vec3A;
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use wide::f32x8;

/// Triangles per block: a cluster's most.
pub const LANES: usize = 8;

/// A cluster's triangles, per component: v0, the edges and the unnormalised normal; unused
/// lanes are degenerate and never reported. (Computing the normal at each test instead, a
/// quarter less memory, spilled registers and was slower on the 500k benchmark mesh.)
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct LeafBlock {
    v0: [f32x8; 3],
    e1: [f32x8; 3],
    e2: [f32x8; 3],
    ng: [f32x8; 3],
}

/// Per-ray constants of the leaf test.
#[derive(Clone, Copy, Debug)]
pub struct BlockRay {
    o: [f32x8; 3],
    d: [f32x8; 3],
    t_min: f32x8,
}

impl BlockRay {
    /// The constants for `ray`.
    #[inline(always)]
    pub fn new(ray: &Ray) -> Self {
        let (o, d) = (ray.origin, ray.direction);
        Self {
            o: [f32x8::splat(o.x), f32x8::splat(o.y), f32x8::splat(o.z)],
            d: [f32x8::splat(d.x), f32x8::splat(d.y), f32x8::splat(d.z)],
            t_min: f32x8::splat(ray.tmin),
        }
    }
}

/// a x b, component x = a.y b.z - a.z b.y (glam's order of operations).
#[inline(always)]
fn cross(a: &[f32x8; 3], b: &[f32x8; 3]) -> [f32x8; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// a . b summed as (x + y) + z (glam's order).
#[inline(always)]
fn dot(a: &[f32x8; 3], b: &[f32x8; 3]) -> f32x8 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl LeafBlock {
    fn pack(tris: &[RtTriangle]) -> Self {
        assert!(tris.len() <= LANES);
        let lane = |f: &dyn Fn(&RtTriangle) -> Vec3A| {
            let mut c = [[0.0f32; LANES]; 3];
            for (i, t) in tris.iter().enumerate() {
                let v = f(t);
                (c[0][i], c[1][i], c[2][i]) = (v.x, v.y, v.z);
            }
            c.map(f32x8::from)
        };
        Self { v0: lane(&|t| t.v0), e1: lane(&|t| t.e1), e2: lane(&|t| t.e2), ng: lane(&|t| t.ng) }
    }

    #[cfg(test)]
    fn triangle(&self, i: usize) -> RtTriangle {
        let get = |c: &[f32x8; 3]| Vec3A::new(c[0].to_array()[i], c[1].to_array()[i], c[2].to_array()[i]);
        RtTriangle { v0: get(&self.v0), e1: get(&self.e1), e2: get(&self.e2), ng: get(&self.ng) }
    }

    /// Distances to the triangles of the first `count` lanes that the ray meets within
    /// \[t_min, t_max), and the bits of those lanes; with the barycentrics of the second and
    /// third corners (the values of obvhs' `RtTriangle::compute_barycentric`, to rounding:
    /// it divides where this multiplies by the reciprocal). Lanes without a bit hold garbage.
    #[inline(always)]
    fn hits(&self, r: &BlockRay, t_max: f32, count: u32) -> (f32x8, u32, [f32x8; 2]) {
        let c = [self.v0[0] - r.o[0], self.v0[1] - r.o[1], self.v0[2] - r.o[2]];
        let rr = cross(&r.d, &c);
        let inv_det = f32x8::ONE / dot(&self.ng, &r.d);
        let u = dot(&rr, &self.e2) * inv_det;
        let v = dot(&rr, &self.e1) * inv_det;
        let w = f32x8::ONE - u - v;
        let t = dot(&self.ng, &c) * inv_det;
        // Inside: u, v and w all without a sign bit (the scalar test reads the bits, so that
        // -0.0 is outside and a NaN with a clear sign bit inside, exactly as there).
        let inside = (u | v | w).is_sign_positive();
        let ok = inside & inv_det.simd_ne(f32x8::ZERO) & t.simd_ge(r.t_min) & t.simd_lt(f32x8::splat(t_max));
        let bits = ok.to_bitmask() & ((1 << count) - 1);
        (t, bits, [u, v])
    }
}

/// A triangle a ray meets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafHit {
    /// The triangle, in the clusters' triangle order.
    pub primitive: u32,
    /// Distance along the ray.
    pub t: f32,
    /// Barycentric coordinate of the triangle's second corner.
    pub b1: f32,
    /// Barycentric coordinate of the third.
    pub b2: f32,
}

/// The triangles of a scene, one block per cluster, in the order of the BVH's primitives (a
/// leaf's clusters are [`DecodedNode::leaf_primitives`]).
#[derive(Debug, Default)]
pub struct TriangleBlocks {
    blocks: HugeVec<LeafBlock>,
    /// Per cluster (block): its first triangle, in the clusters' triangle order, and how many
    /// it holds.
    clusters: Vec<(u32, u32)>,
}

impl TriangleBlocks {
    /// Packs `tris` (cluster after cluster, as `clusters` lists them) into one block per
    /// cluster.
    pub fn new(clusters: Vec<(u32, u32)>, tris: &[RtTriangle]) -> Self {
        let blocks = HugeVec::collect(
            clusters.iter().map(|&(first, n)| LeafBlock::pack(&tris[first as usize..(first + n) as usize])),
        );
        Self { blocks, clusters }
    }

    /// The scalar triangle `t` (in the clusters' triangle order) of cluster `c`.
    #[cfg(test)]
    fn triangle(&self, c: u32, t: u32) -> RtTriangle {
        let (first, _) = self.clusters[c as usize];
        self.blocks[c as usize].triangle((t - first) as usize)
    }

    /// The blocks of the clusters of the leaf in slot `c` of `node`, with each one's (first
    /// triangle, count).
    #[inline(always)]
    fn leaf_clusters(&self, node: &DecodedNode, c: u32) -> impl Iterator<Item = (&LeafBlock, &(u32, u32))> {
        let r = node.leaf_primitives(c);
        let range = r.start as usize..r.end as usize;
        self.blocks[range.clone()].iter().zip(&self.clusters[range])
    }

    /// The nearest triangle closer than `t_max` in the leaves `slots` of `node`. Among equal
    /// distances the highest triangle (in the clusters' order) wins, whatever order the
    /// leaves' blocks are tested in.
    #[inline(always)]
    pub fn closest(&self, r: &BlockRay, node: &DecodedNode, slots: u32, t_max: f32) -> Option<LeafHit> {
        let mut best: Option<LeafHit> = None;
        let mut limit = t_max;
        // (Plain loops: the same as a flat_map over the leaves, with less iterator state.)
        for c in set_bits(slots) {
            for (block, &(first, n)) in self.leaf_clusters(node, c) {
                let (t, bits, [u, v]) = block.hits(r, limit, n);
                let t = t.to_array();
                for lane in set_bits(bits) {
                    let lane = lane as usize;
                    let (p, tl) = (first + lane as u32, t[lane]);
                    // Strictly closer, or as close and a higher triangle.
                    if best.is_none_or(|b| tl < b.t || (tl == b.t && p > b.primitive)) {
                        let (b1, b2) = (u.as_array()[lane], v.as_array()[lane]);
                        best = Some(LeafHit { primitive: p, t: tl, b1, b2 });
                        // Later clusters may tie with this hit and win it by a higher index.
                        limit = tl.next_up();
                    }
                }
            }
        }
        best
    }

    /// True when a triangle in the leaves `slots` of `node` is met closer than `t_max`.
    #[inline(always)]
    pub fn any(&self, r: &BlockRay, node: &DecodedNode, slots: u32, t_max: f32) -> bool {
        set_bits(slots).any(|c| self.leaf_clusters(node, c).any(|(block, &(_, n))| block.hits(r, t_max, n).1 != 0))
    }
}

#[cfg(test)]
mod tests {
    use super::super::clusters::ClusteredBvh;
    use super::super::decoded_cwbvh::DecodedCwBvh;
    use super::*;
    use obvhs::triangle::Triangle;

    #[test]
    fn leaves_report_exactly_what_the_scalar_loop_finds() {
        let mut rng = crate::sampler::Sampler::new(3, 0, 0);
        let mut next = || rng.next_1d() * 2.0 - 1.0;
        let mut tris = Vec::new();
        while tris.len() < 400 {
            let c = Vec3A::new(next(), next(), next());
            let e1 = Vec3A::new(next(), next(), next()) * 0.3;
            let e2 = Vec3A::new(next(), next(), next()) * 0.3;
            let t = Triangle { v0: c, v1: c + e1, v2: c + e2 };
            tris.push(t);
            // Every fifth triangle twice: equal distances, where the tie rule decides which
            // one is reported.
            if tris.len().is_multiple_of(5) {
                tris.push(t);
            }
        }
        let clustered = ClusteredBvh::new(&tris);
        let ordered: Vec<RtTriangle> =
            clustered.triangles.iter().map(|&i| RtTriangle::from(&tris[i as usize])).collect();
        let dec = DecodedCwBvh::new(&clustered.bvh);
        let blocks = TriangleBlocks::new(clustered.clusters, &ordered);
        for (c, &(first, n)) in blocks.clusters.iter().enumerate() {
            for t in first..first + n {
                assert!(blocks.triangle(c as u32, t) == ordered[t as usize]);
            }
        }
        let (mut tested, mut hits, mut ties) = (0, 0, 0);
        for _ in 0..400 {
            let o = Vec3A::new(next() * 2.0, next() * 2.0, next() * 2.0);
            let aim = &ordered[((next().abs() * ordered.len() as f32) as usize).min(ordered.len() - 1)];
            let target = aim.v0 - aim.e1 * (next().abs() * 0.5) + aim.e2 * (next().abs() * 0.5);
            let ray = Ray::new(o, (target - o).normalize(), 0.0, (target - o).length() * (1.0 + next()));
            let br = BlockRay::new(&ray);
            // Every node, with all its leaf children and with a random subset of them.
            for node in &dec.nodes {
                let subset = node.leaf_slots as u32 & ((next().abs() * 256.0) as u32);
                for slots in [node.leaf_slots as u32, subset] {
                    let (mut expect, mut any): (Option<(u32, f32)>, bool) = (None, false);
                    for c in set_bits(slots) {
                        let r = node.leaf_primitives(c);
                        for &(first, n) in &blocks.clusters[r.start as usize..r.end as usize] {
                            for p in first..first + n {
                                let t = ordered[p as usize].intersect(&ray);
                                any |= t < ray.tmax;
                                ties += (t < ray.tmax && expect.is_some_and(|e| e.1 == t)) as u32;
                                if t < ray.tmax && expect.is_none_or(|e| t < e.1 || (t == e.1 && p > e.0)) {
                                    expect = Some((p, t));
                                }
                                tested += 1;
                            }
                        }
                    }
                    let got = blocks.closest(&br, node, slots, ray.tmax);
                    assert_eq!(got.map(|g| (g.primitive, g.t.to_bits())), expect.map(|e| (e.0, e.1.to_bits())));
                    if let Some(g) = got {
                        // obvhs' barycentrics, up to its division against this multiplication.
                        let b = ordered[g.primitive as usize].compute_barycentric(&ray);
                        let close = |x: f32, y: f32| (x - y).abs() <= 4.0 * f32::EPSILON * x.abs().max(1.0);
                        assert!(close(g.b1, b.x) && close(g.b2, b.y), "{g:?} vs {b}");
                    }
                    assert_eq!(blocks.any(&br, node, slots, ray.tmax), any);
                    hits += got.is_some() as u32;
                }
            }
        }
        assert!(tested > 50_000 && hits > 300 && ties > 30, "{tested} tests, {hits} hits, {ties} ties");
    }
}
