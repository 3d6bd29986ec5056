//! Bad input files and bad arguments: `fibra` answers with status 1 and one line
//! `error: ... PATH`, never a panic or a backtrace, and leaves no output nor temporary file.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_one_line_error, entries, knit_sample, run_in};
use std::path::{Path, PathBuf};

/// A BCC header (info "broken") with the given fields.
fn header(magic: &[u8; 3], byte_count: u8, curves: u64, points: u64) -> Vec<u8> {
    let mut h = magic.to_vec();
    h.extend_from_slice(&[byte_count, b'C', b'0', 3, 1]);
    h.extend_from_slice(&curves.to_le_bytes());
    h.extend_from_slice(&points.to_le_bytes());
    let mut info = [0u8; 40];
    info[..6].copy_from_slice(b"broken");
    h.extend_from_slice(&info);
    h
}

/// Appends one curve (its signed count, then the points).
fn with_curve(mut b: Vec<u8>, count: i32, points: &[[f32; 3]]) -> Vec<u8> {
    b.extend_from_slice(&count.to_le_bytes());
    for v in points.iter().flatten() {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

const P3: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [2.0, 0.0, 0.5]];

fn good(curves: u64, points: u64) -> Vec<u8> {
    header(b"BCC", 0x44, curves, points)
}

/// Every kind of broken model, written into `dir`: (label, path).
fn broken_models(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let valid = with_curve(good(1, 3), 3, &P3);
    let files: Vec<(&str, &str, Vec<u8>)> = vec![
        (
            "wrong magic",
            "magic.bcc",
            with_curve(header(b"BCX", 0x44, 1, 3), 3, &P3),
        ),
        (
            "byte count 0x48",
            "bytes.bcc",
            with_curve(header(b"BCC", 0x48, 1, 3), 3, &P3),
        ),
        (
            "counts disagree with size",
            "size.bcc",
            with_curve(good(2, 5), 3, &P3),
        ),
        (
            "curve count 2^63",
            "huge.bcc",
            with_curve(good(1 << 63, 3), 3, &P3),
        ),
        (
            "NaN coordinate",
            "nan.bcc",
            with_curve(good(1, 3), 3, &[P3[0], [f32::NAN, 0.0, 0.0], P3[2]]),
        ),
        (
            "one-point curve",
            "one.bcc",
            with_curve(with_curve(good(2, 4), 3, &P3), 1, &P3[..1]),
        ),
        (
            "truncated file",
            "cut.bcc",
            valid[..valid.len() - 7].to_vec(),
        ),
        ("empty file", "empty.bcc", Vec::new()),
        (
            "text curves with garbage",
            "garbage.txt",
            b"0 0 0\n1 1 1\nthis is not a point\n".to_vec(),
        ),
        (
            "neither BCC nor text",
            "binary.model",
            vec![0xff, 0xfe, 0x00, 0x12],
        ),
        (
            "coordinates too large",
            "far.txt",
            b"0 0 0\n3e38 0 0\n".to_vec(),
        ),
    ];
    let mut v: Vec<(&str, PathBuf)> = files
        .into_iter()
        .map(|(label, name, bytes)| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            (label, p)
        })
        .collect();
    let folder = dir.join("folder.bcc");
    std::fs::create_dir(&folder).unwrap();
    v.push(("a directory", folder));
    v.push(("a missing file", dir.join("missing.bcc")));
    v
}

#[test]
fn broken_models_give_one_line_errors_naming_the_file_and_no_output() {
    let inputs = tempfile::tempdir().unwrap();
    let models = broken_models(inputs.path());
    let before = entries(inputs.path());
    for (label, model) in &models {
        let m = model.to_str().unwrap();
        let info = run_in(inputs.path(), &["info", m]);
        let line = assert_one_line_error(&info, &format!("info, {label}"), &[m]);
        // The path comes last, once: the cause is not repeated after it.
        assert!(line.ends_with(m), "{label}: {line}");
        assert_eq!(line.matches(m).count(), 1, "{label}: {line}");
        for ext in ["ply", "obj"] {
            let out = tempfile::tempdir().unwrap();
            let target = out.path().join(format!("out.{ext}"));
            let gen = run_in(out.path(), &["generate", m, "-o", target.to_str().unwrap()]);
            let line = assert_one_line_error(&gen, &format!("generate .{ext}, {label}"), &[m]);
            assert!(line.ends_with(m), "{label}: {line}");
            assert!(entries(out.path()).is_empty(), "{label}: output left");
        }
    }
    assert_eq!(entries(inputs.path()), before, "inputs untouched");
}

