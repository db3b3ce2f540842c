//! BVH (Biovision hierarchy) motion files: a reader for any joint hierarchy, conversion to and
//! from our 43-joint [`Clip`], and a writer.
//!
//! # Reading
//! `HIERARCHY` with one `ROOT`, nested `JOINT`s and `End Site`s, `OFFSET`, `CHANNELS` (3 or 6 per
//! joint: a full rotation triple and optionally a full position triple, in any order), then
//! `MOTION`, `Frames:`, `Frame Time:` and one line of channel values per frame. Rotation channels
//! compose in the order listed: `Zrotation Xrotation Yrotation` is `Rz * Rx * Ry` (degrees). A
//! joint's local translation is its `OFFSET` plus its position channels. Anything else (a
//! truncated file, a bad or non-finite number, an unknown keyword, a wrong channel count) is an
//! error naming the file and line.
//!
//! # Mapping onto our skeleton
//! Joints are matched by name to [`JOINT_NAMES`]; each of the 43 must be present and hang from
//! its parent's match (other joints in between or around are allowed, and End Sites are ignored).
//! The rest pose is either the zero-channel pose ([`RestSource::Offsets`], as our writer makes) or
//! the first frame ([`RestSource::FirstFrame`], as in RGBD-Dog's `skeleton.bvh`, whose first frame
//! is the neutral pose). A file joint's world rotation `A_j` becomes our rest-relative world
//! rotation `G_j = C A_j A_j(rest)^-1 C^-1` (C: the optional heading alignment) and our local
//! rotation `G_parent^-1 G_j`; the root translation is the root's displacement from its rest
//! position, scaled to metres. Motion of position channels on other joints is dropped: bone
//! lengths are the dog's own.
//!
//! # Writing
//! Our skeleton with the given rest offsets; the root has `Xposition Yposition Zposition
//! Zrotation Xrotation Yrotation`, every other joint `Zrotation Xrotation Yrotation`. The root's
//! `OFFSET` is its rest position and its position channels are the clip's root translation, so
//! root position = OFFSET + channels as in the reader. Values are printed with six decimals
//! (micrometres, micro-degrees), which makes the output the same on every platform.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{EulerRot, Quat, Vec3};

use crate::error::{Error, Result};
use crate::pose::clip::{Clip, Pose};
use crate::pose::joints::{JOINT_COUNT, JOINT_NAMES, JOINT_PARENTS, parent};
use crate::pose::kinematics::hip_height;

/// One channel of a BVH joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Translation along X.
    Xposition,
    /// Translation along Y.
    Yposition,
    /// Translation along Z.
    Zposition,
    /// Rotation about X, degrees.
    Xrotation,
    /// Rotation about Y, degrees.
    Yrotation,
    /// Rotation about Z, degrees.
    Zrotation,
}

impl Channel {
    fn parse(s: &str) -> Option<Channel> {
        Some(match s {
            "Xposition" => Channel::Xposition,
            "Yposition" => Channel::Yposition,
            "Zposition" => Channel::Zposition,
            "Xrotation" => Channel::Xrotation,
            "Yrotation" => Channel::Yrotation,
            "Zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    fn is_rotation(self) -> bool {
        matches!(self, Channel::Xrotation | Channel::Yrotation | Channel::Zrotation)
    }

    fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }
}

/// One joint of a BVH hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    /// Joint name.
    pub name: String,
    /// Index of the parent joint (`None` for the root).
    pub parent: Option<usize>,
    /// Offset from the parent joint in the parent's frame (file units).
    pub offset: Vec3,
    /// Channels in the order their values appear in a frame.
    pub channels: Vec<Channel>,
    /// Offsets of the joint's End Sites (kept for writing, unused otherwise).
    pub end_sites: Vec<Vec3>,
    /// Line of the joint's declaration (for error messages); 0 if made in code.
    pub line: u32,
}

/// A parsed BVH file: joints in depth-first order (parents before children, as written) and the
/// channel values of every frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// The file the data came from (used in error messages).
    pub file: PathBuf,
    /// The hierarchy, depth-first.
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame.
    pub frame_time: f32,
    /// Per frame, the values of all channels of all joints in joint order.
    pub frames: Vec<Vec<f32>>,
}

