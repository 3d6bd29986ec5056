//! Stitch coordinates: a map from each panel's surface to stitch space `(s, r)`, where `s`
//! counts stitches along a course and `r` counts rows, sized in world units by the gauge.
//!
//! How it works: on each triangle the UV unwrap has a Jacobian `J = ∂p/∂(u, v)` (3×2). The
//! course direction is the UV direction `d_a = (cos θ, sin θ)` (θ = `--course-angle`, 0: along
//! u) carried to the surface, `e_a = J·d_a / |J·d_a|`; the row direction `e_b` is the surface
//! direction perpendicular to it on the `+v` side (Gram-Schmidt of `J·d_b`). With `--course-up`
//! each panel gets its own angle θ, the one whose rows step up the mesh's up axis on average
//! ([`panel_up_angle`]), so rows run horizontally on every panel, as a garment is knitted,
//! however each panel was turned in UV. A perfect knit would
//! have `∇s = e_a / w` and `∇r = e_b / h` on every triangle (one stitch per width `w`, one row per
//! height `h`, in world units, wherever the unwrap stretches). Those per-triangle gradients are
//! integrable only on developable panels, so `s` and `r` are their least-squares integrals over
//! the surface: minimize `Σ_T A_T |∇s − g_T|²` with `s` linear on each triangle, whose normal
//! equations are the cotangent Laplacian `L s = div g` (the standard Poisson integration of a
//! vector field, e.g. Pinkall & Polthier 1993; Crane, "Discrete Differential Geometry", §6).
//! `L` is solved by Jacobi-preconditioned conjugate gradients in f64, from the UV unwrap scaled
//! to world units as the first guess, and `s` and `r` are shifted so their minimum on the panel
//! is 0. Where the unwrap's own stretch is small the gauge comes out exact; on doubly curved
//! panels the error is spread evenly (the figures are in the knitter's tests).

use fibra_model::mesh::TriMesh;
use glam::{DVec2, DVec3};
use std::collections::HashMap;

/// Stitch coordinates of one panel: per UV corner of the panel, `(s, r)`.
#[derive(Clone, Debug)]
pub struct StitchField {
    /// Panel-local vertex of each corner of each panel triangle (`tri_local[i][k]`).
    pub tri_local: Vec<[u32; 3]>,
    /// `(s, r)` of each panel-local vertex.
    pub sr: Vec<DVec2>,
    /// Conjugate-gradient iterations used (both solves).
    pub iterations: usize,
    /// Triangles whose image in stitch space is flipped (folds of the map).
    pub flipped: usize,
    /// Whether row numbers are shared between panels (r = height / h with `--course-up`),
    /// rather than counted from each panel's bottom.
    pub rows_aligned: bool,
}

/// Which way courses (rows) run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Course {
    /// Along the UV direction at this angle (radians) from u.
    Uv(f64),
    /// Across this up direction (unit): the UV angle of each panel that best turns its rows
    /// horizontal ([`panel_up_angle`]).
    Up(DVec3),
}

