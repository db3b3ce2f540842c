//! What else is extruded from the main tube: the tail from the rump cap ([`add_tail`]), the
//! ears from the skull ([`add_ear`]) and the eyes, inset behind the stop ([`add_eye`]).

use super::body::{Body, around_start};
use super::builder::{Builder, bezier, cumulative, lerp, seam_index};
use super::limbs::{LimbRing, limb_rings};
use super::measures::{Measures, joint};
use super::ring;
use crate::model::build::quad_mesh::Site;
use crate::model::parts::Part;
use crate::pose::joints::JOINT_COUNT;
use glam::{Vec2, Vec3};

/// Skeleton index of the tail's base joint; the tail's joints follow it to [`TAIL_END`].
const TAIL_BASE: usize = 35;

/// Skeleton index of the tail's end joint.
const TAIL_END: usize = 42;

/// Tail joints nearer the tail base than this many times the patch's distance from it are
/// skipped: the tail's path starts at the patch and must not turn back to them.
const TAIL_SKIP: f32 = 1.2;

/// The shortest stub of a docked tail, reference metres.
const DOCKED_STUB: f32 = 0.02;

/// The tail rings' largest radius, as a fraction of the tail's length: no thicker than the tail
/// is long.
const TAIL_MAX_RADIUS: f32 = 0.2;

/// The tail rings: where along the tail (0 at its patch, 1 at the tip) and their radius as a
/// fraction of the root's.
const TAIL_RINGS: [(f32, f32); 7] =
    [(0.08, 1.0), (0.22, 0.88), (0.37, 0.78), (0.52, 0.68), (0.67, 0.58), (0.82, 0.48), (0.95, 0.36)];

/// A polyline, walked by arc length.
struct Path {
    points: Vec<Vec3>,
    cum: Vec<f32>,
}

impl Path {
    fn new(points: Vec<Vec3>) -> Self {
        let cum = cumulative(&points);
        Path { points, cum }
    }

    fn length(&self) -> f32 {
        self.cum[self.cum.len() - 1]
    }

    /// The point a fraction `t` of the way along.
    fn at(&self, t: f32) -> Vec3 {
        let (chain, cum) = (&self.points, &self.cum);
        let d = t * self.length();
        for i in 0..chain.len() - 1 {
            if d <= cum[i + 1] || i == chain.len() - 2 {
                let seg = (cum[i + 1] - cum[i]).max(1e-6);
                return lerp(chain[i], chain[i + 1], ((d - cum[i]) / seg).clamp(0.0, 1.0));
            }
        }
        chain[chain.len() - 1]
    }
}

/// The tail's path: from the middle of its patch, `centre`, along the tail joints that lie
/// beyond it.
fn tail_path(centre: Vec3, joints: &[Vec3; JOINT_COUNT], s: f32) -> Path {
    let base = joints[TAIL_BASE];
    let root_gap = (centre - base).length();
    let mut chain = vec![centre];
    chain.extend((TAIL_BASE + 1..=TAIL_END).map(|k| joints[k]).filter(|p| (*p - base).length() > root_gap * TAIL_SKIP));
    if chain.len() < 2 {
        // A docked tail: a stub pointing the way the tail would.
        let dir = (joints[TAIL_END] - base).normalize_or(Vec3::NEG_Z);
        chain.push(centre + dir * (DOCKED_STUB * s).max((joints[TAIL_END] - base).length() - root_gap));
    }
    Path::new(chain)
}

