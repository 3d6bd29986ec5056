//! How much of a ply its fibers cover, across its width: what a ply's core must cover when it
//! stands for all of the ply's fibers (level of detail, λ < 1), so that a distant yarn keeps
//! the coverage, and so the brightness, of its sub-pixel fibers (issue 8); and how occluded
//! the fibers are that a camera sees of a whole yarn (the whole-yarn ribbons' AO).
//!
//! How it works: each ply is seen side on, looking down the yarn cross-section's y axis. At
//! each of [`Z_SAMPLES`] positions z spread over the longer of the ply pitch and the fiber
//! pitch (both turn the fibers about the axis), every fiber of the ply, flyaways included, is
//! evaluated with the yarn model itself ([`fiber_point_in_yarn`], Zhao et al. 2016 Eq. 2–4),
//! and covers the interval `x ± fiber_radius` (x measured from its ply's center,
//! [`ply_center_in_yarn`]) of a fine grid across the ply. A grid cell is covered at that z if
//! some fiber covers it (the union: fibers hide each other, they do not add up); the profile is
//! the covered fraction averaged over z and over the plies, folded about the ply center (the
//! average is symmetric up to sampling noise) and reduced to [`PROFILE_BINS`] bins from the
//! center out to the ply's semi-axis E. The same sweep over the whole yarn (all plies in one
//! grid, each cell keeping the fiber nearest the camera) gives the mean distance-AO weight
//! smoothstep(r) of the fibers a camera sees of a yarn, for the whole-yarn ribbons, and the
//! directions of those fibers: every covered cell's front fiber's tangent (x across, y toward
//! the camera, z along the yarn; the model's slope dp/dz as the real fibers' `yarn_eval.glsl`
//! tangent) is one sample of its tilt from the axis (across, toward the camera), and the
//! samples' mean and covariance ([`TiltSpread`]) are what a ribbon's pixel averages its
//! specular over (the shader's `specular_over_tilts`). The same for the front fiber of each
//! ply, in the frame of the ply's center line, for the cores. By the yarn's helical symmetry
//! (turning the camera about the axis is moving along it) one view serves every view about
//! the axis.
//!
//! The halo past the cores is of the fibers not drawn that no core stands for: those in no
//! core's reach (a two-ply yarn seen with one ply before the other leaves [E, R] to neither),
//! and those beyond their own ply's E wherever they lie (a ply's profile, which its core draws,
//! ends there). It starts at least E/4 within R, on the rim, where both lie. The cross-sections
//! are eight runs of consecutive ones spread over eight pitches, so that the few loops and
//! hairs of one pitch do not decide a cloth's halo. A fiber's slope across the view, which
//! widens its cut at a cross-section, is taken within its migration period: a hair jumps back
//! to its trough where its period ends.
//! Deterministic: a fixed z grid, no randomness of its own.

use fibra_model::cloth::Cloth;
use fibra_model::yarn::{fiber_point_in_yarn, ply_center_in_yarn};
use glam::Vec3;

/// Bins of a profile from the center (bin 0) to the span (the last bin); the shaders'
/// `ply_coverage[16]` has as many.
pub const PROFILE_BINS: usize = 16;

/// The tilts (radians) of the fibers a camera sees first, from the axis they turn about: x
/// across (toward W × T), y toward the camera (W), each covered cell one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TiltSpread {
    /// Mean tilt (x, y).
    pub mean: [f32; 2],
    /// Covariance (xx, xy, yy).
    pub cov: [f32; 3],
}
/// Bins of the halo profile, from where the halo starts ([`PlyCoverage::yarn_halo_start`], at
/// most R) out to ([`HALO_SPAN`] − 1)·E past it: the hairs and loops no core stands for (a row
/// of the shaders' `halo_profiles`).
pub const HALO_BINS: usize = 8;
/// How far the halo profile reaches past R, in E, plus one (the flyaways of the Cornell
/// presets that stand out of a yarn mostly end within a ply's semi-axis of it).
pub const HALO_SPAN: f32 = 2.0;
/// Halo profiles, one per number of real fibers drawn: level l is of the fibers not drawn
/// when the first l/(HALO_LEVELS − 1) of each ply's real fibers are (outermost first, as the
/// tessellation draws them; they draw their own flyaways).
pub const HALO_LEVELS: usize = 5;
/// How wide a fiber may be, in ω_LoD, for the halo of the fibers the isolines' cap never draws
/// (yarn_common.glsl `strip_halo_weight_at`, [`crate::patch_lists`]): full at one ω_LoD (λ = 1),
/// none at this; wider, the halo's cells are slabs of pixels where the exact fibers are hairs.
pub const CAPPED_HALO_LOD_WIDTHS: f32 = 2.0;
/// The share of the halo profile's covered fraction (summed over its bins, at the level where
/// no real fiber is drawn) that the halo pass reaches out to: the outermost bins hold a few
/// straggling hairs, and a fragment rasterized there costs even where it shows none (most
/// halo fragments show none; on llvmpipe the glove's far view ran 26 % more shader
/// instructions with the halo out to HALO_SPAN, FIDELITY.md).
pub const HALO_MASS_DRAWN: f32 = 0.95;
/// Bins of the view's angle ψ ∈ [0°, 90°] from the ply's radial direction (its ellipse's
/// short axis, Zhao et al. 2016 Eq. 4): the ply seen along it shows its long semi-axis, across
/// it the short one (the shaders' `ply_coverage_by_view[16·4]`).
pub const VIEW_BINS: usize = 4;
/// Pixel sizes of the touch rates ([`TouchRates`]): a square pixel
/// 2^(s − 1) fiber diameters wide at scale s (½ to 32).
pub const TOUCH_SCALES: usize = 7;
/// A touch probability is held below this (its rate −ln(1 − P) finite).
const TOUCH_MAX: f64 = 0.999;
/// Cross-sections averaged.
pub const Z_SAMPLES: usize = 384;
/// Runs of consecutive cross-sections (each [`Z_SAMPLES`]/`Z_BLOCKS` long, `length`/`Z_SAMPLES`
/// apart): spread over several pitches, so that a cloth's halo is its yarn's flyaways on
/// average, not the few loops and hairs of one pitch (one pitch's halo 2.4–3.6 px past R
/// ranged from 0.043 to 0.112 covered over 16 seeds of rayon1, FIDELITY.md fourteenth pass).
const Z_BLOCKS: usize = 8;
const Z_BLOCK: usize = Z_SAMPLES / Z_BLOCKS;

/// z of cross-section `k` of a sweep `length` long: runs of [`Z_BLOCK`] consecutive ones
/// `length`/[`Z_SAMPLES`] apart, the runs 1.618… `length` apart (the golden ratio: the ply and
/// fiber phases differ from run to run).
fn section_z(k: usize, length: f32) -> f32 {
    let (run, i) = (k / Z_BLOCK, k % Z_BLOCK);
    run as f32 * 1.618_034 * length + (i as f32 + 0.5) / Z_SAMPLES as f32 * length
}
/// Fine cells per profile bin (each side of the center).
const CELLS_PER_BIN: usize = 32;

