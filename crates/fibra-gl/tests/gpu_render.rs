//! The yarn pass on llvmpipe, image by image (issue #3): goldens per fiber type and of a knit
//! swatch, chunked draws equal single-patch draws, culling keeps every visible pixel and LOD
//! sheds primitives with distance, and every shared BCC model renders to a non-blank image.
//!
//! Goldens live in `tests/golden/`; `FIBRA_UPDATE_GOLDENS=1 cargo test -p fibra-gl --test
//! gpu_render` rewrites them (look at each before committing; refused under CI). With CI=true
//! (or CI=1) a missing EGL device, or a renderer other than llvmpipe, fails instead of
//! skipping. The golden tolerance is proven strict enough here too: a golden with a quarter of
//! its fibers moved fails it.

#![allow(clippy::unwrap_used)]

mod common;

use common::GOLDEN;
use fibra_gl::frame::FrameSize;
use fibra_gl::frame::{background_rgba8, cloth_bounds, foreground_fraction, render_frame};
use fibra_gl::{mean_abs_diff, Camera, Framing, RenderSettings, Tolerance, YarnRenderer};
use fibra_model::cloth::Cloth;
use glam::Vec3;
use std::path::Path;
use std::time::Instant;

/// A pixel is foreground when a channel is this far from the background.
const FG_THRESHOLD: u8 = 8;

/// A straight yarn along x through the origin, world yarn radius 0.1, 9 control points
/// (8 segments, so the fibers' twist gets up to 8 × 64 segments).
fn straight_cloth() -> Cloth {
    let pts: Vec<[f32; 3]> = (0..9).map(|i| [-0.8 + 0.2 * i as f32, 0.0, 0.0]).collect();
    common::cloth(&[(false, &pts[..])], "rayon4", Some(0.1))
}

/// Looking down −z at the origin from `distance`, y up.
fn front_camera(distance: f32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, distance),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 30.0,
        near: 0.5 * distance,
        far: 2.0 * distance,
    }
}

/// The camera `fibra render` would use for `cloth` (front view, y up) in an image of `size`.
fn framed(cloth: &Cloth, size: FrameSize, framing: Framing) -> Camera {
    let (lo, hi) = cloth_bounds(cloth);
    let f = Framing {
        aspect: size.width as f32 / size.height as f32,
        ..framing
    };
    Camera::frame(lo, hi, 1, &f)
}

fn zoom(z: f32) -> Framing {
    Framing {
        zoom: z,
        ..Default::default()
    }
}

/// Render and time one frame: (image, primitives generated, milliseconds of CPU wall time).
fn render(
    r: &YarnRenderer,
    cam: &Camera,
    s: &RenderSettings,
    size: FrameSize,
) -> (Vec<u8>, u64, f64) {
    let t = Instant::now();
    let (img, q) = render_frame(r, cam, s, size).unwrap_or_else(|e| panic!("{e}"));
    (img, q.primitives_generated, t.elapsed().as_secs_f64() * 1e3)
}

fn coverage(img: &[u8]) -> f64 {
    foreground_fraction(img, background_rgba8(), FG_THRESHOLD)
}

fn save(name: &str, size: FrameSize, img: &[u8]) {
    let path = common::output_dir().join(format!("{name}.png"));
    fibra_gl::write_png(&path, size.width, size.height, img).unwrap();
}

/// One fiber type shown: (name, [core, regular, loop, hair]).
const FIBER_TYPES: [(&str, [bool; 4]); 4] = [
    ("core", [true, false, false, false]),
    ("regular", [false, true, false, false]),
    ("loop", [false, false, true, false]),
    ("hair", [false, false, false, true]),
];

#[test]
fn each_fiber_type_matches_its_golden_and_differs_from_the_others() {
    let Some((ctx, gl)) = common::context() else {
        return;
    };
    let r = common::renderer(&gl, &straight_cloth());
    let size = FrameSize {
        width: 256,
        height: 112,
        msaa: 4,
    };
    let cam = front_camera(0.84);
    let mut images = Vec::new();
    for (name, [core, regular, lp, hair]) in FIBER_TYPES {
        let s = RenderSettings {
            show_core: core,
            show_regular: regular,
            show_loop: lp,
            show_hair: hair,
            ..Default::default()
        };
        let (img, prims, ms) = render(&r, &cam, &s, size);
        let cov = coverage(&img);
        let golden = common::check_golden(&ctx, &format!("straight_{name}"), size, &img, GOLDEN);
        println!(
            "{name:>8}: coverage {cov:.3}, primitives {prims}, {ms:.0} ms, vs golden {golden:?}"
        );
        save(&format!("straight_{name}"), size, &img);
        let least = if core || regular { 0.2 } else { 0.01 };
        assert!(
            cov > least,
            "{name} fibers cover {cov} of the image, want > {least}"
        );
        images.push((name, img));
    }
    for (i, (a, ia)) in images.iter().enumerate() {
        for (b, ib) in &images[i + 1..] {
            let d = mean_abs_diff(ia, ib);
            println!("mean |{a} − {b}| = {d:.2}");
            assert!(
                d > 4.0 * GOLDEN.mean,
                "{a} and {b} images differ by only {d}"
            );
        }
    }
}

