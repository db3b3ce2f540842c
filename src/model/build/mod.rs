//! `dynadog model build`: the model's bases, regenerated from the specs in the repo (the breed
//! library, the coat library and the template code), deterministically.
//!
//! 1. Every breed's mean and its drawn individuals become morphologies, and each one's template
//!    at the base level (same topology for all).
//! 2. One PCA over their stacked vertex and joint positions: the shape space; the library's
//!    skeletons fit the plausibility guard.
//! 3. The coats are baked over the default dog's atlas and a PCA over them is the texture space.
//! 4. Template topology (triangles, UVs, parts, skinning weights of the default dog, landmarks),
//!    both spaces and the library's skeletons go into one safetensors file.
//!
//! The template comes from a [`morphology::Morphology`]: its rest skeleton
//! ([`morphology::rest_joints`]), a quad cage of fixed connectivity ([`cage`]), Catmull–Clark
//! subdivision ([`subdivision`]), part labels ([`crate::model::parts`]), a UV atlas ([`uv`]),
//! skinning weights ([`weights`]) and landmarks ([`crate::model::landmarks`]), gathered by
//! [`template::build_template`]; [`crate::model::mesh_checks`] verifies the result and
//! [`export`] writes OBJ and Mitsuba preview scenes. The coats ([`coat`], over [`noise`]) are
//! baked into the atlas ([`bake`]). Nothing here runs when a dataset is made: the runtime
//! model ([`crate::model`]) reads the file this writes.

pub mod bake;
pub mod breeds;
pub mod cage;
pub mod coat;
pub mod export;
pub mod morphology;
pub mod noise;
pub mod quad_mesh;
pub mod subdivision;
pub mod template;
pub mod uv;
pub mod weights;

use self::bake::BakeTriangle;
use self::bake::bake_coats;
use self::breeds::{BreedLibrary, Proportions};
use self::coat::{Anatomy, COATS, Region};
use self::morphology::Morphology;
use self::template::{BASE_LEVEL, Template, build_template};
use crate::error::{Error, Result};
use crate::model::dog::FORMAT_VERSION;
use crate::model::parts::{PART_NAMES, Part};
use crate::model::shape_space::ShapeSpace;
use crate::model::tensor_file::{Data, TensorFile};
use crate::model::texture_space::{ATLAS_SIZE, TextureSpace};
use crate::pose::joints::{JOINT_COUNT, JOINT_NAMES, JOINT_PARENTS};
use glam::Vec3;
use rayon::prelude::*;
use serde_json::json;

/// Most shape components kept.
pub const MAX_SHAPE_COMPONENTS: usize = 32;

/// The template's morphology for a breed library entry: the library's proportions mapped onto
/// the template's parameters (clamped into the template's ranges; see each line).
pub fn morphology_of(p: &Proportions) -> Morphology {
    let d = Morphology::default();
    let m = Morphology {
        withers_height: p.height,
        body_length: p.length,
        // Withers to brisket: the library gives both the chest depth and the elbow height,
        // which nearly add up to the height; their mean is the robust estimate.
        chest_depth: 0.5 * (p.chest_depth + 1.0 - p.leg),
        hind_leg_ratio: d.hind_leg_ratio,
        chest_width: p.chest_width,
        tuck_up: p.tuck_up,
        // Sighthounds are narrow at the loin, bulldogs barely.
        waist_width: 1.0 - 0.35 * p.tuck_up,
        neck_length: p.neck,
        // The library's neck girth is relative to the chest width; the template's neck
        // thickness to the height (0.73 maps the Labrador's 0.7 x 0.45 to the default 0.23).
        neck_thickness: 0.73 * p.neck_girth * p.chest_width,
        // The library measures the head from the occiput, the template from the atlas joint:
        // 0.377 / 0.42 for the default.
        head_length: p.head * (d.head_length / 0.42),
        head_width: p.skull_width,
        muzzle_length: p.muzzle,
        muzzle_width: 0.55 + 0.3 * p.stop,
        stop_depth: 0.02 + 0.23 * p.stop,
        ear_droop: p.ear_droop,
        ear_size: p.ear_size,
        tail_length: p.tail,
        // The library's tail girth is relative to the chest width (0.51 maps 0.35 x 0.45 to 0.08).
        tail_thickness: 0.51 * p.tail_girth * p.chest_width,
        // The template's carriage runs from hanging (-1) to curled over the back (1).
        tail_carriage: if p.tail_curl > 0.3 { (0.7 * p.tail_carriage).max(p.tail_curl) } else { 0.7 * p.tail_carriage },
        paw_size: p.paw,
    };
    let clamped: Vec<f32> = m.to_array().iter().zip(Morphology::RANGES).map(|(v, r)| v.clamp(r.min, r.max)).collect();
    Morphology::from_array(clamped.try_into().expect("one value per parameter"))
}

