//! Per-direction sampling tables of the environment map, so that next-event estimation from a
//! surface spends (nearly) no samples below the surface's horizon, and weighs the rest by
//! their cosine to the normal, as the diffuse integrand L cos does, or by a power of their
//! cosine to a glossy lobe's axis ([`super::aim`]).
//!
//! The sphere of axes (normals, or lobe axes) is cut into bins: a cube map in world space,
//! [`BINS_PER_EDGE`]^2 cells a face. The map's cells are grouped into blocks, at most
//! [`MAX_BLOCKS_X`] x [`MAX_BLOCKS_Y`] of them. Each bin and each block gets a cone that holds
//! all its directions. For each bin and block, the *factor* is the cosine between the two
//! cones' axes, to the power k of the lobe, but at least `FLOOR` (a tenth) times the k-th power of the
//! largest cosine between any axis of the bin and any direction of the block (see `factor`):
//! - a block some axis of the bin sees above its horizon keeps a positive weight;
//! - a block all of them see below gets none.
//!
//! A sample from a point whose axis falls in bin k picks a block in proportion to
//! factor x (the block's weight), then a cell of the block in proportion to its weight. So the
//! density is the map's own (unbinned) density times factor x (the map's total over the bin's
//! weighted total).
//!
//! The estimate stays unbiased for every BSDF: MIS weighs each sample with the densities of
//! both strategies, and BSDF samples cover the directions a bin leaves out. The envmap's MIS
//! compensation already relies on the same thing. An estimate without BSDF samples (the
//! shadow catcher's) aims about the normal with the cosine, and still reaches every direction
//! above the surface, through the floor.
//!
//! What the tables gain at equal samples on the cross-check scenes is logged in
//! `docs/benchmarks.md`.

use crate::math::distribution::{AliasSlot, Distribution1D, pick};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_PI_2;
use std::sync::Arc;

/// Cube-map cells along a face's edge: 6 x 8 x 8 = 384 bins, each within about 10 degrees of
/// its centre.
pub const BINS_PER_EDGE: usize = 8;
/// Most blocks across the map (in longitude).
pub const MAX_BLOCKS_X: usize = 32;
/// Most blocks down the map (in latitude).
pub const MAX_BLOCKS_Y: usize = 16;
const BIN_COUNT: usize = 6 * BINS_PER_EDGE * BINS_PER_EDGE;

/// The tables of one map. Every table is an alias table (one pick a sample), and tables of
/// the same kind share one allocation at a fixed stride, so that a sample's lookups depend on
/// each other's results but never on a table's address.
#[derive(Debug)]
pub struct NormalBins {
    /// Block width and height in cells, and the number of blocks across, as powers of two
    /// (shifts): a cell's block, and a block's cells, are shifts and masks away.
    shift_x: u32,
    shift_y: u32,
    shift_blocks_x: u32,
    /// Number of blocks (`blocks across x blocks down`), and as a float.
    block_count: usize,
    block_count_f: f32,
    /// Per bin, its blocks in proportion to factor x weight: `block_count` slots a bin.
    block_slots: Vec<AliasSlot>,
    /// Per block, its cells (row-major, `2^shift_x` across) in proportion to their weights;
    /// cells past the map's edge weigh nothing. Shared by every lobe's tables (one cell slot
    /// per cell: 16 MB for a 2048 x 1024 map).
    cell_slots: Arc<[AliasSlot]>,
    /// Per bin and block (bin-major), the factor times the map's total over the bin's
    /// weighted total: what the map's interpolated weight is multiplied by for the density on
    /// the unit square.
    scales: Vec<f32>,
    /// Per bin, whether any block has weight.
    lit: Vec<bool>,
}

