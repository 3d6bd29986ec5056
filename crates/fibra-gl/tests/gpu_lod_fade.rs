//! Fibers fade in and out over a range of λ rather than appearing at once (issue 10 point 3).
//! A straight yarn is seen from a fixed camera with only its real (regular) fibers drawn, and
//! λ is swept by ω_LoD (seed §15) so that n = n_max·λ², the real fibers per ply, runs through
//! several whole numbers in steps of 0.04 with nothing else moving. The ink the fibers leave
//! (the summed difference from the background) must change smoothly with n: no step between
//! neighbouring λ larger than a third of one fiber's average ink. A fiber that popped in at
//! once would add a whole fiber's ink in one step. With CI=true a missing EGL device fails
//! instead of skipping.

#![allow(clippy::unwrap_used)]

mod common;

use fibra_gl::frame::{background_rgba8, render_frame, FrameSize};
use fibra_gl::{Camera, RenderSettings};
use glam::Vec3;

const SIZE: FrameSize = FrameSize {
    width: 320,
    height: 96,
    msaa: 4,
};

/// Summed |pixel − background| over the colour channels, in units of 255.
fn ink(img: &[u8]) -> f64 {
    let bg = background_rgba8();
    img.chunks(4)
        .map(|p| (0..3).map(|c| f64::from(p[c].abs_diff(bg[c]))).sum::<f64>())
        .sum::<f64>()
        / 255.0
}

/// λ of seed §15 from the fiber's and the ply's screen widths (twin of
/// `render/yarn_common.glsl lod_lambda`), solved for ω_LoD.
fn lod_width_for(lambda: f32, w_fiber: f32, w_ply: f32) -> f32 {
    w_fiber * w_ply / (lambda * (w_ply - w_fiber) + w_fiber)
}

#[test]
fn fibers_fade_in_over_a_range_of_lambda() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let pts: Vec<[f32; 3]> = (0..9).map(|i| [-0.8 + 0.2 * i as f32, 0.0, 0.0]).collect();
    let cloth = common::cloth(&[(false, &pts[..])], "rayon4", Some(0.1));
    let r = common::renderer(&gl, &cloth);
    let dist = 2.0;
    let cam = Camera {
        eye: Vec3::new(0.0, 0.0, dist),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 30.0,
        near: 0.5,
        far: 10.0,
    };
    let ppu = cam.pixels_per_unit_at_1(SIZE.height) / dist;
    let b = &r.block;
    let w_fiber = 2.0 * b.fiber_radius * ppu;
    let w_ply = 2.0 * b.ply_half_width * b.yarn_scale * ppu;
    let n_max = b.real_fibers_per_ply as f32;
    assert!(
        n_max >= 8.0 && w_fiber < w_ply,
        "n_max {n_max}, widths {w_fiber} {w_ply}"
    );
    let settings = |n: f32| RenderSettings {
        show_core: false,
        show_loop: false,
        show_hair: false,
        lod: true,
        yarn_lod_px: 0.0,
        lod_width_px: lod_width_for((n / n_max).sqrt(), w_fiber, w_ply),
        ..Default::default()
    };
    let (n_lo, n_hi, step) = (1.5f32, 6.5f32, 0.04f32);
    let steps = ((n_hi - n_lo) / step).round() as usize;
    let inks: Vec<f64> = (0..=steps)
        .map(|k| {
            let n = n_lo + step * k as f32;
            ink(&render_frame(&r, &cam, &settings(n), SIZE).unwrap().0)
        })
        .collect();
    let per_fiber = (inks[steps] - inks[0]) / f64::from(n_hi - n_lo);
    let (worst_at, worst) = inks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .enumerate()
        .fold((0, 0.0f64), |a, (i, d)| if d > a.1 { (i, d) } else { a });
    println!(
        "ink {:.1} → {:.1} over n = {n_lo}..{n_hi}: {per_fiber:.2} per fiber per ply; largest step {worst:.2} ({:.2} of a fiber) at n = {:.2}",
        inks[0],
        inks[steps],
        worst / per_fiber,
        n_lo + step * worst_at as f32
    );
    assert!(
        per_fiber > 1.0,
        "more fibers must leave more ink: {per_fiber}"
    );
    assert!(
        worst <= per_fiber / 3.0,
        "a fiber pops: the ink jumps by {worst:.2} ({:.2} of a fiber's) between n = {:.2} and {:.2}",
        worst / per_fiber,
        n_lo + step * worst_at as f32,
        n_lo + step * (worst_at + 1) as f32
    );
}