/// Course and row directions and the target gradients `∇s = e_a / w`, `∇r = e_b / h` of
/// one triangle (3D positions `p`, UVs `uv`, courses at `angle` radians from UV u), or `None`
/// for a degenerate triangle.
fn target_gradients(
    p: [DVec3; 3],
    uv: [DVec2; 3],
    angle: f64,
    w: f64,
    h: f64,
) -> Option<(DVec3, DVec3)> {
    let (du1, du2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = du1.x * du2.y - du1.y * du2.x;
    if det.abs() < 1e-300 {
        return None;
    }
    let (dp1, dp2) = (p[1] - p[0], p[2] - p[0]);
    // J = [dp1 dp2]·[du1 du2]⁻¹: columns ∂p/∂u and ∂p/∂v.
    let pu = (dp1 * du2.y - dp2 * du1.y) / det;
    let pv = (dp2 * du1.x - dp1 * du2.x) / det;
    let (c, s) = (angle.cos(), angle.sin());
    let ja = pu * c + pv * s;
    let jb = -pu * s + pv * c;
    let e_a = ja.try_normalize()?;
    let e_b = (jb - e_a * jb.dot(e_a)).try_normalize()?;
    Some((e_a / w, e_b / h))
}

/// The UV course angle that runs a panel's rows across `up`: on each triangle the height
/// `h = p·up` has the UV gradient `(∂p/∂u·up, ∂p/∂v·up)`, the direction the rows must step
/// along; their area-weighted sum gives the panel's row direction `d_b`, and the course is
/// `d_b` turned by −90° (one angle per panel keeps the map consistent over the whole panel).
pub fn panel_up_angle(mesh: &TriMesh, tris: &[u32], up: DVec3) -> f64 {
    let mut g = DVec2::ZERO;
    for &t in tris {
        let p =
            mesh.tris[t as usize].map(|i| DVec3::from(mesh.positions[i as usize].map(f64::from)));
        let u = mesh.uv_tris[t as usize].map(|i| DVec2::from(mesh.uvs[i as usize].map(f64::from)));
        let (du1, du2) = (u[1] - u[0], u[2] - u[0]);
        let det = du1.perp_dot(du2);
        if det.abs() < 1e-300 {
            continue;
        }
        let (dp1, dp2) = (p[1] - p[0], p[2] - p[0]);
        let pu = (dp1 * du2.y - dp2 * du1.y) / det;
        let pv = (dp2 * du1.x - dp1 * du2.x) / det;
        // Weighted by UV area: the sum is the panel's mean height gradient in UV.
        g += DVec2::new(pu.dot(up), pv.dot(up)) * (0.5 * det.abs());
    }
    if g.length() < 1e-300 {
        return 0.0;
    }
    // d_b = (−sin θ, cos θ) ∥ g.
    (-g.x).atan2(g.y)
}

/// Gradient of the linear hat functions of a 3D triangle: `∇φ_i = (n × e_i) / (2A)`, with `e_i`
/// the edge opposite corner `i`; and the area.
fn hat_gradients(p: [DVec3; 3]) -> Option<([DVec3; 3], f64)> {
    let nrm = (p[1] - p[0]).cross(p[2] - p[0]);
    let a2 = nrm.length();
    if a2 < 1e-300 {
        return None;
    }
    let n = nrm / a2;
    let g = [0, 1, 2].map(|i| {
        let e = p[(i + 2) % 3] - p[(i + 1) % 3];
        n.cross(e) / a2
    });
    Some((g, 0.5 * a2))
}

/// Sparse symmetric matrix in compressed rows.
struct Sparse {
    rows: Vec<Vec<(u32, f64)>>,
}

impl Sparse {
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        for (yi, row) in y.iter_mut().zip(&self.rows) {
            *yi = row.iter().map(|&(j, v)| v * x[j as usize]).sum();
        }
    }
}

