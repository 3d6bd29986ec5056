//! Stitches on a panel's lattice, and the yarn centre line of each run of them.
//!
//! How it works: stitch `(c, k)` is kept when nine points of its loop's box in stitch space,
//! `s ∈ {c, c+½, c+1}` × `r ∈ {k+½−R, k+½, k+½+R}` (R = [`crate::LOOP_REACH_ROWS`]), lie on the
//! panel. A run is a maximal row of kept stitches of one colour. Its centre line, in stitch space,
//! is the plain-knit loop ([`fibra_model::samples::knit_loop`], yarn radii) one stitch after the
//! other, `s = c + x/W`, `r = k + ½ + y/H`, offset `z·ρ·S(τ)` along the normal (ρ the yarn radius).
//! The sign `S` is the pattern's: along the legs and feet it is the stitch's own (+1 knit,
//! −1 purl), blended with a smoothstep over ±0.2 rad about each foot where a knit meets a purl
//! (the yarn crosses the fabric's mid-plane between them, as in a rib); over the head
//! (|t − π| < π/4, where the depth `cos 2t` changes sign, blended over ±0.3 rad) it is the sign
//! of the stitch above, whose legs pass through this head from the other side. The line is
//! sampled 64 times a stitch, carried to the surface, and resampled at equal arc length in
//! space ([`crate::SPACING_RADII`] yarn radii); each resampled point is embedded anew, so the
//! control points are exactly the embedding's evaluation.

use crate::pattern::Pattern;
use crate::{
    Coloring, Embed, KnitOptions, PanelSpace, Surface, Yarn, LOOP_REACH_ROWS, SPACING_RADII,
};
use fibra_model::samples::{knit_loop, KNIT_ROW, KNIT_WIDTH};
use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// A run of consecutive stitches of one row.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub panel: u32,
    pub row: i64,
    pub c0: i64,
    pub c1: i64,
    pub color: u32,
}

/// Dense samples per stitch before resampling.
const SAMPLES_PER_STITCH: usize = 64;
/// Half-width (radians of t) of the knit–purl blend about a foot: narrow, so that the yarn
/// crosses the mid-plane between the two legs below rather than over one of them (seed's
/// closest approach: 0.69 r at 0.6, 0.98 at 0.3, 1.21 at 0.2).
const FOOT_BLEND: f64 = 0.2;
/// Half-width (radians of t) of the head's blend.
const HEAD_BLEND: f64 = 0.3;
/// Depth factor of feet that lie over a row of the other kind (garter, seed), and the range
/// of distance from the foot (radians of t) over which it fades to 1. Searched on the flat
/// lattice: 3 lifts garter's closest approach from 0.05 r to 1.42 r; more makes a fabric thicker
/// than any real one.
const FOOT_DEPTH: f64 = 3.0;
const FOOT_DEEP: (f64, f64) = (0.7, 1.3);

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn color_of(coloring: &Coloring, pattern: &Pattern, panel: u32, c: i64, k: i64) -> u32 {
    match coloring {
        Coloring::None => 0,
        Coloring::Stripes(n) => (k.div_euclid(i64::from((*n).max(1)))) as u32,
        Coloring::Panel => panel,
        Coloring::Cells(None) => u32::from(pattern.at(c, k) == crate::pattern::Stitch::Purl),
        Coloring::Cells(Some(chart)) => {
            let row = &chart[k.rem_euclid(chart.len() as i64) as usize];
            u32::from(row[c.rem_euclid(row.len() as i64) as usize])
        }
    }
}

