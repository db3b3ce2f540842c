//! The main tube's sections, rump to nose, and the side-view lines they are placed on: the
//! dorsal line over the back ([`Dorsal`]), the head's frame ([`HeadFrame`]), whose depth scale
//! defines reference-skull metres, and the crest and throat of the neck ([`Neck`]); then the
//! trunk's rings ([`trunk_sections`]), the neck's ([`neck_sections`]) and the head's
//! ([`head_sections`]).

use super::body::{Section, midline};
use super::builder::{bezier, lerp};
use super::measures::{Measures, joint};
use super::ring;
use crate::pose::joints::JOINT_COUNT;
use glam::Vec3;

/// The dorsal line over the back: through the spine joints from the tail base to the withers,
/// level beyond them, raised by the skin.
pub(super) struct Dorsal {
    spine: [Vec3; 4],
    skin: f32,
}

impl Dorsal {
    /// The dorsal line of the rest skeleton `joints`, `skin` above its spine.
    pub(super) fn new(joints: &[Vec3; JOINT_COUNT], skin: f32) -> Self {
        Dorsal { spine: ["tailBase", "root", "spine01", "spine02"].map(|n| joint(joints, n)), skin }
    }

    /// The dorsal line's height at `z`.
    fn y(&self, z: f32) -> f32 {
        let pts = &self.spine;
        let y = if z <= pts[0].z {
            pts[0].y
        } else if z >= pts[3].z {
            pts[3].y
        } else {
            let mut y = pts[3].y;
            for w in pts.windows(2) {
                if z >= w[0].z && z <= w[1].z {
                    let t = (z - w[0].z) / (w[1].z - w[0].z).max(1e-6);
                    y = w[0].y + (w[1].y - w[0].y) * t;
                }
            }
            y
        };
        y + self.skin
    }
}

/// The skull's depth scale is the mean of the head-length scale and of the skull's
/// half-width over this, metres: a broad skull is a deep one.
const SKULL_HALF_WIDTH_UNIT: f32 = 0.06;

/// The skull's depth scale is at most this times the neck's joint chain (neck01 to the head)
/// in reference metres.
const SKULL_PER_NECK_LENGTH: f32 = 10.0;

/// The skull's depth scale is at most this times the neck's radius in reference metres.
const SKULL_PER_NECK_RADIUS: f32 = 20.0;

/// The head's frame: the skull's axis from the head joint towards the nose, the direction up
/// across it, and the skull's depth scale (a dog's reference-skull metres are metres times
/// `depth`).
pub(super) struct HeadFrame {
    origin: Vec3,
    pub(super) dir: Vec3,
    up: Vec3,
    depth: f32,
}

impl HeadFrame {
    /// The head frame of the dog with measures `d` and rest skeleton `joints`.
    pub(super) fn new(d: &Measures, joints: &[Vec3; JOINT_COUNT]) -> Self {
        let (head, nose) = (joint(joints, "head"), joint(joints, "nose"));
        let dir = (nose - head).normalize();
        let up = Vec3::new(0.0, dir.z, -dir.y).normalize();
        // Skull depth grows with head length and width, but a short or thin neck cannot carry a
        // skull much deeper than itself (the jaw would reach down through the throat).
        let neck_chain = (joint(joints, "head") - joint(joints, "neck01")).length();
        let depth = (0.5 * (d.sh + d.head_hw / SKULL_HALF_WIDTH_UNIT))
            .min(SKULL_PER_NECK_LENGTH * neck_chain / d.s)
            .min(SKULL_PER_NECK_RADIUS * d.neck_r / d.s);
        HeadFrame { origin: head, dir, up, depth }
    }

    /// The point `along` the skull's axis from the head joint and `up` above it.
    fn at(&self, along: f32, up: f32) -> Vec3 {
        self.origin + self.dir * along + self.up * up
    }
}

/// The brisket, the lowest point of the chest, just below the elbow: a chest "let down to the
/// elbow", as many breed standards ask.
pub(super) const BRISKET_BELOW_ELBOW: f32 = 0.008;

