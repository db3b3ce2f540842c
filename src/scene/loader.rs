//! Builds a [`Scene`] from a scene file: reads the XML ([`super::xml`]), then builds every
//! top-level declaration in document order.
//!
//! A scene holds at most one `integrator` (default: `path` with its defaults), exactly one
//! `sensor`, any number of `shape`s and `emitter`s (at most one environment: `constant` or
//! `envmap`), and `bsdf`/`texture` declarations, which are built only when a shape refers to
//! them.

use super::assembled::Scene;
use super::xml;
use crate::camera::Perspective;
use crate::emitter::{self, AreaLight, Emitter};
use crate::error::{Error, Result};
use crate::film::FilmConfig;
use crate::params::LoadContext;
use crate::params::node::{Node, Value};
use crate::params::props::Props;
use crate::sampler::SamplerConfig;
use crate::scene::PathConfig;
use crate::shape::primitives;
use std::path::Path;
use std::sync::Arc;

/// Options that come from outside the file: `-D name=value` parameters.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `$name` substitutions, as Mitsuba's `-D name=value`.
    pub params: Vec<(String, String)>,
}

/// Loads a scene file.
pub fn load_file(path: &Path, opts: &LoadOptions) -> Result<Scene> {
    let root = xml::parse_file(path, &opts.params)?;
    build(&root)
}

/// Loads a scene from XML text; relative paths resolve against `base` (a file path).
pub fn load_string(xml: &str, base: &Path, opts: &LoadOptions) -> Result<Scene> {
    let root = xml::parse_str(xml, base, &opts.params)?;
    build(&root)
}

/// What a sensor declaration yields.
type SensorParts = (Perspective, FilmConfig, SamplerConfig);

