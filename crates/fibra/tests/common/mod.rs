//! Helpers shared by the CLI tests: running the `fibra` binary, checking its error contract,
//! and reading counts back from every output format with small independent parsers.
#![allow(dead_code, clippy::unwrap_used)] // each test file uses a different part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `fibra` binary that cargo built for these tests.
pub fn fibra() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fibra"));
    // Backtraces on: an error path that leaks one would show it.
    c.env("RUST_BACKTRACE", "1");
    c
}

/// Runs `fibra ARGS` in `dir`.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    fibra()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the fibra binary runs")
}

/// Runs `fibra ARGS` and requires success; returns stdout and stderr.
pub fn ok_in(dir: &Path, args: &[&str]) -> (String, String) {
    let out = run_in(dir, args);
    let (stdout, stderr) = texts(&out);
    assert!(
        out.status.success(),
        "fibra {args:?} failed ({:?}): {stderr}",
        out.status
    );
    (stdout, stderr)
}

pub fn texts(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The CLI's error contract: exit status 1, nothing on stdout, and stderr exactly one line
/// `error: ...` that contains every string of `names`, with no panic and no backtrace.
pub fn assert_one_line_error(out: &Output, what: &str, names: &[&str]) -> String {
    let (stdout, stderr) = texts(out);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{what}: status; stderr: {stderr}"
    );
    assert!(stdout.is_empty(), "{what}: stdout must be empty: {stdout}");
    assert!(
        stderr.ends_with('\n'),
        "{what}: stderr ends a line: {stderr:?}"
    );
    let line = stderr.trim_end_matches('\n');
    assert!(
        !line.contains('\n'),
        "{what}: stderr must be one line: {stderr}"
    );
    assert!(line.starts_with("error: "), "{what}: {line}");
    for bad in [
        "panicked",
        "backtrace",
        "Backtrace",
        "RUST_BACKTRACE",
        "Usage:",
    ] {
        assert!(!line.contains(bad), "{what}: `{bad}` in {line}");
    }
    for n in names {
        assert!(line.contains(n), "{what}: `{n}` not named in {line}");
    }
    line.to_string()
}

/// The file names in `dir`, sorted (hidden temporaries included).
pub fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `F fibers, P polylines, V vertices` from the summary line `fibra generate` prints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reported {
    pub fibers: u64,
    pub polylines: u64,
    pub vertices: u64,
}

pub fn reported(stderr: &str) -> Reported {
    let line = stderr
        .lines()
        .find(|l| l.contains(" polylines, "))
        .unwrap_or_else(|| panic!("no summary line in {stderr}"));
    let before = |word: &str| -> u64 {
        let head = &line[..line
            .find(word)
            .unwrap_or_else(|| panic!("{word} in {line}"))];
        head.rsplit(' ').next().unwrap().parse().unwrap()
    };
    Reported {
        fibers: before(" fibers,"),
        polylines: before(" polylines,"),
        vertices: before(" vertices "),
    }
}

/// The byte count of `wrote PATH (B bytes)` in the summary line.
pub fn reported_bytes(stderr: &str) -> u64 {
    let line = stderr.lines().find(|l| l.starts_with("wrote ")).unwrap();
    let head = &line[..line.find(" bytes)").unwrap()];
    head.rsplit('(').next().unwrap().parse().unwrap()
}

/// Polyline vertex counts of a fibra OBJ: the `v` count and each `l` record's length; every
/// `l` must name exactly the vertices written since the previous one, in order.
pub fn obj_counts(path: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut vertices, mut next, mut counts) = (0u64, 1u64, Vec::new());
    for line in text.lines() {
        if line.starts_with("v ") {
            assert_eq!(line.split(' ').count(), 4, "{line}");
            vertices += 1;
        } else if let Some(rest) = line.strip_prefix("l ") {
            let idx: Vec<u64> = rest.split(' ').map(|s| s.parse().unwrap()).collect();
            assert_eq!(idx, (next..=vertices).collect::<Vec<_>>(), "l record order");
            next = vertices + 1;
            counts.push(idx.len() as u64);
        }
    }
    assert_eq!(next, vertices + 1, "trailing vertices without an l record");
    counts
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

/// Per-curve vertex counts of a fibra binary PLY, checked against the header and file size.
pub fn ply_counts(path: &Path) -> Vec<u64> {
    let b = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let hlen = b.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = std::str::from_utf8(&b[..hlen]).unwrap();
    let count = |el: &str| -> usize {
        let l = header.lines().find(|l| l.starts_with(el)).unwrap();
        l.rsplit(' ').next().unwrap().parse().unwrap()
    };
    let (n, m) = (count("element vertex "), count("element curve "));
    assert_eq!(b.len(), hlen + 16 * n + 4 * m, "PLY size");
    let counts: Vec<u64> = (0..m)
        .map(|i| u64::from(u32_at(&b, hlen + 16 * n + 4 * i)))
        .collect();
    assert_eq!(counts.iter().sum::<u64>(), n as u64, "PLY counts sum");
    counts
}

