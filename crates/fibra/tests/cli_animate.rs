//! Animated input through `fibra render`: built-in deformations, sequences of BCC frames (a
//! folder, a glob, a printf pattern), OBJ sequences driving a knit, and frames whose counts
//! differ from the first.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use common::{
    assert_one_line_error, entries, ok_in, render_tiny as render, run_in, sample_knit,
    tiny_png as png, TINY_VIEW as VIEW,
};
use fibra_io::bcc::{read_bcc, write_bcc};
use std::path::Path;

fn mean_diff(a: &[u8], b: &[u8]) -> f64 {
    fibra_gl::mean_abs_diff(a, b)
}

/// Byte-identical images (without printing them when they are not).
fn same(a: &[u8], b: &[u8], what: &str) {
    assert!(
        a == b,
        "{what}: images differ, mean |Δ| {}",
        mean_diff(a, b)
    );
}

#[test]
fn built_in_deformations_start_at_rest_move_and_repeat() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(
        d,
        &["--azimuth", "40", "--elevation", "20", "-o", "still.png"],
    );
    let still = png(&d.join("still.png"));
    for kind in ["wave", "stretch", "twist", "bend"] {
        let pat = format!("{kind}_%d.png");
        let view = ["--azimuth", "40", "--elevation", "20"];
        let mut a = vec!["--animate", kind, "--frames", "4", "-o", &pat];
        a.extend_from_slice(&view);
        let err = render(d, &a);
        assert!(err.contains("frames 0..4 of 4"), "{err}");
        let f: Vec<Vec<u8>> = (0..4)
            .map(|i| png(&d.join(format!("{kind}_{i}.png"))))
            .collect();
        if kind != "wave" {
            // sin 0 = 0: the rest pose, the still exactly.
            same(&f[0], &still, &format!("{kind}: frame 0 is the still"));
        }
        let moved = mean_diff(&f[1], &f[0]);
        assert!(moved > 0.5, "{kind}: frame 1 moves: {moved}");
        // Deterministic: the same options give the same frames.
        let again = format!("{kind}_again_%d.png");
        let mut a = vec!["--animate", kind, "--frames", "4", "-o", &again];
        a.extend_from_slice(&view);
        render(d, &a);
        for (i, fi) in f.iter().enumerate() {
            same(fi, &png(&d.join(format!("{kind}_again_{i}.png"))), kind);
        }
    }
    // --period: a cycle of 4 frames brings frame 4 back to frame 0 (sin 2π is -2e-7 in f32,
    // not 0: within rounding).
    render(
        d,
        &[
            "--animate",
            "bend",
            "--frames",
            "5",
            "--period",
            "4",
            "--amplitude",
            "0.8",
            "-o",
            "p_%d.png",
        ],
    );
    let back = mean_diff(&png(&d.join("p_4.png")), &png(&d.join("p_0.png")));
    assert!(back < 0.05, "frame 4 is frame 0 again: {back}");
    assert!(mean_diff(&png(&d.join("p_1.png")), &png(&d.join("p_0.png"))) > 0.5);
}

/// The knit sample, translated by `k · dx` along x, as `name`.
fn shifted(dir: &Path, base: &Path, name: &str, k: usize, drop_curve: bool, drop_point: bool) {
    let mut m = read_bcc(base).unwrap();
    for c in &mut m.curves {
        for p in &mut c.points {
            p[0] += 0.4 * k as f32;
            p[2] += 0.1 * (p[0] * k as f32).sin();
        }
    }
    if drop_curve {
        m.curves.pop();
    }
    if drop_point {
        // Same totals, another split: a point moves from curve 1 to curve 0.
        let p = m.curves[1].points.pop().unwrap();
        m.curves[0].points.push(p);
    }
    write_bcc(&dir.join(name), &m).unwrap();
}

/// A fixed camera and yarn radius, so each frame of a sequence is the still of its file.
const FIXED: [&str; 6] = [
    "--target",
    "0,0,0",
    "--distance",
    "24",
    "--yarn-radius",
    "0.16",
];

