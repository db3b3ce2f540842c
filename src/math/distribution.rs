//! Discrete and piecewise-constant distributions: picking triangles by area, emitters by
//! weight, and envmap texels by luminance.

use glam::Vec2;

/// The largest f32 below 1.
const BELOW_ONE: f32 = 1.0 - f32::EPSILON / 2.0;

/// A discrete distribution over `n` items with non-negative weights, sampled in constant
/// time by Walker's alias method (Vose's construction): `n` equal slots, each holding its own
/// item with probability `prob` and its alias otherwise. Envmap sampling spent over a quarter
/// of its time in the two binary searches a cumulative table needs.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    slots: Vec<AliasSlot>,
    /// The number of slots as a float (a usize takes several instructions to convert).
    len_f: f32,
    /// The (unnormalised) sum of all weights.
    total: f64,
}

/// One slot of an alias table.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AliasSlot {
    /// Probability of the slot's own item, given the slot.
    prob: f32,
    /// The item taken otherwise.
    alias: u32,
}

impl Distribution1D {
    /// Builds the distribution; all-zero (or empty) weights give a uniform one so that sampling
    /// never divides by zero.
    pub fn new(weights: &[f32]) -> Self {
        let n = weights.len().max(1);
        let clean = |w: f32| if w.is_finite() && w > 0.0 { w as f64 } else { 0.0 };
        let total: f64 = weights.iter().map(|&w| clean(w)).sum();
        let scaled: Vec<f64> =
            if total > 0.0 { weights.iter().map(|&w| clean(w) * n as f64 / total).collect() } else { vec![1.0; n] };
        // Vose: pair each item below the mean with one above it, which gives the slot its
        // remainder. Items still waiting at the end hold (up to rounding) exactly one slot's
        // worth; zero-weight items never reach that state, so they are never picked.
        let mut slots: Vec<AliasSlot> = (0..n as u32).map(|i| AliasSlot { prob: 1.0, alias: i }).collect();
        let mut left = scaled.clone();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| left[i] < 1.0);
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            slots[s] = AliasSlot { prob: left[s] as f32, alias: l as u32 };
            left[l] -= 1.0 - left[s];
            if left[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        for i in small.into_iter().chain(large) {
            // A leftover with no weight of its own (possible only through rounding) sends
            // its whole slot to the heaviest item.
            if scaled[i] <= 0.0 {
                let heaviest = (0..n).max_by(|&a, &b| scaled[a].total_cmp(&scaled[b])).unwrap_or(0);
                slots[i] = AliasSlot { prob: 0.0, alias: heaviest as u32 };
            }
        }
        Self { len_f: n as f32, slots, total }
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// True when the distribution has no items.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sum of the weights it was built from.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Probability of item `i`: its own slot's share plus what other slots alias to it, so
    /// O(n) (no caller needs it per sample; keeping a table of it would cost 4 bytes a cell
    /// of a large envmap).
    pub fn pmf(&self, i: usize) -> f32 {
        let n = self.slots.len() as f64;
        let own = self.slots[i].prob as f64;
        let aliased: f64 = self.slots.iter().filter(|s| s.alias as usize == i).map(|s| 1.0 - s.prob as f64).sum();
        ((own + aliased) / n) as f32
    }

    /// The alias table's slots, for callers that keep many tables in one allocation (see
    /// [`pick`]).
    pub(crate) fn into_slots(self) -> Vec<AliasSlot> {
        self.slots
    }

    /// Picks an item for `u` in \[0,1); returns it and a number in \[0,1) uniformly distributed
    /// given the item (u's remainder, rescaled; not monotonic in u).
    #[inline]
    pub fn sample_reuse(&self, u: f32) -> (usize, f32) {
        pick(&self.slots, self.len_f, u)
    }
}

/// Picks an item of the alias table `slots` (`len_f` of them, as a float) for `u`, as
/// [`Distribution1D::sample_reuse`] describes.
#[inline]
pub(crate) fn pick(slots: &[AliasSlot], len_f: f32, u: f32) -> (usize, f32) {
    let n = slots.len();
    let x = u * len_f;
    // Through u32, cheaper to convert to and from f32 than usize: the alias indices are u32
    // already, so tables hold fewer than 2^32 slots.
    let k = (x as u32).min(n as u32 - 1);
    // Below 1 even where u * n rounds up to n, so that a full slot keeps its own item.
    let f = (x - k as f32).min(BELOW_ONE);
    let k = k as usize;
    let slot = slots[k];
    let (i, r) =
        if f < slot.prob { (k, f / slot.prob) } else { (slot.alias as usize, (f - slot.prob) / (1.0 - slot.prob)) };
    (i, r.clamp(0.0, BELOW_ONE))
}

/// A discrete distribution over the cells of a `width x height` grid (rows are `v`): a row
/// by its total weight, then a cell of the row.
#[derive(Clone, Debug)]
pub struct Distribution2D {
    marginal: Distribution1D,
    /// Each row's alias table, row after row in one allocation (`width` slots a row), so that
    /// a sample's second lookup depends on one load, not also on a per-row table's address.
    rows: Vec<AliasSlot>,
    width: usize,
    width_f: f32,
}

impl Distribution2D {
    /// From row-major weights, `weights[y * width + x]`.
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        assert!(width > 0 && weights.len() == width * height);
        let conditional: Vec<_> = weights.chunks(width).map(Distribution1D::new).collect();
        let row_sums: Vec<f32> = conditional.iter().map(|d| d.total() as f32).collect();
        let rows = conditional.iter().flat_map(|d| d.slots.iter().copied()).collect();
        Self { marginal: Distribution1D::new(&row_sums), rows, width, width_f: width as f32 }
    }

