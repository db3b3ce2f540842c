//! Baking a function of the surface into a UV atlas: every texel whose centre lies in a
//! triangle's UV image gets the function's value at the matching surface point; texels outside
//! every chart then take the mean of their covered neighbours, a few rings deep, so that
//! bilinear lookups near chart borders never blend in the empty background (no seams).
//!
//! Texel (x, y) has its centre at uv = ((x + 0.5) / size, (y + 0.5) / size): row 0 is v = 0,
//! the top of the image, as glTF and Mitsuba's bitmap read it.

use super::coat::{Anatomy, COATS, Region, SurfacePoint};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// One triangle of the surface with its UVs.
#[derive(Clone, Copy, Debug)]
pub struct BakeTriangle {
    /// UV of each corner.
    pub uv: [Vec2; 3],
    /// Position of each corner.
    pub position: [Vec3; 3],
    /// Normal of each corner.
    pub normal: [Vec3; 3],
    /// Region of the face.
    pub region: Region,
}

/// Rings of empty texels filled around the charts.
pub const DILATION: usize = 6;

/// Which triangle (and where in it) covers each texel: `None` outside every chart. Where
/// charts touch, the first triangle in order wins.
pub fn texel_coverage(tris: &[BakeTriangle], size: usize) -> Vec<Option<(u32, Vec3)>> {
    let mut cover = vec![None; size * size];
    let s = size as f32;
    for (t, tri) in tris.iter().enumerate() {
        let [a, b, c] = tri.uv.map(|p| p * s);
        let area = (b - a).perp_dot(c - a);
        if area.abs() < 1e-12 {
            continue;
        }
        let lo = a.min(b).min(c).floor().max(Vec2::ZERO);
        let hi = a.max(b).max(c).ceil().min(Vec2::splat(s));
        for y in lo.y as usize..hi.y as usize {
            for x in lo.x as usize..hi.x as usize {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w0 = (b - p).perp_dot(c - p) / area;
                let w1 = (c - p).perp_dot(a - p) / area;
                let w2 = 1.0 - w0 - w1;
                // A hair of slack so texels exactly on shared edges are not lost to rounding.
                if w0 >= -1e-5 && w1 >= -1e-5 && w2 >= -1e-5 {
                    let slot = &mut cover[y * size + x];
                    if slot.is_none() {
                        *slot = Some((t as u32, Vec3::new(w0, w1, w2)));
                    }
                }
            }
        }
    }
    cover
}

/// The surface point of a covered texel.
pub fn surface_point(tri: &BakeTriangle, w: Vec3) -> SurfacePoint {
    let position = tri.position[0] * w.x + tri.position[1] * w.y + tri.position[2] * w.z;
    let n = tri.normal[0] * w.x + tri.normal[1] * w.y + tri.normal[2] * w.z;
    SurfacePoint { position, normal: n.try_normalize().unwrap_or(Vec3::Y), region: tri.region }
}

/// Bakes `f` over the atlas (row-major `size x size` texels), with `DILATION` rings of fill.
pub fn bake<F>(tris: &[BakeTriangle], cover: &[Option<(u32, Vec3)>], size: usize, f: F) -> Vec<[f32; 3]>
where
    F: Fn(&SurfacePoint) -> [f32; 3] + Sync,
{
    let mut texels: Vec<[f32; 3]> = cover
        .par_iter()
        .map(|c| match c {
            Some((t, w)) => f(&surface_point(&tris[*t as usize], *w)),
            None => [0.0; 3],
        })
        .collect();
    let mut filled: Vec<bool> = cover.iter().map(Option::is_some).collect();
    dilate(&mut texels, &mut filled, size, DILATION);
    texels
}

/// Fills `rings` rings of unfilled texels around filled ones with the mean of their filled
/// 8-neighbours (each ring from the previous state, so the result is order-independent).
pub fn dilate(texels: &mut [[f32; 3]], filled: &mut [bool], size: usize, rings: usize) {
    for _ in 0..rings {
        let snapshot_t = texels.to_vec();
        let snapshot_f = filled.to_vec();
        for y in 0..size {
            for x in 0..size {
                let i = y * size + x;
                if snapshot_f[i] {
                    continue;
                }
                let (mut sum, mut count) = ([0.0f32; 3], 0);
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                        if nx < 0 || ny < 0 || nx >= size as i64 || ny >= size as i64 {
                            continue;
                        }
                        let j = ny as usize * size + nx as usize;
                        if snapshot_f[j] {
                            for k in 0..3 {
                                sum[k] += snapshot_t[j][k];
                            }
                            count += 1;
                        }
                    }
                }
                if count > 0 {
                    texels[i] = sum.map(|s| s / count as f32);
                    filled[i] = true;
                }
            }
        }
    }
}