#[test]
fn bcc_sequences_render_each_frame_as_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "base.bcc", 4, 3);
    std::fs::create_dir(d.join("anim")).unwrap();
    for k in 0..3 {
        shifted(
            d,
            &d.join("base.bcc"),
            &format!("anim/frame_{k:04}.bcc"),
            k,
            false,
            false,
        );
    }
    let mut frames_of = Vec::new();
    for (spec, out) in [
        ("anim", "dir_%d.png"),
        ("anim/frame_*.bcc", "glob_%d.png"),
        ("anim/frame_%04d.bcc", "printf_%d.png"),
    ] {
        let mut a = vec![spec, "-o", out];
        a.extend_from_slice(&FIXED);
        let err = render(d, &a);
        assert!(err.contains("frames 0..3 of 3"), "{spec}: {err}");
        let f: Vec<Vec<u8>> = (0..3)
            .map(|i| png(&d.join(out.replace("%d", &i.to_string()))))
            .collect();
        frames_of.push(f);
    }
    for k in 0..3 {
        same(&frames_of[0][k], &frames_of[1][k], "folder and glob alike");
        same(
            &frames_of[0][k],
            &frames_of[2][k],
            "folder and printf pattern alike",
        );
    }
    // Built from scratch (--no-coherence) each frame is its file's still, byte for byte. Posed
    // from the frame before (the default), its yarns' frames are carried rather than built
    // again, equal to the last bits. That rounds some pixels to the next level (the tangent's
    // bulge between vertices follows the frame's turning, yarn_eval.glsl: 12 and 29 of 3072
    // at frames 1 and 2), and the halo's per-pixel draws (yarn.frag.glsl sparse_alpha,
    // some_samples) may flip a few (2 and 8 off by more than one level). At most 1 % may be
    // off by more than one level, and nothing else may differ.
    let mut fresh = vec!["anim", "-o", "fresh_%d.png", "--no-coherence"];
    fresh.extend_from_slice(&FIXED);
    render(d, &fresh);
    for k in 0..3 {
        let name = format!("still_{k}.png");
        let file = format!("anim/frame_{k:04}.bcc");
        let mut a = vec![file.as_str(), "-o", &name];
        a.extend_from_slice(&FIXED);
        render(d, &a);
        let still = png(&d.join(&name));
        same(
            &png(&d.join(format!("fresh_{k}.png"))),
            &still,
            &format!("frame {k} built from scratch is its file's still"),
        );
        let posed = &frames_of[0][k];
        // Pixels off by more than `levels` in some channel.
        let off_by_more = |levels: u8| {
            posed
                .chunks(4)
                .zip(still.chunks(4))
                .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > levels))
                .count()
        };
        let (differ, flipped) = (off_by_more(0), off_by_more(1));
        println!(
            "frame {k}: {differ} pixels differ posed from the frame before, {flipped} by more \
             than one level"
        );
        assert!(
            flipped * 100 <= posed.len() / 4 && mean_diff(posed, &still) < 0.15,
            "frame {k} posed from the frame before is its file's still but for a few pixels: \
             {differ} differ, {flipped} by more than one level, mean |Δ| {}",
            mean_diff(posed, &still)
        );
    }
    assert!(
        mean_diff(&frames_of[0][0], &frames_of[0][1]) > 1.0,
        "frame 1 moved"
    );
    // A GIF from a sequence, too.
    let mut a = vec!["anim/frame_*.bcc", "-o", "seq.gif"];
    a.extend_from_slice(&FIXED);
    render(d, &a);
    assert!(d.join("seq.gif").is_file());
}

#[test]
fn frames_whose_counts_differ_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "base.bcc", 4, 3);
    std::fs::create_dir(d.join("a")).unwrap();
    std::fs::create_dir(d.join("b")).unwrap();
    let base = d.join("base.bcc");
    let curves = read_bcc(&base).unwrap().curves.len();
    let points: usize = read_bcc(&base)
        .unwrap()
        .curves
        .iter()
        .map(|c| c.points.len())
        .sum();
    for k in 0..3 {
        shifted(d, &base, &format!("a/f{k}.bcc"), k, k == 2, false);
        shifted(d, &base, &format!("b/f{k}.bcc"), k, false, k == 1);
    }
    let mut args = vec!["render", "a", "-o", "x_%d.png"];
    args.extend_from_slice(&VIEW);
    let out = run_in(d, &args);
    let fewer = curves - 1;
    let line = assert_one_line_error(
        &out,
        "a curve less",
        &[
            "frame 2",
            "f2.bcc",
            &format!("{fewer} curves"),
            &format!("{curves} curves"),
        ],
    );
    assert!(line.contains(&points.to_string()), "{line}");
    let mut args = vec!["render", "b", "-o", "y.gif"];
    args.extend_from_slice(&VIEW);
    let out = run_in(d, &args);
    assert_one_line_error(
        &out,
        "a point less",
        &["frame 1", "f1.bcc", "curve 0 has", "frame 0's has"],
    );
    // A GIF is never half-written; PNG frames before the bad one are kept.
    let left: Vec<String> = entries(d)
        .into_iter()
        .filter(|n| n.ends_with(".png") || n.ends_with(".gif") || n.contains(".tmp"))
        .collect();
    assert_eq!(left, ["x_0.png", "x_1.png"]);
    // Empty patterns are one line too.
    let out = run_in(d, &["render", "nothing_*.bcc", "-o", "z.gif"]);
    assert_one_line_error(&out, "no frames", &["no frames", "nothing_*.bcc"]);
}

