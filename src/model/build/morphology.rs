//! Morphometric parameters of a dog, and the rest skeleton they imply.
//!
//! Overall size is the height at the withers, in metres; every other length is a ratio to a
//! parent measure (mostly the withers height), so that any combination of values inside the
//! ranges is a plausible dog of any size. [`Morphology::default`] is a medium, Labrador-sized
//! dog whose skeleton is exactly [`neutral_rest_joints`].

use crate::error::{Error, Result};
use crate::pose::joints::{JOINT_COUNT, neutral_rest_joints};
use glam::{Mat3, Vec3};

/// Morphometric parameters. Units and ranges are listed per field; [`Morphology::RANGES`]
/// holds the same ranges as data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Morphology {
    /// Ground to the top of the withers, metres. 0.20 to 0.90 (default 0.57).
    pub withers_height: f32,
    /// Point of shoulder to point of buttock, as a ratio to the withers height. 0.85 (square,
    /// leggy) to 2.0 (long and low); default 1.09.
    pub body_length: f32,
    /// Withers to the brisket, as a ratio to the withers height; the fore leg (ground to elbow)
    /// is the rest, so this also sets leg length. 0.38 (leggy) to 0.68 (short-legged);
    /// default 0.49.
    pub chest_depth: f32,
    /// Hind leg length over fore leg length (raises or drops the croup). 0.88 to 1.12;
    /// default 1.0.
    pub hind_leg_ratio: f32,
    /// Widest width of the ribcage, as a ratio to the withers height. 0.28 to 0.62;
    /// default 0.47.
    pub chest_width: f32,
    /// Tuck-up of the belly under the loin: 0 = belly line level with the brisket, 1 = a
    /// sighthound's. Default 0.35.
    pub tuck_up: f32,
    /// Width at the loin (waist) as a ratio to the chest width. 0.6 to 1.0; default 0.8.
    pub waist_width: f32,
    /// Neck length (base of the neck to the skull), ratio to the withers height. 0.22 to
    /// 0.60; default 0.40.
    pub neck_length: f32,
    /// Neck diameter at mid-neck, ratio to the withers height. 0.15 to 0.32; default 0.23.
    pub neck_thickness: f32,
    /// Skull base (atlas) to nose tip, ratio to the withers height. 0.25 to 0.60;
    /// default 0.377.
    pub head_length: f32,
    /// Skull width at the cheeks, ratio to the head length. 0.40 to 0.85; default 0.72.
    pub head_width: f32,
    /// Stop to nose tip, ratio to the head length. 0.15 (flat-faced) to 0.60 (long-nosed);
    /// default 0.45.
    pub muzzle_length: f32,
    /// Muzzle width, ratio to the head width. 0.40 to 0.90; default 0.70.
    pub muzzle_width: f32,
    /// Drop from the forehead to the bridge of the muzzle at the stop, ratio to the head
    /// length. 0.02 to 0.25; default 0.14.
    pub stop_depth: f32,
    /// Ear carriage: 0 = erect, 0.5 = semi-erect (tipped), 1 = drop (hanging). Default 0.
    pub ear_droop: f32,
    /// Ear length, base to tip, ratio to the head length. 0.18 to 0.75; default 0.367.
    pub ear_size: f32,
    /// Tail length along the tail, ratio to the withers height. 0.08 (docked) to 1.0;
    /// default 0.83.
    pub tail_length: f32,
    /// Tail diameter at the root, ratio to the withers height. 0.04 to 0.12; default 0.08.
    pub tail_thickness: f32,
    /// Tail carriage: -1 = hanging low, 0 = level with a gentle droop, 1 = curled up over the
    /// back. Default 0.
    pub tail_carriage: f32,
    /// Paw length (heel pad to toe tips), ratio to the withers height. 0.09 to 0.17;
    /// default 0.123.
    pub paw_size: f32,
}

