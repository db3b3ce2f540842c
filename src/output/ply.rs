//! PLY output: a triangle mesh as `binary_little_endian` (positions, and normals and UVs when
//! the mesh has them), the format Mitsuba's `ply` shape and [`crate::shape::ply`] read.

use crate::error::{Error, Result};
use crate::shape::Mesh;
use std::io::Write;
use std::path::Path;

/// Writes the geometry of `mesh` to `path`, atomically.
pub fn write_ply(mesh: &Mesh, path: &Path) -> Result<()> {
    let (n, t) = (mesh.positions.len(), mesh.triangles.len());
    let normals = mesh.normals.len() == n && n > 0;
    let uvs = mesh.uvs.len() == n && n > 0;
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
    );
    if normals {
        header += "property float nx\nproperty float ny\nproperty float nz\n";
    }
    if uvs {
        header += "property float u\nproperty float v\n";
    }
    header += &format!("element face {t}\nproperty list uchar int vertex_indices\nend_header\n");
    let mut bytes = header.into_bytes();
    let mut put = |floats: &[f32]| bytes.extend(floats.iter().flat_map(|f| f.to_le_bytes()));
    for i in 0..n {
        put(&mesh.positions[i].to_array());
        if normals {
            put(&mesh.normals[i].to_array());
        }
        if uvs {
            put(&mesh.uvs[i].to_array());
        }
    }
    for tri in &mesh.triangles {
        bytes.push(3);
        bytes.extend(tri.iter().flat_map(|&v| (v as i32).to_le_bytes()));
    }
    super::atomic_write(path, |tmp| {
        std::fs::File::create(tmp)
            .and_then(|mut f| f.write_all(&bytes))
            .map_err(|e| Error::file(path, format!("cannot write PLY: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec2, Vec3};

    #[test]
    fn the_reader_gets_back_every_bit() {
        let dir = std::env::temp_dir().join(format!("dynadog-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut mesh = crate::accel::testing::quad_mesh(0.25);
        mesh.positions[1] = Vec3::new(1.0 / 3.0, -2.5e-7, 7.0);
        mesh.normals = vec![Vec3::new(0.0, 0.6, 0.8); 4];
        mesh.uvs = vec![Vec2::new(0.1, 0.9), Vec2::X, Vec2::ONE, Vec2::new(1.0 / 7.0, 0.0)];
        for (with_attributes, name) in [(true, "full.ply"), (false, "bare.ply")] {
            let mut m = mesh.clone();
            if !with_attributes {
                (m.normals, m.uvs) = (Vec::new(), Vec::new());
            }
            let path = dir.join(name);
            write_ply(&m, &path).unwrap();
            let back = crate::shape::ply::parse(&std::fs::read(&path).unwrap(), &path, false).unwrap();
            assert_eq!(back.positions, m.positions);
            assert_eq!(back.normals, m.normals);
            assert_eq!(back.uvs, m.uvs);
            assert_eq!(back.triangles, m.triangles);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
