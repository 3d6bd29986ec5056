//! Level of detail keeps the look (issue 8), end to end: at every distance the real-time
//! picture (`fibra render`, every component on) sends as much light and covers as many pixels
//! as the exact reference of the same fibers (`fibra reference --exact`), measured by
//! `fibra compare --stats` (mean linear luminance; fraction of pixels off the background).
//!
//! A 4×3 knit swatch at 160×120 from half the framing distance (fibers partly real) to four
//! times it (whole-yarn ribbons), and the fidelity suite's three trellis views (shared data).
//! Issue 8 asks for 2 % on both, and both are held to it: the swatch reaches −1.1, −1.3, −0.5
//! and +0.4 % in luminance and +0.8, −0.7, +0.2 and +1.5 % in covered fraction at ½×, 1×, 2×
//! and 4× the framing distance (FIDELITY.md, ninth pass). The first LOD renderer was 22 %
//! short in coverage and 14 % in luminance at the framed view; without the flyaways' sparse
//! halo beyond the cores and the whole-yarn ribbons the covered fraction was −0.1, −2.2, −3.2
//! and −2.3 %, and with the halo but the pixels astride a widened ribbon's edge shaded as halo
//! −2.9 % at 4×: the test does tell.

#![allow(clippy::unwrap_used)]

mod common;

use common::{ok_in, sample_knit};

/// The most the real-time picture may differ from the exact one, relative, in mean luminance.
const LUMINANCE_TOLERANCE: f64 = 0.02;
/// The same for the covered fraction.
const COVERAGE_TOLERANCE: f64 = 0.02;
const VIEW: [&str; 6] = ["--width", "160", "--height", "120", "--msaa", "4"];

/// (FLIP, luminance of the reference, of the test, covered fraction of the reference, of the test).
fn stats(dir: &std::path::Path, reference: &str, test: &str) -> [f64; 5] {
    let (out, _) = ok_in(dir, &["compare", "--stats", reference, test]);
    let v: Vec<f64> = out.split_whitespace().map(|s| s.parse().unwrap()).collect();
    [v[0], v[1], v[2], v[3], v[4]]
}

/// Render `model` in real time and exactly at each `(name, zoom)` with `view`, print the
/// figures and return those views whose luminance or covered fraction is off by more than the
/// tolerances; the exact picture must cover more than `min_cover` (it is drawn).
fn views_off_the_exact_fibers(
    d: &std::path::Path,
    model: &str,
    view: &[&str],
    zooms: &[(&str, &str)],
    min_cover: f64,
) -> Vec<String> {
    let mut failures = Vec::new();
    for &(name, zoom) in zooms {
        let mut rt = vec!["render", model, "-o", "rt.png", "--zoom", zoom];
        rt.extend(view);
        ok_in(d, &rt);
        let mut ex = vec![
            "reference",
            "--exact",
            model,
            "-o",
            "ex.png",
            "--zoom",
            zoom,
        ];
        ex.extend(view);
        ok_in(d, &ex);
        let [flip, lx, lr, cx, cr] = stats(d, "ex.png", "rt.png");
        let (dl, dc) = (lr / lx - 1.0, cr / cx - 1.0);
        println!(
            "{name}: FLIP {flip:.4}, luminance {lr:.4} vs {lx:.4} ({:+.2} %), covered \
             {cr:.4} vs {cx:.4} ({:+.2} %)",
            100.0 * dl,
            100.0 * dc
        );
        assert!(cx > min_cover, "{model} is drawn at {name}");
        if dl.abs() > LUMINANCE_TOLERANCE || dc.abs() > COVERAGE_TOLERANCE {
            failures.push(format!(
                "{name}: luminance {:+.2} %, coverage {:+.2} %",
                100.0 * dl,
                100.0 * dc
            ));
        }
    }
    failures
}

#[test]
fn real_time_luminance_and_coverage_stay_near_the_exact_fibers_at_every_distance() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "k.bcc", 4, 3);
    let zooms = [
        ("zoom 0.5", "0.5"),
        ("zoom 1", "1"),
        ("zoom 2", "2"),
        ("zoom 4", "4"),
    ];
    let failures = views_off_the_exact_fibers(d, "k.bcc", &VIEW, &zooms, 0.01);
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn without_the_halo_distant_cloth_covers_fewer_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "k.bcc", 4, 3);
    for (out, extra) in [("halo.png", None), ("bare.png", Some("--no-halo"))] {
        let mut a = vec!["render", "k.bcc", "-o", out, "--zoom", "2"];
        a.extend(VIEW);
        a.extend(extra);
        ok_in(d, &a);
    }
    // The halo adds 2.9 % of covered pixels at twice the framing distance.
    let [_, _, _, bare, halo] = stats(d, "bare.png", "halo.png");
    println!("covered: {halo:.4} with the halo, {bare:.4} without");
    assert!(halo > 1.01 * bare, "{halo} {bare}");
}

/// The same on a real yarn-level model at the fidelity suite's three trellis views
/// (`scripts/fidelity.sh --ci`: 160×120, one colour; the yarn 40 px, 12 px wide and the whole
/// model), where the close view draws every fiber the isolines hold and the capped ones' halo
/// (FIDELITY.md, ninth pass: −1.3, −1.9, +0.5 % in luminance and −0.6, −0.6, +0.4 % in
/// covered fraction; the close view was −2.2 / −1.2 % before the capped fibers' halo).
#[test]
fn real_time_luminance_and_coverage_stay_near_the_exact_fibers_on_the_trellis() {
    let Some(model) = fibra_testdata::data_file("bcc/openwork_trellis_pattern.bcc") else {
        return;
    };
    let model = model.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("colors.txt"), "0.78 0.33 0.18\n").unwrap();
    let view = [
        "--width",
        "160",
        "--height",
        "120",
        "--colors",
        "colors.txt",
    ];
    let zooms = [
        ("trellis close", "0.0329"),
        ("trellis middle", "0.1096"),
        ("trellis far", "1"),
    ];
    let failures = views_off_the_exact_fibers(d, model, &view, &zooms, 0.1);
    assert!(failures.is_empty(), "{failures:?}");
}