#[test]
fn knit_swatch_matches_its_golden() {
    let Some((ctx, gl)) = common::context() else {
        return;
    };
    let cloth = common::knit_cloth(3, 2, "cotton1");
    let r = common::renderer(&gl, &cloth);
    let size = FrameSize {
        width: 192,
        height: 144,
        msaa: 4,
    };
    let cam = framed(&cloth, size, zoom(0.9));
    let (img, prims, ms) = render(&r, &cam, &RenderSettings::default(), size);
    let cov = coverage(&img);
    let golden = common::check_golden(&ctx, "knit_3x2", size, &img, GOLDEN);
    println!(
        "knit 3×2: {} patches, coverage {cov:.3}, primitives {prims}, {ms:.0} ms, vs golden {golden:?}",
        r.patch_count()
    );
    save("knit_3x2", size, &img);
    assert!((0.2..0.95).contains(&cov), "coverage {cov}");
}

/// The halo pass (render/yarn.tesc.glsl) draws the flyaways' halo of distant cloth, which
/// covers pixels the fibers and cores leave bare, and none of it counts as fiber segments; with
/// LOD off nothing stands for fibers it does not draw, and the halo changes no pixel.
#[test]
fn the_halo_pass_covers_more_of_distant_cloth_but_draws_no_fiber_segment() {
    use fibra_gl::yarn_renderer::YarnFeatures;
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let cloth = common::knit_cloth(3, 2, "cotton1");
    let halo = common::renderer(&gl, &cloth);
    let bare = common::renderer_with(
        &gl,
        &cloth,
        YarnFeatures {
            halo: false,
            ..YarnFeatures::ALL
        },
    );
    let size = FrameSize {
        width: 160,
        height: 120,
        msaa: 4,
    };
    // Twice and four times the framing distance: cores that stand for their plies, then
    // whole-yarn ribbons.
    for z in [2.0, 4.0] {
        let cam = framed(&cloth, size, zoom(z));
        let s = RenderSettings::default();
        let (with, prims_with, _) = render(&halo, &cam, &s, size);
        let (without, prims_without, _) = render(&bare, &cam, &s, size);
        let (cw, cb) = (coverage(&with), coverage(&without));
        println!("zoom {z}: covered {cw:.4} with the halo, {cb:.4} without; primitives {prims_with} vs {prims_without}");
        assert_eq!(prims_with, prims_without, "zoom {z}");
        assert!(cw > 1.005 * cb, "zoom {z}: {cw} vs {cb}");
        let no_lod = RenderSettings {
            lod: false,
            ..RenderSettings::default()
        };
        let (with, _, _) = render(&halo, &cam, &no_lod, size);
        let (without, _, _) = render(&bare, &cam, &no_lod, size);
        assert!(
            with == without,
            "zoom {z}: the halo changed a picture without LOD"
        );
    }
}

