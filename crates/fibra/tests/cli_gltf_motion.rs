#![allow(clippy::unwrap_used)]
//! A glTF animation drives a knitted garment through the knitting embedding: a morphing plane
//! (morph weights animated) and a bending skinned strip (joints, weights, node animation), both
//! written by the test (`fibra_io::gltf_pose::testfile`), in metres.

mod common;

use common::{assert_one_line_error, run_in, texts};
use fibra_io::gltf_pose::testfile::{bending_strip, morphing_plane};
use std::path::Path;

/// Control-point-level check through `fibra generate`: the fiber vertices of each frame's
/// BCC (one fiber per ply keeps the files small).
fn frames_of(dir: &Path, model: &Path, frames: u32) -> Vec<Vec<[f32; 3]>> {
    let n = frames.to_string();
    let o = run_in(
        dir,
        &[
            "generate",
            model.to_str().unwrap(),
            "--frames",
            &n,
            "--fibers-per-ply",
            "1",
            "-o",
            "f_%04d.bcc",
        ],
    );
    assert!(o.status.success(), "fibra generate: {}", texts(&o).1);
    (0..frames)
        .map(|k| {
            let m = fibra_io::read_model(&dir.join(format!("f_{k:04}.bcc"))).unwrap();
            m.curves.into_iter().flat_map(|c| c.points).collect()
        })
        .collect()
}

fn max_z(points: &[[f32; 3]]) -> f32 {
    points.iter().map(|p| p[2]).fold(f32::MIN, f32::max)
}

#[test]
fn a_bending_skinned_strip_carries_its_knit() {
    let dir = tempfile::tempdir().unwrap();
    // 0.2 m x 0.025 m; the right half turns up by 90° about x = 0.1 m over 1 s.
    let strip = bending_strip(dir.path(), 1, 0.1).unwrap();
    let f = frames_of(dir.path(), &strip, 3);
    assert!(f.iter().all(|p| !p.is_empty()));
    let z: Vec<f32> = f.iter().map(|p| max_z(p)).collect();
    eprintln!("highest fiber vertex per frame: {z:?} m");
    // Frame 0 is flat (the yarn's own thickness, about a millimetre); the knit's end (within
    // a stitch, 4.5 mm at 22 stitches per 10 cm, of the mesh's edge) rises to nearly 0.1 m at
    // t = 1 s, and to sin 45° of that at t = 0.5 s.
    assert!(z[0] < 0.003, "{z:?}");
    assert!(z[2] > 0.1 - 0.0065 && z[2] < 0.102, "{z:?}");
    let half = z[2] * std::f32::consts::FRAC_1_SQRT_2;
    assert!((z[1] - half).abs() < 0.002, "{z:?}");
    // Every fiber vertex lies on the posed strip, within the yarn's thickness: left of the
    // joint flat, right of it on the turned half (z = (x − 0.1) tan θ, θ = 45°, 90°).
    for (k, theta) in [(1, 45f32), (2, 90.0)] {
        let (s, c) = theta.to_radians().sin_cos();
        let off = f[k]
            .iter()
            .map(|p| {
                let (x, z) = (p[0] - 0.1, p[2]);
                let flat = if x < 0.0 { z.abs() } else { f32::MAX };
                // Distance to the turned half-line from (0.1, 0) in direction (cos θ, sin θ).
                let along = (x * c + z * s).max(0.0);
                let turned = ((x - along * c).powi(2) + (z - along * s).powi(2)).sqrt();
                flat.min(turned)
            })
            .fold(0.0, f32::max);
        eprintln!("frame {k}: farthest fiber vertex from the posed strip {off} m");
        assert!(off < 3e-3, "frame {k}: {off}");
    }
}

#[test]
fn a_morphing_plane_carries_its_knit_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    // 0.2 m x 0.1 m, lifted by z = 0.5 x at weight 1 (t = 1 s).
    let plane = morphing_plane(dir.path(), "LINEAR", &[0.0, 1.0], 0.1, 0.5).unwrap();
    let f = frames_of(dir.path(), &plane, 3);
    // Every fiber vertex lies on the lifted plane z = w · 0.5 x, within the yarn's thickness
    // (the knit keeps its places on the triangles).
    for (k, w) in [(0, 0.0f32), (1, 0.5), (2, 1.0)] {
        let err = f[k]
            .iter()
            .map(|p| (p[2] - w * 0.5 * p[0]).abs())
            .fold(0.0, f32::max);
        eprintln!("frame {k}: largest departure from z = {w} * 0.5 x: {err} m");
        assert!(err < 3e-3, "frame {k}: {err}");
    }
    assert!(
        max_z(&f[2]) > 0.09,
        "the far edge rises to 0.1 m: {}",
        max_z(&f[2])
    );
    // And `fibra render` draws the frames: the last is not the first.
    let o = run_in(
        dir.path(),
        &[
            "render",
            plane.to_str().unwrap(),
            "--frames",
            "3",
            "--width",
            "160",
            "--height",
            "120",
            "--elevation",
            "20",
            "-o",
            "r_%04d.png",
        ],
    );
    assert!(o.status.success(), "fibra render: {}", texts(&o).1);
    let a = fibra_gl::read_png(&dir.path().join("r_0000.png"))
        .unwrap()
        .2;
    let b = fibra_gl::read_png(&dir.path().join("r_0002.png"))
        .unwrap()
        .2;
    let d = fibra_gl::mean_abs_diff(&a, &b);
    eprintln!("rendered frame 0 vs 2: {d:.2}/255");
    assert!(d > 2.0, "{d}");
}

#[test]
fn bad_gltf_animations_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let cubic = morphing_plane(dir.path(), "CUBICSPLINE", &[0.0; 6], 0.1, 0.5).unwrap();
    let p = cubic.to_str().unwrap();
    let o = run_in(dir.path(), &["render", p, "-o", "x.gif"]);
    assert_one_line_error(&o, "cubic spline", &["CUBICSPLINE", "plane.gltf"]);
    let plane = morphing_plane(dir.path(), "LINEAR", &[0.0, 1.0], 0.1, 0.5).unwrap();
    let p = plane.to_str().unwrap();
    let o = run_in(
        dir.path(),
        &["render", p, "--animate", "wave", "-o", "x.gif"],
    );
    assert_one_line_error(
        &o,
        "--animate on an animated glTF",
        &["--animate", "plane.gltf"],
    );
    let strip = bending_strip(dir.path(), 7, 0.1).unwrap();
    let o = run_in(
        dir.path(),
        &["render", strip.to_str().unwrap(), "-o", "y.gif"],
    );
    assert_one_line_error(&o, "bad joint", &["joint 7", "strip.gltf"]);
}
