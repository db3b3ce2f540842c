//! Body parts of the template mesh: every face carries one, for part-segmentation labels, UV
//! charts and the skinning-weight neighbourhoods.

use crate::pose::joints::joint_index;

/// Number of parts.
pub const PART_COUNT: usize = 21;

/// A labelled region of the dog's surface. Left is the dog's left (+X).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Part {
    /// Skull, cheeks and forehead, back to the neck.
    Head = 0,
    /// Muzzle from the stop forward, with the nose.
    Muzzle,
    /// Left ear flap.
    LeftEar,
    /// Right ear flap.
    RightEar,
    /// Left eye (the visible eyeball inside the lids).
    LeftEye,
    /// Right eye.
    RightEye,
    /// Neck, from the chest to the skull.
    Neck,
    /// Trunk: chest, belly, back, rump.
    Torso,
    /// Tail.
    Tail,
    /// Left fore leg above the elbow.
    LfUpper,
    /// Left fore leg from the elbow to the paw.
    LfLower,
    /// Left fore paw.
    LfPaw,
    /// Right fore leg above the elbow.
    RfUpper,
    /// Right fore leg from the elbow to the paw.
    RfLower,
    /// Right fore paw.
    RfPaw,
    /// Left hind leg above the stifle (thigh).
    LhUpper,
    /// Left hind leg from the stifle to the paw.
    LhLower,
    /// Left hind paw.
    LhPaw,
    /// Right hind leg above the stifle.
    RhUpper,
    /// Right hind leg from the stifle to the paw.
    RhLower,
    /// Right hind paw.
    RhPaw,
}

impl Part {
    /// All parts, in label order (`Part::ALL[p as usize] == p`).
    pub const ALL: [Part; PART_COUNT] = [
        Part::Head,
        Part::Muzzle,
        Part::LeftEar,
        Part::RightEar,
        Part::LeftEye,
        Part::RightEye,
        Part::Neck,
        Part::Torso,
        Part::Tail,
        Part::LfUpper,
        Part::LfLower,
        Part::LfPaw,
        Part::RfUpper,
        Part::RfLower,
        Part::RfPaw,
        Part::LhUpper,
        Part::LhLower,
        Part::LhPaw,
        Part::RhUpper,
        Part::RhLower,
        Part::RhPaw,
    ];

    /// The label index.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The part with label `i`, if there is one.
    pub fn from_index(i: usize) -> Option<Part> {
        Part::ALL.get(i).copied()
    }

