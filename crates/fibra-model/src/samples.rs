//! Built-in procedural yarn-level models, so fibra has real input without a downloaded file:
//! a stockinette (jersey) knit swatch and a plain weave.
//!
//! How it works: every yarn is an analytic centre line `p(t)` written in units of the yarn
//! radius r, sampled densely, and resampled at equal arc length (spacing `1 / points_per_unit`,
//! about 1.25 r by default, like Yuksel's BCC knits: spacing ≈ 0.14–0.22 with r ≈ 0.15). Every
//! control point lies exactly on `p(t)`; the renderer interpolates them with a uniform
//! Catmull-Rom spline (BCC `C0`). The swatch lies in the XY plane, faces +Z, Y up, centred on
//! the origin.
//!
//! - **Knit** ([`knit_course`]): one open yarn per course (row), running +x on even rows and −x
//!   on odd rows, one loop per stitch. The loop is Crane's plain-knit curve (K. Crane, "A Simple
//!   Parametric Model of Plain-Knit Yarns", github.com/keenancrane/plain-knit-yarn)
//!   `(t + a·sin 2t, h·cos t, d·cos 2t)`, here with
//!   its foot at t = 0, plus a `cos 3t` term that squares the head, and scaled by the stitch
//!   width. Legs lie in front (z > 0), heads and feet behind, so the legs of row k+1 pass behind
//!   row k's legs near their feet and in front of row k's head: each new loop is pulled through
//!   the old one, front view all V's. The constants were fitted numerically (a search over a, h, e,
//!   d, stitch width and row spacing, checking distances on dense samples) so that different yarns stay ≥ 2.0 r apart while most points are
//!   within 2.5 r of another yarn, at a stitch height/width ratio of 0.7 (Munden 1959, dry-relaxed
//!   plain knit: k_c ≈ 5.0, k_w ≈ 3.8, so course/wale spacing ≈ 0.76).
//! - **Weave** ([`weave_yarn`]): warps along y, wefts along x, each crimped in z with the
//!   maximally flat profile `(9 cos θ − cos 3θ)/8` (flat where it wraps over a crossing yarn,
//!   closer to Peirce's arc-and-line geometry than a pure sine) and opposite signs at every
//!   crossing, so over/under alternates along both sets. Spacing: a yarn passing under one
//!   crossing yarn and over the next must clear both, whose centres sit at ∓A, p apart; so
//!   √(p² + 4A²) ≥ 2·(2r) for touching circular yarns, p ≥ 2√3·r ≈ 3.46 r at A = r (Peirce,
//!   "The geometry of cloth structure", 1937: jammed plain weave, equal crimp, p = D·sin 60°
//!   with D = 4r). Spacing 3.4 r with A = 1.05 r keeps ≈ 2.0 r between yarn centres (≥ 1.95 r
//!   measured on the spline); the 2.2 r of a flattened-yarn cloth cannot be had with round ones.

use crate::ModelError;
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

/// Which built-in model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleKind {
    /// Stockinette (jersey) knit swatch, one yarn per row.
    Knit,
    /// Plain weave, warps along y and wefts along x.
    Weave,
}

impl SampleKind {
    /// Every kind, for listings.
    pub const ALL: [SampleKind; 2] = [SampleKind::Knit, SampleKind::Weave];

    /// The lowercase name that [`FromStr`] accepts.
    pub fn name(self) -> &'static str {
        match self {
            SampleKind::Knit => "knit",
            SampleKind::Weave => "weave",
        }
    }
}

impl fmt::Display for SampleKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SampleKind {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        SampleKind::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                ModelError::BadParam("sample kind", format!("must be knit or weave, got `{s}`"))
            })
    }
}

/// Size and resolution of a sample model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SampleOptions {
    /// Knit: stitches per row (wales). Weave: number of warp yarns (along y).
    pub columns: u32,
    /// Knit: rows (courses), one yarn each. Weave: number of weft yarns (along x).
    pub rows: u32,
    /// Yarn radius in model units; every length of the model scales with it.
    pub yarn_radius: f32,
    /// Control points per model unit of yarn length.
    pub points_per_unit: f32,
}

/// Most yarns along either side (keeps memory bounded on absurd input).
pub const MAX_COUNT: u32 = 1024;
/// Most control points a model may have in all.
pub const MAX_POINTS: f64 = 20.0e6;
/// Smallest and largest yarn radius accepted (keeps every coordinate and density finite).
pub const YARN_RADIUS_RANGE: (f32, f32) = (1e-6, 1e6);
/// Default yarn radius, the BCC knits' scale (reference §5.2: r ≈ 0.1–0.2 units).
pub const DEFAULT_YARN_RADIUS: f32 = 0.15;
/// Default control point spacing in yarn radii.
pub const DEFAULT_SPACING_RADII: f32 = 1.25;

