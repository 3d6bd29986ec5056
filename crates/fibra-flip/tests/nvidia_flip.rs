//! fibra-flip against NVIDIA's own FLIP (`pip install flip-evaluator`, PyPI): per-pixel maps and
//! means on a few deterministic image pairs. Skips loudly when the package is not importable;
//! fails instead under CI=true.

#![allow(clippy::unwrap_used)]

use fibra_flip::{flip, SrgbImage, DEFAULT_PPD};
use std::path::Path;
use std::process::Command;

const SCRIPT: &str = r#"
import sys, numpy as np, flip_evaluator as fe
ref, test, out, ppd = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
m, mean, _ = fe.evaluate(ref, test, "LDR", applyMagma=False, parameters={"ppd": ppd})
np.asarray(m, dtype="<f4").reshape(-1).tofile(out)
print(mean)
"#;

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

fn python_has_flip() -> bool {
    let ok = Command::new(python())
        .args(["-c", "import flip_evaluator, numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        // CI=true or CI=1, as fibra_testdata::in_ci reads it.
        if matches!(std::env::var("CI").as_deref(), Ok("true") | Ok("1")) {
            panic!("flip-evaluator is required under CI: pip install flip-evaluator");
        }
        eprintln!("SKIPPED: python3 cannot import flip_evaluator (pip install flip-evaluator)");
    }
    ok
}

/// A deterministic pseudo-random value in [0, 1) (integer hash).
fn hash(x: usize, y: usize, s: usize) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x9E37_79B1) ^ (y as u32).wrapping_mul(0x85EB_CA77);
    h ^= (s as u32).wrapping_mul(0xC2B2_AE3D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

fn rgba(w: usize, h: usize, f: impl Fn(usize, usize) -> [f32; 3]) -> Vec<u8> {
    (0..w * h)
        .flat_map(|i| {
            let c = f(i % w, i / w);
            [c[0], c[1], c[2], 1.0].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        })
        .collect()
}

fn write_png(path: &Path, w: usize, h: usize, data: &[u8]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut e = png::Encoder::new(file, w as u32, h as u32);
    e.set_color(png::ColorType::Rgba);
    e.set_depth(png::BitDepth::Eight);
    e.write_header().unwrap().write_image_data(data).unwrap();
}

/// Image pairs (reference, test) of 96×64 that exercise colour, edges and points.
fn pairs() -> Vec<(&'static str, Vec<u8>, Vec<u8>)> {
    let (w, h) = (96, 64);
    let disc = |cx: f32, cy: f32| {
        move |x: usize, y: usize| {
            let d = ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt();
            if d < 14.0 {
                [0.9, 0.3, 0.2]
            } else {
                [0.1, 0.15, 0.3]
            }
        }
    };
    let grad = |x: usize, y: usize| [x as f32 / 96.0, y as f32 / 64.0, 0.5];
    let fibers = |shift: usize| {
        move |x: usize, y: usize| {
            let on = (x + y / 3 + shift) % 5 < 2;
            let v = if on { 0.8 } else { 0.2 };
            [v, 0.6 * v, 0.4 * v]
        }
    };
    vec![
        (
            "disc shifted",
            rgba(w, h, disc(40.0, 30.0)),
            rgba(w, h, disc(43.0, 31.0)),
        ),
        (
            "gradient with noise",
            rgba(w, h, grad),
            rgba(w, h, |x, y| {
                grad(x, y).map(|c| c + 0.15 * (hash(x, y, 1) - 0.5))
            }),
        ),
        (
            "stripes moved",
            rgba(w, h, fibers(0)),
            rgba(w, h, fibers(1)),
        ),
        (
            "noise pair",
            rgba(w, h, |x, y| [hash(x, y, 2), hash(x, y, 3), hash(x, y, 4)]),
            rgba(w, h, |x, y| [hash(x, y, 5), hash(x, y, 6), hash(x, y, 7)]),
        ),
        (
            "dark brighter",
            rgba(w, h, |x, _| [0.05 + 0.001 * x as f32; 3]),
            rgba(w, h, |x, _| [0.08 + 0.001 * x as f32; 3]),
        ),
    ]
}

#[test]
fn matches_nvidia_flip_evaluator() {
    if !python_has_flip() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for ppd in [DEFAULT_PPD, 30.0] {
        for (name, a, b) in pairs() {
            let (pa, pb, pm) = (
                dir.path().join("a.png"),
                dir.path().join("b.png"),
                dir.path().join("m.f32"),
            );
            write_png(&pa, 96, 64, &a);
            write_png(&pb, 96, 64, &b);
            let out = Command::new(python())
                .args(["-c", SCRIPT])
                .args([&pa, &pb, &pm])
                .arg(ppd.to_string())
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let theirs_mean: f64 = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
            let bytes = std::fs::read(&pm).unwrap();
            let theirs: Vec<f32> = bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect();
            let ra = SrgbImage::from_rgba8(96, 64, &a).unwrap();
            let rb = SrgbImage::from_rgba8(96, 64, &b).unwrap();
            let ours = flip(&ra, &rb, ppd).unwrap();
            assert_eq!(theirs.len(), ours.values.len(), "{name}");
            let worst = ours
                .values
                .iter()
                .zip(&theirs)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0f32, f32::max);
            let mean = ours.mean();
            eprintln!("{name} @ {ppd} ppd: ours {mean:.6}, NVIDIA {theirs_mean:.6}, worst pixel {worst:.2e}");
            assert!(
                (mean - theirs_mean).abs() < 1e-4,
                "{name}: {mean} vs {theirs_mean}"
            );
            assert!(worst < 1e-3, "{name}: a pixel differs by {worst}");
        }
    }
}
