//! `fibra reference` and `fibra compare` end to end: FLIP of an image with itself is 0 and of
//! different images large; the exact reference lines up with `fibra render`; a tiny scene
//! path-traces within a minute (skips loudly without Mitsuba 3, fails under CI=true); a
//! missing Mitsuba gives a one-line error naming `pip install mitsuba`.

#![allow(clippy::unwrap_used)]

mod common;

use common::{ok_in, run_in, sample_knit, texts};
use fibra_testdata::in_ci;
use std::path::Path;
use std::time::Instant;

const TINY: [&str; 6] = ["--width", "64", "--height", "48", "--msaa", "4"];

/// FIBRA_PYTHON, else the repository's `.venv` (scripts/test.sh makes it), else `python3`.
fn python() -> std::path::PathBuf {
    if let Some(p) = std::env::var_os("FIBRA_PYTHON") {
        return p.into();
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python");
    if venv.exists() {
        return venv;
    }
    "python3".into()
}

fn has_mitsuba() -> bool {
    let ok = std::process::Command::new(python())
        .args(["-c", "import mitsuba, numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            !in_ci(),
            "Mitsuba 3 is required under CI=true: pip install -r python/requirements.txt"
        );
        eprintln!("SKIPPED: python3 cannot import mitsuba (pip install mitsuba)");
    }
    ok
}

/// A 2×2 knit swatch model in `dir`.
fn tiny_model(dir: &Path) {
    sample_knit(dir, "tiny.bcc", 2, 2);
}

fn flip(dir: &Path, a: &str, b: &str) -> f64 {
    let (out, _) = ok_in(dir, &["compare", a, b, "-o", "err.png"]);
    out.trim().parse().unwrap()
}

/// Intersection over union of the foreground pixels (off the background by more than 8) of
/// two images of one size.
fn foreground_overlap(a: &Path, b: &Path) -> f64 {
    let (_, _, a) = fibra_gl::read_png(a).unwrap();
    let (_, _, b) = fibra_gl::read_png(b).unwrap();
    assert_eq!(a.len(), b.len(), "images of one size");
    let bg = fibra_gl::frame::background_rgba8();
    let fg = |p: &[u8]| (0..3).any(|i| p[i].abs_diff(bg[i]) > 8);
    let (mut both, mut either) = (0u64, 0u64);
    for (p, q) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        both += u64::from(fg(p) && fg(q));
        either += u64::from(fg(p) || fg(q));
    }
    both as f64 / either.max(1) as f64
}

fn foreground(path: &Path) -> f64 {
    let (_, _, rgba) = fibra_gl::read_png(path).unwrap();
    fibra_gl::frame::foreground_fraction(&rgba, fibra_gl::frame::background_rgba8(), 8)
}

#[test]
fn compare_is_zero_for_itself_and_large_for_different_images() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_model(d);
    let mut args = vec!["render", "tiny.bcc", "-o", "a.png"];
    args.extend(TINY);
    ok_in(d, &args);
    assert_eq!(flip(d, "a.png", "a.png"), 0.0);
    let black = vec![0u8; 64 * 48 * 4]
        .chunks(4)
        .flat_map(|_| [0, 0, 0, 255])
        .collect::<Vec<u8>>();
    let white: Vec<u8> = black.chunks(4).flat_map(|_| [255, 255, 255, 255]).collect();
    fibra_gl::write_png(&d.join("black.png"), 64, 48, &black).unwrap();
    fibra_gl::write_png(&d.join("white.png"), 64, 48, &white).unwrap();
    assert!(flip(d, "black.png", "white.png") > 0.9);
    let m = flip(d, "a.png", "black.png");
    assert!(m > 0.05, "the render differs from black: {m}");
    assert!(d.join("err.png").exists());
    let out = run_in(d, &["compare", "a.png", "missing.png"]);
    assert!(!out.status.success() && texts(&out).1.contains("missing.png"));
}

#[test]
fn exact_reference_lines_up_with_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_model(d);
    let rt = [
        "render", "tiny.bcc", "-o", "rt.png", "--width", "160", "--height", "120",
    ];
    let mut ex = vec![
        "reference",
        "--exact",
        "tiny.bcc",
        "-o",
        "exact.png",
        "--width",
        "160",
        "--height",
        "120",
    ];
    ok_in(d, &rt);
    let (_, err) = ok_in(d, &ex);
    assert!(err.contains("exact reference"), "{err}");
    let near = flip(d, "exact.png", "rt.png");
    // The same view from the other side must differ far more than the two renderers do.
    ex[4] = "exact_back.png";
    ex.extend(["--azimuth", "180"]);
    ok_in(d, &ex);
    let far = flip(d, "exact_back.png", "rt.png");
    println!("FLIP exact vs render {near:.3}, vs the back view {far:.3}");
    assert!(near < 0.3 && near < 0.7 * far, "{near} vs {far}");
    assert!((foreground(&d.join("exact.png")) - foreground(&d.join("rt.png"))).abs() < 0.1);
}

