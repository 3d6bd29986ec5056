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
/// Bins of the halo profile, from a yarn's radius R out to R + ([`HALO_SPAN`] − 1)·E: the
/// hairs and loops that stand out of the yarn (a row of the shaders' `halo_profiles`).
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
/// Cross-sections averaged.
pub const Z_SAMPLES: usize = 384;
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
    /// fibers are, outermost first): level 0 is the halo a whole-yarn ribbon draws, the others
    /// what the halo pass draws past cores at λ < 1 (cotton1's keeps 0.87 of level 0 with a
    /// quarter of the real fibers drawn, 0.63 with all: the inner fibers' flyaways). Issue 8:
    /// without it the swatch's distant views covered 3 % fewer pixels than the exact fibers.
    pub yarn_halo: [[f32; HALO_BINS]; HALO_LEVELS],
    /// How far past a whole yarn's radius the halo is drawn, in E ([`halo_reach`]);
    /// `yarn_halo` is zero beyond it.
    pub yarn_halo_reach: f32,
}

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
            by_view,
            visible_ao: ply_visible_ao,
            visible_depth: ply_visible_depth,
            tilt: ply_visible_tilt,
        } = profile(cloth, span);
        let (yarn_visible_ao, yarn_visible_tilt, yarn_visible_depth, mut yarn_halo) =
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
    for k in 0..Z_SAMPLES {
        let z = (k as f32 + 0.5) / Z_SAMPLES as f32 * length;
        for ply in 0..t.ply_count {
            front
                .iter_mut()
                .for_each(|f| *f = (f32::NEG_INFINITY, 0.0, [0.0; 3]));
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
                let lo = ((q.x - r) / cell + half_cells as f32).floor().max(0.0) as usize;
                let hi = ((q.x + r) / cell + half_cells as f32)
                    .ceil()
                    .min(cells as f32) as usize;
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
    let mut out = Profiles {
        coverage: [0.0; PROFILE_BINS],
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
    out
}

/// The z step of a fiber's slope dp/dz, as yarn_eval.glsl's.
fn slope_step(cloth: &Cloth) -> f32 {
    1e-3 * cloth.consts.fiber_pitch.abs().max(1e-6)
}

/// Mean smoothstep(r) of the nearest fiber (seen from +y) over the cells a yarn covers, the
/// spread of those fibers' tilts, their mean height across the yarn, and the covered
/// fraction beyond the yarn's radius.
fn visible_yarn(
    cloth: &Cloth,
) -> (
    f32,
    TiltSpread,
    [f32; PROFILE_BINS],
    [[f32; HALO_BINS]; HALO_LEVELS],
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
    // cross-section the highest fiber index of any ply covering it (−1: none), and per cell
    // how many cross-sections a fiber not drawn covered at each level.
    let real = crate::yarn_block::max_real_fibers_per_ply(t.ply_count, t.fibers_per_ply);
    let drawn: [i64; HALO_LEVELS] =
        std::array::from_fn(|l| i64::from((l as u32 * real) / (HALO_LEVELS as u32 - 1)));
    let mut last = vec![-1i64; cells];
    let mut undrawn = vec![[0u32; HALO_LEVELS]; cells];
    for k in 0..Z_SAMPLES {
        let z = (k as f32 + 0.5) / Z_SAMPLES as f32 * length;
        front
            .iter_mut()
            .for_each(|f| *f = (f32::NEG_INFINITY, 0.0, [0.0; 3]));
        last.iter_mut().for_each(|l| *l = -1);
        for ply in 0..t.ply_count {
            let center = ply_center_in_yarn(c, ply, z).truncate();
            for j in 0..t.fibers_per_ply {
                let (f, row) = t.fiber(ply, j);
                let q = fiber_point_in_yarn(c, f, row, z).p.truncate();
                let radial = ((q - center).length() / e).min(1.0);
                let lo = ((q.x - r) / cell + cells as f32 / 2.0).floor().max(0.0) as usize;
                let hi = ((q.x + r) / cell + cells as f32 / 2.0)
                    .ceil()
                    .min(cells as f32) as usize;
                for l in last.iter_mut().take(hi).skip(lo) {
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
        for (&l, u) in last.iter().zip(undrawn.iter_mut()) {
            for (u, &n) in u.iter_mut().zip(&drawn) {
                *u += u32::from(l >= n);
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
    let radius = p.yarn_radius().max(1e-9);
    let step = (HALO_SPAN - 1.0) * e / HALO_BINS as f32;
    let edges: [f32; HALO_BINS + 1] = std::array::from_fn(|b| radius + b as f32 * step);
    let mut bins = [(0.0f64, 0u64); PROFILE_BINS];
    let mut halo_bins = [([0u64; HALO_LEVELS], 0u64); HALO_BINS];
    for (k, (&(s, c), u)) in depth.iter().zip(&undrawn).enumerate() {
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
            bin.1 += 1;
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
        halo_bins.map(|(total, n)| {
            if n == 0 {
                0.0
            } else {
                (total[level] as f64 / n as f64 / Z_SAMPLES as f64) as f32
            }
        })
    });
    (ao, tilt_spread(&tangents), yarn_depth, halo)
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
        println!("yarn halo {:?}", pr.yarn_halo);
        let yarn_halo = &pr.yarn_halo[0];
        assert!(
            yarn_halo[0] > 0.0 && yarn_halo[0] < 0.5,
            "{:?}",
            pr.yarn_halo
        );
        assert!(
            yarn_halo[HALO_BINS - 1] < yarn_halo[0],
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

    /// Past a yarn's radius the halo of the fibers not drawn falls as the outer fibers are
    /// drawn, bin by bin, to what the inner fibers' flyaways leave; level 0 is every fiber's.
    #[test]
    fn the_yarn_halo_falls_as_the_outer_fibers_are_drawn() {
        let pr = PlyCoverage::new(&cloth(0.0012));
        let mass = |l: &[f32; HALO_BINS]| l.iter().sum::<f32>();
        let yarn: Vec<f32> = pr.yarn_halo.iter().map(mass).collect();
        println!("halo mass by level: {yarn:?}");
        assert!(yarn[0] > 0.0);
        for w in yarn.windows(2) {
            assert!(w[1] <= w[0], "{yarn:?}");
        }
        for l in 1..HALO_LEVELS {
            for (a, b) in pr.yarn_halo[l].iter().zip(&pr.yarn_halo[0]) {
                assert!(a <= b, "level {l}: {:?}", pr.yarn_halo);
            }
        }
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
