//! The bundled motion clips, authored procedurally on the neutral skeleton (there is no motion
//! capture here): gait cycles, idle standing variations, and the poses DynaDog+T's motion capture
//! lacked (sitting, lying, play bow, head turns). [`write_clips`] regenerates `assets/clips/*.bvh`
//! deterministically; a test checks the committed files match byte for byte.
//!
//! # How a frame is made
//! A frame states the body (pelvis position and orientation, spine, neck, head, tail rotations) and
//! for each leg where its paw goes: the position of the pad joint (`lHand`/`lFoot`...) plus the
//! angles of the metapodial (metacarpus/metatarsus) and digit segments. A two-bone IK places the
//! proximal segments (humerus and radius, or femur and tibia) in the leg's plane; the plane
//! contains the leg's top joint and the pad and is as close to parallel to the body's sagittal
//! plane as that allows. The knee side comes from the rest pose, so joints never flip.
//!
//! # Hinge axes and joint limits
//! Rest joints carry no rotation, so a leg joint's hinge axis is its local +X (the dog's
//! left-right axis when standing). With the right-hand rule a positive angle swings the bone's far
//! end backward. Elbows (`lForearm`) and hocks (`lAnkle`) flex by negative angles and point back;
//! stifles (`lLowerLeg`) and carpi (`lWrist`) flex by positive angles; the stifle points forward.
//! The tests check the interior angle at elbow, stifle and hock stays between 20 and 178 degrees
//! on the rest pose's side (no joint ever bends backwards). The carpus stands about 18 degrees
//! dorsiflexed (past straight, as dogs do); it may flex up to 150 degrees and hyperextend at most
//! 50 (dogs' carpi do hyperextend under load).
//!
//! # Gaits
//! Footfall patterns follow Hildebrand's gait analysis (M. Hildebrand, "Symmetrical gaits of
//! horses", Science 150, 1965; "Analysis of asymmetrical gaits", J. Mammalogy 58, 1977), where a
//! gait is the phase of each foot's touchdown within the stride and the duty factor (fraction of
//! the stride a foot is on the ground):
//! - walk: a lateral-sequence, four-beat gait, footfalls evenly spaced LH, LF, RH, RF (each fore
//!   foot lands a quarter stride after the hind foot of its side), duty factor 0.65 so two or three
//!   feet are always down; stride 1 s.
//! - trot: diagonal pairs (LH with RF, RH with LF) half a stride apart; duty factor 0.45, so a
//!   short suspension between the pairs; stride 0.6 s.
//! - gallop: the dog's rotary gallop, footfalls going round the body: LH, RH, RF, LF (left lead),
//!   duty factor 0.30 and a gathered suspension after the lead fore foot leaves the ground; the
//!   spine flexes in the suspension and extends while the hind feet push; stride 0.4 s.
//!
//! The gaits are treadmill cycles: the pelvis stays over the origin and a stance paw moves
//! backward at the gait's speed (stride travel / stance time), so in the world a stance paw is
//! planted. Every clip loops seamlessly: its length is a whole number of strides or periods.

use std::f32::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use glam::{Mat3, Quat, Vec3};

use crate::error::{Error, Result};
use crate::pose::biovision::clip_to_bvh;
use crate::pose::clip::{Clip, Pose};
use crate::pose::joints::{JOINT_COUNT, neutral_rest_joints, parent};
use crate::pose::kinematics::hip_height;

/// Frame time of every bundled clip (30 fps).
pub const FRAME_TIME: f32 = 1.0 / 30.0;

/// Names of the bundled clips, in the order [`all_clips`] returns them.
pub const CLIP_NAMES: [&str; 15] = [
    "walk",
    "trot",
    "gallop",
    "idle_weight_shift",
    "idle_tail_wag",
    "idle_look_around",
    "sit",
    "lie_sternal",
    "lie_side_left",
    "lie_side_right",
    "play_bow",
    "head_turn_left",
    "head_turn_right",
    "head_up",
    "head_down",
];

/// The clip called `name`, authored on the neutral skeleton, or `None` for an unknown name.
pub fn author(name: &str) -> Option<Clip> {
    Some(match name {
        "walk" => gait(&WALK),
        "trot" => gait(&TROT),
        "gallop" => gait(&GALLOP),
        "idle_weight_shift" => make(name, 120, idle_weight_shift),
        "idle_tail_wag" => make(name, 120, idle_tail_wag),
        "idle_look_around" => make(name, 180, idle_look_around),
        "sit" => make(name, 120, sit),
        "lie_sternal" => make(name, 120, lie_sternal),
        "lie_side_left" => make(name, 120, lie_side_left),
        "lie_side_right" => make("lie_side_left", 120, lie_side_left).mirrored(name),
        "play_bow" => make(name, 120, play_bow),
        "head_turn_left" => make(name, 90, head_turn_left),
        "head_turn_right" => make("head_turn_left", 90, head_turn_left).mirrored(name),
        "head_up" => make(name, 90, head_up),
        "head_down" => make(name, 90, head_down),
        _ => return None,
    })
}

