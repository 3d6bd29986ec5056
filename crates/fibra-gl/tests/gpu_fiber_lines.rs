//! The exact-geometry reference pass on llvmpipe: when every fiber of a yarn is real and the
//! core is hidden, the real-time yarn pass and the reference pass (CPU-generated polylines)
//! draw the same picture. With CI=true a missing EGL device fails instead of skipping.

#![allow(clippy::unwrap_used)]

use fibra_gen::CurveSamples;
use fibra_gl::fiber_lines::{
    lines_program, FiberLineBatch, FiberLineVertex, FiberLines, KIND_REGULAR,
};
use fibra_gl::yarn_renderer::yarn_program;
use fibra_gl::{Camera, ColorFormat, CoreImages, OffscreenTarget, RenderSettings, YarnRenderer};
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::presets::preset;
use fibra_model::yarn::{fiber_point_in_yarn, ply_center_in_yarn};
use glam::Vec3;
use glow::HasContext;
use std::sync::Arc;

const SIZE: u32 = 96;
const CLEAR: [f32; 3] = [0.045, 0.05, 0.06];

/// A gently curved yarn of 2 plies × 12 fibers: within the yarn pass's real-fiber limit.
fn all_real_cloth() -> Cloth {
    let pts: Vec<[f32; 3]> = (0..6)
        .map(|i| [i as f32 * 0.2 - 0.5, 0.05 * (i as f32).sin(), 0.0])
        .collect();
    let mut p = preset("rayon4").unwrap();
    p.fibers_per_ply = 12;
    p.flyaways = false;
    let opts = ClothOptions {
        yarn_radius: Some(0.08),
        seed: 5,
        ..Default::default()
    };
    Cloth::new(&[(false, &pts[..])], p, &opts).unwrap()
}

/// Every generated polyline as one strip (no flyaways: one per fiber, vertex k at sample k),
/// tangents by central differences, offsets from the ply center by the yarn model.
/// Two crossing rayon4 yarns without flyaways, every fiber real: the upper one (z = 0.3,
/// toward a light from above) shadows the lower one.
fn crossing_yarns() -> Cloth {
    let a: Vec<[f32; 3]> = (0..5).map(|i| [i as f32 * 0.25 - 0.5, 0.0, 0.0]).collect();
    let b: Vec<[f32; 3]> = (0..5).map(|i| [0.0, i as f32 * 0.25 - 0.5, 0.3]).collect();
    let mut p = preset("rayon4").unwrap();
    p.flyaways = false;
    let opts = ClothOptions {
        yarn_radius: Some(0.08),
        ..Default::default()
    };
    Cloth::new(&[(false, &a[..]), (false, &b[..])], p, &opts).unwrap()
}

/// An 8×4 core texture of one fully covered, camera-facing texel (the passes compared here
/// draw no cores: `show_core` off): its two images' bytes, for [`flat_core`].
fn flat_core_texels() -> (Vec<u8>, Vec<u8>) {
    (
        [128u8, 128, 128, 255].repeat(32),
        [128u8, 255, 200, 255].repeat(32),
    )
}

fn flat_core<'a>(nd: &'a [u8], dr: &'a [u8]) -> CoreImages<'a> {
    CoreImages {
        width: 8,
        height: 4,
        normal_depth_coverage: nd,
        direction_radial: dr,
    }
}

fn batch_of(cloth: &Cloth) -> FiberLineBatch {
    batch_framed(cloth, true)
}

