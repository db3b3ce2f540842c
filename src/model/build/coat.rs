//! Coat colours and patterns of the texture space: each coat is a function over the surface of
//! the reference dog in its rest pose, evaluated in 3D (so patterns run across UV seams) and
//! baked into the shared UV atlas.
//!
//! Colours are sRGB-encoded reflectance in \[0, 1\], as texture files hold them. The coats follow
//! the colour genetics of real breeds (Schmutz & Berryere 2007, "Genes affecting coat colour and
//! pattern in domestic dogs"): eumelanin black or liver (chocolate), pheomelanin from cream to red,
//! and the patterns of the agouti locus (sable, black-and-tan points, tricolour saddles), the
//! K locus (brindle), merle, and white spotting (piebald, extreme piebald with ticking/roan,
//! Dalmatian spots). Every coat also has a dark nose and paw pads, dark eye rims, brown irises,
//! countershading and hair-direction streaks.

use super::noise::{cellular, fbm, gradient_noise};
use crate::pose::joints::{JOINT_COUNT, joint_index};
use glam::Vec3;

/// The anatomical region of a surface point, coarse enough for coat patterns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// Skull and cheeks.
    Head,
    /// Muzzle and lips.
    Muzzle,
    /// The nose leather.
    Nose,
    /// An ear flap.
    Ear,
    /// An eye.
    Eye,
    /// The neck.
    Neck,
    /// The trunk.
    Torso,
    /// The tail.
    Tail,
    /// Upper arm or thigh.
    UpperLeg,
    /// Forearm or shank.
    LowerLeg,
    /// The paw.
    Paw,
}

/// What a coat needs to know of a point on the reference dog's rest-pose surface.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// Model-space position (metres; +Y up, facing +Z).
    pub position: Vec3,
    /// Outward unit normal.
    pub normal: Vec3,
    /// Region of the face the point lies on.
    pub region: Region,
}

/// Landmarks of the reference skeleton that patterns are placed by.
#[derive(Clone, Copy, Debug)]
pub struct Anatomy {
    head: Vec3,
    nose: Vec3,
    withers: Vec3,
    pelvis: Vec3,
    tail_base: Vec3,
    tail_end: Vec3,
    hip_height: f32,
}

impl Anatomy {
    /// Landmarks of a rest skeleton (joint positions in skeleton order).
    pub fn new(joints: &[Vec3; JOINT_COUNT]) -> Self {
        let j = |name: &str| joints[joint_index(name).expect("a joint of the table")];
        Self {
            head: j("head"),
            nose: j("nose"),
            withers: j("spine02"),
            pelvis: j("root"),
            tail_base: j("tailBase"),
            tail_end: j("tailEnd"),
            hip_height: j("lLeg").y.max(0.05),
        }
    }

    /// The eyebrow spot positions (above and in front of each eye) of black-and-tan dogs.
    fn eyebrows(&self) -> [Vec3; 2] {
        let e = self.head + (self.nose - self.head) * 0.28 + Vec3::new(0.0, 0.045, 0.0);
        [e + Vec3::new(0.032, 0.0, 0.0), e - Vec3::new(0.032, 0.0, 0.0)]
    }

    /// 0 at the tail base, 1 at its tip.
    fn along_tail(&self, p: Vec3) -> f32 {
        let axis = self.tail_end - self.tail_base;
        ((p - self.tail_base).dot(axis) / axis.length_squared().max(1e-9)).clamp(0.0, 1.0)
    }

    /// 0 at the hip height, 1 at the ground: how far down a leg a point is.
    fn down_leg(&self, p: Vec3) -> f32 {
        (1.0 - p.y / self.hip_height).clamp(0.0, 1.0)
    }
}

/// An sRGB colour.
pub type Colour = [f32; 3];

