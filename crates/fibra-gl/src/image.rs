//! PNG files and image comparison for rendering tests.
//!
//! # How it works
//!
//! [`write_png`] encodes RGBA8 (top row first) into a temporary file beside the destination and
//! renames it into place, so a reader never sees half a file. [`compare_images`] measures the
//! per-channel difference of two images ([`mean_abs_diff`], [`max_diff`]) and the share of the
//! foreground that changed ([`changed_share`]); when one exceeds the [`Tolerance`] it writes
//! `NAME.new.png` (the actual image) and `NAME.diff.png` (the absolute difference, amplified
//! ×4, opaque) beside `NAME.png` and fails. [`compare_to_golden`] does the same against a
//! stored golden PNG; with `FIBRA_BLESS=1` it (re)writes the golden instead, except under CI
//! (`CI=true` or `CI=1`), where blessing is refused: CI compares, it never writes goldens.
//!
//! The changed share is measured against the images themselves, so that it is as strict for a
//! sparse picture (a few loops on a background) as for a full one: the background is the most
//! common pixel value of the expected image, a pixel is *foreground* when a colour channel of
//! either image is more than [`CHANGE_LEVEL`] from it, and *changed* when a colour channel
//! differs between the images by more than [`CHANGE_LEVEL`]. The share is changed pixels over
//! foreground pixels (0 when both are 0). A mean over all pixels is diluted by the background:
//! on the hair golden of fibra-gl (84 % background), moving a ninth of its foreground one pixel
//! gives a mean of 0.89 of 255 while 16 % of the foreground changed (measured in
//! `gpu_render.rs`).

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::GlError;

/// A pixel is foreground, or changed, when a colour channel differs by more than this (of 255).
pub const CHANGE_LEVEL: u8 = 8;

/// How far two images may differ, per 8-bit channel and in changed pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Largest allowed mean absolute difference over all channels.
    pub mean: f64,
    /// Largest allowed single-channel difference.
    pub max: u8,
    /// Largest allowed share of changed pixels among the foreground pixels ([`changed_share`]).
    pub changed: f64,
}

impl Tolerance {
    /// Byte-identical images only.
    pub const EXACT: Tolerance = Tolerance {
        mean: 0.0,
        max: 0,
        changed: 0.0,
    };
}

/// How two images differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageDiff {
    /// Mean absolute difference over all channels.
    pub mean: f64,
    /// Largest single-channel difference.
    pub max: u8,
    /// Changed pixels as a share of the foreground pixels ([`changed_share`]).
    pub changed: f64,
}

/// Whether we run under CI (`CI=true` or `CI=1`, as `fibra_testdata::in_ci` reads it).
fn in_ci() -> bool {
    matches!(std::env::var("CI").as_deref(), Ok("true") | Ok("1"))
}

fn io_error(path: &Path, message: impl std::fmt::Display) -> GlError {
    GlError::Io {
        message: message.to_string(),
        path: path.display().to_string(),
    }
}

/// Writes an RGBA8 image (`width × height × 4` bytes, top row first) as a PNG, atomically.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), GlError> {
    if rgba.len() != width as usize * height as usize * 4 || width == 0 || height == 0 {
        let size = rgba.len();
        return Err(io_error(
            path,
            format!("{size} bytes is not a {width}×{height} RGBA8 image"),
        ));
    }
    let name = path
        .file_name()
        .ok_or_else(|| io_error(path, "not a file path"))?;
    let tmp = path.with_file_name(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let encode = || -> Result<(), String> {
        let file = std::fs::File::create(&tmp).map_err(|e| e.to_string())?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgba).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())
    };
    let result = encode().and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| io_error(path, e))
}

/// Reads a PNG as RGBA8 `(width, height, bytes)`, top row first. 8-bit RGB, grey and palette
/// images are expanded; 16-bit images are cut to 8 bits.
pub fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>), GlError> {
    let file = std::fs::File::open(path).map_err(|e| io_error(path, e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| io_error(path, e))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| io_error(path, e))?;
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        png::ColorType::GrayscaleAlpha => buf
            .chunks_exact(2)
            .flat_map(|p| [p[0], p[0], p[0], p[1]])
            .collect(),
        png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::Indexed => return Err(io_error(path, "palette PNG was not expanded")),
    };
    Ok((info.width, info.height, rgba))
}

