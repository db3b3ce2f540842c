//! Fresnel equations for dielectric and conductor interfaces, the reflection and refraction
//! laws in the local shading frame, and the index-of-refraction parameters (a number or a
//! known material name, as Mitsuba's `lookup_ior`).

use crate::error::Result;
use crate::math::Rgb;
use crate::params::node::Value;
use crate::params::props::Props;
use glam::Vec3;

/// The unpolarised Fresnel reflectance of a dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricFresnel {
    /// Reflectance F (1 under total internal reflection).
    pub f: f32,
    /// Cosine of the refracted direction, with the sign of the side it leaves into (0 under
    /// total internal reflection).
    pub cos_theta_t: f32,
    /// Relative index of refraction along the direction of travel.
    pub eta_it: f32,
    /// Its reciprocal: the factor that scales the tangential part of the refracted direction.
    pub eta_ti: f32,
}

/// Fresnel reflectance of a dielectric for incident cosine `cos_theta_i` (negative: arriving
/// from inside) and relative index `eta` = interior / exterior.
#[inline]
pub fn dielectric(cos_theta_i: f32, eta: f32) -> DielectricFresnel {
    let outside = cos_theta_i >= 0.0;
    let (eta_it, eta_ti) = if outside { (eta, 1.0 / eta) } else { (1.0 / eta, eta) };
    // Snell's law gives the transmitted cosine; a negative square means total internal
    // reflection, where the clamped root makes both amplitudes 1 below.
    let cos_t2 = 1.0 - (1.0 - cos_theta_i * cos_theta_i) * eta_ti * eta_ti;
    let ci = cos_theta_i.abs();
    let ct = cos_t2.max(0.0).sqrt();
    let f = if eta == 1.0 {
        0.0
    } else if ci == 0.0 {
        1.0
    } else {
        let a_s = (ci - eta_it * ct) / (ci + eta_it * ct);
        let a_p = (ct - eta_it * ci) / (ct + eta_it * ci);
        0.5 * (a_s * a_s + a_p * a_p)
    };
    DielectricFresnel { f, cos_theta_t: if outside { -ct } else { ct }, eta_it, eta_ti }
}

/// Fresnel reflectance of a conductor with complex relative index `eta + i k`, for light
/// arriving from outside (`cos_theta_i` > 0). Exact unpolarised formula (Moeller, "Optics").
#[inline]
pub fn conductor1(cos_theta_i: f32, eta: f32, k: f32) -> f32 {
    let c2 = cos_theta_i * cos_theta_i;
    let s2 = 1.0 - c2;
    let t1 = eta * eta - k * k - s2;
    let a2pb2 = (t1 * t1 + 4.0 * k * k * eta * eta).max(0.0).sqrt();
    let a = (0.5 * (a2pb2 + t1)).max(0.0).sqrt();
    let term1 = a2pb2 + c2;
    let term2 = 2.0 * cos_theta_i * a;
    let r_s = (term1 - term2) / (term1 + term2);
    let term3 = a2pb2 * c2 + s2 * s2;
    let term4 = term2 * s2;
    let r_p = r_s * (term3 - term4) / (term3 + term4);
    0.5 * (r_s + r_p)
}

/// [`conductor1`] per colour channel.
#[inline]
pub fn conductor(cos_theta_i: f32, eta: Rgb, k: Rgb) -> Rgb {
    Rgb::new(
        conductor1(cos_theta_i, eta.x, k.x),
        conductor1(cos_theta_i, eta.y, k.y),
        conductor1(cos_theta_i, eta.z, k.z),
    )
}

/// The fraction of uniform diffuse illumination a dielectric interface of relative index
/// `eta` reflects ("Fdr"), by the same fits Mitsuba uses (Egan & Hilgeman for eta < 1,
/// d'Eon & Irving otherwise), so that plastic's normalisation matches it.
pub fn diffuse_reflectance(eta: f32) -> f32 {
    if eta < 1.0 {
        -1.4399 * eta * eta + 0.7099 * eta + 0.6681 + 0.0636 / eta
    } else {
        let r = 1.0 / eta;
        let (r2, r3, r4, r5) = (r * r, r * r * r, r * r * r * r, r * r * r * r * r);
        0.919317 - 3.4793 * r + 6.75335 * r2 - 7.80989 * r3 + 4.98554 * r4 - 1.36881 * r5
    }
}

/// Mirror reflection about the local normal.
#[inline]
pub fn reflect(wi: Vec3) -> Vec3 {
    Vec3::new(-wi.x, -wi.y, wi.z)
}

/// Mirror reflection of `wi` about the unit normal `m`.
#[inline]
pub fn reflect_about(wi: Vec3, m: Vec3) -> Vec3 {
    2.0 * wi.dot(m) * m - wi
}

