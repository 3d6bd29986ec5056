#![allow(clippy::unwrap_used)]
//! `fibra view` in a real window under Xvfb: its screenshot equals the headless render of the
//! same camera, a yarn change made through the panel's code path (`--set`) reaches the GPU, and
//! without a display it fails with one sentence that points to `fibra render`.
//!
//! Xvfb (Debian package `xvfb`) is started by the tests themselves, one server per test on a
//! display number it picks (`-displayfd`). Without Xvfb the window tests skip loudly, and fail
//! under CI=true.
#![cfg(feature = "viewer")]

mod common;

use common::{assert_one_line_error, fibra, texts};
use fibra_testdata::in_ci as ci;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// An Xvfb server of this test; killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Start Xvfb, or `None` after a loud SKIPPED line (a failure under CI=true).
fn xvfb() -> Option<Xvfb> {
    // -displayfd 1: Xvfb picks a free display and writes its number to stdout when ready.
    let spawned = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1280x800x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let mut child = match spawned {
        Ok(c) => c,
        Err(e) => {
            let why = format!("cannot start Xvfb ({e}): apt-get install -y xvfb");
            assert!(!ci(), "viewer window tests cannot run under CI=true: {why}");
            eprintln!("SKIPPED: viewer window test: {why}");
            return None;
        }
    };
    let mut line = String::new();
    let stdout = child.stdout.take().unwrap();
    BufReader::new(stdout).read_line(&mut line).unwrap();
    let n = line.trim();
    assert!(!n.is_empty(), "Xvfb wrote no display number");
    Some(Xvfb {
        display: format!(":{n}"),
        child,
    })
}

/// The camera flags both commands take.
const CAMERA: [&str; 4] = ["--azimuth", "25", "--elevation", "-15"];

fn size_args((w, h): (u32, u32)) -> [String; 4] {
    [
        "--width".into(),
        w.to_string(),
        "--height".into(),
        h.to_string(),
    ]
}

/// `fibra render` of the built-in knit sample at `size`.
fn render(dir: &Path, name: &str, size: (u32, u32), extra: &[&str]) -> Vec<u8> {
    let out = dir.join(name);
    let o = fibra()
        .arg("render")
        .args(CAMERA)
        .args(size_args(size))
        .args(extra)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "fibra render: {}", texts(&o).1);
    fibra_gl::read_png(&out).unwrap().2
}

/// A scripted `fibra view` run in a `window`-sized window: the screenshot's size and pixels.
fn view(x: &Xvfb, dir: &Path, name: &str, window: (u32, u32), extra: &[&str]) -> Shot {
    let out = dir.join(name);
    let o = fibra()
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .arg("view")
        .args(CAMERA)
        .args(size_args(window))
        .args(["--frames", "3", "--no-vsync"])
        .args(extra)
        .arg("--screenshot")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = texts(&o).1;
    assert!(o.status.success(), "fibra view: {stderr}");
    eprintln!("{}", stderr.trim_end());
    fibra_gl::read_png(&out).unwrap()
}

type Shot = (u32, u32, Vec<u8>);

/// The window of the runs without the panel: the scene fills it.
const WINDOW: (u32, u32) = (320, 240);

fn compare(what: &str, a: &[u8], b: &[u8]) {
    let diff = fibra_gl::mean_abs_diff(a, b);
    eprintln!("{what}: mean abs diff {diff:.4}/255");
    assert!(diff < 0.5, "{what}: mean abs diff {diff}");
}

#[test]
fn window_screenshot_matches_the_headless_render() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let headless = render(dir.path(), "headless.png", WINDOW, &[]);
    let (w, h, window) = view(&x, dir.path(), "window.png", WINDOW, &["--no-panel"]);
    assert_eq!(
        (w, h),
        WINDOW,
        "without the panel the scene fills the window"
    );
    compare("window vs headless", &window, &headless);
    // The image is a cloth, not an empty background.
    let bg = fibra_gl::frame::background_rgba8();
    assert!(fibra_gl::frame::foreground_fraction(&window, bg, 8) > 0.2);

    // With the panel, the scene gets the rest of the window: the same as a headless render
    // of that size.
    let (pw, ph, beside) = view(&x, dir.path(), "panel.png", (640, 300), &[]);
    assert!(
        pw > 100 && pw < 640 && ph == 300,
        "scene beside the panel: {pw}x{ph}"
    );
    let headless = render(dir.path(), "headless_beside.png", (pw, ph), &[]);
    compare("window beside the panel vs headless", &beside, &headless);

    // A larger screenshot goes through the offscreen path, same camera.
    let big = render(dir.path(), "headless_big.png", (480, 360), &[]);
    let extra = ["--no-panel", "--screenshot-size", "480x360"];
    let (bw, bh, shot) = view(&x, dir.path(), "big.png", WINDOW, &extra);
    assert_eq!((bw, bh), (480, 360));
    compare("offscreen 480x360 vs headless", &shot, &big);
}

