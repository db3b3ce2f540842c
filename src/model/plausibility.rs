//! The plausibility guard of the shape space.
//!
//! A linear model extrapolates: DynaDog+T's supplementary material shows dogs with legs far
//! too short for their bodies and tails too thin. Every sampled dog is therefore measured on
//! its own skeleton (proportions a breed standard would name) and accepted only if those
//! measures lie inside the range the breed library spans, with a small margin, and not far
//! (in Mahalanobis distance) from the library's cloud, so that each measure is plausible and
//! so is their combination.

use crate::pose::joints::{JOINT_COUNT, joint_index};
use glam::Vec3;
use nalgebra::{DMatrix, DVector};

/// Names of the measures, in the order of [`measure`]'s result.
pub const MEASURES: [&str; 8] = [
    "withers_height",
    "length_to_height",
    "elbow_to_height",
    "hind_to_fore_leg",
    "neck_to_height",
    "head_to_height",
    "tail_to_height",
    "muzzle_to_head",
];

/// Proportions measured on a skeleton; `None` when the skeleton is degenerate (a leg above
/// the withers, a zero height...).
pub fn measure(j: &[Vec3; JOINT_COUNT]) -> Option<[f32; 8]> {
    let p = |name: &str| j[joint_index(name).expect("a joint of the table")];
    let ground = ["lFinger", "rFinger", "lToe", "rToe"].iter().map(|n| p(n).y).fold(f32::INFINITY, f32::min);
    let height = p("spine02").y - ground;
    if height.is_nan() || height <= 1e-3 {
        return None;
    }
    let length = (p("lArm").z + p("rArm").z) / 2.0 - (p("lLeg").z + p("rLeg").z) / 2.0;
    let elbow = (p("lForearm").y + p("rForearm").y) / 2.0 - ground;
    let chain = |names: &[&str]| names.windows(2).map(|w| (p(w[1]) - p(w[0])).length()).sum::<f32>();
    let fore = chain(&["lArm", "lForearm", "lWrist", "lHand"]);
    let hind = chain(&["lLeg", "lLowerLeg", "lAnkle", "lFoot"]);
    let neck = chain(&["neck01", "neck02", "neck03", "neck04", "head"]);
    let head = (p("nose") - p("head")).length();
    let tail = chain(&["tailBase", "tail1", "tail2", "tail3", "tail4", "tail5", "tail6", "tailEnd"]);
    // The muzzle: how far the nose reaches in front of the eyes' plane, approximated by the
    // nose's reach beyond the ear bases along the head's axis.
    let axis = (p("nose") - p("head")).normalize_or_zero();
    let ears = (p("lEarInner") + p("rEarInner")) / 2.0;
    let muzzle = (p("nose") - ears).dot(axis);
    if fore.is_nan() || fore <= 0.0 || head.is_nan() || head <= 0.0 {
        return None;
    }
    let m = [
        height,
        length / height,
        elbow / height,
        hind / fore,
        neck / height,
        head / height,
        tail / height,
        muzzle / head,
    ];
    m.iter().all(|v| v.is_finite()).then_some(m)
}

/// The accepted region of measures, fitted to the library's skeletons.
#[derive(Clone, Debug)]
pub struct Guard {
    lo: [f32; 8],
    hi: [f32; 8],
    mean: DVector<f64>,
    inv_cov: DMatrix<f64>,
    max_distance: f64,
}

/// Each measure may exceed the library's range by this fraction of the range.
const MARGIN: f32 = 0.08;

