//! Environments through their files: .hdr and .exr in, .exr out, bad files refused in one line.

use fibra_light::{rgbe, Environment};
use glam::Vec3;

fn gradient(w: usize, h: usize) -> Vec<f32> {
    (0..w * h)
        .flat_map(|i| {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            [0.1 + x, 0.5 + y * 0.25, 3.0 * (x + y) / (w + h) as f32]
        })
        .collect()
}

#[test]
fn an_hdr_file_loads_as_its_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sky.HDR");
    let (w, h) = (32, 16);
    let rgb = gradient(w, h);
    std::fs::write(&path, rgbe::encode(w, h, &rgb)).unwrap();
    let env = Environment::load(&path).unwrap();
    let (w2, h2, back) = env.equirect();
    assert_eq!((w2, h2), (w, h));
    // RGBE keeps 8 bits of mantissa of a pixel's largest component.
    for (p, q) in rgb.chunks(3).zip(back.chunks(3)) {
        let m = p[0].max(p[1]).max(p[2]);
        for (a, b) in p.iter().zip(q) {
            assert!((a - b).abs() <= m / 128.0, "{a} {b}");
        }
    }
}

#[test]
fn write_exr_then_load_gives_the_rotated_scaled_environment_back() {
    let dir = tempfile::tempdir().unwrap();
    let env = Environment::builtin("builtin:studio")
        .unwrap()
        .with_rotation(45.0)
        .unwrap()
        .with_scale(2.0)
        .unwrap();
    let path = dir.path().join("studio.exr");
    env.write_exr(&path).unwrap();
    let back = Environment::load(&path).unwrap();
    assert_eq!(back.equirect().0, env.equirect().0);
    // Lossless: the same floats.
    assert_eq!(back.equirect().2, env.equirect().2);
    // The key light turned 45° about +Y and twice as bright.
    let key = fibra_light::builtin::studio_key_direction();
    let turned = glam::Mat3::from_rotation_y(45f32.to_radians()) * key;
    let plain = Environment::builtin("builtin:studio").unwrap();
    let a = back.radiance(turned);
    let b = plain.radiance(key) * 2.0;
    assert!((a - b).length() < 0.02 * b.length(), "{a} {b}");
    // The EXR bytes are deterministic.
    assert_eq!(env.exr_bytes().unwrap(), env.exr_bytes().unwrap());
}

#[test]
fn bad_environment_files_give_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.exr");
    std::fs::write(&junk, b"not an exr").unwrap();
    let truncated = dir.path().join("cut.hdr");
    let full = rgbe::encode(16, 8, &gradient(16, 8));
    std::fs::write(&truncated, &full[..full.len() / 2]).unwrap();
    let png = dir.path().join("sky.png");
    std::fs::write(&png, b"\x89PNG").unwrap();
    for spec in [
        junk.display().to_string(),
        truncated.display().to_string(),
        png.display().to_string(),
        dir.path().join("missing.hdr").display().to_string(),
        "builtin:nope".to_string(),
    ] {
        let e = Environment::from_spec(&spec).unwrap_err().to_string();
        assert!(!e.contains('\n') && !e.is_empty(), "{spec}: {e}");
    }
    // Radiance is looked up in any direction, even unnormalized or at the poles.
    let env = Environment::builtin("builtin:overcast").unwrap();
    assert!(env.radiance(Vec3::new(0.0, 5.0, 0.0)).x > 0.99);
}
