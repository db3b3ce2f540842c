//! Where next-event estimation from a surface point aims its samples: about the surface's
//! normal, as the diffuse integrand L cos is spread, or about the axis of a glossy lobe (the
//! mirror direction of a rough metal), narrower the smoother the surface.
//!
//! The environment emitters draw samples about an axis (the map through its tables,
//! [`super::envmap_bins`]; the constant light from cos^k); the other emitters read the normal
//! alone, or nothing. The density of a direction found by BSDF sampling is
//! looked up with the aim of the vertex it left, so the path tracer keeps the last one.
//!
//! The lobe about an axis is cos^k of the angle to it, k a power of two up to
//! 2^([`LOBES`] - 1). For a microfacet lobe of roughness alpha, the reflected directions
//! spread about twice as far from the mirror direction as the microfacet normals do from the
//! normal: a Beckmann distribution's exp(-tan^2 / alpha^2) becomes about exp(-t^2 / (4
//! alpha^2)) in the angle t to the axis, which cos^k, about exp(-k t^2 / 2), matches at
//! k = 1 / (2 alpha^2). On envmap_spheres (8 seeds at 256 spp against the reference), the
//! mean squared error of the whole image fell from 1.43e-5 to 1.31e-5 with the cosine
//! re-centred on the mirror direction (k = 1) and to 1.22e-5 with k = 4 for both rough
//! spheres; one at a time, k = 8 did best for the copper (GGX, alpha 0.2, where the rule
//! gives 12.5) and k = 4 for the aluminium (Beckmann, alpha 0.4: 3.1).

use glam::Vec3;

/// Number of lobe widths: k = 1, 2, 4, 8.
pub const LOBES: usize = 4;

/// Where samples are aimed from a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aim {
    /// The unit surface normal on the side light arrives from (zero: no surface).
    pub normal: Vec3,
    /// The unit axis samples gather about: the normal, or a glossy lobe's axis.
    pub axis: Vec3,
    /// The lobe about the axis, cos^(2^lobe).
    pub lobe: u8,
}

impl Aim {
    /// No surface: samples are not aimed (an environment's own distribution alone).
    pub const NONE: Self = Self { normal: Vec3::ZERO, axis: Vec3::ZERO, lobe: 0 };

    /// About the surface's normal `n`, cosine-weighted.
    #[inline]
    pub fn surface(n: Vec3) -> Self {
        Self { normal: n, axis: n, lobe: 0 }
    }

    /// True when samples go cosine-weighted about the normal (or, without a surface, nowhere in
    /// particular), as [`Self::surface`] and [`Self::NONE`] aim.
    #[inline]
    pub fn is_about_normal(&self) -> bool {
        self.lobe == 0 && self.axis == self.normal
    }

    /// About the axis `axis` of a glossy lobe of roughness `alpha` on a surface of normal `n`
    /// (a NaN alpha gets the widest lobe).
    #[inline]
    pub fn glossy(n: Vec3, axis: Vec3, alpha: f32) -> Self {
        Self { normal: n, axis, lobe: lobe_of_alpha(alpha) }
    }
}

/// The lobe whose exponent is nearest (in ratio) to 1 / (2 alpha^2).
#[inline]
fn lobe_of_alpha(alpha: f32) -> u8 {
    // log2(1 / (2 alpha^2)) = -1 - 2 log2(alpha), rounded: thresholds at alpha^2 =
    // 2^(-j - 1.5), so that lobe j covers exponents in [2^(j - 1/2), 2^(j + 1/2)).
    let a2 = alpha * alpha;
    let mut lobe = 0u8;
    while (lobe as usize) < LOBES - 1 && a2 < (-(lobe as f32) - 1.5).exp2() {
        lobe += 1;
    }
    lobe
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoother_lobes_get_narrower_exponents() {
        // k = 1 / (2 alpha^2): 12.5 for alpha 0.2 (beyond 8), 5.6 for 0.3 and 3.1 for 0.4
        // (nearest 4), 2 for 0.5, about 1 for 0.7 and below for rougher.
        let lobes = [0.01, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, f32::NAN].map(lobe_of_alpha);
        assert_eq!(lobes, [3, 3, 2, 2, 1, 0, 0, 0]);
        assert_eq!(Aim::glossy(Vec3::Z, Vec3::X, 0.4), Aim { normal: Vec3::Z, axis: Vec3::X, lobe: 2 });
        assert_eq!(Aim::surface(Vec3::Y), Aim { normal: Vec3::Y, axis: Vec3::Y, lobe: 0 });
        assert!(Aim::surface(Vec3::Y).is_about_normal() && Aim::NONE.is_about_normal());
        // A narrow lobe at normal incidence, whose axis is the normal, is still a lobe.
        assert!(!Aim::glossy(Vec3::Y, Vec3::Y, 0.2).is_about_normal());
    }
}