/// The withers point, where the crest of the neck starts: forward of the spine02 joint and
/// above the dorsal line there, reference metres.
const WITHERS: (f32, f32) = (0.025, 0.012);

/// The crest curve's control point, in neck radii behind the middle of the neck: the arch of
/// the crest.
const CREST_ARCH: f32 = 1.45;

/// The poll end of the crest: along the skull (reference-head metres) and above its axis
/// (reference-skull metres), a little behind the first skull ring so that the rings of the bend
/// under the jaw do not overtake each other.
const POLL: (f32, f32) = (-0.06, 0.058);

/// The prosternum, where the throat curve starts: forward of the shoulder joint (lArm),
/// reference metres, and above the brisket, chest depths.
const PROSTERNUM: (f32, f32) = (0.045, 0.40);

/// The jaw end of the throat curve: along the skull and below its axis, as [`POLL`].
const JAW: (f32, f32) = (-0.055, -0.05);

/// Height of the throat's bend, as a fraction of the way from the prosternum up to the jaw.
const THROAT_BEND: f32 = 0.6;

/// How far the throat's bend lies forward of the prosternum or the jaw, reference metres.
const THROAT_FORWARD: f32 = 0.01;

/// The neck's outline in side view: Bézier curves along the crest, from the withers to the
/// poll, and along the throat, from the prosternum to the jaw.
pub(super) struct Neck {
    crest: [Vec3; 3],
    throat: [Vec3; 3],
}

impl Neck {
    /// The neck between the withers on the `dorsal` line, the brisket at height `brisket` and
    /// the `head`.
    pub(super) fn new(
        d: &Measures,
        joints: &[Vec3; JOINT_COUNT],
        dorsal: &Dorsal,
        head: &HeadFrame,
        brisket: f32,
    ) -> Self {
        let (neck01, skull) = (joint(joints, "neck01"), joint(joints, "head"));
        let (spine2, arm) = (joint(joints, "spine02"), joint(joints, "lArm"));
        let naxis = (skull - neck01).normalize();
        let nback = Vec3::new(0.0, naxis.z, -naxis.y).normalize();
        let nmid = lerp(neck01, skull, 0.5);
        let withers = midline(spine2.z + WITHERS.0 * d.s, dorsal.y(spine2.z) + WITHERS.1 * d.s);
        let poll = head.at(POLL.0 * d.sh, POLL.1 * head.depth);
        let prosternum = midline(arm.z + PROSTERNUM.0 * d.s, brisket + PROSTERNUM.1 * d.depth);
        let jaw = head.at(JAW.0 * d.sh, JAW.1 * head.depth);
        let throat_ctrl =
            Vec3::new(0.0, lerp(prosternum, jaw, THROAT_BEND).y, prosternum.z.max(jaw.z) + THROAT_FORWARD * d.s);
        Neck {
            crest: [withers, nmid + nback * d.neck_r * CREST_ARCH, poll],
            throat: [prosternum, throat_ctrl.lerp(nmid - nback * d.neck_r, 0.5), jaw],
        }
    }

    /// The top of the withers.
    fn withers(&self) -> Vec3 {
        self.crest[0]
    }

    /// The crest at `t` (0 at the withers, 1 at the poll).
    fn crest(&self, t: f32) -> Vec3 {
        bezier(self.crest[0], self.crest[1], self.crest[2], t)
    }

    /// The throat at `t` (0 at the prosternum, 1 at the jaw).
    fn throat(&self, t: f32) -> Vec3 {
        bezier(self.throat[0], self.throat[1], self.throat[2], t)
    }
}

/// Number of trunk rings.
const TRUNK_RINGS: usize = ring::NECK;

/// How far the rump ring lies behind the tail root (which sits at the surface), reference
/// metres.
const RUMP_BEHIND_TAIL: f32 = 0.012;

/// How far the hind-leg patch's middle ring lies behind the middle of the thigh (hip to
/// stifle), reference metres.
const THIGH_BEHIND: f32 = 0.005;