#[test]
fn tiny_scene_path_traces_within_a_minute() {
    if !has_mitsuba() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_model(d);
    std::fs::write(d.join("one.txt"), "0.78 0.33 0.18\n").unwrap();
    let common = [
        "tiny.bcc", "--colors", "one.txt", "--width", "64", "--height", "48",
    ];
    let start = Instant::now();
    let mut pt = vec![
        "reference",
        "-o",
        "pt.png",
        "--spp",
        "8",
        "--bsdf",
        "diffuse",
        "--max-depth",
        "2",
    ];
    pt.extend(common);
    let out = common::fibra()
        .current_dir(d)
        .env("FIBRA_PYTHON", python())
        .args(&pt)
        .output()
        .unwrap();
    let (_, err) = texts(&out);
    assert!(out.status.success(), "{err}");
    let secs = start.elapsed().as_secs_f64();
    println!("{err}path-traced in {secs:.1} s");
    assert!(secs < 60.0, "a tiny reference took {secs} s");
    assert!(
        foreground(&d.join("pt.png")) > 0.1,
        "the fibers are in the picture"
    );
    let leftovers: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("mitsuba"))
        .collect();
    assert!(leftovers.is_empty(), "the temporary scene is removed");
    let mut ex = vec!["reference", "--exact", "-o", "exact.png", "--no-ao"];
    ex.extend(common);
    ok_in(d, &ex);
    let m = flip(d, "exact.png", "pt.png");
    println!("FLIP path-traced vs exact {m:.3}");
    assert!(m < 0.6, "the same camera and light: {m}");
    // FLIP here is dominated by shading (diffuse path tracing against the exact pass's fiber
    // shading) and noise, not by where the fibers are: the exact back view scored 0.240 against
    // the path-traced image and the side view 0.297, both under 0.6, and the true pair 0.285.
    // What the same camera must give is the same silhouette: the foreground of the two images
    // overlaps, and far less so for the same scene seen from behind or from the side.
    let overlap = |other: &str| foreground_overlap(&d.join("pt.png"), &d.join(other));
    let same = overlap("exact.png");
    for (name, azimuth) in [("back", "180"), ("side", "90")] {
        let file = format!("exact_{name}.png");
        let mut view = ex.clone();
        view[3] = &file;
        view.extend(["--azimuth", azimuth]);
        ok_in(d, &view);
        let other = overlap(&file);
        println!("foreground overlap (IoU) path-traced vs exact {same:.3}, vs the {name} view {other:.3}");
        assert!(
            other < same - 0.05,
            "the {name} view overlaps the path-traced image as much ({other}) as the same view ({same})"
        );
    }
    assert!(
        same > 0.9,
        "path-traced and exact silhouettes overlap only {same}"
    );
}

#[test]
fn scene_only_needs_no_mitsuba_and_a_missing_mitsuba_says_how_to_install_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_model(d);
    // A python that cannot see site-packages stands in for one without Mitsuba.
    let fake = d.join("python-without-mitsuba");
    let script = format!("#!/bin/sh\nexec {} -S \"$@\"\n", python().display());
    std::fs::write(&fake, script).unwrap();
    std::fs::set_permissions(&fake, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let out = common::fibra()
        .current_dir(d)
        .env("FIBRA_PYTHON", &fake)
        .args(["reference", "tiny.bcc", "-o", "pt.png"])
        .args(TINY)
        .output()
        .unwrap();
    let (_, err) = texts(&out);
    assert!(!out.status.success());
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
    assert!(
        errors.len() == 1 && errors[0].contains("pip install mitsuba"),
        "{err}"
    );
    let leftovers = std::fs::read_dir(d)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("mitsuba.")
        })
        .count();
    assert_eq!(
        leftovers, 0,
        "the temporary scene is removed after a failure"
    );
    ok_in(
        d,
        &[
            "reference",
            "tiny.bcc",
            "-o",
            "scene.png",
            "--scene-only",
            "--width",
            "64",
            "--height",
            "48",
        ],
    );
    let xml = std::fs::read_to_string(d.join("scene.xml")).unwrap();
    assert!(
        xml.contains("<lookat") && xml.contains("scene.txt"),
        "{xml}"
    );
    assert!(std::fs::metadata(d.join("scene.txt")).unwrap().len() > 1000);
}

