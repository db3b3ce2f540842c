//! glTF scenes through the library and the command line: small files written by the test
//! itself (JSON with base64 buffers) that exercise quantized and sparse accessors, morph
//! targets under a cubic-spline weights animation, skins, strips, cameras, lights and
//! materials, checked against hand-computed values; and bad input (truncated GLB, accessors
//! past their buffer, joints out of range, zero weights, NaN matrices, missing textures,
//! unknown nodes and animations): one line naming the file and the object, exit code 2, no
//! output file, never a panic.

use crate::common;

use base64::Engine;
use dynadog::emitter::Emitter;
use dynadog::scene::gltf::{Environment, GltfOptions, load};
use glam::Vec3;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A little-endian binary buffer with views appended 4-byte aligned.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8]) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        self.views.push(json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()}));
        self.bytes.extend_from_slice(data);
        self.views.len() - 1
    }
    fn f32s(&mut self, v: &[f32]) -> usize {
        self.view(&v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<_>>())
    }
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes `root` with `bin` as its one base64 buffer to `dir/name.gltf`.
fn write_gltf(dir: &Path, name: &str, mut root: Value, bin: Bin) -> PathBuf {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin.bytes)
    );
    root["asset"] = json!({"version": "2.0"});
    root["buffers"] = json!([{"byteLength": bin.bytes.len(), "uri": uri}]);
    root["bufferViews"] = Value::Array(bin.views);
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_string_pretty(&root).unwrap()).unwrap();
    path
}

/// One triangle in the z = 0 plane: positions as normalized u16 (KHR_mesh_quantization) with
/// a sparse accessor moving vertex 2, a morph target moving vertex 1 along +z, animated by
/// a CUBICSPLINE weights channel; a translated parent node.
fn quantized_morph_scene(dir: &Path) -> PathBuf {
    let mut bin = Bin::default();
    // (0,0,0), (1,0,0) and (0,1,0) as u16 / 65535 (padded to 8 bytes per element).
    let mut pos = Vec::new();
    for p in [[0u16, 0, 0], [65535, 0, 0], [0, 65535, 0]] {
        for c in p {
            pos.extend(c.to_le_bytes());
        }
        pos.extend([0, 0]);
    }
    let pos_view = bin.view(&pos);
    bin.views[pos_view]["byteStride"] = json!(8);
    // Sparse: vertex 2 becomes (0, 0.5, 0) (u16 32768 / 65535).
    let idx_view = bin.view(&[2u8]);
    let val_view = bin.view(&[0, 0, 0, 128, 0, 0]);
    let indices_view = bin.view(&[0u8, 1, 2]);
    let target_view = bin.f32s(&[0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]);
    let times_view = bin.f32s(&[0.0, 2.0]);
    // Keys [in, value, out]: t = 0 value 0 out-tangent 1; t = 2 value 1 in-tangent 0.
    let weights_view = bin.f32s(&[9.0, 0.0, 1.0, 0.0, 1.0, 9.0]);
    let root = json!({
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": "parent", "translation": [0.0, 0.0, -3.0], "children": [1]},
            {"name": "tri", "mesh": 0}
        ],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0},
            "indices": 1,
            "targets": [{"POSITION": 2}]
        }], "weights": [0.0]}],
        "accessors": [
            {"bufferView": pos_view, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0],
             "sparse": {"count": 1, "indices": {"bufferView": idx_view, "componentType": 5121},
                        "values": {"bufferView": val_view}}},
            {"bufferView": indices_view, "componentType": 5121, "count": 3, "type": "SCALAR"},
            {"bufferView": target_view, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 2.0]},
            {"bufferView": times_view, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [2.0]},
            {"bufferView": weights_view, "componentType": 5126, "count": 6, "type": "SCALAR"}
        ],
        "animations": [{"name": "bend", "samplers": [{"input": 3, "output": 4, "interpolation": "CUBICSPLINE"}],
                        "channels": [{"sampler": 0, "target": {"node": 1, "path": "weights"}}]}],
        "materials": [],
    });
    write_gltf(dir, "quantized_morph", root, bin)
}

