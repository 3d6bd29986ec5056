//! The embedding of a yarn point on a mesh, and its evaluation on the rest mesh or any
//! deformed copy with the same triangles.
//!
//! How it works: a point is stored as a triangle, barycentric coordinates `b` and an offset
//! `z` (model units) along the surface normal: it lies at `p(b) + z·n(b)`, with `p(b)` the point
//! of the flat triangle and `n(b)` the normalized barycentric blend of the vertex normals (Phong
//! normal interpolation), so the offset direction is continuous from triangle to triangle while
//! the base point stays on the mesh the stitch coordinates were integrated on. Vertex normals are
//! angle-weighted face normals over welded positions (Thürmer & Wüthrich 1998), so they are
//! continuous across seams and yarns on both sides of a seam lean the same way; a corner whose
//! vertex normal leans more than 30° from its face is a crease and uses the face's normal.
//! (Phong *tessellation* of the positions was tried and dropped: on the T-shirt its bulge over
//! coarse curved triangles put 2.8 % of the control points more than 3 yarn radii off the mesh
//! and crowded rows, since the stitch map is integrated on the flat triangles.) Nothing of the
//! rest pose is kept but the triangle index: a deformed mesh re-evaluates every point from its
//! own positions. The point's frame (its surface tangents and normal) comes from the same
//! triangle, so a deformation carries it along.

use crate::panels::weld_positions;
use fibra_model::mesh::TriMesh;
use glam::DVec3;

/// Cosine of the angle between a vertex normal and a face's normal beyond which the corner
/// counts as a crease (30°).
pub const CREASE_COS: f64 = 0.866_025_403_784_438_6;

/// Where one control point sits on the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Embed {
    /// Mesh triangle.
    pub tri: u32,
    /// Barycentric coordinates (may lie slightly outside [0, 1] past a panel's edge).
    pub bary: [f32; 3],
    /// Offset along the surface normal, model units.
    pub offset: f32,
}

/// A mesh ready to evaluate embeddings on: positions and vertex normals in f64.
pub struct Surface<'a> {
    mesh: &'a TriMesh,
    normals: Vec<DVec3>,
}

impl<'a> Surface<'a> {
    /// Vertex normals of `mesh` (angle-weighted, over welded positions).
    pub fn new(mesh: &'a TriMesh) -> Surface<'a> {
        let weld = weld_positions(&mesh.positions);
        let pos = |i: u32| DVec3::from(mesh.positions[i as usize].map(f64::from));
        let mut acc = vec![DVec3::ZERO; mesh.positions.len()];
        for t in &mesh.tris {
            let p = t.map(pos);
            let n = (p[1] - p[0]).cross(p[2] - p[0]);
            let Some(n) = n.try_normalize() else { continue };
            for k in 0..3 {
                let a = (p[(k + 1) % 3] - p[k]).try_normalize();
                let b = (p[(k + 2) % 3] - p[k]).try_normalize();
                if let (Some(a), Some(b)) = (a, b) {
                    acc[weld[t[k] as usize] as usize] += n * a.dot(b).clamp(-1.0, 1.0).acos();
                }
            }
        }
        let normals = weld
            .iter()
            .map(|&w| acc[w as usize].try_normalize().unwrap_or(DVec3::Z))
            .collect();
        Surface { mesh, normals }
    }

    fn corner(&self, tri: u32) -> ([DVec3; 3], [DVec3; 3]) {
        let t = self.mesh.tris[tri as usize];
        (
            t.map(|i| DVec3::from(self.mesh.positions[i as usize].map(f64::from))),
            t.map(|i| self.normals[i as usize]),
        )
    }

    /// Point and unit normal of the surface at barycentrics `b` of `tri`.
    pub fn point_normal(&self, tri: u32, b: [f64; 3]) -> (DVec3, DVec3) {
        let (p, mut n) = self.corner(tri);
        let face = (p[1] - p[0])
            .cross(p[2] - p[0])
            .try_normalize()
            .unwrap_or(DVec3::Z);
        // A corner whose vertex normal leans far from the face is a crease (a fold, a sharp
        // seam): the face keeps its own normal there.
        for nk in &mut n {
            if nk.dot(face) < CREASE_COS {
                *nk = face;
            }
        }
        let q = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
        let nb = (n[0] * b[0] + n[1] * b[1] + n[2] * b[2])
            .try_normalize()
            .unwrap_or(face);
        (q, nb)
    }

    /// World position of an embedded point.
    pub fn eval(&self, e: &Embed) -> [f32; 3] {
        let (q, n) = self.point_normal(e.tri, e.bary.map(f64::from));
        (q + n * f64::from(e.offset)).as_vec3().to_array()
    }

    /// The flat triangle's unit normal (its winding's side).
    pub fn face_normal(&self, tri: u32) -> DVec3 {
        let (p, _) = self.corner(tri);
        (p[1] - p[0])
            .cross(p[2] - p[0])
            .try_normalize()
            .unwrap_or(DVec3::Z)
    }

    /// The frame of an embedded point: the triangle's first edge direction projected on the
    /// tangent plane, the second tangent, and the normal (right-handed, orthonormal).
    pub fn frame(&self, e: &Embed) -> [DVec3; 3] {
        let (p, _) = self.corner(e.tri);
        let (_, n) = self.point_normal(e.tri, e.bary.map(f64::from));
        let t = (p[1] - p[0]) - n * (p[1] - p[0]).dot(n);
        let t = t
            .try_normalize()
            .unwrap_or_else(|| n.any_orthonormal_vector());
        [t, n.cross(t), n]
    }
}

/// Whether two meshes have the same triangles (a deformed copy can re-evaluate an embedding).
pub fn same_topology(a: &TriMesh, b: &TriMesh) -> Result<(), String> {
    if a.tris.len() != b.tris.len() || a.positions.len() != b.positions.len() {
        return Err(format!(
            "the deformed mesh has {} vertices and {} triangles, the rest mesh {} and {}",
            b.positions.len(),
            b.tris.len(),
            a.positions.len(),
            a.tris.len()
        ));
    }
    if let Some(t) = (0..a.tris.len()).find(|&t| a.tris[t] != b.tris[t]) {
        return Err(format!(
            "triangle {t} has other corners in the deformed mesh than in the rest mesh"
        ));
    }
    Ok(())
}