/// Per-curve vertex counts of a BCC polyline file, walked through and checked.
pub fn bcc_counts(path: &Path) -> Vec<u64> {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..6], b"BCC\x44PL");
    let curves = u64::from_le_bytes(b[8..16].try_into().unwrap());
    let points = u64::from_le_bytes(b[16..24].try_into().unwrap());
    let (mut at, mut counts) = (64usize, Vec::new());
    while at < b.len() {
        let c = i32::from_le_bytes(b[at..at + 4].try_into().unwrap());
        assert!(c >= 2, "open polyline of at least 2 points, got {c}");
        counts.push(c as u64);
        at += 4 + 12 * c as usize;
    }
    assert_eq!(at, b.len(), "BCC body ends with the last curve");
    assert_eq!(counts.len() as u64, curves);
    assert_eq!(counts.iter().sum::<u64>(), points);
    counts
}

/// `curveVertexCounts` of a fibra USDA stage, checked against its points and widths.
pub fn usda_counts(path: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(path).unwrap();
    let array = |key: &str| -> &str {
        let start = text.find(key).unwrap_or_else(|| panic!("{key}")) + key.len();
        let len = text[start..].find(']').unwrap();
        &text[start..start + len]
    };
    let counts: Vec<u64> = array("int[] curveVertexCounts = [")
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let points = array("point3f[] points = [").matches('(').count() as u64;
    let widths = array("float[] widths = [").split(',').count() as u64;
    assert_eq!(counts.iter().sum::<u64>(), points, "USDA points");
    assert_eq!(widths, points, "USDA widths");
    counts
}

/// Per-curve point counts of a Mitsuba `linearcurve` file (blank line between curves).
pub fn mitsuba_counts(path: &Path) -> Vec<u64> {
    let text = std::fs::read_to_string(path).unwrap();
    text.split("\n\n")
        .map(|block| {
            let lines: Vec<&str> = block.lines().collect();
            for l in &lines {
                assert_eq!(l.split(' ').count(), 4, "x y z r: {l}");
            }
            lines.len() as u64
        })
        .collect()
}

/// Vertex counts of any fibra output, by extension.
pub fn file_counts(path: &Path) -> Vec<u64> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("obj") => obj_counts(path),
        Some("ply") => ply_counts(path),
        Some("bcc") => bcc_counts(path),
        Some("usda") => usda_counts(path),
        Some("txt") => mitsuba_counts(path),
        other => panic!("no reader for {other:?}"),
    }
}

/// The tiny view the sequence, animation and HDR tests render at (64 × 48, no MSAA).
pub const TINY_VIEW: [&str; 6] = ["--width", "64", "--height", "48", "--msaa", "1"];

/// `fibra CMD… TINY_VIEW… EXTRA…` in `dir`, required to succeed; returns its stderr.
pub fn run_tiny(dir: &Path, cmd: &[&str], extra: &[&str]) -> String {
    let mut args = cmd.to_vec();
    args.extend_from_slice(&TINY_VIEW);
    args.extend_from_slice(extra);
    ok_in(dir, &args).1
}

/// `fibra render TINY_VIEW… EXTRA…` in `dir`; returns its stderr.
pub fn render_tiny(dir: &Path, extra: &[&str]) -> String {
    run_tiny(dir, &["render"], extra)
}

/// A PNG rendered at [`TINY_VIEW`]'s size, as RGBA.
pub fn tiny_png(path: &Path) -> Vec<u8> {
    let (w, h, rgba) = fibra_gl::read_png(path).unwrap();
    assert_eq!((w, h), (64, 48), "{}", path.display());
    rgba
}

/// `fibra sample knit --columns C --rows R -o NAME` in `dir`.
pub fn sample_knit(dir: &Path, name: &str, columns: u32, rows: u32) {
    let (c, r) = (columns.to_string(), rows.to_string());
    ok_in(
        dir,
        &["sample", "knit", "--columns", &c, "--rows", &r, "-o", name],
    );
}

/// The built-in knit sample written into `dir`; returns its path.
pub fn knit_sample(dir: &Path) -> PathBuf {
    ok_in(dir, &["sample", "knit", "-o", "knit.bcc"]);
    dir.join("knit.bcc")
}

/// Per-curve point counts of a time-sampled `.usda` animation (its widths checked against them).
pub fn usda_counts_of_animation(text: &str) -> Vec<usize> {
    let array = |key: &str| -> &str {
        let start = text.find(key).unwrap_or_else(|| panic!("{key}")) + key.len();
        let len = text[start..].find(']').unwrap();
        &text[start..start + len]
    };
    let counts: Vec<usize> = array("int[] curveVertexCounts = [")
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let widths = array("float[] widths = [").split(',').count();
    assert_eq!(counts.iter().sum::<usize>(), widths, "USDA widths");
    counts
}