/// Builds the scene a parsed `<scene>` describes.
pub fn build(root: &Arc<Node>) -> Result<Scene> {
    let props = Props::new(root);
    for kind in ["integrator", "sensor", "shape", "emitter", "bsdf", "texture"] {
        props.children(kind);
    }
    // Named top-level objects count as declarations too (Mitsuba ignores the names).
    let mut decls: Vec<&Arc<Node>> = root.children.iter().collect();
    for p in &root.props {
        if let Value::Object(_) = p.value
            && let Some(o) = props.object(&p.name)?
        {
            decls.push(o);
        }
    }
    // Plain properties, or a <film> outside a sensor, are errors.
    props.finish()?;

    let mut ctx = LoadContext::default();
    // Kept alive for the whole load: built BSDFs are cached by node address.
    let default_bsdfs = primitives::DefaultBsdfs::new(&root.loc);
    let mut integrator: Option<(PathConfig, &Arc<Node>)> = None;
    let mut sensor: Option<(SensorParts, &Arc<Node>)> = None;
    let mut meshes = Vec::new();
    let mut emitters: Vec<Emitter> = Vec::new();
    let mut environment: Option<usize> = None;

    for node in decls {
        match node.kind.as_str() {
            "integrator" => {
                if let Some((_, first)) = integrator {
                    return Err(Error::at(
                        &node.loc,
                        format!("a scene takes only one integrator (the first is at {})", first.loc),
                    ));
                }
                integrator = Some((PathConfig::from_node(node)?, node));
            }
            "sensor" => {
                if let Some((_, first)) = sensor {
                    return Err(Error::at(
                        &node.loc,
                        format!("dynadog renders one sensor per scene (the first is at {})", first.loc),
                    ));
                }
                sensor = Some((Perspective::from_node(node)?, node));
            }
            "shape" => {
                let built = primitives::from_node(node, &mut ctx, &default_bsdfs)?;
                let mut mesh = built.mesh;
                if let Some(e) = built.emitter {
                    let light = AreaLight::from_node(&e, meshes.len(), &mesh)?;
                    mesh.emitter = Some(emitters.len());
                    emitters.push(Emitter::Area(light));
                }
                meshes.push(mesh);
            }
            "emitter" => {
                let e = emitter::from_node(node, &mut ctx)?;
                if e.is_environment() {
                    if environment.is_some() {
                        return Err(Error::at(
                            &node.loc,
                            "a scene takes at most one environment emitter (constant or envmap)",
                        ));
                    }
                    environment = Some(emitters.len());
                }
                emitters.push(e);
            }
            // Built when a shape refers to them.
            "bsdf" | "texture" => {}
            _ => {
                return Err(Error::at(
                    &node.loc,
                    format!("{} cannot be declared at the top level of a scene", node.describe()),
                ));
            }
        }
    }

    let ((camera, film, sampler), _) =
        sensor.ok_or_else(|| Error::at(&root.loc, "the scene has no <sensor> (dynadog needs a perspective camera)"))?;
    Ok(Scene {
        meshes,
        emitters,
        environment,
        camera,
        film,
        sampler,
        integrator: integrator.map(|(c, _)| c).unwrap_or_default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::Analytic;

    const SENSOR: &str = r#"<sensor type="perspective"><float name="fov" value="45"/>
        <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="6"/></film></sensor>"#;

    fn load(body: &str) -> Result<Scene> {
        let xml = format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
        load_string(&xml, Path::new("/virtual/scene.xml"), &LoadOptions::default())
    }

    #[test]
    fn minimal_scene_uses_defaults() {
        let s = load(SENSOR).unwrap();
        assert_eq!(s.integrator, PathConfig::default());
        assert_eq!((s.film.width, s.film.height), (8, 6));
        assert!(s.meshes.is_empty() && s.emitters.is_empty() && s.environment.is_none());
    }

    #[test]
    fn structural_errors() {
        let cases = [
            ("", "scene.xml:1: the scene has no <sensor>"),
            (&format!("{SENSOR}\n{SENSOR}"), "scene.xml:4: dynadog renders one sensor"),
            (
                &format!("{SENSOR}<integrator type=\"path\"/>\n<integrator type=\"path\"/>"),
                "scene.xml:4: a scene takes only one integrator",
            ),
            (&format!("{SENSOR}<film type=\"hdrfilm\"/>"), "is not allowed inside scene"),
            (&format!("{SENSOR}<float name=\"x\" value=\"1\"/>"), "unreferenced property \"x\""),
            (&format!("{SENSOR}<shape type=\"teapot\"/>"), "unknown shape plugin \"teapot\""),
            (
                &format!("{SENSOR}\n<shape type=\"sphere\"><float name=\"radius\" value=\"-1\"/></shape>"),
                "scene.xml:4:",
            ),
            (
                &format!("{SENSOR}<shape type=\"obj\"><string name=\"filename\" value=\"nope.obj\"/></shape>"),
                "cannot read the mesh file",
            ),
            (&format!("{SENSOR}<shape type=\"obj\"/>"), "\"filename\" is missing"),
            (
                &format!(
                    "{SENSOR}<shape type=\"cube\"><transform name=\"to_world\"><scale z=\"0\"/></transform></shape>"
                ),
                "singular",
            ),
            (
                &format!("{SENSOR}<shape type=\"cube\"><emitter type=\"point\"/></shape>"),
                "cannot be attached to a shape",
            ),
            (
                &format!("{SENSOR}<shape type=\"cube\"><float name=\"radius\" value=\"1\"/></shape>"),
                "unreferenced property \"radius\"",
            ),
            (&format!("{SENSOR}<shape type=\"cube\"><shape type=\"cube\"/></shape>"), "is not allowed inside shape"),
        ];
        for (body, want) in cases {
            let e = load(body).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(e.contains(want), "{body}: got {e:?}, want {want:?}");
        }
    }

    // Needs the diffuse BSDF and the area emitter (built by other parts of the crate).
    #[test]
    fn shapes_share_referenced_bsdfs_and_get_area_lights() {
        let s = load(&format!(
            r#"{SENSOR}
            <bsdf type="diffuse" id="grey"><rgb name="reflectance" value="0.3"/></bsdf>
            <shape type="rectangle" id="floor"><ref id="grey"/></shape>
            <shape type="sphere"><ref name="bsdf" id="grey"/><point name="center" x="0" y="1" z="0"/>
                <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
            <shape type="cube"/>
            <shape type="disk"><boolean name="flip_normals" value="true"/></shape>
            <shape type="rectangle"><emitter type="area"/></shape>"#
        ))
        .unwrap();
        assert_eq!(s.meshes.len(), 5);
        // Without a BSDF: diffuse 0.5, but black on an emitter (as Mitsuba).
        let up = glam::Vec3::Z;
        assert!((s.meshes[2].bsdf.albedo(glam::Vec2::ZERO, up) - glam::Vec3::splat(0.5)).length() < 1e-6);
        assert_eq!(s.meshes[4].bsdf.albedo(glam::Vec2::ZERO, up), glam::Vec3::ZERO);
        assert_eq!(s.meshes[4].emitter, Some(1));
        assert_eq!(s.meshes[0].id.as_deref(), Some("floor"));
        assert!(Arc::ptr_eq(&s.meshes[0].bsdf, &s.meshes[1].bsdf));
        assert!(!Arc::ptr_eq(&s.meshes[0].bsdf, &s.meshes[2].bsdf));
        assert_eq!(s.meshes[1].emitter, Some(0));
        assert!(matches!(s.emitters[0], Emitter::Area(_)));
        assert!(matches!(s.meshes[1].analytic, Some(Analytic::Sphere { .. })));
        assert!(matches!(s.meshes[3].analytic, Some(Analytic::Disk { .. })));
        // A flipped disk faces -Z.
        let sp = s.meshes[3].surface(0, 0.3, 0.3, glam::Vec3::ZERO);
        assert!((sp.ng + glam::Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn rectangles_are_analytic_with_the_uv_and_normal_of_their_triangles() {
        let s = load(&format!(
            r#"{SENSOR}
            <shape type="rectangle"><transform name="to_world"><scale x="2" y="0.5"/>
                <rotate x="1" y="1" angle="40"/><translate x="1" z="-3"/></transform></shape>
            <shape type="rectangle"><boolean name="flip_normals" value="true"/></shape>"#
        ))
        .unwrap();
        for m in &s.meshes {
            assert!(matches!(m.analytic, Some(Analytic::Rectangle { .. })));
            for (i, t) in m.triangles.iter().enumerate() {
                let [a, b, c] = t.map(|v| v as usize);
                for (b1, b2) in [(0.2, 0.3), (0.7, 0.1), (0.0, 1.0)] {
                    let b0 = 1.0 - b1 - b2;
                    let p = m.positions[a] * b0 + m.positions[b] * b1 + m.positions[c] * b2;
                    let uv = m.uvs[a] * b0 + m.uvs[b] * b1 + m.uvs[c] * b2;
                    // What an analytic hit gets (triangle 0, no barycentrics) is the triangle's.
                    let sp = m.surface(0, 0.0, 0.0, p);
                    assert!((sp.uv - uv).length() < 1e-5, "uv {} against {uv}", sp.uv);
                    assert!((sp.ng - m.face_normal(i)).length() < 1e-6 && sp.ns == sp.ng);
                }
            }
        }
        assert!((s.meshes[1].surface(0, 0.0, 0.0, glam::Vec3::ZERO).ng + glam::Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn spheres_compute_uv_only_when_something_uses_it() {
        let s = load(&format!(
            r#"{SENSOR}
            <shape type="sphere"><bsdf type="diffuse"><rgb name="reflectance" value="0.3"/></bsdf></shape>
            <shape type="sphere"><bsdf type="twosided"><bsdf type="diffuse"/>
                <bsdf type="diffuse"><texture type="checkerboard" name="reflectance"/></bsdf></bsdf></shape>
            <shape type="sphere"><bsdf type="roughconductor"/></shape>
            <shape type="sphere"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>"#
        ))
        .unwrap();
        let uv = |i: usize| match s.meshes[i].analytic {
            Some(Analytic::Sphere { uv, .. }) => uv,
            _ => panic!("mesh {i} is not a sphere"),
        };
        assert_eq!([uv(0), uv(1), uv(2), uv(3)], [false, true, false, true]);
        // Without uv the sphere's surface is the same but for uv = (0, 0).
        let p = glam::Vec3::new(0.6, 0.0, 0.8);
        let sp = s.meshes[0].surface(0, 0.0, 0.0, p);
        assert_eq!((sp.ng, sp.ns, sp.uv), (p, p, glam::Vec2::ZERO));
        assert!(s.meshes[1].surface(0, 0.0, 0.0, p).uv != glam::Vec2::ZERO);
    }

    // Needs the constant emitter.
    #[test]
    fn one_environment_only() {
        let env = r#"<emitter type="constant"><rgb name="radiance" value="1"/></emitter>"#;
        let s = load(&format!("{SENSOR}{env}")).unwrap();
        assert_eq!(s.environment, Some(0));
        let e = load(&format!("{SENSOR}{env}\n{env}")).err().unwrap().to_string();
        assert!(e.contains("scene.xml:4:") && e.contains("at most one environment"), "{e}");
    }
}
