//! One frame of the yarn pass, rendered offscreen and read back: what tests, benchmarks and the
//! headless CLI share.
//!
//! How it works: [`render_frame`] makes a multisampled `SRGB8_ALPHA8` [`OffscreenTarget`],
//! clears it to [`BACKGROUND`] (linear; GL encodes it to sRGB because `GL_FRAMEBUFFER_SRGB` is
//! on), draws with [`YarnRenderer::draw_measured`] inside a [`Queries`] pair (GPU time and
//! `GL_PRIMITIVES_GENERATED`, which counts what the last geometry stage emits: two ribbon
//! triangles per fiber segment drawn, none for culled, hidden or broken-off segments, nor for
//! the halo's strips), resolves and reads RGBA8, top row first.
//! [`foreground_fraction`], [`mean_luminance`] and [`srgb8_from_linear`] help tests judge the
//! image against the background and against a reference.

use crate::{Camera, ColorFormat, GlError, OffscreenTarget, Queries, QueryResults};
use crate::{RenderSettings, YarnRenderer};
use fibra_model::cloth::Cloth;
use glam::Vec3;
use glow::HasContext;

/// The clear colour of [`render_frame`], linear RGB (a dark blue-grey).
pub const BACKGROUND: [f32; 3] = [0.045, 0.05, 0.06];

/// Image size and samples per pixel of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSize {
    pub width: u32,
    pub height: u32,
    /// Multisampling samples per pixel (the driver may grant fewer).
    pub msaa: u32,
}

