//! The fiber-level ambient table: how much of the environment a point inside a yarn sees
//! through the yarn's own plies and fibers, by direction (after the ambient precomputation of
//! Wu & Yuksel's TVCG journal version, reference §3.5; their exact table is unverified, this is
//! fibra's own construction from its yarn model).
//!
//! How it works: a straight yarn of the type is generated on the CPU, every fiber of every ply
//! (the table's own periods, loops included) as a polyline of capsules of the fiber radius,
//! over `length_radii` yarn radii R (R = [`fibra_model::YarnParams::yarn_radius`]) and binned
//! in a uniform grid. A point at distance `r·R` from the yarn axis sees direction ω unless a ray
//! from it hits a fiber before leaving the yarn's cylinder of radius R (the fiber the point lies
//! on is skipped: its own surface is the shading's N·L). A ray that leaves through the ends of
//! the sampled yarn instead counts as blocked: it runs on inside a yarn that continues.
//!
//! The table is indexed by
//! - `r` ∈ [0, 1]: the point's distance from the yarn axis over R (`radial_bins`),
//! - `Δφ` ∈ [−π, π): the azimuth of ω about the yarn tangent T, measured from the point's
//!   outward radial direction e_r toward T × e_r (`azimuth_bins`, periodic),
//! - `cos θ = ω·T` ∈ [−1, 1] (`polar_bins`, uniform in cos θ: equal solid angles),
//!
//! and averaged over the ply phase (the point's azimuth about the axis and its place along z):
//! the plies turn a full circle every ply pitch, a few yarn radii, so a fragment's ply phase
//! changes faster than the light does. Each cell holds two values:
//! - `visibility` V: the fraction of rays, from points uniform over the cell's annulus (random
//!   azimuth, random z in the middle of the yarn) in directions uniform over the cell's solid
//!   angle, that escape. The renderer multiplies each environment light by V at the light's
//!   direction (self-shadowing inside the yarn).
//! - `cosine_visibility` A: for a surface whose normal n points at the cell's centre direction,
//!   `A = Σ_c V_c W_c / Σ_c W_c` over all direction cells c of the same r, with
//!   `W_c = ∫_c max(n·ω, 0) dω` (4 × 4 sub-samples a cell): the fraction of the clamped-cosine
//!   irradiance that gets through (1 with nothing in the way). The renderer multiplies the
//!   spherical-harmonics remainder's irradiance at n by it.
//!
//! Sampling is deterministic: every cell draws from its own SplitMix64 stream seeded by the
//! cell index and the yarn seed, so the table is the same on any thread count. Cells are
//! computed in parallel (rayon); the geometry is shared read-only.

use fibra_model::yarn::{fiber_point_in_yarn, FiberTable, YarnConsts};
use fibra_model::YarnParams;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::f32::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AmbientTableOptions {
    pub radial_bins: u32,
    pub azimuth_bins: u32,
    pub polar_bins: u32,
    /// Rays per cell.
    pub rays_per_cell: u32,
    /// Length of the sampled straight yarn, in yarn radii.
    pub length_radii: u32,
}

impl Default for AmbientTableOptions {
    fn default() -> Self {
        AmbientTableOptions {
            radial_bins: 8,
            azimuth_bins: 16,
            polar_bins: 8,
            rays_per_cell: 256,
            length_radii: 24,
        }
    }
}

/// The largest bin count per axis and rays per cell accepted (larger requests are clamped).
pub const MAX_BINS: u32 = 64;
pub const MAX_RAYS_PER_CELL: u32 = 65536;

/// A computed table (see the module documentation). Cell `(i_r, i_φ, i_θ)` is at
/// `(i_θ · azimuth_bins + i_φ) · radial_bins + i_r`: a 3D texture of width `radial_bins`,
/// height `azimuth_bins`, depth `polar_bins`.
#[derive(Clone, Debug, PartialEq)]
pub struct AmbientTable {
    pub radial_bins: u32,
    pub azimuth_bins: u32,
    pub polar_bins: u32,
    /// R, yarn units: r = 1 is this far from the axis.
    pub yarn_radius: f32,
    pub visibility: Vec<f32>,
    pub cosine_visibility: Vec<f32>,
}