/// A 6 × 4 cm quad with UVs in metres, moved by `dx` and with its corner lifted by `dz`;
/// `extra` adds a vertex (a frame of another topology).
fn quad_obj(dir: &Path, name: &str, dx: f32, dz: f32, extra: bool) {
    let mut text = format!(
        "v {} 0 0\nv {} 0 0\nv {} 0.04 {dz}\nv {} 0.04 0\nvt 0 0\nvt 0.06 0\nvt 0.06 0.04\nvt 0 0.04\nf 1/1 2/2 3/3 4/4\n",
        dx,
        0.06 + dx,
        0.06 + dx,
        dx
    );
    if extra {
        text.push_str("v 0.03 -0.02 0\nvt 0.03 -0.02\nf 1/1 5/5 2/2\n");
    }
    std::fs::write(dir.join(name), text).unwrap();
}

const MESH_VIEW: [&str; 4] = ["--target", "0.04,0.02,0", "--distance", "0.25"];

#[test]
fn an_obj_sequence_moves_a_knit_of_its_first_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("m")).unwrap();
    quad_obj(d, "m/q_0.obj", 0.0, 0.0, false);
    quad_obj(d, "m/q_1.obj", 0.01, 0.0, false);
    quad_obj(d, "m/q_2.obj", 0.0, 0.03, false);
    let mut a = vec!["m/q_%d.obj", "-o", "k_%d.png"];
    a.extend_from_slice(&MESH_VIEW);
    let err = render(d, &a);
    assert!(err.contains("frames 0..3 of 3"), "{err}");
    let f: Vec<Vec<u8>> = (0..3).map(|i| png(&d.join(format!("k_{i}.png")))).collect();
    // Frame 0 is the knit of q_0 exactly; frame 1 (moved 1 cm) the knit of q_1 within float
    // rounding of the re-evaluated embedding.
    for (k, tol) in [(0usize, 0.0), (1, 0.3)] {
        let name = format!("still_{k}.png");
        let file = format!("m/q_{k}.obj");
        let mut a = vec![file.as_str(), "-o", &name];
        a.extend_from_slice(&MESH_VIEW);
        render(d, &a);
        let diff = mean_diff(&f[k], &png(&d.join(&name)));
        assert!(diff <= tol, "frame {k} vs the knit of its mesh: {diff}");
    }
    assert!(mean_diff(&f[1], &f[0]) > 1.0, "frame 1 moved");
    assert!(mean_diff(&f[2], &f[0]) > 0.5, "frame 2 lifted its corner");
    // A frame of another topology is one line naming it and the counts.
    quad_obj(d, "m/q_3.obj", 0.0, 0.0, true);
    let mut args = vec!["render", "m/q_*.obj", "-o", "bad.gif"];
    args.extend_from_slice(&VIEW);
    let out = run_in(d, &args);
    assert_one_line_error(
        &out,
        "topology",
        &["frame 3", "q_3.obj", "5 vertices", "4 vertices"],
    );
    assert!(!d.join("bad.gif").exists());
}