/// The viewer lit by an environment, with the physically based fiber (the panel's picker and
/// toggles start from these options): its screenshot is the headless render of the same.
#[test]
fn environment_and_pbr_in_the_window_match_the_headless_render() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let lit = [
        "--env",
        "builtin:studio",
        "--env-rotate",
        "40",
        "--pbr",
        "--shadows",
    ];
    let headless = render(dir.path(), "headless_env.png", WINDOW, &lit);
    let mut extra = vec!["--no-panel"];
    extra.extend(lit);
    let (_, _, window) = view(&x, dir.path(), "window_env.png", WINDOW, &extra);
    compare("environment window vs headless", &window, &headless);
    // The environment changes the picture (it is not the classic light's).
    let classic = render(
        dir.path(),
        "headless_classic.png",
        WINDOW,
        &["--pbr", "--shadows"],
    );
    let changed = fibra_gl::mean_abs_diff(&window, &classic);
    assert!(changed > 2.0, "the environment changes only {changed}/255");
}

#[test]
fn a_panel_parameter_change_reaches_the_gpu() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let (_, _, before) = view(&x, dir.path(), "before.png", WINDOW, &["--no-panel"]);
    // Two plies instead of three, set after the first frame through the panel's table.
    let extra = ["--no-panel", "--set", "ply_count=2"];
    let (_, _, after) = view(&x, dir.path(), "after.png", WINDOW, &extra);
    let changed = fibra_gl::mean_abs_diff(&before, &after);
    eprintln!("3 plies vs 2 plies in the window: mean abs diff {changed:.2}/255");
    assert!(
        changed > 3.0,
        "the change did not reach the image: {changed}"
    );
    // And the rebuilt cloth is the one `fibra render` draws for that yarn type.
    let mut p = fibra_model::presets::preset("cotton1").unwrap();
    p.ply_count = 2;
    let toml = dir.path().join("two_plies.toml");
    std::fs::write(&toml, fibra_io::cornell::yarn_to_toml(&p)).unwrap();
    let yarn = ["--yarn", toml.to_str().unwrap()];
    let headless = render(dir.path(), "two.png", WINDOW, &yarn);
    compare("live 2 plies vs headless 2 plies", &after, &headless);
}

#[test]
fn without_a_display_it_says_so_in_one_line() {
    for display in [None, Some(":987")] {
        let mut c = fibra();
        c.args(["view", "--frames", "2"])
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET");
        match display {
            Some(d) => c.env("DISPLAY", d),
            None => c.env_remove("DISPLAY"),
        };
        let o = c.output().unwrap();
        let line = assert_one_line_error(&o, "view without display", &["fibra render"]);
        assert!(line.contains("window"), "{line}");
    }
}

#[test]
fn bad_set_keys_fail_before_a_window_opens() {
    for (set, named) in [
        ("plies=2", "plies"),
        ("ply_count=0", "ply_count"),
        ("beta", "KEY=VALUE"),
    ] {
        let o = fibra()
            .env_remove("DISPLAY")
            .args(["view", "--frames", "3", "--set", set])
            .output()
            .unwrap();
        assert_one_line_error(&o, set, &[named]);
    }
}

/// The headless frames `range` (`A..B`) of a sequence `fibra render` draws with `anim`.
fn render_frames(
    dir: &Path,
    name: &str,
    anim: &[&str],
    range: std::ops::Range<u64>,
) -> Vec<Vec<u8>> {
    let pattern = dir.join(format!("{name}_%04d.png"));
    let o = fibra()
        .arg("render")
        .args(CAMERA)
        .args(size_args(WINDOW))
        .args(anim)
        .args(["--frame-range", &format!("{}..{}", range.start, range.end)])
        .arg("-o")
        .arg(&pattern)
        .output()
        .unwrap();
    assert!(o.status.success(), "fibra render: {}", texts(&o).1);
    range
        .map(|k| {
            fibra_gl::read_png(&dir.join(format!("{name}_{k:04}.png")))
                .unwrap()
                .2
        })
        .collect()
}

/// A `fibra view` run of an animation: `extra` says what it does and when it stops.
fn view_anim(x: &Xvfb, anim: &[&str], extra: &[&str]) -> String {
    let o = fibra()
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .arg("view")
        .args(CAMERA)
        .args(size_args(WINDOW))
        .args(["--no-vsync", "--no-panel"])
        .args(anim)
        .args(extra)
        .output()
        .unwrap();
    let stderr = texts(&o).1;
    assert!(o.status.success(), "fibra view: {stderr}");
    eprintln!("{}", stderr.trim_end());
    stderr
}