/// Runs `fibra generate knit.bcc ARGS` in a fresh folder and checks the error contract;
/// the folder must hold nothing but the model afterwards.
fn generate_fails(args: &[&str], names: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    knit_sample(dir.path());
    let yarn4 = fibra_testdata::data_file("yarn_params/montazeri_yarnTypes/yarn4_config_step2.txt");
    if let Some(y) = yarn4 {
        let text = std::fs::read_to_string(y).unwrap();
        // A real Cornell config with one value broken in two ways.
        let zero = text.replace("ply_num: 2", "ply_num: 0");
        assert_ne!(zero, text);
        std::fs::write(dir.path().join("zero_plies.txt"), zero).unwrap();
        let word = text.replace("yarn_alpha: 0.37229", "yarn_alpha: twisted");
        assert_ne!(word, text);
        std::fs::write(dir.path().join("bad_number.txt"), word).unwrap();
    }
    let before = entries(dir.path());
    let mut full = vec!["generate", "knit.bcc"];
    full.extend_from_slice(args);
    let out = run_in(dir.path(), &full);
    let line = assert_one_line_error(&out, &format!("{args:?}"), names);
    assert_eq!(entries(dir.path()), before, "{args:?}: files left behind");
    line
}

#[test]
fn bad_arguments_give_one_line_errors_and_no_output() {
    let o = ["-o", "out.ply"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> { [&o[..], extra].concat() };
    generate_fails(&with(&["--yarn", "nosuch"]), &["no such yarn", "nosuch"]);
    generate_fails(&with(&["--yarn-radius", "-1"]), &["--yarn-radius", "-1"]);
    generate_fails(&with(&["--yarn-radius", "0"]), &["--yarn-radius"]);
    generate_fails(&with(&["--yarn-radius", "NaN"]), &["--yarn-radius"]);
    generate_fails(&with(&["--step", "0"]), &["--step", "0"]);
    generate_fails(&with(&["--step", "-0.5"]), &["--step"]);
    generate_fails(&with(&["--fibers-per-ply", "0"]), &["--fibers-per-ply"]);
    generate_fails(&["-o", "out.xyz"], &["unknown output format", "out.xyz"]);
    generate_fails(&["-o", "out"], &["unknown output format", "out"]);
    generate_fails(&["-o", "nodir/out.ply"], &["nodir"]);
    generate_fails(&["-o", "no/such/dir/out.obj"], &["no/such/dir"]);
    if fibra_testdata::data_dir().is_some() {
        generate_fails(
            &with(&["--yarn", "zero_plies.txt"]),
            &["zero_plies.txt", "ply"],
        );
        let line = generate_fails(&with(&["--yarn", "bad_number.txt"]), &["bad_number.txt"]);
        assert!(line.contains("twisted") && line.contains("line "), "{line}");
    }
}

#[test]
fn bad_yarn_arguments_fail_the_same_way() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["yarn", "-o", "y.obj", "--length", "-2"][..],
        &["yarn", "-o", "y.obj", "--length", "0"],
        &["yarn", "-o", "y.obj", "--yarn", "nosuch"],
        &["yarn", "-o", "y.obj", "--step", "0"],
        &["yarn", "-o", "y.xyz"],
        &["yarn", "-o", "nodir/y.obj"],
    ] {
        let out = run_in(dir.path(), args);
        assert_one_line_error(&out, &format!("{args:?}"), &[]);
        assert!(entries(dir.path()).is_empty(), "{args:?}: files left");
    }
}