/// The yarn pass is opaque wherever it draws, and a blend a caller left on changes nothing:
/// the alpha its fragments write is coverage (alpha-to-coverage), which llvmpipe's
/// SAMPLE_ALPHA_TO_ONE stops turning to 1 once the fragment stage writes gl_SampleMask, as the
/// halo does. Before the fix 63 % of a default frame's pixels were partly transparent, and the
/// viewer (egui leaves blending on) drew the cloth 3 % darker than `fibra render`. The halo's
/// strips, which blend, give the caller's blend function, multisampling and depth writes back.
#[test]
fn the_yarn_pass_is_opaque_and_ignores_a_blend_left_on() {
    use glow::HasContext;
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let cloth = common::knit_cloth(3, 2, "cotton1");
    let r = common::renderer(&gl, &cloth);
    let size = FrameSize {
        width: 160,
        height: 120,
        msaa: 4,
    };
    // Twice the framing distance: cores that stand for their plies, whole-yarn ribbons and
    // their halo, all partly covered pixels.
    let cam = framed(&cloth, size, zoom(2.0));
    let s = RenderSettings::default();
    let (plain, _, _) = render(&r, &cam, &s, size);
    // SAFETY: GL state of the current context, reset below.
    unsafe {
        gl.enable(glow::BLEND);
        gl.blend_func(glow::SRC_ALPHA, glow::ONE_MINUS_SRC_ALPHA);
    }
    let (blended, _, _) = render(&r, &cam, &s, size);
    // The halo's strips past cores blend with their own function, single-sampled and writing
    // no depth (YarnRenderer::issue): the caller's state comes back but for the blend's switch.
    // SAFETY: queries of the current context's state.
    let (func, multisample, depth_writes) = unsafe {
        (
            [
                glow::BLEND_SRC_RGB,
                glow::BLEND_DST_RGB,
                glow::BLEND_SRC_ALPHA,
                glow::BLEND_DST_ALPHA,
            ]
            .map(|e| gl.get_parameter_i32(e) as u32),
            gl.is_enabled(glow::MULTISAMPLE),
            gl.get_parameter_i32(glow::DEPTH_WRITEMASK) != 0,
        )
    };
    unsafe { gl.disable(glow::BLEND) };
    assert_eq!(
        func,
        [
            glow::SRC_ALPHA,
            glow::ONE_MINUS_SRC_ALPHA,
            glow::SRC_ALPHA,
            glow::ONE_MINUS_SRC_ALPHA
        ]
    );
    assert!(
        multisample && depth_writes,
        "multisample {multisample}, depth writes {depth_writes}"
    );
    let alpha_min = plain.chunks_exact(4).map(|p| p[3]).min().unwrap();
    assert_eq!(alpha_min, 255, "a partly transparent pixel");
    assert!(coverage(&plain) > 0.05, "the swatch is drawn");
    assert!(
        plain == blended,
        "blending changed {} bytes",
        plain.iter().zip(&blended).filter(|(a, b)| a != b).count()
    );
}

#[test]
fn chunked_draws_equal_one_patch_per_draw() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let cloth = common::knit_cloth(3, 3, "rayon4");
    let r = common::renderer(&gl, &cloth);
    let size = FrameSize {
        width: 128,
        height: 96,
        msaa: 2,
    };
    let cam = framed(&cloth, size, zoom(1.0));
    let chunked = RenderSettings::default();
    let per_patch = r.vertices_per_patch_max(&chunked);
    let chunks = fibra_gl::draw_chunks(0, r.patch_count(), per_patch).len();
    println!(
        "{} patches, ≤ {per_patch} vertices each: {chunks} chunked draws",
        r.patch_count()
    );
    assert!(chunks > 1, "the scene must really be split");
    let single = RenderSettings {
        max_patches_per_draw: Some(1),
        ..RenderSettings::default()
    };
    let (a, pa, ms_a) = render(&r, &cam, &chunked, size);
    let (b, pb, ms_b) = render(&r, &cam, &single, size);
    let (mean, max) = (mean_abs_diff(&a, &b), fibra_gl::max_diff(&a, &b));
    println!(
        "chunked {pa} primitives in {ms_a:.0} ms, one patch per draw {pb} in {ms_b:.0} ms; \
         diff mean {mean} max {max}"
    );
    assert!(coverage(&a) > 0.2, "the swatch is drawn");
    assert_eq!(pa, pb, "same primitives");
    assert_eq!((mean, max), (0.0, 0), "pixel-identical");
}

/// A 6 × 4 swatch seen whole, at 160 × 120.
struct Swatch {
    cloth: Cloth,
    size: FrameSize,
}

fn swatch() -> Swatch {
    Swatch {
        cloth: common::knit_cloth(6, 4, "cotton1"),
        size: FrameSize {
            width: 160,
            height: 120,
            msaa: 2,
        },
    }
}