/// One cell's domain: r over R, Δφ, cos θ ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub r: (f32, f32),
    pub azimuth: (f32, f32),
    pub cos_theta: (f32, f32),
}

impl AmbientTable {
    /// The index of cell `(i_r, i_φ, i_θ)`.
    pub fn index(&self, ir: u32, ia: u32, ip: u32) -> usize {
        ((ip * self.azimuth_bins + ia) * self.radial_bins + ir) as usize
    }

    /// The domain of cell `(i_r, i_φ, i_θ)`.
    pub fn cell(&self, ir: u32, ia: u32, ip: u32) -> Cell {
        cell_of(
            (self.radial_bins, self.azimuth_bins, self.polar_bins),
            ir,
            ia,
            ip,
        )
    }

    /// The cell holding `r` (over R), `Δφ` (radians, any), `cos θ`: nearest, clamped in r and
    /// cos θ, periodic in Δφ. The GLSL twin (`ambient_lookup` in
    /// `shaders/render/environment.glsl`) filters linearly between cell centres.
    pub fn cell_at(&self, r: f32, azimuth: f32, cos_theta: f32) -> (u32, u32, u32) {
        let bin = |x: f32, n: u32| ((x * n as f32).floor().max(0.0) as u32).min(n - 1);
        let a = (azimuth + PI).rem_euclid(2.0 * PI) / (2.0 * PI);
        (
            bin(r, self.radial_bins),
            bin(a, self.azimuth_bins),
            bin(0.5 * (cos_theta + 1.0), self.polar_bins),
        )
    }

    /// RG8 texels (R = visibility, G = cosine visibility), in cell order.
    pub fn rg8(&self) -> Vec<u8> {
        let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        self.visibility
            .iter()
            .zip(&self.cosine_visibility)
            .flat_map(|(v, a)| [q(*v), q(*a)])
            .collect()
    }

    /// Bytes the table holds as RG8 (on the GPU).
    pub fn gpu_bytes(&self) -> usize {
        self.visibility.len() * 2
    }
}

fn cell_of(bins: (u32, u32, u32), ir: u32, ia: u32, ip: u32) -> Cell {
    let (nr, na, np) = (bins.0 as f32, bins.1 as f32, bins.2 as f32);
    Cell {
        r: (ir as f32 / nr, (ir + 1) as f32 / nr),
        azimuth: (
            -PI + 2.0 * PI * ia as f32 / na,
            -PI + 2.0 * PI * (ia + 1) as f32 / na,
        ),
        cos_theta: (
            -1.0 + 2.0 * ip as f32 / np,
            -1.0 + 2.0 * (ip + 1) as f32 / np,
        ),
    }
}

/// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014): a small deterministic stream per cell.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The straight yarn's fibers as capsules, binned in a grid.
pub struct YarnGeometry {
    /// Capsule end points, yarn units (yarn along +z).
    pub segments: Vec<(Vec3, Vec3)>,
    pub fiber_radius: f32,
    /// R.
    pub yarn_radius: f32,
    /// z extent of the sampled yarn.
    pub length: f32,
    grid: Grid,
}

struct Grid {
    /// Cells per axis: x, y over [−R, R], z over [0, length].
    n: [usize; 3],
    cell: Vec3,
    lo: Vec3,
    /// Segment indices per cell, CSR.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl YarnGeometry {
    /// Every fiber of the yarn of `params` / `table` along +z over `length_radii` · R.
    pub fn new(params: &YarnParams, table: &FiberTable, length_radii: u32) -> YarnGeometry {
        let c = YarnConsts::new(params);
        let big_r = params.yarn_radius().max(1e-6);
        let length = length_radii.max(2) as f32 * big_r;
        let rf = params.fiber_radius.max(0.0);
        // Polyline step: a tenth of the smaller of the fiber pitch and the yarn radius, so a
        // capsule chain follows the helix to a few percent of a fiber radius.
        let step = (0.1 * params.fiber_pitch.abs().min(big_r)).max(big_r * 1e-3);
        let n = (length / step).ceil() as usize;
        let mut segments = Vec::new();
        for ply in 0..table.ply_count {
            for j in 0..table.fibers_per_ply {
                let (f, periods) = table.fiber(ply, j);
                let mut prev: Option<Vec3> = None;
                for k in 0..=n {
                    let z = length * k as f32 / n as f32;
                    let p = fiber_point_in_yarn(&c, f, periods, z).p;
                    let p = Vec3::new(p.x, p.y, z);
                    if let Some(a) = prev {
                        // A hair's free end does not join the next period: skip long jumps.
                        if (p - a).length() < 4.0 * step + 4.0 * rf {
                            segments.push((a, p));
                        }
                    }
                    prev = Some(p);
                }
            }
        }
        let grid = Grid::new(&segments, rf, big_r, length);
        YarnGeometry {
            segments,
            fiber_radius: rf,
            yarn_radius: big_r,
            length,
            grid,
        }
    }