impl Default for Morphology {
    fn default() -> Self {
        Morphology {
            withers_height: 0.57,
            body_length: 1.09,
            chest_depth: 0.49,
            hind_leg_ratio: 1.0,
            chest_width: 0.47,
            tuck_up: 0.35,
            waist_width: 0.8,
            neck_length: 0.40,
            neck_thickness: 0.23,
            head_length: 0.377,
            head_width: 0.72,
            muzzle_length: 0.45,
            muzzle_width: 0.70,
            stop_depth: 0.14,
            ear_droop: 0.0,
            ear_size: 0.367,
            tail_length: 0.83,
            tail_thickness: 0.08,
            tail_carriage: 0.0,
            paw_size: 0.123,
        }
    }
}

/// Number of morphometric parameters.
pub const PARAM_COUNT: usize = 20;

/// One parameter's name and valid range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamRange {
    /// Field name.
    pub name: &'static str,
    /// Smallest valid value.
    pub min: f32,
    /// Largest valid value.
    pub max: f32,
}

const fn range(name: &'static str, min: f32, max: f32) -> ParamRange {
    ParamRange { name, min, max }
}

impl Morphology {
    /// Valid ranges, in the order of [`Morphology::to_array`].
    pub const RANGES: [ParamRange; PARAM_COUNT] = [
        range("withers_height", 0.20, 0.90),
        range("body_length", 0.85, 2.0),
        range("chest_depth", 0.38, 0.68),
        range("hind_leg_ratio", 0.88, 1.12),
        range("chest_width", 0.28, 0.62),
        range("tuck_up", 0.0, 1.0),
        range("waist_width", 0.6, 1.0),
        range("neck_length", 0.22, 0.60),
        range("neck_thickness", 0.15, 0.32),
        range("head_length", 0.25, 0.60),
        range("head_width", 0.40, 0.85),
        range("muzzle_length", 0.15, 0.60),
        range("muzzle_width", 0.40, 0.90),
        range("stop_depth", 0.02, 0.25),
        range("ear_droop", 0.0, 1.0),
        range("ear_size", 0.18, 0.75),
        range("tail_length", 0.08, 1.0),
        range("tail_thickness", 0.04, 0.12),
        range("tail_carriage", -1.0, 1.0),
        range("paw_size", 0.09, 0.17),
    ];

    /// The parameters as an array, in the order of [`Morphology::RANGES`].
    pub fn to_array(&self) -> [f32; PARAM_COUNT] {
        [
            self.withers_height,
            self.body_length,
            self.chest_depth,
            self.hind_leg_ratio,
            self.chest_width,
            self.tuck_up,
            self.waist_width,
            self.neck_length,
            self.neck_thickness,
            self.head_length,
            self.head_width,
            self.muzzle_length,
            self.muzzle_width,
            self.stop_depth,
            self.ear_droop,
            self.ear_size,
            self.tail_length,
            self.tail_thickness,
            self.tail_carriage,
            self.paw_size,
        ]
    }

    /// The morphology with these parameters (order of [`Morphology::RANGES`]); not validated.
    pub fn from_array(a: [f32; PARAM_COUNT]) -> Self {
        Morphology {
            withers_height: a[0],
            body_length: a[1],
            chest_depth: a[2],
            hind_leg_ratio: a[3],
            chest_width: a[4],
            tuck_up: a[5],
            waist_width: a[6],
            neck_length: a[7],
            neck_thickness: a[8],
            head_length: a[9],
            head_width: a[10],
            muzzle_length: a[11],
            muzzle_width: a[12],
            stop_depth: a[13],
            ear_droop: a[14],
            ear_size: a[15],
            tail_length: a[16],
            tail_thickness: a[17],
            tail_carriage: a[18],
            paw_size: a[19],
        }
    }

    /// Checks every parameter is finite and inside its range.
    pub fn validate(&self) -> Result<()> {
        for (v, r) in self.to_array().into_iter().zip(Morphology::RANGES) {
            if !v.is_finite() || v < r.min || v > r.max {
                return Err(Error::msg(format!(
                    "morphology parameter {} = {v} is outside its range [{}, {}]",
                    r.name, r.min, r.max
                )));
            }
        }
        Ok(())
    }

