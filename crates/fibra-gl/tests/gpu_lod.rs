//! Level of detail keeps the coverage (issue 8): as the camera backs away from a knit swatch
//! step by step, the picture with LOD on covers at least as many pixels as the one with every
//! real fiber drawn (`lod: false`), less 2 %: what LOD removes, the wider cores, faded fibers
//! and yarn ribbons give back. (Brightness is judged against the exact reference, in
//! `crates/fibra/tests/cli_fidelity.rs`: LOD off is no reference for it, its inner fibers are a
//! texture too.) With CI=true a missing EGL device fails instead of skipping.

#![allow(clippy::unwrap_used)]

mod common;

use fibra_gl::frame::{
    background_rgba8, cloth_bounds, foreground_fraction, mean_luminance, render_frame, FrameSize,
};
use fibra_gl::{Camera, Framing, RenderSettings};

/// A pixel is covered when a channel is this far from the background.
const FG_THRESHOLD: u8 = 8;
/// LOD may lose this much of the covered fraction (relative).
const TOLERANCE: f64 = 0.02;

const SIZE: FrameSize = FrameSize {
    width: 160,
    height: 120,
    msaa: 4,
};

/// The camera `k` times as far as the one that frames the whole swatch.
fn at_distance(cloth: &fibra_model::cloth::Cloth, k: f32) -> Camera {
    let (lo, hi) = cloth_bounds(cloth);
    let f = Framing {
        aspect: SIZE.width as f32 / SIZE.height as f32,
        ..Default::default()
    };
    let whole = Camera::frame(lo, hi, 1, &f);
    let d = k * whole.eye.distance(whole.target);
    Camera::frame(
        lo,
        hi,
        1,
        &Framing {
            distance: Some(d),
            ..f
        },
    )
}

#[test]
fn lod_never_removes_more_coverage_than_it_gives_back() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let cloth = common::knit_cloth(4, 3, "cotton1");
    let r = common::renderer(&gl, &cloth);
    let on = RenderSettings::default();
    let off = RenderSettings {
        lod: false,
        ..RenderSettings::default()
    };
    let bg = background_rgba8();
    let mut failures = Vec::new();
    // From the framed view (yarn ≈ 8 px: fibers drop out) to 6× as far (yarn ≈ 1.3 px:
    // whole-yarn ribbons), in steps of about √2.
    for k in [1.0f32, 1.4, 2.0, 2.8, 4.0, 6.0] {
        let cam = at_distance(&cloth, k);
        let (a, qa) = render_frame(&r, &cam, &on, SIZE).unwrap();
        let (b, qb) = render_frame(&r, &cam, &off, SIZE).unwrap();
        let path = common::output_dir().join(format!("lod_step_{k:.1}.png"));
        fibra_gl::write_png(&path, SIZE.width, SIZE.height, &a).unwrap();
        let (ca, cb) = (
            foreground_fraction(&a, bg, FG_THRESHOLD),
            foreground_fraction(&b, bg, FG_THRESHOLD),
        );
        let (la, lb) = (mean_luminance(&a), mean_luminance(&b));
        let (dc, dl) = (ca / cb - 1.0, la / lb - 1.0);
        println!(
            "{k:.1}× framing: covered {ca:.4} vs {cb:.4} ({:+.1} %), luminance {la:.5} vs {lb:.5} \
             ({:+.1} %), primitives {} vs {}",
            100.0 * dc,
            100.0 * dl,
            qa.primitives_generated,
            qb.primitives_generated
        );
        assert!(cb > 0.01, "the swatch is drawn at {k}×");
        if dc < -TOLERANCE {
            failures.push(format!("{k}×: coverage {:+.1} %", 100.0 * dc));
        }
    }
    assert!(failures.is_empty(), "LOD loses coverage: {failures:?}");
}