    /// The distance from `o` along unit `d` to where the ray leaves the yarn's cylinder of
    /// radius R, and whether it leaves through the side (not the ends).
    pub fn exit(&self, o: Vec3, d: Vec3) -> (f32, bool) {
        let (a, b, cc) = (
            d.x * d.x + d.y * d.y,
            2.0 * (o.x * d.x + o.y * d.y),
            o.x * o.x + o.y * o.y - self.yarn_radius * self.yarn_radius,
        );
        let side = if a > 1e-12 {
            let disc = (b * b - 4.0 * a * cc).max(0.0);
            ((-b + disc.sqrt()) / (2.0 * a)).max(0.0)
        } else {
            f32::INFINITY
        };
        let ends = if d.z > 1e-12 {
            (self.length - o.z) / d.z
        } else if d.z < -1e-12 {
            -o.z / d.z
        } else {
            f32::INFINITY
        };
        if side <= ends {
            (side, true)
        } else {
            (ends.max(0.0), false)
        }
    }

    /// Whether segment `i` blocks the ray `o + t d`, 0 < t ≤ t_max: it passes within the fiber
    /// radius, and `o` itself does not lie in that capsule (the fiber the point is on).
    pub fn blocks(&self, i: usize, o: Vec3, d: Vec3, t_max: f32) -> bool {
        let (a, b) = self.segments[i];
        let rf2 = self.fiber_radius * self.fiber_radius;
        if point_segment_distance2(o, a, b) <= rf2 * 1.0001 {
            return false;
        }
        segment_segment_distance2(o, o + d * t_max, a, b) < rf2
    }

    /// Whether the ray from `o` in unit direction `d` escapes (grid traversal).
    pub fn escapes(&self, o: Vec3, d: Vec3) -> bool {
        let (t_max, side) = self.exit(o, d);
        if self
            .grid
            .any_hit(o, d, t_max, |i| self.blocks(i as usize, o, d, t_max))
        {
            return false;
        }
        side
    }

    /// Bytes the capsules and their grid hold while the table is computed.
    pub fn bytes(&self) -> usize {
        self.segments.len() * std::mem::size_of::<(Vec3, Vec3)>()
            + (self.grid.items.len() + self.grid.start.len()) * 4
    }

    /// [`YarnGeometry::escapes`] by testing every segment (the brute force the tests compare
    /// against).
    pub fn escapes_brute_force(&self, o: Vec3, d: Vec3) -> bool {
        let (t_max, side) = self.exit(o, d);
        side && !(0..self.segments.len()).any(|i| self.blocks(i, o, d, t_max))
    }
}

/// Squared distance from `p` to segment `a b`.
fn point_segment_distance2(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-30)).clamp(0.0, 1.0);
    (a + ab * t - p).length_squared()
}

/// Squared distance between segments `p1 q1` and `p2 q2` (Ericson, "Real-Time Collision
/// Detection", 2005, §5.1.9, ClosestPtSegmentSegment).
fn segment_segment_distance2(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> f32 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let eps = 1e-20;
    let (s, t);
    if a <= eps && e <= eps {
        return r.length_squared();
    }
    if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).length_squared()
}