#[test]
fn the_window_shows_frame_k_as_the_headless_render_of_frame_k() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    // A moving model, a moving camera, and both.
    let wave = ["--animate", "wave", "--frames", "8"];
    let turn = ["--turntable", "8"];
    let both = ["--animate", "twist", "--turntable", "8"];
    for (what, anim, k) in [
        ("wave", &wave[..], 5),
        ("turntable", &turn[..], 3),
        ("twist+turntable", &both[..], 6),
    ] {
        let headless = render_frames(dir.path(), what, anim, 0..k + 1);
        let shot = dir.path().join(format!("{what}_window.png"));
        let at = k.to_string();
        let extra = [
            "--at",
            &at,
            "--quit-after",
            "2",
            "--screenshot",
            shot.to_str().unwrap(),
        ];
        view_anim(&x, anim, &extra);
        let (w, h, window) = fibra_gl::read_png(&shot).unwrap();
        assert_eq!((w, h), WINDOW);
        compare(
            &format!("{what}: window frame {k} vs headless frame {k}"),
            &window,
            &headless[k as usize],
        );
        // Frame k is not frame 0: the test would see a viewer that ignored the animation.
        let moved = fibra_gl::mean_abs_diff(&window, &headless[0]);
        eprintln!("{what}: window frame {k} vs headless frame 0: {moved:.2}/255");
        assert!(
            moved > 2.0,
            "{what}: frame {k} looks like frame 0 ({moved})"
        );
    }
}

#[test]
fn a_recording_is_every_frame_shown() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let anim = [
        "--animate",
        "bend",
        "--turntable",
        "6",
        "--frame-range",
        "1..5",
    ];
    // A PNG pattern: each recorded frame is the headless frame of the same number.
    let pattern = dir.path().join("rec_%04d.png");
    let err = view_anim(&x, &anim, &["--record", pattern.to_str().unwrap()]);
    assert!(err.contains("recorded 4 frames"), "{err}");
    let headless = render_frames(dir.path(), "bend", &anim[..4], 0..6);
    let mut names = common::entries(dir.path());
    names.retain(|n| n.starts_with("rec_"));
    assert_eq!(
        names,
        [
            "rec_0001.png",
            "rec_0002.png",
            "rec_0003.png",
            "rec_0004.png"
        ]
    );
    for (k, want) in headless.iter().enumerate().take(5).skip(1) {
        let (w, h, rec) = fibra_gl::read_png(&dir.path().join(format!("rec_{k:04}.png"))).unwrap();
        assert_eq!((w, h), WINDOW);
        compare(&format!("recorded frame {k} vs headless"), &rec, want);
    }
    // A GIF decodes back to the range's frame count at the view's size.
    let gif = dir.path().join("rec.gif");
    view_anim(&x, &anim, &["--record", gif.to_str().unwrap()]);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(&gif).unwrap()).unwrap();
    let (w, h) = (d.width(), d.height());
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(
        (u32::from(w), u32::from(h), frames.len()),
        (WINDOW.0, WINDOW.1, 4)
    );
    // Palette quantisation only: the first GIF frame is the first recorded PNG, nearly.
    let first = fibra_gl::read_png(&dir.path().join("rec_0001.png"))
        .unwrap()
        .2;
    let diff = fibra_gl::mean_abs_diff(&frames[0], &first);
    eprintln!("GIF frame 0 vs PNG: {diff:.2}/255");
    assert!(diff < 4.0, "{diff}");
}

#[test]
fn bad_animation_requests_fail_before_a_window_opens() {
    for (args, named) in [
        (&["--record", "x.gif"][..], "--record"),
        (
            &["--animate", "wave", "--frames", "8", "--at", "9"][..],
            "9",
        ),
        (
            &["--turntable", "8", "--frame-range", "2..20"][..],
            "--frame-range",
        ),
        (
            &["--animate", "wave", "--turntable", "8", "--frames", "6"][..],
            "8",
        ),
        (&["--animate", "wave", "--record", "x.png"][..], "pattern"),
    ] {
        let o = fibra()
            .env_remove("DISPLAY")
            .arg("view")
            .args(args)
            .output()
            .unwrap();
        assert_one_line_error(&o, &args.join(" "), &[named]);
    }
}

/// `fibra view --env` lights the window as `fibra render --env` lights its PNG (the lights,
/// their shadow maps and the ambient table uploaded with the cloth).
#[test]
fn the_window_under_an_environment_matches_the_headless_render() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().unwrap();
    let env = [
        "--env",
        "builtin:studio",
        "--env-lights",
        "4",
        "--shadows",
        "--self-shadows",
    ];
    let headless = render(dir.path(), "headless.png", WINDOW, &env);
    let mut extra = vec!["--no-panel"];
    extra.extend_from_slice(&env);
    let (_, _, window) = view(&x, dir.path(), "window.png", WINDOW, &extra);
    compare("window vs headless under the studio", &window, &headless);
    let plain = render(dir.path(), "plain.png", WINDOW, &[]);
    assert!(
        fibra_gl::mean_abs_diff(&window, &plain) > 1.0,
        "the environment changed nothing"
    );
}
