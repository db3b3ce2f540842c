//! Sampling glTF animations: a channel's keyframes at one time, with the specification's three
//! interpolations (STEP, LINEAR with slerp for rotations, CUBICSPLINE Hermite curves with
//! tangents scaled by the keyframe interval), clamped to the first and last keys outside
//! their range.

use super::accessor::read_f32;
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::Path;

/// How values between two keyframes are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// The earlier key's value.
    Step,
    /// Linear; spherical linear (shortest arc) for rotations.
    Linear,
    /// Cubic Hermite spline with in- and out-tangents stored beside every value.
    CubicSpline,
}

/// One channel's keyframes: `times` increasing, `values` holding `width` numbers per key
/// (three groups of `width` per key for cubic splines: in-tangent, value, out-tangent).
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// Key values, flattened.
    pub values: Vec<f32>,
    /// Numbers per value: 3 (translation, scale), 4 (rotation quaternion x y z w), or the
    /// number of morph targets (weights).
    pub width: usize,
    /// The interpolation.
    pub interpolation: Interpolation,
    /// True for rotations: slerp, and normalise the result.
    pub rotation: bool,
}

impl Track {
    /// The value at key `k` (for cubic splines the value, not a tangent).
    fn value(&self, k: usize) -> &[f32] {
        let w = self.width;
        match self.interpolation {
            Interpolation::CubicSpline => &self.values[(3 * k + 1) * w..(3 * k + 2) * w],
            _ => &self.values[k * w..(k + 1) * w],
        }
    }

    /// The tangent of key `k`: in (0) or out (2).
    fn tangent(&self, k: usize, which: usize) -> &[f32] {
        let w = self.width;
        &self.values[(3 * k + which) * w..(3 * k + which + 1) * w]
    }

    /// The channel's value at time `t`.
    pub fn sample(&self, t: f32) -> Vec<f32> {
        let n = self.times.len();
        if t <= self.times[0] || n == 1 {
            return self.finish(self.value(0).to_vec());
        }
        if t >= self.times[n - 1] {
            return self.finish(self.value(n - 1).to_vec());
        }
        // The last key at or before t.
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let td = t1 - t0;
        let s = (t - t0) / td;
        let out = match self.interpolation {
            Interpolation::Step => self.value(k).to_vec(),
            Interpolation::Linear if self.rotation => slerp(self.value(k), self.value(k + 1), s),
            Interpolation::Linear => {
                self.value(k).iter().zip(self.value(k + 1)).map(|(a, b)| a + (b - a) * s).collect()
            }
            Interpolation::CubicSpline => {
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                let (v0, b0) = (self.value(k), self.tangent(k, 2));
                let (v1, a1) = (self.value(k + 1), self.tangent(k + 1, 0));
                (0..self.width).map(|i| h00 * v0[i] + td * h10 * b0[i] + h01 * v1[i] + td * h11 * a1[i]).collect()
            }
        };
        self.finish(out)
    }

    /// Rotations come out as unit quaternions.
    fn finish(&self, mut v: Vec<f32>) -> Vec<f32> {
        if self.rotation {
            let len = v.iter().map(|x| x * x).sum::<f32>().sqrt();
            if len > 0.0 {
                v.iter_mut().for_each(|x| *x /= len);
            }
        }
        v
    }
}

/// Spherical linear interpolation of quaternions (x y z w) along the shorter arc.
pub fn slerp(a: &[f32], b: &[f32], s: f32) -> Vec<f32> {
    let mut dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    dot *= sign;
    let (wa, wb) = if dot > 0.9995 {
        // Nearly equal: the sine below would lose all precision; lerp is as good.
        (1.0 - s, s)
    } else {
        let theta = dot.clamp(-1.0, 1.0).acos();
        let sin = theta.sin();
        (((1.0 - s) * theta).sin() / sin, (s * theta).sin() / sin)
    };
    a.iter().zip(b).map(|(x, y)| wa * x + wb * sign * y).collect()
}