// Knit loop constants, in yarn radii (fitted, see the module doc).
/// Stitch (wale) width.
pub const KNIT_WIDTH: f64 = 9.0;
/// Course (row) spacing.
pub const KNIT_ROW: f64 = 6.3;
/// Crane's loop roundness a: x = W/2π·(t + a·sin 2t).
const KNIT_A: f64 = 1.5;
/// Loop half-height h: y = −h·cos t + e·cos 3t.
pub const KNIT_H: f64 = 5.0;
/// Head-squaring term e.
pub const KNIT_E: f64 = 0.32;
/// Loop depth d: z = −d·cos 2t.
pub const KNIT_D: f64 = 1.35;
/// Yarn length of one stitch, for size estimates (measured: 32.8 r).
pub const KNIT_STITCH_LENGTH: f64 = 33.0;

// Weave constants, in yarn radii.
/// Centre distance of neighbouring parallel yarns (= distance between crossings).
const WEAVE_SPACING: f64 = 3.4;
/// Crimp amplitude.
const WEAVE_AMPLITUDE: f64 = 1.05;

impl SampleOptions {
    /// The default swatch: 8 × 8 stitches (knit) or 12 × 12 yarns (weave), r = 0.15,
    /// control points every 1.25 r.
    pub fn default_for(kind: SampleKind) -> Self {
        let n = match kind {
            SampleKind::Knit => 8,
            SampleKind::Weave => 12,
        };
        Self {
            columns: n,
            rows: n,
            yarn_radius: DEFAULT_YARN_RADIUS,
            points_per_unit: 1.0 / (DEFAULT_SPACING_RADII * DEFAULT_YARN_RADIUS),
        }
    }

    /// Control points the model will have, roughly.
    pub fn estimated_points(&self, kind: SampleKind) -> f64 {
        let (c, r) = (f64::from(self.columns), f64::from(self.rows));
        let radii = match kind {
            SampleKind::Knit => c * r * KNIT_STITCH_LENGTH,
            SampleKind::Weave => 2.0 * c * r * WEAVE_SPACING * 1.1,
        };
        radii * f64::from(self.yarn_radius) * f64::from(self.points_per_unit)
    }

    /// Check the options; [`sample_model`] itself never fails and repairs bad values instead.
    pub fn validate(&self, kind: SampleKind) -> Result<(), ModelError> {
        let bad = |field, why: String| Err(ModelError::BadParam(field, why));
        for (field, n) in [("columns", self.columns), ("rows", self.rows)] {
            if !(1..=MAX_COUNT).contains(&n) {
                return bad(field, format!("must be in 1..={MAX_COUNT}, got {n}"));
            }
        }
        let (lo, hi) = YARN_RADIUS_RANGE;
        if !(lo..=hi).contains(&self.yarn_radius) {
            return bad(
                "yarn_radius",
                format!("must be in {lo:e}..={hi:e}, got {}", self.yarn_radius),
            );
        }
        let ppu = self.points_per_unit;
        if !(ppu.is_finite() && ppu > 0.0) {
            return bad(
                "points_per_unit",
                format!("must be finite and > 0, got {ppu}"),
            );
        }
        let n = self.estimated_points(kind);
        if n.is_nan() || n > MAX_POINTS {
            return bad(
                "points_per_unit",
                format!("gives {n:.3e} control points, over {MAX_POINTS:.0e}"),
            );
        }
        Ok(())
    }

    /// Counts and radius clamped to their ranges (a NaN radius becomes the default), a bad
    /// density replaced by the default spacing, density
    /// lowered until the model fits [`MAX_POINTS`].
    fn sanitized(&self, kind: SampleKind) -> Self {
        let mut o = *self;
        o.columns = o.columns.clamp(1, MAX_COUNT);
        o.rows = o.rows.clamp(1, MAX_COUNT);
        let (lo, hi) = YARN_RADIUS_RANGE;
        o.yarn_radius = if o.yarn_radius.is_nan() {
            DEFAULT_YARN_RADIUS
        } else {
            o.yarn_radius.clamp(lo, hi)
        };
        if !(o.points_per_unit.is_finite() && o.points_per_unit > 0.0) {
            o.points_per_unit = 1.0 / (DEFAULT_SPACING_RADII * o.yarn_radius);
        }
        let n = o.estimated_points(kind);
        if n > MAX_POINTS {
            o.points_per_unit = (f64::from(o.points_per_unit) * 0.99 * MAX_POINTS / n) as f32;
        }
        o
    }
}

