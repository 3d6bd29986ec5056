//! GPU tests of the offscreen target: clear, read-back orientation, MSAA, resize, sRGB.
mod common;

use common::{context, pixel};
use fibra_gl::{ColorFormat, OffscreenTarget};
use glow::HasContext;

/// Clears the whole target to `rgba`, then the bottom-left `w × h` pixels to `corner`.
fn clear_with_corner(gl: &glow::Context, rgba: [f32; 4], corner: [f32; 4], w: i32, h: i32) {
    // SAFETY: clears of the bound framebuffer; scissor state is restored.
    unsafe {
        gl.clear_color(rgba[0], rgba[1], rgba[2], rgba[3]);
        gl.clear(glow::COLOR_BUFFER_BIT);
        gl.enable(glow::SCISSOR_TEST);
        gl.scissor(0, 0, w, h);
        gl.clear_color(corner[0], corner[1], corner[2], corner[3]);
        gl.clear(glow::COLOR_BUFFER_BIT);
        gl.disable(glow::SCISSOR_TEST);
    }
}

#[test]
fn clear_and_read_back_top_row_first() {
    let Some((ctx, gl)) = context() else { return };
    eprintln!("{}", ctx.renderer_info());
    let target = OffscreenTarget::new(&gl, 64, 32, 4).expect("target");
    target.bind();
    clear_with_corner(&gl, [0.0, 0.0, 1.0, 1.0], [1.0, 0.0, 0.0, 1.0], 8, 4);
    let img = target.read_rgba8().expect("read");
    assert_eq!(img.len(), 64 * 32 * 4);
    // GL's bottom-left corner must be the last rows of a top-row-first image.
    assert_eq!(pixel(&img, 64, 0, 31), [255, 0, 0, 255]);
    assert_eq!(pixel(&img, 64, 7, 28), [255, 0, 0, 255]);
    assert_eq!(pixel(&img, 64, 8, 31), [0, 0, 255, 255]);
    assert_eq!(pixel(&img, 64, 0, 27), [0, 0, 255, 255]);
    assert_eq!(pixel(&img, 64, 63, 0), [0, 0, 255, 255]);
    let red = img.chunks_exact(4).filter(|p| p[0] == 255).count();
    assert_eq!(red, 8 * 4);
}

#[test]
fn samples_are_clamped_to_the_driver_maximum() {
    let Some((_ctx, gl)) = context() else { return };
    // SAFETY: a parameter query on the current context.
    let max = unsafe { gl.get_parameter_i32(glow::MAX_SAMPLES) } as u32;
    eprintln!("GL_MAX_SAMPLES = {max}");
    let target = OffscreenTarget::new(&gl, 16, 16, 1000).expect("clamped, not refused");
    assert!(
        target.samples() <= max && target.samples() >= 1,
        "{}",
        target.samples()
    );
    let single = OffscreenTarget::new(&gl, 16, 16, 0).expect("single-sample target");
    assert_eq!(single.samples(), 0);
    single.bind();
    clear_with_corner(&gl, [0.0, 1.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], 1, 1);
    assert!(single
        .read_rgba8()
        .expect("read")
        .chunks_exact(4)
        .all(|p| p == [0, 255, 0, 255]));
}

#[test]
fn resize_changes_the_image_size() {
    let Some((_ctx, gl)) = context() else { return };
    let mut target = OffscreenTarget::new(&gl, 8, 8, 4).expect("target");
    target.resize(20, 10).expect("resize");
    assert_eq!(target.size(), (20, 10));
    target.bind();
    clear_with_corner(&gl, [1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 1.0], 20, 1);
    let img = target.read_rgba8().expect("read");
    assert_eq!(img.len(), 20 * 10 * 4);
    assert_eq!(pixel(&img, 20, 19, 9), [0, 0, 0, 255]);
    assert_eq!(pixel(&img, 20, 19, 8), [255, 255, 255, 255]);
}

#[test]
fn bad_sizes_are_errors_not_panics() {
    let Some((_ctx, gl)) = context() else { return };
    assert!(OffscreenTarget::new(&gl, 0, 8, 4).is_err());
    assert!(OffscreenTarget::new(&gl, 8, 1 << 30, 4).is_err());
}

#[test]
fn srgb_target_stores_encoded_bytes() {
    let Some((_ctx, gl)) = context() else { return };
    let target =
        OffscreenTarget::with_format(&gl, 4, 4, 4, ColorFormat::Srgb8Alpha8).expect("target");
    target.bind();
    // Linear 0.5 is sRGB-encoded as 1.055·0.5^(1/2.4) − 0.055 = 0.7354 → 188 (IEC 61966-2-1).
    let encoded = (1.055 * 0.5f64.powf(1.0 / 2.4) - 0.055) * 255.0;
    clear_with_corner(&gl, [0.5, 0.5, 0.5, 1.0], [0.5, 0.5, 0.5, 1.0], 1, 1);
    let img = target.read_rgba8().expect("read");
    // SAFETY: restoring the default state of a capability.
    unsafe { gl.disable(glow::FRAMEBUFFER_SRGB) };
    let got = f64::from(pixel(&img, 4, 2, 2)[0]);
    assert!((got - encoded).abs() <= 1.0, "got {got}, want {encoded:.1}");
}

#[test]
fn float_target_keeps_linear_values_above_one_top_row_first() {
    let Some((_ctx, gl)) = context() else { return };
    let target = OffscreenTarget::with_format(&gl, 8, 4, 4, ColorFormat::Rgba32F).expect("target");
    target.bind();
    // Neither clamped to 1 nor sRGB-encoded: the values come back as cleared.
    clear_with_corner(&gl, [0.25, 0.5, 3.0, 1.0], [7.5, 0.0, 0.125, 1.0], 2, 1);
    let img = target.read_rgba32f().expect("read");
    assert_eq!(img.len(), 8 * 4 * 4);
    let at = |x: usize, y: usize| &img[(y * 8 + x) * 4..(y * 8 + x) * 4 + 4];
    assert_eq!(
        at(0, 3),
        [7.5, 0.0, 0.125, 1.0],
        "bottom-left corner is the last row"
    );
    assert_eq!(at(1, 3), [7.5, 0.0, 0.125, 1.0]);
    assert_eq!(at(2, 3), [0.25, 0.5, 3.0, 1.0]);
    assert_eq!(at(0, 0), [0.25, 0.5, 3.0, 1.0]);
}
