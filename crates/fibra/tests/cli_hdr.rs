//! `fibra render` / `fibra reference --exact` HDR output: the linear EXR (read back with the
//! `exr` crate) against the PNG of the same render, exposure, tone curves, and bad options.
#![allow(clippy::unwrap_used)]

mod common;

use common::{
    assert_one_line_error, entries, run_in, run_tiny as render, tiny_png as png, TINY_VIEW as VIEW,
};
use fibra_gl::frame::srgb8_from_linear;
use std::path::Path;

/// The first RGBA layer of an EXR as floats, top row first, and its size.
fn exr(path: &Path) -> (usize, usize, Vec<f32>) {
    let img = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |size, _| (size.width(), vec![0f32; size.area() * 4]),
        |(w, px): &mut (usize, Vec<f32>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            let i = (pos.y() * *w + pos.x()) * 4;
            px[i..i + 4].copy_from_slice(&[r, g, b, a]);
        },
    )
    .unwrap();
    let size = img.layer_data.size;
    (
        size.width(),
        size.height(),
        img.layer_data.channel_data.pixels.1,
    )
}

/// Mean |Δ| over the RGB channels, in 1/255 units.
fn mean_rgb_diff(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (mut sum, mut n) = (0u64, 0u64);
    for (pa, pb) in a.chunks(4).zip(b.chunks(4)) {
        for c in 0..3 {
            sum += u64::from(pa[c].abs_diff(pb[c]));
            n += 1;
        }
    }
    sum as f64 / n as f64
}

/// Linear RGBA floats through `curve` per channel, sRGB-encoded as the test computes it.
fn encode(linear: &[f32], curve: impl Fn(f32) -> f32) -> Vec<u8> {
    let mut out = Vec::new();
    for p in linear.chunks(4) {
        out.extend(p[..3].iter().map(|&c| srgb8_from_linear(curve(c))));
        out.push(255);
    }
    out
}

/// Narkowicz's ACES fit, written out here apart from the program's.
fn aces(x: f32) -> f32 {
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

fn check_exr_against_png(cmd: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(d, cmd, &["-o", "a.png"]);
    render(d, cmd, &["-o", "a.exr"]);
    render(d, cmd, &["-o", "b.exr", "--exposure", "1"]);
    render(d, cmd, &["-o", "a2.exr"]);
    let bytes = |name: &str| std::fs::read(d.join(name)).unwrap();
    assert!(
        bytes("a.exr") == bytes("a2.exr"),
        "{cmd:?}: the same render, other EXR bytes"
    );
    let (w, h, a) = exr(&d.join("a.exr"));
    assert_eq!((w, h), (64, 48), "EXR size");
    let png_none = png(&d.join("a.png"));
    // The linear EXR encoded to sRGB is the PNG of the same render.
    let diff = mean_rgb_diff(&encode(&a, |c| c), &png_none);
    assert!(
        diff <= 1.0,
        "{cmd:?}: EXR→sRGB vs PNG mean |Δ| {diff:.3}/255"
    );
    // Something is drawn, and not all of it within 0..1 is a flat colour.
    let bg = fibra_gl::frame::background_rgba8();
    let fg = fibra_gl::frame::foreground_fraction(&png_none, bg, 4);
    assert!(fg > 0.05, "{cmd:?}: foreground {fg}");
    // +1 EV doubles every linear value (an EXR never clips); alpha is not exposed.
    let (_, _, b) = exr(&d.join("b.exr"));
    assert_eq!(a.len(), b.len());
    let mut lit = 0;
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        let want = if i % 4 == 3 { *x } else { 2.0 * x };
        assert!(
            (y - want).abs() <= 1e-6 * want.abs().max(1.0),
            "{i}: {y} vs {want}"
        );
        lit += usize::from(*x > 0.01);
    }
    assert!(lit > a.len() / 2, "{cmd:?}: the EXR is mostly black");
}

#[test]
fn render_exr_is_the_linear_png_and_exposure_doubles_it() {
    check_exr_against_png(&["render"]);
}

#[test]
fn reference_exact_shares_the_hdr_outputs() {
    check_exr_against_png(&["reference", "--exact"]);
}