/// A coil of yarn about +Y (`coil.txt`; its right half faces +X, its left half −X) and one
/// colour (`one.txt`) in `d`.
fn write_coil(d: &Path) {
    let mut coil = String::from("type catmull-rom\nup y\n");
    for i in 0..=80 {
        let t = std::f64::consts::TAU * f64::from(i) / 16.0;
        let (x, y, z) = (
            0.5 * t.cos(),
            -0.6 + 1.2 * f64::from(i) / 80.0,
            0.5 * t.sin(),
        );
        coil.push_str(&format!("{x:.4} {y:.4} {z:.4}\n"));
    }
    std::fs::write(d.join("coil.txt"), coil).unwrap();
    std::fs::write(d.join("one.txt"), "0.78 0.33 0.18\n").unwrap();
}

/// How far right of the silhouette's centre the brightness lies, pixels: the luminance-weighted
/// mean x of the foreground less its plain mean x.
fn lit_side_shift(path: &Path) -> f64 {
    let (w, _, rgba) = fibra_gl::read_png(path).unwrap();
    let bg = fibra_gl::frame::background_rgba8();
    let (mut n, mut sx, mut sl, mut slx) = (0.0, 0.0, 0.0, 0.0);
    for (i, p) in rgba.chunks_exact(4).enumerate() {
        if (0..3).any(|k| p[k].abs_diff(bg[k]) > 8) {
            let x = (i % w as usize) as f64;
            let l = 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]);
            n += 1.0;
            sx += x;
            sl += l;
            slx += l * x;
        }
    }
    assert!(n > 200.0, "{}: the coil is drawn", path.display());
    slx / sl - sx / n
}

/// The coil of [`write_coil`] at 96×72, one colour: the view the environment tests share.
const COIL_VIEW: [&str; 11] = [
    "coil.txt",
    "--width",
    "96",
    "--height",
    "72",
    "--msaa",
    "4",
    "--colors",
    "one.txt",
    "--yarn-radius",
    "0.06",
];

