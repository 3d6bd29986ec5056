#![allow(clippy::unwrap_used)]
//! The knitter on the built-in surfaces and the shared T-shirt: how close yarns come, whether
//! the gauge holds, whether the yarns cover the surface and stay on it, that the embedding
//! reproduces the knit, that every pattern knits, and that the output is deterministic.
//! Figures are printed (`--nocapture`) and the bounds asserted are the ones stated in the
//! crate's docs and the closing note.

use fibra_knit::checks::{
    centroid_distances, contact_distances, gauge, surface_distances, Quantiles,
};
use fibra_knit::pattern::{Pattern, BUILT_IN};
use fibra_knit::surfaces::BuiltIn;
use fibra_knit::{knit, knit_with_spaces, Knit, KnitOptions, PanelSpace};
use fibra_model::mesh::TriMesh;

fn opts(pattern: &str) -> KnitOptions {
    let mut o = KnitOptions::from_gauge(22.0, 30.0, 1.0).unwrap();
    o.pattern = Pattern::built_in(pattern).unwrap();
    o
}

fn within(v: &[f64], want: f64, tol: f64) -> f64 {
    v.iter().filter(|&&x| (x / want - 1.0).abs() <= tol).count() as f64 / v.len() as f64
}

struct Figures {
    contact: Quantiles,
    surface: Quantiles,
    gauge_w: f64,
    gauge_h: f64,
    gauge_n: usize,
    centroid_max_stitches: f64,
}

fn measure(name: &str, mesh: &TriMesh, knit: &Knit, spaces: &[PanelSpace]) -> Figures {
    let o = &knit.options;
    let (ws, hs) = gauge(mesh, knit, spaces, 0.10);
    let cov = centroid_distances(mesh, knit, spaces);
    let f = Figures {
        contact: contact_distances(knit),
        surface: surface_distances(mesh, knit),
        gauge_w: within(&ws, o.stitch_width, 0.10),
        gauge_h: within(&hs, o.row_height, 0.10),
        gauge_n: ws.len(),
        centroid_max_stitches: cov.iter().copied().fold(0.0, f64::max) / o.stitch_width,
    };
    println!(
        "{name}: {} panels, {} yarns, {} stitches, {} control points\n  closest other yarn (r): {}\n  distance to the mesh (r): {}\n  gauge within 10 % (stretch < 10 %, {} stitches): width {:.1} %, height {:.1} %\n  farthest triangle centroid: {:.2} stitches",
        knit.panels.len(),
        knit.yarns.len(),
        knit.stitches,
        knit.control_points(),
        f.contact,
        f.surface,
        f.gauge_n,
        100.0 * f.gauge_w,
        100.0 * f.gauge_h,
        f.centroid_max_stitches
    );
    f
}

#[test]
fn plane_and_sleeve_are_clean() {
    for s in [BuiltIn::Plane, BuiltIn::Cylinder] {
        let mesh = s.mesh(48);
        let (k, spaces) = knit_with_spaces(&mesh, &opts("stockinette")).unwrap();
        let f = measure(s.name(), &mesh, &k, &spaces);
        assert!(f.contact.min >= 1.6, "{}: {}", s.name(), f.contact);
        assert!(f.surface.max <= 3.0, "{}: {}", s.name(), f.surface);
        assert!(f.gauge_n > 1000 && f.gauge_w >= 0.9 && f.gauge_h >= 0.9);
        assert!(f.centroid_max_stitches <= 1.0);
    }
    // The sleeve's own seam (its UV cut): both sides' loops within about a stitch of it.
    let mesh = BuiltIn::Cylinder.mesh(48);
    let k = knit(&mesh, &opts("stockinette")).unwrap();
    let gaps = fibra_knit::checks::seam_gaps(&mesh, &k);
    println!("sleeve seam gaps (stitches): {gaps}");
    assert!(gaps.count > 50 && gaps.max <= 1.5, "{gaps}");
}

