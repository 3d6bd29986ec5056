//! `fibra render` of sequences: PNG sequences, GIF and MP4 decoded back and compared with the
//! still renders; frame ranges; Ctrl-C; refusing an output that would not fit on the disk.
//! The MP4 tests need Debian's ffmpeg (scripts/test.sh installs it): without it they skip
//! loudly, and fail under CI=true.
#![allow(clippy::unwrap_used)]

mod common;

use common::{
    assert_one_line_error, entries, fibra, ok_in, render_tiny as render, run_in, texts,
    tiny_png as png, TINY_VIEW as VIEW,
};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Mean |Δ| over the RGB channels, in 1/255 units.
fn mean_rgb_diff(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (mut sum, mut n) = (0u64, 0u64);
    for (pa, pb) in a.chunks(4).zip(b.chunks(4)) {
        for c in 0..3 {
            sum += (pa[c] as i32 - pb[c] as i32).unsigned_abs() as u64;
            n += 1;
        }
    }
    sum as f64 / n as f64
}

/// Every frame of a GIF as RGBA8, decoded by the `gif` crate, with its delay.
fn gif_frames(path: &Path) -> (u16, u16, Vec<(u16, Vec<u8>)>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (d.width(), d.height());
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height, f.left, f.top), (w, h, 0, 0));
        frames.push((f.delay, f.buffer.to_vec()));
    }
    (w, h, frames)
}

fn have_ffmpeg() -> bool {
    let ok = Command::new("ffprobe")
        .arg("-version")
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("ffmpeg is required under CI=true: apt-get install ffmpeg (scripts/test.sh)");
        }
        eprintln!("SKIPPED: ffmpeg/ffprobe not found (Debian package ffmpeg)");
    }
    ok
}

#[test]
fn a_turntable_gif_decodes_to_the_still_renders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let err = render(d, &["--turntable", "6", "--fps", "10", "-o", "spin.gif"]);
    assert!(err.contains("frames 0..6 of 6"), "{err}");
    render(d, &["-o", "still.png"]);
    render(d, &["--azimuth", "180", "-o", "back.png"]);
    let (w, h, frames) = gif_frames(&d.join("spin.gif"));
    assert_eq!((w, h), (64, 48));
    assert_eq!(frames.len(), 6);
    assert!(frames.iter().all(|f| f.0 == 10), "10 fps: 10 cs a frame");
    // 256 colours per frame: within a few levels of the PNG, and far from the other stills.
    let still = png(&d.join("still.png"));
    let back = png(&d.join("back.png"));
    // (Measured: 5.5 levels at 64x48; the palette's error on fine yarn detail.)
    let first = mean_rgb_diff(&frames[0].1, &still);
    assert!(first < 8.0, "frame 0 vs the still: {first}");
    let half = mean_rgb_diff(&frames[3].1, &back);
    assert!(half < 8.0, "frame 3 vs the azimuth-180 still: {half}");
    // Against the wrong still, much further.
    let wrong = mean_rgb_diff(&frames[0].1, &back);
    assert!(
        wrong > 2.0 * first,
        "frame 0 vs the azimuth-180 still: {wrong} ({first})"
    );
    let moved = mean_rgb_diff(&frames[1].1, &still);
    assert!(
        moved > 2.0 * first,
        "frame 1 is another view: {moved} ({first})"
    );
    assert_eq!(entries(d), ["back.png", "spin.gif", "still.png"]);
}

#[test]
fn a_png_sequence_is_the_gif_frames_exactly_and_ranges_join() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("all")).unwrap();
    std::fs::create_dir(d.join("parts")).unwrap();
    render(d, &["--turntable", "6", "-o", "all/%04d.png"]);
    let names: Vec<String> = (0..6).map(|i| format!("{i:04}.png")).collect();
    assert_eq!(entries(&d.join("all")), names);
    // Two parts of a split job, numbered as in the whole sequence.
    render(
        d,
        &[
            "--turntable",
            "6",
            "--frame-range",
            "0..2",
            "-o",
            "parts/%04d.png",
        ],
    );
    render(
        d,
        &[
            "--turntable",
            "6",
            "--frame-range",
            "2..",
            "-o",
            "parts/%04d.png",
        ],
    );
    assert_eq!(entries(&d.join("parts")), names);
    for n in &names {
        assert_eq!(
            png(&d.join("all").join(n)),
            png(&d.join("parts").join(n)),
            "{n}: a range renders the same frame"
        );
    }
    // Frame 0 is the still, exactly; frame 3 the azimuth-180 still.
    render(d, &["-o", "still.png"]);
    render(d, &["--azimuth", "180", "-o", "back.png"]);
    assert_eq!(png(&d.join("all/0000.png")), png(&d.join("still.png")));
    let back = mean_rgb_diff(&png(&d.join("all/0003.png")), &png(&d.join("back.png")));
    assert!(back < 0.05, "frame 3 vs the azimuth-180 still: {back}");
    assert_ne!(png(&d.join("all/0001.png")), png(&d.join("still.png")));
}