fn posed_positions(path: &Path, time: Option<f32>) -> Vec<Vec3> {
    let opts = GltfOptions { time, lookat: Some((Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO)), ..Default::default() };
    let s = load(path, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.scene.meshes.len(), 1);
    s.scene.meshes[0].positions.clone()
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn quantized_sparse_positions_and_cubic_spline_morph_weights() {
    let dir = common::scratch("gltf", "quantized");
    let path = quantized_morph_scene(&dir);
    // No animation: mesh weight 0; the sparse value replaces vertex 2; the parent moves z.
    let p = posed_positions(&path, None);
    assert!(close(p[0], Vec3::new(0.0, 0.0, -3.0)), "{p:?}");
    assert!(close(p[1], Vec3::new(1.0, 0.0, -3.0)), "{p:?}");
    assert!(close(p[2], Vec3::new(0.0, 32768.0 / 65535.0, -3.0)), "{p:?}");
    // t = 1 s: the cubic spline gives weight 0.75 (hand-computed in the animation unit test),
    // so vertex 1 moves 0.75 * 2 along z.
    let p = posed_positions(&path, Some(1.0));
    assert!(close(p[1], Vec3::new(1.0, 0.0, -3.0 + 1.5)), "{p:?}");
    // t = 0.5 s: weight 0.4375.
    let p = posed_positions(&path, Some(0.5));
    assert!(close(p[1], Vec3::new(1.0, 0.0, -3.0 + 0.875)), "{p:?}");
}

/// A two-joint skinned strip of two quads bending at its middle joint (rotation about z by
/// 90 degrees), a camera, a spot and a point light, a red double-sided material, an emissive
/// one.
fn skinned_scene(dir: &Path, edit: impl FnOnce(&mut Value, &mut Bin)) -> PathBuf {
    const H: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let mut bin = Bin::default();
    // Vertices along x at 0, 1, 2 (two rows, y = 0.2 and y = 0), as a triangle strip.
    let pos: Vec<f32> = vec![0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 1.0, 0.2, 0.0, 1.0, 0.0, 0.0, 2.0, 0.2, 0.0, 2.0, 0.0, 0.0];
    let pos_view = bin.f32s(&pos);
    let joints: Vec<u8> = (0..6).flat_map(|v| if v < 4 { [0, 0, 0, 0] } else { [1, 0, 0, 0] }).collect();
    let joints_view = bin.view(&joints);
    let weights_view = bin.f32s(&(0..6).flat_map(|_| [1.0f32, 0.0, 0.0, 0.0]).collect::<Vec<_>>());
    // Inverse bind matrices: joint 0 at the origin, joint 1 at x = 1.
    let mut ibm = glam::Mat4::IDENTITY.to_cols_array().to_vec();
    ibm.extend(glam::Mat4::from_translation(Vec3::new(-1.0, 0.0, 0.0)).to_cols_array());
    let ibm_view = bin.f32s(&ibm);
    let emit_view = bin.f32s(&[5.0, 5.0, 0.0, 5.0, 5.5, 0.0, 5.5, 5.0, 0.0]);
    let mut root = json!({
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"nodes": [0, 2, 3, 4, 5, 6]}],
        "nodes": [
            {"name": "arm_root", "children": [1]},
            {"name": "elbow", "translation": [1.0, 0.0, 0.0], "rotation": [0.0, 0.0, H, H]},
            {"name": "arm", "mesh": 0, "skin": 0, "translation": [100.0, 0.0, 0.0]},
            {"name": "cam", "camera": 0, "translation": [1.0, 0.5, 4.0]},
            {"name": "spot", "translation": [0.0, 3.0, 0.0], "rotation": [-H, 0.0, 0.0, H],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "bulb", "translation": [1.0, 1.0, 2.0], "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"name": "glow", "mesh": 1}
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "aspectRatio": 2.0, "znear": 0.05}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "spot", "color": [1.0, 0.5, 0.25], "intensity": 4.0,
             "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
            {"type": "point", "intensity": 2.0}
        ]}},
        "skins": [{"joints": [0, 1], "inverseBindMatrices": 3}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}, "mode": 5, "material": 0}]},
            {"primitives": [{"attributes": {"POSITION": 4}, "material": 1}]}
        ],
        "materials": [
            {"name": "red", "doubleSided": true,
             "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1.0], "metallicFactor": 0.0}},
            {"name": "lamp", "emissiveFactor": [2.0, 2.0, 2.0]}
        ],
        "accessors": [
            {"bufferView": pos_view, "componentType": 5126, "count": 6, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [2.0, 0.2, 0.0]},
            {"bufferView": joints_view, "componentType": 5121, "count": 6, "type": "VEC4"},
            {"bufferView": weights_view, "componentType": 5126, "count": 6, "type": "VEC4"},
            {"bufferView": ibm_view, "componentType": 5126, "count": 2, "type": "MAT4"},
            {"bufferView": emit_view, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [5.0, 5.0, 0.0], "max": [5.5, 5.5, 0.0]}
        ]
    });
    edit(&mut root, &mut bin);
    write_gltf(dir, "skinned", root, bin)
}