    /// Name used in label tables and file names (`lf_upper_leg`, `left_ear`, ...).
    pub fn name(self) -> &'static str {
        PART_NAMES[self.index()]
    }

    /// The part with this name, if there is one.
    pub fn from_name(name: &str) -> Option<Part> {
        PART_NAMES.iter().position(|&n| n == name).map(|i| Part::ALL[i])
    }

    /// The mirror image across the sagittal plane (left <-> right).
    pub fn mirror(self) -> Part {
        use Part::*;
        match self {
            LeftEar => RightEar,
            RightEar => LeftEar,
            LeftEye => RightEye,
            RightEye => LeftEye,
            LfUpper => RfUpper,
            LfLower => RfLower,
            LfPaw => RfPaw,
            RfUpper => LfUpper,
            RfLower => LfLower,
            RfPaw => LfPaw,
            LhUpper => RhUpper,
            LhLower => RhLower,
            LhPaw => RhPaw,
            RhUpper => LhUpper,
            RhLower => LhLower,
            RhPaw => LhPaw,
            other => other,
        }
    }

    /// Parts that share a boundary with this one in the template.
    pub fn neighbours(self) -> &'static [Part] {
        use Part::*;
        match self {
            Head => &[Muzzle, LeftEar, RightEar, LeftEye, RightEye, Neck],
            Muzzle => &[Head],
            LeftEar | RightEar | LeftEye | RightEye => &[Head],
            Neck => &[Head, Torso],
            Torso => &[Neck, Tail, LfUpper, RfUpper, LhUpper, RhUpper],
            Tail => &[Torso],
            LfUpper => &[Torso, LfLower],
            LfLower => &[LfUpper, LfPaw],
            LfPaw => &[LfLower],
            RfUpper => &[Torso, RfLower],
            RfLower => &[RfUpper, RfPaw],
            RfPaw => &[RfLower],
            LhUpper => &[Torso, LhLower],
            LhLower => &[LhUpper, LhPaw],
            LhPaw => &[LhLower],
            RhUpper => &[Torso, RhLower],
            RhLower => &[RhUpper, RhPaw],
            RhPaw => &[RhLower],
        }
    }

    /// The joints whose bones (joint to child) lie in this part: the skinning candidates.
    pub fn bones(self) -> Vec<usize> {
        use Part::*;
        let names: &[&str] = match self {
            Head | Muzzle | LeftEye | RightEye => &["head"],
            LeftEar => &["lEarInner"],
            RightEar => &["rEarInner"],
            Neck => &["neck01", "neck02", "neck03", "neck04"],
            Torso => &["root", "spine01", "spine02"],
            Tail => &["tailBase", "tail1", "tail2", "tail3", "tail4", "tail5", "tail6"],
            LfUpper => &["lShoulder", "lArm"],
            LfLower => &["lForearm", "lWrist"],
            LfPaw => &["lHand"],
            RfUpper => &["rShoulder", "rArm"],
            RfLower => &["rForearm", "rWrist"],
            RfPaw => &["rHand"],
            LhUpper => &["lLeg"],
            LhLower => &["lLowerLeg", "lAnkle"],
            LhPaw => &["lFoot"],
            RhUpper => &["rLeg"],
            RhLower => &["rLowerLeg", "rAnkle"],
            RhPaw => &["rFoot"],
        };
        names.iter().map(|n| joint_index(n).expect("part bone names are skeleton joints")).collect()
    }

    /// A distinct diffuse colour (linear RGB) for part-coloured previews.
    pub fn preview_colour(self) -> [f32; 3] {
        use Part::*;
        match self {
            Head => [0.75, 0.55, 0.30],
            Muzzle => [0.85, 0.75, 0.55],
            LeftEar | RightEar => [0.45, 0.25, 0.12],
            LeftEye | RightEye => [0.03, 0.03, 0.03],
            Neck => [0.70, 0.62, 0.20],
            Torso => [0.62, 0.42, 0.22],
            Tail => [0.35, 0.20, 0.35],
            LfUpper | RfUpper => [0.20, 0.45, 0.70],
            LfLower | RfLower => [0.25, 0.65, 0.45],
            LhUpper | RhUpper => [0.55, 0.25, 0.55],
            LhLower | RhLower => [0.70, 0.35, 0.30],
            LfPaw | RfPaw | LhPaw | RhPaw => [0.85, 0.85, 0.80],
        }
    }
}

/// Part names, in label order.
pub const PART_NAMES: [&str; PART_COUNT] = [
    "head",
    "muzzle",
    "left_ear",
    "right_ear",
    "left_eye",
    "right_eye",
    "neck",
    "torso",
    "tail",
    "lf_upper_leg",
    "lf_lower_leg",
    "lf_paw",
    "rf_upper_leg",
    "rf_lower_leg",
    "rf_paw",
    "lh_upper_leg",
    "lh_lower_leg",
    "lh_paw",
    "rh_upper_leg",
    "rh_lower_leg",
    "rh_paw",
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joints::mirror;

    #[test]
    fn table_is_consistent() {
        for (i, p) in Part::ALL.iter().enumerate() {
            assert_eq!(p.index(), i);
            assert_eq!(Part::from_name(p.name()), Some(*p));
            assert_eq!(p.mirror().mirror(), *p);
            // Neighbourhood is symmetric, and mirrors to the mirror's neighbourhood.
            for q in p.neighbours() {
                assert!(q.neighbours().contains(p), "{} / {}", p.name(), q.name());
                assert!(p.mirror().neighbours().contains(&q.mirror()));
            }
            let mb: Vec<usize> = p.bones().iter().map(|&j| mirror(j)).collect();
            assert_eq!(mb, p.mirror().bones(), "{}", p.name());
        }
    }
}
