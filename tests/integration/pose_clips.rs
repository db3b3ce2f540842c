//! The bundled motion clips: the committed BVH files are what the authoring code writes, they read
//! back as the same clips, and the poses are physically sane on the neutral dog (paws on or above
//! the ground, no joint bending backwards, seamless loops).
//!
//! Regenerate the files after changing the authoring code with
//! `DYNADOG_REGEN_CLIPS=1 cargo test --release --test integration pose_clips::`.

use std::path::{Path, PathBuf};

use dynadog::pose::authoring::{CLIP_NAMES, all_clips, author, clip_text, write_clips};
use dynadog::pose::biovision::{ImportOptions, read_clip};
use dynadog::pose::clip::rotation_distance;
use dynadog::pose::joints::{JOINT_COUNT, joint_index, parent};
use dynadog::pose::{Clip, Skeleton};
use glam::{Affine3A, Vec3};

fn clip_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/clips")
}

fn positions(clip: &Clip) -> Vec<[Vec3; JOINT_COUNT]> {
    let sk = Skeleton::neutral();
    clip.frames.iter().map(|p| sk.joint_positions(p, Affine3A::IDENTITY)).collect()
}

const PADS: [&str; 4] = ["lHand", "rHand", "lFoot", "rFoot"];
const TOES: [&str; 4] = ["lFinger", "rFinger", "lToe", "rToe"];
const STANDING: [&str; 10] = [
    "walk",
    "trot",
    "gallop",
    "idle_weight_shift",
    "idle_tail_wag",
    "idle_look_around",
    "head_turn_left",
    "head_turn_right",
    "head_up",
    "head_down",
];

#[test]
fn committed_clips_are_what_the_code_writes() {
    let dir = clip_dir();
    if std::env::var_os("DYNADOG_REGEN_CLIPS").is_some() {
        write_clips(&dir).unwrap();
    }
    for clip in all_clips() {
        let path = dir.join(format!("{}.bvh", clip.name));
        let committed = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (regenerate with DYNADOG_REGEN_CLIPS=1)", path.display()));
        assert!(committed == clip_text(&clip), "{} differs from the authoring code", path.display());
    }
    // No stray files either.
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.path().file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    files.sort();
    let mut names: Vec<String> = CLIP_NAMES.iter().map(|s| s.to_string()).collect();
    names.sort();
    assert_eq!(files, names);
}

#[test]
fn committed_files_read_back_as_the_authored_clips() {
    for name in CLIP_NAMES {
        let clip = author(name).unwrap();
        let read = read_clip(clip_dir().join(format!("{name}.bvh")), &ImportOptions::dynadog()).unwrap();
        assert_eq!(read.clip.name, name);
        assert_eq!(read.clip.frame_time, clip.frame_time);
        assert_eq!(read.clip.len(), clip.len());
        assert!((read.clip.hip_height - clip.hip_height).abs() < 1e-5);
        let sk = Skeleton::neutral();
        for (j, p) in read.rest.iter().enumerate() {
            assert!((*p - sk.rest()[j]).length() < 2e-6, "{name}: rest joint {j}");
        }
        for (f, (a, b)) in clip.frames.iter().zip(&read.clip.frames).enumerate() {
            assert!((a.root_translation - b.root_translation).length() < 2e-6, "{name} frame {f}");
            for j in 0..JOINT_COUNT {
                let d = rotation_distance(a.rotations[j], b.rotations[j]);
                assert!(d < 2e-5, "{name} frame {f} joint {j}: {d} rad");
            }
        }
    }
}

#[test]
fn standing_and_moving_dogs_keep_their_paws_at_the_ground() {
    for name in STANDING {
        let frames = positions(&author(name).unwrap());
        for (pad, toe) in PADS.iter().zip(TOES) {
            let (p, t) = (joint_index(pad).unwrap(), joint_index(toe).unwrap());
            let lowest = frames.iter().map(|f| f[p].y.min(f[t].y)).fold(f32::INFINITY, f32::min);
            // Toe tips are 1 cm above the ground at rest: within a few mm of that, never below 0.
            assert!((-0.003..0.02).contains(&lowest), "{name}: lowest point of the {pad} paw at {lowest} m");
        }
    }
}