#[test]
fn culling_drops_primitives_but_no_visible_pixel() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let sw = swatch();
    let r = common::renderer(&gl, &sw.cloth);
    let (lo, hi) = cloth_bounds(&sw.cloth);
    // A close view of the top-left corner (0.3 of the whole-swatch distance): most of the
    // swatch lies outside the frustum.
    let whole = framed(&sw.cloth, sw.size, zoom(1.0));
    let corner = Framing {
        distance: Some(0.3 * whole.eye.distance(whole.target)),
        target: Some(lo + (hi - lo) * Vec3::new(0.2, 0.8, 0.5)),
        ..Default::default()
    };
    let cam = framed(&sw.cloth, sw.size, corner);
    let on = RenderSettings::default();
    let off = RenderSettings {
        cull: false,
        ..RenderSettings::default()
    };
    let (a, pa, ms_a) = render(&r, &cam, &on, sw.size);
    let (b, pb, ms_b) = render(&r, &cam, &off, sw.size);
    let (mean, max) = (mean_abs_diff(&a, &b), fibra_gl::max_diff(&a, &b));
    save("cull_corner", sw.size, &a);
    println!(
        "cull on: {pa} primitives ({ms_a:.0} ms), off: {pb} ({ms_b:.0} ms), ratio {:.2}; \
         coverage {:.3}; diff mean {mean} max {max}",
        pb as f64 / pa as f64,
        coverage(&a)
    );
    assert!(coverage(&a) > 0.3, "the corner view is mostly yarn");
    assert!(pa * 2 < pb, "culling drops at least half: {pa} of {pb}");
    assert_eq!((mean, max), (0.0, 0), "culling removed visible geometry");
    // The patches kept are exactly those the CPU twin of the control stage's sphere test keeps.
    let kept = u64::from(r.patches_in_view(&cam, sw.size.width, sw.size.height));
    let core_only = RenderSettings {
        lod: false,
        forced_segments: 2,
        show_regular: false,
        show_loop: false,
        show_hair: false,
        ..RenderSettings::default()
    };
    let (_, p_core, _) = render(&r, &cam, &core_only, sw.size);
    // Core ribbons: ply_count isolines × 2 segments × 2 triangles per kept patch.
    let gpu_kept = p_core / (4 * u64::from(r.block.ply_count));
    println!(
        "patches kept: GPU {gpu_kept}, CPU sphere test {kept}, of {}",
        r.patch_count()
    );
    assert_eq!(p_core % (4 * u64::from(r.block.ply_count)), 0);
    assert!(
        gpu_kept.abs_diff(kept) <= 2,
        "GPU keeps {gpu_kept} patches, the sphere test {kept}"
    );
}

/// The mean of each `k × k` block of an RGBA8 image `w` pixels wide (partial blocks dropped).
fn box_filter(img: &[u8], w: usize, k: usize) -> Vec<u8> {
    let h = img.len() / 4 / w;
    let mut out = Vec::with_capacity(img.len() / (k * k));
    for by in 0..h / k {
        for bx in 0..w / k {
            for c in 0..4 {
                let sum: u32 = (0..k * k)
                    .map(|j| u32::from(img[((by * k + j / k) * w + bx * k + j % k) * 4 + c]))
                    .sum();
                out.push((sum / (k * k) as u32) as u8);
            }
        }
    }
    out
}

/// The image moved one pixel left (the last column repeated).
fn shifted_one_pixel(img: &[u8], w: usize) -> Vec<u8> {
    (0..img.len())
        .map(|i| {
            if (i / 4) % w + 1 < w {
                img[i + 4]
            } else {
                img[i]
            }
        })
        .collect()
}

/// The camera `k` times as far as the one that frames the whole swatch, looking at its centre.
fn at_distance(sw: &Swatch, k: f32) -> Camera {
    let whole = framed(&sw.cloth, sw.size, zoom(1.0));
    let d = k * whole.eye.distance(whole.target);
    framed(
        &sw.cloth,
        sw.size,
        Framing {
            distance: Some(d),
            ..Default::default()
        },
    )
}

#[test]
fn lod_sheds_primitives_in_a_distant_view_and_changes_little() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let sw = swatch();
    let r = common::renderer(&gl, &sw.cloth);
    // Twice the framing distance: the swatch spans about 40 % of the image width.
    let cam = at_distance(&sw, 2.0);
    let off = RenderSettings {
        lod: false,
        ..RenderSettings::default()
    };
    let (on_img, on, ms_on) = render(&r, &cam, &RenderSettings::default(), sw.size);
    let (off_img, off, ms_off) = render(&r, &cam, &off, sw.size);
    save("lod_far_on", sw.size, &on_img);
    save("lod_far_off", sw.size, &off_img);
    let w = sw.size.width as usize;
    let mean = mean_abs_diff(&on_img, &off_img);
    let max = fibra_gl::max_diff(&on_img, &off_img);
    let shift = mean_abs_diff(&off_img, &shifted_one_pixel(&off_img, w));
    let coarse = mean_abs_diff(&box_filter(&on_img, w, 4), &box_filter(&off_img, w, 4));
    println!(
        "LOD on {on} primitives ({ms_on:.0} ms), off {off} ({ms_off:.0} ms): {:.1}× fewer; \
         image diff mean {mean:.2} max {max}, 4×4 blocks mean {coarse:.2}; \
         a one-pixel shift of the LOD-off image: mean {shift:.2}; coverage {:.3}",
        off as f64 / on as f64,
        coverage(&on_img)
    );
    assert!(coverage(&on_img) > 0.05, "the swatch is drawn");
    assert!(on * 4 <= off, "LOD must cut primitives 4×: {on} vs {off}");
    // LOD swaps sub-pixel fibers for ribbons of their mean colour (seed §15–16) and drops
    // flyaways narrower than ω_LoD, so pixels differ along the yarns' edges but not in blocks
    // of a few pixels; per pixel the change must stay well under that of moving the camera
    // by one pixel.
    assert!(
        mean < 0.75 * shift,
        "LOD changes the image by {mean}, a 1-px shift by {shift}"
    );
    assert!(coarse < 1.0, "4×4 block means differ by {coarse}");
}