/// The coat region of a template part.
pub fn region_of(part: Part) -> Region {
    use Part::*;
    match part {
        Head => Region::Head,
        Muzzle => Region::Muzzle,
        LeftEar | RightEar => Region::Ear,
        LeftEye | RightEye => Region::Eye,
        Neck => Region::Neck,
        Torso => Region::Torso,
        Tail => Region::Tail,
        LfUpper | RfUpper | LhUpper | RhUpper => Region::UpperLeg,
        LfLower | RfLower | LhLower | RhLower => Region::LowerLeg,
        LfPaw | RfPaw | LhPaw | RhPaw => Region::Paw,
        #[allow(unreachable_patterns)]
        _ => Region::Torso,
    }
}

/// The baking surface of a template: its triangles with atlas UVs, positions, normals and
/// regions. The nose is the front of the muzzle beyond the nose landmark's depth.
pub fn bake_triangles(t: &Template) -> Vec<BakeTriangle> {
    let normals = t.vertex_normals();
    let nose_z = t.landmark("nose").map(|l| {
        let [a, b, c] = t.triangles[l.triangle as usize].map(|i| t.positions[i as usize]);
        (a * l.bary[0] + b * l.bary[1] + c * l.bary[2]).z
    });
    t.triangles
        .iter()
        .zip(&t.uv_triangles)
        .zip(&t.parts)
        .map(|((tri, uvt), &part)| {
            let position = tri.map(|i| t.positions[i as usize]);
            let mut region = region_of(part);
            if region == Region::Muzzle
                && let Some(z) = nose_z
            {
                // The nose leather: the tip of the muzzle, within 2.5% of the head length.
                let reach = 0.025 * t.morphology.head_length * t.morphology.withers_height;
                if position.iter().all(|p| p.z > z - reach) {
                    region = Region::Nose;
                }
            }
            BakeTriangle {
                uv: uvt.map(|i| t.uvs[i as usize]),
                position,
                normal: tri.map(|i| normals[i as usize]),
                region,
            }
        })
        .collect()
}

/// The template of `m`, or, when it intersects itself (the template's cage cannot make every
/// combination of extreme proportions), of the nearest morphology towards the default dog that
/// does not: `m` is moved 10% of the way to the default at a time. Returns the template and
/// how far it was moved (0 = not at all).
pub fn clean_template(m: &Morphology) -> Result<(Template, f32)> {
    let d = Morphology::default().to_array();
    let a = m.to_array();
    for step in 0..=10 {
        let t = step as f32 / 10.0;
        let mixed: [f32; self::morphology::PARAM_COUNT] = std::array::from_fn(|k| a[k] + (d[k] - a[k]) * t);
        let tpl = build_template(&Morphology::from_array(mixed), BASE_LEVEL)?;
        if crate::model::mesh_checks::self_intersections(&tpl.positions, &tpl.triangles).is_empty() {
            return Ok((tpl, t));
        }
    }
    Err(Error::msg("even the default dog's template intersects itself"))
}

/// What `model build` made, for the report.
#[derive(Clone, Debug)]
pub struct BuildSummary {
    /// Dogs in the shape library (breed means and individuals).
    pub dogs: usize,
    /// Shape components kept, and the variance they explain.
    pub shape_components: (usize, f32),
    /// Texture components and the variance they explain.
    pub texture_components: (usize, f32),
    /// Vertices and triangles of the base template.
    pub template_size: (usize, usize),
    /// Library dogs whose proportions had to be moved towards the default to avoid a
    /// self-intersecting template, with how far (0..1).
    pub repaired: Vec<(String, f32)>,
}