#[test]
fn an_mp4_decodes_to_the_still_render() {
    if !have_ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(d, &["--turntable", "8", "--fps", "12", "-o", "spin.mp4"]);
    render(d, &["-o", "still.png"]);
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,pix_fmt,nb_read_frames,r_frame_rate",
        ])
        .args(["-of", "default=noprint_wrappers=1"])
        .arg(d.join("spin.mp4"))
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout).to_string();
    for want in [
        "codec_name=h264",
        "width=64",
        "height=48",
        "pix_fmt=yuv420p",
        "r_frame_rate=12/1",
        "nb_read_frames=8",
    ] {
        assert!(info.contains(want), "{want} in {info}");
    }
    let first = d.join("first.png");
    let st = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(d.join("spin.mp4"))
        .args(["-frames:v", "1", "-pix_fmt", "rgba"])
        .arg(&first)
        .status()
        .unwrap();
    assert!(st.success());
    let still = png(&d.join("still.png"));
    let diff = mean_rgb_diff(&png(&first), &still);
    // H.264 at CRF 18 with 4:2:0 chroma on 64x48 pixels of fine yarn (measured: 10.1 levels;
    // FLIP 0.11, and 0.105 at 160x120, where the picture looks the same, only softer).
    assert!(diff < 14.0, "frame 0 vs the still: {diff}");
    // A wrong frame is much further away.
    let second = d.join("second.png");
    Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(d.join("spin.mp4"))
        .args([
            "-vf",
            "select=eq(n\\,2)",
            "-frames:v",
            "1",
            "-pix_fmt",
            "rgba",
        ])
        .arg(&second)
        .status()
        .unwrap();
    let other = mean_rgb_diff(&png(&second), &still);
    assert!(
        other > 2.0 * diff,
        "frame 2 vs the still: {other} (frame 0: {diff})"
    );
}

#[test]
fn without_ffmpeg_an_mp4_is_one_line_naming_the_package() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["render", "--turntable", "4", "-o", "spin.mp4"];
    args.extend_from_slice(&VIEW);
    let out = fibra()
        .current_dir(dir.path())
        .env("PATH", dir.path())
        .args(&args)
        .output()
        .unwrap();
    let line = assert_one_line_error(&out, "no ffmpeg", &["ffmpeg", "Debian package"]);
    assert!(line.contains("`ffmpeg`"), "{line}");
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn bad_sequence_requests_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--turntable", "4", "-o", "one.png"],
            &["4 frames", "%04d", "one.png"],
        ),
        (&["--turntable", "4", "-o", "x.avi"], &["x.avi", ".mp4"]),
        (
            &["--turntable", "4", "--frame-range", "3..9", "-o", "a.gif"],
            &["3..9", "4 frames"],
        ),
        (
            &["--turntable", "4", "--frame-range", "2..2", "-o", "a.gif"],
            &["2..2"],
        ),
        (
            &["--turntable", "4", "--fps", "0", "-o", "a.gif"],
            &["--fps"],
        ),
        (&["--turntable", "1", "-o", "a.gif"], &["--turntable"]),
        (
            &["--turntable", "4", "-o", "no/such/%04d.png"],
            &["no/such"],
        ),
        (
            &["--turntable", "4", "--width", "65", "-o", "a.mp4"],
            &["even", "65x48"],
        ),
    ];
    for (extra, names) in cases {
        let mut args = vec!["render", "--height", "48", "--msaa", "1"];
        if !extra.contains(&"--width") {
            args.extend_from_slice(&["--width", "64"]);
        }
        args.extend_from_slice(extra);
        let out = run_in(d, &args);
        assert_one_line_error(&out, &format!("{extra:?}"), names);
        assert!(entries(d).is_empty(), "{extra:?}: {:?}", entries(d));
    }
}