/// Which pose of a BVH file is the rest (neutral standing) pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RestSource {
    /// All channels zero: the offsets alone (files written by [`write_clip`]).
    Offsets,
    /// The first frame (RGBD-Dog's `skeleton.bvh`).
    FirstFrame,
}

/// How to turn a BVH file into a [`Clip`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// Where the rest pose comes from.
    pub rest: RestSource,
    /// Metres per file unit; `None` guesses from the hip height: above 300 units the file is
    /// taken to be in millimetres, above 3 in centimetres, else in metres.
    pub scale: Option<f32>,
    /// Turn the capture about +Y so the dog faces +Z (pelvis to withers, in the rest pose) and move
    /// it so the rest paws are centred on the origin; for motion capture in an arbitrary room frame.
    pub normalize_placement: bool,
}

impl ImportOptions {
    /// For files written by this crate: offsets are the rest pose, metres, no re-placement.
    pub fn dynadog() -> Self {
        Self { rest: RestSource::Offsets, scale: Some(1.0), normalize_placement: false }
    }

    /// For RGBD-Dog motion capture: first frame is the rest pose, units guessed, dog re-placed.
    pub fn rgbd_dog() -> Self {
        Self { rest: RestSource::FirstFrame, scale: None, normalize_placement: true }
    }
}

/// A clip read from BVH, with the rest skeleton of the file (in our frame, metres).
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedClip {
    /// The motion.
    pub clip: Clip,
    /// Rest joint positions of the captured skeleton.
    pub rest: [Vec3; JOINT_COUNT],
}

