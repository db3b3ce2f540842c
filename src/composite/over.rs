//! Step 6 of a sample, last: the render over the photo, I = I_bg (1 - alpha) S + I_rgb, in linear
//! light with the render's premultiplied colour (what a path tracer's filtered beauty is where
//! the environment is hidden), then encoded to 8-bit sRGB. S is the shadow the dog casts on the
//! ground (1 without a shadow catcher): the photo darkened by the fraction of direct light the
//! dog takes from it, Debevec's differential rendering with the ground's own image replaced by
//! the photo.

use crate::math::Rgb;
use crate::output::png::{Tonemap, tonemap_to_srgb8};

/// Composites premultiplied `rgb` with coverage `alpha` over the linear background `bg`
/// (all row-major, one entry per pixel) and encodes the result as 8-bit sRGB. The photo is
/// display-referred (at most 1), so clipping at 1 leaves it unchanged; only render values above
/// 1 clip.
pub fn composite_srgb8(rgb: &[Rgb], alpha: &[f32], bg: &[[f32; 3]], shadow: Option<&[f32]>) -> Vec<u8> {
    let out: Vec<Rgb> = rgb
        .iter()
        .zip(alpha)
        .zip(bg)
        .enumerate()
        .map(|(i, ((c, &a), b))| {
            let s = shadow.map_or(1.0, |s| s[i].clamp(0.0, 1.0));
            Rgb::from_array(*b) * ((1.0 - a.clamp(0.0, 1.0)) * s) + *c
        })
        .collect();
    tonemap_to_srgb8(&out, 0.0, Tonemap::Clamp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_is_the_premultiplied_blend() {
        let bg = [[0.5, 0.25, 1.0]; 3];
        // Uncovered: the photo; covered: the render; half: the mix.
        let rgb = [Rgb::ZERO, Rgb::new(0.2, 0.2, 0.2), Rgb::new(0.1, 0.1, 0.1)];
        let out = composite_srgb8(&rgb, &[0.0, 1.0, 0.5], &bg, None);
        let enc = |v: f32| tonemap_to_srgb8(&[Rgb::splat(v)], 0.0, Tonemap::Clamp)[0];
        assert_eq!(&out[0..3], &[enc(0.5), enc(0.25), enc(1.0)]);
        assert_eq!(&out[3..6], &[enc(0.2); 3]);
        assert_eq!(&out[6..9], &[enc(0.35), enc(0.225), enc(0.6)]);
        // A shadow of 0.5 halves the photo where the dog is not.
        let out = composite_srgb8(&rgb, &[0.0, 1.0, 0.5], &bg, Some(&[0.5, 0.5, 0.5]));
        assert_eq!(&out[0..3], &[enc(0.25), enc(0.125), enc(0.5)]);
        assert_eq!(&out[3..6], &[enc(0.2); 3]);
    }
}