    /// Picks a cell for `u`: its (column, row) and `u` rescaled to \[0,1)^2 within it.
    #[inline]
    pub fn sample_cell(&self, u: Vec2) -> ((usize, usize), Vec2) {
        let (y, ry) = self.marginal.sample_reuse(u.y);
        let (x, rx) = pick(&self.rows[y * self.width..][..self.width], self.width_f, u.x);
        ((x, y), Vec2::new(rx, ry))
    }
}

/// Inverts the CDF of the linear density on \[0,1\] that runs from `a` at 0 to `b` at 1
/// (both non-negative): x with (a x + (b - a) x^2 / 2) / ((a + b) / 2) = u. Written as
/// u (a + b) / (a + sqrt((1 - u) a^2 + u b^2)), which has no cancellation for a near b.
#[inline]
pub fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    if a + b <= 0.0 {
        return u;
    }
    let x = u * (a + b) / (a + ((1.0 - u) * a * a + u * b * b).sqrt());
    x.min(BELOW_ONE)
}

/// Bilinear interpolation of corner values `[top-left, top-right, bottom-left, bottom-right]`
/// at (x, y) in \[0,1\]^2 (y down).
#[inline]
pub fn bilinear(c: [f32; 4], x: f32, y: f32) -> f32 {
    (1.0 - y) * ((1.0 - x) * c[0] + x * c[1]) + y * ((1.0 - x) * c[2] + x * c[3])
}