/// The sRGB encoding of a linear value in 0..1, as 8 bits (IEC 61966-2-1:
/// `12.92·c` for `c ≤ 0.0031308`, else `1.055·c^(1/2.4) − 0.055`).
pub fn srgb8_from_linear(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// [`BACKGROUND`] as the RGBA8 bytes [`render_frame`] reads back (± 1 for driver rounding).
pub fn background_rgba8() -> [u8; 4] {
    let [r, g, b] = BACKGROUND.map(srgb8_from_linear);
    [r, g, b, 255]
}

/// The multisampled sRGB target every offscreen frame draws into.
pub fn new_target(
    gl: &std::sync::Arc<glow::Context>,
    size: FrameSize,
) -> Result<OffscreenTarget, GlError> {
    new_target_as(gl, size, ColorFormat::Srgb8Alpha8)
}

/// Like [`new_target`] with a chosen colour format ([`ColorFormat::Rgba32F`] for HDR output).
pub fn new_target_as(
    gl: &std::sync::Arc<glow::Context>,
    size: FrameSize,
    format: ColorFormat,
) -> Result<OffscreenTarget, GlError> {
    OffscreenTarget::with_format(gl, size.width, size.height, size.msaa, format)
}

/// Bind `target` and clear it to [`BACKGROUND`] (colour and depth).
pub fn bind_and_clear(target: &OffscreenTarget) {
    target.bind();
    let gl = target.gl();
    let [r, g, b] = BACKGROUND;
    // SAFETY: clearing the framebuffer just bound on the target's own context.
    unsafe {
        gl.clear_color(r, g, b, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
    }
}

/// Render one frame of `renderer` seen by `camera`: RGBA8 rows (top first) and the queries of
/// the draw.
pub fn render_frame(
    renderer: &YarnRenderer,
    camera: &Camera,
    settings: &RenderSettings,
    size: FrameSize,
) -> Result<(Vec<u8>, QueryResults), GlError> {
    let gl = renderer.program.gl();
    let target = new_target(gl, size)?;
    bind_and_clear(&target);
    let mut queries = Queries::new(gl)?;
    let results =
        renderer.draw_measured(camera, size.width, size.height, settings, &mut queries)?;
    let rgba = target.read_rgba8()?;
    Ok((rgba, results))
}

/// Whether an RGBA8 `pixel`'s colour differs from `background` by more than `threshold` in
/// some channel (alpha ignored): a foreground pixel.
pub fn is_foreground(pixel: &[u8], background: [u8; 4], threshold: u8) -> bool {
    (0..3).any(|i| pixel[i].abs_diff(background[i]) > threshold)
}

/// Fraction of pixels of `rgba` that are [`is_foreground`]: the image's foreground coverage.
pub fn foreground_fraction(rgba: &[u8], background: [u8; 4], threshold: u8) -> f64 {
    let pixels = rgba.len() / 4;
    if pixels == 0 {
        return 0.0;
    }
    let fg = rgba
        .chunks_exact(4)
        .filter(|p| is_foreground(p, background, threshold))
        .count();
    fg as f64 / pixels as f64
}

/// The linear value of an 8-bit sRGB code (IEC 61966-2-1, the inverse of
/// [`srgb8_from_linear`]).
pub fn linear_from_srgb8(c: u8) -> f64 {
    let s = f64::from(c) / 255.0;
    if s <= 0.040_45 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// Mean relative luminance of `rgba` (sRGB bytes, alpha ignored), background included: the
/// linear radiance the picture sends on average, Y = 0.2126 R + 0.7152 G + 0.0722 B
/// (Rec. 709 / sRGB primaries, linear values). An image that is darker, thinner or has less
/// fuzz than another has a lower mean.
pub fn mean_luminance(rgba: &[u8]) -> f64 {
    let pixels = rgba.len() / 4;
    if pixels == 0 {
        return 0.0;
    }
    let sum: f64 = rgba
        .chunks_exact(4)
        .map(|p| {
            0.2126 * linear_from_srgb8(p[0])
                + 0.7152 * linear_from_srgb8(p[1])
                + 0.0722 * linear_from_srgb8(p[2])
        })
        .sum();
    sum / pixels as f64
}

/// The box around every control point of `cloth`, grown by one yarn radius.
pub fn cloth_bounds(cloth: &Cloth) -> (Vec3, Vec3) {
    let pad = Vec3::splat(cloth.yarn_radius);
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in cloth.curves.iter().flat_map(|c| &c.points) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_encoding_matches_the_standard_at_known_points() {
        assert_eq!(srgb8_from_linear(0.0), 0);
        assert_eq!(srgb8_from_linear(1.0), 255);
        // 0.5 linear is 0.7354 sRGB → 187.5; 0.0031308 is the knee, 12.92·c = 0.04045 → 10.3.
        assert_eq!(srgb8_from_linear(0.5), 188);
        assert_eq!(srgb8_from_linear(0.003_130_8), 10);
        assert_eq!(srgb8_from_linear(-1.0), 0);
        assert_eq!(srgb8_from_linear(2.0), 255);
    }

    #[test]
    fn luminance_is_the_mean_of_linear_rec709_luminance() {
        assert_eq!(linear_from_srgb8(0), 0.0);
        assert!((linear_from_srgb8(255) - 1.0).abs() < 1e-12);
        assert!((linear_from_srgb8(188) - 0.5).abs() < 3e-3);
        for c in [0u8, 7, 10, 11, 100, 200, 255] {
            let back = srgb8_from_linear(linear_from_srgb8(c) as f32);
            assert_eq!(back, c, "round trip of {c}");
        }
        let white = [255u8, 255, 255, 255];
        let black = [0u8, 0, 0, 255];
        let green = [0u8, 255, 0, 255];
        assert!((mean_luminance(&[white, black].concat()) - 0.5).abs() < 1e-9);
        assert!((mean_luminance(&green) - 0.7152).abs() < 1e-9);
        assert_eq!(mean_luminance(&[]), 0.0);
    }

    #[test]
    fn foreground_counts_pixels_off_the_background() {
        let bg = [10, 20, 30, 255];
        let img = [
            [10, 20, 30, 255],
            [12, 21, 30, 0],
            [10, 20, 40, 255],
            [0, 0, 0, 255],
        ];
        let flat: Vec<u8> = img.iter().flatten().copied().collect();
        assert_eq!(foreground_fraction(&flat, bg, 2), 0.5);
        assert_eq!(foreground_fraction(&flat, bg, 0), 0.75);
        assert_eq!(foreground_fraction(&[], bg, 0), 0.0);
    }
}