impl Grid {
    fn new(segments: &[(Vec3, Vec3)], rf: f32, big_r: f32, length: f32) -> Grid {
        // Cells about R/6 wide across, as long along z.
        let lo = Vec3::new(-big_r - rf, -big_r - rf, -rf);
        let ext = Vec3::new(2.0 * (big_r + rf), 2.0 * (big_r + rf), length + 2.0 * rf);
        let h = big_r / 6.0;
        let n = [
            ((ext.x / h).ceil() as usize).clamp(1, 64),
            ((ext.y / h).ceil() as usize).clamp(1, 64),
            ((ext.z / h).ceil() as usize).clamp(1, 4096),
        ];
        let cell = Vec3::new(
            ext.x / n[0] as f32,
            ext.y / n[1] as f32,
            ext.z / n[2] as f32,
        );
        let cells = n[0] * n[1] * n[2];
        let range = |a: Vec3, b: Vec3| {
            let mn = (a.min(b) - Vec3::splat(rf) - lo) / cell;
            let mx = (a.max(b) + Vec3::splat(rf) - lo) / cell;
            let c = |v: f32, k: usize| (v.floor().max(0.0) as usize).min(n[k] - 1);
            (
                [c(mn.x, 0), c(mn.y, 1), c(mn.z, 2)],
                [c(mx.x, 0), c(mx.y, 1), c(mx.z, 2)],
            )
        };
        let mut count = vec![0u32; cells + 1];
        let each = |f: &mut dyn FnMut(usize, usize)| {
            for (i, (a, b)) in segments.iter().enumerate() {
                let (mn, mx) = range(*a, *b);
                for z in mn[2]..=mx[2] {
                    for y in mn[1]..=mx[1] {
                        for x in mn[0]..=mx[0] {
                            f(i, (z * n[1] + y) * n[0] + x);
                        }
                    }
                }
            }
        };
        each(&mut |_, c| count[c + 1] += 1);
        for c in 0..cells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[cells] as usize];
        each(&mut |i, c| {
            items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        });
        Grid {
            n,
            cell,
            lo,
            start: count,
            items,
        }
    }

    /// Walks the cells the ray `o + t d`, 0 ≤ t ≤ t_max, crosses (Amanatides & Woo, "A Fast
    /// Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987) until `hit` says yes.
    fn any_hit(&self, o: Vec3, d: Vec3, t_max: f32, mut hit: impl FnMut(u32) -> bool) -> bool {
        let p = (o - self.lo) / self.cell;
        let mut c = [0i64; 3];
        let mut step = [0i64; 3];
        let mut t_next = [f32::INFINITY; 3];
        let mut t_delta = [f32::INFINITY; 3];
        for k in 0..3 {
            c[k] = (p[k].floor() as i64).clamp(0, self.n[k] as i64 - 1);
            if d[k] > 0.0 {
                step[k] = 1;
                t_delta[k] = self.cell[k] / d[k];
                t_next[k] = ((c[k] + 1) as f32 - p[k]) * self.cell[k] / d[k];
            } else if d[k] < 0.0 {
                step[k] = -1;
                t_delta[k] = -self.cell[k] / d[k];
                t_next[k] = (c[k] as f32 - p[k]) * self.cell[k] / d[k];
            }
        }
        loop {
            let i = ((c[2] as usize * self.n[1]) + c[1] as usize) * self.n[0] + c[0] as usize;
            let (a, b) = (self.start[i] as usize, self.start[i + 1] as usize);
            if self.items[a..b].iter().any(|&s| hit(s)) {
                return true;
            }
            // The next cell boundary along the axis reached first.
            let k = if t_next[0] <= t_next[1] && t_next[0] <= t_next[2] {
                0
            } else if t_next[1] <= t_next[2] {
                1
            } else {
                2
            };
            if t_next[k] > t_max {
                return false;
            }
            c[k] += step[k];
            if c[k] < 0 || c[k] >= self.n[k] as i64 {
                return false;
            }
            t_next[k] += t_delta[k];
        }
    }
}

