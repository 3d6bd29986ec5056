//! Garment meshes: Wavefront OBJ and glTF 2.0 (`.gltf` + `.bin`, `.glb`) into a [`TriMesh`].
//!
//! How it works: OBJ goes through `tobj` (polygons fan-triangulated, every object and group
//! merged into one mesh, positions and UVs indexed separately so seams survive; a missing
//! `.mtl` is ignored: materials play no part in knitting). glTF goes through `gltf` with our own
//! buffer loading (the `.glb` blob, files beside the `.gltf`, base64 `data:` URIs); every
//! triangle primitive of every mesh instanced by the default scene is placed by its node's world
//! transform (morph targets and skins applied in the still pose, see [`crate::gltf_pose`]), and
//! the first UV set is flipped to OBJ's convention (v up), so that rows of a knit
//! stack the same way whatever the format. A mesh without UVs comes out with empty `uvs` and
//! `uv_tris`: the knitter says what to do then.

use crate::IoError;
use fibra_model::mesh::TriMesh;
use std::path::Path;

/// The mesh formats fibra reads, by extension.
pub const MESH_EXTENSIONS: [&str; 3] = ["obj", "gltf", "glb"];

/// Whether `path` names a mesh (by its extension).
pub fn is_mesh_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_EXTENSIONS.iter().any(|m| m.eq_ignore_ascii_case(e)))
}

/// Read a garment mesh, checked ([`TriMesh::validate`]): OBJ, glTF or GLB by extension.
pub fn read_mesh(path: &Path) -> Result<TriMesh, IoError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    // Open it first, so a missing or unreadable file reads as the OS's error.
    std::fs::File::open(path).map_err(|e| IoError::os("cannot open the mesh", path, e))?;
    let mesh = match ext.as_str() {
        "obj" => read_obj(path)?,
        "gltf" | "glb" => read_gltf(path)?,
        _ => {
            return Err(IoError::format(
                path,
                format!("`.{ext}` is not a mesh format fibra reads (use .obj, .gltf or .glb)"),
            ))
        }
    };
    mesh.validate().map_err(|why| IoError::format(path, why))?;
    Ok(mesh)
}

fn read_obj(path: &Path) -> Result<TriMesh, IoError> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // The materials result is dropped on purpose: a missing .mtl is no reason to refuse.
    let (models, _materials) = tobj::load_obj(path, &opts)
        .map_err(|e| IoError::format(path, format!("not a readable OBJ file ({e})")))?;
    let mut out = TriMesh::default();
    let mut all_uv = true;
    for m in &models {
        let mesh = &m.mesh;
        let base = out.positions.len() as u32;
        let uv_base = out.uvs.len() as u32;
        out.positions
            .extend(mesh.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        out.uvs
            .extend(mesh.texcoords.chunks_exact(2).map(|t| [t[0], t[1]]));
        let has_uv = mesh.texcoord_indices.len() == mesh.indices.len() && !mesh.indices.is_empty();
        all_uv &= has_uv || mesh.indices.is_empty();
        for (k, tri) in mesh.indices.chunks_exact(3).enumerate() {
            out.tris.push([tri[0] + base, tri[1] + base, tri[2] + base]);
            if has_uv {
                let t = &mesh.texcoord_indices[3 * k..3 * k + 3];
                out.uv_tris
                    .push([t[0] + uv_base, t[1] + uv_base, t[2] + uv_base]);
            }
        }
    }
    if !all_uv {
        out.uvs.clear();
        out.uv_tris.clear();
    }
    Ok(out)
}

fn read_gltf(path: &Path) -> Result<TriMesh, IoError> {
    crate::gltf_pose::Gltf::open(path)?.mesh_at(None)
}

/// The bytes a glTF buffer URI names: a base64 `data:` URI or a file beside the `.gltf`.
pub(crate) fn buffer_from_uri(uri: &str, dir: &Path) -> Result<Vec<u8>, String> {
    use base64::Engine;
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
            format!(
                "buffer URI `{}…` is a data URI without base64",
                &uri[..uri.len().min(40)]
            )
        })?;
        return base64::engine::general_purpose::STANDARD
            .decode(b64)
            .map_err(|e| format!("buffer data URI is not valid base64 ({e})"));
    }
    let file = dir.join(percent_decode(uri));
    std::fs::read(&file).map_err(|e| format!("cannot read buffer {}: {e}", file.display()))
}