/// Mean absolute difference over all channels; `f64::INFINITY` when the lengths differ.
pub fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    if a.is_empty() {
        return 0.0;
    }
    let sum: u64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| u64::from(x.abs_diff(y)))
        .sum();
    sum as f64 / a.len() as f64
}

/// Largest single-channel difference; 255 when the lengths differ.
pub fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    if a.len() != b.len() {
        return 255;
    }
    a.iter()
        .zip(b)
        .map(|(&x, &y)| x.abs_diff(y))
        .max()
        .unwrap_or(0)
}

/// Changed pixels over foreground pixels of two RGBA8 images (see the module doc): the
/// background is the most common pixel of `expected`; 1 when the lengths differ, 0 when
/// neither image has foreground.
pub fn changed_share(actual: &[u8], expected: &[u8]) -> f64 {
    if actual.len() != expected.len() || !actual.len().is_multiple_of(4) {
        return 1.0;
    }
    let mut counts = std::collections::HashMap::new();
    for p in expected.chunks_exact(4) {
        *counts.entry([p[0], p[1], p[2], p[3]]).or_insert(0u64) += 1;
    }
    // Ties broken by value, so the background does not depend on the map's order.
    let Some((bg, _)) = counts.into_iter().max_by_key(|&(v, n)| (n, v)) else {
        return 0.0;
    };
    let far = |p: &[u8], q: &[u8]| (0..3).any(|i| p[i].abs_diff(q[i]) > CHANGE_LEVEL);
    let (mut foreground, mut changed) = (0u64, 0u64);
    for (a, e) in actual.chunks_exact(4).zip(expected.chunks_exact(4)) {
        foreground += u64::from(far(a, &bg) || far(e, &bg));
        changed += u64::from(far(a, e));
    }
    if changed == 0 {
        return 0.0;
    }
    changed as f64 / foreground.max(1) as f64
}

/// `|a − b|` per colour channel, amplified ×4, with opaque alpha.
fn diff_image(a: &[u8], b: &[u8]) -> Vec<u8> {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .flat_map(|(p, q)| {
            let d = |i: usize| p[i].abs_diff(q[i]).saturating_mul(4);
            [d(0), d(1), d(2), 255]
        })
        .collect()
}

/// `dir/stem.SUFFIX.png` for `dir/stem.png`.
fn sibling(name: &Path, suffix: &str) -> PathBuf {
    let stem = name
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    name.with_file_name(format!("{stem}.{suffix}.png"))
}

/// Compares `actual` with `expected` (both RGBA8 `width × height`). Beyond `tolerance`, writes
/// `NAME.new.png` and `NAME.diff.png` beside `name` (a `NAME.png` path) and fails.
pub fn compare_images(
    name: &Path,
    width: u32,
    height: u32,
    actual: &[u8],
    expected: &[u8],
    tolerance: Tolerance,
) -> Result<ImageDiff, GlError> {
    let diff = ImageDiff {
        mean: mean_abs_diff(actual, expected),
        max: max_diff(actual, expected),
        changed: changed_share(actual, expected),
    };
    if diff.mean <= tolerance.mean && diff.max <= tolerance.max && diff.changed <= tolerance.changed
    {
        return Ok(diff);
    }
    write_png(&sibling(name, "new"), width, height, actual)?;
    let diff_path = sibling(name, "diff");
    if actual.len() == expected.len() {
        write_png(&diff_path, width, height, &diff_image(actual, expected))?;
    }
    Err(GlError::ImageMismatch {
        mean: diff.mean,
        max: diff.max,
        changed: diff.changed,
        allowed_mean: tolerance.mean,
        allowed_max: tolerance.max,
        allowed_changed: tolerance.changed,
        path: diff_path.display().to_string(),
    })
}

