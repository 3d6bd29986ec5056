//! Automatic UVs for a mesh without an unwrap: planar, cylindrical or box projection, in model
//! units (so the gauge's first guess is already to scale).
//!
//! - **planar**: onto the plane across the bounding box's thinnest axis: one panel. Good for a
//!   flat piece; a closed garment folds over itself (front and back land on each other) and the
//!   knitter warns about the folded triangles.
//! - **cylindrical**: about the up axis, `u = angle·R` (R the mean distance to the axis),
//!   `v = height`; triangles that straddle the cut at ±180° are moved to one side, so the cut is a
//!   seam. Good for sleeves, legs, a tube of a body.
//! - **box**: each triangle onto the box face its normal points to most (six charts), each
//!   chart's connected pieces a panel. Works on anything, with seams at the chart borders.

use fibra_model::mesh::TriMesh;
use glam::DVec3;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// A UV projection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    Planar,
    Cylindrical,
    Box,
}

impl std::str::FromStr for Projection {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "planar" => Ok(Projection::Planar),
            "cylindrical" => Ok(Projection::Cylindrical),
            "box" => Ok(Projection::Box),
            _ => Err(format!(
                "unknown projection `{s}` (use planar, cylindrical or box)"
            )),
        }
    }
}

/// Replace the UVs of `mesh` by a projection; `up` is the up axis (0, 1, 2).
pub fn project(mesh: &mut TriMesh, how: Projection, up: usize) {
    let pos: Vec<DVec3> = mesh
        .positions
        .iter()
        .map(|p| DVec3::from(p.map(f64::from)))
        .collect();
    let (lo, hi) = pos.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(a, b), p| (a.min(*p), b.max(*p)),
    );
    let centre = (lo + hi) * 0.5;
    let side = (up + 1) % 3;
    let depth = (up + 2) % 3;
    // UV corners keyed by (position, chart) so that a chart's triangles share them.
    let mut uvs: Vec<[f32; 2]> = Vec::new();
    let mut keys: HashMap<(u32, u32), u32> = HashMap::new();
    let mut uv_tris = Vec::with_capacity(mesh.tris.len());
    let mut add = |key: (u32, u32), uv: [f64; 2]| -> u32 {
        *keys.entry(key).or_insert_with(|| {
            uvs.push([uv[0] as f32, uv[1] as f32]);
            (uvs.len() - 1) as u32
        })
    };
    match how {
        Projection::Planar => {
            let ext = hi - lo;
            let thin = (0..3)
                .min_by(|&a, &b| ext[a].total_cmp(&ext[b]))
                .unwrap_or(depth);
            let (a, b) = if thin == up {
                (side, depth)
            } else {
                ((0..3).find(|&k| k != thin && k != up).unwrap_or(side), up)
            };
            for t in &mesh.tris {
                uv_tris.push(t.map(|i| add((i, 0), [pos[i as usize][a], pos[i as usize][b]])));
            }
        }
        Projection::Cylindrical => {
            let radius = pos
                .iter()
                .map(|p| {
                    ((p[side] - centre[side]).powi(2) + (p[depth] - centre[depth]).powi(2)).sqrt()
                })
                .sum::<f64>()
                / pos.len().max(1) as f64;
            let radius = if radius > 0.0 { radius } else { 1.0 };
            let angle = |p: DVec3| (p[depth] - centre[depth]).atan2(p[side] - centre[side]);
            for t in &mesh.tris {
                let a = t.map(|i| angle(pos[i as usize]));
                // A triangle across the cut: lift its negative angles by 2π (chart 1).
                let wraps = a.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - a.iter().copied().fold(f64::INFINITY, f64::min)
                    > PI;
                uv_tris.push([0, 1, 2].map(|k| {
                    let i = t[k];
                    let (ang, chart) = if wraps && a[k] < 0.0 {
                        (a[k] + TAU, 1)
                    } else {
                        (a[k], 0)
                    };
                    add((i, chart), [-ang * radius, pos[i as usize][up]])
                }));
            }
        }
        Projection::Box => {
            for t in &mesh.tris {
                let p = t.map(|i| pos[i as usize]);
                let n = (p[1] - p[0]).cross(p[2] - p[0]);
                let axis = (0..3)
                    .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
                    .unwrap_or(depth);
                let positive = n[axis] >= 0.0;
                let chart = 2 * axis as u32 + u32::from(positive);
                // The face's own axes, v along up where the face allows it, u so that the
                // chart is seen from outside (right-handed with the outward normal).
                let (ua, va) = if axis == up {
                    (side, depth)
                } else {
                    ((0..3).find(|&k| k != axis && k != up).unwrap_or(side), up)
                };
                let flip = {
                    let mut uvec = DVec3::ZERO;
                    uvec[ua] = 1.0;
                    let mut vvec = DVec3::ZERO;
                    vvec[va] = 1.0;
                    let mut nvec = DVec3::ZERO;
                    nvec[axis] = if positive { 1.0 } else { -1.0 };
                    uvec.cross(vvec).dot(nvec) < 0.0
                };
                uv_tris.push(t.map(|i| {
                    let q = pos[i as usize];
                    let u = if flip { -q[ua] } else { q[ua] };
                    add((i, chart), [u, q[va]])
                }));
            }
        }
    }
    mesh.uvs = uvs;
    mesh.uv_tris = uv_tris;
}
