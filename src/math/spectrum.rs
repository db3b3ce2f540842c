//! Linear RGB colour, as Mitsuba's `*_rgb` variants use it.

use glam::Vec3;

/// Linear RGB radiance, reflectance or weight.
pub type Rgb = Vec3;

/// Luminance of a linear (Rec. 709 / sRGB primaries) colour.
#[inline]
pub fn luminance(c: Rgb) -> f32 {
    0.212671 * c.x + 0.715160 * c.y + 0.072169 * c.z
}

/// The sRGB EOTF (IEC 61966-2-1), written once for both precisions.
macro_rules! srgb_decode {
    ($v:expr) => {
        if $v <= 0.04045 { $v / 12.92 } else { (($v + 0.055) / 1.055).powf(2.4) }
    };
}

/// sRGB transfer function, decoding: encoded value in \[0,1\] to linear.
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    srgb_decode!(v)
}

/// [`srgb_to_linear`] in double precision, for decoding 8- and 16-bit photos exactly.
#[inline]
pub fn srgb_to_linear_f64(v: f64) -> f64 {
    srgb_decode!(v)
}

/// sRGB transfer function, encoding: linear to encoded value in \[0,1\] (input clamped).
#[inline]
pub fn linear_to_srgb(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// Replaces NaN and infinite components by zero, so nothing non-finite reaches a film.
#[inline]
pub fn finite_or_zero(c: Rgb) -> Rgb {
    if c.is_finite() { c } else { Rgb::new(fz(c.x), fz(c.y), fz(c.z)) }
}

#[inline]
fn fz(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip() {
        for i in 0..=255 {
            let v = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(v)) - v).abs() < 1e-5);
        }
    }
}
