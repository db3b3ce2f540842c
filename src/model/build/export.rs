//! Export of a template: Wavefront OBJ (whole, or one file per part) and a Mitsuba 3 preview
//! scene that shows the dog colour-coded by part, for the project's renderer.

use super::template::Template;
use crate::error::{Error, Result};
use crate::model::parts::Part;
use glam::Vec3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// OBJ text of the triangles `tris` of a template (positions, UVs, vertex normals), with
/// vertices renumbered to those used.
pub fn obj_text(t: &Template, tris: &[u32]) -> String {
    let normals = t.vertex_normals();
    let mut vmap = vec![u32::MAX; t.positions.len()];
    let mut tmap = vec![u32::MAX; t.uvs.len()];
    let (mut vs, mut ts) = (Vec::new(), Vec::new());
    let mut faces = Vec::with_capacity(tris.len());
    for &f in tris {
        let (tri, uvt) = (t.triangles[f as usize], t.uv_triangles[f as usize]);
        let mut corner = [(0u32, 0u32); 3];
        for i in 0..3 {
            let (v, u) = (tri[i] as usize, uvt[i] as usize);
            if vmap[v] == u32::MAX {
                vmap[v] = vs.len() as u32;
                vs.push(v);
            }
            if tmap[u] == u32::MAX {
                tmap[u] = ts.len() as u32;
                ts.push(u);
            }
            corner[i] = (vmap[v] + 1, tmap[u] + 1);
        }
        faces.push(corner);
    }
    let mut s = String::with_capacity(vs.len() * 80 + faces.len() * 40);
    s.push_str("# dynadog template\n");
    for &v in &vs {
        let p = t.positions[v];
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    for &v in &vs {
        let n = normals[v];
        let _ = writeln!(s, "vn {} {} {}", n.x, n.y, n.z);
    }
    for &u in &ts {
        let p = t.uvs[u];
        let _ = writeln!(s, "vt {} {}", p.x, p.y);
    }
    for c in faces {
        let _ = writeln!(s, "f {0}/{1}/{0} {2}/{3}/{2} {4}/{5}/{4}", c[0].0, c[0].1, c[1].0, c[1].1, c[2].0, c[2].1);
    }
    s
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::file(path, format!("cannot write: {e}")))
}

/// Writes the whole template as one OBJ.
pub fn write_obj(t: &Template, path: &Path) -> Result<()> {
    let all: Vec<u32> = (0..t.triangles.len() as u32).collect();
    write(path, &obj_text(t, &all))
}

/// Writes one OBJ per non-empty part into `dir` as `{stem}_{part}.obj`; returns them.
pub fn write_part_objs(t: &Template, dir: &Path, stem: &str) -> Result<Vec<(Part, PathBuf)>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    let mut out = Vec::new();
    for p in Part::ALL {
        let tris = t.part_triangles(p);
        if tris.is_empty() {
            continue;
        }
        let path = dir.join(format!("{stem}_{}.obj", p.name()));
        write(&path, &obj_text(t, &tris))?;
        out.push((p, path));
    }
    Ok(out)
}

/// Camera placement for a preview.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// From the dog's front left, slightly above.
    ThreeQuarter,
    /// From the dog's left, level.
    Side,
    /// From the front.
    Front,
}

/// The box a view frames: the whole dog, or for `head` only what lies ahead of the withers and
/// above the elbows.
fn frame_box(t: &Template, head: bool) -> (Vec3, Vec3) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let withers = t.joints[2];
    for p in &t.positions {
        if !head || (p.z > withers.z + 0.1 * withers.y && p.y > 1.05 * withers.y) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    (lo, hi)
}