/// An OBJ without its comment lines (the header names the command and frame).
fn obj_body(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn generate_writes_a_file_per_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "base.bcc", 4, 3);
    std::fs::create_dir(d.join("anim")).unwrap();
    std::fs::create_dir(d.join("out")).unwrap();
    for k in 0..3 {
        shifted(
            d,
            &d.join("base.bcc"),
            &format!("anim/f_{k}.bcc"),
            k,
            false,
            false,
        );
    }
    let detail = ["--fibers-per-ply", "2", "--yarn-radius", "0.16"];
    let mut a = vec!["generate", "anim/f_*.bcc", "-o", "out/g_%02d.obj"];
    a.extend_from_slice(&detail);
    ok_in(d, &a);
    assert_eq!(
        entries(&d.join("out")),
        ["g_00.obj", "g_01.obj", "g_02.obj"]
    );
    // Without temporal coherence every frame is the export of its own file; with it (the
    // default) only frame 0, the rest pose: later frames keep frame 0's fiber phases.
    let mut a = vec![
        "generate",
        "anim/f_*.bcc",
        "--no-coherence",
        "-o",
        "out/n_%02d.obj",
    ];
    a.extend_from_slice(&detail);
    ok_in(d, &a);
    for k in 0..3 {
        let file = format!("anim/f_{k}.bcc");
        let mut a = vec!["generate", file.as_str(), "-o", "one.obj"];
        a.extend_from_slice(&detail);
        ok_in(d, &a);
        let one = obj_body(&d.join("one.obj"));
        assert!(
            obj_body(&d.join(format!("out/n_{k:02}.obj"))) == one,
            "--no-coherence: frame {k} is the export of its file"
        );
        assert_eq!(
            obj_body(&d.join(format!("out/g_{k:02}.obj"))) == one,
            k == 0,
            "coherent frame {k} against its file's export"
        );
    }
    assert!(obj_body(&d.join("out/g_00.obj")) != obj_body(&d.join("out/g_01.obj")));
    // A built-in deformation, and a range of it.
    let mut a = vec![
        "generate",
        "base.bcc",
        "--animate",
        "twist",
        "--frames",
        "4",
    ];
    a.extend_from_slice(&[
        "--frame-range",
        "2..",
        "-o",
        "t_%d.obj",
        "--fibers-per-ply",
        "2",
    ]);
    ok_in(d, &a);
    assert!(d.join("t_2.obj").is_file() && d.join("t_3.obj").is_file());
    assert!(!d.join("t_0.obj").exists() && !d.join("t_1.obj").exists());
    // An animation to one file, and an output that would not fit, are one line.
    let out = run_in(
        d,
        &["generate", "base.bcc", "--animate", "wave", "-o", "one.ply"],
    );
    assert_one_line_error(&out, "one file", &["48 frames", "%04d", "one.ply"]);
    let real = std::fs::metadata(d.join("out/g_00.obj")).unwrap().len();
    let mut a = vec!["generate", "anim", "-o", "big_%d.obj"];
    a.extend_from_slice(&detail);
    let out = common::fibra()
        .current_dir(d)
        .env("FIBRA_FREE_BYTES", (real * 2).to_string())
        .args(&a)
        .output()
        .unwrap();
    assert_one_line_error(
        &out,
        "three frames in room for two",
        &["3 frames", "would need about"],
    );
    assert!(!d.join("big_0.obj").exists());
}

/// The time samples of a `points.timeSamples` or `extent.timeSamples` block: (time, one
/// string per `(x, y, z)` tuple).
fn usda_samples(text: &str, key: &str) -> Vec<(u64, Vec<String>)> {
    let start = text.find(key).unwrap_or_else(|| panic!("{key}")) + key.len();
    let body = &text[start..start + text[start..].find("\n    }").unwrap()];
    body.split("]")
        .filter_map(|s| {
            let (t, arr) = s.split_once(": [")?;
            let t = t.trim_start_matches([',', '\n', ' ']).trim().parse().ok()?;
            let tuples = arr
                .split(')')
                .filter_map(|p| p.split_once('(').map(|(_, v)| v.trim().to_string()))
                .collect();
            Some((t, tuples))
        })
        .collect()
}