    /// Fore leg length, ground to elbow, metres.
    pub fn foreleg_length_m(&self) -> f32 {
        self.withers_height * (1.0 - self.chest_depth)
    }

    /// Body length in metres.
    pub fn body_length_m(&self) -> f32 {
        self.withers_height * self.body_length
    }

    /// Head length (skull base to nose tip) in metres.
    pub fn head_length_m(&self) -> f32 {
        self.withers_height * self.head_length
    }
}

/// Rest joint positions of the dog with morphology `m`, in model space (metres, +Y up, facing
/// +Z, feet on y = 0). Exactly [`neutral_rest_joints`] for the default morphology.
pub fn rest_joints(m: &Morphology) -> Result<[Vec3; JOINT_COUNT]> {
    m.validate()?;
    // The construction is written plainly; taking it relative to the default keeps the
    // default skeleton bit-identical to the reference table.
    let n = neutral_rest_joints();
    let g = generate(m);
    let g0 = generate(&Morphology::default());
    let mut out = [Vec3::ZERO; JOINT_COUNT];
    for j in 0..JOINT_COUNT {
        out[j] = n[j] + (g[j] - g0[j]);
    }
    Ok(out)
}

/// Joint indices, by name, for the construction below.
mod j {
    pub const ROOT: usize = 0;
    pub const SPINE01: usize = 1;
    pub const SPINE02: usize = 2;
    pub const L_SHOULDER: usize = 3;
    pub const L_ARM: usize = 4;
    pub const L_FOREARM: usize = 5;
    pub const L_WRIST: usize = 6;
    pub const L_HAND: usize = 7;
    pub const L_FINGER: usize = 8;
    pub const NECK01: usize = 15;
    pub const HEAD: usize = 19;
    pub const NOSE: usize = 20;
    pub const L_EAR_INNER: usize = 21;
    pub const L_EAR_OUTER: usize = 22;
    pub const L_LEG: usize = 25;
    pub const L_LOWER_LEG: usize = 26;
    pub const L_ANKLE: usize = 27;
    pub const L_FOOT: usize = 28;
    pub const L_TOE: usize = 29;
    pub const TAIL_BASE: usize = 35;
}

/// Direction of the left ear, base to tip, for a droop in 0..1: the reference (erect) ear
/// swung outwards and down about the fore-aft axis through its base.
pub(crate) fn ear_direction(droop: f32) -> Vec3 {
    let n = neutral_rest_joints();
    let erect = (n[j::L_EAR_OUTER] - n[j::L_EAR_INNER]).normalize();
    // Semi-erect ears tip forward and out; drop ears hang down and out beside the cheek.
    let semi = Vec3::new(0.55, 0.25, 0.45).normalize();
    let drop = Vec3::new(0.35, -0.92, 0.12).normalize();
    let d = droop.clamp(0.0, 1.0);
    (erect * ((1.0 - d) * (1.0 - d)) + semi * (2.0 * d * (1.0 - d)) + drop * (d * d)).normalize()
}

/// Direction of tail segment `k` (0..7) for a carriage in -1..1, given the reference
/// segment direction `base`. `curl` (0..1) scales how fast a raised tail turns, so that short
/// or thick tails are not bent tighter than their own thickness.
fn tail_direction(base: Vec3, k: usize, carriage: f32, curl: f32) -> Vec3 {
    let kf = k as f32;
    let angle = if carriage >= 0.0 {
        // Curled: the root rises steeply and each segment turns further up and forward, but
        // never back down onto the back.
        carriage * (1.2 + 0.36 * kf * curl).min(2.7)
    } else {
        // Low: the root leaves the croup nearly level, then the tail hangs.
        carriage * (0.08 + 0.1 * kf)
    };
    Mat3::from_rotation_x(angle) * base
}