#[test]
fn skins_strips_cameras_lights_and_materials() {
    let dir = common::scratch("gltf", "skinned");
    let path = skinned_scene(&dir, |_, _| {});
    let s = load(&path, &GltfOptions { width: 200, ..Default::default() }).unwrap_or_else(|e| panic!("{e}"));
    let scene = &s.scene;
    // The skinned mesh ignores its node's translation (100 in x): the first quad stays put,
    // the last two vertices turn 90 degrees about z around the elbow at x = 1.
    let arm = &scene.meshes[0];
    assert_eq!(arm.id.as_deref(), Some("arm"));
    assert!(close(arm.positions[1], Vec3::ZERO) && close(arm.positions[2], Vec3::new(1.0, 0.2, 0.0)));
    assert!(close(arm.positions[4], Vec3::new(0.8, 1.0, 0.0)), "{:?}", arm.positions);
    assert!(close(arm.positions[5], Vec3::new(1.0, 1.0, 0.0)), "{:?}", arm.positions);
    // A strip of 6 vertices is 4 triangles, every other one re-wound so that all keep the
    // first one's orientation; the unbent first quad faces +z (counter-clockwise). (The bent
    // quad folds, as rigid weights at a 90 degree bend do.)
    assert_eq!(arm.triangles, vec![[0, 1, 2], [2, 1, 3], [2, 3, 4], [4, 3, 5]]);
    for t in &arm.triangles[..2] {
        let [a, b, c] = t.map(|i| arm.positions[i as usize]);
        let n = (b - a).cross(c - a);
        assert!(n.z > 0.0 || n.length() < 1e-6, "triangle {t:?} faces {n}");
    }
    // No normals in the file: flat shading.
    assert!(arm.normals.is_empty());
    // The camera: aspect 2 gives 200 x 100, its position is the node's.
    assert_eq!((scene.film.width, scene.film.height), (200, 100));
    assert!(close(scene.camera.origin(), Vec3::new(1.0, 0.5, 4.0)));
    assert!((scene.camera.tan_half_y - 0.4f32.tan()).abs() < 1e-6);
    // Lights: the spot points down (-z turned by -90 degrees about x), the emissive triangle
    // is an area light, and with lights present there is no default environment.
    let spot = scene.emitters.iter().find_map(|e| if let Emitter::Spot(s) = e { Some(s) } else { None }).unwrap();
    assert!(close(spot.direction, Vec3::NEG_Y) && close(spot.intensity, Vec3::new(4.0, 2.0, 1.0)));
    assert!((spot.cos_outer - 0.6f32.cos()).abs() < 1e-6);
    assert!(
        scene.emitters.iter().any(|e| matches!(e, Emitter::Point(p) if close(p.position, Vec3::new(1.0, 1.0, 2.0))))
    );
    assert!(scene.emitters.iter().any(|e| matches!(e, Emitter::Area(a) if close(a.radiance, Vec3::splat(2.0)))));
    assert!(scene.environment.is_none());
    // Double-sided red: the same reflectance from both sides.
    let bsdf = &arm.bsdf;
    let (up, down) = (Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0));
    let front = bsdf.eval(glam::Vec2::ZERO, up, Vec3::new(0.3, 0.0, 0.95).normalize());
    let back = bsdf.eval(glam::Vec2::ZERO, down, Vec3::new(0.3, 0.0, -0.95).normalize());
    assert!(front.x > 0.1 && (front - back).abs().max_element() < 1e-6, "{front} {back}");
    // --mask by subtree: "arm_root" holds no mesh; "arm" does.
    assert_eq!(s.mask_ids(&["arm".into()]).unwrap(), vec!["arm".to_string()]);
    assert!(s.mask_ids(&["arm_root".into()]).unwrap().is_empty());
    assert!(s.mask_ids(&["nope".into()]).unwrap_err().to_string().contains("no node is called \"nope\""));
    // An environment on request; the default one when the file has no lights.
    let lit =
        load(&path, &GltfOptions { environment: Some(Environment::Constant(Vec3::splat(0.5))), ..Default::default() })
            .unwrap();
    assert!(lit.scene.environment.is_some());
}

