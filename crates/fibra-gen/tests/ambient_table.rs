//! The ambient table against a brute-force integration over the exact fibers of a straight
//! yarn: every ray tested against every fiber capsule, from its own independent samples.

use fibra_gen::ambient_table::{
    compute_ambient_table, sample_cell, AmbientTableOptions, SplitMix64, YarnGeometry,
};
use fibra_model::presets::preset;
use fibra_model::yarn::FiberTable;
use glam::Vec3;

const SEED: u64 = 1;

#[test]
fn grid_traversal_and_brute_force_agree_ray_for_ray() {
    let p = preset("cotton2").unwrap();
    let t = FiberTable::new(&p, SEED);
    let g = YarnGeometry::new(&p, &t, 12);
    let mut rng = SplitMix64::new(7);
    let mut blocked = 0;
    for _ in 0..3000 {
        let r = rng.next_f32().sqrt() * g.yarn_radius;
        let a = std::f32::consts::TAU * rng.next_f32();
        let o = Vec3::new(
            r * a.cos(),
            r * a.sin(),
            g.length * (0.3 + 0.4 * rng.next_f32()),
        );
        let d = Vec3::new(
            rng.next_f32() - 0.5,
            rng.next_f32() - 0.5,
            rng.next_f32() - 0.5,
        )
        .normalize();
        let fast = g.escapes(o, d);
        assert_eq!(fast, g.escapes_brute_force(o, d), "{o} {d}");
        blocked += !fast as u32;
    }
    // Neither all open nor all blocked: the comparison means something.
    assert!((600..2400).contains(&blocked), "{blocked} of 3000 blocked");
}

/// Cells of the table against brute force. The table's cell value is the escaped fraction of
/// M rays; the brute force's of N other rays over the same cell domain. Both estimate the same
/// probability p, so their difference has standard deviation σ = √(p(1 − p)(1/M + 1/N)); the
/// tolerance is 4σ (a false failure about once in 16,000 cells) plus 1/M for p near 0 or 1.
#[test]
fn table_cells_match_brute_force_integration() {
    for name in ["cotton2", "polyester1"] {
        let p = preset(name).unwrap();
        let t = FiberTable::new(&p, SEED);
        let opts = AmbientTableOptions {
            radial_bins: 4,
            azimuth_bins: 8,
            polar_bins: 4,
            rays_per_cell: 512,
            length_radii: 24,
        };
        let table = compute_ambient_table(&p, &t, SEED, &opts);
        let g = YarnGeometry::new(&p, &t, opts.length_radii);
        let mut rng = SplitMix64::new(0xB0B);
        let n_brute = 768;
        // A few directions (outward, inward, sideways; across and along the yarn) at the
        // inner and outer radii.
        let mut values = Vec::new();
        for (ir, ia, ip) in [
            (0, 4, 1),
            (3, 4, 2),
            (3, 0, 2),
            (1, 2, 1),
            (2, 6, 3),
            (3, 4, 0),
        ] {
            let cell = table.cell(ir, ia, ip);
            let escaped = (0..n_brute)
                .filter(|_| {
                    let (o, d) = sample_cell(&g, &cell, &mut rng);
                    g.escapes_brute_force(o, d)
                })
                .count();
            let brute = escaped as f32 / n_brute as f32;
            let v = table.visibility[table.index(ir, ia, ip)];
            let m = opts.rays_per_cell as f32;
            let pm = 0.5 * (v + brute);
            let sigma = (pm * (1.0 - pm) * (1.0 / m + 1.0 / n_brute as f32)).sqrt();
            let tol = 4.0 * sigma + 1.0 / m;
            assert!(
                (v - brute).abs() <= tol,
                "{name} cell ({ir}, {ia}, {ip}): table {v}, brute force {brute}, tolerance {tol}"
            );
            values.push(v);
        }
        // Outer points looking outward see more than inner points looking inward.
        let out = table.visibility[table.index(3, 4, 2)];
        let inward = table.visibility[table.index(3, 0, 2)];
        assert!(out > inward + 0.3, "{name}: outward {out}, inward {inward}");
        assert!(
            values.iter().any(|v| *v < 0.5) && values.iter().any(|v| *v > 0.7),
            "{values:?}"
        );
        // The cosine-weighted visibility lies within V's range and is highest outward.
        let a_out = table.cosine_visibility[table.index(3, 4, 2)];
        let a_in = table.cosine_visibility[table.index(0, 4, 2)];
        assert!(a_out > a_in, "{a_out} {a_in}");
    }
}

#[test]
fn the_table_is_deterministic_and_cached() {
    let p = preset("silk1").unwrap();
    let t = FiberTable::new(&p, SEED);
    let opts = AmbientTableOptions {
        rays_per_cell: 16,
        ..Default::default()
    };
    let a = compute_ambient_table(&p, &t, SEED, &opts);
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| compute_ambient_table(&p, &t, SEED, &opts));
    assert_eq!(a, b);
    let c = fibra_gen::cached_ambient_table(&p, SEED, &t, &opts);
    let d = fibra_gen::cached_ambient_table(&p, SEED, &t, &opts);
    assert!(std::sync::Arc::ptr_eq(&c, &d));
    assert_eq!(*c, a);
    assert_eq!(a.rg8().len(), 2 * 8 * 16 * 8);
}