/// One yarn of a sample model: uniform Catmull-Rom control points (BCC `C0`).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleCurve {
    /// Whether the curve is a closed loop (always false for the built-in models).
    pub closed: bool,
    /// Control points in model units.
    pub points: Vec<[f32; 3]>,
}

/// Build a sample model. Invalid options are repaired as [`SampleOptions::validate`] documents
/// (call it first to reject them instead). Knit: `rows` curves, bottom row first. Weave:
/// `columns` warps (left to right), then `rows` wefts (bottom to top). Each curve has ≥ 4 points.
pub fn sample_model(kind: SampleKind, opts: &SampleOptions) -> Vec<SampleCurve> {
    let o = opts.sanitized(kind);
    let r = f64::from(o.yarn_radius);
    // Spacing in yarn radii; the centre lines below are in yarn radii too.
    let spacing = 1.0 / (f64::from(o.points_per_unit) * r);
    let (cols, rows) = (o.columns, o.rows);
    let curve = |points| SampleCurve {
        closed: false,
        points,
    };
    match kind {
        SampleKind::Knit => (0..rows)
            .map(|row| {
                let t1 = TAU * f64::from(cols);
                let mut pts = resample(|t| knit_course(t, row, cols, rows), 0.0, t1, spacing, r);
                if row % 2 == 1 {
                    pts.reverse();
                }
                curve(pts)
            })
            .collect(),
        SampleKind::Weave => {
            let half = |n: u32| 0.5 * f64::from(n) * WEAVE_SPACING;
            let warps = (0..cols).map(|i| {
                let f = |t| weave_yarn(t, i, cols, rows);
                curve(resample(f, -half(rows), half(rows), spacing, r))
            });
            let wefts = (0..rows).map(|j| {
                let f = |t| {
                    let [y, x, z] = weave_yarn(t, j, rows, cols);
                    [x, y, -z]
                };
                curve(resample(f, -half(cols), half(cols), spacing, r))
            });
            warps.chain(wefts).collect()
        }
    }
}

/// Centre line of knit course `row` (of `rows`, `cols` stitches) at loop parameter `t`
/// (one stitch per 2π, feet at multiples of 2π), in yarn radii, swatch centred on the origin:
/// `x = W/2π·(t + a·sin 2t)`, `y = −h·cos t + e·cos 3t + row·H`, `z = −d·cos 2t`
/// (Crane's plain-knit curve, with the `cos 3t` term and constants of the module doc).
pub fn knit_course(t: f64, row: u32, cols: u32, rows: u32) -> [f64; 3] {
    let [x, y, z] = knit_loop(t);
    let y = y + f64::from(row) * KNIT_ROW;
    let x0 = 0.5 * KNIT_WIDTH * f64::from(cols);
    let y0 = 0.5 * KNIT_ROW * f64::from(rows.saturating_sub(1));
    [x - x0, y - y0, z]
}

/// One stitch of the plain-knit curve in yarn radii (feet at t = 0 and 2π, x from 0 to
/// [`KNIT_WIDTH`], the row's centre at y = 0): `x = W/2π·(t + a·sin 2t)`,
/// `y = −h·cos t + e·cos 3t`, `z = −d·cos 2t` (legs in front, feet and head behind).
/// `t` past 2π continues into the next stitch. Used by [`knit_course`] and by the knitter.
pub fn knit_loop(t: f64) -> [f64; 3] {
    let x = KNIT_WIDTH / TAU * (t + KNIT_A * (2.0 * t).sin());
    let y = -KNIT_H * t.cos() + KNIT_E * (3.0 * t).cos();
    let z = -KNIT_D * (2.0 * t).cos();
    [x, y, z]
}