impl Guard {
    /// Fits the guard to the measures of `skeletons` (the breed library's individuals).
    pub fn fit(skeletons: &[[Vec3; JOINT_COUNT]]) -> Option<Self> {
        let ms: Vec<[f32; 8]> = skeletons.iter().filter_map(measure).collect();
        if ms.len() < 10 {
            return None;
        }
        let (mut lo, mut hi) = ([f32::INFINITY; 8], [f32::NEG_INFINITY; 8]);
        for m in &ms {
            for k in 0..8 {
                lo[k] = lo[k].min(m[k]);
                hi[k] = hi[k].max(m[k]);
            }
        }
        for k in 0..8 {
            // A measure the library barely varies still gets a little room (1% of its
            // value), so reconstruction round-off cannot push a library dog outside.
            let pad = (hi[k] - lo[k]) * MARGIN + 0.01 * hi[k].abs().max(lo[k].abs());
            lo[k] -= pad;
            hi[k] += pad;
        }
        let n = ms.len() as f64;
        let mean = DVector::from_fn(8, |k, _| ms.iter().map(|m| m[k] as f64).sum::<f64>() / n);
        let mut cov = DMatrix::zeros(8, 8);
        for m in &ms {
            let d = DVector::from_fn(8, |k, _| m[k] as f64 - mean[k]);
            cov += &d * d.transpose();
        }
        cov /= n - 1.0;
        // A little ridge so that a measure the library never varies cannot make the inverse
        // singular.
        for k in 0..8 {
            cov[(k, k)] += 1e-9 + 1e-6 * cov[(k, k)];
        }
        let inv_cov = cov.try_inverse()?;
        let mut guard = Self { lo, hi, mean, inv_cov, max_distance: 0.0 };
        let worst = ms.iter().map(|m| guard.distance(m)).fold(0.0, f64::max);
        guard.max_distance = worst * (1.0 + MARGIN as f64);
        Some(guard)
    }

    fn distance(&self, m: &[f32; 8]) -> f64 {
        let d = DVector::from_fn(8, |k, _| m[k] as f64 - self.mean[k]);
        (d.transpose() * &self.inv_cov * &d)[(0, 0)].max(0.0).sqrt()
    }

    /// Why `joints` is implausible, or `None` when it is accepted.
    pub fn reject_reason(&self, joints: &[Vec3; JOINT_COUNT]) -> Option<String> {
        let Some(m) = measure(joints) else {
            return Some("degenerate skeleton".into());
        };
        for k in 0..8 {
            if m[k] < self.lo[k] || m[k] > self.hi[k] {
                return Some(format!("{} = {:.3} outside [{:.3}, {:.3}]", MEASURES[k], m[k], self.lo[k], self.hi[k]));
            }
        }
        let d = self.distance(&m);
        (d > self.max_distance)
            .then(|| format!("proportions {d:.2} from the library's mean (limit {:.2})", self.max_distance))
    }

    /// True when `joints` is a plausible dog.
    pub fn accepts(&self, joints: &[Vec3; JOINT_COUNT]) -> bool {
        self.reject_reason(joints).is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::neutral_rest_joints;

    /// Skeletons made by stretching the neutral one: legs, body, neck.
    fn library() -> Vec<[Vec3; JOINT_COUNT]> {
        let mut out = Vec::new();
        for i in 0..30 {
            let t = i as f32 / 29.0;
            let (leg, body, size) =
                (0.8 + 0.4 * t, 1.0 + 0.5 * ((i * 7) % 30) as f32 / 29.0, 0.5 + (i % 5) as f32 * 0.3);
            let j = neutral_rest_joints().map(|p| {
                let y = if p.y < 0.3 { p.y * leg } else { p.y - 0.3 + 0.3 * leg };
                Vec3::new(p.x, y, p.z * body) * size
            });
            out.push(j);
        }
        out
    }

    #[test]
    fn measures_of_the_neutral_dog_are_those_of_a_medium_dog() {
        let m = measure(&neutral_rest_joints()).unwrap();
        assert!((m[0] - 0.55).abs() < 0.02, "withers {}", m[0]);
        assert!((0.8..1.3).contains(&m[1]), "length/height {}", m[1]);
        assert!((0.4..0.6).contains(&m[2]), "elbow/height {}", m[2]);
    }

    #[test]
    fn the_guard_accepts_its_library_and_refuses_extrapolations() {
        let lib = library();
        let guard = Guard::fit(&lib).unwrap();
        assert!(lib.iter().all(|j| guard.accepts(j)));
        // Legs far shorter than any in the library.
        let stumpy =
            neutral_rest_joints().map(|p| if p.y < 0.3 { Vec3::new(p.x, p.y * 0.2, p.z) } else { p - Vec3::Y * 0.24 });
        let why = guard.reject_reason(&stumpy).expect("stumpy legs are refused");
        assert!(MEASURES.iter().any(|m| why.contains(m)) || why.contains("proportions"), "{why}");
        // A paw above the withers.
        let mut broken = neutral_rest_joints();
        broken[joint_index("lFinger").unwrap()].y = 2.0;
        broken[joint_index("rFinger").unwrap()].y = 2.0;
        broken[joint_index("lToe").unwrap()].y = 2.0;
        broken[joint_index("rToe").unwrap()].y = 2.0;
        assert!(!guard.accepts(&broken));
    }
}
