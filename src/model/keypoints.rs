//! The dog's keypoints in the conventions of real datasets, by name: StanfordExtra's 24 slots
//! (Biggs et al. 2020; 20 labelled there, 4 more from Animal-Pose), Animal-Pose's 20 (Cao et al.
//! 2019) and AP-10K's 17 (Yu et al. 2021). Each slot is a surface landmark of the template or a
//! skeleton joint, so it follows both shape and pose.
//!
//! Anatomical reading of the names: a dog's "front knee" is the carpus (our wrist landmark), its
//! "back elbow" in Animal-Pose is the stifle (knee) and its "back knee" the hock; AP-10K's
//! shoulder and hip are the joints, its neck the base of the neck.

use super::dog::{DogModel, PosedDog};
use crate::pose::joints::joint_index;
use glam::Vec3;

/// Where a keypoint comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// A named surface landmark of the template.
    Landmark(&'static str),
    /// A skeleton joint.
    Joint(&'static str),
}

use Source::{Joint, Landmark};

/// A keypoint convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// StanfordExtra's 24 slots.
    StanfordExtra,
    /// Animal-Pose's 20.
    AnimalPose,
    /// AP-10K's 17.
    Ap10k,
}

/// StanfordExtra, in slot order.
pub const STANFORD_EXTRA: [(&str, Source); 24] = [
    ("left_front_paw", Landmark("lf_paw")),
    ("left_front_middle", Landmark("lf_wrist")),
    ("left_front_top", Landmark("lf_elbow")),
    ("left_rear_paw", Landmark("lh_paw")),
    ("left_rear_middle", Landmark("lh_hock")),
    ("left_rear_top", Landmark("lh_knee")),
    ("right_front_paw", Landmark("rf_paw")),
    ("right_front_middle", Landmark("rf_wrist")),
    ("right_front_top", Landmark("rf_elbow")),
    ("right_rear_paw", Landmark("rh_paw")),
    ("right_rear_middle", Landmark("rh_hock")),
    ("right_rear_top", Landmark("rh_knee")),
    ("tail_start", Landmark("tail_base")),
    ("tail_end", Landmark("tail_tip")),
    ("left_ear_base", Landmark("left_ear_base")),
    ("right_ear_base", Landmark("right_ear_base")),
    ("nose", Landmark("nose")),
    ("chin", Landmark("chin")),
    ("left_ear_tip", Landmark("left_ear_tip")),
    ("right_ear_tip", Landmark("right_ear_tip")),
    ("left_eye", Landmark("left_eye")),
    ("right_eye", Landmark("right_eye")),
    ("withers", Landmark("withers")),
    ("throat", Landmark("throat")),
];

/// Animal-Pose, in its order.
pub const ANIMAL_POSE: [(&str, Source); 20] = [
    ("L_Eye", Landmark("left_eye")),
    ("R_Eye", Landmark("right_eye")),
    ("L_EarBase", Landmark("left_ear_base")),
    ("R_EarBase", Landmark("right_ear_base")),
    ("Nose", Landmark("nose")),
    ("Throat", Landmark("throat")),
    ("TailBase", Landmark("tail_base")),
    ("Withers", Landmark("withers")),
    ("L_F_Elbow", Landmark("lf_elbow")),
    ("R_F_Elbow", Landmark("rf_elbow")),
    ("L_B_Elbow", Landmark("lh_knee")),
    ("R_B_Elbow", Landmark("rh_knee")),
    ("L_F_Knee", Landmark("lf_wrist")),
    ("R_F_Knee", Landmark("rf_wrist")),
    ("L_B_Knee", Landmark("lh_hock")),
    ("R_B_Knee", Landmark("rh_hock")),
    ("L_F_Paw", Landmark("lf_paw")),
    ("R_F_Paw", Landmark("rf_paw")),
    ("L_B_Paw", Landmark("lh_paw")),
    ("R_B_Paw", Landmark("rh_paw")),
];

/// AP-10K, in its order.
pub const AP10K: [(&str, Source); 17] = [
    ("L_Eye", Landmark("left_eye")),
    ("R_Eye", Landmark("right_eye")),
    ("Nose", Landmark("nose")),
    ("Neck", Joint("neck01")),
    ("Root of tail", Landmark("tail_base")),
    ("L_Shoulder", Joint("lArm")),
    ("L_Elbow", Landmark("lf_elbow")),
    ("L_F_Paw", Landmark("lf_paw")),
    ("R_Shoulder", Joint("rArm")),
    ("R_Elbow", Landmark("rf_elbow")),
    ("R_F_Paw", Landmark("rf_paw")),
    ("L_Hip", Joint("lLeg")),
    ("L_Knee", Landmark("lh_knee")),
    ("L_B_Paw", Landmark("lh_paw")),
    ("R_Hip", Joint("rLeg")),
    ("R_Knee", Landmark("rh_knee")),
    ("R_B_Paw", Landmark("rh_paw")),
];