/// A sample of cell `cell`: a point uniform over its annulus (random azimuth ψ, z in the middle
/// third of the yarn) and a direction uniform over its solid angle, in yarn space.
pub fn sample_cell(geom: &YarnGeometry, cell: &Cell, rng: &mut SplitMix64) -> (Vec3, Vec3) {
    let (r0, r1) = cell.r;
    let r = (r0 * r0 + (r1 * r1 - r0 * r0) * rng.next_f32()).sqrt() * geom.yarn_radius;
    let psi = 2.0 * PI * rng.next_f32();
    let z = geom.length * (1.0 + rng.next_f32()) / 3.0;
    let e_r = Vec2::new(psi.cos(), psi.sin());
    let o = (e_r * r).extend(z);
    let ct = cell.cos_theta.0 + (cell.cos_theta.1 - cell.cos_theta.0) * rng.next_f32();
    let dphi = cell.azimuth.0 + (cell.azimuth.1 - cell.azimuth.0) * rng.next_f32();
    (o, direction_in_point_frame(e_r, dphi, ct))
}

/// The yarn-space direction at azimuth `Δφ` from the point's radial direction `e_r` (toward
/// T × e_r, T = +z) and `cos θ` to +z.
pub fn direction_in_point_frame(e_r: Vec2, dphi: f32, cos_theta: f32) -> Vec3 {
    let st = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let e_phi = Vec2::new(-e_r.y, e_r.x);
    let perp = e_r * dphi.cos() + e_phi * dphi.sin();
    (perp * st).extend(cos_theta)
}

/// Compute the table of `params` / `table` (deterministic, parallel over cells).
pub fn compute_ambient_table(
    params: &YarnParams,
    table: &FiberTable,
    seed: u64,
    opts: &AmbientTableOptions,
) -> AmbientTable {
    let clampb = |n: u32| n.clamp(1, MAX_BINS);
    let bins = (
        clampb(opts.radial_bins),
        clampb(opts.azimuth_bins),
        clampb(opts.polar_bins),
    );
    let rays = opts.rays_per_cell.clamp(1, MAX_RAYS_PER_CELL);
    let geom = YarnGeometry::new(params, table, opts.length_radii);
    let cells = (bins.0 * bins.1 * bins.2) as usize;
    let visibility: Vec<f32> = (0..cells)
        .into_par_iter()
        .map(|i| {
            let ir = i as u32 % bins.0;
            let ia = (i as u32 / bins.0) % bins.1;
            let ip = i as u32 / (bins.0 * bins.1);
            let cell = cell_of(bins, ir, ia, ip);
            let mut rng = SplitMix64::new(seed ^ (i as u64).wrapping_mul(0xA076_1D64_78BD_642F));
            let escaped = (0..rays)
                .filter(|_| {
                    let (o, d) = sample_cell(&geom, &cell, &mut rng);
                    geom.escapes(o, d)
                })
                .count();
            escaped as f32 / rays as f32
        })
        .collect();
    let cosine_visibility = cosine_weighted(&visibility, bins);
    AmbientTable {
        radial_bins: bins.0,
        azimuth_bins: bins.1,
        polar_bins: bins.2,
        yarn_radius: geom.yarn_radius,
        visibility,
        cosine_visibility,
    }
}

/// A of every cell from V (see the module documentation).
fn cosine_weighted(v: &[f32], bins: (u32, u32, u32)) -> Vec<f32> {
    const SUB: u32 = 4;
    let e_r = Vec2::X;
    let centre = |ia: u32, ip: u32, sa: f32, sp: f32| {
        let c = cell_of(bins, 0, ia, ip);
        let a = c.azimuth.0 + (c.azimuth.1 - c.azimuth.0) * sa;
        let ct = c.cos_theta.0 + (c.cos_theta.1 - c.cos_theta.0) * sp;
        direction_in_point_frame(e_r, a, ct)
    };
    // Sub-sample directions of every direction cell (equal solid angles).
    let dirs: Vec<Vec<Vec3>> = (0..bins.1 * bins.2)
        .map(|k| {
            let (ia, ip) = (k % bins.1, k / bins.1);
            (0..SUB * SUB)
                .map(|s| {
                    let sa = ((s % SUB) as f32 + 0.5) / SUB as f32;
                    let sp = ((s / SUB) as f32 + 0.5) / SUB as f32;
                    centre(ia, ip, sa, sp)
                })
                .collect()
        })
        .collect();
    let mut out = vec![0.0; v.len()];
    for ip in 0..bins.2 {
        for ia in 0..bins.1 {
            let n = centre(ia, ip, 0.5, 0.5);
            let w: Vec<f32> = dirs
                .iter()
                .map(|ds| ds.iter().map(|d| n.dot(*d).max(0.0)).sum())
                .collect();
            let total: f32 = w.iter().sum();
            for ir in 0..bins.0 {
                let mut s = 0.0;
                for (k, wk) in w.iter().enumerate() {
                    let (ja, jp) = (k as u32 % bins.1, k as u32 / bins.1);
                    s += v[((jp * bins.1 + ja) * bins.0 + ir) as usize] * wk;
                }
                out[((ip * bins.1 + ia) * bins.0 + ir) as usize] = s / total.max(1e-12);
            }
        }
    }
    out
}

