//! The UV atlas: packing the per-part charts into the unit square, and checking the result
//! (no two UV triangles overlap, every UV triangle has positive area, texel density balance).
//!
//! Charts arrive in metric units (arc length on the cage), so one global scale gives every
//! chart the same texel density up to the distortion inside it.

use super::quad_mesh::QuadMesh;
use glam::{Vec2, Vec3};

/// Gap between charts, as a fraction of the atlas side (about 4 texels at 1024^2).
const GAP: f32 = 0.004;

/// Packs the charts of `mesh` (in metric chart coordinates) into [0, 1]^2 by shelves, tallest
/// first, with one scale for all charts.
pub fn pack_charts(mesh: &mut QuadMesh) {
    let n = mesh.chart_count();
    let mut lo = vec![Vec2::splat(f32::INFINITY); n];
    let mut hi = vec![Vec2::splat(f32::NEG_INFINITY); n];
    for (f, uv) in mesh.corner_uvs.iter().enumerate() {
        let c = mesh.charts[f] as usize;
        for p in uv {
            lo[c] = lo[c].min(*p);
            hi[c] = hi[c].max(*p);
        }
    }
    let size: Vec<Vec2> = (0..n).map(|c| if lo[c].x.is_finite() { hi[c] - lo[c] } else { Vec2::ZERO }).collect();
    let area: f32 = size.iter().map(|s| s.x * s.y).sum();
    let widest = size.iter().map(|s| s.x).fold(0.0, f32::max);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| size[b].y.total_cmp(&size[a].y).then(a.cmp(&b)));
    // Try a few strip widths and keep the squarest packing.
    let mut best: Option<(f32, Vec<Vec2>)> = None;
    for k in 0..24 {
        let width = (area.sqrt() * (0.9 + 0.05 * k as f32)).max(widest);
        let gap = GAP * width;
        let mut offset = vec![Vec2::ZERO; n];
        let (mut x, mut y, mut shelf) = (0.0f32, 0.0f32, 0.0f32);
        for &c in &order {
            if x > 0.0 && x + size[c].x > width {
                x = 0.0;
                y += shelf + gap;
                shelf = 0.0;
            }
            offset[c] = Vec2::new(x, y);
            x += size[c].x + gap;
            shelf = shelf.max(size[c].y);
        }
        let side = width.max(y + shelf) * (1.0 + 2.0 * GAP);
        if best.as_ref().is_none_or(|(b, _)| side < *b) {
            best = Some((side, offset));
        }
    }
    let Some((side, offset)) = best else { return };
    let margin = Vec2::splat(GAP * side);
    for (f, uv) in mesh.corner_uvs.iter_mut().enumerate() {
        let c = mesh.charts[f] as usize;
        for p in uv.iter_mut() {
            *p = (*p - lo[c] + offset[c] + margin) / side;
        }
    }
}

/// Signed area of a UV triangle (positive = counter-clockwise).
pub fn signed_area(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    0.5 * (b - a).perp_dot(c - a)
}