#[test]
fn the_command_line_renders_a_gltf_with_a_node_mask() {
    let dir = common::scratch("gltf", "cli");
    let path = skinned_scene(&dir, |_, _| {});
    let out = dir.join("arm.exr");
    let st = common::exe()
        .args(["render", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--spp", "4", "--size", "64x32"])
        .args(["--mask", "arm", "--env", "0.2", "--quiet"])
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let img = dynadog::output::exr::read_exr(&out).unwrap();
    assert_eq!((img.width, img.height), (64, 32));
    let mask = img.channel("mask.Y").unwrap();
    let alpha = img.channel("A").unwrap();
    // Some pixels are the arm; the emissive triangle (not under "arm") is seen but not masked.
    assert!(mask.iter().any(|&m| m > 0.5));
    assert!(mask.iter().zip(alpha).all(|(&m, &a)| m <= a + 1e-6));
    assert!(img.planes.iter().flatten().all(|v| v.is_finite()));
}

/// Runs `dynadog render` on `path`; it must fail with exit code 2, one line naming the file
/// and containing `what`, and leave no output.
fn cli_refuses(path: &Path, extra: &[&str], what: &str) {
    let out = path.with_extension("out.exr");
    let r = common::exe()
        .args(["render", path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--spp", "1", "--quiet"])
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{}: {err}", path.display());
    assert_eq!(err.trim().lines().count(), 1, "not one line: {err}");
    assert!(err.contains(&path.display().to_string()), "does not name the file: {err}");
    assert!(err.contains(what), "expected \"{what}\" in: {err}");
    assert!(!err.contains("panick"), "{err}");
    assert!(!out.exists(), "an output was written");
}

/// The skinned test scene with `edit` applied, saved as `NAME.gltf`, must be refused by the
/// CLI with one line containing `what`.
fn refuses_edited(dir: &Path, name: &str, what: &str, edit: impl FnOnce(&mut Value, &mut Bin)) {
    let p = skinned_scene(dir, edit);
    let file = dir.join(format!("{name}.gltf"));
    std::fs::rename(&p, &file).unwrap();
    cli_refuses(&file, &[], what);
}

/// `image` as the base colour texture of the skinned scene's material.
fn textured_with(r: &mut Value, image: Value) {
    r["images"] = json!([image]);
    r["textures"] = json!([{"source": 0}]);
    r["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
}

#[test]
fn a_file_that_is_not_gltf_is_one_line_naming_it() {
    let dir = common::scratch("gltf", "bad-file");
    // A truncated GLB (the project's own dog, cut in half).
    let glb =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/reference/dachshund_trot.glb")).unwrap();
    let cut = dir.join("truncated.glb");
    std::fs::write(&cut, &glb[..glb.len() / 2]).unwrap();
    cli_refuses(&cut, &[], "truncated GLB");
    // Not even a header.
    let tiny = dir.join("tiny.glb");
    std::fs::write(&tiny, b"glTF\x02\x00").unwrap();
    cli_refuses(&tiny, &[], "truncated GLB");
    // JSON that is not glTF.
    let junk = dir.join("junk.gltf");
    std::fs::write(&junk, "{\"asset\": 3").unwrap();
    cli_refuses(&junk, &[], "not a valid glTF");
    // A missing file.
    cli_refuses(&dir.join("absent.glb"), &[], "cannot read");
}

#[test]
fn bad_gltf_data_is_one_line_naming_the_file_and_the_object() {
    let dir = common::scratch("gltf", "bad-data");
    refuses_edited(&dir, "long_accessor", "accessor 0 (POSITION of mesh 0 primitive 0)", |r, _| {
        r["accessors"][0]["count"] = json!(60)
    });
    // Joint 7 in a skin of two.
    refuses_edited(&dir, "joint_range", "the skin has 2 joints", |r, b| {
        r["accessors"][1]["bufferView"] = json!(b.view(&[7u8, 0, 0, 0].repeat(6)));
    });
    refuses_edited(&dir, "zero_weights", "vertex 0 has skin weights [0.0, 0.0, 0.0, 0.0]", |r, b| {
        r["accessors"][2]["bufferView"] = json!(b.f32s(&[0.0; 24]));
    });
    // NaN in an inverse bind matrix (JSON has no NaN; binary data can).
    refuses_edited(&dir, "nan_matrix", "inverseBindMatrices of skin 0", |r, b| {
        let mut m = glam::Mat4::IDENTITY.to_cols_array().to_vec();
        m[5] = f32::NAN;
        m.extend(glam::Mat4::IDENTITY.to_cols_array());
        r["accessors"][3]["bufferView"] = json!(b.view(&f32_bytes(&m)));
    });
    // A count of 2^32 is refused before its 64 GB are allocated (the process used to abort).
    refuses_edited(&dir, "huge_count", "its count 4294967296 does not fit its data", |r, _| {
        r["accessors"][2]["count"] = json!(4_294_967_296u64)
    });
    // What the glTF crate's validation lets through and its readers would unwrap (each found
    // by mutating the project's dog GLB): an animation channel with an unknown target path or
    // node.
    for (name, target, what) in [
        ("bad_path", json!({"node": 1, "path": "rotationinf"}), "animation 0 channel 0: unknown target path"),
        ("bad_node", json!({"node": 9, "path": "rotation"}), "animation 0 channel 0: target node 9 does not exist"),
    ] {
        refuses_edited(&dir, name, what, |r, _| {
            r["animations"] =
                json!([{"channels": [{"sampler": 0, "target": target}], "samplers": [{"input": 0, "output": 2}]}]);
        });
    }
}

#[test]
fn bad_gltf_images_are_one_line_naming_the_file_and_the_image() {
    let dir = common::scratch("gltf", "bad-image");
    // A missing file, a corrupt embedded image, and (let through by the glTF crate's
    // validation) an image without a source or without the mimeType a bufferView needs.
    for (name, image, what) in [
        ("missing_texture", json!({"uri": "no%20such.png"}), "image 0: cannot read"),
        ("corrupt_texture", json!({"uri": "data:image/png;base64,aGVsbG8="}), "material 0: image 0"),
        ("no_source", json!({"mimeType": "image/png"}), "image 0 has neither a uri nor a bufferView"),
        ("no_mime", json!({"bufferView": 0}), "image 0 is in a bufferView but has no mimeType"),
    ] {
        refuses_edited(&dir, name, what, |r, _| textured_with(r, image));
    }
}

#[test]
fn unknown_names_and_indices_on_the_command_line_are_one_line() {
    let dir = common::scratch("gltf", "bad-options");
    let ok = skinned_scene(&dir, |_, _| {});
    cli_refuses(&ok, &["--mask", "tail"], "no node is called \"tail\"");
    cli_refuses(&ok, &["--animation", "gallop"], "the file has no animations");
    cli_refuses(&ok, &["--camera", "3"], "--camera 3: the scene has 1 camera");
    let q = quantized_morph_scene(&dir);
    cli_refuses(&q, &["--animation", "gallop"], "no such animation (it has: bend)");
}

/// A Lambertian quad facing +z (base colour 0.5, KHR_materials_specular factor 0) under a
/// directional light of irradiance 2 arriving from 30 degrees towards +x, with a normal map
/// whose every texel tilts the normal 30 degrees towards +u (= +x here: MikkTSpace's tangent).
/// Closed form: L = 0.5 / pi * 2 * cos(angle between the mapped normal and the light), with
/// the mapped normal decoded from the 8-bit texel; without the map, cos 30.
fn normal_mapped_quad(dir: &Path, with_map: bool) -> PathBuf {
    let mut bin = Bin::default();
    let pos = bin.f32s(&[-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0]);
    let nrm = bin.f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let uv = bin.f32s(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let idx = bin.view(&[0u8, 1, 2, 0, 2, 3]);
    let (s15, c15) = (15f32.to_radians().sin(), 15f32.to_radians().cos());
    let mut root = json!({
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_specular"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "quad", "mesh": 0},
            {"name": "sun", "rotation": [0.0, s15, 0.0, c15], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        ],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 2.0}]}},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0},
                       "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}],
        "accessors": [
            {"bufferView": pos, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": nrm, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": uv, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": idx, "componentType": 5121, "count": 6, "type": "SCALAR"}
        ]
    });
    if with_map {
        let img = image::RgbImage::from_pixel(2, 2, image::Rgb(NORMAL_TEXEL));
        let mut png = std::io::Cursor::new(Vec::new());
        img.write_to(&mut png, image::ImageFormat::Png).unwrap();
        let uri =
            format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png.into_inner()));
        root["images"] = json!([{"uri": uri}]);
        root["textures"] = json!([{"source": 0}]);
        root["materials"][0]["normalTexture"] = json!({"index": 0});
    }
    write_gltf(dir, if with_map { "normal_mapped" } else { "plain" }, root, bin)
}