/// The fore-leg patch's middle ring, as a fraction of the way from the elbow to the shoulder
/// joint: nearer the elbow, so that the elbow ring sits under its patch.
const FORE_TOWARDS_SHOULDER: f32 = 0.25;

/// Spacing of the rings over the hind-leg patch, reference metres.
const HIND_SPAN: f32 = 0.062;

/// Spacing of the rings over the fore-leg patch, reference metres.
const FORE_SPAN: f32 = 0.06;

/// The rump ring's top, below the dorsal line, reference metres.
const RUMP_DROP: f32 = 0.02;

/// The first fore-leg ring's top lies at least this far behind the withers point, reference
/// metres.
const SHOULDER_BEHIND_WITHERS: f32 = 0.01;

/// Where the tops of the last two trunk rings lie on the crest (0 at the withers): the
/// shoulders rise into the neck.
const SHOULDER_CREST: [f32; 2] = [0.1, 0.14];

/// Keel of each trunk ring, rump to withers: the thighs make the rear wider below than above;
/// the chest narrows to a keel.
const TRUNK_KEEL: [f32; TRUNK_RINGS] = [0.12, -0.12, -0.12, -0.12, 0.12, 0.28, 0.28, 0.28, 0.28, 0.28];

/// Superellipse exponent of the trunk rings: a little boxier than an ellipse.
const TRUNK_SQUARENESS: f32 = 2.3;

/// The z of each trunk ring, rump to withers: three rings over each leg's patch, placed so that
/// the patch sits over the leg, and evenly spaced loin rings between.
fn trunk_stations(d: &Measures, joints: &[Vec3; JOINT_COUNT]) -> [f32; TRUNK_RINGS] {
    let (tail_base, arm, elbow) = (joint(joints, "tailBase"), joint(joints, "lArm"), joint(joints, "lForearm"));
    let (hip, stifle) = (joint(joints, "lLeg"), joint(joints, "lLowerLeg"));
    let z_rear = tail_base.z - RUMP_BEHIND_TAIL * d.s;
    let z_thigh = 0.5 * (hip.z + stifle.z) - THIGH_BEHIND * d.s;
    let z_fore = elbow.z + FORE_TOWARDS_SHOULDER * (arm.z - elbow.z);
    let (span_h, span_f) = (HIND_SPAN * d.s, FORE_SPAN * d.s);
    let mut zs = [0.0f32; TRUNK_RINGS];
    zs[ring::RUMP] = z_rear;
    zs[ring::HIND] = z_thigh - span_h;
    zs[ring::HIND + 1] = z_thigh;
    zs[ring::HIND + 2] = z_thigh + span_h;
    zs[ring::FORE] = z_fore - span_f;
    zs[ring::FORE + 1] = z_fore;
    zs[ring::FORE + 2] = z_fore + span_f;
    let (last_hind, first_fore) = (ring::HIND + 2, ring::FORE);
    for k in last_hind + 1..first_fore {
        zs[k] =
            zs[last_hind] + (zs[first_fore] - zs[last_hind]) * (k - last_hind) as f32 / (first_fore - last_hind) as f32;
    }
    zs
}

/// The height of each trunk ring's ventral midline, rump to withers: below the hip (in chest
/// depths, less some of the tuck-up) over the hind quarters, above the brisket (in chest
/// depths, more some of the tuck-up) from the loin on.
fn belly_line(d: &Measures, joints: &[Vec3; JOINT_COUNT], brisket: f32) -> [f32; TRUNK_RINGS] {
    let (hip, stifle) = (joint(joints, "lLeg"), joint(joints, "lLowerLeg"));
    let (depth, tuck, s) = (d.depth, d.tuck, d.s);
    [
        hip.y - 0.28 * depth,
        // Over the thighs the flank stays above the stifle (reference metres), so the thigh
        // hangs free of the trunk and the stifle bends inside the leg, not at the belly.
        (hip.y - 0.42 * depth).max(stifle.y + 0.05 * s),
        (hip.y - (0.46 - 0.1 * tuck) * depth).max(stifle.y + 0.045 * s),
        (hip.y - (0.44 - 0.15 * tuck) * depth).max(stifle.y + 0.05 * s),
        brisket + (0.22 + 0.6 * tuck) * depth,
        brisket + (0.08 + 0.35 * tuck) * depth,
        brisket + 0.02 * depth,
        brisket,
        brisket,
        brisket + 0.08 * depth,
    ]
}