#[test]
fn degenerate_triangles_are_skipped_with_a_count() {
    let mut mesh = BuiltIn::Plane.mesh(8);
    // Two UV triangles collapsed to a line, one triangle collapsed in space.
    let n = mesh.uvs.len() as u32;
    mesh.uvs.extend([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]);
    mesh.uv_tris[0] = [n, n + 1, n + 2];
    mesh.uv_tris[1] = [n, n + 1, n + 2];
    mesh.positions.push(mesh.positions[0]);
    let p = mesh.positions.len() as u32 - 1;
    mesh.tris[5] = [0, 0, p];
    let k = knit(&mesh, &opts("stockinette")).unwrap();
    assert!(
        k.warnings
            .iter()
            .any(|w| w.contains("skipped 3 degenerate triangles")),
        "{:?}",
        k.warnings
    );
}

#[test]
fn doubly_curved_surfaces() {
    // The torus at a resolution a modeller would give it (its tube in 32 segments).
    let torus = BuiltIn::Torus.mesh(96);
    let (k, spaces) = knit_with_spaces(&torus, &opts("stockinette")).unwrap();
    let f = measure("torus", &torus, &k, &spaces);
    assert!(
        f.contact.p01 >= 1.6 && f.contact.min >= 1.5,
        "{}",
        f.contact
    );
    assert!(f.surface.max <= 3.0, "{}", f.surface);
    // Rows run around the ring, whose length differs by ±1/3 between the inside and the
    // outside: with no increases or decreases, one stitch count per row cannot keep the
    // width everywhere (the goal of 90 % is not reached here: 70 % measured).
    assert!(f.gauge_n > 1000 && f.gauge_w >= 0.65 && f.gauge_h >= 0.9);
    assert!(f.centroid_max_stitches <= 1.0);
    // The sphere's latitude-longitude unwrap stretches everywhere (cos latitude), so no
    // stitch qualifies for the gauge check; its map spreads the distortion, and rows come
    // closer where the least-squares map compresses them.
    let sphere = BuiltIn::Sphere.mesh(64);
    let (k, spaces) = knit_with_spaces(&sphere, &opts("stockinette")).unwrap();
    let f = measure("sphere", &sphere, &k, &spaces);
    assert!(f.contact.p01 >= 1.4, "{}", f.contact);
    assert!(f.surface.max <= 3.0, "{}", f.surface);
    assert!(f.centroid_max_stitches <= 1.0);
}

#[test]
fn every_pattern_knits() {
    let mesh = BuiltIn::Plane.mesh(16);
    // A coarser gauge (11 x 15 per 10 cm): the same loops, a quarter of the stitches.
    let coarse = |p: &str| {
        let mut o = KnitOptions::from_gauge(11.0, 15.0, 1.0).unwrap();
        o.pattern = Pattern::built_in(p).unwrap();
        o
    };
    for p in BUILT_IN {
        let k = knit(&mesh, &coarse(p)).unwrap();
        let placed = contact_distances(&k);
        let mut o = coarse(p);
        o.relax = true;
        let k = knit(&mesh, &o).unwrap();
        let relaxed = contact_distances(&k);
        let r = k.relax.unwrap();
        println!(
            "{p}: closest other yarn (r), placed: {placed}\n  relaxed ({} points moved, {} iterations): {relaxed}",
            r.moved, r.iterations
        );
        // Knit/purl columns (rib) stay near the plain knit; purl rows over knit rows (garter,
        // seed) come closer: the placement's known weakness, bounded here so it cannot grow,
        // and the relaxation must improve on it.
        let (floor_placed, floor_relaxed) = match p {
            "stockinette" | "reverse" => (2.0, 2.0),
            "rib1x1" => (1.4, 1.65),
            "rib2x2" => (1.65, 1.65),
            "garter" => (1.4, 1.5),
            _ => (1.15, 1.1),
        };
        assert!(placed.min >= floor_placed, "{p}: {placed}");
        assert!(relaxed.min >= floor_relaxed, "{p}: {relaxed}");
        // Where the placement leaves contacts the relaxation can reach (garter, 1x1 rib), it
        // must improve on them (seed's are crossings it cannot undo: it stays near 1.1-1.2).
        if matches!(p, "garter" | "rib1x1") {
            assert!(
                relaxed.min > placed.min + 0.05,
                "{p}: {placed} -> {relaxed}"
            );
        }
    }
}