/// sin 30 and cos 30 encoded as 8-bit (2 c - 1 = value).
const NORMAL_TEXEL: [u8; 3] = [191, 128, 238];

/// Renders `path` at `side x side` pixels, 4 spp, from (0, 0, 3) looking at the origin.
fn render_front_view(path: &Path, side: u32) -> dynadog::film::FilmImage {
    let opts = GltfOptions {
        lookat: Some((Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO)),
        width: side,
        height: Some(side),
        spp: 4,
        ..Default::default()
    };
    let s = load(path, &opts).unwrap_or_else(|e| panic!("{e}"));
    dynadog::render::render(&s.scene, &Default::default()).unwrap()
}

/// Mean and spread (max - min) of the red channel over columns `xs` and rows `ys`.
fn red_stats(img: &dynadog::film::FilmImage, xs: std::ops::Range<usize>, ys: std::ops::Range<usize>) -> (f32, f32) {
    let (r, w) = (img.channel("R").unwrap(), img.width as usize);
    let v: Vec<f32> = ys.flat_map(|y| xs.clone().map(move |x| r[y * w + x])).collect();
    let (lo, hi) = v.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    (v.iter().sum::<f32>() / v.len() as f32, hi - lo)
}

#[test]
fn a_normal_map_tilts_the_shading_normal_as_the_closed_form_says() {
    let dir = common::scratch("gltf", "normal_map");
    let centre = |path: &Path| red_stats(&render_front_view(path, 32), 12..20, 12..20);
    let light = Vec3::new(30f32.to_radians().sin(), 0.0, 30f32.to_radians().cos());
    let m = Vec3::from_array(NORMAL_TEXEL.map(|c| 2.0 * c as f32 / 255.0 - 1.0)).normalize();
    let expected_mapped = 0.5 / std::f32::consts::PI * 2.0 * m.dot(light);
    let expected_plain = 0.5 / std::f32::consts::PI * 2.0 * light.z;
    let (mapped, spread_m) = centre(&normal_mapped_quad(&dir, true));
    let (plain, spread_p) = centre(&normal_mapped_quad(&dir, false));
    println!("normal-mapped {mapped:.5} (closed form {expected_mapped:.5}), plain {plain:.5} ({expected_plain:.5})");
    // Direct light only, on a uniform quad: noise-free up to float rounding.
    assert!(spread_m < 1e-5 && spread_p < 1e-5, "not uniform: {spread_m} {spread_p}");
    assert!((mapped - expected_mapped).abs() < 1e-4 * expected_mapped, "{mapped} vs {expected_mapped}");
    assert!((plain - expected_plain).abs() < 1e-4 * expected_plain, "{plain} vs {expected_plain}");
}