/// The skeleton of `m`, built region by region from the reference table. Close to, but not
/// bit-identical with, the table at the default.
fn generate(m: &Morphology) -> [Vec3; JOINT_COUNT] {
    let n = neutral_rest_joints();
    let d = Morphology::default();
    let h0 = d.withers_height;
    // Proportions at the reference size; one uniform scale at the end sets the size.
    let len = m.body_length / d.body_length;
    let depth = m.chest_depth / d.chest_depth;
    let width = m.chest_width / d.chest_width;
    let neck = m.neck_length / d.neck_length;
    let head_len = m.head_length / d.head_length;
    let head_w = head_len * m.head_width / d.head_width;
    let paw = m.paw_size / d.paw_size;
    let tail = m.tail_length / d.tail_length;

    // Torso: depth hangs from the top line; length scales about the middle of the trunk.
    let top = h0;
    let z_mid = -0.03;
    let torso = |p: Vec3| Vec3::new(p.x * width, top - (top - p.y) * depth, z_mid + (p.z - z_mid) * len);
    // Longer or shorter hind legs lift or drop the rear of the trunk.
    let fore_leg = h0 * (1.0 - m.chest_depth);
    let lift = (m.hind_leg_ratio - 1.0) * fore_leg;
    let (z_withers, z_hip) = (n[j::SPINE02].z, n[j::L_LEG].z);
    let lifted = |p: Vec3, z_ref: f32| {
        let w = ((z_withers - z_ref) / (z_withers - z_hip)).clamp(0.0, 1.0);
        p + Vec3::Y * (lift * w)
    };

    let mut p = [Vec3::ZERO; JOINT_COUNT];
    for k in [j::ROOT, j::SPINE01, j::SPINE02, j::L_SHOULDER, j::L_ARM, j::L_LEG, j::TAIL_BASE] {
        p[k] = lifted(torso(n[k]), n[k].z);
    }

    // Fore leg: the upper arm goes with the chest depth; below the elbow the leg is scaled
    // to reach the ground, keeping its angles; the paw scales with paw size.
    let off = |a: usize, b: usize| n[b] - n[a];
    p[j::L_FOREARM] = p[j::L_ARM] + off(j::L_ARM, j::L_FOREARM) * Vec3::new(1.0, depth, depth);
    let sf = p[j::L_FOREARM].y / n[j::L_FOREARM].y;
    p[j::L_WRIST] = p[j::L_FOREARM] + off(j::L_FOREARM, j::L_WRIST) * Vec3::new(1.0, sf, sf);
    for k in [j::L_HAND, j::L_FINGER] {
        let o = off(j::L_WRIST, k);
        p[k] = Vec3::new(p[j::L_WRIST].x + o.x, n[k].y * paw, p[j::L_WRIST].z + o.z * paw);
    }

    // Hind leg: scaled from the hip to the ground.
    let sh = p[j::L_LEG].y / n[j::L_LEG].y;
    p[j::L_LOWER_LEG] = p[j::L_LEG] + off(j::L_LEG, j::L_LOWER_LEG) * Vec3::new(width, sh, sh);
    p[j::L_ANKLE] = p[j::L_LOWER_LEG] + off(j::L_LOWER_LEG, j::L_ANKLE) * Vec3::new(1.0, sh, sh);
    for k in [j::L_FOOT, j::L_TOE] {
        let o = off(j::L_ANKLE, k);
        p[k] = Vec3::new(p[j::L_ANKLE].x + o.x, n[k].y * paw, p[j::L_ANKLE].z + o.z * paw);
    }

    // Neck: its base rides on the chest; the chain scales with neck length.
    p[j::NECK01] = p[j::SPINE02] + off(j::SPINE02, j::NECK01) * Vec3::new(1.0, depth, len.min(1.0));
    for k in j::NECK01 + 1..=j::HEAD {
        p[k] = p[j::NECK01] + off(j::NECK01, k) * neck;
    }

    // Head: nose along the head's axis; ears on the skull, swung by the droop.
    p[j::NOSE] = p[j::HEAD] + off(j::HEAD, j::NOSE) * head_len;
    p[j::L_EAR_INNER] = p[j::HEAD] + off(j::HEAD, j::L_EAR_INNER) * Vec3::new(head_w, head_len, head_len);
    let ear_len = m.ear_size * m.head_length * h0;
    p[j::L_EAR_OUTER] = p[j::L_EAR_INNER] + ear_direction(m.ear_droop) * ear_len;

    // Tail: the reference segments, rescaled and bent by the carriage.
    // Short, thick tails are stiff: they neither curl nor hang as far.
    let curl = ((m.tail_length / 7.0) / (1.1 * m.tail_thickness)).clamp(0.25, 1.0);
    let stiff = (m.tail_length / (4.0 * m.tail_thickness)).min(1.0);
    for k in 0..7 {
        let seg = off(j::TAIL_BASE + k, j::TAIL_BASE + k + 1);
        p[j::TAIL_BASE + k + 1] = p[j::TAIL_BASE + k] + tail_direction(seg, k, m.tail_carriage * stiff, curl) * tail;
    }

    // Right side mirrors the left.
    for k in [3, 4, 5, 6, 7, 8, 21, 22, 25, 26, 27, 28, 29] {
        let r = crate::pose::joints::mirror(k);
        p[r] = Vec3::new(-p[k].x, p[k].y, p[k].z);
    }
    let s = m.withers_height / h0;
    p.map(|q| q * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_reference_skeleton_exactly() {
        let m = Morphology::default();
        m.validate().unwrap();
        assert_eq!(rest_joints(&m).unwrap(), neutral_rest_joints());
        assert_eq!(Morphology::from_array(m.to_array()), m);
    }

    #[test]
    fn out_of_range_is_an_error() {
        let m = Morphology { withers_height: 2.0, ..Default::default() };
        let e = rest_joints(&m).unwrap_err();
        assert!(e.message.contains("withers_height"), "{e}");
        let m = Morphology { tuck_up: f32::NAN, ..Default::default() };
        assert!(m.validate().is_err());
    }

    #[test]
    fn parameters_move_the_skeleton_as_named() {
        let d = Morphology::default();
        let j0 = rest_joints(&d).unwrap();
        // Twice as tall: every joint twice as far from the origin (feet stay on the ground).
        let big = rest_joints(&Morphology { withers_height: 0.9, ..d }).unwrap();
        let paw_y = |p: &[Vec3; JOINT_COUNT]| p[j::L_FINGER].y;
        assert!((big[j::SPINE02].y / j0[j::SPINE02].y - 0.9 / 0.57).abs() < 1e-4);
        assert!(paw_y(&big) > 0.0 && paw_y(&big) < 0.03);
        // Longer body: hips move back, shoulders forward.
        let long = rest_joints(&Morphology { body_length: 1.6, ..d }).unwrap();
        assert!(long[j::L_LEG].z < j0[j::L_LEG].z - 0.05 && long[j::L_ARM].z > j0[j::L_ARM].z + 0.05);
        // Deeper chest: shorter legs, so the elbow sits lower.
        let deep = rest_joints(&Morphology { chest_depth: 0.65, ..d }).unwrap();
        assert!(deep[j::L_FOREARM].y < j0[j::L_FOREARM].y - 0.05);
        // Drop ears hang: the tip below the base.
        let drop = rest_joints(&Morphology { ear_droop: 1.0, ..d }).unwrap();
        assert!(drop[j::L_EAR_OUTER].y < drop[j::L_EAR_INNER].y - 0.03);
        assert!(j0[j::L_EAR_OUTER].y > j0[j::L_EAR_INNER].y + 0.03);
        // Curled tail ends above its root; a low one far below.
        let curl = rest_joints(&Morphology { tail_carriage: 1.0, ..d }).unwrap();
        let low = rest_joints(&Morphology { tail_carriage: -1.0, ..d }).unwrap();
        assert!(curl[42].y > curl[35].y + 0.1 && low[42].y < j0[42].y - 0.05);
        // Every morphology stays mirror-symmetric.
        for (name, q) in [("big", &big), ("long", &long), ("drop", &drop), ("curl", &curl)] {
            for k in 0..JOINT_COUNT {
                let m = crate::pose::joints::mirror(k);
                assert!((q[k] - Vec3::new(-q[m].x, q[m].y, q[m].z)).length() < 1e-5, "{name} {k}");
            }
        }
    }
}
