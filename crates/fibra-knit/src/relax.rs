//! A yarn-level relaxation after the placement: yarns that come too close are pushed apart
//! along the surface normal, the fabric thickening where it is crowded, as a real one does.
//!
//! How it works: each control point keeps its place on the surface (triangle, barycentrics)
//! and only its offset `z` along the normal moves, so the embedding stays exact (the points are
//! re-evaluated from it) and nothing slides along the surface. Every iteration finds, with a
//! hash grid, each pair of control points closer than the target distance (from different
//! yarns, or from one yarn more than one stitch of yarn apart, as [`crate::checks`] counts
//! contacts); each point of a pair moves half the shortfall away from the other along the mean
//! normal of the two (the side it is already on; ties broken by yarn order). The moves of a yarn
//! are smoothed along it ([1 2 1]/4, three passes) so it bends instead of kinking, applied with a
//! factor of 0.6, and capped at [`MAX_SHIFT_RADII`] from the placement. Moves are computed from
//! a snapshot of the positions (Jacobi iteration), so the result does not depend on the thread
//! count. Only points near a contact, and their neighbours along the yarn, take part.
//! This is a contact-only relaxation (the 2025 real-time knit system optimizes an energy of
//! yarn length, bending and contact; fibra keeps length and bending from the placement).

use crate::{Surface, Yarn, SPACING_RADII};
use fibra_model::samples::KNIT_STITCH_LENGTH;
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Target distance between control points in contact, yarn radii (a little over the 1.6 of the
/// contact check, which samples the spline between control points).
pub const TARGET_RADII: f64 = 1.9;
/// Largest offset change from the placement, yarn radii.
pub const MAX_SHIFT_RADII: f64 = 3.0;
/// Iterations.
pub const ITERATIONS: usize = 80;

/// What the relaxation did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelaxReport {
    /// Closest control-point contact before and after, yarn radii.
    pub before: f64,
    pub after: f64,
    /// Control points whose offset changed.
    pub moved: usize,
    pub iterations: usize,
}

struct Pt {
    base: DVec3,
    normal: DVec3,
    z: f64,
    z0: f64,
}

fn key(p: DVec3, cell: f64) -> [i64; 3] {
    (p / cell).floor().as_i64vec3().to_array()
}

fn pos(pts: &[Vec<Pt>], (y, i): (u32, u32)) -> DVec3 {
    let p = &pts[y as usize][i as usize];
    p.base + p.normal * p.z
}

/// For each point of `query`, its push against the close points of `among` (half the
/// shortfall, signed along the mean normal), and the closest distance seen.
fn pushes(
    pts: &[Vec<Pt>],
    query: &[(u32, u32)],
    among: &[(u32, u32)],
    target: f64,
    gap: usize,
    radius: f64,
) -> (Vec<f64>, f64) {
    let mut grid: HashMap<[i64; 3], Vec<(u32, u32)>> = HashMap::new();
    for &id in among {
        grid.entry(key(pos(pts, id), target)).or_default().push(id);
    }
    let per: Vec<(f64, f64)> = query
        .par_iter()
        .map(|&(y, i)| {
            let p = pos(pts, (y, i));
            let n = pts[y as usize][i as usize].normal;
            let c = key(p, target);
            let (mut push, mut closest) = (0.0f64, f64::INFINITY);
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                            continue;
                        };
                        for &(y2, j) in list {
                            if y2 == y && (j as usize).abs_diff(i as usize) <= gap {
                                continue;
                            }
                            let q = pos(pts, (y2, j));
                            let d = p.distance(q);
                            closest = closest.min(d);
                            if d >= target {
                                continue;
                            }
                            let m = (n + pts[y2 as usize][j as usize].normal)
                                .try_normalize()
                                .unwrap_or(n);
                            let side = (p - q).dot(m);
                            let sign = if side.abs() > 1e-9 * radius {
                                side.signum()
                            } else if (y, i) < (y2, j) {
                                1.0
                            } else {
                                -1.0
                            };
                            let s = sign * 0.5 * (target - d);
                            if s.abs() > push.abs() {
                                push = s;
                            }
                        }
                    }
                }
            }
            (push, closest)
        })
        .collect();
    let closest = per.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    (per.into_iter().map(|p| p.0).collect(), closest)
}