/// Covered fraction across a ply, from its center outward.
#[derive(Clone, Debug, PartialEq)]
pub struct PlyCoverage {
    /// Half-width of the profile, yarn units (the ply's semi-axis E).
    pub span: f32,
    /// Covered fraction at (i + 0.5)/PROFILE_BINS · span from a ply's center.
    pub ply: [f32; PROFILE_BINS],
    /// The covered fraction across the ply (as `ply`) by the view's angle ψ from the ply's
    /// radial direction, bin b over [b, b + 1)·90°/VIEW_BINS: a ply's elliptic cross-section
    /// turns with its twist, and seen across its short axis it ends at the short semi-axis,
    /// where the mean over every turn would spread a thin fringe out to E (issue 8: the
    /// swatch's distant views covered 4 % more pixels than the exact fibers without flyaways).
    pub by_view: [[f32; PROFILE_BINS]; VIEW_BINS],
    /// The distance AO's weight smoothstep(r) of the fiber a camera sees first of one ply, at
    /// the same positions across it (averaged where the ply covers): what a core that stands
    /// for all of its ply's fibers (λ < 1) shows, where its texture holds the inner fibers only.
    pub ply_visible_ao: [f32; PROFILE_BINS],
    /// The mean height toward the camera of that fiber's center over E (clamped to [−1, 1]: a
    /// hair beyond the ply counts at its edge), at the same positions (0 where the ply never
    /// covers): with the lateral position it places the front fiber's mean center in the
    /// ply's cross-section, where a λ < 1 core looks the environment's ambient table up
    /// (issue 11: it self-shadows as the fibers it stands for, not as its texture's inner ones).
    pub ply_visible_depth: [f32; PROFILE_BINS],
    /// The tilts of the fiber a camera sees first of one ply from the ply's own center line:
    /// what a core texel that averages many sub-pixel fibers (a coarse mip level) shows its
    /// specular over, where the texel's mean direction would give one sharp highlight.
    pub ply_visible_tilt: TiltSpread,
    /// The distance AO's weight smoothstep(r) (seed §13, `distance_ao`) averaged over the
    /// fibers a camera sees first across a whole yarn (r: their distance from their ply's
    /// center over E): what a whole-yarn ribbon's AO stands for.
    pub yarn_visible_ao: f32,
    /// The tilts of the fibers a camera sees first across a whole yarn from its axis: a
    /// whole-yarn ribbon's pixel shows the specular averaged over them, not that of its yarn's
    /// axis (issue 8: the axis's sharp highlight made the glove's grazing band +10 % too
    /// bright in specular).
    pub yarn_visible_tilt: TiltSpread,
    /// The mean height toward the camera of the fiber seen first across a whole yarn, over
    /// the yarn's radius R, at (i + 0.5)/PROFILE_BINS · R from its axis (0 where the yarn never
    /// covers): where a whole-yarn ribbon looks the environment's ambient table up, as the
    /// cores do with `ply_visible_depth` (issue 11: looked up at 0.9 R on the side its normal
    /// faces, the trellis's far view kept ×0.86 of the lights under self-shadows where the
    /// fibers keep ×0.66).
    pub yarn_visible_depth: [f32; PROFILE_BINS],
    /// Covered fraction beyond a whole yarn's radius R (its ribbon's half-width), at
    /// R + (i + 0.5)/HALO_BINS · (HALO_SPAN − 1) · span from its axis, at the levels of
    /// [`HALO_LEVELS`] (of the fibers not drawn when l/(HALO_LEVELS − 1) of each ply's real
    /// fibers are, outermost first, where no fiber drawn and no core covers: the halo adds
    /// what they leave): level 0 is the halo a whole-yarn ribbon draws, the others what the
    /// halo pass draws past cores at λ < 1 (cotton1's keeps 0.67 of level 0 with a quarter of
    /// the real fibers drawn, 0.66 with all: the inner fibers' flyaways). Issue 8: without it
    /// the swatch's distant views covered 3 % fewer pixels than the exact fibers.
    pub yarn_halo: [[f32; HALO_BINS]; HALO_LEVELS],
    /// How far past a whole yarn's radius the halo is drawn, in E ([`halo_reach`]);
    /// `yarn_halo` is zero beyond it.
    pub yarn_halo_reach: f32,
    /// Where the halo starts, in yarn radii R (at most 1): within R where the cores at λ < 1
    /// leave the fibers not drawn to no one ([`PlyCoverage::yarn_halo`]'s bins start there).
    pub yarn_halo_start: f32,
    /// The covered fraction of the fibers not drawn where no fiber drawn covers, by level and
    /// bin, over `ply` (at most 1; 1 where `ply` is 0): a core drawn under real fibers covers
    /// what they leave, not every fiber's share again (`ply_coverage_by_view` times this).
    pub ply_undrawn: [[f32; PROFILE_BINS]; HALO_LEVELS],
    /// What the touch rates are measured on ([`PlyCoverage::touch`]).
    sweep: TouchSweep,
}

/// How often the fibers touch a pixel of each size, for one number of multisamples per pixel
/// (a pixel shows a fiber where one of its samples lies on it): the rate −ln(1 − P) of the
/// probability P that a square pixel 2^(s − 1) fiber diameters wide (scale s) centered there
/// shows some. What the halo and the cores that stand for fibers not drawn are drawn with
/// (yarn.frag.glsl `sparse_alpha`): P ≥ the covered fraction, and the thinner the fibers
/// against the pixel, the more pixels they touch for the same cover. Issue 8: by
/// alpha-to-coverage alone a core covered a share of every pixel of its ply's sparse rim
/// (rayon1's straight yarn without flyaways covered 5.9 % more pixels than its fibers), and
/// drawn as independent fibers with a fitted width the halo touched too few for silk1 (−2.5 %).
#[derive(Clone, Debug, PartialEq)]
pub struct TouchRates {
    /// The halo's, by level (as [`PlyCoverage::yarn_halo`]) and bin past R (the same): of the
    /// flyaways not drawn where no fiber drawn and no core shows.
    pub halo: HaloTouch,
    /// A ply's, by level and bin across it (as [`PlyCoverage::ply`]): of the fibers not drawn
    /// where none drawn shows.
    pub ply: PlyTouch,
}

/// The covered cells of the sweeps, kept for the touch rates of any number of samples.
#[derive(Clone, Debug, PartialEq)]
struct TouchSweep {
    ply: PlySweep,
    halo: HaloSweep,
    fiber_radius: f32,
}

/// Per ply, cross-section and cell across the ply's [−E, E], the lowest fiber index covering
/// it and one past the highest (u16::MAX, 0: none); the real fibers drawn per ply by level.
#[derive(Clone, Debug, PartialEq)]
struct PlySweep {
    spans: Vec<(u16, u16)>,
    plies: usize,
    cells: usize,
    cell: f32,
    dz: f32,
    span: f32,
    drawn: [u16; HALO_LEVELS],
}

/// Past R on each side, per level, cross-section and cell outward (`cells` of `cell`): whether
/// a flyaway not drawn covers it outside the cores, and whether a fiber drawn or a core does.
#[derive(Clone, Debug, PartialEq)]
struct HaloSweep {
    /// Where the halo's cells start, yarn units from the axis (at most R).
    start: f32,
    past: Vec<(bool, bool)>,
    cells: usize,
    cell: f32,
    dz: f32,
    step: f32,
}