/// The bin of normal `n` (of any length): index k = (face x E + i) x E + j, with the face 2 x
/// axis + (1 when the normal points down that axis), and (i, j) the cube-map cell of the two
/// other coordinates over the major one (in axis order).
#[inline]
pub fn bin_of(n: Vec3) -> usize {
    let a = n.abs();
    let (axis, s, t, m) = if a.x >= a.y && a.x >= a.z {
        (0, n.y, n.z, n.x)
    } else if a.y >= a.z {
        (1, n.x, n.z, n.y)
    } else {
        (2, n.x, n.y, n.z)
    };
    let face = 2 * axis + (m < 0.0) as usize;
    let inv = 1.0 / m.abs();
    let e = BINS_PER_EDGE as f32;
    // Through u32 (NaN becomes 0, so any normal gets a bin).
    let cell = |c: f32| (((c * inv + 1.0) * 0.5 * e) as u32).min(BINS_PER_EDGE as u32 - 1) as usize;
    (face * BINS_PER_EDGE + cell(s)) * BINS_PER_EDGE + cell(t)
}

/// The unit normal at (s, t) in \[0,1\]^2 across bin k's cell.
fn bin_point(k: usize, s: f32, t: f32) -> Vec3 {
    let e = BINS_PER_EDGE;
    let (face, i, j) = (k / (e * e), (k / e) % e, k % e);
    let a = (i as f32 + s) / e as f32 * 2.0 - 1.0;
    let b = (j as f32 + t) / e as f32 * 2.0 - 1.0;
    let m = if face % 2 == 0 { 1.0 } else { -1.0 };
    match face / 2 {
        0 => Vec3::new(m, a, b),
        1 => Vec3::new(a, m, b),
        _ => Vec3::new(a, b, m),
    }
    .normalize()
}

fn angle(a: Vec3, b: Vec3) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos()
}

/// A cone holding every normal of bin k. Its cell's edges are great circles (planes through
/// the cube's centre), so the cell is convex and its farthest point from the centre a corner.
fn bin_cone(k: usize) -> Cone {
    let c = bin_point(k, 0.5, 0.5);
    let r = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(s, t)| angle(c, bin_point(k, s, t)));
    Cone::new(c, r.into_iter().fold(0.0, f32::max) + 1e-3)
}

