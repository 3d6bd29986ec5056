//! Radiance RGBE (`.hdr`) images, read and written.
//!
//! The format (Greg Ward, "Real Pixels", Graphics Gems II, 1991; the Radiance file format
//! documentation): a text header that opens with `#?RADIANCE` (or `#?RGBE`), `NAME=value` lines
//! (`FORMAT=32-bit_rle_rgbe`; `FORMAT=32-bit_rle_xyze` is refused), a blank line, then the
//! resolution line `-Y H +X W` (rows top to bottom, the standard orientation, the only one
//! accepted). Each pixel is a shared-exponent colour: bytes `(r, g, b, e)` stand for
//! `(r, g, b) · 2^(e − 136)`, and `e = 0` for black (the same decoding as Ward's and Walter's
//! `rgbe.c`, stb_image and Mitsuba). Scanlines are flat (4 bytes a pixel), "new" run-length
//! encoded (a `2 2 W_hi W_lo` marker, then each of the four byte planes as runs: a count byte
//! above 128 repeats the next byte count − 128 times, a count of 1..=128 is that many literal
//! bytes), or "old" RLE (a pixel `1 1 1 n` repeats the previous pixel `n << shift` times).
//! `EXPOSURE=` is ignored, as stb_image and Mitsuba ignore it, so fibra and the path tracer
//! read the same radiance from the same file.

/// Decodes an RGBE image: width, height and RGB floats, top row first. Errors are one line.
pub fn decode(bytes: &[u8]) -> Result<(usize, usize, Vec<f32>), String> {
    let mut pos = 0;
    let mut line = || -> Option<String> {
        let rest = bytes.get(pos..)?;
        let end = rest.iter().position(|&b| b == b'\n')?;
        pos += end + 1;
        Some(String::from_utf8_lossy(&rest[..end]).trim_end().to_string())
    };
    let magic = line().ok_or("not a Radiance HDR file (no header)")?;
    if !magic.starts_with("#?") {
        return Err("not a Radiance HDR file (no #?RADIANCE line)".into());
    }
    loop {
        let l = line().ok_or("the header ends before the resolution line")?;
        if l.is_empty() {
            break;
        }
        if let Some(f) = l.strip_prefix("FORMAT=") {
            if f.trim() != "32-bit_rle_rgbe" {
                return Err(format!(
                    "unsupported pixel format {:?} (only 32-bit_rle_rgbe)",
                    f.trim()
                ));
            }
        }
    }
    let res = line().ok_or("no resolution line")?;
    let parts: Vec<&str> = res.split_whitespace().collect();
    let (h, w) = match parts.as_slice() {
        ["-Y", h, "+X", w] => (
            h.parse::<usize>()
                .map_err(|_| format!("bad height in {res:?}"))?,
            w.parse::<usize>()
                .map_err(|_| format!("bad width in {res:?}"))?,
        ),
        _ => {
            return Err(format!(
                "unsupported resolution line {res:?} (only the standard \"-Y H +X W\")"
            ))
        }
    };
    if w == 0 || h == 0 || w > crate::environment::MAX_SIDE || h > crate::environment::MAX_SIDE {
        return Err(format!("unsupported image size {w}×{h}"));
    }
    let data = &bytes[pos..];
    let mut at = 0;
    let mut rgb = Vec::with_capacity(w * h * 3);
    let mut scan = vec![[0u8; 4]; w];
    for y in 0..h {
        read_scanline(data, &mut at, &mut scan).map_err(|e| format!("scanline {y}: {e}"))?;
        for p in &scan {
            rgb.extend(rgbe_to_float(*p));
        }
    }
    Ok((w, h, rgb))
}

/// `(r, g, b, e)` → linear RGB.
pub fn rgbe_to_float(p: [u8; 4]) -> [f32; 3] {
    if p[3] == 0 {
        return [0.0; 3];
    }
    let f = 2f32.powi(p[3] as i32 - 136);
    [p[0] as f32 * f, p[1] as f32 * f, p[2] as f32 * f]
}

/// Linear RGB → `(r, g, b, e)` (Ward's encoding: the largest component's mantissa in 8 bits).
pub fn float_to_rgbe(c: [f32; 3]) -> [u8; 4] {
    let v = c[0].max(c[1]).max(c[2]);
    if v.is_nan() || v < 1e-32 {
        return [0; 4];
    }
    // v = m · 2^e with m in [0.5, 1).
    let e = v.log2().floor() as i32 + 1;
    let scale = 256.0 / 2f32.powi(e);
    let q = |x: f32| (x.max(0.0) * scale).min(255.0) as u8;
    [q(c[0]), q(c[1]), q(c[2]), (e + 128).clamp(1, 255) as u8]
}