/// The pattern that lays out a coat's colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pattern {
    /// One colour all over (a little lighter underneath).
    Solid,
    /// Agouti black-and-tan: `tan` on the muzzle, eyebrows, cheeks, chest, lower legs and
    /// under the tail.
    Points {
        /// The tan colour.
        tan: Colour,
    },
    /// Black saddle, tan head and legs, white muzzle, blaze, chest, belly, feet and tail tip.
    Tricolour {
        /// Head and leg colour.
        tan: Colour,
        /// White markings.
        white: Colour,
    },
    /// Dark stripes over the base colour, running down the flanks.
    Brindle {
        /// Stripe colour.
        stripe: Colour,
    },
    /// Irregular patches of full colour on a diluted base.
    Merle {
        /// Patch colour.
        patch: Colour,
    },
    /// Round spots on white.
    Spots {
        /// Spot colour.
        spot: Colour,
    },
    /// Large irregular patches of colour on white; the head and ears mostly coloured.
    Piebald {
        /// Patch colour.
        patch: Colour,
    },
    /// Agouti sable: dark-tipped hair over the back, a dark mask, lighter underneath.
    Sable {
        /// Tip colour.
        tips: Colour,
    },
    /// White with dense small flecks (roan or ticking) and a few larger patches.
    Roan {
        /// Fleck colour.
        fleck: Colour,
    },
}

/// A coat: base colour, pattern and the small features every dog has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoatSpec {
    /// Name, as used on the command line and in the model files.
    pub name: &'static str,
    /// The main hair colour.
    pub base: Colour,
    /// How the colours are laid out.
    pub pattern: Pattern,
    /// Nose leather and paw pads.
    pub leather: Colour,
    /// Iris colour.
    pub iris: Colour,
    /// Noise seed of the pattern.
    pub seed: u32,
}

const BLACK: Colour = [0.045, 0.040, 0.040];
const LIVER: Colour = [0.30, 0.17, 0.10];
const YELLOW: Colour = [0.86, 0.69, 0.43];
const WHITE: Colour = [0.93, 0.91, 0.87];
const RED: Colour = [0.60, 0.26, 0.11];
const TAN: Colour = [0.70, 0.44, 0.20];
const FAWN: Colour = [0.74, 0.56, 0.36];
const GOLD: Colour = [0.78, 0.55, 0.29];
const BLUE_GREY: Colour = [0.56, 0.57, 0.59];
const LEATHER_BLACK: Colour = [0.035, 0.03, 0.03];
const LEATHER_LIVER: Colour = [0.28, 0.15, 0.11];
const IRIS_BROWN: Colour = [0.30, 0.17, 0.07];
const IRIS_AMBER: Colour = [0.62, 0.40, 0.12];