/// What an animation sets at one time: per node, its translation, rotation and scale where
/// animated, and morph weights.
#[derive(Clone, Debug, Default)]
pub struct AnimatedPose {
    /// Node index -> translation.
    pub translation: HashMap<usize, [f32; 3]>,
    /// Node index -> rotation (x y z w).
    pub rotation: HashMap<usize, [f32; 4]>,
    /// Node index -> scale.
    pub scale: HashMap<usize, [f32; 3]>,
    /// Node index -> morph target weights.
    pub weights: HashMap<usize, Vec<f32>>,
}

/// Finds an animation by name or index.
pub fn find<'a>(doc: &'a gltf::Document, key: &str, file: &Path) -> Result<gltf::Animation<'a>> {
    if let Some(a) = doc.animations().find(|a| a.name() == Some(key)) {
        return Ok(a);
    }
    if let Ok(i) = key.parse::<usize>()
        && let Some(a) = doc.animations().nth(i)
    {
        return Ok(a);
    }
    let names: Vec<String> =
        doc.animations().map(|a| a.name().map_or_else(|| format!("#{}", a.index()), str::to_string)).collect();
    Err(Error::file(
        file,
        if names.is_empty() {
            format!("--animation {key}: the file has no animations")
        } else {
            format!("--animation {key}: no such animation (it has: {})", names.join(", "))
        },
    ))
}

/// Reads one animation and samples every channel at `t`.
pub fn sample(anim: &gltf::Animation, t: f32, buffers: &[Vec<u8>], file: &Path) -> Result<AnimatedPose> {
    let mut pose = AnimatedPose::default();
    for (ci, channel) in anim.channels().enumerate() {
        let track = read_track(&channel, buffers, file)
            .map_err(|e| Error::file(file, format!("animation {} channel {ci}: {}", anim.index(), e.message)))?;
        let node = channel.target().node().index();
        let v = track.sample(t);
        use gltf::animation::Property;
        match channel.target().property() {
            Property::Translation => _ = pose.translation.insert(node, [v[0], v[1], v[2]]),
            Property::Rotation => _ = pose.rotation.insert(node, [v[0], v[1], v[2], v[3]]),
            Property::Scale => _ = pose.scale.insert(node, [v[0], v[1], v[2]]),
            Property::MorphTargetWeights => _ = pose.weights.insert(node, v),
        }
    }
    Ok(pose)
}