/// The trunk's sections, rump to withers.
pub(super) fn trunk_sections(
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
    dorsal: &Dorsal,
    neck: &Neck,
    brisket: f32,
) -> Vec<Section> {
    let zs = trunk_stations(d, joints);
    let belly = belly_line(d, joints, brisket);
    let (hip_hw, waist_hw, chest_hw) = (d.hip_hw, d.waist_hw, d.chest_hw);
    // Half-widths: the thighs, the loin, the ribcage (widest behind the elbows), the shoulders.
    let widths = [
        0.55 * hip_hw,
        0.95 * hip_hw,
        1.08 * hip_hw,
        1.0 * hip_hw,
        waist_hw,
        0.92 * chest_hw,
        0.98 * chest_hw,
        1.05 * chest_hw,
        1.02 * chest_hw,
        0.85 * chest_hw,
    ];
    let withers = neck.withers();
    (0..TRUNK_RINGS)
        .map(|i| {
            let z = zs[i];
            let top = if i == ring::RUMP {
                midline(z, dorsal.y(z) - RUMP_DROP * d.s)
            } else if i == ring::FORE {
                midline(z.min(withers.z - SHOULDER_BEHIND_WITHERS * d.s), dorsal.y(z))
            } else if i == ring::FORE + 1 {
                lerp(withers, neck.crest(SHOULDER_CREST[0]), 0.5)
            } else if i == ring::FORE + 2 {
                neck.crest(SHOULDER_CREST[1])
            } else {
                midline(z, dorsal.y(z))
            };
            Section { d: top, v: midline(z, belly[i]), hw: widths[i], keel: TRUNK_KEEL[i], sq: TRUNK_SQUARENESS }
        })
        .collect()
}

/// Where the neck rings lie on the crest and throat curves (0 at the withers, 1 at the poll).
const NECK_STATIONS: [f32; 4] = [0.28, 0.48, 0.68, 0.86];

/// The neck's half-width where it meets the shoulders, in neck radii.
const NECK_BASE_WIDTH: f32 = 1.5;

/// How much of [`NECK_BASE_WIDTH`] the neck loses from the shoulders to the poll.
const NECK_TAPER: f32 = 0.75;

/// The neck is a little narrower than it is deep: its half-width over its tapered radius.
const NECK_FLATTENING: f32 = 0.92;

/// Keel of the neck rings: the throat a little narrower than the crest.
const NECK_KEEL: f32 = 0.1;

/// Superellipse exponent of the neck rings: ellipses.
const NECK_SQUARENESS: f32 = 2.0;

/// The neck's sections, withers to poll: wide where it meets the shoulders, narrowing under the
/// skull.
pub(super) fn neck_sections(d: &Measures, neck: &Neck) -> Vec<Section> {
    NECK_STATIONS
        .iter()
        .map(|&t| {
            let hw = d.neck_r * (NECK_BASE_WIDTH - NECK_TAPER * t) * NECK_FLATTENING;
            Section { d: neck.crest(t), v: neck.throat(t), hw, keel: NECK_KEEL, sq: NECK_SQUARENESS }
        })
        .collect()
}

/// The poll ring, along the skull from the head joint, reference-head metres.
const POLL_RING: f32 = -0.022;

/// The ear ring (the ears sit on the band from the poll ring to the forehead ring), along the
/// skull from the head joint, reference-head metres.
const EAR_RING: f32 = 0.012;

/// The forehead ring, as a fraction of the way from the ear ring to the stop.
const FOREHEAD_RING: f32 = 0.32;

/// The brow ring, as a fraction of the way from the ear ring to the stop.
const BROW_RING: f32 = 0.72;