/// The coat library of the texture space: 13 coats, each a real colour or pattern.
pub const COATS: [CoatSpec; 13] = [
    CoatSpec { name: "black", base: BLACK, pattern: Pattern::Solid, leather: LEATHER_BLACK, iris: IRIS_BROWN, seed: 1 },
    CoatSpec {
        name: "chocolate",
        base: LIVER,
        pattern: Pattern::Solid,
        leather: LEATHER_LIVER,
        iris: IRIS_AMBER,
        seed: 2,
    },
    CoatSpec {
        name: "yellow",
        base: YELLOW,
        pattern: Pattern::Solid,
        leather: LEATHER_BLACK,
        iris: IRIS_BROWN,
        seed: 3,
    },
    CoatSpec { name: "white", base: WHITE, pattern: Pattern::Solid, leather: LEATHER_BLACK, iris: IRIS_BROWN, seed: 4 },
    CoatSpec { name: "red", base: RED, pattern: Pattern::Solid, leather: LEATHER_LIVER, iris: IRIS_BROWN, seed: 5 },
    CoatSpec {
        name: "black_and_tan",
        base: BLACK,
        pattern: Pattern::Points { tan: TAN },
        leather: LEATHER_BLACK,
        iris: IRIS_BROWN,
        seed: 6,
    },
    CoatSpec {
        name: "tricolour",
        base: BLACK,
        pattern: Pattern::Tricolour { tan: TAN, white: WHITE },
        leather: LEATHER_BLACK,
        iris: IRIS_BROWN,
        seed: 7,
    },
    CoatSpec {
        name: "brindle",
        base: FAWN,
        pattern: Pattern::Brindle { stripe: [0.13, 0.09, 0.06] },
        leather: LEATHER_BLACK,
        iris: IRIS_BROWN,
        seed: 8,
    },
    CoatSpec {
        name: "blue_merle",
        base: BLUE_GREY,
        pattern: Pattern::Merle { patch: BLACK },
        leather: LEATHER_BLACK,
        iris: [0.35, 0.45, 0.55],
        seed: 9,
    },
    CoatSpec {
        name: "dalmatian",
        base: WHITE,
        pattern: Pattern::Spots { spot: BLACK },
        leather: LEATHER_BLACK,
        iris: IRIS_BROWN,
        seed: 10,
    },
    CoatSpec {
        name: "piebald",
        base: WHITE,
        pattern: Pattern::Piebald { patch: LIVER },
        leather: LEATHER_LIVER,
        iris: IRIS_AMBER,
        seed: 11,
    },
    CoatSpec {
        name: "sable",
        base: GOLD,
        pattern: Pattern::Sable { tips: [0.10, 0.07, 0.05] },
        leather: LEATHER_BLACK,
        iris: IRIS_BROWN,
        seed: 12,
    },
    CoatSpec {
        name: "roan",
        base: WHITE,
        pattern: Pattern::Roan { fleck: LIVER },
        leather: LEATHER_LIVER,
        iris: IRIS_AMBER,
        seed: 13,
    },
];

/// Smooth 0 -> 1 step between `a` and `b`.
fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn mix(a: Colour, b: Colour, t: f32) -> Colour {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t]
}

fn scale(c: Colour, s: f32) -> Colour {
    [c[0] * s, c[1] * s, c[2] * s]
}

/// The direction hair lies along at a point: back towards the tail on the body and head, down
/// the legs and ears, out along the tail; projected into the tangent plane.
pub fn hair_direction(s: &SurfacePoint, a: &Anatomy) -> Vec3 {
    let flow = match s.region {
        Region::UpperLeg | Region::LowerLeg | Region::Paw | Region::Ear => Vec3::new(0.0, -1.0, -0.15),
        Region::Tail => a.tail_end - a.tail_base,
        _ => Vec3::new(0.0, -0.35, -1.0),
    };
    let t = flow - s.normal * flow.dot(s.normal);
    t.try_normalize().unwrap_or(Vec3::X)
}

/// Luminance streaks along the hair: noise squeezed along the hair direction.
fn hair_streaks(seed: u32, s: &SurfacePoint, a: &Anatomy) -> f32 {
    let d = hair_direction(s, a);
    let p = s.position * 260.0;
    let along = d.dot(p);
    // Stretch 10x along the hair: long thin streaks.
    let q = p - d * along * 0.9;
    0.6 * gradient_noise(seed ^ 0x5eed, q) + 0.4 * gradient_noise(seed ^ 0xbeef, q * 2.3)
}

