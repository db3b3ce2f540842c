//! Motion clips: a sequence of poses at a fixed frame rate, sampled at any time.
//!
//! # Rotation convention
//! A [`Pose`] holds one *local* rotation per joint, relative to the rest pose: joint `j`'s world
//! rotation is its parent's world rotation times `rotations[j]`, and identity everywhere is the
//! neutral standing rest pose. Rest joints have no rotation of their own (their frames are parallel
//! to the model frame: +Y up, +Z forward, +X the dog's left), so `Quat::from_rotation_x(a)` on a leg
//! joint is a hinge about the left-right axis. Because rotations say nothing about bone lengths, a
//! clip drives any dog whose skeleton has our 43-joint topology: the dog keeps its own offsets.
//!
//! # Root translation and retargeting
//! `root_translation` moves the root joint (the pelvis) away from its rest position, in model
//! space, in the units of the skeleton the clip was made on. A dog with a different build scales it
//! by the ratio of hip heights ([`Clip::sample_retargeted`]): a dachshund lying down lowers its
//! pelvis less far than a mastiff. `hip_height` is that of the source skeleton (see
//! [`crate::pose::kinematics::hip_height`]).

use glam::{Quat, Vec3};

use crate::pose::joints::{JOINT_COUNT, mirror};

/// One pose: root translation plus 43 local rotations relative to the rest pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Displacement of the root joint from its rest position (model space, metres).
    pub root_translation: Vec3,
    /// Local rotation of each joint relative to its rest orientation (root first).
    pub rotations: [Quat; JOINT_COUNT],
}

impl Pose {
    /// The rest pose: no translation, identity rotations.
    pub const REST: Pose = Pose { root_translation: Vec3::ZERO, rotations: [Quat::IDENTITY; JOINT_COUNT] };

    /// Interpolates between two poses: translation linearly, rotations by (shortest-arc) slerp.
    pub fn blend(&self, other: &Pose, s: f32) -> Pose {
        let mut rotations = [Quat::IDENTITY; JOINT_COUNT];
        for (j, r) in rotations.iter_mut().enumerate() {
            *r = self.rotations[j].slerp(other.rotations[j], s);
        }
        Pose { root_translation: self.root_translation.lerp(other.root_translation, s), rotations }
    }

    /// The mirror image across the sagittal plane (x -> -x): left and right joints swap, and each
    /// rotation is reflected (its axis keeps x and flips y and z).
    pub fn mirrored(&self) -> Pose {
        let reflect = |q: Quat| Quat::from_xyzw(q.x, -q.y, -q.z, q.w);
        let mut rotations = [Quat::IDENTITY; JOINT_COUNT];
        for (j, r) in rotations.iter_mut().enumerate() {
            *r = reflect(self.rotations[mirror(j)]);
        }
        let t = self.root_translation;
        Pose { root_translation: Vec3::new(-t.x, t.y, t.z), rotations }
    }

    /// This pose with its root translation scaled by `factor` (retargeting to another build).
    pub fn with_translation_scaled(mut self, factor: f32) -> Pose {
        self.root_translation *= factor;
        self
    }
}

/// The angle (radians) of the rotation taking `a` to `b`; accurate for tiny angles too (unlike an
/// arccosine of the dot product), and the same for `q` and `-q`.
pub fn rotation_distance(a: Quat, b: Quat) -> f32 {
    let d = a.conjugate() * b;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

/// What sampling does outside `[0, duration)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// Periodic: time wraps around and the last frame blends into the first (for cycles).
    Loop,
    /// Time is clamped to the first and last frames.
    Clamp,
}

/// A motion clip: poses at a fixed frame time.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    /// Short name (the BVH file stem for the bundled clips).
    pub name: String,
    /// Seconds between frames.
    pub frame_time: f32,
    /// Hip height of the skeleton the clip was made on (metres): the retargeting reference.
    pub hip_height: f32,
    /// The poses, one per frame (at least one).
    pub frames: Vec<Pose>,
}

impl Clip {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True when the clip has no frames (never for a clip read or authored here).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Length in seconds of one pass: `len * frame_time`, so that a looping clip's last frame
    /// blends back into the first over one frame time.
    pub fn duration(&self) -> f32 {
        self.frames.len() as f32 * self.frame_time
    }