/// Extrudes the tail from the 2x2 patch at the top centre of the rump cap; returns its
/// landmarks.
pub(super) fn add_tail(
    b: &mut Builder,
    body: &Body,
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
) -> [(&'static str, Site); 2] {
    let patch = b.patch(|r, c| body.rump[r][c], |r, c| body.rump_faces[r][c], (0, 2), (1, 2));
    let (_, centre) = b.patch_frame(&patch);
    let axes = b.patch_axes(&patch);
    let path = tail_path(centre, joints, d.s);
    let r_max = TAIL_MAX_RADIUS * path.length();
    let rings: Vec<LimbRing> = TAIL_RINGS
        .iter()
        .map(|&(t, r)| LimbRing {
            c: path.at(t),
            ra: (d.tail_r * r).min(r_max * r),
            rb: (d.tail_r * r).min(r_max * r),
            twist: 0.0,
        })
        .collect();
    let pos = limb_rings(centre, axes, &patch.local, &rings, 0.0);
    let tip = path.at(1.0);
    let seam = seam_index(&patch.local, Vec2::new(0.0, 1.0));
    let parts = [Part::Tail; TAIL_RINGS.len()];
    let (_, _, interior) = b.extrude(&patch, &pos, &parts, Part::Tail, &[tip], seam);
    [("tail_base", Site::Vertex(body.rump[0][2])), ("tail_tip", Site::Vertex(interior[0]))]
}

/// First face around the tube of the left ear's 1x2 patch on the skull.
const EAR_AROUND: usize = 1;

/// How far the ear's curve leaves the skull along its normal before it turns to the tip, in ear
/// lengths: [`EAR_LIFT`] plus [`EAR_LIFT_DROOP`] times the droop.
const EAR_LIFT: f32 = 0.3;

/// See [`EAR_LIFT`]: hanging ears stand further off the skull.
const EAR_LIFT_DROOP: f32 = 0.15;

/// The droop at which ears start to be held clear of the cheek.
const EAR_HANG_FROM: f32 = 0.2;

/// The range of droop over which ears come to be held fully clear of the cheek.
const EAR_HANG_OVER: f32 = 0.6;

/// A hanging ear's least distance from the midline: this many skull half-widths, plus
/// [`EAR_CHEEK_GAP`].
const EAR_CLEARANCE: f32 = 1.16;

/// See [`EAR_CLEARANCE`]: a gap beyond the cheek, reference metres.
const EAR_CHEEK_GAP: f32 = 0.013;

/// The ear flap's thickness at its base, reference metres.
const EAR_THICKNESS: f32 = 0.012;

/// Along the ear, where it is fully turned and held clear: its middle ring.
const EAR_TURNED: f32 = 0.62;

/// How far an erect ear turns its broad face forward above the base, radians.
const EAR_TWIST: f32 = 1.2;

/// The ear rings: where along the ear's curve, their width in base lengths and their
/// thickness as a fraction of [`EAR_THICKNESS`].
const EAR_RINGS: [(f32, f32, f32); 3] = [(0.3, 0.95, 1.0), (0.62, 0.74, 0.8), (0.9, 0.36, 0.6)];

/// Extrudes an ear from its 1x2 patch on the skull (around 1..2 on the left, 14..15 on the
/// right; the rings from the poll to the forehead); returns its landmarks.
pub(super) fn add_ear(
    b: &mut Builder,
    body: &Body,
    d: &Measures,
    joints: &[Vec3; JOINT_COUNT],
    left: bool,
) -> [(&'static str, Site); 2] {
    let a0 = around_start(left, EAR_AROUND, 1);
    let patch = body.patch(b, (ring::HEAD, 2), (a0, 1));
    let (normal, centre) = b.patch_frame(&patch);
    let axes = b.patch_axes(&patch);
    let (inner, outer) = if left { ("lEarInner", "lEarOuter") } else { ("rEarInner", "rEarOuter") };
    let (inner, outer) = (joint(joints, inner), joint(joints, outer));
    let ear_len = (outer - inner).length();
    let tip = centre + (outer - inner);
    // The ear leaves the skull along its normal, then turns to the tip; hanging ears are kept
    // clear of the cheek.
    let ctrl = centre + normal * (ear_len * (EAR_LIFT + EAR_LIFT_DROOP * d.ear_droop));
    let side = if left { 1.0 } else { -1.0 };
    let hang = ((d.ear_droop - EAR_HANG_FROM) / EAR_HANG_OVER).clamp(0.0, 1.0);
    let clear = (EAR_CLEARANCE * d.head_hw + EAR_CHEEK_GAP * d.s) * hang * hang * (3.0 - 2.0 * hang);
    let base_len =
        (b.pos[body.vertex(ring::HEAD + 2, a0) as usize] - b.pos[body.vertex(ring::HEAD, a0) as usize]).length();
    let thick = EAR_THICKNESS * d.s;
    let rings: Vec<LimbRing> = EAR_RINGS
        .iter()
        .map(|&(t, w, th)| {
            let mut c = bezier(centre, ctrl, tip, t);
            c.x = side * (side * c.x).max(clear * (t / EAR_TURNED).min(1.0));
            // Erect ears turn their broad face forward above the base.
            let twist = side * (1.0 - d.ear_droop) * EAR_TWIST * (t / EAR_TURNED).min(1.0);
            LimbRing { c, ra: thick * th, rb: 0.5 * base_len * w, twist }
        })
        .collect();
    let pos = limb_rings(centre, axes, &patch.local, &rings, 0.0);
    let part = if left { Part::LeftEar } else { Part::RightEar };
    let seam = seam_index(&patch.local, Vec2::new(0.0, -1.0));
    let (ids, _, _) = b.extrude(&patch, &pos, &[part; EAR_RINGS.len()], part, &[], seam);
    let last = &ids[ids.len() - 1];
    let mid = |a: f32| last[seam_index(&patch.local, Vec2::new(a, 0.0))];
    let (base_name, tip_name) =
        if left { ("left_ear_base", "left_ear_tip") } else { ("right_ear_base", "right_ear_tip") };
    [
        (base_name, Site::Vertex(ids[0][seam_index(&patch.local, Vec2::new(side, 0.0))])),
        (tip_name, Site::Edge(mid(-1.0), mid(1.0))),
    ]
}

/// First face around the tube of the left eye's 1x1 patch, behind the stop.
const EYE_AROUND: usize = 2;

/// The eyelid's rim: how far in from the patch's boundary towards its centre, and how far out
/// along its normal, reference-head metres.
const EYELID: (f32, f32) = (0.35, 0.003);

/// The eyeball, inside the lid: as [`EYELID`].
const EYEBALL: (f32, f32) = (0.62, 0.002);

/// Insets an eye into its patch (around 2..3 on the left, 13..14 on the right; the band from
/// the brow ring to the stop) twice: a lid rim (head) and the eyeball (eye). Returns its
/// landmark.
pub(super) fn add_eye(b: &mut Builder, body: &Body, d: &Measures, left: bool) -> (&'static str, Site) {
    let a0 = around_start(left, EYE_AROUND, 1);
    let patch = body.patch(b, (ring::HEAD + 3, 1), (a0, 1));
    let (normal, centre) = b.patch_frame(&patch);
    let port: Vec<Vec3> = patch.boundary.iter().map(|&v| b.pos[v as usize]).collect();
    let inset = |(t, out): (f32, f32)| -> Vec<Vec3> {
        port.iter().map(|&p| lerp(p, centre, t) + normal * out * d.sh).collect()
    };
    let part = if left { Part::LeftEye } else { Part::RightEye };
    let (_, cap, _) = b.extrude(&patch, &[inset(EYELID), inset(EYEBALL)], &[Part::Head, part], part, &[], 0);
    (if left { "left_eye" } else { "right_eye" }, Site::Face(cap[0] as u32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::joint_index;

    #[test]
    fn tail_indices_are_the_tail_joints() {
        assert_eq!(joint_index("tailBase"), Some(TAIL_BASE));
        assert_eq!(joint_index("tailEnd"), Some(TAIL_END));
    }
}