impl CoatSpec {
    /// The coat's sRGB reflectance at a surface point of the reference dog.
    pub fn colour(&self, s: &SurfacePoint, a: &Anatomy) -> Colour {
        let p = s.position;
        // Features every dog shares.
        match s.region {
            Region::Nose => {
                let grain = 1.0 + 0.25 * gradient_noise(self.seed, p * 900.0);
                return clamp01(scale(self.leather, grain));
            }
            Region::Eye => return clamp01(eye_colour(self, s)),
            Region::Paw if s.normal.y < -0.55 => return clamp01(self.leather),
            _ => {}
        }
        let mut c = self.pattern_colour(s, a);
        // Countershading: the back a little darker than the belly.
        let shade = 1.0 - 0.10 * s.normal.y.clamp(-1.0, 1.0);
        // Slow variation of the hair's colour, then streaks along the hair.
        let slow = 1.0 + 0.08 * fbm(self.seed ^ 0x51de, p * 9.0, 3, 0.5);
        let streak = 1.0 + 0.16 * hair_streaks(self.seed, s, a);
        c = scale(c, shade * slow * streak);
        // Dark lips along the lower edge of the muzzle.
        if s.region == Region::Muzzle && s.normal.y < -0.2 && p.z > a.head.z + 0.6 * (a.nose.z - a.head.z) {
            c = mix(c, self.leather, 0.7 * smoothstep(-0.2, -0.6, s.normal.y));
        }
        clamp01(c)
    }

    fn pattern_colour(&self, s: &SurfacePoint, a: &Anatomy) -> Colour {
        let (base, seed) = (self.base, self.seed);
        match self.pattern {
            Pattern::Solid => base,
            Pattern::Points { tan } => {
                let t = tan_points(s, a, seed);
                mix(base, tan, t)
            }
            Pattern::Tricolour { tan, white } => tricolour(base, tan, white, s, a, seed),
            Pattern::Brindle { stripe } => brindle(base, stripe, s, seed),
            Pattern::Merle { patch } => merle(base, patch, s, a, seed),
            Pattern::Spots { spot } => spots(base, spot, s, seed),
            Pattern::Piebald { patch } => piebald(base, patch, s, a, seed),
            Pattern::Sable { tips } => sable(base, tips, s, seed),
            Pattern::Roan { fleck } => roan(base, fleck, s, seed),
        }
    }
}

/// [`Pattern::Tricolour`]: a black saddle over the back of the trunk, tan elsewhere, white
/// below.
fn tricolour(base: Colour, tan: Colour, white: Colour, s: &SurfacePoint, a: &Anatomy, seed: u32) -> Colour {
    let (p, n) = (s.position, s.normal);
    let saddle = match s.region {
        Region::Torso => {
            let inside = smoothstep(a.pelvis.z - 0.02, a.pelvis.z + 0.08, p.z)
                * (1.0 - smoothstep(a.withers.z - 0.06, a.withers.z + 0.04, p.z));
            inside * smoothstep(-0.05, 0.25, n.y + 0.1 * fbm(seed, p * 12.0, 2, 0.5))
        }
        _ => 0.0,
    };
    let mut c = mix(tan, base, saddle);
    let w = white_markings(s, a, seed, true);
    c = mix(c, white, w);
    c
}

/// [`Pattern::Brindle`]: stripes run dorso-ventrally, bands across the body's long axis
/// wobbled by noise; thinner and fainter on the head and legs.
fn brindle(base: Colour, stripe: Colour, s: &SurfacePoint, seed: u32) -> Colour {
    let p = s.position;
    let wobble = 0.35 * fbm(seed, p * 6.0, 3, 0.55);
    let phase = (p.z * 38.0 + p.y * 9.0 + wobble * 6.0).sin();
    let thin = 0.45 + 0.25 * gradient_noise(seed ^ 9, p * 20.0);
    let t = smoothstep(thin, thin + 0.25, phase);
    let strength = match s.region {
        Region::Head | Region::Muzzle | Region::Ear => 0.5,
        Region::LowerLeg | Region::Paw => 0.6,
        _ => 0.9,
    };
    let muzzle_mask = if s.region == Region::Muzzle { 0.8 } else { 0.0 };
    mix(mix(base, stripe, t * strength), stripe, muzzle_mask)
}