impl Bvh {
    /// Reads and parses `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<Bvh> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
        Bvh::parse(&text, path)
    }

    /// Parses BVH text; `file` names it in errors.
    pub fn parse(text: &str, file: impl AsRef<Path>) -> Result<Bvh> {
        Parser::new(text, file.as_ref()).parse()
    }

    /// Number of channels per frame.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Index of the joint called `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// BVH text of this hierarchy and motion (tab-indented, six decimals).
    pub fn to_text(&self) -> String {
        let mut out = String::from("HIERARCHY\n");
        let mut children = vec![Vec::new(); self.joints.len()];
        let mut roots = Vec::new();
        for (i, j) in self.joints.iter().enumerate() {
            match j.parent {
                Some(p) if p < self.joints.len() => children[p].push(i),
                _ => roots.push(i),
            }
        }
        // Motion values follow the depth-first order in which the hierarchy is written.
        let mut order = Vec::new();
        for &r in roots.iter().take(1) {
            self.write_joint(&mut out, r, 0, &children, &mut order);
        }
        let starts: Vec<usize> = self
            .joints
            .iter()
            .scan(0, |acc, j| {
                let s = *acc;
                *acc += j.channels.len();
                Some(s)
            })
            .collect();
        let _ = write!(out, "MOTION\nFrames: {}\nFrame Time: {}\n", self.frames.len(), self.frame_time);
        for frame in &self.frames {
            let mut first = true;
            for &j in &order {
                for k in 0..self.joints[j].channels.len() {
                    if !first {
                        out.push(' ');
                    }
                    first = false;
                    out.push_str(&fmt6(frame.get(starts[j] + k).copied().unwrap_or(0.0)));
                }
            }
            out.push('\n');
        }
        out
    }

    fn write_joint(&self, out: &mut String, j: usize, depth: usize, children: &[Vec<usize>], order: &mut Vec<usize>) {
        let joint = &self.joints[j];
        let tab = "\t".repeat(depth);
        let kind = if depth == 0 { "ROOT" } else { "JOINT" };
        let _ = writeln!(out, "{tab}{kind} {}\n{tab}{{", joint.name);
        let _ = writeln!(out, "{tab}\tOFFSET {}", fmt_vec(joint.offset));
        let names: Vec<&str> = joint.channels.iter().map(|c| c.name()).collect();
        let _ = writeln!(out, "{tab}\tCHANNELS {} {}", names.len(), names.join(" "));
        order.push(j);
        for &c in &children[j] {
            self.write_joint(out, c, depth + 1, children, order);
        }
        for &e in &joint.end_sites {
            let _ = writeln!(out, "{tab}\tEnd Site\n{tab}\t{{\n{tab}\t\tOFFSET {}\n{tab}\t}}", fmt_vec(e));
        }
        let _ = writeln!(out, "{tab}}}");
    }

    /// Local rotation and translation of every joint in frame `values` (all zero when `None`).
    fn locals(&self, values: Option<&[f32]>) -> Vec<(Quat, Vec3)> {
        let mut k = 0;
        self.joints
            .iter()
            .map(|j| {
                let mut q = Quat::IDENTITY;
                let mut t = j.offset;
                for &c in &j.channels {
                    let v = values.map_or(0.0, |vals| vals[k]);
                    k += 1;
                    if c.is_rotation() {
                        let a = v.to_radians();
                        q *= match c.axis() {
                            0 => Quat::from_rotation_x(a),
                            1 => Quat::from_rotation_y(a),
                            _ => Quat::from_rotation_z(a),
                        };
                    } else {
                        t[c.axis()] += v;
                    }
                }
                (q, t)
            })
            .collect()
    }

    /// World rotations and positions of every joint (file frame and units).
    fn world(&self, values: Option<&[f32]>) -> Vec<(Quat, Vec3)> {
        let locals = self.locals(values);
        let mut world: Vec<(Quat, Vec3)> = Vec::with_capacity(locals.len());
        for (i, &(q, t)) in locals.iter().enumerate() {
            let w = match self.joints[i].parent {
                Some(p) => {
                    let (pq, pt) = world[p];
                    ((pq * q).normalize(), pt + pq * t)
                }
                None => (q, t),
            };
            world.push(w);
        }
        world
    }

    /// Converts the motion onto our 43-joint skeleton (see the module documentation).
    pub fn to_clip(&self, name: impl Into<String>, options: &ImportOptions) -> Result<ImportedClip> {
        let map = self.map_joints()?;
        let rest_values = match options.rest {
            RestSource::Offsets => None,
            RestSource::FirstFrame => Some(self.frames[0].as_slice()),
        };
        let rest_world = self.world(rest_values);
        let mut rest: [Vec3; JOINT_COUNT] = std::array::from_fn(|j| rest_world[map[j]].1);
        let scale = match options.scale {
            Some(s) if s.is_finite() && s > 0.0 => s,
            Some(s) => return Err(Error::file(&self.file, format!("bad scale {s}"))),
            None => match hip_height(&rest) {
                h if h > 300.0 => 0.001,
                h if h > 3.0 => 0.01,
                _ => 1.0,
            },
        };
        let (align, shift) =
            if options.normalize_placement { self.placement(&rest) } else { (Quat::IDENTITY, Vec3::ZERO) };
        for p in rest.iter_mut() {
            *p = scale * (align * *p - shift);
        }
        let hh = hip_height(&rest);
        if hh.is_nan() || hh <= 0.0 {
            return Err(Error::file(&self.file, format!("the rest pose's hips are not above its paws ({hh})")));
        }
        let rest_rot_inv: Vec<Quat> = rest_world.iter().map(|w| w.0.inverse()).collect();
        let root_rest = rest_world[map[0]].1;
        let mut frames = Vec::with_capacity(self.frames.len());
        for values in &self.frames {
            let world = self.world(Some(values));
            let g: [Quat; JOINT_COUNT] =
                std::array::from_fn(|j| (align * world[map[j]].0 * rest_rot_inv[map[j]] * align.inverse()).normalize());
            let rotations = std::array::from_fn(|j| match parent(j) {
                Some(p) => (g[p].inverse() * g[j]).normalize(),
                None => g[j],
            });
            let root_translation = scale * (align * (world[map[0]].1 - root_rest));
            frames.push(Pose { root_translation, rotations });
        }
        let clip = Clip { name: name.into(), frame_time: self.frame_time, hip_height: hh, frames };
        Ok(ImportedClip { clip, rest })
    }

    /// For each of our joints, the index of the file joint of that name; checks the topology.
    fn map_joints(&self) -> Result<[usize; JOINT_COUNT]> {
        let mut map = [0usize; JOINT_COUNT];
        for (j, name) in JOINT_NAMES.iter().enumerate() {
            map[j] = self.joint(name).ok_or_else(|| {
                Error::file(&self.file, format!("joint `{name}` of the 43-joint dog skeleton is missing"))
            })?;
        }
        let ours: Vec<Option<usize>> =
            (0..self.joints.len()).map(|i| JOINT_NAMES.iter().position(|n| *n == self.joints[i].name)).collect();
        for j in 1..JOINT_COUNT {
            // Nearest ancestor in the file that is one of our joints.
            let mut a = self.joints[map[j]].parent;
            while let Some(i) = a {
                if ours[i].is_some() {
                    break;
                }
                a = self.joints[i].parent;
            }
            let expect = JOINT_NAMES[JOINT_PARENTS[j] as usize];
            let found = a.map_or("nothing", |i| self.joints[i].name.as_str());
            if a.and_then(|i| ours[i]) != parent(j) {
                let line = self.joints[map[j]].line;
                return Err(Error::line(
                    &self.file,
                    line,
                    format!("joint `{}` hangs from `{found}`, expected `{expect}`", JOINT_NAMES[j]),
                ));
            }
        }
        Ok(map)
    }

    /// Heading alignment and centring of the rest pose (file units).
    fn placement(&self, rest: &[Vec3; JOINT_COUNT]) -> (Quat, Vec3) {
        let forward = rest[2] - rest[0];
        let flat = Vec3::new(forward.x, 0.0, forward.z);
        let align = if flat.length() > 1e-6 { Quat::from_rotation_y(-flat.x.atan2(flat.z)) } else { Quat::IDENTITY };
        let pads = [7, 13, 28, 33].map(|j| align * rest[j]);
        let centre = pads.iter().copied().sum::<Vec3>() / 4.0;
        (align, Vec3::new(centre.x, 0.0, centre.z))
    }
}

