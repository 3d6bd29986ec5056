//! Which of the fibers the isolines' cap leaves to the core have a flyaway in each patch: the
//! CPU twin of `render/yarn.tesc.glsl`'s `flyaway_within`, counted per patch when first drawn.
//!
//! # How it works
//!
//! At most [`crate::yarn_block::MAX_ISOLINES`] isolines a patch hold K cores and the outermost
//! ⌊(64 − K)/K⌋ fibers of each ply (20 of cotton1's 75); the core's texture stands for the
//! others, but holds neither their loops nor their hairs. Those are drawn as real fibers by a
//! program of their own (`FIBRA_CAPPED_FLYAWAYS`), one isoline per capped fiber that has a
//! loop or hair period within the patch's yarn-space z range, 64 a draw. Whether it has depends
//! only on the fiber table and the patch's z range, which stay fixed as the cloth moves (z is
//! the rest pose's, reference §3.6), so each patch is counted once, the first frame that lists
//! it (near enough for the flyaways: at the far views none is, and counting every patch of the
//! alien sweater up front took 0.8 s). A patch with none is left out of the flyaways' list, and
//! the most in any listed patch says how many draws of 64 a frame needs (one for the trellis's
//! cotton1, where the bound ⌈3·55/64⌉ would be three). The range is widened by a thousandth
//! of a migration period either way, so that float rounding can only make the count larger
//! than the GPU's.

use fibra_model::yarn::migration::{migration_period, migration_phase};
use fibra_model::yarn::{FiberTable, PeriodKind, YarnConsts, PERIOD_TABLE_LEN};

/// More migration periods than this within one patch: assumed to hold a flyaway (the shader
/// reads it as a define, yarn.tesc.glsl).
pub const MAX_PERIODS_CHECKED: i32 = 8;

/// Not counted yet.
const UNKNOWN: u16 = u16::MAX;

/// One capped fiber: its migration phase offset, period-table offset, and which of its
/// [`PERIOD_TABLE_LEN`] table entries are loops or hairs.
#[derive(Clone, Copy, Debug)]
struct CappedFiber {
    theta0: f32,
    period_offset: u32,
    flyaways: u128,
}

const _: () = assert!(PERIOD_TABLE_LEN == 128, "one bit per table entry in a u128");

/// The capped fibers of a cloth and the count of those with a flyaway in each patch.
#[derive(Clone, Debug)]
pub struct CappedFlyaways {
    fiber_pitch: f32,
    migration_rate: f32,
    fibers: Vec<CappedFiber>,
    /// The yarn-space z range of each patch, widened by the margin.
    patch_z: Vec<(f32, f32)>,
    counts: Vec<u16>,
}