/// Jacobi-preconditioned conjugate gradients on `A x = b`, from `x`; iterations used.
fn cg(a: &Sparse, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> usize {
    let n = b.len();
    let diag: Vec<f64> = a
        .rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            r.iter()
                .find(|&&(j, _)| j as usize == i)
                .map_or(1.0, |&(_, v)| if v > 0.0 { v } else { 1.0 })
        })
        .collect();
    let mut ax = vec![0.0; n];
    a.mul(x, &mut ax);
    let mut r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
    let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let mut ap = vec![0.0; n];
    for it in 0..max_iter {
        let rnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rnorm <= tol * bnorm {
            return it;
        }
        a.mul(&p, &mut ap);
        let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
        if pap.abs() < 1e-300 {
            return it;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        for i in 0..n {
            z[i] = r[i] / diag[i];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    max_iter
}

/// Stitch coordinates of the panel made of `tris` (mesh triangle indices), courses as
/// `course` says, stitch width `w` and row height `h` in model units.
/// `weld` is the welded position index of each mesh position ([`crate::panels::Panels::weld`]).
pub fn stitch_field(
    mesh: &TriMesh,
    weld: &[u32],
    tris: &[u32],
    course: Course,
    w: f64,
    h: f64,
) -> StitchField {
    let (angle, up_dir) = match course {
        Course::Uv(a) => (a, None),
        Course::Up(up) => (panel_up_angle(mesh, tris, up), Some(up)),
    };
    // Panel-local vertices: one per point of the unwrap (a UV coordinate at a position).
    let mut local: HashMap<([u32; 2], u32), u32> = HashMap::new();
    let mut pos_of: Vec<DVec3> = Vec::new();
    let mut uv_of: Vec<DVec2> = Vec::new();
    let mut tri_local = Vec::with_capacity(tris.len());
    for &t in tris {
        let (p, u) = (mesh.tris[t as usize], mesh.uv_tris[t as usize]);
        let ids = [0, 1, 2].map(|k| {
            let next = local.len() as u32;
            let uv = mesh.uvs[u[k] as usize].map(|c| if c == 0.0 { 0 } else { c.to_bits() });
            *local.entry((uv, weld[p[k] as usize])).or_insert_with(|| {
                pos_of.push(DVec3::from(mesh.positions[p[k] as usize].map(f64::from)));
                uv_of.push(DVec2::from(mesh.uvs[u[k] as usize].map(f64::from)));
                next
            })
        });
        tri_local.push(ids);
    }
    let n = pos_of.len();
    let mut rows: Vec<HashMap<u32, f64>> = vec![HashMap::new(); n];
    let mut bs = vec![0.0; n];
    let mut br = vec![0.0; n];
    let (mut area3, mut area_uv) = (0.0, 0.0);
    for ids in &tri_local {
        let p = ids.map(|i| pos_of[i as usize]);
        let uv = ids.map(|i| uv_of[i as usize]);
        let (Some((g, area)), Some((gs, gr))) =
            (hat_gradients(p), target_gradients(p, uv, angle, w, h))
        else {
            continue;
        };
        area3 += area;
        area_uv += 0.5 * ((uv[1] - uv[0]).perp_dot(uv[2] - uv[0])).abs();
        for i in 0..3 {
            for j in 0..3 {
                *rows[ids[i] as usize].entry(ids[j]).or_insert(0.0) += area * g[i].dot(g[j]);
            }
            bs[ids[i] as usize] += area * g[i].dot(gs);
            br[ids[i] as usize] += area * g[i].dot(gr);
        }
    }
    // A tiny diagonal term fixes the free constant (L is singular) without biasing the map.
    let eps = 1e-9
        * rows
            .iter()
            .map(|r| r.values().sum::<f64>().abs())
            .fold(0.0, f64::max)
            .max(1.0);
    let a = Sparse {
        rows: rows
            .into_iter()
            .enumerate()
            .map(|(i, r)| {
                let mut v: Vec<(u32, f64)> = r.into_iter().collect();
                v.sort_unstable_by_key(|&(j, _)| j);
                let mut found = false;
                for e in v.iter_mut() {
                    if e.0 as usize == i {
                        e.1 += eps;
                        found = true;
                    }
                }
                if !found {
                    v.push((i as u32, 1.0));
                }
                v
            })
            .collect(),
    };
    // First guess: the unwrap scaled to world units, turned to the course angle.
    let scale = if area_uv > 0.0 {
        (area3 / area_uv).sqrt()
    } else {
        1.0
    };
    let (c, sn) = (angle.cos(), angle.sin());
    let mut s: Vec<f64> = uv_of
        .iter()
        .map(|u| scale * (u.x * c + u.y * sn) / w)
        .collect();
    let mut r: Vec<f64> = uv_of
        .iter()
        .map(|u| scale * (-u.x * sn + u.y * c) / h)
        .collect();
    let it = cg(&a, &bs, &mut s, 1e-10, 20 * n + 100) + cg(&a, &br, &mut r, 1e-10, 20 * n + 100);
    // s from 0 on the panel; r from 0 too, or, with rows across the up axis, r = height / h
    // on average, so that rows of neighbouring panels line up at their seams.
    let s0 = s.iter().copied().fold(f64::INFINITY, f64::min);
    let r0 = match up_dir {
        Some(up) => {
            r.iter()
                .zip(&pos_of)
                .map(|(r, p)| r - p.dot(up) / h)
                .sum::<f64>()
                / n.max(1) as f64
        }
        None => r.iter().copied().fold(f64::INFINITY, f64::min),
    };
    let sr: Vec<DVec2> = s
        .iter()
        .zip(&r)
        .map(|(s, r)| DVec2::new(s - s0, r - r0))
        .collect();
    // Folds: triangles whose image in stitch space turns the other way than most.
    let areas: Vec<f64> = tri_local
        .iter()
        .map(|ids| {
            let q = ids.map(|i| sr[i as usize]);
            (q[1] - q[0]).perp_dot(q[2] - q[0])
        })
        .collect();
    let total: f64 = areas.iter().sum();
    let flipped = areas.iter().filter(|&&a| a * total <= 0.0).count();
    StitchField {
        tri_local,
        sr,
        iterations: it,
        flipped,
        rows_aligned: up_dir.is_some(),
    }
}