/// Reads a BVH file as a clip named after the file stem.
pub fn read_clip(path: impl AsRef<Path>, options: &ImportOptions) -> Result<ImportedClip> {
    let path = path.as_ref();
    let bvh = Bvh::read(path)?;
    let name = path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    bvh.to_clip(name, options)
}

/// The BVH hierarchy and motion of `clip` on our skeleton with rest positions `rest`.
pub fn clip_to_bvh(clip: &Clip, rest: &[Vec3; JOINT_COUNT]) -> Bvh {
    use Channel::*;
    let mut has_child = [false; JOINT_COUNT];
    for j in 1..JOINT_COUNT {
        has_child[JOINT_PARENTS[j] as usize] = true;
    }
    let joints = (0..JOINT_COUNT)
        .map(|j| {
            let (offset, channels) = match parent(j) {
                Some(p) => (rest[j] - rest[p], vec![Zrotation, Xrotation, Yrotation]),
                None => (rest[j], vec![Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation]),
            };
            // A leaf gets an End Site a quarter of its bone further on, so viewers draw the bone.
            let end_sites = if has_child[j] { Vec::new() } else { vec![0.25 * offset] };
            BvhJoint { name: JOINT_NAMES[j].to_string(), parent: parent(j), offset, channels, end_sites, line: 0 }
        })
        .collect();
    let frames = clip
        .frames
        .iter()
        .map(|pose| {
            let mut v = Vec::with_capacity(3 + 3 * JOINT_COUNT);
            v.extend_from_slice(&pose.root_translation.to_array());
            for q in &pose.rotations {
                let (z, x, y) = q.normalize().to_euler(EulerRot::ZXY);
                v.extend_from_slice(&[z.to_degrees(), x.to_degrees(), y.to_degrees()]);
            }
            v
        })
        .collect();
    Bvh { file: PathBuf::from(format!("{}.bvh", clip.name)), joints, frame_time: clip.frame_time, frames }
}

/// Writes `clip` (on a skeleton with rest positions `rest`) as BVH to `path`.
pub fn write_clip(path: impl AsRef<Path>, clip: &Clip, rest: &[Vec3; JOINT_COUNT]) -> Result<()> {
    let path = path.as_ref();
    std::fs::write(path, clip_to_bvh(clip, rest).to_text()).map_err(|e| Error::file(path, format!("cannot write: {e}")))
}