/// All bundled clips.
pub fn all_clips() -> Vec<Clip> {
    CLIP_NAMES.iter().filter_map(|n| author(n)).collect()
}

/// The BVH text of a bundled clip (on the neutral skeleton).
pub fn clip_text(clip: &Clip) -> String {
    clip_to_bvh(clip, &neutral_rest_joints()).to_text()
}

/// Writes every bundled clip to `dir/<name>.bvh` (creating `dir`), returning the paths.
pub fn write_clips(dir: impl AsRef<Path>) -> Result<Vec<PathBuf>> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    let mut paths = Vec::new();
    for clip in all_clips() {
        let path = dir.join(format!("{}.bvh", clip.name));
        std::fs::write(&path, clip_text(&clip)).map_err(|e| Error::file(&path, format!("cannot write: {e}")))?;
        paths.push(path);
    }
    Ok(paths)
}

fn make(name: &str, frames: usize, pose_at: fn(f32, f32) -> Pose) -> Clip {
    let duration = frames as f32 * FRAME_TIME;
    let rest = neutral_rest_joints();
    Clip {
        name: name.to_string(),
        frame_time: FRAME_TIME,
        hip_height: hip_height(&rest),
        frames: (0..frames).map(|f| pose_at(f as f32 * FRAME_TIME, duration)).collect(),
    }
}

// ---------------------------------------------------------------------------------------------
// Rotation helpers, in degrees, named for what they do to the dog.

fn rx(deg: f32) -> Quat {
    Quat::from_rotation_x(deg.to_radians())
}

/// Raises a forward-pointing bone (nose up) by `deg`.
fn pitch_up(deg: f32) -> Quat {
    rx(-deg)
}

/// Turns a forward-pointing bone toward the dog's left (+X) by `deg`.
fn yaw_left(deg: f32) -> Quat {
    Quat::from_rotation_y(deg.to_radians())
}

/// Rolls about the long axis, lifting the left side by `deg`.
fn roll_left_up(deg: f32) -> Quat {
    Quat::from_rotation_z(deg.to_radians())
}