impl PlyCoverage {
    /// The touch rates for pixels of `samples` multisamples ([`sample_pattern`]).
    pub fn touch(&self, samples: u32) -> TouchRates {
        let sw = &self.sweep;
        let pattern = sample_pattern(samples);
        let pixel = |scale: usize| 2.0 * sw.fiber_radius * 2f32.powi(scale as i32 - 1);
        let rate = |p: f64| -(1.0 - p.min(TOUCH_MAX)).ln() as f32;
        let h = &sw.halo;
        let halo_at = |side: usize, level: usize, z: usize, c: usize| {
            h.past[((side * HALO_LEVELS + level) * Z_SAMPLES + z) * h.cells + c]
        };
        let halo = std::array::from_fn(|level| {
            let mut rates = [[0.0f32; TOUCH_SCALES]; HALO_BINS];
            for scale in 0..TOUCH_SCALES {
                let (nx, nz) = window_cells(pixel(scale), h.cell, h.dz);
                let probability = touch_probability(
                    |side, z, c| halo_at(side, level, z, c),
                    h.cells,
                    (nx, nz, pattern),
                    |c| ((c as f32 + 0.5) * h.cell / h.step) as usize,
                );
                for (r, p) in rates.iter_mut().zip(probability) {
                    r[scale] = rate(p);
                }
            }
            rates
        });
        let q = &sw.ply;
        let bin_of = |c: usize| {
            let x = ((c as f32 + 0.5) * q.cell - q.span).abs();
            ((x / q.span * PROFILE_BINS as f32) as usize).min(PROFILE_BINS - 1)
        };
        let ply = std::array::from_fn(|level| {
            let n = q.drawn[level];
            let sets = |&(first, past): &(u16, u16)| (past > n, first < n);
            let mut rates = [[0.0f32; TOUCH_SCALES]; PROFILE_BINS];
            for scale in 0..TOUCH_SCALES {
                let (nx, nz) = window_cells(pixel(scale), q.cell, q.dz);
                let (mut hits, mut windows) = ([0u64; PROFILE_BINS], [0u64; PROFILE_BINS]);
                for ply in 0..q.plies {
                    let at =
                        |z: usize, c: usize| sets(&q.spans[(ply * Z_SAMPLES + z) * q.cells + c]);
                    windows_shown(at, q.cells, (nx, nz, pattern), |_, c, u, d| {
                        if !d {
                            let b = bin_of(c);
                            hits[b] += u64::from(u);
                            windows[b] += 1;
                        }
                    });
                }
                for (r, (&h, &w)) in rates.iter_mut().zip(hits.iter().zip(&windows)) {
                    r[scale] = rate(h as f64 / w.max(1) as f64);
                }
            }
            rates
        });
        TouchRates { halo, ply }
    }
}

/// Levels, bins across a ply and pixel scales of touch rates.
pub type PlyTouch = [[[f32; TOUCH_SCALES]; PROFILE_BINS]; HALO_LEVELS];

/// The bins of a halo profile (from the inside) that hold [`HALO_MASS_DRAWN`] of its covered
/// fraction, and how far past the edge they reach, in E: to the center of the first bin left
/// out, where the shaders' linear profile has fallen to zero (at most HALO_SPAN − 1).
pub fn halo_reach(profile: &[f32; HALO_BINS]) -> (usize, f32) {
    let total: f32 = profile.iter().sum();
    if total <= 0.0 {
        return (0, 0.0);
    }
    let mut sum = 0.0;
    let mut bins = HALO_BINS;
    for (b, v) in profile.iter().enumerate() {
        sum += v;
        if sum >= HALO_MASS_DRAWN * total {
            bins = b + 1;
            break;
        }
    }
    let reach = ((bins as f32 + 0.5) / HALO_BINS as f32).min(1.0) * (HALO_SPAN - 1.0);
    (bins, reach)
}

impl PlyCoverage {
    pub fn new(cloth: &Cloth) -> PlyCoverage {
        let p = &cloth.params;
        let span = p.ellipse_long.max(p.ellipse_short);
        let Profiles {
            coverage: ply,
            undrawn: ply_undrawn,
            sweep: ply_sweep,
            by_view,
            visible_ao: ply_visible_ao,
            visible_depth: ply_visible_depth,
            tilt: ply_visible_tilt,
        } = profile(cloth, span);
        let (yarn_visible_ao, yarn_visible_tilt, yarn_visible_depth, mut yarn_halo, halo_sweep) =
            visible_yarn(cloth);
        // Beyond the reach drawn the halo is left out (its level 0 is the widest).
        let (yarn_bins, yarn_halo_reach) = halo_reach(&yarn_halo[0]);
        yarn_halo
            .iter_mut()
            .for_each(|level| level[yarn_bins..].iter_mut().for_each(|v| *v = 0.0));
        PlyCoverage {
            span,
            ply,
            by_view,
            ply_visible_ao,
            ply_visible_depth,
            ply_visible_tilt,
            yarn_visible_ao,
            yarn_visible_tilt,
            yarn_visible_depth,
            yarn_halo,
            yarn_halo_reach,
            yarn_halo_start: halo_sweep.start / p.yarn_radius().max(1e-9),
            ply_undrawn,
            sweep: TouchSweep {
                ply: ply_sweep,
                halo: halo_sweep,
                fiber_radius: p.fiber_radius,
            },
        }
    }
}

/// smoothstep(0, 1, r), as `distance_ao` in shading.glsl.
fn ao_weight(radial: f32) -> f32 {
    radial * radial * (3.0 - 2.0 * radial)
}

/// What one sweep across a ply gives, each from its center out.
struct Profiles {
    coverage: [f32; PROFILE_BINS],
    undrawn: [[f32; PROFILE_BINS]; HALO_LEVELS],
    sweep: PlySweep,
    by_view: [[f32; PROFILE_BINS]; VIEW_BINS],
    visible_ao: [f32; PROFILE_BINS],
    visible_depth: [f32; PROFILE_BINS],
    tilt: TiltSpread,
}