/// Six decimals, without a minus sign on zero.
fn fmt6(x: f32) -> String {
    let s = format!("{x:.6}");
    if s.strip_prefix('-').is_some_and(|r| r.bytes().all(|b| b == b'0' || b == b'.')) { s[1..].to_string() } else { s }
}

fn fmt_vec(v: Vec3) -> String {
    format!("{} {} {}", fmt6(v.x), fmt6(v.y), fmt6(v.z))
}

/// Recursive-descent reader over whitespace-separated tokens that remember their line.
struct Parser<'a> {
    file: &'a Path,
    lines: Vec<&'a str>,
    tokens: Vec<(&'a str, u32)>,
    pos: usize,
    motion_line: Option<usize>,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, file: &'a Path) -> Self {
        let lines: Vec<&str> = text.lines().collect();
        let mut tokens = Vec::new();
        let mut motion_line = None;
        for (i, line) in lines.iter().enumerate() {
            if line.split_whitespace().next() == Some("MOTION") {
                motion_line = Some(i);
                break;
            }
            tokens.extend(line.split_whitespace().map(|t| (t, i as u32 + 1)));
        }
        Self { file, lines, tokens, pos: 0, motion_line }
    }

    fn last_line(&self) -> u32 {
        self.lines.len().max(1) as u32
    }

    fn err(&self, line: u32, msg: impl Into<String>) -> Error {
        Error::line(self.file, line, msg)
    }

    fn next(&mut self, expected: &str) -> Result<(&'a str, u32)> {
        let t = self.tokens.get(self.pos).copied().ok_or_else(|| {
            let line = self.motion_line.map_or(self.last_line(), |m| m as u32 + 1);
            self.err(line, format!("unexpected end of the hierarchy, expected {expected}"))
        })?;
        self.pos += 1;
        Ok(t)
    }

    fn expect(&mut self, word: &str) -> Result<u32> {
        let (t, line) = self.next(&format!("`{word}`"))?;
        if t == word { Ok(line) } else { Err(self.err(line, format!("expected `{word}`, found `{t}`"))) }
    }

    fn number(&mut self, what: &str) -> Result<f32> {
        let (t, line) = self.next(what)?;
        parse_f32(t).map_err(|m| self.err(line, m))
    }

    fn vec3(&mut self) -> Result<Vec3> {
        Ok(Vec3::new(self.number("an OFFSET value")?, self.number("an OFFSET value")?, self.number("an OFFSET value")?))
    }

    fn parse(mut self) -> Result<Bvh> {
        self.expect("HIERARCHY")?;
        self.expect("ROOT")?;
        let mut joints = Vec::new();
        self.joint(None, &mut joints)?;
        if let Some(&(t, line)) = self.tokens.get(self.pos) {
            return Err(match t {
                "ROOT" => self.err(line, "a second ROOT is not supported"),
                _ => self.err(line, format!("unknown keyword `{t}` after the hierarchy")),
            });
        }
        let (frame_time, frames) = self.motion(joints.iter().map(|j: &BvhJoint| j.channels.len()).sum())?;
        Ok(Bvh { file: self.file.to_path_buf(), joints, frame_time, frames })
    }

    fn joint(&mut self, parent: Option<usize>, joints: &mut Vec<BvhJoint>) -> Result<()> {
        let (name, line) = self.next("a joint name")?;
        if joints.iter().any(|j: &BvhJoint| j.name == name) {
            return Err(self.err(line, format!("joint `{name}` is declared twice")));
        }
        self.expect("{")?;
        let me = joints.len();
        joints.push(BvhJoint {
            name: name.to_string(),
            parent,
            offset: Vec3::ZERO,
            channels: Vec::new(),
            end_sites: Vec::new(),
            line,
        });
        let (mut has_offset, mut has_channels) = (false, false);
        loop {
            let (t, tline) = self.next("`}`")?;
            match t {
                "OFFSET" => {
                    joints[me].offset = self.vec3()?;
                    has_offset = true;
                }
                "CHANNELS" => {
                    joints[me].channels = self.channels(tline)?;
                    has_channels = true;
                }
                "JOINT" => self.joint(Some(me), joints)?,
                "End" => {
                    self.expect("Site")?;
                    self.expect("{")?;
                    self.expect("OFFSET")?;
                    let e = self.vec3()?;
                    self.expect("}")?;
                    joints[me].end_sites.push(e);
                }
                "}" => break,
                _ => return Err(self.err(tline, format!("unknown keyword `{t}` in joint `{name}`"))),
            }
        }
        if !has_offset || !has_channels {
            let missing = if has_offset { "CHANNELS" } else { "OFFSET" };
            return Err(self.err(line, format!("joint `{name}` has no {missing}")));
        }
        Ok(())
    }

    fn channels(&mut self, line: u32) -> Result<Vec<Channel>> {
        let (t, nline) = self.next("a channel count")?;
        let n: usize = t.parse().map_err(|_| self.err(nline, format!("bad channel count `{t}`")))?;
        if n != 3 && n != 6 {
            return Err(self.err(nline, format!("{n} channels: a joint has 3 (rotation) or 6 (position and rotation)")));
        }
        let mut channels = Vec::with_capacity(n);
        for _ in 0..n {
            let (c, cline) = self.next("a channel name")?;
            let ch = Channel::parse(c).ok_or_else(|| self.err(cline, format!("unknown channel `{c}`")))?;
            if channels.contains(&ch) {
                return Err(self.err(cline, format!("channel `{c}` appears twice")));
            }
            channels.push(ch);
        }
        let rotations = channels.iter().filter(|c| c.is_rotation()).count();
        if rotations != 3 {
            return Err(self.err(line, format!("channels need all three rotations, found {rotations}")));
        }
        Ok(channels)
    }

    fn motion(&mut self, channel_count: usize) -> Result<(f32, Vec<Vec<f32>>)> {
        let start = self.motion_line.ok_or_else(|| self.err(self.last_line(), "no MOTION section"))?;
        let mut rest = self.lines.iter().enumerate().skip(start).filter(|(_, l)| !l.trim().is_empty());
        let (i, line) = rest.next().expect("the MOTION line is not blank");
        if line.split_whitespace().count() != 1 {
            return Err(self.err(i as u32 + 1, "unexpected text after MOTION"));
        }
        let mut header = |prefix: &str| -> Result<(&'a str, u32)> {
            let (i, line) = rest.next().ok_or_else(|| self.err(self.last_line(), format!("missing `{prefix}`")))?;
            let value = line
                .trim()
                .strip_prefix(prefix)
                .ok_or_else(|| self.err(i as u32 + 1, format!("expected `{prefix}`, found `{}`", line.trim())))?;
            Ok((value.trim(), i as u32 + 1))
        };
        let (count, count_line) = header("Frames:")?;
        let n: usize = count.parse().map_err(|_| self.err(count_line, format!("bad frame count `{count}`")))?;
        if n == 0 {
            return Err(self.err(count_line, "no frames"));
        }
        let (ft, ft_line) = header("Frame Time:")?;
        let frame_time = parse_f32(ft).map_err(|m| self.err(ft_line, m))?;
        if frame_time <= 0.0 {
            return Err(self.err(ft_line, format!("frame time {ft} is not positive")));
        }
        let mut frames = Vec::with_capacity(n.min(1 << 16));
        for (i, line) in rest {
            let lineno = i as u32 + 1;
            if frames.len() == n {
                return Err(self.err(lineno, format!("more frame lines than `Frames: {n}`")));
            }
            let values: Vec<f32> = line
                .split_whitespace()
                .map(|t| parse_f32(t).map_err(|m| self.err(lineno, m)))
                .collect::<Result<_>>()?;
            if values.len() != channel_count {
                return Err(self.err(
                    lineno,
                    format!(
                        "frame {} has {} values, the hierarchy has {channel_count} channels",
                        frames.len(),
                        values.len()
                    ),
                ));
            }
            frames.push(values);
        }
        if frames.len() < n {
            return Err(self.err(self.last_line(), format!("file ends after {} of {n} frames", frames.len())));
        }
        Ok((frame_time, frames))
    }
}