/// [`Pattern::Merle`]: patches of undiluted colour, thresholded noise at two scales with
/// ragged edges.
fn merle(base: Colour, patch: Colour, s: &SurfacePoint, a: &Anatomy, seed: u32) -> Colour {
    let p = s.position;
    let big = fbm(seed, p * 7.0, 4, 0.55);
    let small = gradient_noise(seed ^ 3, p * 28.0);
    let t = smoothstep(0.12, 0.2, big + 0.25 * small);
    let mut c = mix(base, patch, t);
    // Merles usually carry tan points and white trim too.
    c = mix(c, TAN, 0.8 * tan_points(s, a, seed) * (1.0 - t));
    mix(c, WHITE, white_markings(s, a, seed, false))
}

/// [`Pattern::Spots`]: round spots, 2-3 cm, denser on the body; smaller on the legs and head.
fn spots(base: Colour, spot: Colour, s: &SurfacePoint, seed: u32) -> Colour {
    let p = s.position;
    let size = match s.region {
        Region::Head | Region::Muzzle | Region::LowerLeg | Region::Paw => 36.0,
        Region::Ear => 1.0,
        _ => 24.0,
    };
    if s.region == Region::Ear {
        // Dalmatian ears are often solidly spotted.
        return mix(base, spot, smoothstep(-0.1, 0.1, fbm(seed, p * 30.0, 2, 0.5)));
    }
    let (d, id) = cellular(seed, p * size);
    let radius = 0.22 + 0.18 * id;
    let t = 1.0 - smoothstep(radius - 0.05, radius + 0.02, d + 0.03 * gradient_noise(seed, p * 90.0));
    mix(base, spot, t)
}

/// [`Pattern::Piebald`]: large patches, most likely on the head and least on the legs.
fn piebald(base: Colour, patch: Colour, s: &SurfacePoint, a: &Anatomy, seed: u32) -> Colour {
    let (p, n) = (s.position, s.normal);
    let bias = match s.region {
        Region::Head | Region::Ear => 0.55,
        Region::Muzzle => 0.1,
        Region::LowerLeg | Region::Paw => -0.6,
        Region::Tail => 0.1,
        _ => 0.0,
    };
    let v = fbm(seed, p * 4.5, 4, 0.5) + bias - 0.05 * n.y.min(0.0).abs() * 4.0;
    let t = smoothstep(0.0, 0.06, v);
    // A white blaze down the face even where the head is coloured.
    let blaze = blaze(s, a);
    mix(base, patch, t * (1.0 - blaze))
}

/// [`Pattern::Sable`]: dark-tipped hair, most on the back, ears and muzzle; lighter below.
fn sable(base: Colour, tips: Colour, s: &SurfacePoint, seed: u32) -> Colour {
    let (p, n) = (s.position, s.normal);
    let dorsal = smoothstep(-0.1, 0.7, n.y);
    let amount = match s.region {
        Region::Torso | Region::Neck => 0.75 * dorsal,
        Region::Tail => 0.6 * dorsal,
        Region::Ear => 0.8,
        Region::Muzzle => 0.85,
        Region::Head => 0.35 + 0.3 * dorsal,
        _ => 0.1,
    };
    let tipping = 0.5 + 0.5 * gradient_noise(seed ^ 5, p * 70.0);
    let lighter_below = mix(base, WHITE, 0.35 * smoothstep(0.0, -0.8, n.y));
    mix(lighter_below, tips, (amount * (0.7 + 0.5 * tipping)).min(1.0))
}

/// [`Pattern::Roan`]: a few large patches (head, ears, saddle) plus flecks everywhere else.
fn roan(base: Colour, fleck: Colour, s: &SurfacePoint, seed: u32) -> Colour {
    let p = s.position;
    let patch_bias = match s.region {
        Region::Head | Region::Ear => 0.6,
        _ => -0.15,
    };
    let patches = smoothstep(0.05, 0.12, fbm(seed, p * 5.0, 4, 0.5) + patch_bias);
    let (d, _) = cellular(seed ^ 77, p * 160.0);
    let fleck_t = 1.0 - smoothstep(0.25, 0.4, d);
    let density = 0.55 + 0.35 * fbm(seed ^ 4, p * 3.0, 2, 0.5);
    let c = mix(base, fleck, fleck_t * density);
    mix(c, fleck, patches)
}

