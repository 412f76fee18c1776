//! Mesh files (STL, OBJ, COLLADA/DAE) through `mesh-loader`.

use std::path::Path;

use super::model::{MeshGroup, TriangleMesh};
use crate::math::DVec3;

/// Load every mesh of a file, merged into one triangle mesh, with `scale`
/// applied per axis. `uri` is the name as written in the description (kept
/// for messages). The error is a human-readable reason.
pub fn load(file: &Path, uri: &str, scale: DVec3) -> Result<TriangleMesh, String> {
    let ext = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("stl" | "obj" | "dae")) {
        return Err("unsupported mesh format (supported: .stl, .obj, .dae)".to_string());
    }
    let scene = mesh_loader::Loader::default().load(file).map_err(|e| e.to_string())?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut groups = Vec::new();
    for (i, mesh) in scene.meshes.iter().enumerate() {
        let first = triangles.len();
        let offset = u32::try_from(vertices.len()).map_err(|_| "mesh has too many vertices".to_string())?;
        let n = u32::try_from(mesh.vertices.len()).map_err(|_| "mesh has too many vertices".to_string())?;
        for f in &mesh.faces {
            if f.iter().any(|&i| i >= n) {
                return Err(format!("mesh \"{}\" has a face index out of range", mesh.name));
            }
            triangles.push([f[0] + offset, f[1] + offset, f[2] + offset]);
        }
        vertices.extend(mesh.vertices.iter().map(|v| DVec3::new(v[0].into(), v[1].into(), v[2].into()) * scale));
        // mesh-loader lists one material per mesh, in order.
        let rgba = scene.materials.get(i).and_then(|m| m.color.diffuse).map(|c| c.map(f64::from));
        groups.push(MeshGroup { first, count: triangles.len() - first, rgba });
    }
    if triangles.is_empty() {
        return Err("the file contains no triangles".to_string());
    }
    if !vertices.iter().all(|v| v.is_finite()) {
        return Err("the file contains non-finite vertex coordinates".to_string());
    }
    Ok(TriangleMesh { source: uri.to_string(), vertices, triangles, groups })
}
