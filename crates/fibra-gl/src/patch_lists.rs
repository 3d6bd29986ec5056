//! Which patches each camera pass may draw, found on the CPU before the frame.
//!
//! # How it works
//!
//! The control stage (`render/yarn.tesc.glsl`) decides per patch what it draws: nothing out of
//! the frustum; in the main pass fibers and cores, or with a halo pass none of a yarn drawn as
//! one ribbon (narrower than `yarn_lod_px`); in the halo pass's first part those whole-yarn
//! ribbons, in its second the strips past cores where the halo has a weight at the patch's
//! farthest point (λ < 1, or a fiber under 2 ω_LoD where some fibers are never real); and the
//! capped fibers' flyaways where a fiber at the patch's nearest point is over ω_LoD wide. A
//! patch that draws nothing still costs its four vertices and its control stage (on llvmpipe
//! about 4 % of the sweater's main pass for each pass over all of its 142,623 patches:
//! BENCHMARKS.md), and every pass went over every patch. [`PatchLists::classify`] makes the
//! same decisions from the same spheres, planes and widths ([`crate::YarnRenderer`]'s
//! `patch_spheres`, the CPU twin of the stage's), and each pass draws only the patches of its
//! list, in the order of the cloth. Float rounding may differ from the GPU's, so a patch
//! within [`MARGIN`] of a threshold goes to both sides and the control stage decides it as
//! before: the lists only leave out patches that draw nothing, and the picture is the same,
//! byte for byte (tested).

use glam::{Vec3, Vec4};

/// Relative margin around each threshold within which a patch is left to the control stage.
pub const MARGIN: f32 = 1e-3;

/// Whether the sphere `c` (center, radius) lies wholly outside one of the frustum `planes`
/// by more than `slack` past its radius: the control stage's frustum test (yarn.tesc.glsl)
/// with `slack` 0.
pub fn outside_frustum(planes: &[Vec4; 6], c: Vec4, slack: f32) -> bool {
    let center = c.truncate();
    planes
        .iter()
        .any(|p| p.truncate().dot(center) + p.w < -(c.w + slack))
}

/// What the lists are made from: the view and the decisions' settings.
#[derive(Clone, Copy, Debug)]
pub struct ListInputs {
    pub planes: [Vec4; 6],
    pub camera_position: Vec3,
    pub pixels_per_unit_at_1: f32,
    pub cull: bool,
    pub lod: bool,
    /// The halo pass is drawn (its parts get lists; the main pass leaves out whole-yarn
    /// ribbons).
    pub halo: bool,
    /// Whether the strips past cores reach anywhere (`yarn_halo_reach > 0`).
    pub strips: bool,
    /// Whether some fibers are never real (the isolines' cap): their flyaways are the strips'
    /// at every λ (`fibers_capped` in yarn_common.glsl).
    pub capped: bool,
    /// The capped fibers' flyaways are drawn (`RenderSettings::capped_flyaways`, `capped`).
    pub capped_flyaways: bool,
    pub yarn_lod_px: f32,
    pub lod_width_px: f32,
    /// The whole yarn's width (world units) and a fiber's.
    pub yarn_width: f32,
    pub fiber_width: f32,
}

/// The patches (indices into the cloth's patch list, ascending) each pass may draw.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PatchLists {
    pub main: Vec<u32>,
    /// The halo pass's whole-yarn ribbons (part 1).
    pub ribbons: Vec<u32>,
    /// The halo pass's strips past cores (part 2).
    pub strips: Vec<u32>,
    /// The main pass's draws of the capped fibers' flyaways.
    pub flyaways: Vec<u32>,
}