#[test]
fn an_exr_sequence_is_the_still_exrs_frame_by_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("seq")).unwrap();
    std::fs::create_dir(d.join("ev")).unwrap();
    render(d, &["render"], &["--turntable", "3", "-o", "seq/%04d.exr"]);
    let names: Vec<String> = (0..3).map(|i| format!("{i:04}.exr")).collect();
    assert_eq!(entries(&d.join("seq")), names);
    // Frame 0 is the still EXR (the same linear floats), frame 1 another view.
    render(d, &["render"], &["-o", "still.exr"]);
    let (w, h, f0) = exr(&d.join("seq/0000.exr"));
    assert_eq!((w, h), (64, 48));
    let (_, _, still) = exr(&d.join("still.exr"));
    assert_eq!(f0, still, "frame 0 of the sequence vs the still EXR");
    let (_, _, f1) = exr(&d.join("seq/0001.exr"));
    assert_ne!(f0, f1, "the turntable's frames differ");
    // Linear, as the PNG sequence's frames say once encoded.
    render(d, &["render"], &["--turntable", "3", "-o", "seq/%04d.png"]);
    let diff = mean_rgb_diff(&encode(&f1, |c| c), &png(&d.join("seq/0001.png")));
    assert!(
        diff <= 1.0,
        "EXR frame 1 → sRGB vs PNG frame 1: {diff:.3}/255"
    );
    // --exposure scales an EXR sequence's radiance as it does a still's.
    render(
        d,
        &["render"],
        &["--turntable", "3", "--exposure", "1", "-o", "ev/%04d.exr"],
    );
    let (_, _, e1) = exr(&d.join("ev/0001.exr"));
    for (i, (x, y)) in f1.iter().zip(&e1).enumerate() {
        let want = if i % 4 == 3 { *x } else { 2.0 * x };
        assert!(
            (y - want).abs() <= 1e-6 * want.abs().max(1.0),
            "{i}: {y} vs {want}"
        );
    }
}

#[test]
fn tone_curves_change_the_png_as_the_formula_says() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(d, &["render"], &["-o", "none.png"]);
    render(d, &["render"], &["-o", "lin.exr"]);
    for (curve, ev) in [("aces", "0"), ("agx", "0"), ("none", "0.5")] {
        render(
            d,
            &["render"],
            &["-o", "t.png", "--tonemap", curve, "--exposure", ev],
        );
        let t = png(&d.join("t.png"));
        let none = png(&d.join("none.png"));
        let diff = mean_rgb_diff(&t, &none);
        assert!(
            diff > 2.0,
            "--tonemap {curve} --exposure {ev}: only {diff:.3}/255 from none"
        );
    }
    // --tonemap none with exposure: the float path's PNG is the EXR × 2, clamped and encoded.
    render(
        d,
        &["render"],
        &["-o", "n1.png", "--tonemap", "none", "--exposure", "1"],
    );
    let (_, _, lin) = exr(&d.join("lin.exr"));
    let diff = mean_rgb_diff(&png(&d.join("n1.png")), &encode(&lin, |c| 2.0 * c));
    assert!(diff <= 0.5, "none +1 EV vs 2×EXR: {diff:.3}/255");
    // ACES PNG = the fitted curve applied to the linear EXR, here.
    render(d, &["render"], &["-o", "aces.png", "--tonemap", "aces"]);
    let diff = mean_rgb_diff(&png(&d.join("aces.png")), &encode(&lin, aces));
    assert!(
        diff <= 0.5,
        "ACES PNG vs the curve on the EXR: {diff:.3}/255"
    );
    // +1 EV = twice the linear radiance, then the curve.
    render(
        d,
        &["render"],
        &["-o", "aces1.png", "--tonemap", "aces", "--exposure", "1"],
    );
    let diff = mean_rgb_diff(&png(&d.join("aces1.png")), &encode(&lin, |c| aces(2.0 * c)));
    assert!(
        diff <= 0.5,
        "ACES +1 EV vs the curve on 2×EXR: {diff:.3}/255"
    );
}

#[test]
fn bad_hdr_options_are_one_line_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: [(&[&str], &[&str]); 8] = [
        (
            &["render", "-o", "a.png", "--tonemap", "reinhard"],
            &["reinhard"],
        ),
        (
            &["render", "-o", "a.png", "--exposure", "nan"],
            &["--exposure"],
        ),
        (
            &["render", "-o", "a.png", "--exposure", "inf"],
            &["--exposure"],
        ),
        (
            &["render", "-o", "a.png", "--exposure", "-100"],
            &["--exposure"],
        ),
        (
            &["render", "-o", "a.exr", "--tonemap", "aces"],
            &["--tonemap", "a.exr"],
        ),
        (&["render", "-o", "a.exr", "--turntable", "3"], &["EXR"]),
        (
            &[
                "render",
                "-o",
                "a.gif",
                "--turntable",
                "3",
                "--tonemap",
                "agx",
            ],
            &["--tonemap"],
        ),
        (&["reference", "-o", "a.exr"], &["--exact"]),
    ];
    for (args, names) in cases {
        let mut all = args.to_vec();
        all.extend_from_slice(&VIEW);
        assert_one_line_error(&run_in(d, &all), &format!("{args:?}"), names);
        assert!(entries(d).is_empty(), "{args:?} left {:?}", entries(d));
    }
}