/// A front quad (z = 0, base colour 0.5) whose left half is cut out by alphaMode MASK (a 2x1
/// RGBA texture, nearest filtering: alpha 0 left, 1 right), before a larger back quad
/// (z = -1, base colour 0.25), both Lambertian, under a directional light of irradiance 2
/// from 30 degrees towards +x. Through the hole the camera sees the back quad; the shadow of
/// the solid half falls on it 0.577 to the left; the cut-out half casts none.
fn cutout_scene(dir: &Path, mode: &str) -> PathBuf {
    let mut bin = Bin::default();
    let quad = |z: f32, h: f32| vec![-h, -h, z, h, -h, z, h, h, z, -h, h, z];
    let front = bin.f32s(&quad(0.0, 1.0));
    let back = bin.f32s(&quad(-1.0, 2.0));
    let nrm = bin.f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let uv = bin.f32s(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let idx = bin.view(&[0u8, 1, 2, 0, 2, 3]);
    let img = image::RgbaImage::from_raw(2, 1, vec![128, 128, 128, 0, 128, 128, 128, 255]).unwrap();
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let uri = format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png.into_inner()));
    let (s15, c15) = (15f32.to_radians().sin(), 15f32.to_radians().cos());
    let lambert = json!({"KHR_materials_specular": {"specularFactor": 0.0}});
    let root = json!({
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_specular"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"name": "front", "mesh": 0},
            {"name": "back", "mesh": 1},
            {"name": "sun", "rotation": [0.0, s15, 0.0, c15], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        ],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 2.0}]}},
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 2, "TEXCOORD_0": 3}, "indices": 4, "material": 0}]},
            {"primitives": [{"attributes": {"POSITION": 1, "NORMAL": 2, "TEXCOORD_0": 3}, "indices": 4, "material": 1}]}
        ],
        "images": [{"uri": uri}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "textures": [{"source": 0, "sampler": 0}],
        "materials": [
            {"alphaMode": mode, "extensions": lambert,
             "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "baseColorTexture": {"index": 0}, "metallicFactor": 0.0}},
            {"extensions": lambert, "pbrMetallicRoughness": {"baseColorFactor": [0.25, 0.25, 0.25, 1.0], "metallicFactor": 0.0}}
        ],
        "accessors": [
            {"bufferView": front, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": back, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2.0, -2.0, -1.0], "max": [2.0, 2.0, -1.0]},
            {"bufferView": nrm, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": uv, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": idx, "componentType": 5121, "count": 6, "type": "SCALAR"}
        ]
    });
    write_gltf(dir, &format!("cutout_{mode}"), root, bin)
}