/// Whether two triangles' interiors overlap (touching along an edge or at a point does not
/// count), by separating axes with a small tolerance.
pub fn triangles_overlap(t: [Vec2; 3], u: [Vec2; 3], eps: f32) -> bool {
    for tri in [&t, &u] {
        for i in 0..3 {
            let e = tri[(i + 1) % 3] - tri[i];
            let axis = Vec2::new(-e.y, e.x);
            let len = axis.length();
            if len == 0.0 {
                continue;
            }
            let axis = axis / len;
            let proj = |p: &[Vec2; 3]| {
                let d = [axis.dot(p[0]), axis.dot(p[1]), axis.dot(p[2])];
                (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
            };
            let (a0, a1) = proj(&t);
            let (b0, b1) = proj(&u);
            if a1 <= b0 + eps || b1 <= a0 + eps {
                return false;
            }
        }
    }
    true
}

/// Result of checking an atlas.
#[derive(Clone, Debug, PartialEq)]
pub struct AtlasReport {
    /// Pairs of UV triangles whose interiors overlap.
    pub overlapping_pairs: usize,
    /// UV triangles with zero or negative area.
    pub non_positive: usize,
    /// UV coordinates outside [0, 1].
    pub outside: usize,
    /// Largest over smallest (UV area / surface area) among charts: 1 is perfect balance.
    pub chart_density_ratio: f32,
    /// Spread of texel density over triangles: the 95th over the 5th percentile of
    /// (UV area / surface area), the distortion inside charts.
    pub triangle_density_spread: f32,
    /// Fraction of the unit square covered by charts.
    pub coverage: f32,
}

/// Checks UV triangles `uv_tris` (indices into `uvs`) against their surface triangles `tris`
/// (indices into `positions`), with `charts[t]` the chart of triangle t.
pub fn check_atlas(
    positions: &[Vec3],
    tris: &[[u32; 3]],
    uvs: &[Vec2],
    uv_tris: &[[u32; 3]],
    charts: &[u32],
) -> AtlasReport {
    let corners = |t: usize| uv_tris[t].map(|i| uvs[i as usize]);
    let non_positive = (0..uv_tris.len())
        .filter(|&t| {
            let c = corners(t);
            signed_area(c[0], c[1], c[2]) <= 0.0
        })
        .count();
    let outside = uvs.iter().filter(|p| p.x < 0.0 || p.y < 0.0 || p.x > 1.0 || p.y > 1.0).count();

    // Overlaps: bin triangles in a uniform grid over the unit square.
    let cells = ((uv_tris.len() as f32).sqrt() as usize).clamp(1, 512);
    let cell_of = |x: f32| ((x.clamp(0.0, 1.0) * cells as f32) as usize).min(cells - 1);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); cells * cells];
    for t in 0..uv_tris.len() {
        let c = corners(t);
        let lo = c[0].min(c[1]).min(c[2]);
        let hi = c[0].max(c[1]).max(c[2]);
        for y in cell_of(lo.y)..=cell_of(hi.y) {
            for x in cell_of(lo.x)..=cell_of(hi.x) {
                bins[y * cells + x].push(t as u32);
            }
        }
    }
    let mut overlapping = std::collections::HashSet::new();
    for bin in &bins {
        for (i, &a) in bin.iter().enumerate() {
            for &b in &bin[i + 1..] {
                let key = (a.min(b), a.max(b));
                if overlapping.contains(&key) {
                    continue;
                }
                if triangles_overlap(corners(a as usize), corners(b as usize), 1e-7) {
                    overlapping.insert(key);
                }
            }
        }
    }

    let n_charts = charts.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    let mut uv_area = vec![0.0f64; n_charts];
    let mut xyz_area = vec![0.0f64; n_charts];
    let mut total_uv = 0.0f64;
    let mut per_tri = Vec::with_capacity(tris.len());
    for t in 0..tris.len() {
        let c = corners(t);
        let a = signed_area(c[0], c[1], c[2]).abs() as f64;
        let p = tris[t].map(|i| positions[i as usize]);
        let s = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length() as f64;
        if s > 0.0 {
            per_tri.push(a / s);
        }
        uv_area[charts[t] as usize] += a;
        xyz_area[charts[t] as usize] += s;
        total_uv += a;
    }
    let dens: Vec<f64> = (0..n_charts).filter(|&c| xyz_area[c] > 0.0).map(|c| uv_area[c] / xyz_area[c]).collect();
    let ratio = dens.iter().copied().fold(0.0, f64::max) / dens.iter().copied().fold(f64::INFINITY, f64::min);
    per_tri.sort_by(f64::total_cmp);
    let pct = |q: f64| per_tri.get(((per_tri.len() as f64 - 1.0) * q) as usize).copied().unwrap_or(0.0);
    let spread = if pct(0.05) > 0.0 { pct(0.95) / pct(0.05) } else { f64::INFINITY };
    AtlasReport {
        triangle_density_spread: spread as f32,
        overlapping_pairs: overlapping.len(),
        non_positive,
        outside,
        chart_density_ratio: ratio as f32,
        coverage: total_uv as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_test_separates_touching_and_catches_crossing() {
        let a = [Vec2::ZERO, Vec2::X, Vec2::Y];
        let touching = [Vec2::X, Vec2::ONE, Vec2::Y];
        let crossing = [Vec2::splat(0.2), Vec2::new(1.0, 0.2), Vec2::new(0.2, 1.0)];
        let apart = [Vec2::splat(2.0), Vec2::new(3.0, 2.0), Vec2::new(2.0, 3.0)];
        assert!(!triangles_overlap(a, touching, 1e-7));
        assert!(triangles_overlap(a, crossing, 1e-7));
        assert!(!triangles_overlap(a, apart, 1e-7));
        assert!(signed_area(a[0], a[1], a[2]) > 0.0);
    }
}
