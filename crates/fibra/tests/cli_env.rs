//! `--env` on `fibra render` and `fibra env`: environment lighting changes the picture, the
//! environment written for Mitsuba reads back as the same light, bad options are one line.
#![allow(clippy::unwrap_used)]

mod common;

use common::{
    assert_one_line_error, ok_in, render_tiny as render, run_in, sample_knit, tiny_png as png,
};

/// Mean |Δ| over RGB, 1/255 units.
fn diff(a: &[u8], b: &[u8]) -> f64 {
    let n = a.len() / 4 * 3;
    a.chunks(4)
        .zip(b.chunks(4))
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c]) as u64).sum::<u64>())
        .sum::<u64>() as f64
        / n as f64
}

#[test]
fn environments_light_the_render_and_turn_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(d, &["-o", "classic.png"]);
    render(d, &["--env", "builtin:studio", "-o", "studio.png"]);
    render(
        d,
        &[
            "--env",
            "builtin:studio",
            "--env-rotate",
            "180",
            "-o",
            "turned.png",
        ],
    );
    render(
        d,
        &[
            "--env",
            "builtin:overcast",
            "--shadows",
            "--self-shadows",
            "-o",
            "sky.png",
        ],
    );
    render(
        d,
        &[
            "--env",
            "builtin:studio",
            "--env-scale",
            "2",
            "-o",
            "bright.png",
        ],
    );
    let [classic, studio, turned, sky, bright] =
        ["classic", "studio", "turned", "sky", "bright"].map(|n| png(&d.join(format!("{n}.png"))));
    assert!(diff(&classic, &studio) > 0.5, "{}", diff(&classic, &studio));
    // The key behind the cloth: the front goes dark.
    assert!(diff(&studio, &turned) > 2.0, "{}", diff(&studio, &turned));
    assert!(diff(&studio, &sky) > 2.0);
    let mean = |i: &[u8]| i.iter().map(|v| *v as u64).sum::<u64>();
    assert!(mean(&bright) > mean(&studio));
    // Deterministic.
    render(d, &["--env", "builtin:studio", "-o", "again.png"]);
    assert_eq!(png(&d.join("again.png")), studio);
}

#[test]
fn fibra_env_writes_the_environment_and_prints_its_lights() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (out, _) = ok_in(
        d,
        &[
            "env",
            "--env",
            "builtin:studio",
            "--env-rotate",
            "30",
            "--env-lights",
            "4",
            "-o",
            "s.exr",
        ],
    );
    assert!(out.contains("4 lights"), "{out}");
    let back = fibra_light::Environment::load(&d.join("s.exr")).unwrap();
    let fibra = fibra_light::Environment::builtin("studio")
        .unwrap()
        .with_rotation(30.0)
        .unwrap();
    assert_eq!(back.equirect().2, fibra.equirect().2);
    // The EXR lights the render as the built-in does.
    render(
        d,
        &[
            "--env",
            "builtin:studio",
            "--env-rotate",
            "30",
            "-o",
            "a.png",
        ],
    );
    render(d, &["--env", "s.exr", "-o", "b.png"]);
    assert_eq!(png(&d.join("a.png")), png(&d.join("b.png")));
    let (out, _) = ok_in(d, &["env", "--ambient-table", "silk1"]);
    assert!(out.contains("silk1") && out.contains("bytes"), "{out}");
}