/// `%20`-style escapes of a relative URI decoded (glTF URIs are RFC 3986).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn write(dir: &Path, name: &str, text: &[u8]) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::File::create(&p).unwrap().write_all(text).unwrap();
        p
    }

    #[test]
    fn obj_quads_ngons_groups_and_missing_mtl() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "m.obj",
            b"mtllib nowhere.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\n\
              vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 1.5\ng front\nf 1/1 2/2 3/3 4/4\n\
              o b\ng back\nf 4/4 3/3 5/5\nf 1/1 2/2 3/3 5/5 4/4\n",
        );
        let m = read_mesh(&p).unwrap();
        // quad → 2, triangle → 1, pentagon → 3.
        assert_eq!(m.tris.len(), 6);
        assert_eq!(m.uv_tris.len(), 6);
        assert!(
            (m.area() - (1.0 + 0.25 + 1.25)).abs() < 1e-6,
            "{}",
            m.area()
        );
    }

    #[test]
    fn obj_without_uvs_has_none() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), "m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        let m = read_mesh(&p).unwrap();
        assert_eq!(m.tris.len(), 1);
        assert!(!m.has_uvs());
    }

    #[test]
    fn bad_meshes_are_one_line_errors() {
        let dir = tempfile::tempdir().unwrap();
        let cases: [(&str, &[u8], &str); 4] = [
            ("empty.obj", b"# nothing\n", "no triangles"),
            (
                "nan.obj",
                b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                "non-finite",
            ),
            (
                "inf.obj",
                b"v inf 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                "non-finite",
            ),
            ("junk.gltf", b"{ not json", "glTF"),
        ];
        for (name, text, want) in cases {
            let p = write(dir.path(), name, text);
            let e = read_mesh(&p).unwrap_err().to_string();
            assert!(e.contains(want), "{name}: {e}");
            assert!(!e.contains('\n'), "{name}: {e}");
            assert!(e.ends_with(&p.display().to_string()), "{name}: {e}");
        }
        let e = read_mesh(&dir.path().join("missing.obj"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot open"), "{e}");
    }

    /// A two-triangle square as glTF: one `.bin` beside it, and the same as a base64 data URI.
    #[test]
    fn gltf_external_and_embedded_buffers() {
        let dir = tempfile::tempdir().unwrap();
        let pos: [f32; 12] = [0., 0., 0., 2., 0., 0., 2., 2., 0., 0., 2., 0.];
        let uv: [f32; 8] = [0., 1., 1., 1., 1., 0., 0., 0.];
        let idx: [u16; 6] = [0, 1, 2, 0, 2, 3];
        let mut bin = Vec::new();
        pos.iter().for_each(|v| bin.extend(v.to_le_bytes()));
        uv.iter().for_each(|v| bin.extend(v.to_le_bytes()));
        idx.iter().for_each(|v| bin.extend(v.to_le_bytes()));
        let json = |uri: &str| {
            format!(
                r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0,"translation":[0,0,5]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}},"indices":2}}]}}],
"buffers":[{{"uri":"{uri}","byteLength":92}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":32}},{{"buffer":0,"byteOffset":80,"byteLength":12}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[2,2,0]}},
{{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"}},{{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}}]}}"#
            )
        };
        write(dir.path(), "sq.bin", &bin);
        use base64::Engine;
        let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
        for (name, uri) in [
            ("a.gltf", "sq.bin".to_string()),
            (
                "b.gltf",
                format!("data:application/octet-stream;base64,{b64}"),
            ),
        ] {
            let p = write(dir.path(), name, json(&uri).as_bytes());
            let m = read_mesh(&p).unwrap();
            assert_eq!(m.tris.len(), 2, "{name}");
            assert!((m.area() - 4.0).abs() < 1e-6, "{name}");
            assert!(
                m.positions.iter().all(|p| p[2] == 5.0),
                "node transform: {name}"
            );
            // v flipped to OBJ's convention: the corner at y = 2 has v = 1.
            assert_eq!(m.uvs[2], [1.0, 1.0], "{name}");
        }
    }
}