/// Where black-and-tan (and merle, tricolour) dogs carry tan: 0..1.
fn tan_points(s: &SurfacePoint, a: &Anatomy, seed: u32) -> f32 {
    let (p, n) = (s.position, s.normal);
    let edge = 0.02 * fbm(seed ^ 21, p * 40.0, 2, 0.5);
    match s.region {
        Region::Muzzle => 1.0,
        Region::Head => {
            let brow = a.eyebrows().iter().map(|e| (p - *e).length()).fold(f32::INFINITY, f32::min);
            let cheek = smoothstep(0.0, -0.5, n.y) * smoothstep(a.head.z, a.head.z + 0.08, p.z);
            (1.0 - smoothstep(0.014, 0.022, brow + edge)).max(cheek)
        }
        Region::Neck | Region::Torso => {
            // The chest below the throat: forward-facing, low.
            let front = smoothstep(0.2, 0.6, n.z);
            let low = 1.0 - smoothstep(a.withers.y - 0.22, a.withers.y - 0.12, p.y + edge);
            front
                * low
                * if s.region == Region::Torso { smoothstep(a.withers.z - 0.02, a.withers.z + 0.06, p.z) } else { 1.0 }
        }
        Region::LowerLeg | Region::Paw => 1.0,
        Region::UpperLeg => smoothstep(0.55, 0.7, a.down_leg(p) + edge) + smoothstep(0.3, 0.8, -n.x * p.x.signum()),
        Region::Tail => smoothstep(-0.2, -0.6, n.y) * (1.0 - smoothstep(0.15, 0.35, a.along_tail(p))),
        _ => 0.0,
    }
    .clamp(0.0, 1.0)
}

/// A white blaze down the middle of the forehead and muzzle.
fn blaze(s: &SurfacePoint, a: &Anatomy) -> f32 {
    if !matches!(s.region, Region::Head | Region::Muzzle) || s.normal.y < -0.2 {
        return 0.0;
    }
    let front = smoothstep(a.head.z + 0.02, a.head.z + 0.09, s.position.z);
    front * (1.0 - smoothstep(0.012, 0.022, s.position.x.abs()))
}

/// White trim of particolour dogs: muzzle, blaze, chest, belly, feet, tail tip (0..1).
fn white_markings(s: &SurfacePoint, a: &Anatomy, seed: u32, extensive: bool) -> f32 {
    let (p, n) = (s.position, s.normal);
    let edge = 0.03 * fbm(seed ^ 33, p * 25.0, 2, 0.5);
    let amount = match s.region {
        Region::Muzzle if extensive => 1.0,
        Region::Head => blaze(s, a),
        Region::Neck | Region::Torso => {
            let below = smoothstep(-0.1, -0.45, n.y + edge);
            let chest =
                smoothstep(0.3, 0.7, n.z + edge) * (1.0 - smoothstep(a.withers.y - 0.2, a.withers.y - 0.1, p.y));
            if extensive { below.max(chest) } else { chest * 0.9 }
        }
        Region::Paw => 1.0,
        Region::LowerLeg => {
            if extensive {
                smoothstep(0.45, 0.6, a.down_leg(p) + edge)
            } else {
                smoothstep(0.8, 0.9, a.down_leg(p) + edge)
            }
        }
        Region::Tail if extensive => smoothstep(0.72, 0.8, a.along_tail(p)),
        _ => 0.0,
    };
    amount.clamp(0.0, 1.0)
}

