//! Measurements of a knit: how close yarns come, whether the gauge holds, whether the yarns
//! cover the mesh and stay on it. The knitter's tests and `fibra knit --report` use them.
//!
//! How it works: yarns are sampled on their uniform Catmull-Rom spline (the renderer's curve for
//! BCC `C0`) four times per control-point segment (≈ 0.31 yarn radii apart, so a sampled distance
//! overstates the true one by at most ≈ 0.16 r). Near neighbours come from a hash grid of cells
//! two yarn radii wide. Distances along the same yarn shorter than one stitch of yarn
//! ([`fibra_model::samples::KNIT_STITCH_LENGTH`] radii) are not contacts. The gauge is measured
//! on the surface between stitch-space points one stitch (row) apart, as a chord polyline of
//! eight steps.

use crate::{Knit, PanelSpace, Surface};
use fibra_model::curve::catmull_rom::uniform_catmull_rom_position;
use fibra_model::mesh::TriMesh;
use fibra_model::samples::KNIT_STITCH_LENGTH;
use glam::{DVec2, DVec3, Vec3};
use std::collections::HashMap;

/// Samples per control-point segment.
const SUB: usize = 4;

/// Points of every yarn's spline: (yarn, arc position in samples, point).
fn spline_samples(knit: &Knit) -> Vec<(u32, u32, Vec3)> {
    let mut out = Vec::new();
    for (yi, y) in knit.yarns.iter().enumerate() {
        let p: Vec<Vec3> = y.points.iter().map(|&q| Vec3::from(q)).collect();
        let n = p.len();
        let at = |i: isize| p[i.clamp(0, n as isize - 1) as usize];
        let mut k = 0;
        for s in 0..n - 1 {
            let si = s as isize;
            // Phantom ends: reflect the second point (the renderer's open-curve ends).
            let p0 = if s == 0 {
                2.0 * p[0] - p[1]
            } else {
                at(si - 1)
            };
            let p3 = if s + 2 >= n {
                2.0 * p[n - 1] - p[n - 2]
            } else {
                at(si + 2)
            };
            for j in 0..SUB {
                let t = j as f32 / SUB as f32;
                out.push((
                    yi as u32,
                    k,
                    uniform_catmull_rom_position(p0, at(si), at(si + 1), p3, t),
                ));
                k += 1;
            }
        }
        out.push((yi as u32, k, p[n - 1]));
    }
    out
}

/// Distribution of a list of values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantiles {
    pub min: f64,
    pub p01: f64,
    pub median: f64,
    pub max: f64,
    pub count: usize,
}

impl Quantiles {
    pub fn of(mut v: Vec<f64>) -> Quantiles {
        v.sort_unstable_by(|a, b| a.total_cmp(b));
        let q = |f: f64| {
            v.get(((v.len() as f64 - 1.0) * f).round() as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        Quantiles {
            min: q(0.0),
            p01: q(0.01),
            median: q(0.5),
            max: q(1.0),
            count: v.len(),
        }
    }
}

impl std::fmt::Display for Quantiles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "min {:.3}, 1 % {:.3}, median {:.3}, max {:.3} (n = {})",
            self.min, self.p01, self.median, self.max, self.count
        )
    }
}

/// For every yarn sample, the distance (in yarn radii) to the nearest sample of another yarn
/// or of the same yarn more than one stitch of yarn away along it.
pub fn contact_distances(knit: &Knit) -> Quantiles {
    let r = knit.yarn_radius as f32;
    let samples = spline_samples(knit);
    let cell = 2.0 * r;
    let key = |p: Vec3| ((p / cell).floor()).as_ivec3().to_array();
    let mut grid: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
    for (i, s) in samples.iter().enumerate() {
        grid.entry(key(s.2)).or_default().push(i as u32);
    }
    // Samples along one stitch of yarn: control points are 1.25 r apart, SUB samples each.
    let same_yarn_gap = (KNIT_STITCH_LENGTH / crate::SPACING_RADII * SUB as f64) as u32;
    let far = 1.0e9;
    let d: Vec<f64> = samples
        .iter()
        .map(|&(y, k, p)| {
            let c = key(p);
            let mut best = f32::INFINITY;
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                            continue;
                        };
                        for &j in list {
                            let (y2, k2, q) = samples[j as usize];
                            if y2 == y && k2.abs_diff(k) <= same_yarn_gap {
                                continue;
                            }
                            best = best.min(p.distance(q));
                        }
                    }
                }
            }
            // Nothing within two radii: as good as no contact.
            if best.is_finite() {
                f64::from(best / r)
            } else {
                far
            }
        })
        .filter(|&d| d < far)
        .collect();
    Quantiles::of(d)
}