/// Refraction through the local normal, with `cos_theta_t` and `eta_ti` from [`dielectric`].
#[inline]
pub fn refract(wi: Vec3, cos_theta_t: f32, eta_ti: f32) -> Vec3 {
    Vec3::new(-eta_ti * wi.x, -eta_ti * wi.y, cos_theta_t)
}

/// Refraction of `wi` through a microfacet with unit normal `m` (`cos_theta_t` and `eta_ti`
/// from [`dielectric`] evaluated at `wi . m`).
#[inline]
pub fn refract_about(wi: Vec3, m: Vec3, cos_theta_t: f32, eta_ti: f32) -> Vec3 {
    m * (wi.dot(m) * eta_ti + cos_theta_t) - wi * eta_ti
}

/// Indices of refraction of known materials (Mitsuba's table, after Hecht's "Optics").
const IOR_TABLE: &[(&str, f32)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

/// The index of refraction of a named material (case-insensitive), if known.
pub fn lookup_ior(name: &str) -> Option<f32> {
    let lower = name.to_lowercase();
    IOR_TABLE.iter().find(|(n, _)| *n == lower).map(|&(_, v)| v)
}

/// Reads an index of refraction given as a number or a material name; absent: `default`
/// (a name from the table). Must be positive.
pub fn ior_param(props: &Props, name: &str, default: &str) -> Result<f32> {
    let value = match props.get(name)?.map(|p| &p.value) {
        None => lookup_ior(default).expect("default IOR names are in the table"),
        Some(Value::String(s)) => lookup_ior(s).ok_or_else(|| {
            let known: Vec<&str> = IOR_TABLE.iter().map(|(n, _)| *n).collect();
            props.error(format!("unknown material \"{s}\" for \"{name}\"; known: {}", known.join(", ")))
        })?,
        Some(_) => props.float(name, 0.0)?,
    };
    if !(value > 0.0 && value.is_finite()) {
        return Err(props.error(format!("\"{name}\" must be a positive index of refraction, not {value}")));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_normal_incidence_and_total_internal_reflection() {
        let eta = 1.5f32;
        let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
        assert!((dielectric(1.0, eta).f - f0).abs() < 1e-6);
        // From inside, the same interface at normal incidence reflects the same.
        assert!((dielectric(-1.0, eta).f - f0).abs() < 1e-6);
        // Beyond the critical angle from inside: everything is reflected.
        let r = dielectric(-0.3, eta);
        assert_eq!(r.f, 1.0);
        assert_eq!(r.cos_theta_t, 0.0);
        // Index-matched: nothing is reflected.
        assert_eq!(dielectric(0.4, 1.0).f, 0.0);
    }

    #[test]
    fn refraction_obeys_snell() {
        let eta = 1.33f32;
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let fr = dielectric(wi.z, eta);
        let wt = refract(wi, fr.cos_theta_t, fr.eta_ti);
        assert!((wt.length() - 1.0).abs() < 1e-5);
        assert!(wt.z < 0.0);
        // sin_i = eta sin_t
        assert!((0.6 - eta * wt.x.abs()).abs() < 1e-5);
        // Through a microfacet equal to the normal it is the same.
        let wt2 = refract_about(wi, Vec3::Z, fr.cos_theta_t, fr.eta_ti);
        assert!((wt - wt2).length() < 1e-5);
    }

    #[test]
    fn conductor_reduces_to_dielectric_and_mirror() {
        // k = 0: a dielectric seen from outside.
        for c in [0.1f32, 0.5, 0.9, 1.0] {
            assert!((conductor1(c, 1.5, 0.0) - dielectric(c, 1.5).f).abs() < 1e-5, "{c}");
        }
        // eta = 0, k = 1 (Mitsuba's `material = none`): a perfect mirror.
        for c in [0.05f32, 0.5, 1.0] {
            assert!((conductor1(c, 0.0, 1.0) - 1.0).abs() < 1e-6);
        }
        // Normal incidence closed form ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
        let (n, k) = (0.2f32, 3.9f32);
        let f0 = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        assert!((conductor1(1.0, n, k) - f0).abs() < 1e-5);
    }

    #[test]
    fn diffuse_fresnel_matches_integral() {
        // Fdr = 2 int_0^1 F(mu) mu dmu, checked against the fit within its stated accuracy.
        for eta in [1.3f32, 1.5, 1.0 / 1.5] {
            let n = 20_000;
            let mut s = 0.0f64;
            for i in 0..n {
                let mu = (i as f64 + 0.5) / n as f64;
                s += dielectric(mu as f32, eta).f as f64 * mu;
            }
            let fdr = 2.0 * s / n as f64;
            assert!((fdr as f32 - diffuse_reflectance(eta)).abs() < 0.01 * fdr as f32 + 1e-3, "{eta}: {fdr}");
        }
    }

    #[test]
    fn ior_names() {
        assert_eq!(lookup_ior("BK7"), Some(1.5046));
        assert_eq!(lookup_ior("air"), Some(1.000277));
        assert_eq!(lookup_ior("unobtainium"), None);
    }
}