fn parse_f32(t: &str) -> std::result::Result<f32, String> {
    match t.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("number `{t}` is not finite")),
        Err(_) => Err(format!("bad number `{t}`")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::clip::rotation_distance;
    use crate::pose::joints::neutral_rest_joints;

    const SMALL: &str = "HIERARCHY
ROOT hips
{
  OFFSET 0 1 0
  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
  JOINT knee
  {
    OFFSET 0 -0.5 0
    CHANNELS 3 Xrotation Zrotation Yrotation
    End Site
    {
      OFFSET 0 -0.5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.04
0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 0 0 90
";

    #[test]
    fn reads_hierarchy_channels_and_motion() {
        let b = Bvh::parse(SMALL, "small.bvh").unwrap();
        assert_eq!(b.joints.len(), 2);
        assert_eq!(b.joints[1].parent, Some(0));
        assert_eq!(b.joints[1].offset, Vec3::new(0.0, -0.5, 0.0));
        assert_eq!(b.joints[1].end_sites, vec![Vec3::new(0.0, -0.5, 0.0)]);
        assert_eq!(b.joints[1].channels, vec![Channel::Xrotation, Channel::Zrotation, Channel::Yrotation]);
        assert_eq!(b.frame_time, 0.04);
        assert_eq!(b.frames.len(), 2);
        // Frame 1: root at offset + (1,2,3), yawed 90 degrees (+Z -> +X); the knee yaws 90 more.
        let w = b.world(Some(&b.frames[1]));
        assert!(w[0].1.abs_diff_eq(Vec3::new(1.0, 3.0, 3.0), 1e-6));
        assert!((w[0].0 * Vec3::Z).abs_diff_eq(Vec3::X, 1e-6));
        assert!((w[1].0 * Vec3::Z).abs_diff_eq(-Vec3::Z, 1e-6));
        assert!(w[1].1.abs_diff_eq(Vec3::new(1.0, 2.5, 3.0), 1e-6));
    }

    #[test]
    fn rotation_channels_compose_in_listed_order() {
        let text = SMALL.replace("1 2 3 90 0 0 0 0 90", "0 0 0 30 40 50 0 0 0");
        let b = Bvh::parse(&text, "s.bvh").unwrap();
        let (q, _) = b.locals(Some(&b.frames[1]))[0];
        let expect = Quat::from_rotation_y(30f32.to_radians())
            * Quat::from_rotation_x(40f32.to_radians())
            * Quat::from_rotation_z(50f32.to_radians());
        assert!(q.abs_diff_eq(expect, 1e-6));
        // Our writer's ZXY matches glam's intrinsic ZXY Euler angles.
        let (z, x, y) = (0.3, -0.7, 1.1);
        let e = Quat::from_euler(EulerRot::ZXY, z, x, y);
        assert!(e.abs_diff_eq(Quat::from_rotation_z(z) * Quat::from_rotation_x(x) * Quat::from_rotation_y(y), 1e-6));
    }

    fn error_of(text: &str) -> Error {
        Bvh::parse(text, "bad.bvh").unwrap_err()
    }

    #[test]
    fn bad_input_is_an_error_with_file_and_line() {
        let cases: Vec<(String, u32, &str)> = vec![
            (SMALL.replace("OFFSET 0 -0.5 0\n    CHANNELS", "OFFSET 0 -0.5x 0\n    CHANNELS"), 8, "bad number"),
            (SMALL.replace("CHANNELS 3 Xrotation", "CHANNELS 4 Xrotation"), 9, "4 channels"),
            (SMALL.replace("CHANNELS 3 Xrotation Zrotation", "CHANNELS 3 Xrotation Wrotation"), 9, "unknown channel"),
            (SMALL.replace("End Site", "Finish Site"), 10, "unknown keyword"),
            (SMALL.replace("0 0 0 0 0 0 0 0 0", "0 0 0 0 0 0 0 0"), 19, "8 values"),
            (SMALL.replace("1 2 3 90", "1 2 nan 90"), 20, "not finite"),
            (SMALL.replace("1 2 3 90", "1 2 inf 90"), 20, "not finite"),
            (SMALL.replace("Frames: 2", "Frames: 3"), 20, "after 2 of 3 frames"),
            (SMALL.replace("Frames: 2", "Frames: 1"), 20, "more frame lines"),
            (SMALL.replace("Frames: 2", "Frames: two"), 17, "bad frame count"),
            (SMALL.replace("Frame Time: 0.04", "Frame Time: 0"), 18, "not positive"),
            (SMALL.replace("Frame Time: 0.04", "Frametime 0.04"), 18, "expected `Frame Time:`"),
            (SMALL[..SMALL.find("MOTION").unwrap()].to_string(), 15, "no MOTION"),
            (SMALL[..60].to_string(), 5, "unexpected end"),
            (SMALL.replace("JOINT knee", "JOINT hips"), 6, "declared twice"),
            (
                SMALL.replace(
                    "CHANNELS 6 Xposition Yposition Zposition Yrotation",
                    "CHANNELS 6 Xposition Yposition Zposition Yposition",
                ),
                5,
                "twice",
            ),
        ];
        for (text, line, what) in cases {
            let e = error_of(&text);
            assert_eq!(e.file.as_deref(), Some(Path::new("bad.bvh")), "{e}");
            assert_eq!(e.line, Some(line), "{e} (wanted {what})");
            assert!(e.message.contains(what), "`{e}` should say `{what}`");
        }
        let e = Bvh::read("/nonexistent/x.bvh").unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/x.bvh: cannot read"), "{e}");
        assert!(error_of("").to_string().contains("HIERARCHY"));
    }

    #[test]
    fn a_foreign_skeleton_is_an_error_not_a_clip() {
        let b = Bvh::parse(SMALL, "small.bvh").unwrap();
        let e = b.to_clip("x", &ImportOptions::dynadog()).unwrap_err();
        assert!(e.to_string().contains("`root`") && e.to_string().contains("missing"), "{e}");
        // Our skeleton with the tail hung from the wrong joint.
        let clip = Clip { name: "c".into(), frame_time: 0.1, hip_height: 0.49, frames: vec![Pose::REST] };
        let mut bvh = clip_to_bvh(&clip, &neutral_rest_joints());
        bvh.joints[35].parent = Some(1);
        let text = bvh.to_text();
        let e = Bvh::parse(&text, "t.bvh").unwrap().to_clip("t", &ImportOptions::dynadog()).unwrap_err();
        assert!(e.message.contains("`tailBase` hangs from `spine01`, expected `root`"), "{e}");
        assert!(e.line.is_some());
    }

    #[test]
    // Joints index several parallel arrays.
    #[allow(clippy::needless_range_loop)]
    fn writing_and_reading_reproduces_a_clip() {
        let rest = neutral_rest_joints();
        let frames = (0..5)
            .map(|f| {
                let t = f as f32;
                let rotations = std::array::from_fn(|j| {
                    let a = 0.1 * (j as f32 + 1.0) * (t + 1.0);
                    Quat::from_euler(EulerRot::ZXY, (a * 0.7).sin(), (a * 1.3).cos() * 0.8, a.sin() * 1.2)
                });
                Pose { root_translation: Vec3::new(0.01 * t, -0.02 * t, 0.3 * t), rotations }
            })
            .collect();
        let clip = Clip { name: "rt".into(), frame_time: 1.0 / 30.0, hip_height: hip_height(&rest), frames };
        let text = clip_to_bvh(&clip, &rest).to_text();
        let back = Bvh::parse(&text, "rt.bvh").unwrap().to_clip("rt", &ImportOptions::dynadog()).unwrap();
        assert_eq!(back.clip.frame_time, clip.frame_time);
        assert!((back.clip.hip_height - clip.hip_height).abs() < 1e-6);
        for j in 0..JOINT_COUNT {
            assert!((back.rest[j] - rest[j]).length() < 2e-6, "rest {j}");
        }
        for (a, b) in clip.frames.iter().zip(&back.clip.frames) {
            assert!((a.root_translation - b.root_translation).length() < 2e-6);
            for j in 0..JOINT_COUNT {
                assert!(rotation_distance(a.rotations[j], b.rotations[j]) < 1e-5, "joint {j}");
            }
        }
    }

    #[test]
    fn numbers_print_without_negative_zero() {
        assert_eq!(fmt6(-0.0000001), "0.000000");
        assert_eq!(fmt6(-0.5), "-0.500000");
        assert_eq!(fmt6(1.0 / 3.0), "0.333333");
    }
}