#[test]
fn a_lone_unusable_curve_is_an_error_naming_the_model() {
    let dir = tempfile::tempdir().unwrap();
    // Both points equal: no length, nothing to sweep.
    std::fs::write(dir.path().join("dot.txt"), "1 2 3\n1 2 3\n").unwrap();
    for cmd in [
        &["info", "dot.txt"][..],
        &["generate", "dot.txt", "-o", "o.obj"],
    ] {
        let out = run_in(dir.path(), cmd);
        assert_one_line_error(&out, &format!("{cmd:?}"), &["dot.txt"]);
    }
    assert_eq!(entries(dir.path()), vec!["dot.txt".to_string()]);
}

#[test]
fn bad_segment_bends_give_one_line_errors_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for bend in ["181", "-30", "NaN", "inf"] {
        let args = [
            "render",
            "--width",
            "64",
            "--height",
            "48",
            "-o",
            "a.png",
            "--segment-bend",
            bend,
        ];
        let out = run_in(d, &args);
        assert_one_line_error(&out, bend, &["--segment-bend"]);
        assert!(entries(d).is_empty(), "{bend}: {:?}", entries(d));
    }
}

#[test]
fn alternate_compares_the_frames_of_a_still_and_refuses_anything_else() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tiny = ["render", "--width", "64", "--height", "48", "-o", "a.png"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> { [&tiny[..], extra].concat() };
    for (extra, names) in [
        (
            &["--alternate", "no-halo", "--frames", "9"][..],
            &["--alternate", "--stats"][..],
        ),
        (
            &["--alternate", "no-halo", "--stats", "--frames", "3"],
            &["--frames 7"],
        ),
        (
            &[
                "--alternate",
                "no-halo",
                "--stats",
                "--frames",
                "9",
                "--no-halo",
            ],
            &["--no-halo"],
        ),
        (
            &[
                "--alternate",
                "no-patch-lists",
                "--stats",
                "--turntable",
                "9",
            ],
            &["a sequence"],
        ),
    ] {
        let out = run_in(d, &with(extra));
        assert_one_line_error(&out, &format!("{extra:?}"), names);
        assert!(entries(d).is_empty(), "{extra:?}: {:?}", entries(d));
    }
    let (_, stderr) = common::ok_in(
        d,
        &with(&["--alternate", "no-halo", "--stats", "--frames", "9"]),
    );
    assert!(
        stderr.contains("default frames against the two beside them with no halo: median")
            && stderr.contains("(2 frames)"),
        "{stderr}"
    );
    // An even count ends on a switched frame: the picture is still a default one's.
    let default = std::fs::read(d.join("a.png")).unwrap();
    common::ok_in(
        d,
        &with(&["--alternate", "no-halo", "--stats", "--frames", "8"]),
    );
    let even = std::fs::read(d.join("a.png")).unwrap();
    assert!(
        even == default,
        "an even count wrote a frame without the halo"
    );
}

/// `--stats` says how many samples per pixel the driver granted beside the `--msaa` asked
/// for: llvmpipe grants one count whatever is asked (FIDELITY.md, fifteenth pass: `--msaa`
/// 1, 4 and 8 drew byte-identical pictures), which a user would otherwise not see.
#[test]
fn stats_say_how_many_samples_the_driver_granted() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let granted = |asked: &str| -> u32 {
        let (_, stderr) = common::ok_in(
            d,
            &[
                "render", "--width", "32", "--height", "24", "--msaa", asked, "--stats", "-o",
                "a.png",
            ],
        );
        let tail = format!(" samples ({asked} asked)");
        let at = stderr.find(&tail).unwrap_or_else(|| panic!("{stderr}"));
        let head = &stderr[..at];
        let n = &head[head.rfind("MSAA ").unwrap_or_else(|| panic!("{stderr}")) + 5..];
        n.parse().unwrap_or_else(|_| panic!("{stderr}"))
    };
    for asked in ["1", "4", "8"] {
        let n = granted(asked);
        assert!((1..=64).contains(&n), "--msaa {asked}: {n} samples granted");
    }
}