/// The runs of a panel, bottom row first, each row's runs by increasing column.
pub fn runs(space: &PanelSpace, pattern: &Pattern, coloring: &Coloring, panel: u32) -> Vec<Run> {
    let (mut lo, mut hi) = (
        glam::DVec2::splat(f64::INFINITY),
        glam::DVec2::splat(f64::NEG_INFINITY),
    );
    for p in &space.field.sr {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let (c_lo, cols) = (lo.x.floor() as i64, hi.x.floor() as i64);
    let mut out = Vec::new();
    for k in lo.y.floor() as i64..=hi.y.floor() as i64 {
        let kept = |c: i64| {
            let rc = k as f64 + 0.5;
            [c as f64, c as f64 + 0.5, c as f64 + 1.0].iter().all(|&s| {
                [rc - LOOP_REACH_ROWS, rc, rc + LOOP_REACH_ROWS]
                    .iter()
                    .all(|&r| space.contains(s, r))
            })
        };
        let mut c = c_lo;
        while c <= cols {
            if !kept(c) {
                c += 1;
                continue;
            }
            let color = color_of(coloring, pattern, panel, c, k);
            let c0 = c;
            while c < cols && kept(c + 1) && color_of(coloring, pattern, panel, c + 1, k) == color {
                c += 1;
            }
            out.push(Run {
                panel,
                row: k,
                c0,
                c1: c,
                color,
            });
            c += 1;
        }
    }
    // Stripes count from the panel's first knitted row, as a knitter counts from the cast-on
    // (unless rows are shared between panels: then stripes line up across the seams).
    let first = out
        .first()
        .map(|r| r.row)
        .filter(|_| !space.field.rows_aligned);
    if let (Coloring::Stripes(n), Some(first)) = (coloring, first) {
        for r in &mut out {
            r.color = ((r.row - first).div_euclid(i64::from((*n).max(1)))) as u32;
        }
    }
    out
}

/// Stitch-space point `(s, r)` and offset (model units) of a run at parameter `tau`
/// (one stitch per 2π from the run's first foot).
pub fn centre_line(run: &Run, pattern: &Pattern, radius: f64, tau: f64) -> (f64, f64, f64) {
    let n = run.c1 - run.c0 + 1;
    let j = ((tau / TAU).floor() as i64).clamp(0, n - 1);
    let t = tau - TAU * j as f64;
    let c = run.c0 + j;
    let sign = |c: i64| pattern.at(c, run.row).sign();
    // Legs and feet: the stitch's own sign, blended about each foot with its neighbour's.
    let mut leg = sign(c);
    if t < FOOT_BLEND && j > 0 {
        let w = smoothstep(-FOOT_BLEND, FOOT_BLEND, t);
        leg = sign(c - 1) * (1.0 - w) + sign(c) * w;
    } else if t > TAU - FOOT_BLEND && j < n - 1 {
        let w = smoothstep(-FOOT_BLEND, FOOT_BLEND, t - TAU);
        leg = sign(c) * (1.0 - w) + sign(c + 1) * w;
    }
    // The head: the sign of the stitch above, whose legs pass through it.
    let head = 1.0 - smoothstep(PI / 4.0 - HEAD_BLEND, PI / 4.0 + HEAD_BLEND, (t - PI).abs());
    let above = pattern.at(c, run.row + 1).sign();
    let s_sign = leg * (1.0 - head) + above * head;
    // Feet over a row of the other kind (garter, seed) would meet that row's legs on the same
    // side: they pass further out, over them.
    let below_differs = |c: i64| pattern.at(c, run.row - 1) != pattern.at(c, run.row);
    let (foot_dist, junction) = if t < PI { (t, c) } else { (TAU - t, c + 1) };
    let conflict = below_differs(junction - 1) || below_differs(junction);
    let foot = 1.0 - smoothstep(FOOT_DEEP.0, FOOT_DEEP.1, foot_dist);
    let depth = if conflict {
        1.0 + (FOOT_DEPTH - 1.0) * foot
    } else {
        1.0
    };
    let [x, y, z] = knit_loop(t);
    (
        c as f64 + x / KNIT_WIDTH,
        run.row as f64 + 0.5 + y / KNIT_ROW,
        z * s_sign * depth * radius,
    )
}

/// Build the yarn of one run: control points and their embedding.
pub fn build_yarn(
    space: &PanelSpace,
    surface: &Surface,
    run: &Run,
    opts: &KnitOptions,
    radius: f64,
) -> Option<Yarn> {
    let n = (run.c1 - run.c0 + 1) as usize;
    let m = n * SAMPLES_PER_STITCH;
    let tau_end = TAU * n as f64;
    // Dense samples in stitch space and on the surface.
    let mut fab = Vec::with_capacity(m + 1);
    let mut world = Vec::with_capacity(m + 1);
    for i in 0..=m {
        let tau = tau_end * i as f64 / m as f64;
        let (s, r, z) = centre_line(run, &opts.pattern, radius, tau);
        let e = space.embed(s, r, z)?;
        fab.push(tau);
        world.push(DVec3::from(surface.eval(&e).map(f64::from)));
    }
    let mut acc = Vec::with_capacity(m + 1);
    let mut len = 0.0;
    acc.push(0.0);
    for i in 1..=m {
        len += (world[i] - world[i - 1]).length();
        acc.push(len);
    }
    let spacing = SPACING_RADII * radius;
    let count = ((len / spacing).round() as usize).max(3);
    let mut embed: Vec<Embed> = Vec::with_capacity(count + 1);
    let mut k = 0;
    for i in 0..=count {
        let target = len * i as f64 / count as f64;
        while k + 1 < m && acc[k + 1] < target {
            k += 1;
        }
        let w = ((target - acc[k]) / (acc[k + 1] - acc[k]).max(1e-300)).clamp(0.0, 1.0);
        let tau = fab[k] + w * (fab[k + 1] - fab[k]);
        let (s, r, z) = centre_line(run, &opts.pattern, radius, tau);
        embed.push(space.embed(s, r, z)?);
    }
    let mut points: Vec<[f32; 3]> = embed.iter().map(|e| surface.eval(e)).collect();
    // Rows alternate direction, as a flat knitter works back and forth.
    if run.row.rem_euclid(2) == 1 {
        points.reverse();
        embed.reverse();
    }
    Some(Yarn {
        points,
        embed,
        panel: run.panel,
        row: run.row,
        columns: (run.c0, run.c1),
        color: run.color,
    })
}
