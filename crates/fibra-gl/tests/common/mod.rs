//! Shared helpers of the GPU tests: contexts, patch buffers, the debug pipeline and its CPU twin.
#![allow(dead_code)] // each test binary uses a different subset

use std::sync::Arc;

use fibra_gl::{Program, ShaderDefines, Stage};
use fibra_headless::HeadlessContext;
use glow::HasContext;

/// A context for this test, or `None` (already reported as SKIPPED; panics under CI=true).
pub fn context() -> Option<(HeadlessContext, Arc<glow::Context>)> {
    let ctx = fibra_headless::require_gpu_for_tests()?;
    let gl = ctx.gl_arc();
    Some((ctx, gl))
}

/// A quad patch: corners counter-clockwise, in NDC.
pub type Quad = [[f32; 3]; 4];

/// CPU twin of `isoline_point` in shaders/debug/patch_lines.glsl (bilinear quad).
pub fn isoline_point(q: &Quad, u: f32, v: f32) -> [f32; 3] {
    let mix = |a: [f32; 3], b: [f32; 3], t: f32| [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * t);
    mix(mix(q[0], q[1], u), mix(q[3], q[2], u), v)
}

/// An axis-aligned quad `[x0, x1] × [y0, y1]` at depth 0.
pub fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> Quad {
    [[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]]
}

/// A vertex array with one `vec3` attribute at location 0 holding all quads' corners.
pub struct Patches {
    gl: Arc<glow::Context>,
    vao: glow::VertexArray,
    vbo: glow::Buffer,
    pub count: u32,
}

impl Patches {
    pub fn new(gl: &Arc<glow::Context>, quads: &[Quad]) -> Patches {
        let floats: Vec<f32> = quads.iter().flatten().flatten().copied().collect();
        let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_ne_bytes()).collect();
        // SAFETY: plain buffer and vertex array setup on the current context; the attribute
        // reads 12-byte vec3s from offset 0 of a buffer holding exactly that many.
        unsafe {
            let vao = gl.create_vertex_array().expect("vertex array");
            let vbo = gl.create_buffer().expect("buffer");
            gl.bind_vertex_array(Some(vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, &bytes, glow::STATIC_DRAW);
            gl.enable_vertex_attrib_array(0);
            gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, 12, 0);
            gl.bind_vertex_array(None);
            Patches {
                gl: Arc::clone(gl),
                vao,
                vbo,
                count: quads.len() as u32,
            }
        }
    }

    /// Draws patches `first .. first + count` (4 vertices each) with the bound program.
    pub fn draw(&self, first: u32, count: u32) {
        // SAFETY: the vertex array holds `self.count` patches and callers stay within it.
        unsafe {
            self.gl.bind_vertex_array(Some(self.vao));
            self.gl.patch_parameter_i32(glow::PATCH_VERTICES, 4);
            self.gl
                .draw_arrays(glow::PATCHES, (first * 4) as i32, (count * 4) as i32);
            self.gl.bind_vertex_array(None);
        }
    }
}

impl Drop for Patches {
    fn drop(&mut self) {
        // SAFETY: objects of this context, unused afterwards.
        unsafe {
            self.gl.delete_vertex_array(self.vao);
            self.gl.delete_buffer(self.vbo);
        }
    }
}