#[test]
fn an_output_that_would_not_fit_is_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 100 frames of 64x48 PNG: at most 100 × 12 KiB; 200 kB free is too little.
    let mut args = vec!["render", "--turntable", "100", "-o", "%04d.png"];
    args.extend_from_slice(&VIEW);
    let out = fibra()
        .current_dir(d)
        .env("FIBRA_FREE_BYTES", "200000")
        .args(&args)
        .output()
        .unwrap();
    let line = assert_one_line_error(&out, "disk full", &["would need about", "0.2 MB", "free"]);
    assert!(line.contains("100 frames of 64x48"), "{line}");
    assert!(entries(d).is_empty());
    // With room, the same job runs.
    let out = fibra()
        .current_dir(d)
        .env("FIBRA_FREE_BYTES", "100000000")
        .args(["render", "--turntable", "3", "-o", "%04d.png"])
        .args(VIEW)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", texts(&out).1);
    assert_eq!(entries(d).len(), 3);
}

#[test]
fn generate_refuses_an_export_that_would_not_fit_with_a_close_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    common::knit_sample(d);
    for ext in ["obj", "ply", "bcc", "usda", "txt"] {
        let name = format!("g.{ext}");
        let gen = ["generate", "knit.bcc", "-o", &name, "--fibers-per-ply", "3"];
        let (_, err) = ok_in(d, &gen);
        let real = std::fs::metadata(d.join(&name)).unwrap().len();
        std::fs::remove_file(d.join(&name)).unwrap();
        let _ = std::fs::remove_file(d.join("g.xml"));
        // The estimate lies between the real size and twice it: half the real size is refused,
        // twice the real size is taken.
        let half = (real / 2).to_string();
        let out = fibra()
            .current_dir(d)
            .env("FIBRA_FREE_BYTES", &half)
            .args(gen)
            .output()
            .unwrap();
        assert_one_line_error(&out, &name, &["would need about", "fiber vertices", &name]);
        assert_eq!(entries(d), ["knit.bcc"], "{name}: nothing written");
        let twice = (real * 2).to_string();
        let out = fibra()
            .current_dir(d)
            .env("FIBRA_FREE_BYTES", &twice)
            .args(gen)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {} (real {real} bytes; {err})",
            texts(&out).1
        );
        std::fs::remove_file(d.join(&name)).unwrap();
        let _ = std::fs::remove_file(d.join("g.xml"));
    }
}