#[test]
fn the_embedding_reproduces_the_knit_and_follows_a_deformation() {
    let mesh = BuiltIn::Cylinder.mesh(32);
    let k = knit(&mesh, &opts("rib2x2")).unwrap();
    // On the rest mesh: exactly the control points.
    let again = k.place_on(&mesh);
    for (y, pts) in k.yarns.iter().zip(&again) {
        assert_eq!(&y.points, pts);
    }
    // A rigid motion of the mesh moves every control point rigidly.
    let (rot, shift) = (
        glam::Quat::from_rotation_z(0.7),
        glam::Vec3::new(0.3, -0.2, 1.0),
    );
    let mut moved = mesh.clone();
    for p in &mut moved.positions {
        *p = (rot * glam::Vec3::from(*p) + shift).to_array();
    }
    let placed = k.place_on(&moved);
    let mut worst = 0.0f32;
    for (y, pts) in k.yarns.iter().zip(&placed) {
        for (a, b) in y.points.iter().zip(pts) {
            let want = rot * glam::Vec3::from(*a) + shift;
            worst = worst.max(want.distance(glam::Vec3::from(*b)));
        }
    }
    assert!(
        worst < 1e-3 * k.yarn_radius as f32,
        "rigid motion error {worst}"
    );
    // A stretch along the sleeve carries the yarns with it (each point's height scales).
    let mut long = mesh.clone();
    for p in &mut long.positions {
        p[1] *= 1.5;
    }
    let placed = k.place_on(&long);
    let (y0, p0) = (&k.yarns[10].points, &placed[10]);
    let ratio = p0[5][1] / y0[5][1];
    assert!((ratio - 1.5).abs() < 0.02, "stretch ratio {ratio}");
}

#[test]
fn deterministic_whatever_the_threads() {
    let mesh = BuiltIn::Torus.mesh(48);
    let a = knit(&mesh, &opts("seed")).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| knit(&mesh, &opts("seed")).unwrap());
    assert_eq!(a.yarns, b.yarns);
}

#[test]
fn the_shirt() {
    let Some(path) = fibra_testdata::data_file("meshes/shirt.obj") else {
        return;
    };
    let mesh = fibra_io::mesh::read_mesh(&path).unwrap();
    let (k, spaces) = knit_with_spaces(&mesh, &opts("stockinette")).unwrap();
    let f = measure("shirt", &mesh, &k, &spaces);
    assert!(f.gauge_n > 10_000 && f.gauge_w >= 0.9 && f.gauge_h >= 0.9);
    assert!(f.centroid_max_stitches <= 1.0);
    assert!(f.contact.p01 >= 1.6, "{}", f.contact);
    assert!(f.surface.max <= 3.0, "{}", f.surface);
    // Rows horizontal on every panel, numbered by height: the same figures hold.
    let mut o = opts("stockinette");
    o.course_up = Some(1);
    let (k, spaces) = knit_with_spaces(&mesh, &o).unwrap();
    let f = measure("shirt --course-up", &mesh, &k, &spaces);
    assert!(f.gauge_n > 10_000 && f.gauge_w >= 0.9 && f.gauge_h >= 0.9);
    assert!(f.centroid_max_stitches <= 1.0);
    assert!(f.contact.p01 >= 1.6, "{}", f.contact);
    assert!(f.surface.max <= 3.0, "{}", f.surface);
    let gaps = fibra_knit::checks::seam_gaps(&mesh, &k);
    println!("  seam gaps (stitches, the farther side): {gaps}");
    assert!(gaps.count > 100 && gaps.median <= 1.0, "{gaps}");
}
