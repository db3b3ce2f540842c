//! What the cage reads from the dog: its measures, in metres, from its morphology
//! ([`Measures`]), with the reference dog's that scale the anatomy's constants; and the joints
//! of its rest skeleton ([`joint`]).

use crate::model::build::morphology::Morphology;
use crate::pose::joints::{JOINT_COUNT, joint_index};
use glam::Vec3;

/// Withers height of the reference dog, metres: the default morphology's. A dog's reference
/// metres are metres times its withers height over this.
const REFERENCE_WITHERS: f32 = 0.57;

/// Head length of the reference dog, metres (0.377 of its withers height). A dog's
/// reference-head metres are metres times its head length over this.
const REFERENCE_HEAD: f32 = 0.215;

/// Paw length of the reference dog, metres (0.123 of its withers height).
pub(super) const REFERENCE_PAW: f32 = 0.07;

/// Chest width of the reference dog, as a ratio to its withers height.
const REFERENCE_CHEST_WIDTH: f32 = 0.47;

/// The part of the limbs' thickness that follows the dog's size alone.
const LIMB_SIZE_PART: f32 = 0.6;

/// The part of the limbs' thickness that also follows the chest width: a broad-chested dog has
/// heavy bones, a narrow one light bones. The two parts sum to 1 on the reference dog.
const LIMB_CHEST_PART: f32 = 0.4;

/// Skin and muscle over the spinous processes: the dorsal line's height above the spine joints.
const SKIN: f32 = 0.028;

/// The dog's measures that the cage is sized by, metres, from its morphology.
pub(super) struct Measures {
    /// Body scale: the withers height over the reference dog's.
    pub(super) s: f32,
    /// Head scale: the head length over the reference dog's.
    pub(super) sh: f32,
    /// Chest depth, withers to brisket.
    pub(super) depth: f32,
    /// Half-width of the ribcage.
    pub(super) chest_hw: f32,
    /// Half-width at the loin.
    pub(super) waist_hw: f32,
    /// Half-width over the hips.
    pub(super) hip_hw: f32,
    /// Radius at mid-neck.
    pub(super) neck_r: f32,
    /// Skull base to nose tip.
    pub(super) head_len: f32,
    /// Half-width of the skull at the cheeks.
    pub(super) head_hw: f32,
    /// Half-width of the muzzle.
    pub(super) muzzle_hw: f32,
    /// Stop to nose tip, as a ratio to the head length.
    pub(super) muzzle_length: f32,
    /// Drop from the forehead to the bridge of the muzzle.
    pub(super) stop: f32,
    /// Radius of the tail at its root.
    pub(super) tail_r: f32,
    /// Heel pad to toe tips.
    pub(super) paw_len: f32,
    /// The limbs' radii scale: the body scale, heavier with a broader chest.
    pub(super) limb: f32,
    /// Height of the dorsal line above the spine joints.
    pub(super) skin: f32,
    /// Tuck-up of the belly under the loin, 0 to 1.
    pub(super) tuck: f32,
    /// Ear carriage, 0 (erect) to 1 (drop).
    pub(super) ear_droop: f32,
}

impl Measures {
    /// The measures of the dog with morphology `m`.
    pub(super) fn new(m: &Morphology) -> Self {
        let h = m.withers_height;
        let s = h / REFERENCE_WITHERS;
        let chest_hw = 0.5 * m.chest_width * h;
        let waist_hw = chest_hw * m.waist_width;
        let head_len = m.head_length * h;
        let head_hw = 0.5 * m.head_width * head_len;
        Measures {
            s,
            sh: head_len / REFERENCE_HEAD,
            depth: m.chest_depth * h,
            chest_hw,
            waist_hw,
            hip_hw: 0.5 * (chest_hw + waist_hw),
            neck_r: 0.5 * m.neck_thickness * h,
            head_len,
            head_hw,
            muzzle_hw: head_hw * m.muzzle_width,
            muzzle_length: m.muzzle_length,
            stop: m.stop_depth * head_len,
            tail_r: 0.5 * m.tail_thickness * h,
            paw_len: m.paw_size * h,
            limb: s * (LIMB_SIZE_PART + LIMB_CHEST_PART * m.chest_width / REFERENCE_CHEST_WIDTH),
            skin: SKIN * s,
            tuck: m.tuck_up,
            ear_droop: m.ear_droop,
        }
    }
}

/// The joint called `name` of the rest skeleton `joints`.
pub(super) fn joint(joints: &[Vec3; JOINT_COUNT], name: &str) -> Vec3 {
    joints[joint_index(name).expect("known joint")]
}
