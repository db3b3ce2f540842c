//! The limbs: tubes of rings extruded from a patch of the body ([`LimbRing`], [`limb_rings`]),
//! which the tail and ears are made of too; and the four legs ([`LEGS`], [`add_leg`]), each from
//! the flank down to its paw ([`Paw`]) and the sole that closes it.

use super::body::{Body, around_start, mirror};
use super::builder::{Builder, Patch, lerp, seam_index};
use super::measures::{Measures, REFERENCE_PAW, joint};
use super::ring;
use crate::model::build::quad_mesh::Site;
use crate::model::parts::Part;
use crate::pose::joints::JOINT_COUNT;
use glam::{Vec2, Vec3};

/// A ring of a limb tube: centre, radii along the patch's a and b axes, and the tube axis.
#[derive(Clone, Copy)]
pub(super) struct LimbRing {
    pub(super) c: Vec3,
    pub(super) ra: f32,
    pub(super) rb: f32,
    /// Turn of this ring's cross-section about the tube axis, radians.
    pub(super) twist: f32,
}

impl LimbRing {
    fn untwisted(c: Vec3, ra: f32, rb: f32) -> Self {
        LimbRing { c, ra, rb, twist: 0.0 }
    }
}

/// Positions of limb rings around their centres: the patch's (a, b) axes are carried along
/// the tube by parallel transport, so the rings never twist.
pub(super) fn limb_rings(
    port_centre: Vec3,
    axes: (Vec3, Vec3),
    local: &[Vec2],
    rings: &[LimbRing],
    square: f32,
) -> Vec<Vec<Vec3>> {
    let (mut a, mut b) = axes;
    let mut prev = port_centre;
    let mut out = Vec::new();
    for (j, r) in rings.iter().enumerate() {
        let next = rings.get(j + 1).map(|n| n.c).unwrap_or(r.c + (r.c - prev));
        let axis = ((r.c - prev).normalize_or_zero() + (next - r.c).normalize_or_zero()).normalize_or(Vec3::Y);
        // Transport: remove the axis component and re-orthogonalise.
        a = (a - axis * a.dot(axis)).normalize_or(a);
        b = (b - axis * b.dot(axis) - a * b.dot(a)).normalize_or(b);
        out.push(
            local
                .iter()
                .map(|l| {
                    let circ = l.normalize_or_zero();
                    let q = circ.lerp(*l / l.abs().max_element().max(1e-6), square);
                    let (st, ct) = r.twist.sin_cos();
                    let (ta, tb) = (a * ct + b * st, b * ct - a * st);
                    r.c + ta * (r.ra * q.x) + tb * (r.rb * q.y)
                })
                .collect(),
        );
        prev = r.c;
    }
    out
}

