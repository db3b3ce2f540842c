//! Reading motion capture laid out like RGBD-Dog's `skeleton.bvh`: the 43 joints by name, in
//! centimetres, captured in a room frame where the dog faces +X, with bind offsets that are not
//! the neutral pose (the first frame is), a different Euler order, and extra End Sites and an
//! extra joint. The fixture is made here from a known clip, written as BVH text, read back, and
//! must give that clip and the neutral skeleton again.

use dynadog::pose::authoring::author;
use dynadog::pose::biovision::{Bvh, BvhJoint, Channel, ImportOptions, read_clip};
use dynadog::pose::clip::rotation_distance;
use dynadog::pose::joints::{JOINT_COUNT, JOINT_NAMES, neutral_rest_joints, parent};
use dynadog::pose::{Pose, Skeleton};
use glam::{Affine3A, EulerRot, Quat, Vec3};

/// World rest-relative rotations of a pose (model frame).
fn world_rotations(pose: &Pose) -> [Quat; JOINT_COUNT] {
    let mut g = [Quat::IDENTITY; JOINT_COUNT];
    for j in 0..JOINT_COUNT {
        g[j] = match parent(j) {
            Some(p) => g[p] * pose.rotations[j],
            None => pose.rotations[0],
        };
    }
    g
}

/// A capture of `frames` in RGBD-Dog's style; returns the BVH text.
fn rgbd_style_capture(frames: &[Pose]) -> String {
    let cm = 100.0;
    // Room frame: the dog faces +X there; `to_room` turns our +Z into the room's +X.
    let to_room = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let room_origin = Vec3::new(250.0, 3.0, -80.0);
    let rest = neutral_rest_joints();
    let rest_room: Vec<Vec3> = rest.iter().map(|&p| to_room * (cm * p) + room_origin).collect();
    // Bind orientations of the file's joints: arbitrary, so offsets are not the neutral pose.
    let bind: Vec<Quat> = (0..JOINT_COUNT)
        .map(|j| Quat::from_euler(EulerRot::ZYX, 0.3 * (j as f32).sin(), 0.2 * j as f32, -0.1 * j as f32))
        .collect();
    // Bind-pose world rotation of joint j is bind[j]; its offsets follow from the rest positions.
    let mut joints: Vec<BvhJoint> = (0..JOINT_COUNT)
        .map(|j| {
            let offset = match parent(j) {
                Some(p) => bind[p].inverse() * (rest_room[j] - rest_room[p]),
                None => Vec3::ZERO,
            };
            let channels =
                if j == 0 { vec![Channel::Xposition, Channel::Yposition, Channel::Zposition] } else { vec![] }
                    .into_iter()
                    .chain([Channel::Zrotation, Channel::Yrotation, Channel::Xrotation])
                    .collect();
            BvhJoint {
                name: JOINT_NAMES[j].to_string(),
                parent: parent(j),
                offset,
                channels,
                end_sites: vec![],
                line: 0,
            }
        })
        .collect();
    // End Sites on every leaf and a jaw joint the dog skeleton does not have (appended last, so
    // it must be written depth-first under the head).
    for j in [8, 14, 20, 22, 24, 29, 34, 42] {
        joints[j].end_sites.push(Vec3::new(0.0, 0.0, 3.0));
    }
    joints.push(BvhJoint {
        name: "jaw".into(),
        parent: Some(19),
        offset: Vec3::new(0.0, -4.0, 5.0),
        channels: vec![Channel::Zrotation, Channel::Yrotation, Channel::Xrotation],
        end_sites: vec![Vec3::new(0.0, 0.0, 8.0)],
        line: 0,
    });
    let mut values = Vec::new();
    for pose in std::iter::once(&Pose::REST).chain(frames) {
        let g = world_rotations(pose);
        // File world rotation: our world delta, expressed in the room, applied to the bind pose.
        let a: Vec<Quat> = (0..JOINT_COUNT).map(|j| to_room * g[j] * to_room.inverse() * bind[j]).collect();
        let mut v = Vec::new();
        for j in 0..JOINT_COUNT {
            if j == 0 {
                let root = to_room * (cm * (rest[0] + pose.root_translation)) + room_origin;
                v.extend_from_slice(&root.to_array());
            }
            let local = match parent(j) {
                Some(p) => a[p].inverse() * a[j],
                None => a[0],
            };
            let (z, y, x) = local.to_euler(EulerRot::ZYX);
            v.extend_from_slice(&[z.to_degrees(), y.to_degrees(), x.to_degrees()]);
        }
        // The jaw opens a little.
        v.extend_from_slice(&[0.0, 0.0, 7.5]);
        values.push(v);
    }
    Bvh { file: "capture.bvh".into(), joints, frame_time: 0.01, frames: values }.to_text()
}

#[test]
// Joints index several parallel arrays.
#[allow(clippy::needless_range_loop)]
fn rgbd_dog_style_capture_reads_as_the_captured_clip() {
    let walk = author("walk").unwrap();
    let frames = &walk.frames[..12];
    let text = rgbd_style_capture(frames);
    assert!(text.contains("JOINT jaw") && text.contains("End Site"));
    let dir = std::env::temp_dir().join(format!("dynadog-pose-bvh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("capture.bvh");
    std::fs::write(&path, &text).unwrap();
    let read = read_clip(&path, &ImportOptions::rgbd_dog()).unwrap();
    std::fs::remove_dir_all(&dir).ok();

    assert_eq!(read.clip.name, "capture");
    assert_eq!(read.clip.frame_time, 0.01);
    assert_eq!(read.clip.len(), frames.len() + 1);
    // The rest skeleton: the neutral dog in metres, facing +Z, its paws centred on the origin.
    let rest = neutral_rest_joints();
    let pads = [7, 13, 28, 33].map(|j| rest[j]).iter().sum::<Vec3>() / 4.0;
    for j in 0..JOINT_COUNT {
        let expect = rest[j] - Vec3::new(pads.x, 0.0, pads.z) + Vec3::new(0.0, 0.03, 0.0);
        assert!((read.rest[j] - expect).length() < 1e-5, "{}: {} vs {expect}", JOINT_NAMES[j], read.rest[j]);
    }
    assert!((read.clip.hip_height - walk.hip_height).abs() < 1e-5);
    // Frame 0 is the neutral pose; the others are the walk.
    for (f, (got, want)) in read.clip.frames.iter().zip(std::iter::once(&Pose::REST).chain(frames)).enumerate() {
        assert!((got.root_translation - want.root_translation).length() < 1e-5, "frame {f}");
        for j in 0..JOINT_COUNT {
            let d = rotation_distance(got.rotations[j], want.rotations[j]);
            assert!(d < 1e-4, "frame {f} {}: {d} rad", JOINT_NAMES[j]);
        }
    }
    // And it poses the dog as the walk does.
    let sk = Skeleton::neutral();
    let a = sk.joint_positions(&read.clip.frames[5], Affine3A::IDENTITY);
    let b = sk.joint_positions(&frames[4], Affine3A::IDENTITY);
    assert!(a.iter().zip(&b).all(|(p, q)| (*p - *q).length() < 1e-4));
}

#[test]
fn a_capture_missing_a_joint_names_it() {
    let text = rgbd_style_capture(&[]).replace("JOINT tail3", "JOINT tailThree");
    let e = Bvh::parse(&text, "capture.bvh").unwrap().to_clip("c", &ImportOptions::rgbd_dog()).unwrap_err();
    assert!(e.to_string().starts_with("capture.bvh: joint `tail3`"), "{e}");
}