/// The covered fraction, and the front fiber's AO weight and height, across a ply (of its own
/// width, E).
fn profile(cloth: &Cloth, span: f32) -> Profiles {
    let t = &cloth.table;
    let c = &cloth.consts;
    let r = cloth.params.fiber_radius;
    let half_cells = PROFILE_BINS * CELLS_PER_BIN;
    let cells = 2 * half_cells;
    let e = span.max(1e-9);
    let cell = e / half_cells as f32;
    let mut sum = vec![0u32; cells];
    let mut ao_sum = vec![0.0f64; cells];
    let mut depth_sum = vec![0.0f64; cells];
    // Per cell at one cross-section: the nearest fiber's height toward the camera (+y), its
    // radial position (distance to the ply center over E) and its tangent in the ply's frame.
    let mut front = vec![(f32::NEG_INFINITY, 0.0f32, [0.0f32; 3]); cells];
    let mut tangents: Vec<[f32; 3]> = Vec::new();
    let length = c.ply_pitch.abs().max(c.fiber_pitch.abs());
    let length = if length.is_finite() && length > 0.0 {
        length
    } else {
        1.0
    };
    let h = slope_step(cloth);
    let mut layers = 0u32;
    let mut view_sum = vec![vec![0u32; cells]; VIEW_BINS];
    let mut view_layers = [0u32; VIEW_BINS];
    // Per ply, cross-section and cell, the lowest fiber index covering it and one past the
    // highest (u16::MAX and 0: none): which fibers cover it at each level of detail (the
    // real fibers drawn per ply as `visible_yarn`'s), for `ply_undrawn` and the touch rates.
    let plies = t.ply_count as usize;
    let mut spans = vec![(u16::MAX, 0u16); plies * Z_SAMPLES * cells];
    let mut span = vec![(u16::MAX, 0u16); cells];
    for k in 0..Z_SAMPLES {
        let z = section_z(k, length);
        for ply in 0..t.ply_count {
            front
                .iter_mut()
                .for_each(|f| *f = (f32::NEG_INFINITY, 0.0, [0.0; 3]));
            span.iter_mut().for_each(|s| *s = (u16::MAX, 0));
            let center = ply_center_in_yarn(c, ply, z).truncate();
            // The ply's own frame: z along its center line, y toward the camera (+y) made
            // normal to it, x = y × z.
            let axis = ((ply_center_in_yarn(c, ply, z + h).truncate() - center) / h)
                .extend(1.0)
                .normalize();
            let up = (Vec3::Y - Vec3::Y.dot(axis) * axis).normalize();
            let across = up.cross(axis);
            for j in 0..t.fibers_per_ply {
                let (f, row) = t.fiber(ply, j);
                let p = fiber_point_in_yarn(c, f, row, z).p.truncate();
                let q = p - center;
                let radial = (q.length() / e).min(1.0);
                let slope = slope_x(c, f, row, z, h);
                let rr = r * (1.0 + slope * slope).sqrt();
                let lo = ((q.x - rr) / cell + half_cells as f32).floor().max(0.0) as usize;
                let hi = ((q.x + rr) / cell + half_cells as f32)
                    .ceil()
                    .min(cells as f32) as usize;
                let jj = j.min(u32::from(u16::MAX) - 1) as u16;
                for sp in span.iter_mut().take(hi).skip(lo) {
                    *sp = (sp.0.min(jj), sp.1.max(jj + 1));
                }
                if lo >= hi || !front[lo..hi].iter().any(|fr| q.y > fr.0) {
                    continue;
                }
                let d = ((fiber_point_in_yarn(c, f, row, z + h).p.truncate() - p) / h)
                    .extend(1.0)
                    .normalize();
                let tangent = [d.dot(across), d.dot(up), d.dot(axis)];
                for fr in front.iter_mut().take(hi).skip(lo) {
                    if q.y > fr.0 {
                        *fr = (q.y, radial, tangent);
                    }
                }
            }
            // The view (+y) against the ply's radial direction; a ply on the yarn's axis has
            // none, and counts in every bin.
            let bins = match center.try_normalize() {
                Some(radial) => {
                    let psi = radial.y.abs().min(1.0).acos();
                    let b = (psi / std::f32::consts::FRAC_PI_2 * VIEW_BINS as f32) as usize;
                    let b = b.min(VIEW_BINS - 1);
                    b..b + 1
                }
                None => 0..VIEW_BINS,
            };
            for b in bins.clone() {
                view_layers[b] += 1;
            }
            let layer = ply as usize * Z_SAMPLES + k;
            spans[layer * cells..(layer + 1) * cells].copy_from_slice(&span);
            for (k, &(y, radial, tangent)) in front.iter().enumerate() {
                if y > f32::NEG_INFINITY {
                    sum[k] += 1;
                    for b in bins.clone() {
                        view_sum[b][k] += 1;
                    }
                    ao_sum[k] += f64::from(ao_weight(radial));
                    depth_sum[k] += f64::from((y / e).clamp(-1.0, 1.0));
                    tangents.push(tangent);
                }
            }
            layers += 1;
        }
    }
    // At each level, per bin, the cells no fiber drawn covers (`open`) and those of them a
    // fiber not drawn does.
    let real = crate::yarn_block::max_real_fibers_per_ply(t.ply_count, t.fibers_per_ply);
    let drawn: [u16; HALO_LEVELS] = std::array::from_fn(|l| {
        ((l as u32 * real) / (HALO_LEVELS as u32 - 1)).min(u32::from(u16::MAX - 1)) as u16
    });
    let bin_of = |c: usize| {
        let x = ((c as f32 + 0.5) * cell - e).abs();
        ((x / e * PROFILE_BINS as f32) as usize).min(PROFILE_BINS - 1)
    };
    let mut undrawn_cover = [[0.0f32; PROFILE_BINS]; HALO_LEVELS];
    for (level, &n) in drawn.iter().enumerate() {
        let sets = |&(first, past): &(u16, u16)| (past > n, first < n);
        let (mut open, mut under) = ([0u64; PROFILE_BINS], [0u64; PROFILE_BINS]);
        for (i, sp) in spans.iter().enumerate() {
            let (u, d) = sets(sp);
            let b = bin_of(i % cells);
            open[b] += u64::from(!d);
            under[b] += u64::from(!d && u);
        }
        for b in 0..PROFILE_BINS {
            undrawn_cover[level][b] = under[b] as f32 / open[b].max(1) as f32;
        }
    }
    let mut out = Profiles {
        coverage: [0.0; PROFILE_BINS],
        undrawn: [[1.0; PROFILE_BINS]; HALO_LEVELS],
        sweep: PlySweep {
            spans,
            plies,
            cells,
            cell,
            dz: length / Z_SAMPLES as f32,
            span: e,
            drawn,
        },
        by_view: [[0.0; PROFILE_BINS]; VIEW_BINS],
        visible_ao: [1.0; PROFILE_BINS],
        visible_depth: [0.0; PROFILE_BINS],
        tilt: tilt_spread(&tangents),
    };
    for b in 0..PROFILE_BINS {
        let (mut total, mut weight, mut depth) = (0u32, 0.0f64, 0.0f64);
        let mut by_view = [0u32; VIEW_BINS];
        for i in 0..CELLS_PER_BIN {
            for k in [
                half_cells + b * CELLS_PER_BIN + i,
                half_cells - 1 - b * CELLS_PER_BIN - i,
            ] {
                total += sum[k];
                weight += ao_sum[k];
                depth += depth_sum[k];
                for (t, view) in by_view.iter_mut().zip(&view_sum) {
                    *t += view[k];
                }
            }
        }
        out.coverage[b] = total as f32 / (2 * CELLS_PER_BIN) as f32 / layers.max(1) as f32;
        for (v, t) in by_view.iter().enumerate() {
            out.by_view[v][b] =
                *t as f32 / (2 * CELLS_PER_BIN) as f32 / view_layers[v].max(1) as f32;
        }
        if total > 0 {
            out.visible_ao[b] = (weight / f64::from(total)) as f32;
            out.visible_depth[b] = (depth / f64::from(total)) as f32;
        }
    }
    for (ratio, cover) in out.undrawn.iter_mut().zip(&undrawn_cover) {
        for ((q, &c), &all) in ratio.iter_mut().zip(cover).zip(&out.coverage) {
            *q = if all > 0.0 { (c / all).min(1.0) } else { 1.0 };
        }
    }
    out
}

/// The z step of a fiber's slope dp/dz here (forward; yarn_eval.glsl takes central differences
/// 0.02 α either side, for its rate of turning as well: both within 0.3 % of the slope).
/// dx/dz of fiber `f` at `z` over a step `h` within its migration period (a hair's period
/// ends where it jumps back to its trough, and the polylines are cut there).
fn slope_x(
    c: &fibra_model::yarn::YarnConsts,
    f: &fibra_model::yarn::FiberSample,
    row: &[fibra_model::yarn::PeriodSample],
    z: f32,
    h: f32,
) -> f32 {
    let q = fiber_point_in_yarn(c, f, row, z);
    let ahead = fiber_point_in_yarn(c, f, row, z + h);
    if ahead.period == q.period {
        (ahead.p.x - q.p.x) / h
    } else {
        (q.p.x - fiber_point_in_yarn(c, f, row, z - h).p.x) / h
    }
}

fn slope_step(cloth: &Cloth) -> f32 {
    1e-3 * cloth.consts.fiber_pitch.abs().max(1e-6)
}

/// How far within R the halo starts at least, in E: the rim, where fibers beyond their own
/// ply's E (no core stands for them) lie among the cores.
const HALO_INSIDE: f32 = 0.25;

/// Halo levels, bins and pixel scales of touch rates.
pub type HaloTouch = [[[f32; TOUCH_SCALES]; HALO_BINS]; HALO_LEVELS];