#[test]
fn lod_primitives_shrink_as_the_camera_recedes() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let sw = swatch();
    let r = common::renderer(&gl, &sw.cloth);
    // Culling off: near views lose patches to the frustum, which is not what this measures.
    let s = RenderSettings {
        cull: false,
        ..RenderSettings::default()
    };
    let mut last = u64::MAX;
    for k in [0.35, 0.7, 1.4, 2.8] {
        let (img, prims, ms) = render(&r, &at_distance(&sw, k), &s, sw.size);
        println!(
            "distance {k:.2}× framing: {prims} primitives, coverage {:.3}, {ms:.0} ms",
            coverage(&img)
        );
        assert!(prims < last, "{prims} primitives at {k}×, {last} nearer");
        last = prims;
    }
}

/// Standard deviation of the luma (Rec. 601 weights) over the pixels off the background.
fn foreground_luma_std(img: &[u8]) -> f64 {
    let bg = background_rgba8();
    let luma: Vec<f64> = img
        .chunks_exact(4)
        .filter(|p| (0..3).any(|i| p[i].abs_diff(bg[i]) > FG_THRESHOLD))
        .map(|p| 0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
        .collect();
    let n = luma.len().max(1) as f64;
    let mean = luma.iter().sum::<f64>() / n;
    (luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt()
}

#[test]
fn every_shared_model_renders_a_non_blank_image() {
    let models = fibra_testdata::bcc_models();
    if models.is_empty() {
        return; // fibra-testdata already said SKIPPED (and fails under CI=true)
    }
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let size = FrameSize {
        width: 160,
        height: 120,
        msaa: 2,
    };
    for path in &models {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let t = Instant::now();
        let model = fibra_io::read_model(path).unwrap_or_else(|e| panic!("{e}"));
        let raw: Vec<(bool, &[[f32; 3]])> = model
            .curves
            .iter()
            .map(|c| (c.closed, c.points.as_slice()))
            .collect();
        let cloth = common::cloth(&raw, "cotton1", None);
        let load_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let r = common::renderer(&gl, &cloth);
        let upload_ms = t.elapsed().as_secs_f64() * 1e3;
        let (lo, hi) = cloth_bounds(&cloth);
        let f = Framing {
            aspect: size.width as f32 / size.height as f32,
            ..Default::default()
        };
        let cam = Camera::frame(lo, hi, model.up_dimension, &f);
        let (img, prims, ms) = render(&r, &cam, &RenderSettings::default(), size);
        save(&format!("model_{name}"), size, &img);
        let (cov, spread) = (coverage(&img), foreground_luma_std(&img));
        println!(
            "{name:>26}: {} patches, load {load_ms:.0} ms, upload {upload_ms:.0} ms, \
             render {ms:.0} ms, {prims} primitives, coverage {cov:.3}, luma std {spread:.1}",
            r.patch_count()
        );
        assert!((0.05..0.95).contains(&cov), "{name}: coverage {cov}");
        assert!(spread > 4.0, "{name}: a flat image (luma std {spread})");
    }
}

// ---- The golden rules themselves (no GPU needed) ----

/// The most common pixel of an RGBA8 image: the background of a golden.
fn most_common_pixel(img: &[u8]) -> [u8; 4] {
    let mut counts = std::collections::BTreeMap::new();
    for p in img.chunks_exact(4) {
        *counts.entry([p[0], p[1], p[2], p[3]]).or_insert(0u32) += 1;
    }
    counts.into_iter().max_by_key(|&(v, n)| (n, v)).unwrap().0
}

/// `img` with every `every`-th fiber crossing of each pixel column (a run of foreground pixels)
/// moved `shift` pixels down, onto the background; and the share of the foreground moved.
fn move_fibers(img: &[u8], w: usize, h: usize, every: usize, shift: usize) -> (Vec<u8>, f64) {
    let bg = most_common_pixel(img);
    let level = fibra_gl::CHANGE_LEVEL;
    let fg = |x: usize, y: usize| (0..3).any(|c| img[(y * w + x) * 4 + c].abs_diff(bg[c]) > level);
    let mut out = img.to_vec();
    let (mut moved, mut total) = (0usize, 0usize);
    for x in 0..w {
        let mut runs = Vec::new();
        let mut y = 0;
        while y < h {
            if fg(x, y) {
                let start = y;
                while y < h && fg(x, y) {
                    y += 1;
                }
                runs.push(start..y);
            } else {
                y += 1;
            }
        }
        total += runs.iter().map(|r| r.len()).sum::<usize>();
        let picked: Vec<_> = runs.into_iter().step_by(every).collect();
        for y in picked.iter().flat_map(|r| r.clone()) {
            out[(y * w + x) * 4..][..4].copy_from_slice(&bg);
        }
        for y in picked.iter().flat_map(|r| r.clone()) {
            moved += 1;
            if y + shift < h {
                let (from, to) = ((y * w + x) * 4, ((y + shift) * w + x) * 4);
                out[to..to + 4].copy_from_slice(&img[from..from + 4]);
            }
        }
    }
    (out, moved as f64 / total as f64)
}

#[test]
fn golden_tolerance_fails_when_a_quarter_of_the_fibers_move() {
    let mean_only = Tolerance {
        changed: f64::INFINITY,
        ..GOLDEN
    };
    // The sparse goldens, where a pixel column crosses the fibers one by one (in the dense ones
    // a column is one run of foreground).
    for name in ["straight_loop", "straight_hair"] {
        let path = common::golden_dir().join(format!("{name}.png"));
        let (w, h, golden) = fibra_gl::read_png(&path).unwrap();
        let (wu, hu) = (w as usize, h as usize);
        let out = common::output_dir().join(format!("perturbed_{name}.png"));
        let same = fibra_gl::compare_images(&out, w, h, &golden, &golden, GOLDEN).unwrap();
        assert_eq!(same.changed, 0.0);
        // A quarter of the fibers one pixel off fails, and on the changed share with room.
        let (quarter, share) = move_fibers(&golden, wu, hu, 4, 1);
        assert!(
            (0.2..0.35).contains(&share),
            "{name}: {share} of the foreground moved, want about a quarter"
        );
        let err = fibra_gl::compare_images(&out, w, h, &quarter, &golden, GOLDEN)
            .expect_err("a quarter of the fibers moved must fail the golden tolerance");
        let changed = fibra_gl::changed_share(&quarter, &golden);
        println!("{name}: {share:.3} of the foreground moved 1 px: {err}");
        assert!(changed > 3.0 * GOLDEN.changed, "{name}: changed {changed}");
        // The changed share is what makes the tolerance strict on sparse images: fewer fibers
        // moved (the first crossing of each column only) can pass the mean and still fail.
        let (fewer, share) = move_fibers(&golden, wu, hu, usize::MAX, 1);
        let by_mean = fibra_gl::compare_images(&out, w, h, &fewer, &golden, mean_only);
        let by_all = fibra_gl::compare_images(&out, w, h, &fewer, &golden, GOLDEN);
        println!(
            "{name}: {share:.3} moved 1 px: mean-only tolerance {}, golden tolerance {}",
            if by_mean.is_ok() { "passes" } else { "fails" },
            if by_all.is_ok() { "passes" } else { "fails" },
        );
        assert!(
            by_all.is_err(),
            "{name}: {share} of the foreground moved passes"
        );
        if name == "straight_hair" {
            assert!(
                by_mean.is_ok(),
                "the mean alone misses this (measured: mean 0.89)"
            );
        }
        // Control: scattered pixels flipped entirely (1 % of the foreground) still pass.
        let bg = most_common_pixel(&golden);
        let mut jitter = golden.clone();
        let fg: Vec<usize> = (0..wu * hu)
            .filter(|&i| (0..3).any(|c| golden[i * 4 + c].abs_diff(bg[c]) > 8))
            .collect();
        for &i in fg.iter().step_by(100) {
            jitter[i * 4..][..4].copy_from_slice(&bg);
        }
        let d = fibra_gl::compare_images(&out, w, h, &jitter, &golden, GOLDEN)
            .unwrap_or_else(|e| panic!("{name}: 1 % of the pixels flipped must pass: {e}"));
        assert!(d.changed > 0.0, "{name}");
    }
}

/// Runs `probe_check_golden` in a child process: `CI` and `FIBRA_UPDATE_GOLDENS` as given,
/// renderer `renderer`, golden folder `dir` (holding `probe.png` or not).
fn run_golden_probe(dir: &Path, renderer: &str, ci: Option<&str>, update: bool) -> (bool, String) {
    let mut cmd = std::process::Command::new(std::env::current_exe().unwrap());
    cmd.args(["--ignored", "--exact", "probe_check_golden", "--nocapture"])
        .env("FIBRA_PROBE_DIR", dir)
        .env("FIBRA_PROBE_RENDERER", renderer)
        .env_remove("CI")
        .env_remove("FIBRA_UPDATE_GOLDENS");
    if let Some(ci) = ci {
        cmd.env("CI", ci);
    }
    if update {
        cmd.env("FIBRA_UPDATE_GOLDENS", "1");
    }
    let out = cmd.output().unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

fn probe_image() -> Vec<u8> {
    (0..16u8)
        .flat_map(|i| [i * 16, 255 - i * 16, 7, 255])
        .collect()
}

#[test]
#[ignore = "run by goldens_are_never_written_or_skipped_under_ci in a child process"]
fn probe_check_golden() {
    let dir = std::path::PathBuf::from(std::env::var_os("FIBRA_PROBE_DIR").unwrap());
    let renderer = std::env::var("FIBRA_PROBE_RENDERER").unwrap();
    let size = FrameSize {
        width: 4,
        height: 4,
        msaa: 1,
    };
    let d = common::check_golden_in(&dir, &renderer, "probe", size, &probe_image(), GOLDEN);
    println!("probe result: {d:?}");
}

#[test]
fn goldens_are_never_written_or_skipped_under_ci() {
    let dir = &common::output_dir().join(format!("golden-probe-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let golden = dir.join("probe.png");
    let llvmpipe = "llvmpipe (LLVM 19.1.7, 256 bits)";
    let other = "NVIDIA H100 80GB HBM3/PCIe/SSE2";
    for ci in ["true", "1"] {
        let (ok, text) = run_golden_probe(dir, llvmpipe, Some(ci), true);
        assert!(
            !ok && text.contains("FIBRA_UPDATE_GOLDENS=1 is refused under CI"),
            "{text}"
        );
        assert!(!golden.exists(), "CI={ci} wrote a golden");
    }
    // Outside CI the update writes the golden (so the refusal above is CI's doing).
    let (ok, text) = run_golden_probe(dir, llvmpipe, None, true);
    assert!(ok && text.contains("UPDATED golden"), "{text}");
    assert_eq!(fibra_gl::read_png(&golden).unwrap().2, probe_image());
    // Compared on llvmpipe, under CI or not.
    let (ok, text) = run_golden_probe(dir, llvmpipe, Some("1"), false);
    assert!(ok && text.contains("probe result: Some("), "{text}");
    // Another renderer: a loud skip outside CI, a failure under it.
    let (ok, text) = run_golden_probe(dir, other, None, false);
    assert!(
        ok && text.contains("SKIPPED golden comparison probe"),
        "{text}"
    );
    assert!(text.contains("probe result: None"), "{text}");
    for ci in ["true", "1"] {
        let (ok, text) = run_golden_probe(dir, other, Some(ci), false);
        assert!(
            !ok && text.contains("goldens are llvmpipe's and this is NVIDIA"),
            "{text}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn passes_over_only_the_patches_they_may_draw_change_no_pixel() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let cloth = common::knit_cloth(3, 2, "cotton1");
    let r = common::renderer(&gl, &cloth);
    let size = FrameSize {
        width: 160,
        height: 120,
        msaa: 4,
    };
    let off = RenderSettings {
        patch_lists: false,
        ..RenderSettings::default()
    };
    // Close (fibers and cores, part of the swatch out of the frame, the capped fibers'
    // flyaways), at the framing distance, and far (cores with the halo's strips, then
    // whole-yarn ribbons), with and without the halo pass (LOD off: none; the capped fibers'
    // flyaways everywhere).
    let mut strips = 0;
    for (z, lod) in [
        (0.3, true),
        (1.0, true),
        (2.0, true),
        (6.0, true),
        (1.0, false),
    ] {
        let cam = framed(&cloth, size, zoom(z));
        let on = RenderSettings {
            lod,
            ..RenderSettings::default()
        };
        let off = RenderSettings { lod, ..off.clone() };
        let (listed, q_on) = render_frame(&r, &cam, &on, size).unwrap_or_else(|e| panic!("{e}"));
        let (all, q_off) = render_frame(&r, &cam, &off, size).unwrap_or_else(|e| panic!("{e}"));
        assert!(coverage(&all) > 0.002, "zoom {z}: the swatch is drawn");
        assert!(q_off.primitives_generated > 0, "zoom {z}: nothing drawn");
        assert_eq!(
            (q_on.primitives_generated, q_on.halo_strip_triangles),
            (q_off.primitives_generated, q_off.halo_strip_triangles),
            "zoom {z}, lod {lod}"
        );
        assert!(
            listed == all,
            "zoom {z}, lod {lod}: the lists changed {} bytes",
            listed.iter().zip(&all).filter(|(a, b)| a != b).count()
        );
        strips += q_on.halo_strip_triangles;
        if z <= 0.3 || !lod {
            // Fibers over ω_LoD wide: the capped fibers' flyaways were among what was drawn,
            // from the lists (one draw per 64 of the most in a listed patch) and without
            // (as many draws as all capped fibers take).
            let bare = RenderSettings {
                capped_flyaways: false,
                ..on.clone()
            };
            let (_, q_bare) = render_frame(&r, &cam, &bare, size).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                q_bare.primitives_generated < q_on.primitives_generated,
                "zoom {z}, lod {lod}: no capped flyaway drawn ({} segments either way)",
                q_on.primitives_generated
            );
        }
    }
    // The halo's strips past cores were among what the lists chose.
    assert!(strips > 0, "no view had strips of halo past cores");
}

/// Segments follow the yarn's bends, not only its screen length (`segment_bend_deg`,
/// yarn.tesc.glsl): on a closed ring of eight control points every patch turns by 45°, so
/// with segments by length alone out of the picture (a huge `segment_px`: one per patch) a
/// bend of at most 30° per segment draws two per patch, twice the primitives, and one of at
/// most 50° draws one; a straight yarn gets no more segments for it, nor does a patch under a
/// pixel long.
#[test]
fn a_bending_yarn_gets_a_segment_per_bend_of_segment_bend() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let ring: Vec<[f32; 3]> = (0..8)
        .map(|i| {
            let a = i as f32 * std::f32::consts::FRAC_PI_4;
            [0.6 * a.cos(), 0.6 * a.sin(), 0.0]
        })
        .collect();
    let ring = common::cloth(&[(true, &ring[..])], "cotton1", Some(0.05));
    let straight = straight_cloth();
    let size = FrameSize {
        width: 160,
        height: 120,
        msaa: 4,
    };
    let prims_at = |cloth: &Cloth, bend: f32, zoom: f32| {
        let r = common::renderer(&gl, cloth);
        let cam = framed(
            cloth,
            size,
            Framing {
                zoom,
                ..Default::default()
            },
        );
        // No hairs and LOD off (the same isolines at every setting). A fiber whose periods
        // change kind shows or hides each segment by its start's kind, so where a segment
        // ends moves a few of them: the counts agree to 1 %, not exactly.
        // The main pass's isolines only: the capped fibers' flyaways add segments of their own.
        let s = RenderSettings {
            segment_px: 1000.0,
            segment_bend_deg: bend,
            show_hair: false,
            lod: false,
            capped_flyaways: false,
            ..RenderSettings::default()
        };
        render(&r, &cam, &s, size).1
    };
    let prims = |cloth: &Cloth, bend: f32| prims_at(cloth, bend, 1.0);
    let (ring_off, ring_30, ring_50) = (prims(&ring, 0.0), prims(&ring, 30.0), prims(&ring, 50.0));
    let (straight_off, straight_30) = (prims(&straight, 0.0), prims(&straight, 30.0));
    println!(
        "ring: {ring_off} primitives by length alone, {ring_30} with 30° a segment, {ring_50} \
         with 50°; straight: {straight_off} and {straight_30}"
    );
    assert!(ring_off > 0, "the ring is drawn");
    let twice = ring_30 as f64 / (2 * ring_off) as f64;
    assert!(
        (twice - 1.0).abs() < 0.01,
        "two segments per 45° patch: {twice:.4} of twice"
    );
    assert_eq!(ring_50, ring_off, "one segment per 45° patch");
    assert_eq!(straight_30, straight_off, "a straight yarn has no bend");
    // Sixty times as far a patch is under a pixel long: no segment more (at most one a pixel).
    let (far_off, far_30) = (prims_at(&ring, 0.0, 60.0), prims_at(&ring, 30.0, 60.0));
    println!("the ring 60 times as far: {far_off} and {far_30}");
    assert!(far_off > 0, "the far ring is drawn");
    assert_eq!(far_30, far_off, "a sub-pixel patch keeps one segment");
}