/// Centre line of warp `i` (of `n` warps, crossing `m` wefts) at `y = t`, in yarn radii:
/// `x = (i − (n−1)/2)·s`, `z = A·c(π·(t/s + (m−1)/2) + π·i)` with the crimp profile
/// `c(θ) = (9 cos θ − cos 3θ)/8` (maximally flat: c''(0) = 0). At crossing (i, j) it is
/// `A·(−1)^(i+j)`. A weft is the same curve with x and y swapped and z negated.
pub fn weave_yarn(t: f64, i: u32, n: u32, m: u32) -> [f64; 3] {
    let x = (f64::from(i) - 0.5 * f64::from(n.saturating_sub(1))) * WEAVE_SPACING;
    let theta = PI * (t / WEAVE_SPACING + 0.5 * f64::from(m.saturating_sub(1))) + PI * f64::from(i);
    let crimp = (9.0 * theta.cos() - (3.0 * theta).cos()) / 8.0;
    [x, t, WEAVE_AMPLITUDE * crimp]
}

/// Points of `f` on `[t0, t1]` at equal arc length, about `spacing` apart (at least 4 points),
/// each exactly on `f`, scaled by `scale`. Arc length is the chord sum of a dense table
/// (32 steps per unit of t: ≈ 200 per stitch, ≈ 110 per weave crossing), inverted piecewise
/// linearly.
fn resample(
    f: impl Fn(f64) -> [f64; 3],
    t0: f64,
    t1: f64,
    spacing: f64,
    scale: f64,
) -> Vec<[f32; 3]> {
    let steps = ((t1 - t0) * 32.0).ceil().max(8.0) as usize;
    let at = |k: usize| t0 + (t1 - t0) * k as f64 / steps as f64;
    let mut s = Vec::with_capacity(steps + 1);
    let (mut acc, mut prev) = (0.0, f(t0));
    for k in 0..=steps {
        let p = f(at(k));
        acc += dist(p, prev);
        s.push(acc);
        prev = p;
    }
    let n = ((acc / spacing).round() as usize).max(3);
    let mut k = 0;
    (0..=n)
        .map(|i| {
            let target = acc * i as f64 / n as f64;
            while k + 1 < steps && s[k + 1] < target {
                k += 1;
            }
            let w = ((target - s[k]) / (s[k + 1] - s[k]).max(1e-300)).clamp(0.0, 1.0);
            let p = f(at(k) + w * (at(k + 1) - at(k)));
            p.map(|c| (c * scale) as f32)
        })
        .collect()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::catmull_rom::uniform_catmull_rom_position;
    use crate::curve::{Parameterization, YarnCurve};
    use glam::Vec3;
    use std::collections::HashMap;

    /// Dense samples of a curve's uniform Catmull-Rom spline (the renderer's phantom end
    /// points), with the arc length of each sample along its curve.
    fn spline(c: &SampleCurve, per_segment: usize) -> Vec<(Vec3, f32)> {
        let yc = YarnCurve::new(&c.points, c.closed, Parameterization::Uniform, 0).unwrap();
        let mut out: Vec<(Vec3, f32)> = Vec::new();
        for seg in 0..yc.segment_count() {
            let [a, b, cc, d] = yc.patch_points(seg);
            for k in 0..per_segment {
                let p = uniform_catmull_rom_position(a, b, cc, d, k as f32 / per_segment as f32);
                let s = out.last().map_or(0.0, |&(q, s)| s + (p - q).length());
                out.push((p, s));
            }
        }
        out
    }

    /// For every spline sample: (position, nearest distance to another yarn, nearest distance to
    /// its own yarn more than 4 r away along it); distances are capped at 3 r.
    fn nearest(curves: &[SampleCurve], r: f32) -> Vec<(Vec3, f32, f32)> {
        let cell = 3.0 * r;
        let samples: Vec<(Vec3, f32, usize)> = curves
            .iter()
            .enumerate()
            .flat_map(|(i, c)| spline(c, 8).into_iter().map(move |(p, s)| (p, s, i)))
            .collect();
        let key = |p: Vec3| (p / cell).floor().as_ivec3();
        let mut grid: HashMap<glam::IVec3, Vec<usize>> = HashMap::new();
        for (k, s) in samples.iter().enumerate() {
            grid.entry(key(s.0)).or_default().push(k);
        }
        let mut out = Vec::with_capacity(samples.len());
        for &(p, s, yarn) in &samples {
            let (mut other, mut own) = (cell, cell);
            let cells = (0..27).map(|n| key(p) + glam::IVec3::new(n % 3, n / 3 % 3, n / 9) - 1);
            for &k in cells.filter_map(|c| grid.get(&c)).flatten() {
                let (q, sq, y) = samples[k];
                let d = (p - q).length();
                if y != yarn {
                    other = other.min(d);
                } else if (s - sq).abs() > 4.0 * r {
                    own = own.min(d);
                }
            }
            out.push((p, other, own));
        }
        out
    }

    fn bbox(curves: &[SampleCurve]) -> (Vec3, Vec3) {
        let pts = curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| Vec3::from_array(*p)));
        pts.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        })
    }

    fn percentile(v: &[f32], q: f32) -> f32 {
        let mut v = v.to_vec();
        v.sort_by(f32::total_cmp);
        v[((v.len() - 1) as f32 * q).round() as usize]
    }

    /// Spacing checks: min other-yarn and non-local own-yarn distance ≥ 1.8 r everywhere; away
    /// from the edges (`margin` model units in x and y) median ≤ `median_max`·r and 90 % ≤ 2.6 r.
    fn check_contacts(kind: SampleKind, opts: &SampleOptions, margin: Vec3, median_max: f32) {
        let r = opts.yarn_radius;
        let curves = sample_model(kind, opts);
        let near = nearest(&curves, r);
        let min_other = near.iter().map(|n| n.1).fold(f32::INFINITY, f32::min);
        let min_own = near.iter().map(|n| n.2).fold(f32::INFINITY, f32::min);
        let (lo, hi) = bbox(&curves);
        let inner: Vec<f32> = near
            .iter()
            .filter(|n| n.0.x > lo.x + margin.x && n.0.x < hi.x - margin.x)
            .filter(|n| n.0.y > lo.y + margin.y && n.0.y < hi.y - margin.y)
            .map(|n| n.1)
            .collect();
        let (med, p90) = (percentile(&inner, 0.5), percentile(&inner, 0.9));
        let [a, b, c, d] = [min_other, min_own, med, p90].map(|v| v / r);
        eprintln!(
            "{kind}: {} samples; in r: min other {a:.3}, min own {b:.3}, median {c:.3}, 90% {d:.3}",
            near.len()
        );
        assert!(inner.len() > near.len() / 5, "interior too small");
        assert!(a >= 1.8, "{kind}: yarns interpenetrate: {a} r");
        assert!(b >= 1.8, "{kind}: a yarn touches itself: {b} r");
        assert!(c <= median_max, "{kind}: median gap {c} r");
        assert!(d <= 2.6, "{kind}: fabric too sparse, 90% gap {d} r");
    }

    fn knit_margin(r: f32) -> Vec3 {
        Vec3::new(KNIT_WIDTH as f32, KNIT_ROW as f32, 0.0) * r
    }

    #[test]
    fn knit_yarns_touch_but_never_interpenetrate() {
        let o = SampleOptions::default_for(SampleKind::Knit);
        check_contacts(SampleKind::Knit, &o, knit_margin(o.yarn_radius), 2.3);
    }

    #[test]
    fn weave_yarns_touch_but_never_interpenetrate() {
        let o = SampleOptions::default_for(SampleKind::Weave);
        let m = Vec3::splat(WEAVE_SPACING as f32 * o.yarn_radius);
        check_contacts(SampleKind::Weave, &o, m, 2.2);
    }

    #[test]
    fn odd_sizes_and_coarse_points_stay_clear() {
        // A small odd-sized swatch, thin yarn, control points every 1.5 r.
        let mut o = SampleOptions::default_for(SampleKind::Knit);
        (o.columns, o.rows, o.yarn_radius) = (5, 4, 0.05);
        o.points_per_unit = 1.0 / (1.5 * o.yarn_radius);
        check_contacts(SampleKind::Knit, &o, knit_margin(o.yarn_radius), 2.3);
        (o.columns, o.rows) = (7, 4);
        let m = Vec3::splat(WEAVE_SPACING as f32 * o.yarn_radius);
        check_contacts(SampleKind::Weave, &o, m, 2.2);
    }

    #[test]
    fn counts_match_options() {
        for kind in SampleKind::ALL {
            let mut o = SampleOptions::default_for(kind);
            (o.columns, o.rows) = (3, 5);
            let curves = sample_model(kind, &o);
            let want = match kind {
                SampleKind::Knit => 5,
                SampleKind::Weave => 8,
            };
            assert_eq!(curves.len(), want, "{kind}");
            assert!(curves.iter().all(well_formed), "{kind}");
        }
        let k = SampleKind::Knit;
        assert_eq!(sample_model(k, &SampleOptions::default_for(k)).len(), 8);
        let w = SampleKind::Weave;
        assert_eq!(sample_model(w, &SampleOptions::default_for(w)).len(), 24);
    }

    fn well_formed(c: &SampleCurve) -> bool {
        !c.closed && c.points.len() >= 4 && c.points.iter().flatten().all(|v| v.is_finite())
    }

    #[test]
    fn control_point_spacing_follows_points_per_unit() {
        for kind in SampleKind::ALL {
            let o = SampleOptions::default_for(kind);
            let r = o.yarn_radius;
            for c in sample_model(kind, &o) {
                let d: Vec<f32> = c
                    .points
                    .windows(2)
                    .map(|w| (Vec3::from_array(w[1]) - Vec3::from_array(w[0])).length())
                    .collect();
                let (lo, hi) = (percentile(&d, 0.0) / r, percentile(&d, 1.0) / r);
                let mean = d.iter().sum::<f32>() / d.len() as f32 / r;
                assert!((1.0..=1.5).contains(&mean), "{kind}: mean spacing {mean} r");
                assert!(lo >= 0.9 && hi <= 1.35, "{kind}: spacing {lo}..{hi} r");
            }
        }
    }

    /// The analytic centre lines of a model (in yarn radii) with their parameter ranges, in
    /// the order and direction `sample_model` documents, computed here from the public curves.
    #[allow(clippy::type_complexity)]
    fn centre_lines(
        kind: SampleKind,
        o: &SampleOptions,
    ) -> Vec<(Box<dyn Fn(f64) -> [f64; 3]>, f64, f64)> {
        let (cols, rows) = (o.columns, o.rows);
        let half = |n: u32| 0.5 * f64::from(n) * WEAVE_SPACING;
        match kind {
            SampleKind::Knit => (0..rows)
                .map(|row| {
                    let f: Box<dyn Fn(f64) -> [f64; 3]> =
                        Box::new(move |t| knit_course(t, row, cols, rows));
                    let t1 = TAU * f64::from(cols);
                    // Odd rows run −x: from the end of the course to its start.
                    if row % 2 == 1 {
                        (f, t1, 0.0)
                    } else {
                        (f, 0.0, t1)
                    }
                })
                .collect(),
            SampleKind::Weave => {
                let warps = (0..cols).map(|i| {
                    let f: Box<dyn Fn(f64) -> [f64; 3]> =
                        Box::new(move |t| weave_yarn(t, i, cols, rows));
                    (f, -half(rows), half(rows))
                });
                let wefts = (0..rows).map(|j| {
                    let f: Box<dyn Fn(f64) -> [f64; 3]> = Box::new(move |t| {
                        let [y, x, z] = weave_yarn(t, j, rows, cols);
                        [x, y, -z]
                    });
                    (f, -half(cols), half(cols))
                });
                warps.chain(wefts).collect()
            }
        }
    }

    /// In place of a `deterministic` test that compared f(x) with f(x): the output is pinned to
    /// the documented formulas. Every control point lies on its yarn's analytic centre line
    /// (`knit_course`, `weave_yarn`, within f32 rounding), the points advance along it, and the
    /// yarn runs from one end of its curve to the other in the documented direction; the
    /// spacing along it is `control_point_spacing_follows_points_per_unit`'s.
    #[test]
    fn control_points_lie_on_the_analytic_centre_lines_in_order() {
        let small = |kind| {
            let mut o = SampleOptions::default_for(kind);
            (o.columns, o.rows, o.yarn_radius) = (3, 5, 0.05);
            o.points_per_unit = 1.0 / (1.5 * o.yarn_radius);
            (kind, o)
        };
        let default = |kind| (kind, SampleOptions::default_for(kind));
        for (kind, o) in [
            default(SampleKind::Knit),
            default(SampleKind::Weave),
            small(SampleKind::Knit),
            small(SampleKind::Weave),
        ] {
            let r = f64::from(o.yarn_radius);
            let curves = sample_model(kind, &o);
            let lines = centre_lines(kind, &o);
            assert_eq!(curves.len(), lines.len(), "{kind}");
            let mut worst = 0.0f64;
            for (c, (f, ta, tb)) in curves.iter().zip(&lines) {
                // Dense parameter grid from the start of the yarn to its end.
                let n = ((tb - ta).abs() * 64.0).ceil() as usize;
                let t_at = |k: usize| ta + (tb - ta) * k as f64 / n as f64;
                let d2 = |t: f64, p: [f64; 3]| {
                    let q = f(t);
                    (0..3).map(|i| (q[i] - p[i]).powi(2)).sum::<f64>()
                };
                let mut k = 0;
                for (i, p) in c.points.iter().enumerate() {
                    let p = p.map(|v| f64::from(v) / r);
                    // The nearest grid sample at or after the previous point's, then refined.
                    let best = (k..=n)
                        .min_by(|&a, &b| d2(t_at(a), p).total_cmp(&d2(t_at(b), p)))
                        .unwrap();
                    let lo_k = best.saturating_sub(1);
                    let (mut lo, mut hi) = (t_at(lo_k), t_at((best + 1).min(n)));
                    for _ in 0..100 {
                        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                        if d2(m1, p) < d2(m2, p) {
                            hi = m2;
                        } else {
                            lo = m1;
                        }
                    }
                    let dist = d2(0.5 * (lo + hi), p).sqrt();
                    worst = worst.max(dist);
                    assert!(
                        dist < 1e-4,
                        "{kind}: point {i} is {dist} r off its centre line"
                    );
                    assert!(best >= k, "{kind}: point {i} goes backwards");
                    if i == 0 {
                        assert!(best <= 1, "{kind}: the yarn starts at its curve's start");
                    }
                    k = best;
                }
                assert!(
                    k + 1 >= n,
                    "{kind}: the yarn ends at its curve's end ({k} of {n})"
                );
            }
            println!("{kind}: worst control point {worst:.1e} r off the analytic centre line");
        }
    }

    #[test]
    fn knit_bounding_box_and_row_order() {
        let o = SampleOptions::default_for(SampleKind::Knit);
        let r = o.yarn_radius;
        let curves = sample_model(SampleKind::Knit, &o);
        let (lo, hi) = bbox(&curves);
        let size = hi - lo;
        let want_w = o.columns as f32 * KNIT_WIDTH as f32 * r;
        let want_h = ((o.rows - 1) as f32 * KNIT_ROW as f32 + 2.0 * (KNIT_H - KNIT_E) as f32) * r;
        assert!(
            (size.x - want_w).abs() < 0.05 * want_w,
            "width {size} vs {want_w}"
        );
        assert!(
            (size.y - want_h).abs() < 0.05 * want_h,
            "height {size} vs {want_h}"
        );
        assert!(
            size.z < 0.15 * size.x.min(size.y),
            "not a swatch in XY: {size}"
        );
        assert!((lo + hi).abs().max_element() < r, "centred: {lo} {hi}");
        // Y is up: course k sits above course k−1; rows alternate direction.
        let mean_y =
            |c: &SampleCurve| c.points.iter().map(|p| p[1]).sum::<f32>() / c.points.len() as f32;
        for (k, w) in curves.windows(2).enumerate() {
            assert!(mean_y(&w[1]) - mean_y(&w[0]) > 0.9 * KNIT_ROW as f32 * r);
            let dir = |c: &SampleCurve| c.points[c.points.len() - 1][0] - c.points[0][0];
            assert!(
                dir(&w[0]) * dir(&w[1]) < 0.0,
                "rows {k} and next run the same way"
            );
        }
    }

    #[test]
    fn weave_bounding_box() {
        let o = SampleOptions::default_for(SampleKind::Weave);
        let r = o.yarn_radius;
        let (lo, hi) = bbox(&sample_model(SampleKind::Weave, &o));
        let want = o.columns as f32 * WEAVE_SPACING as f32 * r;
        let size = hi - lo;
        assert!(
            (size.truncate() - want).abs().max_element() < 0.05 * want,
            "{size}"
        );
        let zmax = (WEAVE_AMPLITUDE as f32 + 0.01) * r;
        assert!(
            hi.z <= zmax && lo.z >= -zmax && hi.z > 0.9 * zmax,
            "z {lo} {hi}"
        );
        assert!(
            (lo + hi).abs().max_element() < 0.01 * r,
            "centred: {lo} {hi}"
        );
    }

    /// 2D crossings (in the XY projection) of two polylines: z of the first and second there.
    fn crossings(a: &[(Vec3, f32)], b: &[(Vec3, f32)]) -> Vec<(f32, f32)> {
        let mut out = Vec::new();
        for p in a.windows(2) {
            for q in b.windows(2) {
                let (p0, p1, q0, q1) = (p[0].0, p[1].0, q[0].0, q[1].0);
                let (u, v) = ((p1 - p0).truncate(), (q1 - q0).truncate());
                let w = (q0 - p0).truncate();
                let den = u.perp_dot(v);
                if den.abs() < 1e-12 {
                    continue;
                }
                let (s, t) = (w.perp_dot(v) / den, w.perp_dot(u) / den);
                if (0.0..1.0).contains(&s) && (0.0..1.0).contains(&t) {
                    out.push((p0.z + s * (p1.z - p0.z), q0.z + t * (q1.z - q0.z)));
                }
            }
        }
        out
    }

    #[test]
    fn knit_rows_interlock() {
        // Each loop of row k+1 is pulled through row k's loop: its legs pass behind row k near
        // their feet and in front of row k's head, so both orders appear, twice per stitch.
        let o = SampleOptions::default_for(SampleKind::Knit);
        let curves = sample_model(SampleKind::Knit, &o);
        let (a, b) = (spline(&curves[3], 4), spline(&curves[4], 4));
        let cs = crossings(&a, &b);
        let front = cs.iter().filter(|c| c.1 > c.0).count();
        let behind = cs.iter().filter(|c| c.1 < c.0).count();
        let n = o.columns as usize;
        assert!(
            front >= 2 * n - 2 && behind >= 2 * n - 2,
            "front {front}, behind {behind}"
        );
        let gap = cs
            .iter()
            .map(|c| (c.1 - c.0).abs())
            .fold(f32::INFINITY, f32::min);
        assert!(
            gap >= 1.8 * o.yarn_radius,
            "crossing gap {}",
            gap / o.yarn_radius
        );
    }

    #[test]
    fn weave_alternates_over_and_under() {
        let mut o = SampleOptions::default_for(SampleKind::Weave);
        (o.columns, o.rows) = (5, 6);
        let r = o.yarn_radius;
        let curves = sample_model(SampleKind::Weave, &o);
        for i in 0..5 {
            for j in 0..6 {
                let warp = spline(&curves[i], 4);
                let weft = spline(&curves[5 + j], 4);
                let cs = crossings(&warp, &weft);
                assert_eq!(cs.len(), 1, "warp {i} weft {j}");
                let dz = cs[0].0 - cs[0].1;
                let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
                assert!(dz * sign >= 1.8 * r, "warp {i} weft {j}: dz {}", dz / r);
            }
        }
    }

    #[test]
    fn scales_with_yarn_radius() {
        for kind in SampleKind::ALL {
            let a = SampleOptions::default_for(kind);
            let b = SampleOptions {
                yarn_radius: 2.0 * a.yarn_radius,
                points_per_unit: 0.5 * a.points_per_unit,
                ..a
            };
            let (ca, cb) = (sample_model(kind, &a), sample_model(kind, &b));
            for (x, y) in ca.iter().zip(&cb) {
                assert_eq!(x.points.len(), y.points.len());
                for (p, q) in x.points.iter().zip(&y.points) {
                    let d = Vec3::from_array(*q) - 2.0 * Vec3::from_array(*p);
                    assert!(d.length() < 1e-4, "{kind}: {p:?} {q:?}");
                }
            }
        }
    }

    #[test]
    fn kind_names_round_trip() {
        for kind in SampleKind::ALL {
            assert_eq!(kind.to_string().parse::<SampleKind>().unwrap(), kind);
        }
        assert_eq!(" Weave ".parse::<SampleKind>().unwrap(), SampleKind::Weave);
        let e = "purl".parse::<SampleKind>().unwrap_err().to_string();
        assert!(e.contains("purl") && e.contains("knit"), "{e}");
    }

    #[test]
    fn bad_options_are_rejected_or_repaired() {
        let good = SampleOptions::default_for(SampleKind::Knit);
        assert_eq!(good.validate(SampleKind::Knit), Ok(()));
        // (columns, rows, yarn_radius, points_per_unit)
        let bad = [
            (0, 8, 0.15, 5.0),
            (8, MAX_COUNT + 1, 0.15, 5.0),
            (8, 8, f32::NAN, 5.0),
            (8, 8, -1.0, 5.0),
            (8, 8, 1e9, 5.0),
            (8, 8, 0.15, 0.0),
            (8, 8, 0.15, f32::INFINITY),
            (8, 8, 0.15, 1e9),
        ];
        for (columns, rows, yarn_radius, points_per_unit) in bad {
            let o = SampleOptions {
                columns,
                rows,
                yarn_radius,
                points_per_unit,
            };
            for kind in SampleKind::ALL {
                assert!(o.validate(kind).is_err(), "{o:?}");
                let s = o.sanitized(kind);
                assert_eq!(s.validate(kind), Ok(()), "{o:?} -> {s:?}");
                if s.estimated_points(kind) < 1e6 {
                    let curves = sample_model(kind, &o);
                    assert!(
                        !curves.is_empty() && curves.iter().all(well_formed),
                        "{o:?}"
                    );
                }
            }
        }
    }
}