/// Mean smoothstep(r) of the nearest fiber (seen from +y) over the cells a yarn covers, the
/// spread of those fibers' tilts, their mean height across the yarn, the covered fraction
/// beyond the yarn's radius and how often it touches a pixel.
fn visible_yarn(
    cloth: &Cloth,
) -> (
    f32,
    TiltSpread,
    [f32; PROFILE_BINS],
    [[f32; HALO_BINS]; HALO_LEVELS],
    HaloSweep,
) {
    let t = &cloth.table;
    let c = &cloth.consts;
    let p = &cloth.params;
    let r = p.fiber_radius;
    let e = p.ellipse_long.max(p.ellipse_short).max(1e-9);
    let span = 2.0 * p.yarn_radius().max(1e-9);
    let cells = 2 * PROFILE_BINS * CELLS_PER_BIN;
    let cell = 2.0 * span / cells as f32;
    let length = c.ply_pitch.abs().max(c.fiber_pitch.abs());
    let length = if length.is_finite() && length > 0.0 {
        length
    } else {
        1.0
    };
    let h = slope_step(cloth);
    let (mut sum, mut count) = (0.0f64, 0u64);
    let mut tangents: Vec<[f32; 3]> = Vec::new();
    // Per cell: the nearest fiber's height, radial position and tangent.
    let mut front = vec![(f32::NEG_INFINITY, 0.0f32, [0.0f32; 3]); cells];
    // Per cell: the summed height of the nearest fiber and how many cross-sections it covered.
    let mut depth = vec![(0.0f64, 0u32); cells];
    // The real fibers drawn per ply at each halo level (as `profile`), per cell at one
    // cross-section the highest and lowest fiber index of any ply covering it (−1 and
    // i64::MAX: none), and per cell at each level how many cross-sections no fiber drawn
    // covered it (`open`) and how many of those a fiber not drawn did: the halo adds to the
    // drawn fibers what they leave uncovered.
    let real = crate::yarn_block::max_real_fibers_per_ply(t.ply_count, t.fibers_per_ply);
    let drawn: [i64; HALO_LEVELS] =
        std::array::from_fn(|l| i64::from((l as u32 * real) / (HALO_LEVELS as u32 - 1)));
    // The highest index of a fiber covering the cell from beyond its own ply's E across (no
    // core stands for it: its ply's profile ends at E), and from within it; −1 for none (the
    // highest of any fiber is the larger of the two).
    let mut last_out = vec![-1i64; cells];
    let mut last_in = vec![-1i64; cells];
    let mut first = vec![i64::MAX; cells];
    let mut undrawn = vec![[0u32; HALO_LEVELS]; cells];
    let mut open = vec![[0u32; HALO_LEVELS]; cells];
    // Past R on each side, per level, cross-section and cell outward from R: whether a fiber
    // not drawn covers it, and whether a fiber drawn does (the halo's touch rates,
    // [`TouchRates`]).
    let radius = p.yarn_radius().max(1e-9);
    let halo_cells = (((HALO_SPAN - 1.0) * e / cell).ceil() as usize).max(1);
    let mut past = vec![(false, false); 2 * HALO_LEVELS * Z_SAMPLES * halo_cells];
    // How far the cores reach from their ply's center at each level past 0: what they cover
    // is theirs, not the halo's. Standing for fibers not drawn (λ < 1) a core spans its whole
    // ply (yarn.geom.glsl); at full detail (the last level) its inner fibers' extent
    // (yarn_block.rs core_half_width). Level 0 is also the whole-yarn ribbons', which end at R.
    let inner_r = t.fibers.get(real as usize).map_or(0.0, |f| f.r);
    let core_half = (inner_r * c.rho_max * e).max(0.3 * e);
    let core_widths: [f32; HALO_LEVELS] = std::array::from_fn(|l| match l {
        0 => 0.0,
        l if l == HALO_LEVELS - 1 => core_half,
        _ => e,
    });
    let mut centers = vec![0.0f32; t.ply_count as usize];
    // Where the halo starts: the least distance from the axis that the cores at λ < 1 (each
    // its ply's center ± E across) leave to no one at some cross-section (a two-ply yarn seen
    // with one ply before the other: E), at most R. Between it and R the fibers not drawn are
    // neither a core's nor past the yarn's radius.
    let halo_from = (0..Z_SAMPLES)
        .map(|k| {
            let z = section_z(k, length);
            (0..t.ply_count)
                .map(|ply| ply_center_in_yarn(c, ply, z).x.abs())
                .fold(0.0f32, f32::max)
                + e
        })
        .fold(radius - HALO_INSIDE * e, f32::min)
        .max(0.0);
    let past_at = |side: usize, level: usize, z: usize, h: usize| {
        ((side * HALO_LEVELS + level) * Z_SAMPLES + z) * halo_cells + h
    };
    for k in 0..Z_SAMPLES {
        let z = section_z(k, length);
        front
            .iter_mut()
            .for_each(|f| *f = (f32::NEG_INFINITY, 0.0, [0.0; 3]));
        last_out.iter_mut().for_each(|l| *l = -1);
        last_in.iter_mut().for_each(|l| *l = -1);
        first.iter_mut().for_each(|l| *l = i64::MAX);
        for ply in 0..t.ply_count {
            let center = ply_center_in_yarn(c, ply, z).truncate();
            centers[ply as usize] = center.x;
            for j in 0..t.fibers_per_ply {
                let (f, row) = t.fiber(ply, j);
                let q = fiber_point_in_yarn(c, f, row, z).p.truncate();
                let radial = ((q - center).length() / e).min(1.0);
                let slope = slope_x(c, f, row, z, h);
                let rr = r * (1.0 + slope * slope).sqrt();
                let lo = ((q.x - rr) / cell + cells as f32 / 2.0).floor().max(0.0) as usize;
                let hi = ((q.x + rr) / cell + cells as f32 / 2.0)
                    .ceil()
                    .min(cells as f32) as usize;
                for f in first.iter_mut().take(hi).skip(lo) {
                    *f = (*f).min(i64::from(j));
                }
                let own = if (q.x - center.x).abs() > e {
                    &mut last_out
                } else {
                    &mut last_in
                };
                for l in own.iter_mut().take(hi).skip(lo) {
                    *l = (*l).max(i64::from(j));
                }
                if lo >= hi || !front[lo..hi].iter().any(|fr| q.y > fr.0) {
                    continue;
                }
                let dq = (fiber_point_in_yarn(c, f, row, z + h).p.truncate() - q) / h;
                let tangent = dq.extend(1.0).normalize().to_array();
                for fr in front.iter_mut().take(hi).skip(lo) {
                    if q.y > fr.0 {
                        *fr = (q.y, radial, tangent);
                    }
                }
            }
        }
        // Level 0's whole-yarn ribbons cover the yarn out to R.
        let cored = |i: usize, level: usize| {
            let x = (i as f32 + 0.5) * cell - span;
            if level == 0 {
                return x.abs() < radius;
            }
            centers
                .iter()
                .any(|&cx| (x - cx).abs() < core_widths[level])
        };
        // Of the fibers not drawn covering a cell, a core shows those within their own ply's
        // E where it spans (the cores at λ < 1 span E), and the halo the others.
        let halo_and_core = |i: usize, level: usize, n: i64| {
            let (u_in, u_out) = (last_in[i] >= n, last_out[i] >= n);
            let (cored, u) = (cored(i, level), u_in || u_out);
            if level == 0 || level == HALO_LEVELS - 1 {
                return (u && !cored, u && cored);
            }
            ((u && !cored) || (cored && u_out), cored && u_in)
        };
        for (i, &f) in first.iter().enumerate() {
            for (level, &n) in drawn.iter().enumerate() {
                let (halo, core) = halo_and_core(i, level, n);
                open[i][level] += u32::from(f >= n && !core);
                undrawn[i][level] += u32::from(f >= n && halo);
            }
        }
        for (i, &f) in first.iter().enumerate() {
            let x = (i as f32 + 0.5) * cell - span;
            let h = ((x.abs() - halo_from) / cell).floor();
            if h < 0.0 || h >= halo_cells as f32 {
                continue;
            }
            let side = usize::from(x > 0.0);
            for (level, &n) in drawn.iter().enumerate() {
                let (halo, core) = halo_and_core(i, level, n);
                past[past_at(side, level, k, h as usize)] = (halo, f < n || core);
            }
        }
        for (&(y, radial, tangent), d) in front.iter().zip(depth.iter_mut()) {
            if y > f32::NEG_INFINITY {
                d.0 += f64::from(y);
                d.1 += 1;
                sum += f64::from(ao_weight(radial));
                count += 1;
                tangents.push(tangent);
            }
        }
    }
    let ao = if count == 0 {
        1.0
    } else {
        (sum / count as f64) as f32
    };
    // Folded about the axis, PROFILE_BINS bins over [0, R) (the grid spans [−2R, 2R]), and
    // past R the halo's HALO_BINS bins of (HALO_SPAN − 1)·E/HALO_BINS: covered cross-sections
    // and cells per bin.
    let step = (HALO_SPAN - 1.0) * e / HALO_BINS as f32;
    let edges: [f32; HALO_BINS + 1] = std::array::from_fn(|b| halo_from + b as f32 * step);
    let mut bins = [(0.0f64, 0u64); PROFILE_BINS];
    let mut halo_bins = [([0u64; HALO_LEVELS], [0u64; HALO_LEVELS]); HALO_BINS];
    for (k, ((&(s, c), u), o)) in depth.iter().zip(&undrawn).zip(&open).enumerate() {
        let x = ((k as f32 + 0.5) * cell - span).abs();
        let b = (x / radius * PROFILE_BINS as f32) as usize;
        if let Some(bin) = bins.get_mut(b) {
            bin.0 += s;
            bin.1 += u64::from(c);
        }
        // The halo bin b holds edges[b] ≤ x < edges[b + 1].
        let h = edges.partition_point(|&edge| edge <= x);
        if let Some(bin) = h.checked_sub(1).and_then(|h| halo_bins.get_mut(h)) {
            for (total, &u) in bin.0.iter_mut().zip(u) {
                *total += u64::from(u);
            }
            for (total, &o) in bin.1.iter_mut().zip(o) {
                *total += u64::from(o);
            }
        }
    }
    let yarn_depth = bins.map(|(s, n)| {
        if n == 0 {
            0.0
        } else {
            ((s / n as f64) as f32 / radius).clamp(-1.0, 1.0)
        }
    });
    let halo = std::array::from_fn(|level| {
        halo_bins.map(|(covered, open)| {
            if open[level] == 0 {
                0.0
            } else {
                (covered[level] as f64 / open[level] as f64) as f32
            }
        })
    });
    let sweep = HaloSweep {
        start: halo_from,
        past,
        cells: halo_cells,
        cell,
        dz: length / Z_SAMPLES as f32,
        step,
    };
    (ao, tilt_spread(&tangents), yarn_depth, halo, sweep)
}

