//! `independent`: uniform random numbers, one stream per (seed, pixel, sample).
//!
//! Parameters of `independent`:
//!
//! | Parameter | Type | Default | Description |
//! |---|---|---|---|
//! | `sample_count` | integer | 4 | Samples per pixel, 1 to [`MAX_SPP`]. |
//! | `seed` | integer | 0 | The seed of every stream. |
//!
//! Each stream is seeded from a hash of the seed, the pixel index and the sample index, so
//! every pixel's value is the same whichever thread renders it and in what order.

use crate::error::Result;
use crate::params::node::Node;
use crate::params::props::Props;
use glam::Vec2;
use rand::Rng;
use rand_pcg::Pcg32;

/// The largest samples-per-pixel count accepted.
pub const MAX_SPP: u32 = 1 << 24;

/// Sampler settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SamplerConfig {
    /// Samples per pixel.
    pub spp: u32,
    /// Seed of every random stream.
    pub seed: u64,
}

impl Default for SamplerConfig {
    fn default() -> Self {
        Self { spp: 4, seed: 0 }
    }
}

impl SamplerConfig {
    /// Reads a `<sampler>` declaration.
    pub fn from_node(node: &Node) -> Result<Self> {
        let props = Props::new(node);
        if node.plugin != "independent" {
            return Err(props.error(format!("unknown sampler plugin \"{}\" (supported: independent)", node.plugin)));
        }
        let spp = props.int("sample_count", 4)?;
        if !(1..=MAX_SPP as i64).contains(&spp) {
            return Err(props.error(format!("sample_count must be in 1..={MAX_SPP}, got {spp}")));
        }
        let seed = props.int("seed", 0)?;
        props.finish()?;
        Ok(Self { spp: spp as u32, seed: seed as u64 })
    }
}

/// A stream of uniform numbers in \[0, 1).
pub struct Sampler {
    rng: Pcg32,
}

/// SplitMix64's finaliser: a strong 64-bit mix.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

/// The part of a pixel's streams that all its samples share (two of the three hashes of
/// [`Sampler::new`], computed once a pixel instead of once a sample).
#[derive(Clone, Copy, Debug)]
pub struct PixelStreams {
    state: u64,
    mixed: u64,
}

impl PixelStreams {
    /// The streams of pixel `pixel` under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u64) -> Self {
        let state = mix64(seed ^ mix64(pixel.wrapping_add(0x9e3779b97f4a7c15)));
        Self { state, mixed: mix64(state) }
    }

    /// The stream of sample `sample`: the same as `Sampler::new(seed, pixel, sample)`.
    #[inline]
    pub fn sampler(&self, sample: u64) -> Sampler {
        Sampler { rng: Pcg32::new(self.state, mix64(sample ^ self.mixed)) }
    }
}

impl Sampler {
    /// The stream of sample `sample` of pixel `pixel` under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u64, sample: u64) -> Self {
        PixelStreams::new(seed, pixel).sampler(sample)
    }

    /// One uniform number in \[0, 1).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        // 24 random bits: every value exactly representable and < 1.
        (self.rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniform numbers in \[0, 1).
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let x = self.next_1d();
        Vec2::new(x, self.next_1d())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f32> = {
            let mut s = Sampler::new(1, 2, 3);
            (0..8).map(|_| s.next_1d()).collect()
        };
        let b: Vec<f32> = {
            let mut s = Sampler::new(1, 2, 3);
            (0..8).map(|_| s.next_1d()).collect()
        };
        let c: Vec<f32> = {
            let mut s = Sampler::new(1, 2, 4);
            (0..8).map(|_| s.next_1d()).collect()
        };
        let d: Vec<f32> = {
            let mut s = Sampler::new(1, 3, 3);
            (0..8).map(|_| s.next_1d()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
        assert!(a.iter().all(|&x| (0.0..1.0).contains(&x)));
    }

    #[test]
    fn pixel_streams_give_the_samplers_of_their_pixel() {
        for (seed, pixel) in [(0, 0), (7, 12345), (u64::MAX, 3)] {
            let px = PixelStreams::new(seed, pixel);
            for sample in [0, 1, 1000] {
                // The streams as they were defined before PixelStreams, written out: a render
                // with a given seed stays the same image from version to version.
                let state = mix64(seed ^ mix64(pixel.wrapping_add(0x9e3779b97f4a7c15)));
                let mut want = Pcg32::new(state, mix64(sample ^ mix64(state)));
                let (mut a, mut b) = (px.sampler(sample), Sampler::new(seed, pixel, sample));
                for _ in 0..16 {
                    let w = (want.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0);
                    assert_eq!((a.next_1d(), b.next_1d()), (w, w));
                }
            }
        }
    }

    #[test]
    fn mean_and_variance_are_uniform() {
        let mut s = Sampler::new(0, 0, 0);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| s.next_1d() as f64).collect();
        let m = xs.iter().sum::<f64>() / n as f64;
        let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n as f64;
        assert!((m - 0.5).abs() < 0.005 && (v - 1.0 / 12.0).abs() < 0.002);
    }
}