/// The library's coats baked into the atlas over `tris` (the reference dog's rest surface),
/// as flat sRGB `[r, g, b, r, g, b, ...]` of `size x size` texels.
pub fn bake_coats(tris: &[BakeTriangle], anatomy: &Anatomy, size: usize) -> Vec<Vec<f32>> {
    let cover = texel_coverage(tris, size);
    COATS
        .iter()
        .map(|coat| bake(tris, &cover, size, |s| coat.colour(s, anatomy)).into_iter().flatten().collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Vec<BakeTriangle> {
        // Two triangles covering uv [0.25, 0.75]^2, positions = (u, v, 0).
        let uv = [Vec2::new(0.25, 0.25), Vec2::new(0.75, 0.25), Vec2::new(0.75, 0.75), Vec2::new(0.25, 0.75)];
        let pos = uv.map(|p| Vec3::new(p.x, p.y, 0.0));
        let n = [Vec3::Z; 3];
        vec![
            BakeTriangle {
                uv: [uv[0], uv[1], uv[2]],
                position: [pos[0], pos[1], pos[2]],
                normal: n,
                region: Region::Torso,
            },
            BakeTriangle {
                uv: [uv[0], uv[2], uv[3]],
                position: [pos[0], pos[2], pos[3]],
                normal: n,
                region: Region::Torso,
            },
        ]
    }

    #[test]
    fn every_texel_inside_the_charts_is_covered_exactly_once_and_maps_back() {
        let size = 64;
        let tris = quad();
        let cover = texel_coverage(&tris, size);
        let covered = cover.iter().filter(|c| c.is_some()).count();
        // Texel centres in [16, 48) along each axis: 32 x 32.
        assert_eq!(covered, 32 * 32);
        for (i, c) in cover.iter().enumerate() {
            if let Some((t, w)) = c {
                let s = surface_point(&tris[*t as usize], *w);
                let uv = Vec2::new((i % size) as f32 + 0.5, (i / size) as f32 + 0.5) / size as f32;
                assert!((s.position.truncate() - uv).length() < 1e-5);
            }
        }
    }

    #[test]
    fn dilation_fills_rings_around_the_charts_with_chart_colours() {
        let size = 64;
        let tris = quad();
        let cover = texel_coverage(&tris, size);
        let img = bake(&tris, &cover, size, |s| [s.position.x, s.position.y, 1.0]);
        // Inside: the function. Just outside (within the dilation): filled, blue = 1.
        assert!((img[20 * size + 20][0] - 20.5 / 64.0).abs() < 1e-5);
        assert_eq!(img[20 * size + 13][2], 1.0, "3 texels left of the chart");
        assert_eq!(img[20 * size + 16 - DILATION - 1][2], 0.0, "beyond the dilation");
        assert_eq!(img[2 * size + 2][2], 0.0);
    }
}

#[cfg(test)]
mod texture_space_tests {
    //! The texture space fitted to coats baked here (it is tested with the builder because
    //! only the builder bakes coats).
    use super::{BakeTriangle, bake_coats};
    use crate::model::build::coat::{Anatomy, COATS, Region};
    use crate::model::tensor_file::TensorFile;
    use crate::model::texture_space::TextureSpace;
    use crate::pose::joints::neutral_rest_joints;
    use glam::{Vec2, Vec3};
    use std::path::Path;

    /// A box-like stand-in surface: 12 triangles of a cube around the dog's trunk, each in
    /// its own atlas cell.
    fn surface() -> Vec<BakeTriangle> {
        let mut tris = Vec::new();
        let regions = [Region::Torso, Region::Head, Region::UpperLeg, Region::Tail, Region::Muzzle, Region::Paw];
        for (f, &region) in regions.iter().enumerate() {
            let (axis, sign) = (f / 2, if f % 2 == 0 { 1.0 } else { -1.0 });
            let n = Vec3::from_array(std::array::from_fn(|a| if a == axis { sign } else { 0.0 }));
            let (u, v) = (
                Vec3::from_array(std::array::from_fn(|a| if a == (axis + 1) % 3 { 0.3 } else { 0.0 })),
                Vec3::from_array(std::array::from_fn(|a| if a == (axis + 2) % 3 { 0.3 } else { 0.0 })),
            );
            let c = Vec3::new(0.0, 0.45, 0.0) + n * 0.3;
            let p = [c - u - v, c + u - v, c + u + v, c - u + v];
            let cell = Vec2::new((f % 3) as f32, (f / 3) as f32) / 3.0;
            let uv = [Vec2::new(0.02, 0.02), Vec2::new(0.3, 0.02), Vec2::new(0.3, 0.3), Vec2::new(0.02, 0.3)]
                .map(|t| t + cell);
            for [a, b, d] in [[0, 1, 2], [0, 2, 3]] {
                tris.push(BakeTriangle {
                    uv: [uv[a], uv[b], uv[d]],
                    position: [p[a], p[b], p[d]],
                    normal: [n; 3],
                    region,
                });
            }
        }
        tris
    }

    #[test]
    fn coats_are_reproduced_from_their_coefficients_and_samples_stay_in_range() {
        let size = 64;
        let baked = bake_coats(&surface(), &Anatomy::new(&neutral_rest_joints()), size);
        assert_eq!(baked.len(), COATS.len());
        let names: Vec<&str> = COATS.iter().map(|c| c.name).collect();
        let space = TextureSpace::fit(&names, &baked, size);
        assert!(space.len() >= 10 && space.len() < COATS.len());
        let total: f32 = space.explained.iter().sum();
        assert!((total - 1.0).abs() < 1e-4);
        for (i, coat) in COATS.iter().enumerate() {
            let t = space.synthesize(space.coat(coat.name).unwrap());
            let err = t.iter().zip(&baked[i]).map(|(&a, &b)| (a as f32 / 255.0 - b).abs()).fold(0.0f32, f32::max);
            assert!(err < 0.03, "{}: worst texel off by {err}", coat.name);
        }
        // Random coefficients, even far out, give valid 8-bit colours: clamped, as T' is.
        let t = space.synthesize(&[3.0, -3.0, 2.5, 0.0, 1.0]);
        assert_eq!(t.len(), size * size * 3);
        // Round trip through a tensor file.
        let mut f = TensorFile { metadata: serde_json::json!({}), ..Default::default() };
        space.store(&mut f);
        let g = TensorFile::from_bytes(&f.to_bytes(), Path::new("m")).unwrap();
        assert_eq!(TextureSpace::load(&g, Path::new("m")).unwrap(), space);
    }
}
