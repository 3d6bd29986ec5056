//! HDR still output: linear radiance to an OpenEXR file, or exposed and tone-mapped to a PNG.
//!
//! How it works: when the output is `.exr` or `--tonemap`/`--exposure` is not the default, the
//! frame is rendered into a floating-point target (`GL_RGBA32F`: neither clamped nor
//! sRGB-encoded) and read back as linear floats ([`HdrArgs::wants_float`]). [`write_still`]
//! multiplies RGB by `2^EV` ([`tonemap::exposure_scale`]); an `.exr` then gets those values as
//! 32-bit float RGBA (ZIP-compressed scanlines, lossless, written with the `exr` crate into
//! memory and put in place with [`fibra_io::atomic::write_atomic`]), and a `.png` gets them
//! through the tone curve ([`Tonemap::apply`]) and the sRGB encoding
//! ([`fibra_gl::frame::srgb8_from_linear`]). Alpha is copied, never exposed or tone-mapped.
//! With the defaults (`--tonemap none`, `--exposure 0`) a PNG takes the old path: the sRGB
//! target's own encoding, so existing images stay byte-identical.

use crate::tonemap::{self, Tonemap};
use anyhow::{bail, Context, Result};
use fibra_gl::frame::srgb8_from_linear;
use glam::Vec3;
use std::path::Path;

/// The largest |--exposure|, stops: 2^64 is far past any radiance and still finite in f32.
pub const MAX_EXPOSURE_EV: f32 = 64.0;

/// Tone mapping and exposure of a still.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct HdrArgs {
    /// Tone curve of a PNG: agx (Sobotka's AgX), aces (Narkowicz's ACES fit) or none (clamp,
    /// the default). Not for .exr, which holds linear radiance.
    /// (Read as text and checked by [`HdrArgs::validate`], so a wrong name is a one-line error
    /// with exit status 1 like every other bad input.)
    #[arg(long, value_name = "agx|aces|none")]
    pub tonemap: Option<String>,
    /// Exposure, stops: linear radiance × 2^EV, before the tone curve (PNG) or as stored (EXR).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
}

/// Whether `path` names an OpenEXR file (by its extension, any case).
pub fn is_exr(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("exr"))
}

impl HdrArgs {
    /// The tone curve (`none` when not given or not a known name: [`HdrArgs::validate`] refuses
    /// those first).
    pub fn curve(&self) -> Tonemap {
        let name = self.tonemap.as_deref();
        name.and_then(|n| Tonemap::from_name(n).ok())
            .unwrap_or_default()
    }

    /// Whether tone curve and exposure are the defaults.
    pub fn is_default(&self) -> bool {
        self.curve() == Tonemap::None && self.exposure == 0.0
    }

    /// One-line errors for options that make no sense with the output `path`.
    pub fn validate(&self, path: &Path) -> Result<()> {
        if let Some(name) = &self.tonemap {
            Tonemap::from_name(name).map_err(anyhow::Error::msg)?;
        }
        if !(self.exposure.is_finite() && self.exposure.abs() <= MAX_EXPOSURE_EV) {
            bail!(
                "--exposure must be a finite number of stops within ±{MAX_EXPOSURE_EV}, got {}",
                self.exposure
            );
        }
        if is_exr(path) && self.tonemap.is_some() {
            bail!(
                "--tonemap is for PNG output; an .exr holds linear radiance: {}",
                path.display()
            );
        }
        Ok(())
    }

    /// Whether the frame must be rendered to a float target and written by [`write_still`].
    pub fn wants_float(&self, path: &Path) -> bool {
        is_exr(path) || !self.is_default()
    }
}