/// The top of the skull behind the stop, above the skull's axis, reference-skull metres.
const SKULL_TOP: f32 = 0.086;

/// The bridge of the muzzle lies the stop and this much more below [`SKULL_TOP`],
/// reference-skull metres.
const MUZZLE_DROP: f32 = 0.008;

/// The stop ring's top stands this fraction of the stop above the bridge of the muzzle.
const STOP_RISE: f32 = 0.2;

/// The stop ring's bottom, below the skull's axis, reference-skull metres.
const STOP_BOTTOM: f32 = -0.066;

/// The stop ring's half-width: this part of the skull's, the rest the muzzle's.
const STOP_SKULL_WIDTH: f32 = 0.55;

/// The stop ring's half-width: this part of the muzzle's, the rest the skull's.
const STOP_MUZZLE_WIDTH: f32 = 0.45;

/// The muzzle rings: where along the muzzle (0 at the stop, 1 at the nose tip), how far the
/// bridge falls below its height at the stop and the bottom lies below the skull's axis
/// (reference-skull metres), and the half-width as a fraction of the muzzle's.
const MUZZLE_RINGS: [(f32, f32, f32, f32); 3] =
    [(0.3, 0.0, -0.062, 1.0), (0.65, 0.003, -0.058, 0.98), (0.93, 0.006, -0.05, 0.92)];

/// Keel of the skull rings: the jaws narrower than the cranium.
const SKULL_KEEL: f32 = 0.3;

/// Superellipse exponents of the skull rings and of the stop ring.
const SKULL_SQUARENESS: (f32, f32) = (2.1, 2.2);

/// Keel of the muzzle rings.
const MUZZLE_KEEL: f32 = 0.15;

/// Superellipse exponent of the muzzle rings: a boxy muzzle with a flat bridge.
const MUZZLE_SQUARENESS: f32 = 3.0;

/// The head's sections: poll, ears, forehead, brow (at the eyes), stop; then the muzzle.
pub(super) fn head_sections(d: &Measures, head: &HeadFrame) -> Vec<Section> {
    let (sh, hv, head_hw) = (d.sh, head.depth, d.head_hw);
    let s_stop = d.head_len * (1.0 - d.muzzle_length);
    let s1 = EAR_RING * sh;
    // Along the skull, top and bottom (reference-skull metres), half-width.
    let skull = [
        (POLL_RING * sh, 0.068, -0.062, 0.82 * head_hw),
        (s1, SKULL_TOP, -0.08, head_hw),
        (s1 + FOREHEAD_RING * (s_stop - s1), 0.09, -0.08, head_hw),
        // The brow, still at forehead height, so the stop reads as a step.
        (s1 + BROW_RING * (s_stop - s1), SKULL_TOP, -0.074, 0.86 * head_hw),
    ];
    let mut sec: Vec<Section> = skull
        .iter()
        .map(|&(sa, ut, ub, hw)| Section {
            d: head.at(sa, ut * hv),
            v: head.at(sa, ub * hv),
            hw,
            keel: SKULL_KEEL,
            sq: SKULL_SQUARENESS.0,
        })
        .collect();
    let top_skull = SKULL_TOP * hv;
    let top_muzzle = top_skull - d.stop - MUZZLE_DROP * hv;
    sec.push(Section {
        d: head.at(s_stop, top_muzzle + STOP_RISE * d.stop),
        v: head.at(s_stop, STOP_BOTTOM * hv),
        hw: STOP_SKULL_WIDTH * head_hw + STOP_MUZZLE_WIDTH * d.muzzle_hw,
        keel: SKULL_KEEL,
        sq: SKULL_SQUARENESS.1,
    });
    let mlen = d.head_len - s_stop;
    for (t, dt, ub, w) in MUZZLE_RINGS {
        let sa = s_stop + t * mlen;
        sec.push(Section {
            d: head.at(sa, top_muzzle - dt * hv),
            v: head.at(sa, ub * hv),
            hw: w * d.muzzle_hw,
            keel: MUZZLE_KEEL,
            sq: MUZZLE_SQUARENESS,
        });
    }
    sec
}