/// A Mitsuba 3 scene showing the given part OBJs (file names relative to the scene), each in
/// its part colour, on a floor at y = `floor`, framed on the box `lo`..`hi`.
pub fn preview_scene(files: &[(Part, PathBuf)], lo: Vec3, hi: Vec3, floor: f32, view: View) -> String {
    let centre = (lo + hi) * 0.5;
    let radius = (hi - lo).length() * 0.5;
    let dir = match view {
        View::ThreeQuarter => Vec3::new(0.75, 0.35, 0.62),
        View::Side => Vec3::new(1.0, 0.12, 0.0),
        View::Front => Vec3::new(0.05, 0.15, 1.0),
    }
    .normalize();
    let fov: f32 = 32.0;
    // Fit the bounding sphere in the shorter (vertical) extent of a 16:9 frame.
    let half_v = ((0.5 * fov.to_radians()).tan() * 9.0 / 16.0).atan();
    let dist = radius / half_v.tan() * 0.72;
    let eye = centre + dir * dist;
    let mut s = String::new();
    let _ = writeln!(s, "<scene version=\"3.0.0\">");
    let _ = writeln!(
        s,
        "    <default name=\"spp\" value=\"64\"/>\n    <default name=\"res_x\" value=\"480\"/>\n    <default name=\"res_y\" value=\"270\"/>"
    );
    let _ = writeln!(s, "    <integrator type=\"path\"><integer name=\"max_depth\" value=\"6\"/></integrator>");
    let _ = writeln!(
        s,
        "    <sensor type=\"perspective\">\n        <float name=\"fov\" value=\"{fov}\"/>\n        <string name=\"fov_axis\" value=\"x\"/>\n        <transform name=\"to_world\"><lookat origin=\"{}, {}, {}\" target=\"{}, {}, {}\" up=\"0, 1, 0\"/></transform>\n        <film type=\"hdrfilm\"><integer name=\"width\" value=\"$res_x\"/><integer name=\"height\" value=\"$res_y\"/></film>\n        <sampler type=\"independent\"><integer name=\"sample_count\" value=\"$spp\"/></sampler>\n    </sensor>",
        eye.x, eye.y, eye.z, centre.x, centre.y, centre.z
    );
    let light = centre + Vec3::new(1.0, 3.0, 2.0) * radius;
    let _ = writeln!(
        s,
        "    <shape type=\"rectangle\">\n        <transform name=\"to_world\"><scale value=\"{}\"/><lookat origin=\"{}, {}, {}\" target=\"{}, {}, {}\" up=\"0, 1, 0\"/></transform>\n        <emitter type=\"area\"><rgb name=\"radiance\" value=\"6, 6, 6\"/></emitter>\n    </shape>",
        radius * 0.8,
        light.x,
        light.y,
        light.z,
        centre.x,
        centre.y,
        centre.z
    );
    let _ = writeln!(s, "    <emitter type=\"constant\"><rgb name=\"radiance\" value=\"0.45, 0.47, 0.5\"/></emitter>");
    let _ = writeln!(
        s,
        "    <shape type=\"rectangle\">\n        <transform name=\"to_world\"><rotate x=\"1\" angle=\"-90\"/><scale value=\"{}\"/><translate y=\"{floor}\"/></transform>\n        <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"0.6, 0.6, 0.6\"/></bsdf>\n    </shape>",
        radius * 20.0
    );
    for (p, path) in files {
        let c = p.preview_colour();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let _ = writeln!(
            s,
            "    <shape type=\"obj\">\n        <string name=\"filename\" value=\"{name}\"/>\n        <bsdf type=\"diffuse\"><rgb name=\"reflectance\" value=\"{}, {}, {}\"/></bsdf>\n    </shape>",
            c[0], c[1], c[2]
        );
    }
    s.push_str("</scene>\n");
    s
}

/// Writes per-part OBJs and a preview scene `{stem}.xml` into `dir`; returns the scene path.
pub fn write_preview(t: &Template, dir: &Path, stem: &str, view: View) -> Result<PathBuf> {
    write_preview_framed(t, dir, stem, view, false)
}

/// As [`write_preview`], framing the head alone when `head_close_up`.
pub fn write_preview_framed(t: &Template, dir: &Path, stem: &str, view: View, head_close_up: bool) -> Result<PathBuf> {
    let files = write_part_objs(t, dir, stem)?;
    let floor = t.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let (lo, hi) = frame_box(t, head_close_up);
    let path = dir.join(format!("{stem}.xml"));
    write(&path, &preview_scene(&files, lo, hi, floor, view))?;
    Ok(path)
}
