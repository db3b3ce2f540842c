//! The colour of a black body at a temperature, as linear sRGB of unit luminance, white
//! balanced so that 6500 K is neutral grey: the tint of the dataset's lights.
//!
//! Planck's law is integrated against the CIE 1931 colour matching functions in the analytic
//! multi-lobe form of Wyman, Sloan and Shirley ("Simple Analytic Approximations to the CIE XYZ
//! Color Matching Functions", JCGT 2013), then taken to linear sRGB (IEC 61966-2-1 matrix).

use super::Rgb;

/// A piecewise Gaussian lobe with different widths left and right of its peak.
fn lobe(l: f64, mu: f64, left: f64, right: f64) -> f64 {
    let s = if l < mu { left } else { right };
    (-0.5 * ((l - mu) / s).powi(2)).exp()
}

/// CIE 1931 2-degree colour matching functions at wavelength `l` (nm).
fn cmf(l: f64) -> [f64; 3] {
    [
        1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2),
        0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1),
        1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8),
    ]
}

/// Spectral radiance of a black body (arbitrary scale) at wavelength `l` (nm).
fn planck(l: f64, kelvin: f64) -> f64 {
    // Second radiation constant hc/k in nm K.
    const C2: f64 = 1.438_776_877e7;
    let m = l * 1e-3;
    1.0 / (m.powi(5) * ((C2 / (l * kelvin)).exp() - 1.0))
}

/// Linear sRGB of a black body, before white balance.
fn raw_rgb(kelvin: f64) -> [f64; 3] {
    let mut xyz = [0.0f64; 3];
    let mut l = 360.0;
    while l <= 830.0 {
        let (p, c) = (planck(l, kelvin), cmf(l));
        for k in 0..3 {
            xyz[k] += p * c[k];
        }
        l += 1.0;
    }
    let [x, y, z] = xyz;
    [3.2406 * x - 1.5372 * y - 0.4986 * z, -0.9689 * x + 1.8758 * y + 0.0415 * z, 0.0557 * x - 0.2040 * y + 1.0570 * z]
}

/// The tint of a black body at `kelvin` (clamped to 1000..40000): linear sRGB, neutral at
/// 6500 K, of luminance 1.
pub fn blackbody_tint(kelvin: f32) -> Rgb {
    let t = (kelvin as f64).clamp(1000.0, 40000.0);
    let (c, w) = (raw_rgb(t), raw_rgb(6500.0));
    let rgb = [0, 1, 2].map(|k| (c[k] / w[k]).max(0.0));
    let lum = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
    Rgb::new((rgb[0] / lum) as f32, (rgb[1] / lum) as f32, (rgb[2] / lum) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warm_is_red_cool_is_blue_and_6500_is_grey() {
        let n = blackbody_tint(6500.0);
        assert!((n - Rgb::ONE).abs().max_element() < 1e-5, "{n}");
        let warm = blackbody_tint(3000.0);
        assert!(warm.x > 1.2 && warm.z < 0.6, "{warm}");
        let cool = blackbody_tint(10000.0);
        assert!(cool.z > 1.1 && cool.x < 0.95, "{cool}");
        for k in [1000.0, 2000.0, 4000.0, 20000.0, 40000.0] {
            let c = blackbody_tint(k);
            let lum = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
            assert!(c.min_element() >= 0.0 && (lum - 1.0).abs() < 1e-4, "{k}: {c}");
        }
        // The colour matching functions peak where they should (y near 555-570 nm).
        let peak = (400..700).max_by(|a, b| cmf(*a as f64)[1].total_cmp(&cmf(*b as f64)[1])).unwrap();
        assert!((550..575).contains(&peak), "{peak}");
    }
}