/// A square pixel `pixel` wide in cells of `cell` across and cross-sections `dz` apart.
fn window_cells(pixel: f32, cell: f32, dz: f32) -> (usize, usize) {
    (
        ((pixel / cell).round() as usize).max(1),
        ((pixel / dz).round() as usize).clamp(1, Z_BLOCK),
    )
}

/// The standard positions of multisamples in a pixel (Direct3D's and OpenGL drivers' usual
/// patterns), in sixteenths of it from its center (x, y), for `samples` per pixel (the
/// pattern of the largest standard count not above it).
pub fn sample_pattern(samples: u32) -> &'static [(i32, i32)] {
    const ONE: [(i32, i32); 1] = [(0, 0)];
    const TWO: [(i32, i32); 2] = [(4, 4), (-4, -4)];
    const FOUR: [(i32, i32); 4] = [(-2, -6), (6, -2), (-6, 2), (2, 6)];
    const EIGHT: [(i32, i32); 8] = [
        (1, -3),
        (-1, 3),
        (5, 1),
        (-3, -5),
        (-5, 5),
        (-7, -1),
        (3, 7),
        (7, -7),
    ];
    const SIXTEEN: [(i32, i32); 16] = [
        (1, 1),
        (-1, -3),
        (-3, 2),
        (4, -1),
        (-5, -2),
        (2, 5),
        (5, 3),
        (3, -5),
        (-2, 6),
        (0, -7),
        (-4, -6),
        (-6, 4),
        (-8, 0),
        (7, -4),
        (6, 7),
        (-7, -8),
    ];
    match samples {
        0 | 1 => &ONE,
        2 | 3 => &TWO,
        4..=7 => &FOUR,
        8..=15 => &EIGHT,
        _ => &SIXTEEN,
    }
}

/// Pixels `nx` cells across and `nz` cross-sections along, centered on the cells `c` of the
/// cross-sections `z` (every few where they are wide; the cross-sections periodic, cells past
/// the ends empty), given to
/// `visit(z, c, a, b)`: whether one of its multisamples (`pattern`, [`sample_pattern`]) lies
/// on a covered cell, of each of two sets (`covered(z, h)`, h < `cells`).
fn windows_shown(
    covered: impl Fn(usize, usize) -> (bool, bool),
    cells: usize,
    (nx, nz, pattern): (usize, usize, &[(i32, i32)]),
    mut visit: impl FnMut(usize, usize, bool, bool),
) {
    // The cell and cross-section each sample lies in, from the center cell's center.
    let offset = |x: i32, n: usize| (0.5 + f64::from(x) / 16.0 * n as f64).floor() as i64;
    let offsets: Vec<(i64, i64)> = pattern
        .iter()
        .map(|&(x, y)| (offset(x, nx), offset(y, nz)))
        .collect();
    let run = Z_BLOCK as i64;
    // Pixels a quarter of their width apart are enough to average over (at most 4 cells and 8
    // cross-sections: a bin is 20 cells or more).
    let (step_x, step_z) = ((nx / 4).clamp(1, 4), (nz / 4).clamp(1, 8));
    for z in (0..Z_SAMPLES).step_by(step_z) {
        for c in (0..cells).step_by(step_x) {
            let (mut a, mut b) = (false, false);
            for &(ox, oz) in &offsets {
                let h = c as i64 + ox;
                if h < 0 || h >= cells as i64 {
                    continue;
                }
                // Within the sample's run of cross-sections (wrapping at its ends).
                let zz = (z as i64 / run * run + (z as i64 % run + oz).rem_euclid(run)) as usize;
                let (u, d) = covered(zz, h as usize);
                a |= u;
                b |= d;
            }
            visit(z, c, a, b);
        }
    }
}

/// The probability, per halo bin, that a pixel `nx` cells across and `nz` cross-sections along,
/// centered on a cell of the bin (`bin_of` of its cell outward from R), shows a flyaway not
/// drawn where it shows none drawn (`covered(side, z, h)`: (by a fiber not drawn, by one drawn
/// or a core), h < `cells`; [`windows_shown`]), over the pixels that show none drawn, on both
/// sides.
fn touch_probability(
    covered: impl Fn(usize, usize, usize) -> (bool, bool),
    cells: usize,
    window: (usize, usize, &[(i32, i32)]),
    bin_of: impl Fn(usize) -> usize,
) -> [f64; HALO_BINS] {
    let (mut hits, mut windows) = ([0u64; HALO_BINS], [0u64; HALO_BINS]);
    for side in 0..2 {
        windows_shown(
            |z, h| covered(side, z, h),
            cells,
            window,
            |_, c, u, d| {
                let bin = bin_of(c);
                if bin < HALO_BINS && !d {
                    hits[bin] += u64::from(u);
                    windows[bin] += 1;
                }
            },
        );
    }
    std::array::from_fn(|b| hits[b] as f64 / windows[b].max(1) as f64)
}

