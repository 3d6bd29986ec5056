//! Where, in its ply's cross-section, the fiber lies that a camera sees first of the ply, across
//! the ply's width: the point at which a core that stands for all of its ply's fibers (level of
//! detail, λ < 1) looks the fiber-level ambient table up under an environment (issue 11), so
//! that it self-shadows as the fibers it stands for, not as the inner fibers its texture holds.
//!
//! How it works: the same side-on sweep as [`crate::coverage`]'s profiles (each ply seen down
//! the yarn cross-section's y axis, the camera at +y, at [`Z_SAMPLES`] positions z over the
//! longer of the ply and fiber pitch; every fiber of the ply, flyaways included, evaluated with
//! the yarn model, Zhao et al. 2016 Eq. 2–4, covering `x ± fiber_radius` of a fine grid). Each
//! grid cell keeps the height y of the nearest fiber's center toward the camera; the profile
//! is the mean of y/E (E: the ply's semi-axis, clamped to [−1, 1]: a hair beyond the ply looks
//! the table up at its edge, where the table's own r is clamped too) over the cells and
//! cross-sections where the ply covers, folded about the ply center, in [`PROFILE_BINS`] bins
//! from the center out to E. Together with the lateral position x it gives the front fiber's
//! mean center (x, y) in ply half-widths: `yarn.frag.glsl` places a λ < 1 core fragment there.
//! Deterministic: a fixed z grid, no randomness.

use crate::coverage::{PROFILE_BINS, Z_SAMPLES};
use fibra_model::cloth::Cloth;
use fibra_model::yarn::{fiber_point_in_yarn, ply_center_in_yarn};

/// Fine cells per profile bin (each side of the center), as coverage.rs.
const CELLS_PER_BIN: usize = 32;

/// The mean height toward the camera of the front fiber's center, over the ply's semi-axis E,
/// at (i + 0.5)/PROFILE_BINS · E from the ply's center (0 where the ply never covers).
pub fn ply_visible_depth(cloth: &Cloth) -> [f32; PROFILE_BINS] {
    let t = &cloth.table;
    let c = &cloth.consts;
    let p = &cloth.params;
    let r = p.fiber_radius;
    let e = p.ellipse_long.max(p.ellipse_short).max(1e-9);
    let half_cells = PROFILE_BINS * CELLS_PER_BIN;
    let cells = 2 * half_cells;
    let cell = e / half_cells as f32;
    let length = c.ply_pitch.abs().max(c.fiber_pitch.abs());
    let length = if length.is_finite() && length > 0.0 {
        length
    } else {
        1.0
    };
    let mut count = vec![0u32; cells];
    let mut depth = vec![0.0f64; cells];
    let mut front = vec![f32::NEG_INFINITY; cells];
    for k in 0..Z_SAMPLES {
        let z = (k as f32 + 0.5) / Z_SAMPLES as f32 * length;
        for ply in 0..t.ply_count {
            front.iter_mut().for_each(|f| *f = f32::NEG_INFINITY);
            let center = ply_center_in_yarn(c, ply, z).truncate();
            for j in 0..t.fibers_per_ply {
                let (f, row) = t.fiber(ply, j);
                let q = fiber_point_in_yarn(c, f, row, z).p.truncate() - center;
                let lo = ((q.x - r) / cell + half_cells as f32).floor().max(0.0) as usize;
                let hi = ((q.x + r) / cell + half_cells as f32)
                    .ceil()
                    .min(cells as f32) as usize;
                for fr in front.iter_mut().take(hi).skip(lo) {
                    *fr = fr.max(q.y);
                }
            }
            for ((n, d), &y) in count.iter_mut().zip(depth.iter_mut()).zip(&front) {
                if y > f32::NEG_INFINITY {
                    *n += 1;
                    *d += f64::from((y / e).clamp(-1.0, 1.0));
                }
            }
        }
    }
    let mut out = [0.0f32; PROFILE_BINS];
    for (b, o) in out.iter_mut().enumerate() {
        let (mut n, mut d) = (0u32, 0.0f64);
        for i in 0..CELLS_PER_BIN {
            for k in [
                half_cells + b * CELLS_PER_BIN + i,
                half_cells - 1 - b * CELLS_PER_BIN - i,
            ] {
                n += count[k];
                d += depth[k];
            }
        }
        if n > 0 {
            *o = (d / f64::from(n)) as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_model::cloth::ClothOptions;
    use fibra_model::presets::preset;

    fn cloth() -> Cloth {
        let pts: Vec<[f32; 3]> = (0..4).map(|i| [i as f32 * 0.3, 0.0, 0.0]).collect();
        Cloth::new(
            &[(false, &pts[..])],
            preset("cotton1").unwrap(),
            &ClothOptions::default(),
        )
        .unwrap()
    }

    #[test]
    fn the_front_fiber_lies_toward_the_camera_and_nears_the_axis_at_the_edge() {
        let d = ply_visible_depth(&cloth());
        // At the center the first fiber seen is on the ply's near side (y > 0), well out from
        // the center; toward the edge the near side comes down to the axis.
        assert!(d[0] > 0.3, "{d:?}");
        assert!(d[0] < 1.0, "{d:?}");
        assert!(d[PROFILE_BINS - 2] < d[0] - 0.2, "{d:?}");
        for v in d {
            assert!((-1.0..=1.0).contains(&v), "{d:?}");
        }
    }
}