#[test]
fn bad_environment_options_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("junk.hdr"), b"#?RADIANCE\n\n-Y 2 +X 2\n\x01").unwrap();
    let tiny = ["--width", "64", "--height", "48", "--msaa", "1"];
    for (args, names) in [
        (vec!["--env", "builtin:sunset"], vec!["sunset"]),
        (vec!["--env", "missing.hdr"], vec!["missing.hdr"]),
        (vec!["--env", "junk.hdr"], vec!["junk.hdr"]),
        (vec!["--env", "sky.png"], vec!["sky.png"]),
        (
            vec!["--env", "builtin:studio", "--env-lights", "17"],
            vec!["--env-lights"],
        ),
        (
            vec!["--env", "builtin:studio", "--env-lights", "0"],
            vec!["--env-lights"],
        ),
        (
            vec!["--env", "builtin:studio", "--env-scale", "-1"],
            vec!["--env-scale"],
        ),
        (vec!["--env-rotate", "10"], vec!["--env"]),
    ] {
        let mut all = vec!["render"];
        all.extend_from_slice(&tiny);
        all.extend_from_slice(&args);
        all.extend_from_slice(&["-o", "x.png"]);
        assert_one_line_error(&run_in(d, &all), &format!("{args:?}"), &names);
        assert!(!d.join("x.png").exists(), "{args:?} left a file");
    }
    assert_one_line_error(
        &run_in(d, &["env", "--env", "builtin:studio", "-o", "s.png"]),
        "env -o png",
        &[".exr"],
    );
    assert_one_line_error(&run_in(d, &["env"]), "env alone", &["--env"]);
}

#[test]
fn sequences_take_the_environment_and_reference_checks_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The first frame of an environment-lit turntable is the environment-lit still.
    std::fs::create_dir(d.join("seq")).unwrap();
    std::fs::create_dir(d.join("plain")).unwrap();
    render(
        d,
        &[
            "--env",
            "builtin:studio",
            "--turntable",
            "2",
            "-o",
            "seq/%04d.png",
        ],
    );
    render(d, &["--env", "builtin:studio", "-o", "still.png"]);
    render(d, &["--turntable", "2", "-o", "plain/%04d.png"]);
    let first = png(&d.join("seq/0000.png"));
    assert_eq!(first, png(&d.join("still.png")));
    assert_ne!(first, png(&d.join("plain/0000.png")));
    // The exact reference takes the environment too (cli_reference tests what it does with it);
    // its options are checked like render's.
    let tiny = ["--width", "64", "--height", "48"];
    let mut args = vec!["reference", "--exact"];
    args.extend_from_slice(&tiny);
    args.extend_from_slice(&[
        "--env",
        "builtin:studio",
        "--env-lights",
        "17",
        "-o",
        "r.png",
    ]);
    assert_one_line_error(
        &run_in(d, &args),
        "reference --env-lights 17",
        &["--env-lights"],
    );
    assert!(!d.join("r.png").exists());
}

/// Whole-yarn ribbons under an environment self-shadow as the fibers they stand for: the share
/// of its light a 4×3 swatch keeps with `--self-shadows` (`--pbr`, builtin:studio, 160×120),
/// every yarn a ribbon (`--yarn-lod-px 100`), is within 8 % of the exact fibers' share. Looked
/// up at 0.9 of the yarn's radius on the side the ribbon's normal faces, the ribbons kept
/// ×0.88 where the exact fibers keep ×0.71 (+24 %); at their front fibers' mean depth
/// (`yarn_visible_depth`) ×0.68.
#[test]
fn whole_yarn_ribbons_self_shadow_as_their_fibers_under_an_environment() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "k.bcc", 4, 3);
    let view = [
        "k.bcc",
        "--width",
        "160",
        "--height",
        "120",
        "--env",
        "builtin:studio",
        "--pbr",
    ];
    let kept = |command: &[&str]| -> f64 {
        for (out, extra) in [("lit.png", None), ("shadowed.png", Some("--self-shadows"))] {
            let mut args = command.to_vec();
            args.extend(view);
            args.extend(extra);
            args.extend(["-o", out]);
            ok_in(d, &args);
        }
        let (stats, _) = ok_in(d, &["compare", "--stats", "lit.png", "shadowed.png"]);
        let v: Vec<f64> = stats
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        v[2] / v[1]
    };
    let ribbons = kept(&["render", "--yarn-lod-px", "100"]);
    let exact = kept(&["reference", "--exact"]);
    println!("light kept with self-shadows: ribbons {ribbons:.3}, exact fibers {exact:.3}");
    assert!(exact < 0.9, "the swatch shadows itself: {exact}");
    assert!(
        (ribbons / exact - 1.0).abs() < 0.08,
        "ribbons {ribbons}, exact {exact}"
    );
}