/// Warps `u` in \[0,1\]^2 to a point distributed in proportion to [`bilinear`] with corners
/// `c`: x from the marginal (linear from c0 + c2 to c1 + c3), then y given x.
#[inline]
pub fn sample_bilinear(u: Vec2, c: [f32; 4]) -> Vec2 {
    let x = sample_linear(u.x, c[0] + c[2], c[1] + c[3]);
    let y = sample_linear(u.y, (1.0 - x) * c[0] + x * c[1], (1.0 - x) * c[2] + x * c[3]);
    Vec2::new(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_sampling_follows_weights() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0]);
        assert_eq!(d.pmf(1), 0.0);
        assert!((d.pmf(2) - 0.75).abs() < 1e-6);
        // A stratified sweep: each item's share exact, and the reused number uniform given
        // the item (a quarter of each item's picks below 0.25).
        let mut counts = [0usize; 3];
        let mut below_quarter = [0usize; 3];
        for k in 0..4000 {
            let (i, r) = d.sample_reuse((k as f32 + 0.5) / 4000.0);
            assert!((0.0..1.0).contains(&r));
            counts[i] += 1;
            below_quarter[i] += (r < 0.25) as usize;
        }
        assert_eq!(counts, [1000, 0, 3000]);
        assert_eq!(below_quarter, [250, 0, 750]);
        // The largest u the sampler gives, for sizes where u * n rounds up to n.
        for n in 1..200 {
            let (i, r) = Distribution1D::new(&vec![1.0; n]).sample_reuse(BELOW_ONE);
            assert!(i < n && (0.0..1.0).contains(&r), "n {n}: {i} {r}");
        }
    }

    #[test]
    fn alias_tables_match_their_weights_and_never_pick_zero_weight_items() {
        // Random weights with many zeros and a huge spread, over several sizes: the
        // probability each item is picked (summed over the slots exactly) equals its pmf.
        let mut rng = crate::sampler::Sampler::new(9, 0, 0);
        for n in [1usize, 2, 7, 64, 1000] {
            let w: Vec<f32> = (0..n)
                .map(|_| if rng.next_1d() < 0.3 { 0.0 } else { 10f32.powf(rng.next_1d() * 12.0 - 6.0) })
                .collect();
            let d = Distribution1D::new(&w);
            let mut p = vec![0.0f64; n];
            for (k, slot) in d.slots.iter().enumerate() {
                p[k] += slot.prob as f64 / n as f64;
                p[slot.alias as usize] += (1.0 - slot.prob as f64) / n as f64;
            }
            let total: f64 = w.iter().map(|&x| x as f64).sum();
            for i in 0..n {
                let expect = if total > 0.0 { w[i] as f64 / total } else { 1.0 / n as f64 };
                assert!((p[i] - expect).abs() <= 1e-6 * expect.max(1e-3), "n {n}, item {i}: {} vs {expect}", p[i]);
                assert!((d.pmf(i) as f64 - expect).abs() <= 1e-6 * expect.max(1e-3));
                if expect == 0.0 {
                    assert_eq!(p[i], 0.0, "n {n}: zero-weight item {i} can be picked");
                }
            }
        }
    }

    #[test]
    fn bilinear_warp_follows_its_density() {
        // The warp's histogram on a 16 x 16 grid against the density integrated over each
        // bin (midpoint rule on a finer grid), for corners with a zero, and equal corners.
        for c in [[0.0f32, 2.0, 1.0, 5.0], [1.0, 1.0, 1.0, 1.0], [3.0, 0.5, 0.0, 0.0]] {
            let mean = c.iter().sum::<f32>() / 4.0;
            let n = 400_000usize;
            let mut hist = [[0u32; 16]; 16];
            let mut rng = crate::sampler::Sampler::new(17, 0, 0);
            let mut next = || rng.next_1d();
            for _ in 0..n {
                let p = sample_bilinear(Vec2::new(next(), next()), c);
                assert!((0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y), "{p}");
                hist[(p.y * 16.0) as usize][(p.x * 16.0) as usize] += 1;
            }
            let mut chi2 = 0.0f64;
            for (j, row) in hist.iter().enumerate() {
                for (i, &count) in row.iter().enumerate() {
                    let mut mass = 0.0f64;
                    for s in 0..8 {
                        for t in 0..8 {
                            let (x, y) = (
                                (i as f32 + (s as f32 + 0.5) / 8.0) / 16.0,
                                (j as f32 + (t as f32 + 0.5) / 8.0) / 16.0,
                            );
                            mass += (bilinear(c, x, y) / mean) as f64 / (64.0 * 256.0);
                        }
                    }
                    let expect = mass * n as f64;
                    if expect > 0.0 {
                        chi2 += (count as f64 - expect).powi(2) / expect;
                    } else {
                        assert_eq!(count, 0);
                    }
                }
            }
            // 255 degrees of freedom: the 99.9% point is about 330.
            assert!(chi2 < 330.0, "{c:?}: chi2 {chi2}");
        }
        assert_eq!(sample_linear(0.3, 0.0, 0.0), 0.3);
        assert!((sample_linear(0.25, 1.0, 1.0) - 0.25).abs() < 1e-6);
        // Linear from 0 to 1: CDF x^2, so u = 0.25 lands at 0.5.
        assert!((sample_linear(0.25, 0.0, 1.0) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn zero_weights_become_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!(d.pmf(0), 0.5);
    }

    #[test]
    fn cells_are_picked_in_proportion_to_their_weights() {
        let w = [1.0, 2.0, 3.0, 4.0, 0.0, 6.0];
        let d = Distribution2D::new(&w, 3, 2);
        // A stratified sweep of u: each cell's share within a fraction of a percent.
        let (nx, ny) = (300, 200);
        let mut counts = [0usize; 6];
        for j in 0..ny {
            for i in 0..nx {
                let u = Vec2::new((i as f32 + 0.5) / nx as f32, (j as f32 + 0.5) / ny as f32);
                let ((x, y), r) = d.sample_cell(u);
                assert!((0.0..1.0).contains(&r.x) && (0.0..1.0).contains(&r.y), "{r}");
                counts[y * 3 + x] += 1;
            }
        }
        assert_eq!(counts[4], 0, "a cell of weight 0 was picked");
        for (c, w) in counts.iter().zip(w) {
            assert!((*c as f32 / (nx * ny) as f32 - w / 16.0).abs() < 0.005, "{counts:?}");
        }
    }
}