impl CappedFlyaways {
    /// The fibers past the first `real` of each ply of `table`, for patches whose inner
    /// control points lie at yarn-space z `patch_z`; `None` when no fiber is capped.
    pub fn new(
        c: &YarnConsts,
        table: &FiberTable,
        real: u32,
        patch_z: impl Iterator<Item = (f32, f32)>,
    ) -> Option<CappedFlyaways> {
        let (k, m) = (table.ply_count as usize, table.fibers_per_ply as usize);
        let real = (real as usize).min(m);
        if real == m {
            return None;
        }
        let fibers = (0..k)
            .flat_map(|ply| (real..m).map(move |f| ply * m + f))
            .map(|i| {
                let row = &table.periods[i * PERIOD_TABLE_LEN..(i + 1) * PERIOD_TABLE_LEN];
                let flyaways = row
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| p.kind != PeriodKind::Regular)
                    .fold(0u128, |bits, (j, _)| bits | (1u128 << j));
                let f = &table.fibers[i];
                CappedFiber {
                    theta0: f.theta0,
                    period_offset: f.period_offset,
                    flyaways,
                }
            })
            .collect();
        let margin = 1e-3 * c.fiber_pitch / c.migration_rate.abs().max(1e-6);
        let patch_z: Vec<(f32, f32)> = patch_z
            .map(|(a, b)| (a.min(b) - margin, a.max(b) + margin))
            .collect();
        let counts = vec![UNKNOWN; patch_z.len()];
        Some(CappedFlyaways {
            fiber_pitch: c.fiber_pitch,
            migration_rate: c.migration_rate,
            fibers,
            patch_z,
            counts,
        })
    }

    /// Whether capped fiber `f` has a loop or hair period within z ∈ [lo, hi]. Twin:
    /// `render/yarn.tesc.glsl flyaway_within`.
    fn flyaway_within(&self, f: &CappedFiber, lo: f32, hi: f32) -> bool {
        let a = migration_phase(lo, self.fiber_pitch, self.migration_rate, f.theta0);
        let b = migration_phase(hi, self.fiber_pitch, self.migration_rate, f.theta0);
        let first = migration_period(a.min(b));
        let last = migration_period(a.max(b));
        if last - first > MAX_PERIODS_CHECKED {
            return true;
        }
        // The table entry of period p, as `fibra_model::yarn::fiber::period_entry` finds it.
        let len = PERIOD_TABLE_LEN as i64;
        let entry = |p: i32| (p as i64 + f.period_offset as i64).rem_euclid(len) as u32;
        (first..=last).any(|p| (f.flyaways >> entry(p)) & 1 == 1)
    }

    /// How many capped fibers have a flyaway in patch `i` (counted the first time).
    pub fn count(&mut self, i: usize) -> u16 {
        if self.counts[i] == UNKNOWN {
            let (lo, hi) = self.patch_z[i];
            let n = self
                .fibers
                .iter()
                .filter(|f| self.flyaway_within(f, lo, hi))
                .count();
            self.counts[i] = n.min(UNKNOWN as usize - 1) as u16;
        }
        self.counts[i]
    }

    /// The capped fibers of the cloth: the most any patch can list.
    pub fn fiber_count(&self) -> usize {
        self.fibers.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_model::presets::preset;
    use fibra_model::yarn::fiber::period_entry;

    fn consts_and_table(name: &str) -> (YarnConsts, FiberTable) {
        let p = preset(name).expect("a preset");
        (YarnConsts::new(&p), FiberTable::new(&p, 1))
    }

    #[test]
    fn a_patch_counts_the_capped_fibers_whose_period_there_is_a_loop_or_a_hair() {
        let (c, t) = consts_and_table("rayon3");
        let (k, m, real) = (2, 143, 31);
        // One patch per capped fiber and period 0…39: a fifth of a migration period about its
        // crest, checked against the model's own period table.
        let period_len = c.fiber_pitch / c.migration_rate.abs();
        let mut z = Vec::new();
        let mut expected = Vec::new();
        for ply in 0..k {
            for f in real..m {
                let i = ply * m + f;
                let s = &t.fibers[i];
                let row = &t.periods[i * PERIOD_TABLE_LEN..(i + 1) * PERIOD_TABLE_LEN];
                for p in 0..40 {
                    // The crest of period p (φ = 2πp), a tenth of a period either way.
                    let phase = std::f32::consts::TAU * p as f32;
                    let zc = (phase - s.theta0) / (c.migration_rate * std::f32::consts::TAU)
                        * c.fiber_pitch;
                    z.push((zc - 0.1 * period_len, zc + 0.1 * period_len));
                    expected.push((i, period_entry(row, s, p).kind != PeriodKind::Regular));
                }
            }
        }
        let capped = CappedFlyaways::new(&c, &t, real as u32, z.iter().copied()).unwrap();
        assert_eq!(capped.fiber_count(), k * (m - real));
        let (mut loops, mut regular) = (0, 0);
        for (j, &(i, flyaway)) in expected.iter().enumerate() {
            let f = &capped.fibers[(i / m) * (m - real) + i % m - real];
            let (lo, hi) = capped.patch_z[j];
            assert_eq!(
                capped.flyaway_within(f, lo, hi),
                flyaway,
                "fiber {i}, patch {j}"
            );
            if flyaway {
                loops += 1;
            } else {
                regular += 1;
            }
        }
        assert!(
            loops > 0 && regular > 0,
            "{loops} flyaway periods, {regular} regular"
        );
    }

    #[test]
    fn counts_hold_the_capped_fibers_with_a_flyaway_and_are_kept() {
        let (c, t) = consts_and_table("cotton1");
        let period_len = c.fiber_pitch / c.migration_rate.abs();
        // Patches a tenth of a period long along 20 periods, and one over many periods.
        let mut z: Vec<(f32, f32)> = (0..200)
            .map(|i| {
                (
                    i as f32 * 0.1 * period_len,
                    (i + 1) as f32 * 0.1 * period_len,
                )
            })
            .collect();
        z.push((0.0, 20.0 * period_len));
        let mut capped = CappedFlyaways::new(&c, &t, 20, z.iter().copied()).unwrap();
        let all = 3 * (75 - 20);
        assert_eq!(capped.count(200) as usize, all);
        let short: Vec<u16> = (0..200).map(|i| capped.count(i)).collect();
        assert!(short.iter().all(|&n| (n as usize) < all));
        assert!(short.iter().any(|&n| n > 0) && short.iter().any(|&n| (n as usize) < all / 2));
        // Counted once: the same again.
        assert_eq!((0..200).map(|i| capped.count(i)).collect::<Vec<_>>(), short);
        // With no fiber capped there is nothing to draw.
        assert!(CappedFlyaways::new(&c, &t, 75, z.iter().copied()).is_none());
    }
}
