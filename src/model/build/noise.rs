//! Solid (3D) gradient noise for coat patterns, baked over the dog's surface so that patterns
//! run continuously across UV seams.
//!
//! Written here rather than taken from a crate because the baked textures are committed and
//! checked bit for bit against regeneration: the lattice hash and the fade curve below are the
//! whole definition, so no dependency upgrade can change a coat.

use glam::Vec3;

/// A 32-bit integer hash (a variant of the "lowbias32" mixer by Chris Wellons).
#[inline]
fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The pseudo-random unit-ish gradient at lattice point (i, j, k) for `seed`: one of the 12
/// edge directions of a cube, as in Perlin's improved noise.
#[inline]
fn gradient(seed: u32, i: i32, j: i32, k: i32) -> Vec3 {
    let h = hash(seed ^ hash((i as u32).wrapping_mul(0x9e37_79b9) ^ hash((j as u32) ^ hash(k as u32))));
    match h % 12 {
        0 => Vec3::new(1.0, 1.0, 0.0),
        1 => Vec3::new(-1.0, 1.0, 0.0),
        2 => Vec3::new(1.0, -1.0, 0.0),
        3 => Vec3::new(-1.0, -1.0, 0.0),
        4 => Vec3::new(1.0, 0.0, 1.0),
        5 => Vec3::new(-1.0, 0.0, 1.0),
        6 => Vec3::new(1.0, 0.0, -1.0),
        7 => Vec3::new(-1.0, 0.0, -1.0),
        8 => Vec3::new(0.0, 1.0, 1.0),
        9 => Vec3::new(0.0, -1.0, 1.0),
        10 => Vec3::new(0.0, 1.0, -1.0),
        _ => Vec3::new(0.0, -1.0, -1.0),
    }
}

/// Perlin's quintic fade, 6t^5 - 15t^4 + 10t^3: C2 across lattice cells.
#[inline]
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Gradient noise at `p`, in about \[-1, 1\], zero at lattice points, period-free.
pub fn gradient_noise(seed: u32, p: Vec3) -> f32 {
    let cell = p.floor();
    let f = p - cell;
    let (i, j, k) = (cell.x as i32, cell.y as i32, cell.z as i32);
    let (u, v, w) = (fade(f.x), fade(f.y), fade(f.z));
    let corner = |di: i32, dj: i32, dk: i32| {
        gradient(seed, i + di, j + dj, k + dk).dot(f - Vec3::new(di as f32, dj as f32, dk as f32))
    };
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), u);
    let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), u);
    let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), u);
    let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), u);
    lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)
}

/// Fractal sum of `octaves` noise layers, each at twice the frequency and `gain` times the
/// amplitude of the last, normalised to about \[-1, 1\].
pub fn fbm(seed: u32, p: Vec3, octaves: u32, gain: f32) -> f32 {
    let (mut sum, mut amp, mut norm, mut q) = (0.0, 1.0, 0.0, p);
    for o in 0..octaves {
        sum += amp * gradient_noise(seed.wrapping_add(o.wrapping_mul(0x68e3_1da4)), q);
        norm += amp;
        amp *= gain;
        // Rotate-ish offset between octaves so lattice artefacts do not line up.
        q = Vec3::new(q.y * 2.0 + 17.3, q.z * 2.0 - 5.1, q.x * 2.0 + 3.7);
    }
    if norm > 0.0 { sum / norm } else { 0.0 }
}

/// Cellular (Worley) noise: distance from `p` to the nearest of one jittered feature point
/// per unit cell, and a per-feature random value in \[0, 1) that identifies the cell.
pub fn cellular(seed: u32, p: Vec3) -> (f32, f32) {
    let cell = p.floor();
    let (ci, cj, ck) = (cell.x as i32, cell.y as i32, cell.z as i32);
    let (mut best, mut id) = (f32::INFINITY, 0.0);
    for dk in -1..=1 {
        for dj in -1..=1 {
            for di in -1..=1 {
                let (i, j, k) = (ci + di, cj + dj, ck + dk);
                let h = hash(seed ^ hash((i as u32).wrapping_mul(0x85eb_ca6b) ^ hash((j as u32) ^ hash(k as u32))));
                let jitter = Vec3::new(
                    (h & 0x3ff) as f32 / 1024.0,
                    ((h >> 10) & 0x3ff) as f32 / 1024.0,
                    ((h >> 20) & 0x3ff) as f32 / 1024.0,
                );
                let d = (Vec3::new(i as f32, j as f32, k as f32) + jitter - p).length();
                if d < best {
                    best = d;
                    id = hash(h) as f32 / 4_294_967_296.0;
                }
            }
        }
    }
    (best, id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_continuous_and_deterministic() {
        let mut max = 0.0f32;
        let mut sum = 0.0f32;
        let n = 20_000;
        for i in 0..n {
            let t = i as f32 * 0.0137;
            let p = Vec3::new(t.sin() * 9.0 + t, t * 0.31, (t * 1.7).cos() * 4.0);
            let a = gradient_noise(7, p);
            assert_eq!(a, gradient_noise(7, p));
            let b = gradient_noise(7, p + Vec3::splat(1e-3));
            assert!((a - b).abs() < 1e-2, "not continuous at {p}");
            max = max.max(a.abs());
            sum += a;
        }
        assert!(max <= 1.0 && max > 0.4, "range {max}");
        assert!((sum / n as f32).abs() < 0.05, "mean {}", sum / n as f32);
        assert_eq!(gradient_noise(3, Vec3::new(2.0, -1.0, 5.0)), 0.0);
        assert_ne!(gradient_noise(3, Vec3::splat(0.5)), gradient_noise(4, Vec3::splat(0.5)));
    }

    #[test]
    fn fbm_and_cellular_stay_in_range() {
        for i in 0..5000 {
            let p = Vec3::new(i as f32 * 0.071, (i % 97) as f32 * 0.13, (i % 13) as f32 * 0.9);
            let f = fbm(1, p, 5, 0.5);
            assert!(f.abs() <= 1.0);
            let (d, id) = cellular(2, p);
            // The nearest feature point lies within the 3x3x3 block of cells.
            assert!((0.0..=3f32.sqrt() * 2.0).contains(&d) && (0.0..1.0).contains(&id));
        }
    }
}