#[test]
fn the_path_tracer_is_lit_by_the_same_turned_environment() {
    if !has_mitsuba() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_coil(d);
    let mut view = COIL_VIEW.to_vec();
    view.extend(["--env", "builtin:studio", "--env-rotate"]);
    let mut shift = std::collections::HashMap::new();
    // The studio's key light from the right front (0°), then the left front (270°).
    for rot in ["0", "270"] {
        let (pt, rt) = (format!("pt_{rot}.png"), format!("rt_{rot}.png"));
        let mut a = vec!["reference"];
        a.extend(&view);
        a.extend([rot, "--spp", "8", "-o", &pt]);
        let out = common::fibra()
            .current_dir(d)
            .env("FIBRA_PYTHON", python())
            .args(&a)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", texts(&out).1);
        let mut b = vec!["render"];
        b.extend(&view);
        b.extend([rot, "--pbr", "--shadows", "--self-shadows", "-o", &rt]);
        ok_in(d, &b);
        let s = (lit_side_shift(&d.join(&pt)), lit_side_shift(&d.join(&rt)));
        println!(
            "--env-rotate {rot}: lit side, path-traced {:+.2} px, real-time {:+.2} px",
            s.0, s.1
        );
        shift.insert(rot, s);
    }
    let (pt0, rt0) = shift["0"];
    let (pt270, rt270) = shift["270"];
    assert!(
        pt270 < pt0 - 1.0,
        "path-traced: the key turned left moves the light left: {pt0} → {pt270}"
    );
    assert!(
        rt270 < rt0 - 1.0,
        "real-time: the key turned left moves the light left: {rt0} → {rt270}"
    );
    // The environment image and the scene are temporary files, gone after the render.
    let left: Vec<String> = common::entries(d)
        .into_iter()
        .filter(|n| n.ends_with(".exr") || n.ends_with(".xml"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    // With --scene-only the scene names the envmap and its EXR is beside it.
    let mut a = vec!["reference"];
    a.extend(&view);
    a.extend(["0", "--scene-only", "-o", "s.png"]);
    ok_in(d, &a);
    let xml = std::fs::read_to_string(d.join("s.xml")).unwrap();
    assert!(
        xml.contains("<emitter type=\"envmap\">") && xml.contains("s.env.exr"),
        "{xml}"
    );
    assert!(!xml.contains("directional") && d.join("s.env.exr").is_file());
}

#[test]
fn the_exact_reference_is_lit_by_the_same_turned_environment() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_coil(d);
    let mut view = COIL_VIEW.to_vec();
    view.extend([
        "--pbr",
        "--shadows",
        "--self-shadows",
        "--env",
        "builtin:studio",
        "--env-lights",
        "4",
    ]);
    let exact = |extra: &[&str], out: &str| {
        let mut a = vec!["reference", "--exact"];
        a.extend(&view);
        a.extend(extra);
        a.extend(["-o", out]);
        ok_in(d, &a);
    };
    // The studio's key light from the right front (0°), then the left front (270°): the lit
    // side moves left, as it does in the path tracer and the real-time pass.
    exact(&["--env-rotate", "0"], "ex_0.png");
    exact(&["--env-rotate", "270"], "ex_270.png");
    let (s0, s270) = (
        lit_side_shift(&d.join("ex_0.png")),
        lit_side_shift(&d.join("ex_270.png")),
    );
    println!("exact --env-rotate: lit side {s0:+.2} px at 0°, {s270:+.2} px at 270°");
    assert!(
        s270 < s0 - 1.0,
        "the key turned left moves the light left: {s0} → {s270}"
    );
    // It is not the classic light, and the real-time pass of the same view is close to it.
    let mut classic = vec!["reference", "--exact"];
    classic.extend(&view[..view.len() - 4]);
    classic.extend(["-o", "ex_classic.png"]);
    ok_in(d, &classic);
    let mut rt = vec!["render"];
    rt.extend(&view);
    rt.extend(["--env-rotate", "0", "-o", "rt_0.png"]);
    ok_in(d, &rt);
    let (to_classic, to_rt) = (
        flip(d, "ex_0.png", "ex_classic.png"),
        flip(d, "ex_0.png", "rt_0.png"),
    );
    println!("FLIP exact studio vs exact classic {to_classic:.4}, vs real-time studio {to_rt:.4}");
    assert!(to_rt < to_classic, "{to_rt} vs {to_classic}");
    // --env-scale reaches it, and the linear radiance goes to an EXR.
    exact(&[], "ex_1.exr");
    exact(&["--env-scale", "2"], "ex_2.exr");
    exact(&["--env-scale", "3"], "ex_3.exr");
    // The radiance summed over the image: the background is not scaled, the cloth is, so each
    // step of the scale adds the same.
    let sum = |f: &str| {
        let img = exr::prelude::read_first_rgba_layer_from_file(
            d.join(f),
            |size, _| vec![[0f32; 3]; size.area()],
            |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                px[pos.y() * 96 + pos.x()] = [r, g, b];
            },
        )
        .unwrap();
        let px = img.layer_data.channel_data.pixels;
        px.iter()
            .map(|p| p.iter().map(|&c| f64::from(c)).sum::<f64>())
            .sum::<f64>()
    };
    let (m1, m2, m3) = (sum("ex_1.exr"), sum("ex_2.exr"), sum("ex_3.exr"));
    println!("EXR radiance sums: scale 1 {m1:.1}, 2 {m2:.1}, 3 {m3:.1}");
    assert!(
        m2 - m1 > 50.0 && ((m3 - m2) / (m2 - m1) - 1.0).abs() < 0.05,
        "{m1} → {m2} → {m3}"
    );
}

#[test]
fn bad_fiber_materials_are_one_line_errors_on_both_sides() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    tiny_model(d);
    let cases: [(&[&str], &[&str]); 6] = [
        (&["--fiber-ior", "0.5"], &["index of refraction", "0.5"]),
        (&["--fiber-roughness", "2"], &["longitudinal roughness"]),
        (
            &["--fiber-azimuthal-roughness", "nan"],
            &["azimuthal roughness"],
        ),
        (&["--fiber-tilt", "45"], &["tilt"]),
        (&["--fiber-sigma-a", "1,2"], &["--fiber-sigma-a"]),
        (&["--fiber-sigma-a", "0.1,-1,0"], &["sigma_a"]),
    ];
    for cmd in [&["render"][..], &["reference"], &["reference", "--exact"]] {
        for (bad, names) in cases {
            let mut args = cmd.to_vec();
            args.extend(["tiny.bcc", "-o", "out.png"]);
            args.extend(TINY);
            args.extend(bad);
            let out = common::fibra()
                .current_dir(d)
                .env("FIBRA_PYTHON", python())
                .args(&args)
                .output()
                .unwrap();
            common::assert_one_line_error(&out, &format!("{args:?}"), names);
            assert!(!d.join("out.png").exists(), "{args:?} wrote a picture");
        }
    }
}