/// Linear RGBA floats (top row first) exposed and tone-mapped to sRGB RGBA8 bytes.
pub fn png_bytes(linear: &[f32], exposure_ev: f32, curve: Tonemap) -> Vec<u8> {
    let k = tonemap::exposure_scale(exposure_ev);
    let mut out = Vec::with_capacity(linear.len());
    for p in linear.chunks_exact(4) {
        let rgb = curve.apply(Vec3::new(p[0], p[1], p[2]) * k);
        out.extend(rgb.to_array().map(srgb8_from_linear));
        out.push((p[3].clamp(0.0, 1.0) * 255.0).round() as u8);
    }
    out
}

/// The OpenEXR file of `width × height` linear RGBA floats (top row first), RGB × `scale`.
pub fn exr_bytes(width: u32, height: u32, linear: &[f32], scale: f32) -> Result<Vec<u8>> {
    use exr::prelude::{Encoding, Image, SpecificChannels, Vec2, WritableImage};
    let w = width as usize;
    if linear.len() != w * height as usize * 4 {
        bail!(
            "{} floats is not a {width}×{height} RGBA image",
            linear.len()
        );
    }
    let pixels = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| {
        let p = &linear[(y * w + x) * 4..(y * w + x) * 4 + 4];
        (p[0] * scale, p[1] * scale, p[2] * scale, p[3])
    });
    let image =
        Image::from_encoded_channels((w, height as usize), Encoding::SMALL_LOSSLESS, pixels);
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| anyhow::anyhow!("cannot encode the EXR: {e}"))?;
    Ok(bytes.into_inner())
}

/// Writes the still `linear` (RGBA floats, top row first) to `path`, atomically: an `.exr` of
/// the exposed linear radiance, else a PNG exposed and tone-mapped.
pub fn write_still(
    path: &Path,
    width: u32,
    height: u32,
    linear: &[f32],
    args: &HdrArgs,
) -> Result<()> {
    if is_exr(path) {
        let bytes = exr_bytes(
            width,
            height,
            linear,
            tonemap::exposure_scale(args.exposure),
        )?;
        fibra_io::atomic::write_atomic(path, &bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        return Ok(());
    }
    let rgba = png_bytes(linear, args.exposure, args.curve());
    fibra_gl::write_png(path, width, height, &rgba)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_that_make_no_sense_are_refused() {
        let exr = Path::new("out.exr");
        let png = Path::new("out.png");
        let with = |tonemap: Option<&str>, exposure| HdrArgs {
            tonemap: tonemap.map(str::to_string),
            exposure,
        };
        assert!(with(None, 0.0).validate(exr).is_ok());
        assert!(with(None, 2.0).validate(exr).is_ok());
        assert!(with(Some("aces"), 0.0).validate(exr).is_err());
        assert!(with(Some("none"), 0.0)
            .validate(Path::new("A.EXR"))
            .is_err());
        assert!(with(Some("agx"), -3.0).validate(png).is_ok());
        assert!(with(Some("reinhard"), 0.0).validate(png).is_err());
        for bad in [f32::NAN, f32::INFINITY, 65.0] {
            assert!(with(None, bad).validate(png).is_err(), "{bad}");
        }
        assert!(!with(None, 0.0).wants_float(png));
        assert!(with(None, 0.0).wants_float(exr));
        assert!(with(Some("aces"), 0.0).wants_float(png));
        assert!(with(None, 0.5).wants_float(png));
    }

    #[test]
    fn png_bytes_expose_then_tone_map_then_encode() {
        let linear = [0.25, 0.5, 4.0, 1.0, 0.0, 0.1, 0.2, 0.5];
        let none = png_bytes(&linear, 0.0, Tonemap::None);
        assert_eq!(&none[..4], &[137, 188, 255, 255]);
        assert_eq!(none[7], 128, "alpha copied");
        // +1 EV doubles: 0.25 → 0.5 (188).
        assert_eq!(png_bytes(&linear, 1.0, Tonemap::None)[0], 188);
        let aces = png_bytes(&linear, 0.0, Tonemap::Aces);
        assert_eq!(aces[0], srgb8_from_linear(tonemap::aces(0.25)));
        assert_ne!(aces, none);
    }
}
