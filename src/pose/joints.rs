//! The 43-joint skeleton of RGBD-Dog / DynaDog (Kearney et al. 2020; Deane et al. 2021): joint
//! names, order and parents exactly as in their `skeleton.bvh`, so that motion recorded on that
//! skeleton drives our dog unchanged.
//!
//! Frame convention for the whole model (and for glTF export): metres, +Y up, the dog faces +Z,
//! so its left side is +X. The rest pose is the neutral standing pose with zero joint rotations.

use glam::Vec3;

/// Number of joints.
pub const JOINT_COUNT: usize = 43;

/// Joint names in skeleton order.
pub const JOINT_NAMES: [&str; JOINT_COUNT] = [
    "root",
    "spine01",
    "spine02",
    "lShoulder",
    "lArm",
    "lForearm",
    "lWrist",
    "lHand",
    "lFinger",
    "rShoulder",
    "rArm",
    "rForearm",
    "rWrist",
    "rHand",
    "rFinger",
    "neck01",
    "neck02",
    "neck03",
    "neck04",
    "head",
    "nose",
    "lEarInner",
    "lEarOuter",
    "rEarInner",
    "rEarOuter",
    "lLeg",
    "lLowerLeg",
    "lAnkle",
    "lFoot",
    "lToe",
    "rLeg",
    "rLowerLeg",
    "rAnkle",
    "rFoot",
    "rToe",
    "tailBase",
    "tail1",
    "tail2",
    "tail3",
    "tail4",
    "tail5",
    "tail6",
    "tailEnd",
];

/// Parent of each joint (-1 for the root). Every parent precedes its children.
pub const JOINT_PARENTS: [i8; JOINT_COUNT] = [
    -1, 0, 1, 2, 3, 4, 5, 6, 7, 2, 9, 10, 11, 12, 13, 2, 15, 16, 17, 18, 19, 19, 21, 19, 23, 0, 25, 26, 27, 28, 0, 30,
    31, 32, 33, 0, 35, 36, 37, 38, 39, 40, 41,
];

/// Index of the joint called `name`, if there is one.
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|&n| n == name)
}

/// The parent of joint `j`, or `None` for the root.
pub fn parent(j: usize) -> Option<usize> {
    usize::try_from(JOINT_PARENTS[j]).ok()
}

/// The mirror image of joint `j` across the sagittal plane (l <-> r); joints on the midline map
/// to themselves.
pub fn mirror(j: usize) -> usize {
    let name = JOINT_NAMES[j];
    let swapped = if let Some(rest) = name.strip_prefix('l') {
        format!("r{rest}")
    } else if let Some(rest) = name.strip_prefix('r') {
        format!("l{rest}")
    } else {
        return j;
    };
    joint_index(&swapped).unwrap_or(j)
}