fn smooth(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `sin` of a whole number of cycles over the clip, so the motion loops.
fn wave(t: f32, period: f32, phase: f32) -> f32 {
    (TAU * (t / period - phase)).sin()
}

// Joint indices used below.
const ROOT: usize = 0;
const SPINE: [usize; 2] = [1, 2];
const NECK: [usize; 4] = [15, 16, 17, 18];
const HEAD: usize = 19;
const TAIL: [usize; 7] = [35, 36, 37, 38, 39, 40, 41];
const SCAPULA: [usize; 2] = [3, 9];
/// Legs as [top, middle, lower, pad, toe]: front [lArm, lForearm, lWrist, lHand, lFinger], hind
/// [lLeg, lLowerLeg, lAnkle, lFoot, lToe]; order LF, RF, LH, RH.
const LEGS: [[usize; 5]; 4] = [[4, 5, 6, 7, 8], [10, 11, 12, 13, 14], [25, 26, 27, 28, 29], [30, 31, 32, 33, 34]];
const LF: usize = 0;
const RF: usize = 1;
const LH: usize = 2;
const RH: usize = 3;

/// Builds one pose joint by joint in world space (parents first), then converts to local
/// rotations.
struct Builder {
    rest: [Vec3; JOINT_COUNT],
    g: [Quat; JOINT_COUNT],
    p: [Vec3; JOINT_COUNT],
    done: [bool; JOINT_COUNT],
}

impl Builder {
    fn new(translation: Vec3, pelvis: Quat) -> Self {
        let rest = neutral_rest_joints();
        let mut b = Builder { rest, g: [Quat::IDENTITY; JOINT_COUNT], p: rest, done: [false; JOINT_COUNT] };
        b.g[ROOT] = pelvis.normalize();
        b.p[ROOT] = rest[ROOT] + translation;
        b.done[ROOT] = true;
        b
    }

    /// Where joint `j` is, given its parent's placement.
    fn at(&self, j: usize) -> Vec3 {
        let q = parent(j).unwrap_or(ROOT);
        self.p[q] + self.g[q] * (self.rest[j] - self.rest[q])
    }

    fn global(&mut self, j: usize, g: Quat) {
        self.p[j] = self.at(j);
        self.g[j] = g.normalize();
        self.done[j] = true;
    }

    fn local(&mut self, j: usize, q: Quat) {
        let g = self.g[parent(j).unwrap_or(ROOT)] * q;
        self.global(j, g);
    }

    /// A rest-space point carried rigidly with the pelvis.
    fn body(&self, v: Vec3) -> Vec3 {
        self.p[ROOT] + self.g[ROOT] * (v - self.rest[ROOT])
    }

    /// Spine: `flex` degrees of arching (chest end down, positive) split over the two joints,
    /// `bend_left` degrees of lateral bend.
    fn spine(&mut self, flex: f32, bend_left: f32) {
        for &j in &SPINE {
            self.local(j, yaw_left(0.5 * bend_left) * pitch_up(-0.5 * flex));
        }
    }

    /// Neck and head: the neck raises by `neck_up` and turns by `yaw` (degrees, spread along it),
    /// the head adds `head_up` of its own pitch and `roll` (left ear up).
    fn neck(&mut self, neck_up: f32, yaw: f32, head_up: f32, roll: f32) {
        const PITCH: [f32; 4] = [0.4, 0.25, 0.15, 0.2];
        const YAW: [f32; 5] = [0.15, 0.2, 0.2, 0.2, 0.25];
        for (k, &j) in NECK.iter().enumerate() {
            self.local(j, yaw_left(YAW[k] * yaw) * pitch_up(PITCH[k] * neck_up));
        }
        self.local(HEAD, yaw_left(YAW[4] * yaw) * pitch_up(head_up) * roll_left_up(roll));
    }

    /// Tail: raised by `up` degrees at the base (plus `curl` per joint further on), wagging toward
    /// the dog's left by `wag` degrees as a wave travelling to the tip (`lag` cycles per joint).
    fn tail(&mut self, up: f32, curl: f32, wag: impl Fn(f32) -> f32) {
        for (k, &j) in TAIL.iter().enumerate() {
            let raise = if k == 0 { up } else { curl };
            // +X rotation lifts a backward-pointing bone; -Y swings its tip to the left.
            self.local(j, Quat::from_rotation_y(-wag(k as f32).to_radians() / 3.0) * rx(raise));
        }
    }

    /// Points each tail segment so the tail runs back and down onto the ground and then along it,
    /// swept toward the dog's left by `sweep` degrees.
    fn tail_on_ground(&mut self, sweep: f32) {
        let ground = 0.03;
        let mut heading = 0.0f32;
        for &j in &TAIL {
            let child = j + 1;
            let len = (self.rest[child] - self.rest[j]).length();
            self.p[j] = self.at(j);
            heading += sweep / TAIL.len() as f32;
            let h = heading.to_radians();
            let back = Vec3::new(h.sin(), 0.0, -h.cos());
            let drop = ((self.p[j].y - ground) / len).clamp(0.0, 0.8);
            let dir = (back * (1.0 - drop * drop).sqrt() - Vec3::Y * drop).normalize();
            let parent_g = self.g[parent(j).unwrap_or(ROOT)];
            let now = parent_g * (self.rest[child] - self.rest[j]).normalize();
            self.global(j, Quat::from_rotation_arc(now, dir) * parent_g);
        }
    }

    /// Places leg `leg` (LF, RF, LH, RH) with its pad at `foot.pad`; angles are measured in the
    /// leg's plane from `down` toward the dog's front. `lateral` is the body's left-right axis.
    /// Returns by how much the target was out of reach (metres; 0 when reached).
    fn leg(&mut self, leg: usize, foot: Foot, down: Vec3, lateral: Vec3) -> f32 {
        let [a, b, c, d, e] = LEGS[leg];
        let r = &self.rest;
        let (l1, l2, l3) = ((r[b] - r[a]).length(), (r[c] - r[b]).length(), (r[d] - r[c]).length());
        let bend = rest_bend_sign(r, leg);
        let top = self.at(a);
        let reach = (foot.pad - top).normalize();
        let n = (lateral - lateral.dot(reach) * reach).normalize();
        let dn = (down - down.dot(n) * n).normalize();
        let fw = dn.cross(n);
        let dir = |deg: f32| {
            let a = deg.to_radians();
            dn * a.cos() + fw * a.sin()
        };
        let (u, w) = (dir(foot.meta), dir(foot.digits));
        let target = foot.pad - l3 * u;
        let ac = target - top;
        // The middle joint stays at least 8 degrees short of straight (and 25 from folded flat).
        let span = |deg: f32| (l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * deg.to_radians().cos()).sqrt();
        let dist = ac.length().clamp(span(25.0), span(MAX_HINGE_DEG));
        let miss = ac.length() - dist;
        let e_ac = ac.normalize();
        let cos_a = ((l1 * l1 + dist * dist - l2 * l2) / (2.0 * l1 * dist)).clamp(-1.0, 1.0);
        // The rest skeleton's knee sits a little off the hip-hock line sideways; keep that.
        let (ab, ac_rest) = (r[b] - r[a], r[c] - r[a]);
        let aside = (ab - ab.dot(ac_rest) / ac_rest.length_squared() * ac_rest).x;
        let knee = top + l1 * (Quat::from_axis_angle(n, bend * cos_a.acos()) * e_ac) + aside * n;
        let ankle = top + dist * e_ac;
        let seg = |from: usize, to: usize, now: Vec3| bone_rotation(r[to] - r[from], now, n);
        let (ga, gb, gc, gd) = (seg(a, b, knee - top), seg(b, c, ankle - knee), seg(c, d, u), seg(d, e, w));
        self.global(a, ga);
        self.global(b, gb);
        self.global(c, gc);
        self.global(d, gd);
        self.local(e, Quat::IDENTITY);
        miss
    }

    fn finish(mut self) -> Pose {
        for j in 1..JOINT_COUNT {
            if !self.done[j] {
                self.local(j, Quat::IDENTITY);
            }
        }
        let rotations = std::array::from_fn(|j| match parent(j) {
            Some(q) => (self.g[q].inverse() * self.g[j]).normalize(),
            None => self.g[j],
        });
        Pose { root_translation: self.p[ROOT] - self.rest[ROOT], rotations }
    }
}

/// Largest interior angle the IK gives an elbow or stifle (degrees).
const MAX_HINGE_DEG: f32 = 172.0;

/// Where a paw goes: pad joint position and the metapodial and digit angles (degrees from the
/// reference down direction toward the front, in the leg's plane).
#[derive(Clone, Copy, Debug)]
struct Foot {
    pad: Vec3,
    meta: f32,
    digits: f32,
}

/// The rest pose's foot of leg `leg`.
fn rest_foot(leg: usize) -> Foot {
    let r = neutral_rest_joints();
    let [_, _, c, d, e] = LEGS[leg];
    let angle = |v: Vec3| v.z.atan2(-v.y).to_degrees();
    Foot { pad: r[d], meta: angle(r[d] - r[c]), digits: angle(r[e] - r[d]) }
}

/// +1 or -1: the side the middle joint bends to in the rest pose, as a rotation about +X from the
/// top-to-lower-joint line to the upper bone.
fn rest_bend_sign(r: &[Vec3; JOINT_COUNT], leg: usize) -> f32 {
    let [a, b, c, _, _] = LEGS[leg];
    (r[c] - r[a]).cross(r[b] - r[a]).x.signum()
}

/// The rotation taking a bone from its rest direction (hinge axis +X) to `now` (hinge axis `n`).
fn bone_rotation(rest_dir: Vec3, now: Vec3, n: Vec3) -> Quat {
    let frame = |d: Vec3, h: Vec3| {
        let d = d.normalize();
        let h = (h - h.dot(d) * d).normalize();
        Mat3::from_cols(d, h, d.cross(h))
    };
    Quat::from_mat3(&(frame(now, n) * frame(rest_dir, Vec3::X).transpose()))
}

/// Standing on all four paws at their rest places (the legs follow whatever the body does).
fn stand_legs(b: &mut Builder) {
    for (leg, &s) in [LF, RF].iter().zip(&SCAPULA) {
        b.local(s, Quat::IDENTITY);
        b.leg(*leg, rest_foot(*leg), -Vec3::Y, b.g[SPINE[1]] * Vec3::X);
    }
    for leg in [LH, RH] {
        b.leg(leg, rest_foot(leg), -Vec3::Y, b.g[ROOT] * Vec3::X);
    }
}

/// Breathing: a slow rise of the chest (degrees of spine extension).
fn breath(t: f32) -> f32 {
    0.8 * wave(t, 2.0, 0.0)
}

// ---------------------------------------------------------------------------------------------
// Gaits.

struct GaitSpec {
    name: &'static str,
    /// Seconds per stride.
    period: f32,
    strides: usize,
    /// Touchdown phase of LF, RF, LH, RH.
    touchdown: [f32; 4],
    duty: f32,
    /// Stance travel of a paw (metres); with the stance time it sets the belt speed, the same for
    /// all four feet.
    travel: f32,
    /// Where a fore and a hind paw's stance is centred, ahead of its rest place (metres).
    centre: [f32; 2],
    /// Swing lift of a fore and a hind pad (metres).
    lift: [f32; 2],
    /// Carpal flexion in the fore swing and hock flexion in the hind swing (degrees).
    flex: [f32; 2],
    /// Pelvis height change (metres), vertical bob amplitude, and bobs per stride.
    height: f32,
    bob: f32,
    bobs: f32,
    /// Phase of the highest point of the bob.
    bob_phase: f32,
    /// Lateral sway (metres) and pelvis roll and yaw (degrees), once per stride.
    sway: f32,
    roll: f32,
    yaw: f32,
    /// Body pitch (degrees, nose up at `pitch_phase`), once per stride.
    pitch: f32,
    pitch_phase: f32,
    /// Spine flexion amplitude (degrees, most arched at `flex_phase`).
    spine: f32,
    flex_phase: f32,
    /// Neck raise, head nod amplitude (degrees) and nods per stride.
    neck_up: f32,
    nod: f32,
    nods: f32,
    /// Tail raise and wag amplitude (degrees).
    tail_up: f32,
    wag: f32,
}

const WALK: GaitSpec = GaitSpec {
    name: "walk",
    period: 1.0,
    strides: 3,
    touchdown: [0.25, 0.75, 0.0, 0.5],
    duty: 0.65,
    travel: 0.30,
    centre: [0.02, 0.0],
    lift: [0.05, 0.05],
    flex: [60.0, 10.0],
    height: -0.005,
    bob: 0.008,
    bobs: 2.0,
    bob_phase: 0.2,
    sway: 0.012,
    roll: 2.0,
    yaw: 2.0,
    pitch: 0.0,
    pitch_phase: 0.0,
    spine: 0.0,
    flex_phase: 0.0,
    neck_up: -5.0,
    nod: 3.0,
    nods: 2.0,
    tail_up: 5.0,
    wag: 12.0,
};

const TROT: GaitSpec = GaitSpec {
    name: "trot",
    period: 0.6,
    strides: 5,
    touchdown: [0.5, 0.0, 0.0, 0.5],
    duty: 0.45,
    travel: 0.32,
    centre: [0.03, 0.0],
    lift: [0.08, 0.07],
    flex: [90.0, 15.0],
    height: -0.015,
    bob: 0.012,
    bobs: 2.0,
    bob_phase: 0.47,
    sway: 0.004,
    roll: 2.0,
    yaw: 1.0,
    pitch: 0.0,
    pitch_phase: 0.0,
    spine: 0.0,
    flex_phase: 0.0,
    neck_up: -12.0,
    nod: 1.5,
    nods: 2.0,
    tail_up: 12.0,
    wag: 6.0,
};

const GALLOP: GaitSpec = GaitSpec {
    name: "gallop",
    period: 0.4,
    strides: 8,
    touchdown: [0.48, 0.38, 0.0, 0.10],
    duty: 0.30,
    travel: 0.34,
    centre: [0.06, 0.04],
    lift: [0.12, 0.10],
    flex: [120.0, 25.0],
    height: -0.02,
    bob: 0.025,
    bobs: 1.0,
    bob_phase: 0.9,
    sway: 0.0,
    roll: 2.0,
    yaw: 0.0,
    pitch: 7.0,
    pitch_phase: 0.1,
    spine: 8.0,
    flex_phase: 0.55,
    neck_up: -20.0,
    nod: 6.0,
    nods: 1.0,
    tail_up: 25.0,
    wag: 4.0,
};

/// Static spine flexion in the gaits (degrees).
const GAIT_ARCH: f32 = 3.0;

/// How much of the fore leg's swing angle the scapula takes.
const SCAPULA_GAIN: f32 = 0.8;

fn gait(spec: &GaitSpec) -> Clip {
    let frames = (spec.period * spec.strides as f32 / FRAME_TIME).round() as usize;
    let rest = neutral_rest_joints();
    Clip {
        name: spec.name.to_string(),
        frame_time: FRAME_TIME,
        hip_height: hip_height(&rest),
        frames: (0..frames).map(|f| gait_pose(spec, (f as f32 * FRAME_TIME / spec.period).fract())).collect(),
    }
}

/// The pose at stride phase `phase` in [0, 1).
fn gait_pose(s: &GaitSpec, phase: f32) -> Pose {
    gait_pose_and_miss(s, phase).0
}

/// [`gait_pose`] and how far out of reach a stance paw's target was (metres). Swing paws may fall
/// a little short of their path in the air when the carpus folds.
fn gait_pose_and_miss(s: &GaitSpec, phase: f32) -> (Pose, f32) {
    let cyc = |k: f32, p0: f32| (TAU * (k * phase - p0)).cos();
    let translation =
        Vec3::new(s.sway * (TAU * phase).sin(), s.height + s.bob * cyc(s.bobs, s.bobs * s.bob_phase), 0.0);
    let pelvis = yaw_left(s.yaw * (TAU * phase).sin())
        * pitch_up(s.pitch * cyc(1.0, s.pitch_phase))
        * roll_left_up(s.roll * (TAU * phase).cos());
    let mut b = Builder::new(translation, pelvis);
    let mut miss = 0.0f32;
    // A slight arch lowers the chest so the nearly straight fore legs can reach their strides.
    b.spine(GAIT_ARCH + s.spine * cyc(1.0, s.flex_phase), -s.yaw * (TAU * phase).sin());
    b.neck(s.neck_up + s.nod * cyc(s.nods, 0.0), 0.0, -0.5 * s.neck_up, 0.0);
    b.tail(s.tail_up, -4.0, |k| s.wag * (TAU * (phase - 0.06 * k)).sin());
    for leg in 0..4 {
        let hind = leg >= LH;
        let h = usize::from(hind);
        let rest = rest_foot(leg);
        let top = if hind { b.at(LEGS[leg][0]) } else { b.at(SCAPULA[leg]) };
        let centre = rest.pad.z + s.centre[h];
        let travel = s.travel;
        // Metapodials lean with the leg (rest angle at the stance centre).
        let gain = if hind { 0.8 } else { 0.6 };
        let lean = |z: f32| {
            rest.meta + gain * (z - top.z).atan2(top.y - rest.pad.y).to_degrees()
                - gain * (centre - top.z).atan2(top.y - rest.pad.y).to_degrees()
        };
        let (z_td, z_lo) = (centre + 0.5 * travel, centre - 0.5 * travel);
        let p = (phase - s.touchdown[leg]).rem_euclid(1.0);
        let stance = p < s.duty;
        let foot = if stance {
            let z = z_td - travel * p / s.duty;
            Foot { pad: Vec3::new(rest.pad.x, rest.pad.y, z), meta: lean(z), digits: rest.digits }
        } else {
            let u = (p - s.duty) / (1.0 - s.duty);
            // Hermite curve from lift-off to touchdown, leaving and arriving at half the belt speed.
            let v = -0.5 * travel / s.duty * (1.0 - s.duty);
            let (h00, h10, h01, h11) = (
                2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                u.powi(3) - 2.0 * u * u + u,
                -2.0 * u.powi(3) + 3.0 * u * u,
                u.powi(3) - u * u,
            );
            let z = h00 * z_lo + h10 * v + h01 * z_td + h11 * v;
            let bump = (PI * u).sin();
            let y = rest.pad.y + s.lift[h] * bump;
            let flex = if hind { s.flex[1] } else { -s.flex[0] };
            let meta = lean(z_lo) + (lean(z_td) - lean(z_lo)) * smooth(u) + flex * bump;
            // Toes droop while the paw is in the air, level again near the ground.
            let digits = meta + (rest.digits - rest.meta) - 25.0 * bump;
            Foot { pad: Vec3::new(rest.pad.x, y, z), meta, digits }
        };
        let short = if hind {
            b.leg(leg, foot, -Vec3::Y, b.g[ROOT] * Vec3::X)
        } else {
            // The scapula swings with the leg (about its top), lengthening the reach.
            let angle = (foot.pad.z - top.z).atan2(top.y - foot.pad.y).to_degrees()
                - (centre - top.z).atan2(top.y - rest.pad.y).to_degrees();
            b.local(SCAPULA[leg], rx(-SCAPULA_GAIN * angle));
            b.leg(leg, foot, -Vec3::Y, b.g[SPINE[1]] * Vec3::X)
        };
        if stance {
            miss = miss.max(short);
        }
    }
    (b.finish(), miss)
}

// ---------------------------------------------------------------------------------------------
// Idle standing.

fn idle_weight_shift(t: f32, d: f32) -> Pose {
    let shift =
        Vec3::new(0.02 * wave(t, d, 0.0), -0.004 + 0.003 * wave(t, d / 2.0, 0.25), 0.015 * wave(t, d / 2.0, 0.0));
    let mut b = Builder::new(shift, roll_left_up(-1.5 * wave(t, d, 0.0)) * yaw_left(1.0 * wave(t, d, 0.1)));
    b.spine(-breath(t), 1.0 * wave(t, d, 0.0));
    b.neck(3.0 * wave(t, d, 0.3), 8.0 * wave(t, d, 0.6), 0.0, 2.0 * wave(t, d, 0.2));
    b.tail(0.0, -3.0, |k| 8.0 * wave(t, d / 2.0, 0.05 * k));
    stand_legs(&mut b);
    b.finish()
}

fn idle_tail_wag(t: f32, d: f32) -> Pose {
    // 2.5 wags a second; the rump swings against the tail.
    let wag = |k: f32| 40.0 * wave(t, 0.4, 0.08 * k);
    let mut b = Builder::new(Vec3::new(0.0, 0.0, 0.0), yaw_left(3.0 * wave(t, 0.4, 0.5)));
    b.spine(-0.5 * breath(t), -3.0 * wave(t, 0.4, 0.5));
    b.neck(5.0 + 2.0 * wave(t, d, 0.0), 6.0 * wave(t, d, 0.25), 3.0, 0.0);
    b.tail(25.0, 4.0, wag);
    stand_legs(&mut b);
    b.finish()
}

fn idle_look_around(t: f32, d: f32) -> Pose {
    // Three incommensurate-looking waves that all close over the clip: left, right, up and down.
    let yaw = 45.0 * wave(t, d, 0.0) + 12.0 * wave(t, d / 3.0, 0.1);
    let up = 10.0 * wave(t, d / 2.0, 0.3) + 5.0 * wave(t, d / 5.0, 0.0);
    let mut b = Builder::new(Vec3::new(0.0, 0.0, 0.0), yaw_left(0.1 * yaw));
    b.spine(-breath(t), 0.15 * yaw);
    b.neck(up, 0.8 * yaw, 0.3 * up, -0.1 * yaw);
    b.tail(0.0, -3.0, |k| 6.0 * wave(t, d / 3.0, 0.05 * k));
    stand_legs(&mut b);
    b.finish()
}

fn head_turn(t: f32, d: f32, yaw: f32, up: f32) -> Pose {
    // Out and back once, easing at both ends, held briefly at the extreme.
    let s = smooth(1.3 * (0.5 - 0.5 * (TAU * t / d).cos()));
    let mut b = Builder::new(Vec3::ZERO, yaw_left(0.08 * yaw * s));
    b.spine(-breath(t), 0.15 * yaw * s);
    b.neck(up * s, 0.85 * yaw * s, 0.35 * up * s, -0.15 * yaw * s);
    b.tail(0.0, -3.0, |k| 5.0 * wave(t, d, 0.05 * k));
    stand_legs(&mut b);
    b.finish()
}

fn head_turn_left(t: f32, d: f32) -> Pose {
    head_turn(t, d, 80.0, 0.0)
}

fn head_up(t: f32, d: f32) -> Pose {
    head_turn(t, d, 0.0, 35.0)
}

fn head_down(t: f32, d: f32) -> Pose {
    head_turn(t, d, 0.0, -60.0)
}

// ---------------------------------------------------------------------------------------------
// Sitting and lying.

fn sit(t: f32, d: f32) -> Pose {
    let pitch = 50.0;
    let mut b = Builder::new(Vec3::new(0.0, -0.36, 0.08), pitch_up(pitch));
    b.spine(-breath(t) - 4.0, 0.0);
    // The neck comes forward again so the head is level, looking about.
    b.neck(-0.8 * pitch, 10.0 * wave(t, d, 0.0), -0.3 * pitch + 3.0 * wave(t, d / 2.0, 0.0), 0.0);
    b.tail_on_ground(25.0 + 8.0 * wave(t, d, 0.0));
    let chest_x = b.g[SPINE[1]] * Vec3::X;
    for (leg, &s) in [LF, RF].iter().zip(&SCAPULA) {
        b.local(s, rx(pitch - 15.0));
        let rest = rest_foot(*leg);
        let foot = Foot { pad: Vec3::new(rest.pad.x, rest.pad.y, 0.19), meta: rest.meta, digits: rest.digits };
        b.leg(*leg, foot, -Vec3::Y, chest_x);
    }
    for (leg, x) in [(LH, 0.10), (RH, -0.10)] {
        let foot = Foot { pad: Vec3::new(x, 0.035, -0.05), meta: 80.0, digits: 75.0 };
        b.leg(leg, foot, -Vec3::Y, b.g[ROOT] * Vec3::X);
    }
    b.finish()
}

fn lie_sternal(t: f32, d: f32) -> Pose {
    let pitch = 10.0;
    let mut b = Builder::new(Vec3::new(0.0, -0.33, 0.0), pitch_up(pitch));
    b.spine(-breath(t), 0.0);
    b.neck(5.0 + 3.0 * wave(t, d, 0.2), 15.0 * wave(t, d, 0.0), -15.0, 0.0);
    b.tail_on_ground(35.0);
    let chest_x = b.g[SPINE[1]] * Vec3::X;
    for (leg, s, x) in [(LF, SCAPULA[0], 0.08), (RF, SCAPULA[1], -0.08)] {
        b.local(s, rx(-35.0));
        let foot = Foot { pad: Vec3::new(x, 0.035, 0.47), meta: 85.0, digits: 80.0 };
        b.leg(leg, foot, -Vec3::Y, chest_x);
    }
    for (leg, x) in [(LH, 0.14), (RH, -0.14)] {
        let foot = Foot { pad: Vec3::new(x, 0.035, -0.22), meta: 65.0, digits: 75.0 };
        b.leg(leg, foot, -Vec3::Y, b.g[ROOT] * Vec3::X);
    }
    b.finish()
}

fn lie_side_left(t: f32, d: f32) -> Pose {
    // Lateral recumbency on the left side: the body rolls 90 degrees, legs relaxed and slightly
    // flexed, the lower (left) legs on the ground, the upper ones resting on them.
    let mut b = Builder::new(Vec3::new(0.0, -0.38, 0.0), roll_left_up(-90.0) * pitch_up(2.0));
    b.spine(-1.5 * breath(t) + 3.0, 0.0);
    // The head lies on its left cheek, nose slightly down, lifting a little now and then.
    b.neck(-25.0, 0.0, -10.0 + 2.0 * wave(t, d, 0.0), 0.0);
    b.tail(-5.0, -2.0, |k| 6.0 + 4.0 * wave(t, d, 0.05 * k) + 2.0 * k);
    let down = b.g[ROOT] * -Vec3::Y;
    let lateral = b.g[ROOT] * Vec3::X;
    let chest_x = b.g[SPINE[1]] * Vec3::X;
    for (leg, s, x) in [(LF, SCAPULA[0], 0.10), (RF, SCAPULA[1], 0.0)] {
        b.local(s, rx(-10.0));
        let pad = b.body(Vec3::new(x, 0.11, 0.38));
        b.leg(leg, Foot { pad, meta: 35.0, digits: 70.0 }, down, chest_x);
    }
    for (leg, x) in [(LH, 0.10), (RH, 0.0)] {
        let pad = b.body(Vec3::new(x, 0.12, -0.48));
        b.leg(leg, Foot { pad, meta: -10.0, digits: 45.0 }, down, lateral);
    }
    b.finish()
}

fn play_bow(t: f32, d: f32) -> Pose {
    let pitch = 38.0;
    let bounce = 0.01 * wave(t, d / 4.0, 0.0);
    let mut b = Builder::new(Vec3::new(0.0, 0.01 + bounce, -0.02), pitch_up(-pitch));
    b.spine(-4.0, 0.0);
    b.neck(pitch + 15.0, 10.0 * wave(t, d / 2.0, 0.0), 0.0, 0.0);
    b.tail(45.0, 3.0, |k| 30.0 * wave(t, d / 12.0, 0.08 * k));
    let chest_x = b.g[SPINE[1]] * Vec3::X;
    for (leg, s, x) in [(LF, SCAPULA[0], 0.08), (RF, SCAPULA[1], -0.08)] {
        b.local(s, rx(-30.0));
        let foot = Foot { pad: Vec3::new(x, 0.035, 0.33), meta: 85.0, digits: 80.0 };
        b.leg(leg, foot, -Vec3::Y, chest_x);
    }
    for leg in [LH, RH] {
        b.leg(leg, rest_foot(leg), -Vec3::Y, b.g[ROOT] * Vec3::X);
    }
    b.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::Skeleton;
    use glam::Affine3A;

    #[test]
    fn the_rest_feet_reproduce_the_rest_pose() {
        let mut b = Builder::new(Vec3::ZERO, Quat::IDENTITY);
        stand_legs(&mut b);
        let pose = b.finish();
        let p = Skeleton::neutral().joint_positions(&pose, Affine3A::IDENTITY);
        let rest = neutral_rest_joints();
        for leg in LEGS {
            for j in leg {
                // Within the rest skeleton's own departure from planar legs (a few mm).
                assert!((p[j] - rest[j]).length() < 0.006, "joint {j} at {} instead of {}", p[j], rest[j]);
            }
        }
    }

    #[test]
    // Joints index several parallel arrays.
    #[allow(clippy::needless_range_loop)]
    fn gait_paws_reach_their_targets_and_stance_paws_are_planted() {
        for spec in [&WALK, &TROT, &GALLOP] {
            let n = (spec.period / FRAME_TIME).round() as usize;
            let sk = Skeleton::neutral();
            let mut worst = 0.0f32;
            let mut frames = Vec::new();
            for f in 0..n {
                let (pose, miss) = gait_pose_and_miss(spec, f as f32 / n as f32);
                worst = worst.max(miss);
                frames.push(sk.joint_positions(&pose, Affine3A::IDENTITY));
            }
            assert!(worst < 0.004, "{}: a paw misses its target by {worst} m", spec.name);
            // In stance a pad stays at its rest height and moves back at the belt speed.
            let speed = spec.travel / (spec.duty * spec.period);
            for leg in 0..4 {
                let pad = LEGS[leg][3];
                let rest_y = rest_foot(leg).pad.y;
                let mut stance = 0;
                for f in 0..n {
                    let (a, b) = (frames[f][pad], frames[(f + 1) % n][pad]);
                    let phase = (f as f32 / n as f32 - spec.touchdown[leg]).rem_euclid(1.0);
                    let next = phase + 1.0 / n as f32;
                    if next < spec.duty {
                        stance += 1;
                        assert!((a.y - rest_y).abs() < 0.004, "{} leg {leg} frame {f}: pad at {}", spec.name, a.y);
                        let v = (a.z - b.z) / FRAME_TIME;
                        assert!((v - speed).abs() < 0.05 * speed, "{} leg {leg} frame {f}: {v} m/s", spec.name);
                        assert!((a.x - b.x).abs() < 1e-4, "{} leg {leg} slides sideways", spec.name);
                    }
                }
                assert!(stance >= 2, "{} leg {leg}", spec.name);
            }
        }
    }
}