/// An eye: brown (or blue) iris around a black pupil, with a dark rim.
fn eye_colour(coat: &CoatSpec, s: &SurfacePoint) -> Colour {
    // The eye's own centre is not known here; the gaze axis points sideways-forward, so the
    // normal's angle from it tells iris from pupil from rim.
    let side = s.position.x.signum();
    let gaze = Vec3::new(0.45 * side, 0.1, 0.89).normalize();
    let c = s.normal.dot(gaze);
    if c > 0.93 {
        [0.01, 0.01, 0.01]
    } else if c > 0.7 {
        let ring = gradient_noise(coat.seed ^ 0xe1e, s.position * 2000.0);
        scale(coat.iris, 1.0 + 0.2 * ring)
    } else {
        [0.02, 0.015, 0.015]
    }
}

fn clamp01(c: Colour) -> Colour {
    c.map(|v| if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 })
}

/// The coat called `name`.
pub fn coat(name: &str) -> Option<&'static CoatSpec> {
    COATS.iter().find(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::neutral_rest_joints;

    fn points() -> Vec<SurfacePoint> {
        let regions = [
            Region::Head,
            Region::Muzzle,
            Region::Nose,
            Region::Ear,
            Region::Eye,
            Region::Neck,
            Region::Torso,
            Region::Tail,
            Region::UpperLeg,
            Region::LowerLeg,
            Region::Paw,
        ];
        let mut out = Vec::new();
        for i in 0..4000 {
            let t = i as f32;
            let position =
                Vec3::new((t * 0.37).sin() * 0.12, 0.02 + (t * 0.011).fract() * 0.85, (t * 0.173).cos() * 0.6);
            let normal = Vec3::new((t * 1.3).sin(), (t * 0.7).cos(), (t * 2.1).sin()).normalize();
            out.push(SurfacePoint { position, normal, region: regions[i % regions.len()] });
        }
        out
    }

    #[test]
    fn coats_are_valid_reflectances_and_distinct() {
        let a = Anatomy::new(&neutral_rest_joints());
        let pts = points();
        let mut means = Vec::new();
        for coat in &COATS {
            let mut mean = [0.0f64; 3];
            for s in &pts {
                let c = coat.colour(s, &a);
                assert!(c.iter().all(|v| (0.0..=1.0).contains(v)), "{}: {c:?}", coat.name);
                for k in 0..3 {
                    mean[k] += c[k] as f64 / pts.len() as f64;
                }
            }
            means.push(mean);
        }
        // Every pair of coats differs somewhere on average by a visible amount.
        for i in 0..COATS.len() {
            for j in i + 1..COATS.len() {
                let d: f64 = (0..3).map(|k| (means[i][k] - means[j][k]).abs()).sum();
                let differ = d > 0.02
                    || pts.iter().any(|s| {
                        let (x, y) = (COATS[i].colour(s, &a), COATS[j].colour(s, &a));
                        (0..3).map(|k| (x[k] - y[k]).abs()).sum::<f32>() > 0.3
                    });
                assert!(differ, "{} and {} look alike", COATS[i].name, COATS[j].name);
            }
        }
        assert!(COATS.len() >= 12);
        let names: std::collections::HashSet<_> = COATS.iter().map(|c| c.name).collect();
        assert_eq!(names.len(), COATS.len());
    }

    #[test]
    fn nose_and_pads_are_dark_on_a_white_dog() {
        let a = Anatomy::new(&neutral_rest_joints());
        let white = coat("white").unwrap();
        let nose = SurfacePoint { position: Vec3::new(0.0, 0.7, 0.58), normal: Vec3::Z, region: Region::Nose };
        let pad = SurfacePoint { position: Vec3::new(0.07, 0.0, 0.24), normal: -Vec3::Y, region: Region::Paw };
        let back = SurfacePoint { position: Vec3::new(0.0, 0.58, 0.0), normal: Vec3::Y, region: Region::Torso };
        let lum = |c: Colour| (c[0] + c[1] + c[2]) / 3.0;
        assert!(lum(white.colour(&nose, &a)) < 0.1 && lum(white.colour(&pad, &a)) < 0.1);
        assert!(lum(white.colour(&back, &a)) > 0.6);
    }
}