fn cache() -> &'static Mutex<HashMap<String, Arc<AmbientTable>>> {
    static CACHE: OnceLock<Mutex<HashMap<String, Arc<AmbientTable>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// [`compute_ambient_table`] through an in-memory cache keyed by (the parameters' debug text,
/// `seed`, `opts`), as [`crate::cached_core_texture`]; `table` must be the table of `params`
/// and `seed`.
pub fn cached_ambient_table(
    params: &YarnParams,
    seed: u64,
    table: &FiberTable,
    opts: &AmbientTableOptions,
) -> Arc<AmbientTable> {
    let key = format!("{params:?}|{seed}|{opts:?}");
    let lock = |m: &'static Mutex<_>| m.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(t) = lock(cache()).get(&key) {
        return Arc::clone(t);
    }
    let t = Arc::new(compute_ambient_table(params, table, seed, opts));
    Arc::clone(lock(cache()).entry(key).or_insert(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distances_are_right() {
        let d = segment_segment_distance2(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.5, 1.0, -1.0),
            Vec3::new(0.5, 1.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-6);
        let d = segment_segment_distance2(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-6);
        assert!(
            (point_segment_distance2(Vec3::new(0.5, 2.0, 0.0), Vec3::ZERO, Vec3::X) - 4.0).abs()
                < 1e-6
        );
    }

    #[test]
    fn directions_in_the_point_frame() {
        // Δφ = 0 is outward, π/2 toward T × e_r.
        let e = Vec2::new(0.0, 1.0);
        assert!((direction_in_point_frame(e, 0.0, 0.0) - Vec3::Y).length() < 1e-6);
        assert!((direction_in_point_frame(e, 0.5 * PI, 0.0) - Vec3::NEG_X).length() < 1e-6);
        assert!((Vec3::Z.cross(Vec3::Y) - Vec3::NEG_X).length() < 1e-6);
        assert!((direction_in_point_frame(e, 1.0, 1.0) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn cosine_visibility_of_an_open_sky_is_one_and_of_half_a_sky_between() {
        let bins = (2, 8, 6);
        let open = vec![1.0; 96];
        assert!(cosine_weighted(&open, bins)
            .iter()
            .all(|a| (a - 1.0).abs() < 1e-5));
        // Blocked inward (|Δφ| > π/2): an outward normal sees nearly all, an inward one little.
        let mut v = vec![0.0; 96];
        for ip in 0..6 {
            for ia in 0..8 {
                let c = cell_of(bins, 0, ia, ip);
                let mid = 0.5 * (c.azimuth.0 + c.azimuth.1);
                for ir in 0..2 {
                    v[((ip * 8 + ia) * 2 + ir) as usize] =
                        if mid.abs() < 0.5 * PI { 1.0 } else { 0.0 };
                }
            }
        }
        let a = cosine_weighted(&v, bins);
        let out = a[((3 * 8 + 4) * 2) as usize]; // Δφ ≈ 0 (cell 4 of 8 starts at 0), cos θ ≈ 0
        let inward = a[((3 * 8) * 2) as usize]; // Δφ ≈ −π
        assert!(out > 0.8 && inward < 0.2, "{out} {inward}");
    }
}