/// Unwrap stretch of a triangle: the largest relative deviation of its UV-to-surface map's
/// singular values from the panel's mean scale `scale` (world length per UV unit).
pub fn triangle_stretch(mesh: &TriMesh, t: usize, scale: f64) -> f64 {
    let p = mesh.tris[t].map(|i| DVec3::from(mesh.positions[i as usize].map(f64::from)));
    let u = mesh.uv_tris[t].map(|i| DVec2::from(mesh.uvs[i as usize].map(f64::from)));
    let (du1, du2) = (u[1] - u[0], u[2] - u[0]);
    let det = du1.perp_dot(du2);
    if det.abs() < 1e-300 {
        return f64::INFINITY;
    }
    let (dp1, dp2) = (p[1] - p[0], p[2] - p[0]);
    let pu = (dp1 * du2.y - dp2 * du1.y) / det;
    let pv = (dp2 * du1.x - dp1 * du2.x) / det;
    // Singular values of [pu pv] from its 2×2 Gram matrix.
    let (a, b, c) = (pu.dot(pu), pu.dot(pv), pv.dot(pv));
    let tr = a + c;
    let disc = ((a - c).powi(2) + 4.0 * b * b).sqrt();
    let s1 = (0.5 * (tr + disc)).max(0.0).sqrt();
    let s2 = (0.5 * (tr - disc)).max(0.0).sqrt();
    ((s1 / scale - 1.0).abs()).max((s2 / scale - 1.0).abs())
}

/// Measured stitch widths and row heights (model units) of every knitted stitch whose
/// triangle's unwrap stretch is under `max_stretch`: `(widths, heights)`.
pub fn gauge(
    mesh: &TriMesh,
    knit: &Knit,
    spaces: &[PanelSpace],
    max_stretch: f64,
) -> (Vec<f64>, Vec<f64>) {
    let surface = Surface::new(mesh);
    let (mut ws, mut hs) = (Vec::new(), Vec::new());
    for (pi, space) in spaces.iter().enumerate() {
        let (a3, auv): (f64, f64) = space.tris.iter().fold((0.0, 0.0), |(a, b), &t| {
            let p = mesh.tris[t as usize]
                .map(|i| DVec3::from(mesh.positions[i as usize].map(f64::from)));
            let u =
                mesh.uv_tris[t as usize].map(|i| DVec2::from(mesh.uvs[i as usize].map(f64::from)));
            (
                a + 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length(),
                b + 0.5 * (u[1] - u[0]).perp_dot(u[2] - u[0]).abs(),
            )
        });
        let scale = (a3 / auv).sqrt();
        let on_surface = |s: f64, r: f64| {
            let e = space.embed(s, r, 0.0)?;
            Some((DVec3::from(surface.eval(&e).map(f64::from)), e.tri))
        };
        let length = |a: DVec2, b: DVec2| -> Option<f64> {
            let mut len = 0.0;
            let mut prev = on_surface(a.x, a.y)?.0;
            for i in 1..=8 {
                let q = a + (b - a) * (i as f64 / 8.0);
                let p = on_surface(q.x, q.y)?.0;
                len += p.distance(prev);
                prev = p;
            }
            Some(len)
        };
        for y in knit.yarns.iter().filter(|y| y.panel == pi as u32) {
            for c in y.columns.0..=y.columns.1 {
                let mid = DVec2::new(c as f64 + 0.5, y.row as f64 + 0.5);
                let Some((_, tri)) = on_surface(mid.x, mid.y) else {
                    continue;
                };
                if triangle_stretch(mesh, tri as usize, scale) >= max_stretch {
                    continue;
                }
                if let Some(w) = length(mid - DVec2::X * 0.5, mid + DVec2::X * 0.5) {
                    ws.push(w);
                }
                if let Some(h) = length(mid - DVec2::Y * 0.5, mid + DVec2::Y * 0.5) {
                    hs.push(h);
                }
            }
        }
    }
    (ws, hs)
}

fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    // Ericson, "Real-Time Collision Detection", §5.1.5.
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Distance (yarn radii) from every control point to its own mesh triangle (an upper bound
/// on its distance to the surface).
pub fn surface_distances(mesh: &TriMesh, knit: &Knit) -> Quantiles {
    let pos = |i: u32| DVec3::from(mesh.positions[i as usize].map(f64::from));
    let d = knit
        .yarns
        .iter()
        .flat_map(|y| y.points.iter().zip(&y.embed))
        .map(|(p, e)| {
            let [a, b, c] = mesh.tris[e.tri as usize].map(pos);
            let p = DVec3::from(p.map(f64::from));
            p.distance(closest_on_triangle(p, a, b, c)) / knit.yarn_radius
        })
        .collect();
    Quantiles::of(d)
}

/// Distance (model units) from every used triangle's centroid to the nearest control point.
pub fn centroid_distances(mesh: &TriMesh, knit: &Knit, spaces: &[PanelSpace]) -> Vec<f64> {
    let cell = (knit.options.stitch_width.max(knit.options.row_height)) as f32;
    let key = |p: Vec3| ((p / cell).floor()).as_ivec3().to_array();
    let mut grid: HashMap<[i32; 3], Vec<Vec3>> = HashMap::new();
    for y in &knit.yarns {
        for &p in &y.points {
            grid.entry(key(Vec3::from(p)))
                .or_default()
                .push(Vec3::from(p));
        }
    }
    spaces
        .iter()
        .flat_map(|s| s.tris.iter())
        .map(|&t| {
            let c = mesh.tris[t as usize]
                .iter()
                .map(|&i| Vec3::from(mesh.positions[i as usize]))
                .sum::<Vec3>()
                / 3.0;
            let k = key(c);
            let mut best = f32::INFINITY;
            for ring in 1..=4 {
                for dz in -ring..=ring {
                    for dy in -ring..=ring {
                        for dx in -ring..=ring {
                            if let Some(l) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                                for q in l {
                                    best = best.min(c.distance(*q));
                                }
                            }
                        }
                    }
                }
                if best <= (ring as f32 - 1.0) * cell {
                    break;
                }
            }
            f64::from(best)
        })
        .collect()
}

/// Seam gaps: along every seam edge (sampled at its quarter points), the distance from the
/// point to the nearest control point of each side's panel, in stitch widths; the larger of
/// the two sides per sample. A sewn seam has both sides' edge loops within a stitch of it.
pub fn seam_gaps(mesh: &TriMesh, knit: &Knit) -> Quantiles {
    let panels = crate::panels::find_panels(mesh, &vec![true; mesh.tris.len()]);
    let w = knit.options.stitch_width;
    let cell = w as f32;
    let key = |p: Vec3| ((p / cell).floor()).as_ivec3().to_array();
    let mut grid: HashMap<([i32; 3], u32), Vec<Vec3>> = HashMap::new();
    // Panels of the knit are numbered as find_panels numbers them (same mesh, same order),
    // but the knit skipped degenerate triangles: map through each yarn's own triangles.
    for y in &knit.yarns {
        for (p, e) in y.points.iter().zip(&y.embed) {
            let panel = panels.of_tri[e.tri as usize];
            grid.entry((key(Vec3::from(*p)), panel))
                .or_default()
                .push(Vec3::from(*p));
        }
    }
    let nearest = |q: Vec3, panel: u32| -> f32 {
        let k = key(q);
        let mut best = f32::INFINITY;
        for dz in -2..=2 {
            for dy in -2..=2 {
                for dx in -2..=2 {
                    if let Some(l) = grid.get(&([k[0] + dx, k[1] + dy, k[2] + dz], panel)) {
                        for p in l {
                            best = best.min(q.distance(*p));
                        }
                    }
                }
            }
        }
        best
    };
    let pos = |i: u32| Vec3::from(mesh.positions[i as usize]);
    let mut gaps = Vec::new();
    for (edge, tris) in &panels.seams {
        let (a, b) = (pos(edge[0]), pos(edge[1]));
        let sides = tris.map(|t| panels.of_tri[t as usize]);
        for f in [0.25, 0.5, 0.75] {
            let q = a.lerp(b, f);
            let g = sides.iter().map(|&s| nearest(q, s)).fold(0.0f32, f32::max);
            // Beyond two stitches: a seam along a part of the panel too narrow to knit.
            if g.is_finite() {
                gaps.push(f64::from(g) / w);
            }
        }
    }
    Quantiles::of(gaps)
}