/// Builds the model file's contents from a breed library.
pub fn build_model(lib: &BreedLibrary) -> Result<(TensorFile, BuildSummary)> {
    let individuals = lib.individuals();
    let templates: Vec<Result<(Template, f32)>> =
        individuals.par_iter().map(|(_, p)| clean_template(&morphology_of(p))).collect();
    let mut dogs = Vec::with_capacity(templates.len());
    let mut repaired = Vec::new();
    for ((b, _), t) in individuals.iter().zip(templates) {
        let (t, moved) = t.map_err(|e| Error::msg(format!("breed {}: {}", lib.breeds[*b].name, e.message)))?;
        if moved > 0.0 {
            repaired.push((lib.breeds[*b].name.clone(), moved));
        }
        dogs.push((*b, t));
    }
    let names: Vec<String> = lib.breeds.iter().map(|b| b.name.clone()).collect();
    let stacked: Vec<(usize, Vec<Vec3>, [Vec3; JOINT_COUNT])> =
        dogs.iter().map(|(b, t)| (*b, t.positions.clone(), t.joints)).collect();
    let shape = ShapeSpace::fit(&stacked, names, MAX_SHAPE_COMPONENTS);
    if shape.guard.is_none() {
        return Err(Error::msg("the breed library is too small to fit the plausibility guard"));
    }

    let reference = build_template(&Morphology::default(), BASE_LEVEL)?;
    let baked = bake_coats(&bake_triangles(&reference), &Anatomy::new(&reference.joints), ATLAS_SIZE);
    let names: Vec<&str> = COATS.iter().map(|c| c.name).collect();
    let texture = TextureSpace::fit(&names, &baked, ATLAS_SIZE);

    let mut file = TensorFile { metadata: json!({}), ..Default::default() };
    let (nv, nf) = (reference.positions.len(), reference.triangles.len());
    let i32s = |v: &[[u32; 3]]| Data::I32(v.iter().flatten().map(|&i| i as i32).collect());
    file.insert("template.faces", vec![nf, 3], i32s(&reference.triangles));
    file.insert(
        "template.uvs",
        vec![reference.uvs.len(), 2],
        Data::F32(reference.uvs.iter().flat_map(|p| p.to_array()).collect()),
    );
    file.insert("template.uv_faces", vec![nf, 3], i32s(&reference.uv_triangles));
    file.insert("template.parts", vec![nf], Data::U8(reference.parts.iter().map(|p| *p as u8).collect()));
    file.insert(
        "template.skin_joints",
        vec![nv, 4],
        Data::U16(reference.weights.iter().flat_map(|w| w.map(|p| p.0 as u16)).collect()),
    );
    file.insert(
        "template.skin_weights",
        vec![nv, 4],
        Data::F32(reference.weights.iter().flat_map(|w| w.map(|p| p.1)).collect()),
    );
    let nl = reference.landmarks.len();
    file.insert(
        "template.landmark_faces",
        vec![nl],
        Data::I32(reference.landmarks.iter().map(|l| l.triangle as i32).collect()),
    );
    file.insert(
        "template.landmark_bary",
        vec![nl, 3],
        Data::F32(reference.landmarks.iter().flat_map(|l| l.bary).collect()),
    );
    file.insert(
        "library.joints",
        vec![dogs.len(), JOINT_COUNT, 3],
        Data::F32(dogs.iter().flat_map(|(_, t)| t.joints.iter().flat_map(|p| p.to_array())).collect()),
    );
    file.insert("library.breed", vec![dogs.len()], Data::I32(dogs.iter().map(|(b, _)| *b as i32).collect()));
    shape.store(&mut file);
    texture.store(&mut file);
    let meta = &mut file.metadata;
    meta["format_version"] = json!(FORMAT_VERSION);
    meta["frame"] = json!("metres; +Y up; the dog faces +Z; its left is +X");
    meta["joint_names"] = json!(JOINT_NAMES.to_vec());
    meta["joint_parents"] = json!(JOINT_PARENTS.to_vec());
    meta["part_names"] = json!(PART_NAMES.to_vec());
    meta["landmark_names"] = json!(reference.landmarks.iter().map(|l| l.name).collect::<Vec<_>>());
    meta["template_level"] = json!(BASE_LEVEL);
    meta["shape_coefficients"] = json!("in standard deviations: x = mean + sum_i beta_i stddev_i components_i");
    meta["texture_coefficients"] =
        json!("T' = clamp(mean + sum_i beta_i stddev_i component_i, 0, 1), component = (q - 128) / 127 * scale");
    meta["breed_coats"] = json!(
        lib.breeds.iter().map(|b| (b.name.clone(), b.coats.clone())).collect::<std::collections::BTreeMap<_, _>>()
    );
    let summary = BuildSummary {
        dogs: dogs.len(),
        shape_components: (shape.len(), shape.pca.explained.iter().sum()),
        texture_components: (texture.len(), texture.explained.iter().sum()),
        template_size: (nv, nf),
        repaired,
    };
    Ok((file, summary))
}