#[test]
fn alpha_mask_lets_camera_and_shadow_rays_through() {
    let dir = common::scratch("gltf", "cutout");
    // Mean red over pixels x0..x1 of rows 30..34.
    let mean = |img: &dynadog::film::FilmImage, x0: usize, x1: usize| red_stats(img, x0..x1, 30..34).0;
    let cos30 = 30f32.to_radians().cos();
    let lit_back = 0.25 / std::f32::consts::PI * 2.0 * cos30;
    // 8-bit sRGB 128 decoded, the front's colour.
    let grey = dynadog::math::spectrum::srgb_to_linear(128.0 / 255.0);
    let lit_front = grey / std::f32::consts::PI * 2.0 * cos30;
    let mask = render_front_view(&cutout_scene(&dir, "MASK"), 64);
    let opaque = render_front_view(&cutout_scene(&dir, "OPAQUE"), 64);
    // Pixel 9..12 looks through the front at x = -0.75 onto the back at x = -1: lit, since its
    // shadow ray crosses the front at x = -0.42, in the hole. Pixel 24..26 sees the back at
    // x = -0.33, in the shadow of the solid half. Pixels 44..52 see the solid half.
    let (hole_lit, hole_shadow, solid) = (mean(&mask, 9, 12), mean(&mask, 24, 26), mean(&mask, 44, 52));
    println!(
        "MASK: through the hole {hole_lit:.5} (closed form {lit_back:.5}), in the shadow {hole_shadow:.5}, solid half {solid:.5} ({lit_front:.5})"
    );
    assert!((hole_lit - lit_back).abs() < 1e-4 * lit_back, "{hole_lit} vs {lit_back}");
    assert!(hole_shadow.abs() < 1e-6, "{hole_shadow}");
    assert!((solid - lit_front).abs() < 1e-4 * lit_front, "{solid} vs {lit_front}");
    // Opaque: the same pixels see the front quad, lit.
    for (x0, x1) in [(9, 12), (24, 26)] {
        let v = mean(&opaque, x0, x1);
        assert!((v - lit_front).abs() < 1e-4 * lit_front, "opaque {v} vs {lit_front}");
    }
}