/// A leg: fore or hind, which side, its parts and its landmarks.
pub(super) struct Leg {
    fore: bool,
    left: bool,
    /// Upper leg, lower leg, paw.
    parts: [Part; 3],
    /// The paw; the elbow or knee; the wrist or hock.
    landmarks: [&'static str; 3],
}

/// The four legs, in the order they are built.
pub(super) const LEGS: [Leg; 4] = [
    Leg {
        fore: true,
        left: true,
        parts: [Part::LfUpper, Part::LfLower, Part::LfPaw],
        landmarks: ["lf_paw", "lf_elbow", "lf_wrist"],
    },
    Leg {
        fore: true,
        left: false,
        parts: [Part::RfUpper, Part::RfLower, Part::RfPaw],
        landmarks: ["rf_paw", "rf_elbow", "rf_wrist"],
    },
    Leg {
        fore: false,
        left: true,
        parts: [Part::LhUpper, Part::LhLower, Part::LhPaw],
        landmarks: ["lh_paw", "lh_knee", "lh_hock"],
    },
    Leg {
        fore: false,
        left: false,
        parts: [Part::RhUpper, Part::RhLower, Part::RhPaw],
        landmarks: ["rh_paw", "rh_knee", "rh_hock"],
    },
];

/// First face around the tube of a left leg's 2x2 patch, on the lower flank.
const LEG_AROUND: usize = 5;

/// How far the leg rings' cross-sections go from circles towards their patch's square.
const LEG_SQUARENESS: f32 = 0.15;

/// The top leg rings are at most this fraction of their patch's width.
const LEG_TOP_FILL: f32 = 0.9;

/// How many of a leg's rings, from the top, [`LEG_TOP_FILL`] applies to.
const LEG_TOP_RINGS: usize = 2;

/// Fore-leg rings above the paw: elbow, forearm, carpus, pastern. Radii across and along the
/// body, in reference metres scaled with the limbs ([`Measures::limb`]); the elbow ring is deep
/// because the elbow's point sticks out behind.
const FORE_RADII: [(f32, f32); 4] = [(0.042, 0.055), (0.031, 0.035), (0.027, 0.028), (0.026, 0.027)];

/// The elbow ring, from the elbow joint, reference metres.
const ELBOW_RING: Vec3 = Vec3::new(0.0, -0.012, -0.01);

/// The carpus ring, from the wrist joint, reference metres.
const CARPUS_RING: Vec3 = Vec3::new(0.0, 0.004, 0.0);

/// The pastern ring, from the middle of the pastern (wrist to pad joint), reference metres.
const PASTERN_RING: Vec3 = Vec3::new(0.0, 0.0, 0.004);

/// Hind-leg rings above the paw: thigh, stifle, gaskin, hock, metatarsus. Radii as
/// [`FORE_RADII`]; the gaskin ring is deep for the calf behind.
const HIND_RADII: [(f32, f32); 5] = [(0.05, 0.068), (0.04, 0.052), (0.031, 0.042), (0.025, 0.03), (0.024, 0.026)];

/// The stifle ring, from the stifle joint: out, down and back, reference metres.
const STIFLE_RING: Vec3 = Vec3::new(0.004, -0.025, -0.012);

/// The thigh ring, as a fraction of the way from the patch's centre to the stifle ring.
const THIGH_RING: f32 = 0.45;

/// The thigh ring's bulge outwards, reference metres.
const THIGH_OUT: Vec3 = Vec3::new(0.008, 0.0, 0.0);

/// The gaskin ring, as a fraction of the way from the stifle joint to the hock.
const GASKIN_RING: f32 = 0.55;

/// The gaskin ring's shift back, towards the calf, reference metres.
const GASKIN_BACK: Vec3 = Vec3::new(0.0, 0.0, -0.01);

/// The hock ring, from the hock joint, reference metres.
const HOCK_RING: Vec3 = Vec3::new(0.0, 0.003, 0.003);

/// The heel pad, behind the pad joint, in paw lengths.
const PAW_HEEL: f32 = 0.35;

/// The paw's width, in paw lengths.
const PAW_WIDTH: f32 = 0.56;

/// The paw's widest, as a fraction of the pad joint's distance from the midline: big paws on a
/// narrow dog must not touch each other.
const PAW_MAX_WIDTH: f32 = 0.75;

/// The paw's length over the heel-to-toe distance.
const PAW_LENGTH: f32 = 0.6;

/// The paw's top ring, above the pads: its height as a fraction of the pad joint's, its rise
/// (reference-paw metres) and how far it lies behind the paw's middle (paw lengths).
const PAW_TOP: (f32, f32, f32) = (0.95, 0.006, 0.15);

/// The paw's low ring, at the toes: its height as a fraction of the pad joint's and how far it
/// lies forward of the paw's middle (paw lengths).
const PAW_LOW: (f32, f32) = (0.35, 0.05);

/// Lengths of the paw's top and low rings, in paw lengths.
const PAW_RING_LENGTH: [f32; 2] = [0.9, 1.05];

/// Widths of the fore paw's low ring (its toes spread), in paw widths.
const FORE_TOE_SPREAD: f32 = 1.05;

/// Widths of the hind paw's top and low rings, in paw widths: a little narrower than the fore.
const HIND_PAW_WIDTH: [f32; 2] = [0.97, 1.02];

/// A left paw: flattened, its top ring above the pads and its low ring at the toes, forward of
/// the pastern; the sole cap closes it on the ground.
struct Paw {
    top: Vec3,
    low: Vec3,
    width: f32,
    length: f32,
}

impl Paw {
    /// The paw of the leg whose pad and toe joints are `pad` and `tip`.
    fn new(d: &Measures, pad: Vec3, tip: Vec3) -> Self {
        let heel_z = pad.z - PAW_HEEL * d.paw_len;
        let mid_z = 0.5 * (heel_z + tip.z);
        let width = (PAW_WIDTH * d.paw_len).min(PAW_MAX_WIDTH * pad.x);
        let length = PAW_LENGTH * (tip.z - heel_z);
        let scale = d.paw_len / REFERENCE_PAW;
        Paw {
            top: Vec3::new(pad.x, pad.y * PAW_TOP.0 + PAW_TOP.1 * scale, mid_z - PAW_TOP.2 * length),
            low: Vec3::new(pad.x, PAW_LOW.0 * pad.y, mid_z + PAW_LOW.1 * length),
            width,
            length,
        }
    }