#[test]
fn generate_writes_one_time_sampled_usd_of_an_animation() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "base.bcc", 4, 3);
    let detail = ["--fibers-per-ply", "2", "--yarn-radius", "0.16"];
    let mut a = vec![
        "generate",
        "base.bcc",
        "--animate",
        "wave",
        "--frames",
        "3",
        "--fps",
        "12",
        "-o",
        "anim.usda",
    ];
    a.extend_from_slice(&detail);
    ok_in(d, &a);
    assert_eq!(
        entries(d),
        ["anim.usda", "base.bcc"],
        "one file, nothing left beside it"
    );
    let text = std::fs::read_to_string(d.join("anim.usda")).unwrap();
    for want in [
        "startTimeCode = 0\n",
        "endTimeCode = 2\n",
        "timeCodesPerSecond = 12\n",
        "framesPerSecond = 12\n",
    ] {
        assert!(text.contains(want), "{want:?}");
    }
    let counts = common::usda_counts_of_animation(&text);
    let total: usize = counts.iter().sum();
    let samples = usda_samples(&text, "point3f[] points.timeSamples = {");
    assert_eq!(samples.iter().map(|s| s.0).collect::<Vec<_>>(), [0, 1, 2]);
    for (t, pts) in &samples {
        assert_eq!(
            pts.len(),
            total,
            "frame {t}: every frame has the first's vertices"
        );
    }
    assert!(
        samples[0].1 != samples[1].1 && samples[1].1 != samples[2].1,
        "the points move"
    );
    let extents = usda_samples(&text, "float3[] extent.timeSamples = {");
    assert_eq!(extents.len(), 3);
    assert!(extents.iter().all(|(_, e)| e.len() == 2));
    // Each sample is that frame's export on its own (the same vertices, the same text).
    let mut a = vec![
        "generate",
        "base.bcc",
        "--animate",
        "wave",
        "--frames",
        "3",
        "--frame-range",
        "1..2",
        "-o",
        "f_%d.obj",
    ];
    a.extend_from_slice(&detail);
    ok_in(d, &a);
    let obj: Vec<String> = std::fs::read_to_string(d.join("f_1.obj"))
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|v| v.split(' ').collect::<Vec<_>>().join(", "))
        .collect();
    assert!(obj == samples[1].1, "sample 1 is frame 1's export");
    // A BCC sequence and a range: time codes are the frame numbers.
    std::fs::create_dir(d.join("anim")).unwrap();
    for k in 0..3 {
        shifted(
            d,
            &d.join("base.bcc"),
            &format!("anim/f_{k}.bcc"),
            k,
            false,
            false,
        );
    }
    let mut a = vec![
        "generate",
        "anim",
        "--frame-range",
        "1..3",
        "-o",
        "seq.usda",
    ];
    a.extend_from_slice(&detail);
    ok_in(d, &a);
    let text = std::fs::read_to_string(d.join("seq.usda")).unwrap();
    assert!(text.contains("startTimeCode = 1\n") && text.contains("endTimeCode = 2\n"));
    let samples = usda_samples(&text, "point3f[] points.timeSamples = {");
    assert_eq!(samples.iter().map(|s| s.0).collect::<Vec<_>>(), [1, 2]);
    // Without coherence the vertex counts change as the yarns stretch: refused in one line,
    // and no file is left.
    let mut a = vec![
        "generate",
        "base.bcc",
        "--animate",
        "stretch",
        "--frames",
        "3",
        "--no-coherence",
        "-o",
        "bad.usda",
    ];
    a.extend_from_slice(&detail);
    let out = run_in(d, &a);
    assert_one_line_error(&out, "counts change", &["frame 1", "vertices", "bad.usda"]);
    assert!(!d.join("bad.usda").exists());
}

#[test]
fn rest_pose_file_sets_the_phases_and_must_match_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sample_knit(d, "base.bcc", 4, 3);
    sample_knit(d, "other.bcc", 3, 3);
    shifted(d, &d.join("base.bcc"), "bent.bcc", 2, false, false);
    let detail = ["--fibers-per-ply", "2", "--yarn-radius", "0.16"];
    let gen = |extra: &[&str], out: &str| {
        let mut a = vec!["generate", "base.bcc", "--animate", "bend", "--frames", "3"];
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--frame-range", "1..2", "-o", out]);
        a.extend_from_slice(&detail);
        ok_in(d, &a);
    };
    gen(&[], "a_%d.obj");
    // The undeformed model is the default rest pose: naming it changes nothing.
    gen(&["--rest", "base.bcc"], "b_%d.obj");
    assert!(obj_body(&d.join("a_1.obj")) == obj_body(&d.join("b_1.obj")));
    // Another rest pose: other arc lengths, so other fiber phases on the same frame.
    gen(&["--rest", "bent.bcc"], "c_%d.obj");
    assert!(obj_body(&d.join("a_1.obj")) != obj_body(&d.join("c_1.obj")));
    let out = run_in(
        d,
        &[
            "generate",
            "base.bcc",
            "--animate",
            "bend",
            "--rest",
            "other.bcc",
            "-o",
            "x.usda",
        ],
    );
    assert_one_line_error(
        &out,
        "rest topology",
        &["rest pose", "other.bcc", "frame 0"],
    );
    assert!(!d.join("x.usda").exists());
}