impl Convention {
    /// Every convention, in the order labels list them.
    pub const ALL: [Convention; 3] = [Convention::StanfordExtra, Convention::AnimalPose, Convention::Ap10k];

    /// The name used in configs and label files.
    pub fn name(self) -> &'static str {
        match self {
            Convention::StanfordExtra => "stanford_extra",
            Convention::AnimalPose => "animal_pose",
            Convention::Ap10k => "ap10k",
        }
    }

    /// The convention called `name` (see [`Self::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Limbs to draw between keypoints, as 0-based slot pairs: each leg paw-middle-top, tail,
    /// ears, and the head to the body.
    pub fn limbs(self) -> Vec<[usize; 2]> {
        let names: &[[&str; 2]] = match self {
            Convention::StanfordExtra => &[
                ["left_front_paw", "left_front_middle"],
                ["left_front_middle", "left_front_top"],
                ["right_front_paw", "right_front_middle"],
                ["right_front_middle", "right_front_top"],
                ["left_rear_paw", "left_rear_middle"],
                ["left_rear_middle", "left_rear_top"],
                ["right_rear_paw", "right_rear_middle"],
                ["right_rear_middle", "right_rear_top"],
                ["tail_start", "tail_end"],
                ["left_ear_base", "left_ear_tip"],
                ["right_ear_base", "right_ear_tip"],
                ["nose", "chin"],
                ["withers", "tail_start"],
                ["throat", "withers"],
                ["left_front_top", "withers"],
                ["right_front_top", "withers"],
                ["left_rear_top", "tail_start"],
                ["right_rear_top", "tail_start"],
            ],
            Convention::AnimalPose => &[
                ["L_F_Paw", "L_F_Knee"],
                ["L_F_Knee", "L_F_Elbow"],
                ["R_F_Paw", "R_F_Knee"],
                ["R_F_Knee", "R_F_Elbow"],
                ["L_B_Paw", "L_B_Knee"],
                ["L_B_Knee", "L_B_Elbow"],
                ["R_B_Paw", "R_B_Knee"],
                ["R_B_Knee", "R_B_Elbow"],
                ["Withers", "TailBase"],
                ["Throat", "Withers"],
                ["Nose", "Throat"],
                ["L_Eye", "L_EarBase"],
                ["R_Eye", "R_EarBase"],
                ["L_F_Elbow", "Withers"],
                ["R_F_Elbow", "Withers"],
                ["L_B_Elbow", "TailBase"],
                ["R_B_Elbow", "TailBase"],
            ],
            Convention::Ap10k => &[
                ["L_F_Paw", "L_Elbow"],
                ["L_Elbow", "L_Shoulder"],
                ["R_F_Paw", "R_Elbow"],
                ["R_Elbow", "R_Shoulder"],
                ["L_B_Paw", "L_Knee"],
                ["L_Knee", "L_Hip"],
                ["R_B_Paw", "R_Knee"],
                ["R_Knee", "R_Hip"],
                ["Neck", "Root of tail"],
                ["Nose", "Neck"],
                ["L_Eye", "Nose"],
                ["R_Eye", "Nose"],
                ["L_Shoulder", "Neck"],
                ["R_Shoulder", "Neck"],
                ["L_Hip", "Root of tail"],
                ["R_Hip", "Root of tail"],
            ],
        };
        let slot = |n: &str| self.slots().iter().position(|(k, _)| *k == n);
        names.iter().filter_map(|[a, b]| Some([slot(a)?, slot(b)?])).collect()
    }

    /// The slots of the convention: (name, source).
    pub fn slots(self) -> &'static [(&'static str, Source)] {
        match self {
            Convention::StanfordExtra => &STANFORD_EXTRA,
            Convention::AnimalPose => &ANIMAL_POSE,
            Convention::Ap10k => &AP10K,
        }
    }
}

/// The 3D keypoints of a posed dog in a convention, in slot order; `None` for a slot whose
/// landmark the model lacks.
pub fn keypoints(model: &DogModel, dog: &PosedDog, convention: Convention) -> Vec<(&'static str, Option<Vec3>)> {
    resolve(
        convention,
        |l| model.landmarks.iter().position(|d| d.name == l).map(|i| dog.landmarks[i]),
        |j| Some(dog.joints[j]),
    )
}

/// The 3D keypoints of any dog in a convention, in slot order, from its landmarks by name and
/// its joints by index (`None` where the dog lacks one).
pub fn resolve(
    convention: Convention,
    landmark: impl Fn(&str) -> Option<Vec3>,
    joint: impl Fn(usize) -> Option<Vec3>,
) -> Vec<(&'static str, Option<Vec3>)> {
    convention
        .slots()
        .iter()
        .map(|&(name, src)| {
            let p = match src {
                Landmark(l) => landmark(l),
                Joint(j) => joint_index(j).and_then(&joint),
            };
            (name, p)
        })
        .collect()
}