/// A cone holding every direction of the map between grid coordinates (x0, y0) and (x1, y1).
/// The angle from the centre has no maximum inside a region that does not hold the centre's
/// opposite (these are smaller than a hemisphere), so it is largest on the boundary. That is
/// sampled; between two samples the angle grows by at most the arc between them.
fn block_cone(direction: &impl Fn(f32, f32) -> Vec3, x0: f32, y0: f32, x1: f32, y1: f32) -> Cone {
    const STEPS: usize = 16;
    let c = direction(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (mut r, mut step) = (0.0f32, 0.0f32);
    for edge in 0..4 {
        let at = |s: f32| match edge {
            0 => direction(x0 + s * (x1 - x0), y0),
            1 => direction(x0 + s * (x1 - x0), y1),
            2 => direction(x0, y0 + s * (y1 - y0)),
            _ => direction(x1, y0 + s * (y1 - y0)),
        };
        let mut prev = at(0.0);
        r = r.max(angle(c, prev));
        for k in 1..=STEPS {
            let p = at(k as f32 / STEPS as f32);
            r = r.max(angle(c, p));
            step = step.max(angle(prev, p));
            prev = p;
        }
    }
    Cone::new(c, r + step + 1e-3)
}

/// A cone of directions: its axis, and the cosine and sine of its half-angle.
#[derive(Clone, Copy, Debug)]
struct Cone {
    axis: Vec3,
    cos: f32,
    sin: f32,
}

impl Cone {
    fn new(axis: Vec3, radius: f32) -> Self {
        let (sin, cos) = radius.min(FRAC_PI_2).sin_cos();
        Self { axis, cos, sin }
    }
}

/// Share of the bound a block keeps at least (see [`factor`]).
const FLOOR: f32 = 0.1;

/// The factor of a bin's axes `n` and a block's directions `d` for the lobe cos^k, k =
/// 2^`lobe`: the
/// cosine between their axes to the power k (a block's weight is then near the integrand's, L
/// cos for the diffuse k = 1), but never below [`FLOOR`] times the k-th power of the largest
/// cosine between any axis and direction of the two. So a block some normal of the bin sees
/// above its horizon is still drawn, which the shadow catcher's estimate needs (it has no BSDF
/// samples to cover what the bins leave out). The axes' cosine, rather than the plain bound
/// alone, keeps a block's weight near the integrand's.
fn factor(n: Cone, d: Cone, lobe: u32) -> f32 {
    // With theta the angle between the axes and r the sum of the half-angles, the bound is
    // cos(max(theta - r, 0)), and 0 from theta - r = pi/2 on; the radii are below pi/2 each,
    // so r < pi and cos(theta - r) = cos(theta) cos(r) + sin(theta) sin(r) needs no acos.
    let c = n.axis.dot(d.axis).clamp(-1.0, 1.0);
    let (cos_r, sin_r) = (n.cos * d.cos - n.sin * d.sin, n.sin * d.cos + n.cos * d.sin);
    let bound = if c >= cos_r { 1.0 } else { (c * cos_r + (1.0 - c * c).sqrt() * sin_r).max(0.0) };
    // (For k = 1 the same value as c.max(FLOOR * bound), the bound being non-negative.)
    power_of_lobe(c.max(0.0), lobe).max(FLOOR * power_of_lobe(bound, lobe))
}

/// x^(2^lobe), by squaring (powi is a library call).
fn power_of_lobe(mut x: f32, lobe: u32) -> f32 {
    for _ in 0..lobe {
        x *= x;
    }
    x
}

/// What the tables of every lobe share: the map's cells grouped in blocks, each block's
/// table of its cells, total weight and cone of directions.
#[derive(Debug)]
pub struct Blocks {
    shift_x: u32,
    shift_y: u32,
    shift_blocks_x: u32,
    block_count: usize,
    /// The map's number of cells.
    cell_count: f64,
    /// Per block, its cells in proportion to their weights (see [`NormalBins`]).
    cell_slots: Arc<[AliasSlot]>,
    sums: Vec<f64>,
    cones: Vec<Cone>,
}

impl Blocks {
    /// The blocks of cell weights `cells` (row-major, `cw x ch`), where `direction(x, y)` is the
    /// map's unit world direction at grid coordinates (x, y) (cell (i, j) spans x in
    /// \[i, i+1\], y in \[j, j+1\]).
    pub fn new(cells: &[f32], cw: usize, ch: usize, direction: impl Fn(f32, f32) -> Vec3) -> Self {
        let shift = |n: usize| n.next_power_of_two().trailing_zeros();
        let (shift_x, shift_y) = (shift(cw.div_ceil(MAX_BLOCKS_X)), shift(ch.div_ceil(MAX_BLOCKS_Y)));
        let (bw, bh) = (1usize << shift_x, 1usize << shift_y);
        // Blocks past the map's right edge (to make the count across a power of two) are empty.
        let shift_blocks_x = shift(cw.div_ceil(bw));
        let (blocks_x, blocks_y) = (1usize << shift_blocks_x, ch.div_ceil(bh));
        let block_count = blocks_x * blocks_y;
        let (mut cell_slots, mut sums, mut cones) = (Vec::new(), Vec::new(), Vec::new());
        for b in 0..block_count {
            let (x0, y0) = ((b % blocks_x) * bw, (b / blocks_x) * bh);
            let weight = |i: usize| {
                let (x, y) = (x0 + i % bw, y0 + i / bw);
                if x < cw && y < ch { cells[y * cw + x] } else { 0.0 }
            };
            let weights: Vec<f32> = (0..bw * bh).map(weight).collect();
            sums.push(weights.iter().map(|&v| v as f64).sum::<f64>());
            cell_slots.extend(Distribution1D::new(&weights).into_slots());
            let (x1, y1) = ((x0 + bw).min(cw), (y0 + bh).min(ch));
            // (An empty block past the edge gets a cone it never needs.)
            cones.push(block_cone(&direction, x0.min(cw) as f32, y0 as f32, x1.max(x0.min(cw) + 1) as f32, y1 as f32));
        }
        let cell_count = (cw * ch) as f64;
        let cell_slots = cell_slots.into();
        Self { shift_x, shift_y, shift_blocks_x, block_count, cell_count, cell_slots, sums, cones }
    }
}

impl NormalBins {
    /// The tables of the lobe cos^k, k = 2^`lobe`, over the map's `blocks`.
    pub fn new(blocks: &Blocks, lobe: u32) -> Self {
        let Blocks { shift_x, shift_y, shift_blocks_x, block_count, cell_count, ref cell_slots, ref sums, ref cones } =
            *blocks;
        let (mut scales, mut block_slots, mut lit) = (Vec::new(), Vec::new(), Vec::new());
        for bin in 0..BIN_COUNT {
            let axes = bin_cone(bin);
            let factors: Vec<f32> = cones.iter().map(|&block| factor(axes, block, lobe)).collect();
            let weighted: Vec<f64> = factors.iter().zip(sums).map(|(&f, &s)| f as f64 * s).collect();
            let total: f64 = weighted.iter().sum();
            // A block is picked with weighted / total, its cell with weight / sum, and the
            // point in the cell with bilinear / weight: the density on the unit square is the
            // interpolated weight x factor x (cells / total).
            let inv_norm = if total > 0.0 { cell_count / total } else { 0.0 };
            scales.extend(factors.iter().map(|&f| (f as f64 * inv_norm) as f32));
            let weighted: Vec<f32> = weighted.iter().map(|&w| w as f32).collect();
            block_slots.extend(Distribution1D::new(&weighted).into_slots());
            lit.push(total > 0.0);
        }
        let block_count_f = block_count as f32;
        let cell_slots = Arc::clone(cell_slots);
        Self { shift_x, shift_y, shift_blocks_x, block_count, block_count_f, block_slots, cell_slots, scales, lit }
    }

    /// Picks a cell for a normal in bin `k`: its (column, row), `u` rescaled to \[0,1)^2 within
    /// it, and the scale of its density (see [`Self::scale`]); `None` when nothing of the map
    /// is above any normal of the bin. The block takes `u.x`, the cell in it `u.y`, so that
    /// each keeps bits for the point in the cell.
    #[inline]
    pub fn sample_cell(&self, k: usize, u: Vec2) -> Option<((usize, usize), Vec2, f32)> {
        if !self.lit[k] {
            return None;
        }
        let n = self.block_count;
        let (b, rx) = pick(&self.block_slots[k * n..][..n], self.block_count_f, u.x);
        let per_block = 1usize << (self.shift_x + self.shift_y);
        let (c, ry) = pick(&self.cell_slots[b * per_block..][..per_block], per_block as f32, u.y);
        let (bx, by) = (b & ((1 << self.shift_blocks_x) - 1), b >> self.shift_blocks_x);
        let cx = (bx << self.shift_x) + (c & ((1 << self.shift_x) - 1));
        let cy = (by << self.shift_y) + (c >> self.shift_x);
        Some(((cx, cy), Vec2::new(rx, ry), self.scales[k * n + b]))
    }

    /// What the map's interpolated weight in cell (xi, yi) is multiplied by to give the density
    /// on the unit square of directions drawn for a normal in bin `k` (0 where none are).
    #[inline]
    pub fn scale(&self, k: usize, xi: usize, yi: usize) -> f32 {
        let b = ((yi >> self.shift_y) << self.shift_blocks_x) + (xi >> self.shift_x);
        self.scales[k * self.block_count + b]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sampling::square_to_uniform_sphere;

    /// The envmap's lat-long grid over `cw x ch` cells.
    fn lat_long(cw: usize, ch: usize) -> impl Fn(f32, f32) -> Vec3 {
        move |x: f32, y: f32| {
            let (phi, theta) = (x / cw as f32 * std::f32::consts::TAU, y / ch as f32 * std::f32::consts::PI);
            Vec3::new(phi.sin() * theta.sin(), theta.cos(), -phi.cos() * theta.sin())
        }
    }

    fn inside(c: Cone, d: Vec3) -> bool {
        d.dot(c.axis) >= c.cos - 1e-6
    }

    #[test]
    fn every_normal_lies_in_the_cone_of_its_bin() {
        let mut rng = crate::sampler::Sampler::new(3, 0, 0);
        let cones: Vec<_> = (0..BIN_COUNT).map(bin_cone).collect();
        let mut seen = vec![false; BIN_COUNT];
        for _ in 0..200_000 {
            let n = square_to_uniform_sphere(rng.next_2d());
            let k = bin_of(n);
            seen[k] = true;
            assert!(inside(cones[k], n), "{n} outside the cone of its bin {k}");
            // The centre of a bin falls in that bin.
            assert_eq!(bin_of(bin_point(k, 0.5, 0.5)), k);
        }
        assert!(seen.iter().all(|&s| s), "some bin never reached");
        assert!(cones.iter().all(|c| c.cos > 0.98), "bins wider than about 11 degrees");
    }

    #[test]
    fn a_block_any_normal_of_a_bin_sees_above_its_horizon_gets_a_share_of_the_cosine() {
        // A 100 x 50 map of cells in blocks of 4 x 4 (the last row of blocks half full).
        let (cw, ch) = (100usize, 50usize);
        let direction = lat_long(cw, ch);
        let bins = NormalBins::new(&Blocks::new(&vec![1.0; cw * ch], cw, ch, &direction), 0);
        assert_eq!((bins.shift_x, bins.shift_y, bins.shift_blocks_x, bins.block_count), (2, 2, 5, 32 * 13));
        let mut rng = crate::sampler::Sampler::new(5, 0, 0);
        let (mut seen_below, mut seen_above) = (0, 0);
        for _ in 0..100_000 {
            let n = square_to_uniform_sphere(rng.next_2d());
            let (x, y) = (rng.next_1d() * cw as f32, rng.next_1d() * ch as f32);
            let (d, k, (xi, yi)) = (direction(x, y), bin_of(n), (x as usize, y as usize));
            let (x0, y0) = ((xi & !3) as f32, (yi & !3) as f32);
            let block = block_cone(&direction, x0, y0, (x0 + 4.0).min(cw as f32), (y0 + 4.0).min(ch as f32));
            assert!(inside(block, d), "{d} outside the cone of its block at ({x0}, {y0})");
            let f = factor(bin_cone(k), block, 0);
            let cos = n.dot(d);
            assert!(f >= FLOOR * cos - 1e-6, "bin {k}, block at ({x0}, {y0}): factor {f}, cos {cos}");
            if cos > 0.0 {
                // Drawn from there: the scale is the factor over the bin's norm.
                assert!(bins.scale(k, xi, yi) > 0.0);
                seen_above += 1;
            } else if f == 0.0 {
                seen_below += 1;
            }
        }
        // Most of what is below a normal's horizon is left out.
        assert!(seen_above > 45_000 && seen_below > 30_000, "{seen_above} {seen_below}");
    }

    #[test]
    fn cells_are_drawn_by_factor_times_weight() {
        // 8 x 8 cells, one a block: the chosen bin's scales, times the weights, are the
        // probabilities.
        let (cw, ch) = (8usize, 8usize);
        let w: Vec<f32> = (0..cw * ch).map(|k| [1.0, 3.0, 0.0, 2.0, 5.0, 1.0, 4.0][k % 7]).collect();
        let bins = NormalBins::new(&Blocks::new(&w, cw, ch, lat_long(cw, ch)), 0);
        let k = bin_of(Vec3::Y);
        let (nx, ny) = (20_000usize, 50usize);
        let mut counts = vec![0usize; cw * ch];
        for j in 0..ny {
            for i in 0..nx {
                let u = Vec2::new((i as f32 + 0.5) / nx as f32, (j as f32 + 0.5) / ny as f32);
                let ((x, y), r, s) = bins.sample_cell(k, u).expect("the sky is above");
                assert!((0.0..1.0).contains(&r.x) && (0.0..1.0).contains(&r.y));
                assert_eq!(s, bins.scale(k, x, y));
                counts[y * cw + x] += 1;
            }
        }
        for c in 0..cw * ch {
            // Probability = weight x scale / cells.
            let p = w[c] * bins.scale(k, c % cw, c / cw) / (cw * ch) as f32;
            assert!((counts[c] as f32 / (nx * ny) as f32 - p).abs() < 2e-4, "cell {c}: {counts:?}");
        }
        // Normals facing up never draw the bottom row (within 22.5 degrees of straight down).
        assert_eq!(counts[7 * cw..].iter().sum::<usize>(), 0);
        assert_eq!(bins.scale(k, 0, 7), 0.0);
        // A bin that sees nothing draws nothing: a map lit only at the bottom row, from above.
        let bottom: Vec<f32> = (0..cw * ch).map(|k| if k >= 7 * cw { 1.0 } else { 0.0 }).collect();
        assert!(
            NormalBins::new(&Blocks::new(&bottom, cw, ch, lat_long(cw, ch)), 0)
                .sample_cell(k, Vec2::splat(0.5))
                .is_none()
        );
    }

    #[test]
    fn narrower_lobes_draw_nearer_their_axis_and_keep_the_floor_above_the_horizon() {
        // A uniform 64 x 32 map: the samples' mean cosine to the bin's axis grows with k, as
        // cos^k's does (1/(k + 2)-ish spread), and every block above all of the bin's axes'
        // horizons keeps a positive scale.
        let (cw, ch) = (64usize, 32usize);
        let direction = lat_long(cw, ch);
        let axis = Vec3::new(0.3, 0.8, -0.52).normalize();
        let k_bin = bin_of(axis);
        let mut means = Vec::new();
        let blocks = Blocks::new(&vec![1.0; cw * ch], cw, ch, &direction);
        for lobe in 0..4 {
            let bins = NormalBins::new(&blocks, lobe);
            let (n, mut sum) = (40_000usize, 0.0f64);
            let mut rng = crate::sampler::Sampler::new(11, lobe as u64, 0);
            for _ in 0..n {
                let ((x, y), r, _) = bins.sample_cell(k_bin, rng.next_2d()).expect("lit");
                sum += direction(x as f32 + r.x, y as f32 + r.y).dot(axis) as f64;
            }
            means.push(sum / n as f64);
            let cone = bin_cone(k_bin);
            for yi in 0..ch {
                for xi in 0..cw {
                    let c = direction(xi as f32 + 0.5, yi as f32 + 0.5).dot(cone.axis);
                    if c > 0.5 {
                        assert!(bins.scale(k_bin, xi, yi) > 0.0, "lobe {lobe}: cell ({xi}, {yi}) left out");
                    }
                }
            }
        }
        // cos^k times the solid angle has mean cosine (k + 1) / (k + 2): 0.67, 0.75, 0.83, 0.9
        // (less for the bins' and blocks' width).
        assert!(means.windows(2).all(|w| w[1] > w[0] + 0.03), "{means:?}");
        assert!(means[0] > 0.55 && means[3] > 0.8, "{means:?}");
    }
}