#[test]
fn sitting_and_lying_dogs_rest_on_or_above_the_ground() {
    for name in ["sit", "lie_sternal", "lie_side_left", "lie_side_right", "play_bow"] {
        let frames = positions(&author(name).unwrap());
        let lowest_paw = frames
            .iter()
            .flat_map(|f| PADS.iter().chain(&TOES).map(move |n| f[joint_index(n).unwrap()].y))
            .fold(f32::INFINITY, f32::min);
        assert!((-0.003..0.05).contains(&lowest_paw), "{name}: lowest paw joint at {lowest_paw} m");
        let lowest = frames.iter().flat_map(|f| f.iter().map(|p| p.y)).fold(f32::INFINITY, f32::min);
        assert!(lowest > -0.005, "{name}: a joint is {lowest} m under the ground");
        // The body is down: the pelvis well below its standing height (except in the bow).
        let pelvis = frames[0][0].y;
        if name != "play_bow" {
            assert!(pelvis < 0.3, "{name}: pelvis at {pelvis} m");
        }
    }
}

/// Signed interior angle at the middle joint `b` of `a`-`b`-`c`, about the joint's hinge axis,
/// oriented so the rest pose's angle is positive, in [0, 360).
fn hinge_angle(p: &[Vec3; JOINT_COUNT], axis: Vec3, a: usize, b: usize, c: usize, rest_sign: f32) -> f32 {
    let (u, v) = (p[a] - p[b], p[c] - p[b]);
    (rest_sign * axis.dot(u.cross(v)).atan2(u.dot(v)).to_degrees()).rem_euclid(360.0)
}

#[test]
fn leg_joints_never_bend_backwards() {
    let sk = Skeleton::neutral();
    // (middle joint, range of the interior angle measured on the rest pose's side): elbows,
    // stifles and hocks flex down to 20 degrees and stop short of straight. The carpus stands
    // 18 degrees past straight (dorsiflexed); it flexes through straight to the other side, so its
    // angle grows with flexion, up to 150 degrees of flexion, and hyperextends at most 50.
    let hinges = [
        ("lForearm", 20.0, 178.0),
        ("rForearm", 20.0, 178.0),
        ("lLowerLeg", 20.0, 178.0),
        ("rLowerLeg", 20.0, 178.0),
        ("lAnkle", 20.0, 178.0),
        ("rAnkle", 20.0, 178.0),
        ("lWrist", 130.0, 330.0),
        ("rWrist", 130.0, 330.0),
    ];
    let rest = sk.rest();
    for name in CLIP_NAMES {
        let clip = author(name).unwrap();
        for pose in &clip.frames {
            let w = sk.world_transforms(pose, Affine3A::IDENTITY);
            let p = sk.joint_positions(pose, Affine3A::IDENTITY);
            for (joint, lo, hi) in hinges {
                let b = joint_index(joint).unwrap();
                let (a, c) = (parent(b).unwrap(), b + 1);
                let rest_sign = Vec3::X.dot((rest[a] - rest[b]).cross(rest[c] - rest[b])).signum();
                let axis = w[b].matrix3 * glam::Vec3A::X;
                let angle = hinge_angle(&p, axis.into(), a, b, c, rest_sign);
                assert!((lo..hi).contains(&angle), "{name}: {joint} at {angle} degrees");
            }
        }
    }
}

#[test]
fn clips_loop_seamlessly() {
    for name in CLIP_NAMES {
        let frames = positions(&author(name).unwrap());
        let step = |a: &[Vec3; JOINT_COUNT], b: &[Vec3; JOINT_COUNT]| {
            a.iter().zip(b).map(|(p, q)| (*p - *q).length()).fold(0.0, f32::max)
        };
        let largest = frames.windows(2).map(|w| step(&w[0], &w[1])).fold(0.0, f32::max);
        let seam = step(frames.last().unwrap(), &frames[0]);
        assert!(seam <= 1.2 * largest + 1e-4, "{name}: the loop jumps {seam} m, frames move at most {largest} m");
    }
}