/// Like [`batch_of`]; without `yarn_frame` every vertex claims to lie on the yarn axis (what
/// the exact pass knew before it had an environment).
fn batch_framed(cloth: &Cloth, yarn_frame: bool) -> FiberLineBatch {
    let mut batch = FiberLineBatch::default();
    let t = &cloth.table;
    let per_curve = t.ply_count * t.fibers_per_ply;
    let half = cloth.params.ellipse_long.max(cloth.params.ellipse_short);
    let mut n = 0u32;
    fibra_gen::generate(cloth, &Default::default(), &|_, _| {}, |pts, _| {
        let (curve, ply, j) = (
            n / per_curve,
            (n % per_curve) / t.fibers_per_ply,
            n % t.fibers_per_ply,
        );
        let s = CurveSamples::new(cloth, curve as usize, cloth.params.z_step);
        assert_eq!(s.len(), pts.len(), "one polyline per fiber");
        let (f, row) = t.fiber(ply, j);
        let p: Vec<Vec3> = pts.iter().map(|q| Vec3::from_array(*q)).collect();
        let strip: Vec<FiberLineVertex> = (0..p.len())
            .map(|i| {
                let tangent = p[(i + 1).min(p.len() - 1)] - p[i.saturating_sub(1)];
                let q = fiber_point_in_yarn(&cloth.consts, f, row, s.z[i]);
                let d = q.p - ply_center_in_yarn(&cloth.consts, ply, s.z[i]);
                let (nn, bb) = (s.normal[i], s.binormal[i]);
                let offset = (d.x * nn + d.y * bb) / half;
                let v = FiberLineVertex::new(
                    p[i],
                    s.z[i],
                    tangent,
                    KIND_REGULAR,
                    ply as u8,
                    offset,
                    curve,
                );
                match yarn_frame {
                    true => v.with_yarn_frame((q.p.x * nn + q.p.y * bb) / half, nn.cross(bb)),
                    false => v,
                }
            })
            .collect();
        batch.push_strip(&strip);
        n += 1;
        Ok::<(), ()>(())
    })
    .unwrap();
    batch
}

fn camera() -> Camera {
    Camera::frame(
        Vec3::new(-0.6, -0.2, -0.2),
        Vec3::new(0.6, 0.2, 0.2),
        1,
        &Default::default(),
    )
}