    /// The paw's two rings.
    fn rings(&self, fore: bool) -> [LimbRing; 2] {
        let (top_w, low_w) = if fore {
            (self.width, self.width * FORE_TOE_SPREAD)
        } else {
            (self.width * HIND_PAW_WIDTH[0], self.width * HIND_PAW_WIDTH[1])
        };
        [
            LimbRing::untwisted(self.top, top_w, self.length * PAW_RING_LENGTH[0]),
            LimbRing::untwisted(self.low, low_w, self.length * PAW_RING_LENGTH[1]),
        ]
    }

    /// The middle of the sole, on the ground under the low ring.
    fn sole(&self) -> Vec3 {
        Vec3::new(self.low.x, 0.0, self.low.z)
    }
}

/// Rings of a leg above its paw, from `centres` and `radii` (as [`FORE_RADII`]).
fn leg_rings(d: &Measures, centres: &[Vec3], radii: &[(f32, f32)], paw: [LimbRing; 2]) -> Vec<LimbRing> {
    let mut rings: Vec<LimbRing> =
        centres.iter().zip(radii).map(|(&c, &(ra, rb))| LimbRing::untwisted(c, ra * d.limb, rb * d.limb)).collect();
    rings.extend(paw);
    rings
}

/// The left fore leg's rings, elbow to toes.
fn fore_rings(d: &Measures, joints: &[Vec3; JOINT_COUNT], paw: &Paw) -> Vec<LimbRing> {
    let (elbow, wrist, pad) = (joint(joints, "lForearm"), joint(joints, "lWrist"), joint(joints, "lHand"));
    let s = d.s;
    let centres = [
        elbow + ELBOW_RING * s,
        lerp(elbow, wrist, 0.5),
        wrist + CARPUS_RING * s,
        lerp(wrist, pad, 0.5) + PASTERN_RING * s,
    ];
    leg_rings(d, &centres, &FORE_RADII, paw.rings(true))
}

/// The left hind leg's rings, thigh to toes; the thigh ring starts from the patch's centre
/// `patch_centre` (on the left side).
fn hind_rings(d: &Measures, joints: &[Vec3; JOINT_COUNT], paw: &Paw, patch_centre: Vec3) -> Vec<LimbRing> {
    let (stifle, hock, pad) = (joint(joints, "lLowerLeg"), joint(joints, "lAnkle"), joint(joints, "lFoot"));
    let s = d.s;
    let stifle_ring = stifle + STIFLE_RING * s;
    let centres = [
        lerp(patch_centre, stifle_ring, THIGH_RING) + THIGH_OUT * s,
        stifle_ring,
        lerp(stifle, hock, GASKIN_RING) + GASKIN_BACK * s,
        hock + HOCK_RING * s,
        lerp(hock, pad, 0.5),
    ];
    leg_rings(d, &centres, &HIND_RADII, paw.rings(false))
}

/// Left-side leg `rings` moved to `side`, the top ones no wider than `patch`: a thick leg under
/// a narrow chest must not fold under the belly.
fn fit_leg_rings(b: &Builder, patch: &Patch, rings: Vec<LimbRing>, side: f32) -> Vec<LimbRing> {
    // Half the distance between the patch's two sides across `axis` (each side's 3 vertices
    // averaged).
    let half = |axis: usize| {
        let (mut lo, mut hi) = (Vec3::ZERO, Vec3::ZERO);
        for (k, l) in patch.local.iter().enumerate() {
            let p = b.pos[patch.boundary[k] as usize];
            if l[axis] < -0.5 {
                lo += p / 3.0;
            } else if l[axis] > 0.5 {
                hi += p / 3.0;
            }
        }
        0.5 * (hi - lo).length()
    };
    let (half_a, half_b) = (half(0), half(1));
    rings
        .into_iter()
        .enumerate()
        .map(|(j, r)| {
            let (ra, rb) = if j < LEG_TOP_RINGS {
                (r.ra.min(LEG_TOP_FILL * half_a), r.rb.min(LEG_TOP_FILL * half_b))
            } else {
                (r.ra, r.rb)
            };
            LimbRing { c: mirror(r.c, side), ra, rb, ..r }
        })
        .collect()
}

/// Extrudes `leg` from its 2x2 patch on the lower flank (around 5..7 on the left, 9..11 on the
/// right; over the three rings from [`ring::FORE`] or [`ring::HIND`]); returns its landmarks.
pub(super) fn add_leg(
    b: &mut Builder,
    body: &Body,
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
    leg: &Leg,
) -> [(&'static str, Site); 3] {
    let side = if leg.left { 1.0 } else { -1.0 };
    let a0 = around_start(leg.left, LEG_AROUND, 2);
    let b0 = if leg.fore { ring::FORE } else { ring::HIND };
    let patch = body.patch(b, (b0, 2), (a0, 2));
    let (_, centre) = b.patch_frame(&patch);
    let axes = b.patch_axes(&patch);
    let (pad, tip) = if leg.fore { ("lHand", "lFinger") } else { ("lFoot", "lToe") };
    let paw = Paw::new(d, joint(joints, pad), joint(joints, tip));
    let rings = if leg.fore { fore_rings(d, joints, &paw) } else { hind_rings(d, joints, &paw, mirror(centre, side)) };
    let rings = fit_leg_rings(b, &patch, rings, side);
    let pos = limb_rings(centre, axes, &patch.local, &rings, LEG_SQUARENESS);
    let [upper, lower, paw_part] = leg.parts;
    let parts: &[Part] = if leg.fore {
        &[upper, lower, lower, lower, paw_part, paw_part]
    } else {
        &[upper, upper, lower, lower, lower, paw_part, paw_part]
    };
    let seam = seam_index(&patch.local, Vec2::new(0.0, -1.0));
    let (ids, _, interior) = b.extrude(&patch, &pos, parts, paw_part, &[mirror(paw.sole(), side)], seam);
    // The elbow at the back of the elbow ring, the knee at the front of the stifle ring; the
    // wrist at the front of the carpus ring, the hock at the back of the hock ring (ring 0 of
    // `ids` is the patch boundary).
    let (joint_ring, joint_dir, end_ring, end_dir) = if leg.fore { (1, -1.0, 3, 1.0) } else { (2, 1.0, 4, -1.0) };
    let at = |j: usize, dir: f32| Site::Vertex(ids[j][seam_index(&patch.local, Vec2::new(0.0, dir))]);
    let [paw_name, joint_name, end_name] = leg.landmarks;
    [(paw_name, Site::Vertex(interior[0])), (joint_name, at(joint_ring, joint_dir)), (end_name, at(end_ring, end_dir))]
}