/// Rest (neutral standing) joint positions of a medium dog, about 0.57 m at the withers, in model
/// space. A reference for authoring motion and for tests; each breed's own skeleton comes from the
/// shape model.
pub fn neutral_rest_joints() -> [Vec3; JOINT_COUNT] {
    // Left-side positions; right-side joints mirror them in x.
    let left_front = [
        (0.060, 0.500, 0.230), // lShoulder: top of the scapula
        (0.075, 0.400, 0.275), // lArm: shoulder joint
        (0.075, 0.290, 0.210), // lForearm: elbow
        (0.070, 0.095, 0.215), // lWrist: carpus
        (0.070, 0.035, 0.235), // lHand: metacarpal pad
        (0.070, 0.010, 0.275), // lFinger: toe tips
    ];
    let left_hind = [
        (0.075, 0.500, -0.270), // lLeg: hip
        (0.085, 0.330, -0.200), // lLowerLeg: stifle
        (0.075, 0.140, -0.320), // lAnkle: hock
        (0.070, 0.035, -0.295), // lFoot: metatarsal pad
        (0.070, 0.010, -0.255), // lToe: toe tips
    ];
    let mut p = [Vec3::ZERO; JOINT_COUNT];
    let v = |t: (f32, f32, f32)| Vec3::new(t.0, t.1, t.2);
    p[0] = v((0.0, 0.530, -0.250)); // root: pelvis
    p[1] = v((0.0, 0.550, -0.040));
    p[2] = v((0.0, 0.560, 0.170)); // withers / chest end of the spine
    for (k, &pos) in left_front.iter().enumerate() {
        p[3 + k] = v(pos);
        p[9 + k] = v((-pos.0, pos.1, pos.2));
    }
    p[15] = v((0.0, 0.590, 0.250));
    p[16] = v((0.0, 0.640, 0.290));
    p[17] = v((0.0, 0.695, 0.325));
    p[18] = v((0.0, 0.745, 0.350));
    p[19] = v((0.0, 0.780, 0.375)); // head: skull base
    p[20] = v((0.0, 0.715, 0.580)); // nose tip
    p[21] = v((0.045, 0.830, 0.385));
    p[22] = v((0.075, 0.900, 0.365));
    p[23] = v((-0.045, 0.830, 0.385));
    p[24] = v((-0.075, 0.900, 0.365));
    for (k, &pos) in left_hind.iter().enumerate() {
        p[25 + k] = v(pos);
        p[30 + k] = v((-pos.0, pos.1, pos.2));
    }
    // Tail: from the croup backwards, drooping gently.
    for k in 0..8 {
        let t = k as f32;
        p[35 + k] = v((0.0, 0.540 - 0.006 * t * t, -0.330 - 0.050 * t));
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_precede_children_and_names_are_unique() {
        for (j, name) in JOINT_NAMES.iter().enumerate() {
            if let Some(p) = parent(j) {
                assert!(p < j, "joint {j} has parent {p}");
            } else {
                assert_eq!(j, 0);
            }
            assert_eq!(joint_index(name), Some(j));
        }
    }

    #[test]
    fn table_matches_the_reference() {
        // The whole RGBD-Dog table (skeleton-and-keypoints.md): (name, parent or -1), in order.
        let table: [(&str, i32); JOINT_COUNT] = [
            ("root", -1),
            ("spine01", 0),
            ("spine02", 1),
            ("lShoulder", 2),
            ("lArm", 3),
            ("lForearm", 4),
            ("lWrist", 5),
            ("lHand", 6),
            ("lFinger", 7),
            ("rShoulder", 2),
            ("rArm", 9),
            ("rForearm", 10),
            ("rWrist", 11),
            ("rHand", 12),
            ("rFinger", 13),
            ("neck01", 2),
            ("neck02", 15),
            ("neck03", 16),
            ("neck04", 17),
            ("head", 18),
            ("nose", 19),
            ("lEarInner", 19),
            ("lEarOuter", 21),
            ("rEarInner", 19),
            ("rEarOuter", 23),
            ("lLeg", 0),
            ("lLowerLeg", 25),
            ("lAnkle", 26),
            ("lFoot", 27),
            ("lToe", 28),
            ("rLeg", 0),
            ("rLowerLeg", 30),
            ("rAnkle", 31),
            ("rFoot", 32),
            ("rToe", 33),
            ("tailBase", 0),
            ("tail1", 35),
            ("tail2", 36),
            ("tail3", 37),
            ("tail4", 38),
            ("tail5", 39),
            ("tail6", 40),
            ("tailEnd", 41),
        ];
        for (j, (name, p)) in table.iter().enumerate() {
            assert_eq!(JOINT_NAMES[j], *name, "joint {j}");
            assert_eq!(parent(j).map_or(-1, |p| p as i32), *p, "parent of {name}");
        }
    }

    #[test]
    fn mirror_is_an_involution_and_neutral_pose_is_symmetric() {
        let p = neutral_rest_joints();
        for j in 0..JOINT_COUNT {
            let m = mirror(j);
            assert_eq!(mirror(m), j);
            assert_eq!(parent(m), parent(j).map(mirror), "parent of the mirror of {}", JOINT_NAMES[j]);
            let q = p[m];
            assert!((p[j] - Vec3::new(-q.x, q.y, q.z)).length() < 1e-6, "{}", JOINT_NAMES[j]);
        }
        assert_eq!(mirror(joint_index("lEarInner").unwrap()), joint_index("rEarInner").unwrap());
        assert_eq!(mirror(joint_index("root").unwrap()), 0);
    }
}