fn render(gl: &Arc<glow::Context>, draw: impl FnOnce()) -> Vec<u8> {
    let target = OffscreenTarget::with_format(gl, SIZE, SIZE, 4, ColorFormat::Srgb8Alpha8).unwrap();
    target.bind();
    // SAFETY: clearing the bound framebuffer of the current context.
    unsafe {
        gl.clear_color(CLEAR[0], CLEAR[1], CLEAR[2], 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
    }
    draw();
    target.resolve();
    target.read_rgba8().unwrap()
}

/// Pixels that are not the background.
fn coverage(img: &[u8]) -> f64 {
    let bg = img[..4].to_vec();
    img.chunks(4).filter(|p| p[..3] != bg[..3]).count() as f64 / (img.len() / 4) as f64
}

#[test]
fn reference_pass_matches_the_yarn_pass_when_all_fibers_are_real() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    let cloth = all_real_cloth();
    let colors = [[0.8, 0.45, 0.25]];
    let settings = RenderSettings {
        show_core: false,
        lod: false,
        cull: false,
        ao: false,
        ..Default::default()
    };
    let cam = camera();
    let (nd, dr) = flat_core_texels();
    let core = flat_core(&nd, &dr);
    let yarn =
        YarnRenderer::new(&gl, &cloth, core, &colors, yarn_program(&gl, None).unwrap()).unwrap();
    let realtime = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &settings).unwrap());
    let lines = FiberLines::new(&gl, &cloth, &colors, lines_program(&gl).unwrap()).unwrap();
    let batch = batch_of(&cloth);
    assert_eq!(batch.vertices.len(), batch.indices.len() + 1 - 24);
    let exact = render(&gl, || {
        lines.begin(&cam, SIZE, SIZE, &settings, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    if let Some(dir) = std::env::var_os("FIBRA_DUMP") {
        let dir = std::path::Path::new(&dir);
        fibra_gl::write_png(&dir.join("lines_realtime.png"), SIZE, SIZE, &realtime).unwrap();
        fibra_gl::write_png(&dir.join("lines_exact.png"), SIZE, SIZE, &exact).unwrap();
    }
    let (cr, ce) = (coverage(&realtime), coverage(&exact));
    let diff = fibra_gl::mean_abs_diff(&realtime, &exact);
    let plain_changed = fibra_gl::changed_share(&realtime, &exact);
    println!("coverage real-time {cr:.3}, exact {ce:.3}; mean |Δ| {diff:.2} of 255, {plain_changed:.3} changed");
    assert!(ce > 0.1, "the reference pass draws the yarn: coverage {ce}");
    assert!((cr - ce).abs() < 0.05 * cr, "coverage {cr} vs {ce}");
    assert!(diff < 1.5, "mean channel difference {diff}");

    // The kind reaches the geometry stage: hiding regular fibers hides everything.
    let hidden = RenderSettings {
        show_regular: false,
        ..settings.clone()
    };
    let none = render(&gl, || {
        lines.begin(&cam, SIZE, SIZE, &hidden, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    assert_eq!(coverage(&none), 0.0);

    // The physically based fiber and self-shadows read the same offsets in both passes.
    let pbr = RenderSettings {
        pbr: true,
        self_shadows: true,
        self_shadow_density: 6.0,
        ao: true,
        ..settings.clone()
    };
    let realtime = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &pbr).unwrap());
    let exact = render(&gl, || {
        lines.begin(&cam, SIZE, SIZE, &pbr, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    let diff_pbr = fibra_gl::mean_abs_diff(&realtime, &exact);
    let pbr_only = RenderSettings {
        self_shadows: false,
        ..pbr.clone()
    };
    let rt_pbr = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &pbr_only).unwrap());
    let ex_pbr = render(&gl, || {
        lines.begin(&cam, SIZE, SIZE, &pbr_only, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    let diff_pbr_only = fibra_gl::mean_abs_diff(&rt_pbr, &ex_pbr);
    let rt_plain = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &settings).unwrap());
    let pbr_changes = fibra_gl::mean_abs_diff(&rt_pbr, &rt_plain);
    let (pair_changed, pbr_changed) = (
        fibra_gl::changed_share(&rt_pbr, &ex_pbr),
        fibra_gl::changed_share(&rt_pbr, &rt_plain),
    );
    println!(
        "pbr alone: mean |Δ| {diff_pbr_only:.2}, {pair_changed:.3} of the foreground changed; \
         pbr vs the plain fiber: mean |Δ| {pbr_changes:.2}, {pbr_changed:.3} changed"
    );
    // The physically based fiber (Chiang et al.) reads the normal (where the view ray meets the
    // fiber) as the plain diffuse term does: the two passes agree on it about as well as on
    // the plain shading (whose pair changes `plain_changed` of the pixels), not better.
    assert!(
        diff_pbr_only < 0.5 && pair_changed < 1.6 * plain_changed,
        "pbr alone: mean channel difference {diff_pbr_only}, {pair_changed} changed (plain pair {plain_changed})"
    );
    // Control: the physically based fiber changes most of the yarn, so the pair could differ.
    assert!(
        pbr_changed > 0.5 && pbr_changed > 3.0 * pair_changed,
        "pbr changes only {pbr_changed} of the foreground: the pair shows nothing"
    );
    let flat = render(&gl, || {
        let plain = RenderSettings {
            self_shadows: false,
            ..pbr.clone()
        };
        lines.begin(&cam, SIZE, SIZE, &plain, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    let self_shadowed = fibra_gl::mean_abs_diff(&flat, &exact);
    println!("pbr + self-shadows: mean |Δ| {diff_pbr:.2}; self-shadows change {self_shadowed:.2}");
    assert!(
        diff_pbr < 0.5,
        "pbr and self-shadows: mean channel difference {diff_pbr}"
    );
    assert!(
        self_shadowed > 1.0,
        "self-shadows darken the yarn: {self_shadowed}"
    );
}

#[test]
fn every_fiber_casts_into_the_shadow_map() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    // Two crossing yarns of every fiber; the upper one (toward the light) shadows the lower one.
    let cloth = crossing_yarns();
    let lines =
        FiberLines::new(&gl, &cloth, &[[0.8, 0.8, 0.8]], lines_program(&gl).unwrap()).unwrap();
    let batch = batch_of(&cloth);
    let cam = Camera::frame(
        Vec3::new(-0.6, -0.6, -0.1),
        Vec3::new(0.6, 0.6, 0.4),
        1,
        &Default::default(),
    );
    // Slanted: the upper yarn's shadow falls beside it, where the camera (from +z) sees it.
    let s = RenderSettings {
        light_direction: Vec3::new(1.0, 0.0, 1.0).normalize(),
        ..Default::default()
    };
    let lit = render(&gl, || {
        lines.begin(&cam, SIZE, SIZE, &s, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    let shadowed = render(&gl, || {
        // SAFETY: a state query on the current context: the frame's framebuffer.
        let fbo = unsafe { gl.get_parameter_i32(glow::DRAW_FRAMEBUFFER_BINDING) };
        let sh = lines
            .begin_shadow(&RenderSettings {
                shadows: true,
                ..s.clone()
            })
            .unwrap();
        lines.draw_shadow(&sh, &batch).unwrap();
        // SAFETY: restoring the frame's framebuffer and viewport.
        unsafe {
            let fb = std::num::NonZeroU32::new(fbo as u32).map(glow::NativeFramebuffer);
            gl.bind_framebuffer(glow::FRAMEBUFFER, fb);
            gl.viewport(0, 0, SIZE as i32, SIZE as i32);
        }
        lines.begin(&cam, SIZE, SIZE, &s, Some(&sh)).unwrap();
        lines.draw(&batch).unwrap();
    });
    // Darkening per image half: the shadow falls on the lower yarn's arm away from the light
    // (world −x, the left half as seen from +z), and nothing gets brighter.
    let mut drop = [0i64; 2];
    for (i, (p, q)) in lit.chunks(4).zip(shadowed.chunks(4)).enumerate() {
        let d: i64 = (0..3).map(|k| p[k] as i64 - q[k] as i64).sum();
        assert!(d >= 0, "a pixel got brighter with shadows");
        drop[usize::from(i % SIZE as usize >= SIZE as usize / 2)] += d;
    }
    println!("darkening: left half {}, right half {}", drop[0], drop[1]);
    assert!(coverage(&shadowed) > 0.05);
    assert!(drop[0] > 2000 && drop[0] > 10 * drop[1], "{drop:?}");
}

/// FLIP (LDR, 67 ppd) of `test` against `reference`, both `SIZE`² RGBA8, averaged over the
/// foreground (pixels that are not the background in either image).
fn flip(reference: &[u8], test: &[u8]) -> f64 {
    let img =
        |px: &[u8]| fibra_flip::SrgbImage::from_rgba8(SIZE as usize, SIZE as usize, px).unwrap();
    let map = fibra_flip::flip(&img(reference), &img(test), fibra_flip::DEFAULT_PPD).unwrap();
    let bg = &reference[..3];
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (i, v) in map.values.iter().enumerate() {
        if reference[4 * i..4 * i + 3] != *bg || test[4 * i..4 * i + 3] != *bg {
            sum += f64::from(*v);
            n += 1;
        }
    }
    sum / n.max(1) as f64
}

/// The ambient table of `cloth`'s yarn type as both passes upload it.
fn ambient_of(cloth: &Cloth) -> fibra_gen::AmbientTable {
    fibra_gen::compute_ambient_table(&cloth.params, &cloth.table, cloth.seed, &Default::default())
}

fn ambient_image<'a>(
    t: &fibra_gen::AmbientTable,
    rg8: &'a [u8],
) -> fibra_gl::yarn_renderer::AmbientImage<'a> {
    fibra_gl::yarn_renderer::AmbientImage {
        radial: t.radial_bins,
        azimuth: t.azimuth_bins,
        polar: t.polar_bins,
        yarn_radius: t.yarn_radius,
        rg8,
    }
}

#[test]
fn the_environment_lights_the_exact_pass_as_it_lights_the_yarn_pass() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    let cloth = all_real_cloth();
    let colors = [[0.8, 0.45, 0.25]];
    let env = fibra_light::Environment::from_spec("builtin:studio").unwrap();
    let split = fibra_light::split(&env, 4, fibra_light::world_from_env(1));
    let classic = RenderSettings {
        show_core: false,
        lod: false,
        cull: false,
        pbr: true,
        self_shadows: true,
        ..Default::default()
    };
    let lit = RenderSettings {
        environment: Some(split),
        ..classic.clone()
    };
    let cam = camera();
    let (nd, dr) = flat_core_texels();
    let core = flat_core(&nd, &dr);
    let table = ambient_of(&cloth);
    let rg8 = table.rg8();
    let mut yarn =
        YarnRenderer::new(&gl, &cloth, core, &colors, yarn_program(&gl, None).unwrap()).unwrap();
    yarn.set_ambient_table(ambient_image(&table, &rg8)).unwrap();
    let mut lines = FiberLines::new(&gl, &cloth, &colors, lines_program(&gl).unwrap()).unwrap();
    lines
        .set_ambient_table(ambient_image(&table, &rg8))
        .unwrap();
    let realtime = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &lit).unwrap());
    let realtime_classic = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &classic).unwrap());
    let exact_with = |s: &RenderSettings, batch: &FiberLineBatch| {
        render(&gl, || {
            lines.begin(&cam, SIZE, SIZE, s, None).unwrap();
            lines.draw(batch).unwrap();
        })
    };
    let batch = batch_of(&cloth);
    let exact = exact_with(&lit, &batch);
    let on_axis = exact_with(&lit, &batch_framed(&cloth, false));
    let exact_classic = exact_with(&classic, &batch);
    if let Some(dir) = std::env::var_os("FIBRA_DUMP") {
        let dir = std::path::Path::new(&dir);
        fibra_gl::write_png(&dir.join("env_realtime.png"), SIZE, SIZE, &realtime).unwrap();
        fibra_gl::write_png(&dir.join("env_exact.png"), SIZE, SIZE, &exact).unwrap();
        fibra_gl::write_png(&dir.join("env_on_axis.png"), SIZE, SIZE, &on_axis).unwrap();
    }
    let (same, same_classic, axis, light) = (
        flip(&realtime, &exact),
        flip(&realtime_classic, &exact_classic),
        flip(&realtime, &on_axis),
        flip(&exact_classic, &exact),
    );
    let diff = fibra_gl::mean_abs_diff(&realtime, &exact);
    println!(
        "foreground FLIP: real-time vs exact under the studio {same:.4} (mean |Δ| {diff:.2} of \
         255), under the classic light {same_classic:.4}; exact with every fiber on the axis \
         {axis:.4}; exact classic vs studio {light:.4}"
    );
    // The same fibers, lights, SH and ambient table: the two passes draw the same picture, up
    // to what the sampling along the yarn leaves under the classic light too; four lights
    // give four sets of glints where it shows (measured 0.070 against 0.048 classic; with the
    // ambient table and self-shadows off it stays at 0.076, so it is not the yarn frame).
    assert!(
        same < 0.1 && same < 1.6 * same_classic && diff < 1.5,
        "FLIP {same} (classic pair {same_classic}), mean |Δ| {diff}"
    );
    // The environment is on in the exact pass: it is not the classic light.
    assert!(light > 3.0 * same, "classic vs environment: FLIP {light}");
    // The yarn frame reaches the ambient table: fibers put on the axis (the most occluded
    // place in the table) come out unlike the real-time pass.
    assert!(axis > 1.3 * same, "on the axis: FLIP {axis} against {same}");
}

#[test]
fn one_environment_light_casts_every_fibers_shadow() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    // The scene of `every_fiber_casts_into_the_shadow_map`, lit by an environment of one light
    // (the slanted one) and no remainder.
    let cloth = crossing_yarns();
    let mut lines =
        FiberLines::new(&gl, &cloth, &[[0.8, 0.8, 0.8]], lines_program(&gl).unwrap()).unwrap();
    let table = ambient_of(&cloth);
    let rg8 = table.rg8();
    lines
        .set_ambient_table(ambient_image(&table, &rg8))
        .unwrap();
    let batch = batch_of(&cloth);
    let cam = Camera::frame(
        Vec3::new(-0.6, -0.6, -0.1),
        Vec3::new(0.6, 0.6, 0.4),
        1,
        &Default::default(),
    );
    let one = fibra_light::LightSplit {
        lights: vec![fibra_light::DirectionalLight {
            direction: Vec3::new(1.0, 0.0, 1.0).normalize(),
            irradiance: Vec3::splat(2.5),
        }],
        remainder: Default::default(),
        floor_luminance: 0.0,
    };
    let s = RenderSettings {
        environment: Some(one),
        // The classic light points elsewhere: only the environment's light may shadow.
        light_direction: Vec3::new(-1.0, 0.0, 1.0).normalize(),
        ..Default::default()
    };
    let lit = render(&gl, || {
        lines.begin(&cam, SIZE, SIZE, &s, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    let shadowed_by = |s: &RenderSettings| {
        render(&gl, || {
            // SAFETY: a state query on the current context: the frame's framebuffer.
            let fbo = unsafe { gl.get_parameter_i32(glow::DRAW_FRAMEBUFFER_BINDING) };
            let sh = lines.begin_shadow(s).unwrap();
            lines.draw_shadow(&sh, &batch).unwrap();
            // SAFETY: restoring the frame's framebuffer and viewport.
            unsafe {
                let fb = std::num::NonZeroU32::new(fbo as u32).map(glow::NativeFramebuffer);
                gl.bind_framebuffer(glow::FRAMEBUFFER, fb);
                gl.viewport(0, 0, SIZE as i32, SIZE as i32);
            }
            lines.begin(&cam, SIZE, SIZE, s, Some(&sh)).unwrap();
            lines.draw(&batch).unwrap();
        })
    };
    let shadows = RenderSettings {
        shadows: true,
        ..s.clone()
    };
    let shadowed = shadowed_by(&shadows);
    let mut drop = [0i64; 2];
    for (i, (p, q)) in lit.chunks(4).zip(shadowed.chunks(4)).enumerate() {
        let d: i64 = (0..3).map(|k| p[k] as i64 - q[k] as i64).sum();
        assert!(d >= 0, "a pixel got brighter with shadows");
        drop[usize::from(i % SIZE as usize >= SIZE as usize / 2)] += d;
    }
    println!(
        "darkening by the environment light's map: left half {}, right half {}",
        drop[0], drop[1]
    );
    assert!(coverage(&shadowed) > 0.05);
    // The upper yarn's shadow falls away from the light (world −x, the left half).
    assert!(drop[0] > 2000 && drop[0] > 10 * drop[1], "{drop:?}");
    // Turned to the other side, the shadow moves to the other half.
    let mut mirrored = shadows.clone();
    if let Some(e) = mirrored.environment.as_mut() {
        e.lights[0].direction = Vec3::new(-1.0, 0.0, 1.0).normalize();
    }
    let lit_m = render(&gl, || {
        let no_shadow = RenderSettings {
            shadows: false,
            ..mirrored.clone()
        };
        lines.begin(&cam, SIZE, SIZE, &no_shadow, None).unwrap();
        lines.draw(&batch).unwrap();
    });
    let shadowed_m = shadowed_by(&mirrored);
    let mut drop_m = [0i64; 2];
    for (i, (p, q)) in lit_m.chunks(4).zip(shadowed_m.chunks(4)).enumerate() {
        let d: i64 = (0..3).map(|k| p[k] as i64 - q[k] as i64).sum();
        drop_m[usize::from(i % SIZE as usize >= SIZE as usize / 2)] += d;
    }
    println!(
        "mirrored light: left half {}, right half {}",
        drop_m[0], drop_m[1]
    );
    assert!(drop_m[1] > 2000 && drop_m[1] > 10 * drop_m[0], "{drop_m:?}");
}

/// Mean linear luminance (Rec. 709) of the pixels that are not the background in `with` or
/// `without`, of each image (sRGB decoded).
fn foreground_luminance(with: &[u8], without: &[u8]) -> (f64, f64) {
    let lin = |c: u8| {
        let c = f64::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let lum = |p: &[u8]| 0.2126 * lin(p[0]) + 0.7152 * lin(p[1]) + 0.0722 * lin(p[2]);
    let bg = &without[..3];
    let (mut a, mut b, mut n) = (0.0, 0.0, 0usize);
    for (p, q) in with.chunks(4).zip(without.chunks(4)) {
        if p[..3] != *bg || q[..3] != *bg {
            a += lum(p);
            b += lum(q);
            n += 1;
        }
    }
    (a / n.max(1) as f64, b / n.max(1) as f64)
}

/// Cores that stand for a whole ply (λ = 0) self-shadow under an environment as the exact
/// pass's fibers do (issue 11): they look the ambient table up where the fibers a camera sees
/// first of the ply lie (src/coverage.rs, ply_visible_depth), not at the inner fibers their texture holds.
#[test]
fn cores_standing_for_the_ply_self_shadow_as_its_fibers_under_the_environment() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    // A straight cotton1 yarn: 75 fibers a ply, past the yarn pass's real-fiber limit, so the
    // inner ones live in the core texture only; no flyaways (one exact polyline per fiber).
    let pts: Vec<[f32; 3]> = (0..6).map(|i| [i as f32 * 0.2 - 0.5, 0.0, 0.0]).collect();
    let mut p = preset("cotton1").unwrap();
    p.flyaways = false;
    let opts = ClothOptions {
        yarn_radius: Some(0.08),
        seed: 5,
        ..Default::default()
    };
    let cloth = Cloth::new(&[(false, &pts[..])], p, &opts).unwrap();
    let colors = [[0.8, 0.45, 0.25]];
    let env = fibra_light::Environment::from_spec("builtin:studio").unwrap();
    let split = fibra_light::split(&env, 4, fibra_light::world_from_env(1));
    let base = RenderSettings {
        cull: false,
        pbr: true,
        environment: Some(split),
        ..Default::default()
    };
    // Cores only, each standing for its whole ply (λ = 0 everywhere), no whole-yarn ribbons.
    let cores = RenderSettings {
        lod: true,
        lod_width_px: 1.0e4,
        yarn_lod_px: 0.0,
        ..base.clone()
    };
    let exact = RenderSettings { lod: false, ..base };
    let shadowed = |s: &RenderSettings| RenderSettings {
        self_shadows: true,
        ..s.clone()
    };
    let pr = &cloth.params;
    let real = fibra_gl::yarn_block::max_real_fibers_per_ply(pr.ply_count, pr.fibers_per_ply);
    assert!(real < pr.fibers_per_ply, "the core must hold fibers");
    let core = fibra_gen::core_texture::cached_core_texture(
        pr,
        cloth.seed,
        &cloth.table,
        &fibra_gen::core_texture::CoreTextureOptions {
            first_inner: real,
            ..Default::default()
        },
    );
    let images = CoreImages {
        width: core.width,
        height: core.height,
        normal_depth_coverage: &core.normal_depth_coverage,
        direction_radial: &core.direction_radial,
    };
    let table = ambient_of(&cloth);
    let rg8 = table.rg8();
    let mut yarn = YarnRenderer::new(
        &gl,
        &cloth,
        images,
        &colors,
        yarn_program(&gl, None).unwrap(),
    )
    .unwrap();
    yarn.set_ambient_table(ambient_image(&table, &rg8)).unwrap();
    let mut lines = FiberLines::new(&gl, &cloth, &colors, lines_program(&gl).unwrap()).unwrap();
    lines
        .set_ambient_table(ambient_image(&table, &rg8))
        .unwrap();
    let cam = camera();
    let batch = batch_of(&cloth);
    let exact_with = |s: &RenderSettings| {
        render(&gl, || {
            lines.begin(&cam, SIZE, SIZE, s, None).unwrap();
            lines.draw(&batch).unwrap();
        })
    };
    let (ex_ss, ex) = (exact_with(&shadowed(&exact)), exact_with(&exact));
    let rt_ss = render(&gl, || {
        yarn.draw(&cam, SIZE, SIZE, &shadowed(&cores)).unwrap()
    });
    let rt = render(&gl, || yarn.draw(&cam, SIZE, SIZE, &cores).unwrap());
    if let Some(dir) = std::env::var_os("FIBRA_DUMP") {
        let dir = std::path::Path::new(&dir);
        for (name, img) in [("ss_exact", &ex_ss), ("ss_cores", &rt_ss)] {
            fibra_gl::write_png(&dir.join(format!("{name}.png")), SIZE, SIZE, img).unwrap();
        }
    }
    let (e1, e0) = foreground_luminance(&ex_ss, &ex);
    let (r1, r0) = foreground_luminance(&rt_ss, &rt);
    let (kept_exact, kept_cores) = (e1 / e0, r1 / r0);
    println!(
        "share of the light kept with self-shadows: exact {kept_exact:.3} ({e1:.4}/{e0:.4}), \
         cores at λ = 0 {kept_cores:.3} ({r1:.4}/{r0:.4})"
    );
    assert!(coverage(&rt) > 0.05 && coverage(&ex) > 0.05);
    assert!(
        kept_exact < 0.95,
        "self-shadows must darken the exact yarn: {kept_exact}"
    );
    // Measured: exact 0.539, cores 0.532 (−1.3 %); before the cores looked the table up at
    // their texture's inner fibers, 0.575 (+6.7 %).
    assert!(
        (kept_cores / kept_exact - 1.0).abs() < 0.04,
        "cores keep {kept_cores:.3} of their light, the exact fibers {kept_exact:.3}"
    );
}