/// A channel's keyframes, checked.
fn read_track(channel: &gltf::animation::Channel, buffers: &[Vec<u8>], file: &Path) -> Result<Track> {
    use gltf::animation::{Interpolation as I, Property};
    let sampler = channel.sampler();
    let times = read_f32(&sampler.input(), buffers, file, "animation input")?;
    let values = read_f32(&sampler.output(), buffers, file, "animation output")?;
    let interpolation = match sampler.interpolation() {
        I::Step => Interpolation::Step,
        I::Linear => Interpolation::Linear,
        I::CubicSpline => Interpolation::CubicSpline,
    };
    if times.is_empty() {
        return Err(Error::msg("the sampler has no keyframes"));
    }
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::msg("keyframe times must increase"));
    }
    let groups = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
    let property = channel.target().property();
    let width = match property {
        Property::Translation | Property::Scale => 3,
        Property::Rotation => 4,
        Property::MorphTargetWeights => values.len() / (times.len() * groups).max(1),
    };
    if width == 0 || values.len() != times.len() * groups * width {
        return Err(Error::msg(format!(
            "{} output values for {} keys of {width} numbers{}",
            values.len(),
            times.len(),
            if groups == 3 { " (times 3 for a cubic spline)" } else { "" }
        )));
    }
    Ok(Track { times, values, width, interpolation, rotation: property == Property::Rotation })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(times: &[f32], values: &[f32], width: usize, interpolation: Interpolation, rotation: bool) -> Track {
        Track { times: times.to_vec(), values: values.to_vec(), width, interpolation, rotation }
    }

    fn close(a: &[f32], b: &[f32], tol: f32) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn step_holds_the_earlier_key_and_clamps_outside() {
        let t = track(&[1.0, 2.0, 4.0], &[0.0, 10.0, 20.0], 1, Interpolation::Step, false);
        assert_eq!(t.sample(0.0), [0.0]);
        assert_eq!(t.sample(1.999), [0.0]);
        assert_eq!(t.sample(2.0), [10.0]);
        assert_eq!(t.sample(3.9), [10.0]);
        assert_eq!(t.sample(9.0), [20.0]);
    }

    #[test]
    fn linear_interpolates_between_keys() {
        let t = track(&[0.0, 2.0], &[1.0, 2.0, 3.0, 3.0, 2.0, 1.0], 3, Interpolation::Linear, false);
        assert!(close(&t.sample(0.5), &[1.5, 2.0, 2.5], 1e-6));
        assert!(close(&t.sample(-1.0), &[1.0, 2.0, 3.0], 0.0));
    }

    #[test]
    fn slerp_matches_hand_computed_rotations() {
        // Identity to 90 degrees about z: halfway is 45 degrees, (0, 0, sin 22.5, cos 22.5).
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let t = track(&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, h, h], 4, Interpolation::Linear, true);
        let (s, c) = (22.5f32.to_radians().sin(), 22.5f32.to_radians().cos());
        assert!(close(&t.sample(0.5), &[0.0, 0.0, s, c], 1e-6));
        // A quarter of the way: 22.5 degrees of rotation.
        let (s, c) = (11.25f32.to_radians().sin(), 11.25f32.to_radians().cos());
        assert!(close(&t.sample(0.25), &[0.0, 0.0, s, c], 1e-6));
        // The second key given as -q: slerp takes the short way, the same rotation.
        let neg = track(&[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -h, -h], 4, Interpolation::Linear, true);
        let q = neg.sample(0.25);
        assert!(close(&q, &[0.0, 0.0, s, c], 1e-6), "{q:?}");
    }

    #[test]
    fn cubic_spline_uses_tangents_scaled_by_the_interval() {
        // Keys at t = 0 (value 0, out-tangent 1) and t = 2 (value 1, in-tangent 0).
        // s = 0.5, td = 2: h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = -0.125:
        // p = 0.5 * 0 + 2 * 0.125 * 1 + 0.5 * 1 + 2 * -0.125 * 0 = 0.75.
        let values = [9.0, 0.0, 1.0, 0.0, 1.0, 9.0]; // [a0, v0, b0, a1, v1, b1]
        let t = track(&[0.0, 2.0], &values, 1, Interpolation::CubicSpline, false);
        assert!(close(&t.sample(1.0), &[0.75], 1e-6));
        // At s = 0.25: h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = -0.046875:
        // p = 2 * 0.140625 + 0.15625 = 0.4375.
        assert!(close(&t.sample(0.5), &[0.4375], 1e-6));
        // The keys themselves, and clamping (values, never tangents).
        assert!(close(&t.sample(0.0), &[0.0], 0.0));
        assert!(close(&t.sample(2.0), &[1.0], 0.0));
        assert!(close(&t.sample(5.0), &[1.0], 0.0));
    }

    #[test]
    fn cubic_rotations_come_out_normalised() {
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let z = [0.0; 4];
        let mut values = Vec::new();
        for v in [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, h, h]] {
            values.extend(z);
            values.extend(v);
            values.extend(z);
        }
        let t = track(&[0.0, 1.0], &values, 4, Interpolation::CubicSpline, true);
        let q = t.sample(0.5);
        let len: f32 = q.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!((len - 1.0).abs() < 1e-6);
        // Zero tangents: halfway the un-normalised value is the average, so the direction is
        // that of the nlerp: (0, 0, h/2, (1 + h)/2) normalised.
        let n = ((h / 2.0).powi(2) + ((1.0 + h) / 2.0).powi(2)).sqrt();
        assert!(close(&q, &[0.0, 0.0, h / 2.0 / n, (1.0 + h) / 2.0 / n], 1e-6));
    }
}