    /// The pose at `time` seconds: frames are slerped; outside the clip, `wrap` decides.
    pub fn sample(&self, time: f32, wrap: Wrap) -> Pose {
        let n = self.frames.len();
        if n == 0 {
            return Pose::REST;
        }
        if n == 1 || !time.is_finite() || self.frame_time <= 0.0 {
            return self.frames[0].clone();
        }
        let f = time / self.frame_time;
        let (i, s) = match wrap {
            Wrap::Loop => {
                let f = f.rem_euclid(n as f32);
                let i = (f.floor() as usize).min(n - 1);
                (i, f - i as f32)
            }
            Wrap::Clamp => {
                let f = f.clamp(0.0, (n - 1) as f32);
                let i = (f.floor() as usize).min(n - 2);
                (i, f - i as f32)
            }
        };
        let next = if i + 1 == n { 0 } else { i + 1 };
        self.frames[i].blend(&self.frames[next], s.clamp(0.0, 1.0))
    }

    /// [`Clip::sample`] for a dog whose hip height is `target_hip_height`: the root translation is
    /// scaled by `target_hip_height / self.hip_height`; rotations are unchanged.
    pub fn sample_retargeted(&self, time: f32, wrap: Wrap, target_hip_height: f32) -> Pose {
        let pose = self.sample(time, wrap);
        if self.hip_height > 0.0 && target_hip_height.is_finite() {
            pose.with_translation_scaled(target_hip_height / self.hip_height)
        } else {
            pose
        }
    }

    /// The mirror image of the whole clip (left and right swapped), named `name`.
    pub fn mirrored(&self, name: impl Into<String>) -> Clip {
        Clip {
            name: name.into(),
            frame_time: self.frame_time,
            hip_height: self.hip_height,
            frames: self.frames.iter().map(Pose::mirrored).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::joint_index;

    fn clip_of(angles: &[f32]) -> Clip {
        let frames = angles
            .iter()
            .map(|&a| {
                let mut p = Pose::REST;
                p.rotations[1] = Quat::from_rotation_y(a);
                p.root_translation = Vec3::new(0.0, a, 0.0);
                p
            })
            .collect();
        Clip { name: "t".into(), frame_time: 0.5, hip_height: 0.5, frames }
    }

    fn angle_y(p: &Pose) -> f32 {
        let (axis, angle) = p.rotations[1].to_axis_angle();
        angle * axis.y.signum()
    }

    #[test]
    fn sampling_slerps_between_frames_and_wraps_or_clamps() {
        let c = clip_of(&[0.0, 0.4, 0.8]);
        assert!((angle_y(&c.sample(0.25, Wrap::Clamp)) - 0.2).abs() < 1e-5);
        assert!((c.sample(0.25, Wrap::Clamp).root_translation.y - 0.2).abs() < 1e-6);
        // Loop: between the last frame (t = 1.0) and the first (t = 1.5).
        assert!((angle_y(&c.sample(1.25, Wrap::Loop)) - 0.4).abs() < 1e-5);
        assert!((angle_y(&c.sample(1.5 + 0.25, Wrap::Loop)) - 0.2).abs() < 1e-5);
        assert!((angle_y(&c.sample(-0.25, Wrap::Loop)) - 0.4).abs() < 1e-5);
        assert!((angle_y(&c.sample(7.0, Wrap::Clamp)) - 0.8).abs() < 1e-5);
        assert!((angle_y(&c.sample(-3.0, Wrap::Clamp))).abs() < 1e-6);
        assert_eq!(c.duration(), 1.5);
    }

    #[test]
    fn retargeting_scales_only_the_translation() {
        let c = clip_of(&[0.0, 0.4]);
        let p = c.sample_retargeted(0.5, Wrap::Clamp, 0.25);
        assert!((p.root_translation.y - 0.2).abs() < 1e-6);
        assert!((angle_y(&p) - 0.4).abs() < 1e-5);
    }

    #[test]
    fn mirroring_swaps_sides_and_is_an_involution() {
        let mut p = Pose::REST;
        let l = joint_index("lArm").unwrap();
        let r = joint_index("rArm").unwrap();
        p.rotations[l] = Quat::from_euler(glam::EulerRot::ZXY, 0.3, -0.2, 0.5);
        p.rotations[0] = Quat::from_rotation_y(0.7);
        p.root_translation = Vec3::new(0.1, 0.2, 0.3);
        let m = p.mirrored();
        // A yaw to the left becomes a yaw to the right; a pure pitch stays.
        assert!(m.rotations[0].abs_diff_eq(Quat::from_rotation_y(-0.7), 1e-6));
        assert_eq!(m.root_translation, Vec3::new(-0.1, 0.2, 0.3));
        assert!(m.rotations[l].abs_diff_eq(Quat::IDENTITY, 1e-6));
        // The mirrored rotation acts on mirrored vectors as the original does.
        let v = Vec3::new(0.3, -0.4, 0.5);
        let mv = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
        assert!((m.rotations[r] * mv(v)).abs_diff_eq(mv(p.rotations[l] * v), 1e-6));
        assert_eq!(m.mirrored(), p);
    }
}