/// Mean and covariance of the tilts atan(x/z), atan(y/z) of unit tangents; none tilted where
/// there are no samples.
fn tilt_spread(t: &[[f32; 3]]) -> TiltSpread {
    if t.is_empty() {
        return TiltSpread::default();
    }
    let n = t.len() as f64;
    let tilts = t.iter().map(|v| {
        let z = f64::from(v[2]).max(1e-6);
        (f64::from(v[0]).atan2(z), f64::from(v[1]).atan2(z))
    });
    let (mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y) in tilts {
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    let (mx, my) = (sx / n, sy / n);
    TiltSpread {
        mean: [mx as f32, my as f32],
        cov: [
            (sxx / n - mx * mx).max(0.0) as f32,
            (sxy / n - mx * my) as f32,
            (syy / n - my * my).max(0.0) as f32,
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_model::cloth::ClothOptions;
    use fibra_model::presets::preset;

    /// The first halo bin that lies wholly past R (the halo starts within it).
    fn first_bin_past_r(pr: &PlyCoverage) -> usize {
        let step = (HALO_SPAN - 1.0) * pr.span / HALO_BINS as f32;
        let radius = cloth(0.0012).params.yarn_radius();
        (((1.0 - pr.yarn_halo_start) * radius / step).ceil() as usize).min(HALO_BINS - 1)
    }

    fn cloth(fiber_radius: f32) -> Cloth {
        let pts: Vec<[f32; 3]> = (0..4).map(|i| [i as f32 * 0.3, 0.0, 0.0]).collect();
        let mut p = preset("cotton1").unwrap();
        p.fiber_radius = fiber_radius;
        Cloth::new(&[(false, &pts[..])], p, &ClothOptions::default()).unwrap()
    }

    #[test]
    fn a_ply_is_dense_at_its_center_and_thins_out_to_its_edge() {
        let pr = PlyCoverage::new(&cloth(0.0012));
        println!(
            "{:?} visible AO weight {} across a ply {:?}",
            pr.ply, pr.yarn_visible_ao, pr.ply_visible_ao
        );
        // The fiber seen first at a distance x from the ply's center lies at least |x| from
        // it (radial ≥ |x|/E): its AO weight is at least smoothstep of the bin's inner edge,
        // and rises toward the rim; the front of a dense ply is deeper than its rim.
        for (b, w) in pr.ply_visible_ao.iter().enumerate() {
            let x = b as f32 / PROFILE_BINS as f32;
            assert!(
                *w <= 1.0 && *w >= ao_weight(x) - 1e-3,
                "bin {b}: {:?}",
                pr.ply_visible_ao
            );
        }
        assert!(
            pr.ply_visible_ao[PROFILE_BINS - 1] > pr.ply_visible_ao[0] + 0.2,
            "{:?}",
            pr.ply_visible_ao
        );
        // At the center the first fiber seen is on the ply's near side (y > 0), well out from
        // the center; toward the edge the near side comes down to the axis.
        let d = pr.ply_visible_depth;
        assert!(d[0] > 0.3 && d[0] < 1.0, "{d:?}");
        assert!(d[PROFILE_BINS - 2] < d[0] - 0.2, "{d:?}");
        assert!(d.iter().all(|v| (-1.0..=1.0).contains(v)), "{d:?}");
        assert!((0.0..=1.0).contains(&pr.yarn_visible_ao));
        // Across a whole yarn the front fiber is high on its near side at the axis and comes
        // down toward its edges; it lies inside the yarn, not on its surface.
        let y = pr.yarn_visible_depth;
        println!("yarn visible depth {y:?}");
        assert!(y[0] > 0.4 && y[0] < 0.95, "{y:?}");
        assert!(y[PROFILE_BINS - 1] < y[0] - 0.3, "{y:?}");
        assert!(y.iter().all(|v| (-1.0..=1.0).contains(v)), "{y:?}");
        // cotton1: 75 fibers of radius 0.0012 in a ply of semi-axis 0.0257, crowded toward
        // the center (p(R) of Zhao et al. 2016 Eq. 1 falls to ε = 0 at R = 1).
        assert!(pr.ply[0] > 0.9, "{:?}", pr.ply);
        assert!(pr.ply.iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(pr.ply[PROFILE_BINS - 1] < 0.6 * pr.ply[0], "{:?}", pr.ply);
        assert_eq!(pr, PlyCoverage::new(&cloth(0.0012)), "deterministic");
        // Seen along its radial direction (ψ = 0) a ply shows its long semi-axis, E; across
        // it (ψ = 90°) the short one, 0.78 E for cotton1: its fringe covers more at ψ = 0.
        println!("by view {:?}", pr.by_view);
        let fringe = |p: &[f32; PROFILE_BINS]| p[12..].iter().sum::<f32>();
        assert!(
            fringe(&pr.by_view[0]) > 1.3 * fringe(&pr.by_view[VIEW_BINS - 1]),
            "{:?}",
            pr.by_view
        );
        println!("yarn halo {:?} from {} R", pr.yarn_halo, pr.yarn_halo_start);
        // The halo starts within R (at least E/4: the rim), and at level 0 the whole-yarn
        // ribbons cover everything within R; past it the halo thins out.
        assert!(pr.yarn_halo_start < 1.0 && pr.yarn_halo_start > 0.5);
        let yarn_halo = &pr.yarn_halo[0];
        let b = first_bin_past_r(&pr);
        assert!(
            yarn_halo[..b.saturating_sub(1)].iter().all(|&a| a == 0.0),
            "{yarn_halo:?}"
        );
        assert!(
            yarn_halo[b] > 0.0 && yarn_halo[b] < 0.5,
            "{:?}",
            pr.yarn_halo
        );
        assert!(
            yarn_halo[HALO_BINS - 1] < yarn_halo[b],
            "{:?}",
            pr.yarn_halo
        );
        // Thinner fibers cover less, everywhere and in total.
        let thin = PlyCoverage::new(&cloth(0.0003));
        let total = |p: &PlyCoverage| p.ply.iter().sum::<f32>();
        assert!(
            total(&thin) < 0.8 * total(&pr),
            "{:?} vs {:?}",
            thin.ply,
            pr.ply
        );
        for (a, b) in thin.ply.iter().zip(&pr.ply) {
            assert!(a <= b, "{:?} vs {:?}", thin.ply, pr.ply);
        }
    }

    #[test]
    fn the_halo_is_drawn_out_to_where_it_holds_its_share_and_no_further() {
        let pr = PlyCoverage::new(&cloth(0.0012));
        println!("reach: {} E past the yarn", pr.yarn_halo_reach);
        {
            let (profile, reach) = (&pr.yarn_halo[0], pr.yarn_halo_reach);
            // Zero past the bins kept, and the reach ends at the center of the first left out.
            let bins = profile.iter().rposition(|v| *v > 0.0).unwrap() + 1;
            let expect = ((bins as f32 + 0.5) / HALO_BINS as f32).min(1.0) * (HALO_SPAN - 1.0);
            assert!(
                (reach - expect).abs() < 1e-6,
                "{reach} {expect} {profile:?}"
            );
            assert!(reach > 0.0 && reach < HALO_SPAN - 1.0, "{reach}");
        }
        for level in &pr.yarn_halo {
            assert!(level[HALO_BINS - 1] == 0.0, "{level:?}");
        }
        // A light tail is left out; a heavy one is kept to the span's end.
        let mut p = [0.0f32; HALO_BINS];
        p[0] = 1.0;
        p[HALO_BINS - 1] = 0.01;
        assert_eq!(halo_reach(&p).0, 1);
        p[HALO_BINS - 1] = 0.2;
        assert_eq!(halo_reach(&p), (HALO_BINS, HALO_SPAN - 1.0));
        assert_eq!(halo_reach(&[0.0; HALO_BINS]), (0, 0.0));
    }

    /// A pixel shows a fiber where one of its eight multisamples lies on it: a single covered
    /// cell is seen by the eight pixels three cells wide around it whose samples reach it, not
    /// by the one centered on it (no sample at a pixel's center).
    #[test]
    fn a_pixel_shows_what_its_eight_samples_see() {
        let cells = 9;
        let (c0, z0) = (4usize, 10usize);
        let mut seen = Vec::new();
        windows_shown(
            |z, h| ((z, h) == (z0, c0), false),
            cells,
            (3, 3, sample_pattern(8)),
            |z, c, a, b| {
                assert!(!b);
                if a {
                    seen.push((z, c));
                }
            },
        );
        seen.sort();
        assert_eq!(seen.len(), 8, "{seen:?}");
        assert!(!seen.contains(&(z0, c0)), "{seen:?}");
        for &(z, c) in &seen {
            assert!(z.abs_diff(z0) <= 1 && c.abs_diff(c0) <= 1, "{seen:?}");
        }
        // One cell wide, every sample lies in the center cell.
        let mut count = 0;
        windows_shown(
            |z, h| ((z, h) == (z0, c0), false),
            cells,
            (1, 1, sample_pattern(8)),
            |_, _, a, _| count += usize::from(a),
        );
        assert_eq!(count, 1);
    }

    /// The halo's and the cores' pixels show their fibers more often than the fibers cover
    /// them, and a wider pixel more often than a narrower one; the cores stand for all of a
    /// ply's fibers with none drawn and for less as the outer ones are drawn.
    #[test]
    fn fibers_touch_more_pixels_than_they_cover_and_the_cores_what_is_left() {
        let pr = PlyCoverage::new(&cloth(0.0012));
        let touch = pr.touch(8);
        let shown = |rate: f32| 1.0 - (-rate).exp();
        // Past R (within it the cores show some pixels whole, which the touch rates leave
        // out and the covered fraction does not).
        let past = first_bin_past_r(&pr);
        for (level, (rates, alpha)) in touch.halo.iter().zip(&pr.yarn_halo).enumerate() {
            for (b, (r, &a)) in rates.iter().zip(alpha).enumerate().skip(past) {
                if a > 0.02 {
                    // A pixel two fibers wide (scale 2).
                    assert!(shown(r[2]) > a, "level {level} bin {b}: {r:?} {a}");
                }
                // Up to pixels four fibers wide (wider ones reach past R, into the yarn).
                for w in r[..4].windows(2) {
                    assert!(w[1] >= 0.95 * w[0], "level {level} bin {b}: {r:?}");
                }
            }
        }
        for (b, (r, &c)) in touch.ply[0].iter().zip(&pr.ply).enumerate() {
            if c > 0.02 && c < 0.9 {
                assert!(shown(r[2]) > c, "bin {b}: {r:?} {c}");
            }
        }
        assert!(
            pr.ply_undrawn[0].iter().all(|&q| (q - 1.0).abs() < 1e-6),
            "{:?}",
            pr.ply_undrawn[0]
        );
        let mass = |l: usize| -> f32 {
            pr.ply_undrawn[l]
                .iter()
                .zip(&pr.ply)
                .map(|(q, c)| q * c)
                .sum()
        };
        println!(
            "undrawn cover by level: {:?}",
            (0..HALO_LEVELS).map(mass).collect::<Vec<_>>()
        );
        assert!(pr
            .ply_undrawn
            .iter()
            .flatten()
            .all(|&q| (0.0..=1.0).contains(&q)));
        // cotton1 draws 20 of its 75 fibers a ply at most: the other 55 cover most of what
        // the drawn ones leave.
        for l in 1..HALO_LEVELS {
            assert!(mass(l) <= mass(l - 1) * 1.01, "level {l}");
        }
        assert!(mass(HALO_LEVELS - 1) < 0.95 * mass(0));
    }

    /// A fiber's slope across the view is its own within a migration period: where a hair's
    /// period ends it jumps back to its trough (the polylines are cut there), and a step
    /// across that jump made a slope of about 40 and a cut some 18 px wide (FIDELITY.md,
    /// fourteenth pass).
    #[test]
    fn a_hair_jumping_back_to_its_trough_has_no_slope_there() {
        let pts: Vec<[f32; 3]> = (0..4).map(|i| [i as f32 * 0.3, 0.0, 0.0]).collect();
        let c = Cloth::new(
            &[(false, &pts[..])],
            preset("rayon1").unwrap(),
            &ClothOptions::default(),
        )
        .unwrap();
        let t = &c.table;
        let h = slope_step(&c);
        let (mut jumps, mut steepest) = (0, 0.0f32);
        for k in 0..4000 {
            let z = k as f32 * 2e-4;
            for ply in 0..t.ply_count {
                for j in 0..t.fibers_per_ply {
                    let (f, row) = t.fiber(ply, j);
                    let (q, ahead) = (
                        fiber_point_in_yarn(&c.consts, f, row, z),
                        fiber_point_in_yarn(&c.consts, f, row, z + h),
                    );
                    if q.period != ahead.period
                        && (ahead.p.x - q.p.x).abs() > 0.2 * c.params.ellipse_long
                    {
                        jumps += 1;
                    }
                    steepest = steepest.max(slope_x(&c.consts, f, row, z, h).abs());
                }
            }
        }
        assert!(jumps > 0, "the sweep crosses hairs' ends");
        assert!(steepest < 3.0, "steepest slope {steepest}");
    }

    /// Past a yarn's radius the halo of the fibers not drawn is less than every fiber's
    /// (level 0) once the outer fibers are drawn: what the inner fibers' flyaways add where
    /// the drawn ones and the cores leave the pixel uncovered (a share of what is left, so not
    /// falling level by level).
    #[test]
    fn the_yarn_halo_falls_as_the_outer_fibers_are_drawn() {
        let pr = PlyCoverage::new(&cloth(0.0012));
        let past = first_bin_past_r(&pr);
        let mass = |l: &[f32; HALO_BINS]| l[past..].iter().sum::<f32>();
        let yarn: Vec<f32> = pr.yarn_halo.iter().map(mass).collect();
        println!("halo mass by level: {yarn:?}");
        assert!(yarn[0] > 0.0);
        for m in &yarn[1..] {
            assert!(*m < 0.8 * yarn[0], "{yarn:?}");
        }
        assert!(pr
            .yarn_halo
            .iter()
            .flatten()
            .all(|&a| (0.0..=1.0).contains(&a)));
        assert!(yarn[HALO_LEVELS - 1] < yarn[0], "{yarn:?}");
    }

    #[test]
    fn the_fibers_seen_of_a_yarn_turn_with_its_twists() {
        let pr = PlyCoverage::new(&cloth(0.0012));
        let (y, p) = (pr.yarn_visible_tilt, pr.ply_visible_tilt);
        println!("yarn {y:?} ply {p:?}");
        // cotton1's plies turn every 3.4 yarn diameters: the fibers on a yarn's front lean
        // one way, by several degrees, and spread over more.
        assert!(y.mean[0].abs() > 3f32.to_radians(), "{y:?}");
        for s in [y, p] {
            assert!(
                s.cov[0].sqrt() > 2f32.to_radians() && s.cov[2].sqrt() > 2f32.to_radians(),
                "{s:?}"
            );
            assert!(
                s.cov[1].abs() <= (s.cov[0] * s.cov[2]).sqrt() + 1e-6,
                "{s:?}"
            );
            assert!(s.mean.iter().all(|m| m.abs() < 0.6), "{s:?}");
        }
        // Untwisted (pitches far past the yarn's length), the fibers run along the axis.
        let mut straight = cloth(0.0012);
        straight.consts.ply_pitch = 1e6;
        straight.consts.fiber_pitch = 1e6;
        let st = PlyCoverage::new(&straight);
        for s in [st.yarn_visible_tilt, st.ply_visible_tilt] {
            assert!(s.mean.iter().chain(&s.cov).all(|m| m.abs() < 1e-3), "{s:?}");
        }
    }
}