impl PatchLists {
    /// The lists for patches bounded by `spheres` (center, radius: the control stage's).
    pub fn classify(spheres: &[Vec4], v: &ListInputs) -> PatchLists {
        let mut lists = PatchLists::default();
        for (i, c) in spheres.iter().enumerate() {
            let (center, radius) = (c.truncate(), c.w);
            // The frustum test of yarn.tesc.glsl, out only where surely out.
            let slack = MARGIN * (radius + v.yarn_width);
            if v.cull && outside_frustum(&v.planes, *c, slack) {
                continue;
            }
            let dist = (center - v.camera_position).length().max(1e-6);
            // Whole-yarn ribbon below yarn_lod_px (w_yarn in yarn.tesc.glsl).
            let w_yarn = v.yarn_width * v.pixels_per_unit_at_1 / dist;
            let maybe_yarn_level = v.lod && w_yarn < v.yarn_lod_px * (1.0 + MARGIN);
            let maybe_cores = !v.lod || w_yarn >= v.yarn_lod_px * (1.0 - MARGIN);
            let i = i as u32;
            // capped_flyaway_weight_at > 0 at the nearest point (yarn.tesc.glsl): a fiber over
            // lod_width_px there, or LOD off.
            let w_fiber_near = v.fiber_width * v.pixels_per_unit_at_1 / (dist - radius).max(1e-6);
            if v.capped_flyaways
                && maybe_cores
                && (!v.lod || w_fiber_near > v.lod_width_px * (1.0 - MARGIN))
            {
                lists.flyaways.push(i);
            }
            if !v.halo {
                lists.main.push(i);
                continue;
            }
            if maybe_cores {
                lists.main.push(i);
            }
            if maybe_yarn_level {
                lists.ribbons.push(i);
            }
            // λ < 1 at the farthest point: a fiber narrower than lod_width_px there (seed §15,
            // lod_lambda in yarn_common.glsl).
            let w_fiber_far = v.fiber_width * v.pixels_per_unit_at_1 / (dist + radius);
            // strip_halo_weight_at > 0 there: λ < 1, or capped fibers narrower than
            // CAPPED_HALO_LOD_WIDTHS ω_LoD.
            let reach = if v.capped {
                crate::coverage::CAPPED_HALO_LOD_WIDTHS
            } else {
                1.0
            };
            if v.strips
                && maybe_cores
                && v.lod
                && w_fiber_far < reach * v.lod_width_px * (1.0 + MARGIN)
            {
                lists.strips.push(i);
            }
        }
        lists
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs() -> ListInputs {
        // A camera at the origin looking down −z, no frustum (cull off).
        ListInputs {
            planes: [Vec4::ZERO; 6],
            camera_position: Vec3::ZERO,
            pixels_per_unit_at_1: 1000.0,
            cull: false,
            lod: true,
            halo: true,
            strips: true,
            capped: false,
            capped_flyaways: false,
            yarn_lod_px: 2.5,
            lod_width_px: 1.0,
            yarn_width: 0.01,
            fiber_width: 0.0005,
        }
    }

    #[test]
    fn near_patches_draw_cores_far_ones_ribbons_and_the_halo_past_cores_between() {
        // Yarn widths 10 px (at 1), 5 px (2), 1 px (10); fibers 0.5, 0.25, 0.05 px.
        let spheres = [1.0, 2.0, 10.0, 0.25].map(|z| Vec4::new(0.0, 0.0, -z, 0.0));
        let l = PatchLists::classify(&spheres, &inputs());
        assert_eq!(l.main, vec![0, 1, 3]);
        assert_eq!(l.ribbons, vec![2]);
        // λ < 1 where a fiber is narrower than a pixel: all but the nearest (2 px fibers).
        assert_eq!(l.strips, vec![0, 1]);
        let no_halo = PatchLists::classify(
            &spheres,
            &ListInputs {
                halo: false,
                ..inputs()
            },
        );
        assert_eq!(no_halo.main, vec![0, 1, 2, 3]);
        assert!(no_halo.ribbons.is_empty() && no_halo.strips.is_empty());
        let no_lod = PatchLists::classify(
            &spheres,
            &ListInputs {
                lod: false,
                ..inputs()
            },
        );
        assert_eq!(no_lod.main, vec![0, 1, 2, 3]);
        assert!(no_lod.ribbons.is_empty() && no_lod.strips.is_empty());
    }

    #[test]
    fn capped_fibers_keep_the_strips_out_to_twice_the_lod_width() {
        // Fibers 0.5, 1.5 and 3 px wide: with every fiber real the strips stop at λ = 1 (one
        // pixel); with some never real (capped) they reach fibers under two pixels.
        let spheres = [1.0, 1.0 / 3.0, 1.0 / 6.0].map(|z| Vec4::new(0.0, 0.0, -z, 0.0));
        assert_eq!(PatchLists::classify(&spheres, &inputs()).strips, vec![0]);
        let capped = ListInputs {
            capped: true,
            ..inputs()
        };
        assert_eq!(PatchLists::classify(&spheres, &capped).strips, vec![0, 1]);
    }

    #[test]
    fn capped_fibers_flyaways_are_drawn_where_a_fiber_is_over_the_lod_width_at_the_nearest_point() {
        // Fibers 0.5, 1.5 and 3 px wide at the centers; the first patch's sphere reaching to
        // 0.4 of its distance (fibers 1.25 px there), then to 0.6 (0.83 px).
        let mut spheres = [1.0, 1.0 / 3.0, 1.0 / 6.0].map(|z| Vec4::new(0.0, 0.0, -z, 0.0));
        spheres[0].w = 0.6;
        let capped = ListInputs {
            capped: true,
            capped_flyaways: true,
            ..inputs()
        };
        assert_eq!(
            PatchLists::classify(&spheres, &capped).flyaways,
            vec![0, 1, 2]
        );
        spheres[0].w = 0.4;
        assert_eq!(PatchLists::classify(&spheres, &capped).flyaways, vec![1, 2]);
        // Every patch with LOD off (full detail everywhere), none when not asked for.
        let no_lod = ListInputs {
            lod: false,
            ..capped
        };
        spheres[0].w = 0.0;
        assert_eq!(
            PatchLists::classify(&spheres, &no_lod).flyaways,
            vec![0, 1, 2]
        );
        let off = ListInputs {
            capped_flyaways: false,
            ..capped
        };
        assert!(PatchLists::classify(&spheres, &off).flyaways.is_empty());
    }

    #[test]
    fn a_patch_at_a_threshold_goes_to_both_sides() {
        // Exactly yarn_lod_px wide: the control stage decides.
        let at = Vec4::new(0.0, 0.0, -4.0, 0.0);
        let l = PatchLists::classify(&[at], &inputs());
        assert_eq!((l.main.len(), l.ribbons.len()), (1, 1));
    }

    #[test]
    fn patches_out_of_the_frustum_are_left_out_unless_culling_is_off() {
        // One plane: inside where z ≤ 0 (dot((0,0,−1), p) ≥ 0).
        let mut planes = [Vec4::new(0.0, 0.0, 0.0, 1.0); 6];
        planes[0] = Vec4::new(0.0, 0.0, -1.0, 0.0);
        let v = ListInputs {
            planes,
            cull: true,
            ..inputs()
        };
        let spheres = [
            Vec4::new(0.0, 0.0, -2.0, 0.1),
            Vec4::new(0.0, 0.0, 2.0, 0.1),
            // Out by less than its radius: kept.
            Vec4::new(0.0, 0.0, 0.05, 0.1),
        ];
        assert_eq!(PatchLists::classify(&spheres, &v).main, vec![0, 2]);
        let all = PatchLists::classify(&spheres, &ListInputs { cull: false, ..v });
        assert_eq!(all.main, vec![0, 1, 2]);
    }
}