/// Start a long sequence, wait until `ready` holds in its folder, then Ctrl-C it.
#[cfg(unix)]
fn interrupt(dir: &Path, out: &str, ready: impl Fn(&[String]) -> bool) -> std::process::Output {
    let mut child = fibra()
        .current_dir(dir)
        .args(["render", "--turntable", "5000", "-o", out])
        .args(VIEW)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !ready(&entries(dir)) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{out}: never ready"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "{out}: fibra ended early"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let t = Instant::now();
    let o = child.wait_with_output().unwrap();
    assert!(t.elapsed() < Duration::from_secs(10), "stops promptly");
    o
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_finished_png_frames() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = interrupt(d, "%05d.png", |e| e.iter().any(|n| n == "00002.png"));
    let line = assert_one_line_error(&out, "interrupted", &["interrupted", "kept", "%05d.png"]);
    let left = entries(d);
    assert!(left.len() >= 3 && left.len() < 5000, "{line}: {left:?}");
    for (i, n) in left.iter().enumerate() {
        assert_eq!(
            n,
            &format!("{i:05}.png"),
            "only complete frames, in order: {left:?}"
        );
        png(&d.join(n));
    }
    assert!(
        line.contains(&format!("{} finished frames", left.len())),
        "{line}"
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_leaves_no_half_written_video() {
    let mut outs = vec!["spin.gif"];
    if have_ffmpeg() {
        outs.push("spin.mp4");
    }
    for out in outs {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let o = interrupt(d, out, |e| e.iter().any(|n| n.contains(".tmp-")));
        assert_one_line_error(&o, out, &["interrupted", "nothing written", out]);
        assert!(entries(d).is_empty(), "{out}: left {:?}", entries(d));
    }
}

fn foreground(rgba: &[u8]) -> f64 {
    fibra_gl::frame::foreground_fraction(rgba, fibra_gl::frame::background_rgba8(), 8)
}

#[test]
fn a_dolly_runs_from_the_framed_view_into_the_close_up() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(d, &["--dolly", "5", "--dolly-to", "0.2", "-o", "%d.png"]);
    render(d, &["-o", "still.png"]);
    render(d, &["--zoom", "0.2", "-o", "close.png"]);
    let frames: Vec<Vec<u8>> = (0..5).map(|i| png(&d.join(format!("{i}.png")))).collect();
    assert_eq!(
        frames[0],
        png(&d.join("still.png")),
        "frame 0 is the framed still"
    );
    assert_eq!(
        frames[4],
        png(&d.join("close.png")),
        "the last is the close-up"
    );
    // Halfway (eased s = 0.5) the distance is the geometric mean: zoom √0.2.
    render(d, &["--zoom", "0.4472136", "-o", "half.png"]);
    let half = mean_rgb_diff(&frames[2], &png(&d.join("half.png")));
    assert!(half < 0.1, "frame 2 is the √0.2 zoom: {half}");
    // The frames between are other views.
    assert!(mean_rgb_diff(&frames[1], &frames[0]) > 1.0);
    assert!(mean_rgb_diff(&frames[3], &frames[4]) > 1.0);
    // Far out, the whole model shows (background at the edges); at the end it fills the view.
    assert!(foreground(&frames[0]) < 0.9);
    let edge_fg = |f: &[u8]| {
        let row = |y: usize| f[y * 64 * 4..(y + 1) * 64 * 4].to_vec();
        foreground(&[row(0), row(47)].concat())
    };
    assert!(edge_fg(&frames[0]) < 0.05, "{}", edge_fg(&frames[0]));
    assert!(edge_fg(&frames[4]) > 0.5, "{}", edge_fg(&frames[4]));
}

/// Three keys the stills can be placed at: the front (azimuth 0), 30° up, and behind.
const PATH: &str = "# time  eye  target  up  fov\n\
    0.0   0 0 20        0 0 0   0 1 0  30\n\
    0.5   0 10 17.32051 0 0 0   0 1 0  30\n\
    1.0   0 0 -20       0 0 0   0 1 0  30\n";

#[test]
fn a_camera_path_passes_through_its_keys() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("path.txt"), PATH).unwrap();
    let err = render(
        d,
        &["--camera-path", "path.txt", "--fps", "4", "-o", "%d.png"],
    );
    assert!(
        err.contains("frames 0..5 of 5"),
        "t = 0, 0.25 .. 1 at 4 fps: {err}"
    );
    let still = |extra: &[&str], name: &str| {
        let mut a = vec!["--target", "0,0,0", "--distance", "20", "-o", name];
        a.extend_from_slice(extra);
        render(d, &a);
        png(&d.join(name))
    };
    let front = still(&[], "front.png");
    let up = still(&["--elevation", "30"], "up.png");
    let back = still(&["--azimuth", "180"], "back.png");
    let f: Vec<Vec<u8>> = (0..5).map(|i| png(&d.join(format!("{i}.png")))).collect();
    assert_eq!(f[0], front, "key 0 is the front still exactly");
    let at_up = mean_rgb_diff(&f[2], &up);
    let at_back = mean_rgb_diff(&f[4], &back);
    assert!(at_up < 0.1, "key 1 (t = 0.5) is the 30° still: {at_up}");
    assert!(at_back < 0.1, "key 2 (t = 1) is the back still: {at_back}");
    // Between the keys the camera is elsewhere.
    for (i, other) in [(1, &front), (1, &up), (3, &up), (3, &back)] {
        let diff = mean_rgb_diff(&f[i], other);
        assert!(diff > 1.0, "frame {i} sits between keys: {diff}");
    }
    // Bad files are one line naming the file and the line.
    std::fs::write(d.join("bad.txt"), "0 0 0 20 0 0 0\n0 0 0 19 0 0\n").unwrap();
    let out = run_in(d, &["render", "--camera-path", "bad.txt", "-o", "x.gif"]);
    assert_one_line_error(&out, "bad path", &["line 2", "bad.txt"]);
    assert!(!d.join("x.gif").exists());
}