/// Compares `actual` with the golden PNG `golden` (see [`compare_images`]). With
/// `FIBRA_BLESS=1` the golden is written instead, except under CI (`CI=true` or `CI=1`), where
/// that is an error and nothing is written. A missing golden writes `NAME.new.png` and fails.
pub fn compare_to_golden(
    golden: &Path,
    width: u32,
    height: u32,
    actual: &[u8],
    tolerance: Tolerance,
) -> Result<ImageDiff, GlError> {
    if std::env::var("FIBRA_BLESS").as_deref() == Ok("1") {
        if in_ci() {
            return Err(io_error(
                golden,
                "FIBRA_BLESS=1 is refused under CI: CI compares with goldens, it never writes them",
            ));
        }
        write_png(golden, width, height, actual)?;
        return Ok(ImageDiff {
            mean: 0.0,
            max: 0,
            changed: 0.0,
        });
    }
    if !golden.is_file() {
        write_png(&sibling(golden, "new"), width, height, actual)?;
        return Err(io_error(
            golden,
            "golden image missing (FIBRA_BLESS=1 writes it)",
        ));
    }
    let (w, h, expected) = read_png(golden)?;
    if (w, h) != (width, height) {
        write_png(&sibling(golden, "new"), width, height, actual)?;
        return Err(io_error(
            golden,
            format!("golden is {w}×{h}, image is {width}×{height}"),
        ));
    }
    compare_images(golden, width, height, actual, &expected, tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("fibra-gl-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    fn gradient(w: u32, h: u32) -> Vec<u8> {
        (0..w * h)
            .flat_map(|i| [(i % w * 7) as u8, (i / w * 11) as u8, 128, 255])
            .collect()
    }

    #[test]
    fn png_round_trips_and_leaves_no_temp_file() {
        let dir = temp_dir("roundtrip");
        let path = dir.join("g.png");
        let img = gradient(5, 3);
        write_png(&path, 5, 3, &img).expect("write");
        assert_eq!(read_png(&path).expect("read"), (5, 3, img));
        let names: Vec<_> = std::fs::read_dir(&dir)
            .expect("dir")
            .map(|e| e.expect("e").file_name())
            .collect();
        assert_eq!(names, ["g.png"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn write_png_rejects_a_wrong_buffer_size() {
        let dir = temp_dir("badsize");
        let e = write_png(&dir.join("x.png"), 4, 4, &[0; 10]).expect_err("size");
        assert!(e.to_string().ends_with("x.png"), "{e}");
    }

    #[test]
    fn diffs_measure_mean_and_max() {
        let a = [10u8, 20, 30, 40];
        let b = [12u8, 20, 25, 40];
        assert_eq!(max_diff(&a, &b), 5);
        assert!((mean_abs_diff(&a, &b) - 7.0 / 4.0).abs() < 1e-12);
        assert_eq!(mean_abs_diff(&a, &b[..3]), f64::INFINITY);
        assert_eq!(max_diff(&a, &a), 0);
    }

    #[test]
    fn a_failed_comparison_writes_new_and_diff_images() {
        let dir = temp_dir("compare");
        let name = dir.join("snap.png");
        let expected = gradient(4, 4);
        let mut actual = expected.clone();
        actual[0] = actual[0].wrapping_add(40);
        let ok = compare_images(
            &name,
            4,
            4,
            &actual,
            &expected,
            Tolerance {
                mean: 1.0,
                max: 50,
                changed: 1.0,
            },
        );
        assert!(ok.is_ok() && !dir.join("snap.new.png").exists());
        let e =
            compare_images(&name, 4, 4, &actual, &expected, Tolerance::EXACT).expect_err("differs");
        assert!(e.to_string().ends_with("snap.diff.png"), "{e}");
        assert_eq!(read_png(&dir.join("snap.new.png")).expect("new").2, actual);
        let (_, _, diff) = read_png(&dir.join("snap.diff.png")).expect("diff");
        assert_eq!(&diff[..4], &[160, 0, 0, 255]);
        assert_eq!(&diff[4..8], &[0, 0, 0, 255]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn golden_comparison_reads_the_golden_and_reports_a_missing_one() {
        let dir = temp_dir("golden");
        let golden = dir.join("g.png");
        let img = gradient(6, 2);
        let e = compare_to_golden(&golden, 6, 2, &img, Tolerance::EXACT).expect_err("missing");
        assert!(e.to_string().contains("golden image missing"), "{e}");
        assert_eq!(read_png(&dir.join("g.new.png")).expect("new").2, img);
        write_png(&golden, 6, 2, &img).expect("write golden");
        let d = compare_to_golden(&golden, 6, 2, &img, Tolerance::EXACT).expect("same");
        assert_eq!((d.mean, d.max, d.changed), (0.0, 0, 0.0));
        let e = compare_to_golden(&golden, 3, 4, &img, Tolerance::EXACT).expect_err("size");
        assert!(e.to_string().contains("golden is 6×2"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn changed_share_counts_changed_pixels_against_the_foreground() {
        // 100 × 10 background with a 20-pixel "fiber" on row 5.
        let bg = [60u8, 63, 69, 255];
        let fg = [200u8, 100, 80, 255];
        let mut expected = bg.repeat(1000);
        for x in 10..30 {
            expected[(5 * 100 + x) * 4..][..4].copy_from_slice(&fg);
        }
        assert_eq!(changed_share(&expected, &expected), 0.0);
        // Move a quarter of the fiber (5 pixels) down one row: 10 changed of 25 foreground.
        let mut actual = expected.clone();
        for x in 10..15 {
            actual[(5 * 100 + x) * 4..][..4].copy_from_slice(&bg);
            actual[(6 * 100 + x) * 4..][..4].copy_from_slice(&fg);
        }
        assert!((changed_share(&actual, &expected) - 10.0 / 25.0).abs() < 1e-12);
        // The mean over the mostly empty image hardly sees it.
        assert!(mean_abs_diff(&actual, &expected) < 1.0);
        // Small changes (≤ CHANGE_LEVEL) and alpha alone are not changes.
        let mut faint = expected.clone();
        faint[0] += CHANGE_LEVEL;
        faint[3] = 0;
        assert_eq!(changed_share(&faint, &expected), 0.0);
        assert_eq!(changed_share(&expected, &expected[4..]), 1.0);
    }

    /// Runs `probe_bless` in a child process with `FIBRA_BLESS=1`, `CI=ci`, writing into `dir`.
    fn run_bless_probe(dir: &Path, ci: Option<&str>) -> (bool, String) {
        let mut cmd = std::process::Command::new(std::env::current_exe().expect("test binary"));
        cmd.args([
            "--ignored",
            "--exact",
            "image::tests::probe_bless",
            "--nocapture",
        ])
        .env("FIBRA_BLESS", "1")
        .env("FIBRA_PROBE_DIR", dir)
        .env_remove("CI");
        if let Some(ci) = ci {
            cmd.env("CI", ci);
        }
        let out = cmd.output().expect("child test runs");
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        (out.status.success(), text)
    }

    #[test]
    #[ignore = "run by blessing_is_refused_under_ci in a child process"]
    fn probe_bless() {
        let dir = PathBuf::from(std::env::var_os("FIBRA_PROBE_DIR").expect("FIBRA_PROBE_DIR"));
        compare_to_golden(&dir.join("g.png"), 6, 2, &gradient(6, 2), Tolerance::EXACT)
            .unwrap_or_else(|e| panic!("{e}"));
    }

    #[test]
    fn blessing_is_refused_under_ci() {
        let dir = temp_dir("bless");
        for ci in ["true", "1"] {
            let (ok, text) = run_bless_probe(&dir, Some(ci));
            assert!(!ok, "CI={ci}: blessing must fail: {text}");
            assert!(text.contains("FIBRA_BLESS=1 is refused under CI"), "{text}");
            assert!(!dir.join("g.png").exists(), "CI={ci} wrote a golden");
        }
        // Control: outside CI the same probe blesses the golden.
        let (ok, text) = run_bless_probe(&dir, None);
        assert!(ok, "{text}");
        assert_eq!(
            read_png(&dir.join("g.png")).expect("blessed").2,
            gradient(6, 2)
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