/// The full debug pipeline: isolines → ribbons → flat colour.
pub fn ribbon_program(gl: &Arc<glow::Context>) -> Program {
    Program::new(
        gl,
        &[
            (Stage::Vertex, "debug/isoline.vert.glsl"),
            (Stage::TessControl, "debug/isoline.tesc.glsl"),
            (Stage::TessEvaluation, "debug/isoline.tese.glsl"),
            (Stage::Geometry, "debug/ribbon.geom.glsl"),
            (Stage::Fragment, "debug/flat.frag.glsl"),
        ],
        &ShaderDefines::new(),
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The debug pipeline up to tessellation evaluation, capturing te_position and te_coord.
pub fn capture_program(gl: &Arc<glow::Context>) -> Program {
    Program::new(
        gl,
        &[
            (Stage::Vertex, "debug/isoline.vert.glsl"),
            (Stage::TessControl, "debug/isoline.tesc.glsl"),
            (Stage::TessEvaluation, "debug/isoline.tese.glsl"),
        ],
        &ShaderDefines::new(),
        Some(&["te_position", "te_coord"]),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Sets the debug pipeline's uniforms (those the program has).
pub fn set_debug_uniforms(p: &Program, isolines: i32, segments: i32, size: (u32, u32)) {
    p.set_uniform("u_isolines", isolines).expect("u_isolines");
    p.set_uniform("u_segments", segments).expect("u_segments");
    if p.has_uniform("u_viewport_px") {
        p.set_uniform("u_viewport_px", [size.0 as f32, size.1 as f32])
            .expect("viewport");
        p.set_uniform("u_half_width_px", 1.5f32).expect("width");
        p.set_uniform("u_color", [1.0f32, 0.8, 0.2, 1.0])
            .expect("color");
    }
}

/// Clears the bound framebuffer to opaque black (colour and depth).
pub fn clear_black(gl: &glow::Context) {
    // SAFETY: clearing the bound framebuffer has no other precondition.
    unsafe {
        gl.clear_color(0.0, 0.0, 0.0, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
    }
}

/// The RGBA of pixel (x, y), y counted from the top.
pub fn pixel(img: &[u8], width: u32, x: u32, y: u32) -> [u8; 4] {
    let i = ((y * width + x) * 4) as usize;
    [img[i], img[i + 1], img[i + 2], img[i + 3]]
}

/// Pixel coordinates (x right, y down) of an NDC point in a `w × h` image.
pub fn ndc_to_pixel(p: [f32; 3], w: u32, h: u32) -> (u32, u32) {
    let x = (p[0] + 1.0) * 0.5 * w as f32;
    let y = (1.0 - p[1]) * 0.5 * h as f32;
    (x.floor() as u32, y.floor() as u32)
}

/// Where test outputs go: target/test-output/fibra-gl.
pub fn output_dir() -> std::path::PathBuf {
    let dir = fibra_testdata::workspace_root().join("target/test-output/fibra-gl");
    std::fs::create_dir_all(&dir).expect("output folder");
    dir
}

// ---- The yarn pass: cloths, renderers, goldens (gpu_render.rs, gpu_layout.rs) ----

/// The seed of every test cloth (its fiber table and core texture).
pub const SEED: u64 = 7;

/// A few yarn colours (sRGB), cycled over the curves.
pub const COLORS: [[f32; 3]; 3] = [[0.78, 0.33, 0.18], [0.32, 0.42, 0.58], [0.86, 0.62, 0.30]];

/// A cloth of raw curves with a given world yarn radius, the preset `yarn`, seed [`SEED`].
pub fn cloth(
    raw: &[(bool, &[[f32; 3]])],
    yarn: &str,
    yarn_radius: Option<f32>,
) -> fibra_model::cloth::Cloth {
    let params = fibra_model::presets::preset(yarn).expect("a built-in preset");
    let opts = fibra_model::cloth::ClothOptions {
        seed: SEED,
        yarn_radius,
        ..Default::default()
    };
    fibra_model::cloth::Cloth::new(raw, params, &opts).unwrap_or_else(|e| panic!("{e}"))
}

/// A knit swatch of `columns × rows` stitches (yarn radius 0.15, centred, facing +z).
pub fn knit_cloth(columns: u32, rows: u32, yarn: &str) -> fibra_model::cloth::Cloth {
    use fibra_model::samples::{sample_model, SampleKind, SampleOptions};
    let opts = SampleOptions {
        columns,
        rows,
        ..SampleOptions::default_for(SampleKind::Knit)
    };
    let curves = sample_model(SampleKind::Knit, &opts);
    let raw: Vec<(bool, &[[f32; 3]])> = curves
        .iter()
        .map(|c| (c.closed, c.points.as_slice()))
        .collect();
    cloth(&raw, yarn, Some(opts.yarn_radius))
}

/// The yarn pass for `cloth` with its baked core texture, as `fibra render` sets it up.
pub fn renderer(
    gl: &Arc<glow::Context>,
    cloth: &fibra_model::cloth::Cloth,
) -> fibra_gl::YarnRenderer {
    renderer_with(gl, cloth, fibra_gl::yarn_renderer::YarnFeatures::ALL)
}

/// [`renderer`] with its programs built with `features` only.
pub fn renderer_with(
    gl: &Arc<glow::Context>,
    cloth: &fibra_model::cloth::Cloth,
    features: fibra_gl::yarn_renderer::YarnFeatures,
) -> fibra_gl::YarnRenderer {
    use fibra_gen::core_texture::{cached_core_texture, CoreTextureOptions};
    let p = &cloth.params;
    let real = fibra_gl::yarn_block::max_real_fibers_per_ply(p.ply_count, p.fibers_per_ply);
    let opts = CoreTextureOptions {
        first_inner: real,
        ..Default::default()
    };
    let core = cached_core_texture(p, SEED, &cloth.table, &opts);
    let images = fibra_gl::CoreImages {
        width: core.width,
        height: core.height,
        normal_depth_coverage: &core.normal_depth_coverage,
        direction_radial: &core.direction_radial,
    };
    let program =
        fibra_gl::yarn_renderer::yarn_programs(gl, features).unwrap_or_else(|e| panic!("{e}"));
    fibra_gl::YarnRenderer::new(gl, cloth, images, &COLORS, program)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The golden folder: `tests/golden` of fibra-gl.
pub fn golden_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Golden tolerance. Fibers are about one pixel wide, so a sub-pixel change in float rounding
/// (another llvmpipe build or SIMD width) flips single pixels entirely: no bound on the largest
/// channel difference. The mean catches broad change (the fiber-type images differ from each
/// other by ≥ 4× it, asserted in gpu_render.rs); the changed share catches change in a sparse
/// image that the mean over a mostly empty picture misses: at most a tenth of the foreground
/// may change. gpu_render.rs proves a quarter of the fibers moved one pixel fails it (35–38 %
/// of the foreground changes), and a ninth moved fails it where the mean alone passes.
pub const GOLDEN: fibra_gl::Tolerance = fibra_gl::Tolerance {
    mean: 1.0,
    max: 255,
    changed: 0.1,
};

/// What [`check_golden`] does, from `FIBRA_UPDATE_GOLDENS`, `CI` and the renderer's name.
#[derive(Debug, PartialEq, Eq)]
pub enum GoldenAction {
    /// Compare with the golden.
    Compare,
    /// (Re)write the golden: `FIBRA_UPDATE_GOLDENS=1` outside CI.
    Update,
    /// Not llvmpipe, outside CI: skip the comparison, saying why.
    Skip(String),
    /// Refused: a failure, saying why.
    Fail(String),
}

/// The rules of [`check_golden`]: under CI (`CI=true` or `CI=1`) goldens are never written
/// and a renderer other than llvmpipe (the goldens' renderer) is a failure, not a skip.
pub fn golden_action(update: bool, ci: bool, renderer: &str) -> GoldenAction {
    match (update, ci, renderer.contains("llvmpipe")) {
        (true, true, _) => GoldenAction::Fail(
            "FIBRA_UPDATE_GOLDENS=1 is refused under CI: CI compares with goldens, it never \
             writes them"
                .into(),
        ),
        (true, false, _) => GoldenAction::Update,
        (false, _, true) => GoldenAction::Compare,
        (false, true, false) => GoldenAction::Fail(format!(
            "goldens are llvmpipe's and this is {renderer}: under CI the comparison must run \
             (run CI on Mesa's llvmpipe)"
        )),
        (false, false, false) => {
            GoldenAction::Skip(format!("goldens are llvmpipe's, this is {renderer}"))
        }
    }
}

/// Compares `rgba` with `tests/golden/NAME.png` (see [`check_golden_in`]).
pub fn check_golden(
    ctx: &HeadlessContext,
    name: &str,
    size: fibra_gl::frame::FrameSize,
    rgba: &[u8],
    tolerance: fibra_gl::Tolerance,
) -> Option<fibra_gl::ImageDiff> {
    let renderer = ctx.renderer_info().renderer;
    check_golden_in(&golden_dir(), &renderer, name, size, rgba, tolerance)
}

/// Compares `rgba` with `DIR/NAME.png`; `FIBRA_UPDATE_GOLDENS=1` (re)writes it instead and
/// returns `None`. Goldens are llvmpipe's: on another renderer the comparison is skipped
/// (loudly) and `None` returned. Under CI both of those panic instead ([`golden_action`]). A
/// mismatch panics and leaves `NAME.new.png` and `NAME.diff.png` beside the golden.
pub fn check_golden_in(
    dir: &std::path::Path,
    renderer: &str,
    name: &str,
    size: fibra_gl::frame::FrameSize,
    rgba: &[u8],
    tolerance: fibra_gl::Tolerance,
) -> Option<fibra_gl::ImageDiff> {
    let path = dir.join(format!("{name}.png"));
    let update = std::env::var("FIBRA_UPDATE_GOLDENS").as_deref() == Ok("1");
    match golden_action(update, fibra_testdata::in_ci(), renderer) {
        GoldenAction::Fail(why) => panic!("golden {name}: {why}"),
        GoldenAction::Skip(why) => {
            eprintln!("SKIPPED golden comparison {name}: {why}");
            None
        }
        GoldenAction::Update => {
            std::fs::create_dir_all(dir).expect("golden folder");
            fibra_gl::write_png(&path, size.width, size.height, rgba)
                .unwrap_or_else(|e| panic!("{e}"));
            eprintln!("UPDATED golden {}", path.display());
            None
        }
        GoldenAction::Compare => Some(
            fibra_gl::compare_to_golden(&path, size.width, size.height, rgba, tolerance)
                .unwrap_or_else(|e| panic!("{e}")),
        ),
    }
}
