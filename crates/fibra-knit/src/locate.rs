//! Point location in stitch space: which panel triangle holds a point `(s, r)`, and where.
//!
//! How it works: every panel triangle has an image in stitch space (its corners' `(s, r)`);
//! a uniform grid of cells about two triangles wide lists the triangles whose bounds touch
//! each cell. A point is inside a triangle when its barycentric coordinates are all ≥ −1e-9;
//! among several (a fold of the map) the most interior one wins. A point outside the panel's
//! image (a loop that overhangs the panel's edge) takes the nearest triangle, with its
//! barycentric coordinates extrapolated: the panel's affine map carried past its edge.

use glam::DVec2;

/// Where a point lies: a panel triangle (index into the panel's list) and barycentrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub tri: u32,
    pub bary: [f64; 3],
    /// Whether the point is inside the triangle (not extrapolated).
    pub inside: bool,
}

/// A stitch-space point locator over one panel.
pub struct Locator {
    tris: Vec<[DVec2; 3]>,
    lo: DVec2,
    cell: f64,
    dims: (usize, usize),
    cells: Vec<Vec<u32>>,
}

fn barycentric(q: &[DVec2; 3], p: DVec2) -> Option<[f64; 3]> {
    let d = (q[1] - q[0]).perp_dot(q[2] - q[0]);
    if d.abs() < 1e-300 {
        return None;
    }
    let b1 = (p - q[0]).perp_dot(q[2] - q[0]) / d;
    let b2 = (q[1] - q[0]).perp_dot(p - q[0]) / d;
    Some([1.0 - b1 - b2, b1, b2])
}

fn seg_dist2(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
    (a + ab * t - p).length_squared()
}

impl Locator {
    /// A locator over triangles given by their stitch-space corners.
    pub fn new(tris: Vec<[DVec2; 3]>) -> Locator {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        let mut ext = Vec::with_capacity(tris.len());
        for q in &tris {
            let (a, b) = (q[0].min(q[1]).min(q[2]), q[0].max(q[1]).max(q[2]));
            lo = lo.min(a);
            hi = hi.max(b);
            ext.push((b - a).max_element());
        }
        if tris.is_empty() {
            lo = DVec2::ZERO;
            hi = DVec2::ONE;
        }
        ext.sort_unstable_by(|a, b| a.total_cmp(b));
        let median = ext.get(ext.len() / 2).copied().unwrap_or(1.0);
        // Cells about two triangles wide, at most ~4 M of them.
        let span = (hi - lo).max(DVec2::splat(1e-9));
        let mut cell = (2.0 * median).max(1e-9);
        while (span.x / cell).ceil() * (span.y / cell).ceil() > 4.0e6 {
            cell *= 2.0;
        }
        let dims = (
            ((span.x / cell).ceil() as usize).max(1),
            ((span.y / cell).ceil() as usize).max(1),
        );
        let mut cells = vec![Vec::new(); dims.0 * dims.1];
        for (i, q) in tris.iter().enumerate() {
            let (a, b) = (q[0].min(q[1]).min(q[2]), q[0].max(q[1]).max(q[2]));
            let (x0, y0) = Self::cell_of(lo, cell, dims, a);
            let (x1, y1) = Self::cell_of(lo, cell, dims, b);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    cells[y * dims.0 + x].push(i as u32);
                }
            }
        }
        Locator {
            tris,
            lo,
            cell,
            dims,
            cells,
        }
    }

    fn cell_of(lo: DVec2, cell: f64, dims: (usize, usize), p: DVec2) -> (usize, usize) {
        let c = (p - lo) / cell;
        (
            (c.x.floor().max(0.0) as usize).min(dims.0 - 1),
            (c.y.floor().max(0.0) as usize).min(dims.1 - 1),
        )
    }

    /// The triangle holding `p`, if any (not extrapolated).
    pub fn inside(&self, p: DVec2) -> Option<Hit> {
        let c = (p - self.lo) / self.cell;
        if c.x < 0.0 || c.y < 0.0 || c.x >= self.dims.0 as f64 || c.y >= self.dims.1 as f64 {
            return None;
        }
        let (x, y) = (c.x as usize, c.y as usize);
        let mut best: Option<Hit> = None;
        for &t in &self.cells[y * self.dims.0 + x] {
            let Some(b) = barycentric(&self.tris[t as usize], p) else {
                continue;
            };
            let m = b[0].min(b[1]).min(b[2]);
            if m >= -1e-9 && best.is_none_or(|h| m > h.bary[0].min(h.bary[1]).min(h.bary[2])) {
                best = Some(Hit {
                    tri: t,
                    bary: b,
                    inside: true,
                });
            }
        }
        best
    }

    /// The triangle holding `p`, or the nearest one with extrapolated barycentrics.
    pub fn locate(&self, p: DVec2) -> Option<Hit> {
        if let Some(h) = self.inside(p) {
            return Some(h);
        }
        let (cx, cy) = Self::cell_of(self.lo, self.cell, self.dims, p);
        let mut best: Option<(f64, u32)> = None;
        let max_ring = self.dims.0.max(self.dims.1);
        for ring in 0..=max_ring {
            let (x0, x1) = (cx.saturating_sub(ring), (cx + ring).min(self.dims.0 - 1));
            let (y0, y1) = (cy.saturating_sub(ring), (cy + ring).min(self.dims.1 - 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    if x != x0 && x != x1 && y != y0 && y != y1 {
                        continue;
                    }
                    for &t in &self.cells[y * self.dims.0 + x] {
                        let q = &self.tris[t as usize];
                        let d = (0..3)
                            .map(|k| seg_dist2(p, q[k], q[(k + 1) % 3]))
                            .fold(f64::INFINITY, f64::min);
                        if best.is_none_or(|(bd, bt)| d < bd || (d == bd && t < bt)) {
                            best = Some((d, t));
                        }
                    }
                }
            }
            // A nearer triangle than `best` can only be in rings up to its distance.
            if let Some((d, _)) = best {
                if (ring as f64) * self.cell >= d.sqrt() + self.cell {
                    break;
                }
            }
        }
        let (_, t) = best?;
        let b = barycentric(&self.tris[t as usize], p)?;
        Some(Hit {
            tri: t,
            bary: b,
            inside: false,
        })
    }
}