/// An emissive quad (emissiveFactor 2, black and non-reflecting: without lights the file gets
/// the default environment) whose emissiveTexture (nearest
/// filtering) is grey 64 on the left half and (255, 128, 0) on the right: seen directly, each
/// half shows exactly 2 x its texel decoded from sRGB.
#[test]
fn an_emissive_texture_multiplies_the_emission() {
    let dir = common::scratch("gltf", "emissive");
    let mut bin = Bin::default();
    let pos = bin.f32s(&[-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0]);
    let uv = bin.f32s(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let idx = bin.view(&[0u8, 1, 2, 0, 2, 3]);
    let img = image::RgbImage::from_raw(2, 1, vec![64, 64, 64, 255, 128, 0]).unwrap();
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let uri = format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png.into_inner()));
    let root = json!({
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "panel", "mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
        "images": [{"uri": uri}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "textures": [{"source": 0, "sampler": 0}],
        "extensionsUsed": ["KHR_materials_specular"],
        "materials": [{"emissiveFactor": [2.0, 2.0, 2.0], "emissiveTexture": {"index": 0},
                       "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}},
                       "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}],
        "accessors": [
            {"bufferView": pos, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": uv, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": idx, "componentType": 5121, "count": 6, "type": "SCALAR"}
        ]
    });
    let path = write_gltf(&dir, "emissive", root, bin);
    let img = render_front_view(&path, 64);
    let srgb = |c: u8| dynadog::math::spectrum::srgb_to_linear(c as f32 / 255.0);
    let (left, right) = (2.0 * srgb(64), [2.0, 2.0 * srgb(128), 0.0]);
    for (name, xs, want) in [("left", 16..24, [left; 3]), ("right", 40..48, right)] {
        for (c, &w) in ["R", "G", "B"].iter().zip(&want) {
            let plane = img.channel(c).unwrap();
            let v: Vec<f32> = (28..36).flat_map(|y| xs.clone().map(move |x| plane[y * 64 + x])).collect();
            let mean = v.iter().sum::<f32>() / v.len() as f32;
            assert!((mean - w).abs() <= 1e-4 * w.max(1e-3), "{name} {c}: {mean} vs {w}");
        }
    }
}

/// A node given by a matrix (a mirror in x and a translation), a mesh of two primitives with
/// two materials, a scale channel, and skin weights that do not sum to one.
#[test]
fn matrices_primitives_scale_channels_and_unnormalised_weights() {
    let dir = common::scratch("gltf", "matrix");
    let mut bin = Bin::default();
    let tri_a = bin.f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let tri_b = bin.f32s(&[0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0]);
    let times = bin.f32s(&[0.0, 1.0]);
    let scales = bin.f32s(&[1.0, 1.0, 1.0, 3.0, 3.0, 3.0]);
    // Joints 0 and 1 with weights 2 and 2 (renormalised to 0.5 each).
    let joints = bin.view(&[0u8, 1, 0, 0].repeat(3));
    let weights = bin.f32s(&[2.0, 2.0, 0.0, 0.0].repeat(3));
    let ibm = bin.f32s(&[glam::Mat4::IDENTITY.to_cols_array(), glam::Mat4::IDENTITY.to_cols_array()].concat());
    let mirror =
        glam::Mat4::from_translation(Vec3::new(5.0, 0.0, 0.0)) * glam::Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let root = json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "mirrored", "mesh": 0, "matrix": mirror.to_cols_array()},
            {"name": "j0"},
            {"name": "j1", "translation": [0.0, 10.0, 0.0]},
            {"name": "skinned", "mesh": 1, "skin": 0}
        ],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 6}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0}, "material": 0}, {"attributes": {"POSITION": 1}, "material": 1}]},
            {"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 4, "WEIGHTS_0": 5}}]}
        ],
        "materials": [{"name": "a"}, {"name": "b", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0]}}],
        "animations": [{"samplers": [{"input": 2, "output": 3}], "channels": [{"sampler": 0, "target": {"node": 1, "path": "scale"}}]}],
        "accessors": [
            {"bufferView": tri_a, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": tri_b, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 1.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": times, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]},
            {"bufferView": scales, "componentType": 5126, "count": 2, "type": "VEC3"},
            {"bufferView": joints, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": weights, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": ibm, "componentType": 5126, "count": 2, "type": "MAT4"}
        ]
    });
    let path = write_gltf(&dir, "matrix", root, bin);
    let opts =
        GltfOptions { time: Some(0.5), lookat: Some((Vec3::new(0.0, 0.0, 9.0), Vec3::ZERO)), ..Default::default() };
    let s = load(&path, &opts).unwrap_or_else(|e| panic!("{e}"));
    let m = &s.scene.meshes;
    assert_eq!(m.len(), 3, "two primitives of the mirrored mesh and the skinned one");
    // The matrix mirrors x and moves by 5: (1, 0, 0) lands at (4, 0, 0); the winding turns
    // over so the triangle still faces the way its mirrored geometry does.
    assert!(close(m[0].positions[1], Vec3::new(4.0, 0.0, 0.0)) && close(m[1].positions[0], Vec3::new(5.0, 0.0, 1.0)));
    let [a, b, c] = m[0].triangles[0].map(|i| m[0].positions[i as usize]);
    assert!((b - a).cross(c - a).z > 0.0, "mirrored triangle wound clockwise");
    // Each primitive has its own material: b's base colour.
    let albedo = m[1].bsdf.albedo(glam::Vec2::ZERO, Vec3::Z);
    assert!(close(albedo, Vec3::new(0.2, 0.4, 0.6)), "{albedo}");
    // Skinned: joint 0 scaled by 2 at t = 0.5 (linear from 1 to 3), joint 1 moved up 10,
    // each with weight 2 / 4: p = 0.5 (2 p) + 0.5 (p + (0, 10, 0)).
    let p = m[2].positions[1];
    assert!(close(p, Vec3::new(0.5 * 2.0 + 0.5 * 1.0, 5.0, 0.0)), "{p}");
}