/// Relax the offsets of `yarns` (placed on `surface`, yarn radius `radius`).
pub fn relax(yarns: &mut [Yarn], surface: &Surface, radius: f64) -> RelaxReport {
    let mut pts: Vec<Vec<Pt>> = yarns
        .par_iter()
        .map(|y| {
            y.embed
                .iter()
                .map(|e| {
                    let (base, normal) = surface.point_normal(e.tri, e.bary.map(f64::from));
                    let z = f64::from(e.offset);
                    Pt {
                        base,
                        normal,
                        z,
                        z0: z,
                    }
                })
                .collect()
        })
        .collect();
    let target = TARGET_RADII * radius;
    let gap = (KNIT_STITCH_LENGTH / SPACING_RADII).ceil() as usize;
    let all: Vec<(u32, u32)> = pts
        .iter()
        .enumerate()
        .flat_map(|(y, v)| (0..v.len()).map(move |i| (y as u32, i as u32)))
        .collect();
    // The first pass over every point finds the contacts; later passes see only the region
    // around them: the points that may move (a stitch of yarn either side of a contact) and
    // every point they can reach.
    let (push0, before) = pushes(&pts, &all, &all, target, gap, radius);
    let mut mark: Vec<Vec<bool>> = pts.iter().map(|v| vec![false; v.len()]).collect();
    for (&(y, i), &p) in all.iter().zip(&push0) {
        if p != 0.0 {
            let v = &mut mark[y as usize];
            let (lo, hi) = (
                (i as usize).saturating_sub(gap),
                (i as usize + gap).min(v.len() - 1),
            );
            v[lo..=hi].iter_mut().for_each(|m| *m = true);
        }
    }
    let movable: Vec<(u32, u32)> = all
        .iter()
        .copied()
        .filter(|&(y, i)| mark[y as usize][i as usize])
        .collect();
    let reach = target + 2.0 * MAX_SHIFT_RADII * radius;
    let cells: std::collections::HashSet<[i64; 3]> = movable
        .iter()
        .map(|&id| key(pos(&pts, id), reach))
        .collect();
    let near: Vec<(u32, u32)> = all
        .iter()
        .copied()
        .filter(|&id| {
            let c = key(pos(&pts, id), reach);
            (-1..=1).any(|dz| {
                (-1..=1)
                    .any(|dy| (-1..=1).any(|dx| cells.contains(&[c[0] + dx, c[1] + dy, c[2] + dz])))
            })
        })
        .collect();
    let mut push: Vec<Vec<f64>> = pts.iter().map(|v| vec![0.0; v.len()]).collect();
    for (&(y, i), &p) in all.iter().zip(&push0) {
        push[y as usize][i as usize] = p;
    }
    let mut iterations = 0;
    let lim = MAX_SHIFT_RADII * radius;
    for _ in 0..ITERATIONS {
        if movable
            .iter()
            .all(|&(y, i)| push[y as usize][i as usize] == 0.0)
        {
            break;
        }
        iterations += 1;
        pts.par_iter_mut()
            .zip(push.par_iter_mut())
            .zip(mark.par_iter())
            .for_each(|((yarn, d), m)| {
                if !m.iter().any(|&m| m) {
                    return;
                }
                for _ in 0..3 {
                    let prev = d.clone();
                    for i in 0..d.len() {
                        let a = prev[i.saturating_sub(1)];
                        let b = prev[(i + 1).min(d.len() - 1)];
                        d[i] = 0.25 * a + 0.5 * prev[i] + 0.25 * b;
                    }
                }
                for ((p, &dz), &m) in yarn.iter_mut().zip(d.iter()).zip(m) {
                    if m {
                        p.z = (p.z + 0.6 * dz).clamp(p.z0 - lim, p.z0 + lim);
                    }
                }
            });
        let (p, _) = pushes(&pts, &movable, &near, target, gap, radius);
        push.iter_mut()
            .for_each(|v| v.iter_mut().for_each(|x| *x = 0.0));
        for (&(y, i), &d) in movable.iter().zip(&p) {
            push[y as usize][i as usize] = d;
        }
    }
    let after = if iterations == 0 {
        before
    } else {
        pushes(&pts, &all, &all, target, gap, radius).1
    };
    let mut moved = 0;
    for (y, v) in yarns.iter_mut().zip(&pts) {
        for ((e, p), q) in y.embed.iter_mut().zip(v).zip(y.points.iter_mut()) {
            if p.z != p.z0 {
                moved += 1;
                e.offset = p.z as f32;
                *q = surface.eval(e);
            }
        }
    }
    RelaxReport {
        before: before / radius,
        after: after / radius,
        moved,
        iterations,
    }
}