/// One scanline of `scan.len()` pixels from `data` at `at`.
fn read_scanline(data: &[u8], at: &mut usize, scan: &mut [[u8; 4]]) -> Result<(), String> {
    let w = scan.len();
    let byte = |at: &mut usize| -> Result<u8, String> {
        let b = *data.get(*at).ok_or("the file ends inside the pixels")?;
        *at += 1;
        Ok(b)
    };
    let head = [byte(at)?, byte(at)?, byte(at)?, byte(at)?];
    let new_rle = (8..=0x7fff).contains(&w) && head[0] == 2 && head[1] == 2 && head[2] < 128;
    if new_rle {
        if ((head[2] as usize) << 8 | head[3] as usize) != w {
            return Err("run-length scanline of the wrong width".into());
        }
        for c in 0..4 {
            let mut x = 0;
            while x < w {
                let count = byte(at)? as usize;
                if count > 128 {
                    let n = count - 128;
                    if x + n > w {
                        return Err("a run overflows the scanline".into());
                    }
                    let v = byte(at)?;
                    for p in &mut scan[x..x + n] {
                        p[c] = v;
                    }
                    x += n;
                } else {
                    if count == 0 || x + count > w {
                        return Err("bad literal run".into());
                    }
                    for p in &mut scan[x..x + count] {
                        p[c] = byte(at)?;
                    }
                    x += count;
                }
            }
        }
        return Ok(());
    }
    // Flat pixels, possibly with old-style repeat runs.
    let mut x = 0;
    let mut shift = 0;
    let mut p = head;
    loop {
        if p[0] == 1 && p[1] == 1 && p[2] == 1 {
            if x == 0 {
                return Err("a repeat run with no pixel before it".into());
            }
            let n = (p[3] as usize) << shift;
            if x + n > w {
                return Err("a repeat run overflows the scanline".into());
            }
            let prev = scan[x - 1];
            for q in &mut scan[x..x + n] {
                *q = prev;
            }
            x += n;
            shift += 8;
        } else {
            scan[x] = p;
            x += 1;
            shift = 0;
        }
        if x == w {
            return Ok(());
        }
        p = [byte(at)?, byte(at)?, byte(at)?, byte(at)?];
    }
}

/// Encodes RGB floats (top row first) as an RGBE file: the standard header and orientation,
/// new-RLE scanlines where the width allows (8..=32767), flat ones otherwise.
pub fn encode(width: usize, height: usize, rgb: &[f32]) -> Vec<u8> {
    let mut out =
        format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n").into_bytes();
    for y in 0..height {
        let px: Vec<[u8; 4]> = (0..width)
            .map(|x| {
                let i = (y * width + x) * 3;
                float_to_rgbe([rgb[i], rgb[i + 1], rgb[i + 2]])
            })
            .collect();
        if !(8..=0x7fff).contains(&width) {
            for p in &px {
                out.extend_from_slice(p);
            }
            continue;
        }
        out.extend_from_slice(&[2, 2, (width >> 8) as u8, (width & 0xff) as u8]);
        for c in 0..4 {
            let plane: Vec<u8> = px.iter().map(|p| p[c]).collect();
            let mut x = 0;
            while x < width {
                // A run of at least 3 equal bytes is worth a run code.
                let mut run = 1;
                while x + run < width && run < 127 && plane[x + run] == plane[x] {
                    run += 1;
                }
                if run >= 3 {
                    out.push(128 + run as u8);
                    out.push(plane[x]);
                    x += run;
                    continue;
                }
                let start = x;
                while x < width && x - start < 128 {
                    let ahead =
                        x + 2 < width && plane[x] == plane[x + 1] && plane[x] == plane[x + 2];
                    if ahead {
                        break;
                    }
                    x += 1;
                }
                out.push((x - start) as u8);
                out.extend_from_slice(&plane[start..x]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_round_trip_within_the_mantissa() {
        for c in [
            [1.0, 0.5, 0.25],
            [1000.0, 3.0, 0.0],
            [1e-3, 2e-3, 5e-4],
            [0.0; 3],
        ] {
            let back = rgbe_to_float(float_to_rgbe(c));
            let m = c[0].max(c[1]).max(c[2]);
            for i in 0..3 {
                // 8-bit mantissa of the largest component: error < 1/128 of it.
                assert!(
                    (back[i] - c[i]).abs() <= m / 128.0 + 1e-30,
                    "{c:?} → {back:?}"
                );
            }
        }
        // Ward's known value: (128, 128, 128, 129) is 1.0.
        assert_eq!(rgbe_to_float([128, 128, 128, 129]), [1.0; 3]);
    }

    fn image(w: usize, h: usize) -> Vec<f32> {
        (0..w * h * 3)
            .map(|i| {
                let p = i / 3;
                // Runs (flat areas) and detail, over 10 stops.
                if (p / 5) % 2 == 0 {
                    2.0
                } else {
                    ((i * 37) % 101) as f32 / 7.0 + 0.01
                }
            })
            .collect()
    }

    #[test]
    fn images_round_trip_through_rle_and_flat_scanlines() {
        for (w, h) in [(40, 3), (5, 4), (300, 2)] {
            let rgb = image(w, h);
            let (w2, h2, back) = decode(&encode(w, h, &rgb)).unwrap();
            assert_eq!((w2, h2), (w, h));
            for (a, b) in rgb.iter().zip(&back) {
                assert!((a - b).abs() <= 14.5 / 128.0, "{a} {b}");
            }
        }
    }

    #[test]
    fn old_style_repeat_runs_decode() {
        let mut f = b"#?RADIANCE\n\n-Y 1 +X 6\n".to_vec();
        f.extend_from_slice(&[128, 64, 32, 129, 1, 1, 1, 4, 0, 0, 0, 0]);
        let (_, _, rgb) = decode(&f).unwrap();
        assert_eq!(&rgb[12..15], &[1.0, 0.5, 0.25]);
        assert_eq!(&rgb[15..18], &[0.0; 3]);
    }

    #[test]
    fn bad_files_give_one_line_errors() {
        let good = encode(16, 2, &image(16, 2));
        let cases: Vec<Vec<u8>> = vec![
            b"P6\n".to_vec(),
            b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n\0\0\0\0".to_vec(),
            b"#?RADIANCE\n\n+Y 1 +X 1\n\0\0\0\0".to_vec(),
            b"#?RADIANCE\n\n-Y 0 +X 1\n".to_vec(),
            good[..good.len() - 3].to_vec(),
            b"#?RADIANCE\n\n-Y 1 +X 8\n\x02\x02\x00\x09".to_vec(),
        ];
        for bytes in cases {
            let e = decode(&bytes).unwrap_err();
            assert!(!e.is_empty() && !e.contains('\n'), "{e}");
        }
    }
}
