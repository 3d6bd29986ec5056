//! The yarn pass: upload a cloth once, then draw every ply and fiber on the GPU each frame.
//!
//! How it works: [`YarnRenderer::new`] uploads the control points, patch indices, fiber and
//! period tables ([`crate::yarn_data`]), the yarn block ([`crate::yarn_block`]), the core-fiber
//! texture and the per-curve colours. [`YarnRenderer::draw`] sets the view uniforms and issues
//! the patches in chunks small enough that no single draw's tessellation emits more than
//! [`crate::MAX_TESS_VERTICES_PER_DRAW`] vertices (llvmpipe corrupts larger draws; harmless on a
//! GPU). The shaders (`shaders/render/yarn.*.glsl`) do the rest: culling and LOD per patch,
//! the yarn model per vertex, ribbons per segment, shading per fragment.

use crate::camera::Camera;
use crate::capped::CappedFlyaways;
use crate::coverage::PlyCoverage;
use crate::patch_lists::{outside_frustum, ListInputs, PatchLists};
use crate::shadow::{LightView, ShadowMap, ShadowMapArray};
use crate::yarn_block::{max_real_fibers_per_ply, YarnBlock, MAX_ISOLINES};
use crate::yarn_data::{GpuControlPoint, YarnData};
use crate::{
    draw_chunks, isoline_vertices, GlError, Program, Queries, QueryResults, ShaderDefines,
    ShaderSources, Stage,
};
use fibra_model::cloth::Cloth;
use fibra_model::yarn::fiber::HAIR_NOISE_FREQUENCY;
use fibra_model::yarn::PERIOD_TABLE_LEN;
use glam::Vec3;
use glow::HasContext;
use std::sync::Arc;

/// Texture unit of the shadow map (units 0–4 hold the yarn tables, core and colours).
const SHADOW_UNIT: u32 = 5;
/// Texture units of the environment lights' shadow-map array and of the ambient table (the
/// exact-geometry pass points its samplers there too, with nothing bound).
pub const ENV_SHADOW_UNIT: u32 = 6;
pub const AMBIENT_TABLE_UNIT: u32 = 7;

/// The fiber-level ambient table of the cloth's yarn type (fibra-gen `ambient_table.rs`):
/// RG8 texels, a 3D texture of `radial × azimuth × polar`.
#[derive(Clone, Copy, Debug)]
pub struct AmbientImage<'a> {
    pub radial: u32,
    pub azimuth: u32,
    pub polar: u32,
    /// R, yarn units.
    pub yarn_radius: f32,
    pub rg8: &'a [u8],
}

/// What the view uniforms of one pass are.
pub struct ViewUniforms {
    pub clip_from_world: glam::Mat4,
    pub camera_position: Vec3,
    pub pixels_per_unit_at_1: f32,
}

impl ViewUniforms {
    pub fn of_camera(camera: &Camera, width: u32, height: u32) -> ViewUniforms {
        ViewUniforms {
            clip_from_world: camera.projection(width as f32 / height.max(1) as f32) * camera.view(),
            camera_position: camera.eye,
            pixels_per_unit_at_1: camera.pixels_per_unit_at_1(height),
        }
    }
}

/// The most segments per isoline (GL_MAX_TESS_GEN_LEVEL).
pub const MAX_SEGMENTS: u32 = 64;

/// The core-fiber texture images (RGBA8 each, row 0 = v = 0), baked on the CPU.
#[derive(Clone, Copy, Debug)]
pub struct CoreImages<'a> {
    pub width: u32,
    pub height: u32,
    pub normal_depth_coverage: &'a [u8],
    pub direction_radial: &'a [u8],
}

/// Everything that changes how a frame looks, but not what is uploaded.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub show_core: bool,
    pub show_regular: bool,
    pub show_loop: bool,
    pub show_hair: bool,
    pub ao: bool,
    pub lod: bool,
    pub cull: bool,
    pub kajiya_kay: bool,
    /// ω_LoD of seed §15, pixels.
    pub lod_width_px: f32,
    /// Below this screen width (pixels) a whole yarn is drawn as one ribbon (0: never).
    pub yarn_lod_px: f32,
    /// Target screen length of a fiber segment, pixels.
    pub segment_px: f32,
    /// The most the yarn may turn within one segment, degrees (0: segments by screen length
    /// alone). A patch whose Catmull-Rom chords turn by β gets at least ⌈β / this⌉ segments
    /// (yarn.tesc.glsl): with one chord per patch a knit loop loses its bulge.
    pub segment_bend_deg: f32,
    /// Fixed segments per isoline when > 0 (tests).
    pub forced_segments: u32,
    /// Real fibers per ply at most (the GPU's own limit applies too).
    pub fibers_limit: u32,
    /// Fiber ribbons are at least this wide, pixels.
    pub min_width_px: f32,
    /// Toward the light.
    pub light_direction: Vec3,
    pub light_color: Vec3,
    pub ambient_color: Vec3,
    pub specular_k: f32,
    pub specular_beta: f32,
    pub ao_min: f32,
    /// 0 yarn colour, 1 by fiber type, 2 by ply, 3 by level of detail.
    pub color_mode: i32,
    /// Shadows from other yarns through a shadow map of the light.
    pub shadows: bool,
    /// Shadow map side, texels.
    pub shadow_resolution: u32,
    /// Self-shadowing inside each ply (closed-form Beer-Lambert chord).
    pub self_shadows: bool,
    /// Optical density of a ply per ply radius, for self-shadows.
    pub self_shadow_density: f32,
    /// The physically based fiber model (Chiang et al. 2016, the path tracer's hair BSDF)
    /// instead of the cylinder specular.
    pub pbr: bool,
    /// The fiber material of the physically based model (the path tracer reads the same).
    pub fiber: fibra_model::material::FiberMaterial,
    /// Albedo scale (× the yarn colour) of the physically based model's between-fiber
    /// (diffuse) term under an environment; under the light it comes from the fiber material
    /// (`shaders/render/shading.glsl` fiber_backscatter).
    pub pbr_multiple_env: f32,
    /// Patches per draw at most (None: as many as the vertex bound allows).
    pub max_patches_per_draw: Option<u32>,
    /// Environment lighting: the lights (each with a shadow map when `shadows` is on) and the
    /// SH remainder replace the light, the constant ambient and the distance AO (`ao` then
    /// switches the ambient table, `self_shadows` its use for the lights).
    pub environment: Option<fibra_light::LightSplit>,
    /// Light components: the lights' diffuse and specular terms, and the ambient term.
    pub diffuse: bool,
    pub specular: bool,
    pub ambient: bool,
    /// Draw the halo pass when the program has one (off: the main pass draws the whole-yarn
    /// ribbons without their halo, as a program built without it does).
    pub halo_pass: bool,
    /// Each camera pass goes over only the patches it may draw (crate::patch_lists; the
    /// picture is the same): off only to test or measure it.
    pub patch_lists: bool,
    /// Draw the flyaways (loop and hair periods) of the fibers the isolines' cap leaves to the
    /// core as real fibers, where a fiber is over ω_LoD wide (yarn_common.glsl
    /// `capped_flyaway_weight_at`): extra draws of up to 64 isolines a patch over the patches
    /// near enough. Off: the core's texture alone stands for those fibers at full detail.
    pub capped_flyaways: bool,
    /// Lengthen a core's or whole-yarn ribbon at a yarn's free end by the cover its fibers'
    /// end shows past the ribbon's flat end, seen at an angle (render/yarn.geom.glsl
    /// `end_cap_fill`). Off: the ribbons end flat at their center line's depth.
    pub end_caps: bool,
    /// Follow a fiber's tangent between a segment's vertices as it turns: the ends' tangents
    /// blended and bulged by their rates of turning, the even part of their cubic Hermite
    /// (render/yarn.geom.glsl `segment_bulge`). Off: the ends' tangents blended linearly,
    /// which cuts across the fibers' helices (the glove's middle view +2.0 % too bright in
    /// specular, FIDELITY.md, sixteenth pass).
    pub curved_tangents: bool,
    /// Wait for the GL at the end of each pass and time it ([`YarnRenderer::last_pass_times`]):
    /// each pass's share of the same frame, whatever else loads the machine (the frame
    /// itself a little slower for the waits).
    pub time_passes: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            show_core: true,
            show_regular: true,
            show_loop: true,
            show_hair: true,
            ao: true,
            lod: true,
            cull: true,
            kajiya_kay: false,
            lod_width_px: 1.0,
            yarn_lod_px: 2.5,
            segment_px: 3.0,
            segment_bend_deg: 30.0,
            forced_segments: 0,
            fibers_limit: MAX_ISOLINES,
            min_width_px: 0.0,
            light_direction: Vec3::new(0.4, 0.6, 0.7).normalize(),
            light_color: Vec3::splat(0.85),
            ambient_color: Vec3::splat(0.3),
            specular_k: 0.25,
            specular_beta: 0.2,
            ao_min: 0.35,
            color_mode: 0,
            shadows: false,
            shadow_resolution: 1024,
            self_shadows: false,
            self_shadow_density: 1.2,
            pbr: false,
            fiber: fibra_model::material::FiberMaterial::default(),
            pbr_multiple_env: PBR_MULTIPLE_ENV,
            max_patches_per_draw: None,
            environment: None,
            diffuse: true,
            specular: true,
            ambient: true,
            halo_pass: true,
            patch_lists: true,
            time_passes: false,
            capped_flyaways: true,
            end_caps: true,
            curved_tangents: true,
        }
    }
}

/// The physically based model's between-fiber term under an environment: light scattered from
/// fiber to fiber inside the yarn as a diffuse lobe of albedo `PBR_MULTIPLE_ENV` × the yarn
/// colour (under the classic light that albedo comes from the fiber material instead, Zinke et
/// al. 2008's backscattering, `shading.glsl` fiber_backscatter; under the environment that
/// left the knit swatch 29 % too dark, FIDELITY.md). The lights' self-shadows come from the
/// ambient table (lighter than the closed-form chord, and with its multi-bounce fit): 1.15, measured
/// against the path tracer under `builtin:studio`, 64 spp (FIDELITY.md "One material"): the
/// straight yarns want less (0.8 best), the swatch more (1.0: FLIP 0.259 against the simple
/// model's 0.245; 1.15: 0.247; 1.3: 0.246, but cotton1 and cotton2 then above the simple model).
pub const PBR_MULTIPLE_ENV: f32 = 1.15;

/// The GLSL `#define`s the yarn shaders read, all from Rust constants.
pub fn yarn_defines() -> ShaderDefines {
    ShaderDefines::new()
        .float("FIBRA_PI", std::f32::consts::PI)
        .float("FIBRA_TAU", std::f32::consts::TAU)
        .int("PERIOD_TABLE_LEN", PERIOD_TABLE_LEN as i64)
        .uint("PERIOD_LOOP", 1)
        .uint("PERIOD_HAIR", 2)
        .float("HAIR_NOISE_FREQUENCY", HAIR_NOISE_FREQUENCY)
        .int("MAX_SEGMENTS", MAX_SEGMENTS as i64)
        .int("MAX_ISOLINES", MAX_ISOLINES as i64)
        .int(
            "MAX_PERIODS_CHECKED",
            crate::capped::MAX_PERIODS_CHECKED as i64,
        )
        .int("ENV_MAX_LIGHTS", fibra_light::MAX_LIGHTS as i64)
        .int("HALO_LEVELS", crate::coverage::HALO_LEVELS as i64)
        .int("TOUCH_SCALES", crate::coverage::TOUCH_SCALES as i64)
        .float(
            "CAPPED_HALO_LOD_WIDTHS",
            crate::coverage::CAPPED_HALO_LOD_WIDTHS,
        )
}

/// The embedded shaders plus the generated yarn block declaration.
pub fn yarn_sources() -> ShaderSources {
    let mut s = ShaderSources::embedded();
    s.insert("generated/yarn_block.glsl", YarnBlock::GLSL);
    s
}

/// Compile the yarn pass with every feature ([`YarnFeatures::ALL`]: `--pbr`, environment
/// light, the halo); with `capture`, a vertex + tessellation program whose evaluation outputs
/// are captured by transform feedback (for the GPU-vs-CPU parity tests).
pub fn yarn_program(gl: &Arc<glow::Context>, capture: Option<&[&str]>) -> Result<Program, GlError> {
    yarn_program_with(gl, capture, YarnFeatures::ALL)
}

/// What a yarn program (and the exact pass's, [`crate::fiber_lines::lines_program_with`]) is
/// built with. llvmpipe runs the code behind a uniform switch whatever the switch says
/// (measured, BENCHMARKS.md: `--pbr`'s terms cost the default shading 25 % of its shader
/// instructions, the environment branch a third of its frame), so a program holds only what
/// its renders use and refuses settings that ask for more ([`check_features`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct YarnFeatures {
    /// The physically based fiber model, `--pbr` (the `FIBRA_PBR` switch).
    pub pbr: bool,
    /// Environment light: N lights with shadow maps, the SH remainder and the ambient table
    /// (`FIBRA_ENV`). Without it the single light and its constant ambient.
    pub environment: bool,
    /// The flyaways' halo past the cores that stand for their ply and the whole-yarn ribbons:
    /// a second program, the halo pass ([`yarn_programs`], `FIBRA_HALO_PASS`), drawn after
    /// the main one (off: `--no-halo`, BENCHMARKS.md has its cost). The main program is the
    /// same either way.
    pub halo: bool,
}

impl YarnFeatures {
    /// Everything (the tests; the viewer less the environment while none is on).
    pub const ALL: YarnFeatures = YarnFeatures {
        pbr: true,
        environment: true,
        halo: true,
    };

    /// What renders with `s` need (the halo on).
    pub fn of_settings(s: &RenderSettings) -> YarnFeatures {
        YarnFeatures {
            pbr: s.pbr,
            environment: s.environment.is_some(),
            halo: true,
        }
    }

    /// The shader defines: [`yarn_defines`] and the switches.
    pub fn defines(self) -> ShaderDefines {
        let mut d = yarn_defines();
        if self.pbr {
            d = d.flag("FIBRA_PBR");
        }
        if self.environment {
            d = d.flag("FIBRA_ENV");
        }
        d
    }
}

/// The programs a [`YarnRenderer`] draws with: the yarn pass, and the halo pass after it when
/// built with [`YarnFeatures::halo`].
pub struct YarnPrograms {
    pub main: Program,
    pub halo: Option<HaloPrograms>,
    /// The flyaways of the fibers the isolines' cap leaves to the core, drawn after the main
    /// pass (`FIBRA_CAPPED_FLYAWAYS`, render/yarn.tesc.glsl; [`RenderSettings::capped_flyaways`]).
    pub capped: Option<Program>,
}

/// The halo pass's two programs, one per draw (render/yarn.tesc.glsl): each is built with
/// only its own part's code, since llvmpipe runs both sides of a branch (BENCHMARKS.md).
pub struct HaloPrograms {
    /// Part 1 (`FIBRA_HALO_RIBBONS`): the whole-yarn ribbons, widened for their halo.
    pub ribbons: Program,
    /// Part 2: the strips of halo past cores at λ < 1.
    pub past_cores: Program,
}

impl From<Program> for YarnPrograms {
    /// The yarn pass alone (no halo).
    fn from(main: Program) -> YarnPrograms {
        YarnPrograms {
            main,
            halo: None,
            capped: None,
        }
    }
}

/// The yarn pass with `features` ([`yarn_program_with`]) and, with `features.halo`, the halo
/// pass: the same stages built with `FIBRA_HALO_PASS`, which draw the whole-yarn ribbons
/// widened for their halo (with `FIBRA_HALO_RIBBONS`) and the strips of halo past cores
/// ([`HaloPrograms`], render/yarn.tesc.glsl); and the capped fibers' flyaways
/// (`FIBRA_CAPPED_FLYAWAYS`).
pub fn yarn_programs(
    gl: &Arc<glow::Context>,
    features: YarnFeatures,
) -> Result<YarnPrograms, GlError> {
    let main = yarn_program_with(gl, None, features)?;
    let stages = yarn_stages(false);
    let capped_defines = features.defines().flag("FIBRA_CAPPED_FLYAWAYS");
    let capped = Program::with_sources(gl, &yarn_sources(), &stages, &capped_defines, None)?;
    let halo = if features.halo {
        let defines = features.defines().flag("FIBRA_HALO_PASS");
        let build =
            |d: &ShaderDefines| Program::with_sources(gl, &yarn_sources(), &stages, d, None);
        Some(HaloPrograms {
            ribbons: build(&defines.clone().flag("FIBRA_HALO_RIBBONS"))?,
            past_cores: build(&defines.flag("FIBRA_HALO_PAST_CORES"))?,
        })
    } else {
        None
    };
    Ok(YarnPrograms {
        main,
        halo,
        capped: Some(capped),
    })
}

/// [`yarn_program`], with the `features` asked for compiled in and no others (the halo is
/// a program of its own, [`yarn_programs`]).
pub fn yarn_program_with(
    gl: &Arc<glow::Context>,
    capture: Option<&[&str]>,
    features: YarnFeatures,
) -> Result<Program, GlError> {
    let stages = yarn_stages(capture.is_some());
    Program::with_sources(gl, &yarn_sources(), &stages, &features.defines(), capture)
}

/// The yarn pass's stages: vertex and tessellation, and unless `capture_only` (a transform
/// feedback capture) geometry and fragment.
fn yarn_stages(capture_only: bool) -> Vec<(Stage, &'static str)> {
    let mut stages = vec![
        (Stage::Vertex, "render/yarn.vert.glsl"),
        (Stage::TessControl, "render/yarn.tesc.glsl"),
        (Stage::TessEvaluation, "render/yarn.tese.glsl"),
    ];
    if !capture_only {
        stages.push((Stage::Geometry, "render/yarn.geom.glsl"));
        stages.push((Stage::Fragment, "render/yarn.frag.glsl"));
    }
    stages
}

/// The error for settings that ask for `--pbr` or an environment of a program built without
/// it.
pub fn check_features(program: &Program, s: &RenderSettings) -> Result<(), GlError> {
    if s.pbr && !program.has_uniform("use_pbr") {
        return Err(GlError::InvalidArgument(
            "--pbr asked of a yarn program built without it (YarnFeatures::pbr)".into(),
        ));
    }
    if s.environment.is_some() && !program.has_uniform("env_light_count") {
        return Err(GlError::InvalidArgument(
            "an environment light asked of a yarn program built without it (YarnFeatures::environment)"
                .into(),
        ));
    }
    Ok(())
}

/// GPU objects of one cloth and the programs that draw it.
pub struct YarnRenderer {
    gl: Arc<glow::Context>,
    pub program: Program,
    /// The halo pass, drawn after `program` ([`yarn_programs`]).
    halo_programs: Option<HaloPrograms>,
    /// The capped fibers' flyaways ([`YarnPrograms::capped`]).
    capped_program: Option<Program>,
    /// The capped fibers and, per patch, how many have a flyaway in it (crate::capped; none
    /// when no fiber is capped).
    capped: Option<std::cell::RefCell<CappedFlyaways>>,
    vao: glow::VertexArray,
    buffers: Vec<glow::Buffer>,
    textures: Vec<glow::Texture>,
    pub block: YarnBlock,
    patch_count: u32,
    /// Per patch: the bounding sphere the control stage culls with (center, radius).
    patch_spheres: Vec<glam::Vec4>,
    /// Control points in the vertex buffer.
    vertex_count: usize,
    gpu_bytes: usize,
    /// Per-curve colours (linear RGB).
    pub curve_count: u32,
    /// Bounds of the control points.
    bounds: (Vec3, Vec3),
    shadow: std::cell::RefCell<Option<ShadowMap>>,
    /// A 1×1 depth texture bound as the shadow map when shadows are off.
    no_shadow: ShadowMap,
    /// The environment lights' shadow maps (created on first use) and a 1×1 stand-in.
    env_shadows: std::cell::RefCell<Option<ShadowMapArray>>,
    no_env_shadow: ShadowMapArray,
    /// The last draw's pass times, with [`RenderSettings::time_passes`].
    pass_times: std::cell::Cell<Option<PassTimes>>,
    /// Each patch's four control points (the static index buffer's), for the patch lists and
    /// [`YarnRenderer::set_pose`].
    patch_indices: Vec<[u32; 4]>,
    /// The ambient table (a 1×1×1 open one until [`YarnRenderer::set_ambient_table`]).
    ambient_table: glow::Texture,
    ambient_yarn_radius: Option<f32>,
    /// Across a ply: covered fraction (the LOD cores' alpha-to-coverage), and the AO and the
    /// height of the fiber seen first (what a λ < 1 core stands for).
    coverage: PlyCoverage,
    /// The coverage's touch rates by samples per pixel (set_uniforms).
    touch: std::cell::RefCell<Vec<(u32, crate::coverage::TouchRates)>>,
}

/// Create and fill a 2D texture.
///
/// # Safety
/// `gl` must be current on this thread and `data` must hold `w × h` texels of `format`/`ty`.
#[allow(clippy::too_many_arguments)]
unsafe fn texture_2d(
    gl: &glow::Context,
    internal: u32,
    w: u32,
    h: u32,
    format: u32,
    ty: u32,
    data: &[u8],
    filter: u32,
    wrap: u32,
) -> Result<glow::Texture, GlError> {
    // SAFETY: the caller guarantees a current context and a large enough `data`.
    unsafe {
        let t = gl.create_texture().map_err(|message| GlError::Create {
            what: "texture",
            message,
        })?;
        gl.bind_texture(glow::TEXTURE_2D, Some(t));
        gl.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            internal as i32,
            w as i32,
            h as i32,
            0,
            format,
            ty,
            Some(data),
        );
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, filter as i32);
        let mag = if filter == glow::LINEAR_MIPMAP_LINEAR {
            glow::LINEAR
        } else {
            filter
        };
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAG_FILTER, mag as i32);
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_S, wrap as i32);
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_WRAP_T,
            glow::CLAMP_TO_EDGE as i32,
        );
        if filter == glow::LINEAR_MIPMAP_LINEAR {
            gl.generate_mipmap(glow::TEXTURE_2D);
        }
        Ok(t)
    }
}

impl YarnRenderer {
    /// Upload `cloth` with its core texture and per-curve colours (one per curve, linear RGB,
    /// repeated when shorter than the curve list).
    pub fn new(
        gl: &Arc<glow::Context>,
        cloth: &Cloth,
        core: CoreImages,
        colors: &[[f32; 3]],
        programs: impl Into<YarnPrograms>,
    ) -> Result<YarnRenderer, GlError> {
        let YarnPrograms {
            main: program,
            halo: halo_programs,
            capped: capped_program,
        } = programs.into();
        let data = YarnData::new(cloth);
        let block = YarnBlock::new(cloth);
        let capped = CappedFlyaways::new(
            &cloth.consts,
            &cloth.table,
            block.real_fibers_per_ply,
            data.indices.chunks(4).map(|p| {
                let z = |i: u32| data.vertices[i as usize].z;
                (z(p[1]), z(p[2]))
            }),
        );
        let curves = cloth.curves.len() as u32;
        let palette: Vec<u8> = (0..curves as usize)
            .flat_map(|i| {
                let c = colors
                    .get(i % colors.len().max(1))
                    .copied()
                    .unwrap_or([0.8, 0.5, 0.2]);
                [c[0], c[1], c[2], 1.0].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            })
            .collect();
        let expected = (core.width * core.height * 4) as usize;
        if core.normal_depth_coverage.len() != expected
            || core.direction_radial.len() != expected
            || core.width == 0
        {
            return Err(GlError::InvalidArgument(format!(
                "core texture of {}×{} needs {expected} bytes per image",
                core.width, core.height
            )));
        }
        // SAFETY: plain object creation and uploads on the current context; slices outlive the calls.
        unsafe {
            let vao = create_vertex_array(gl)?;
            gl.bind_vertex_array(Some(vao));
            let vbo = create_buffer(gl)?;
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                bytemuck::cast_slice(&data.vertices),
                glow::STATIC_DRAW,
            );
            gl.enable_vertex_attrib_array(0);
            let stride = std::mem::size_of::<GpuControlPoint>() as i32;
            gl.vertex_attrib_pointer_f32(0, 4, glow::FLOAT, false, stride, 0);
            gl.enable_vertex_attrib_array(1);
            gl.vertex_attrib_pointer_f32(1, 4, glow::FLOAT, false, stride, 16);
            gl.enable_vertex_attrib_array(2);
            gl.vertex_attrib_pointer_f32(2, 2, glow::FLOAT, false, stride, 32);
            let ebo = create_buffer(gl)?;
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ebo));
            gl.buffer_data_u8_slice(
                glow::ELEMENT_ARRAY_BUFFER,
                bytemuck::cast_slice(&data.indices),
                glow::STATIC_DRAW,
            );
            gl.bind_vertex_array(None);
            // The camera passes' patch lists, written each frame (crate::patch_lists).
            let lists = [
                create_buffer(gl)?,
                create_buffer(gl)?,
                create_buffer(gl)?,
                create_buffer(gl)?,
            ];
            let ubo = create_buffer(gl)?;
            gl.bind_buffer(glow::UNIFORM_BUFFER, Some(ubo));
            gl.buffer_data_u8_slice(
                glow::UNIFORM_BUFFER,
                bytemuck::bytes_of(&block),
                glow::STATIC_DRAW,
            );
            gl.bind_buffer(glow::UNIFORM_BUFFER, None);
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            let fibers = data.fibers.max(1);
            let fiber_tex = texture_2d(
                gl,
                glow::RGBA32UI,
                fibers,
                2,
                glow::RGBA_INTEGER,
                glow::UNSIGNED_INT,
                bytemuck::cast_slice(&data.fiber_table),
                glow::NEAREST,
                glow::CLAMP_TO_EDGE,
            )?;
            let period_tex = texture_2d(
                gl,
                glow::RGBA32F,
                PERIOD_TABLE_LEN as u32,
                fibers,
                glow::RGBA,
                glow::FLOAT,
                bytemuck::cast_slice(&data.period_table),
                glow::NEAREST,
                glow::CLAMP_TO_EDGE,
            )?;
            let core_nd = texture_2d(
                gl,
                glow::RGBA8,
                core.width,
                core.height,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                core.normal_depth_coverage,
                glow::LINEAR_MIPMAP_LINEAR,
                glow::REPEAT,
            )?;
            let core_dr = texture_2d(
                gl,
                glow::RGBA8,
                core.width,
                core.height,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                core.direction_radial,
                glow::LINEAR_MIPMAP_LINEAR,
                glow::REPEAT,
            )?;
            let colors_tex = texture_2d(
                gl,
                glow::SRGB8_ALPHA8,
                curves.max(1),
                1,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                &palette,
                glow::NEAREST,
                glow::CLAMP_TO_EDGE,
            )?;
            gl.bind_texture(glow::TEXTURE_2D, None);
            program.bind_uniform_block("YarnBlock", 0)?;
            if let Some(c) = &capped_program {
                c.bind_uniform_block("YarnBlock", 0)?;
            }
            if let Some(h) = &halo_programs {
                h.ribbons.bind_uniform_block("YarnBlock", 0)?;
                h.past_cores.bind_uniform_block("YarnBlock", 0)?;
            }
            let gpu_bytes = gpu_bytes(&data, core.width, core.height, curves);
            let r = YarnRenderer {
                gl: gl.clone(),
                program,
                halo_programs,
                capped_program,
                capped: capped.map(std::cell::RefCell::new),
                vao,
                buffers: vec![vbo, ebo, ubo, lists[0], lists[1], lists[2], lists[3]],
                patch_indices: data
                    .indices
                    .chunks(4)
                    .map(|p| [p[0], p[1], p[2], p[3]])
                    .collect(),
                textures: vec![fiber_tex, period_tex, core_nd, core_dr, colors_tex],
                block,
                patch_count: data.patch_count(),
                patch_spheres: patch_spheres(&data, &block),
                vertex_count: data.vertices.len(),
                bounds: data.bounds,
                shadow: std::cell::RefCell::new(None),
                no_shadow: ShadowMap::new(gl, 1)?,
                env_shadows: std::cell::RefCell::new(None),
                pass_times: std::cell::Cell::new(None),
                no_env_shadow: ShadowMapArray::new(gl, 1, 1)?,
                ambient_table: texture_3d_rg8(gl, 1, 1, 1, &[255, 255])?,
                ambient_yarn_radius: None,
                gpu_bytes,
                curve_count: curves,
                coverage: PlyCoverage::new(cloth),
                touch: std::cell::RefCell::new(Vec::new()),
            };
            crate::check_gl_error(gl, "uploading the cloth")?;
            Ok(r)
        }
    }

    /// Move the uploaded cloth to `pose`, a [`Cloth::posed`] of the cloth it was made from (the
    /// same curves and control points): only the control points (positions and frame normals;
    /// z and the rest speeds are the rest pose's) are written again; the patches, fiber and
    /// period tables, core texture and colours stay (reference §3.6).
    pub fn set_pose(&mut self, pose: &Cloth) -> Result<(), GlError> {
        let (vertices, bounds) = YarnData::control_points(pose);
        let bytes: &[u8] = bytemuck::cast_slice(&vertices);
        if vertices.len() != self.vertex_count {
            return Err(GlError::InvalidArgument(format!(
                "a pose of {} control points for a cloth of {}",
                vertices.len(),
                self.vertex_count
            )));
        }
        // SAFETY: the VBO holds exactly `vertex_count` control points (checked above).
        unsafe {
            let gl = &self.gl;
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.buffers[0]));
            gl.buffer_sub_data_u8_slice(glow::ARRAY_BUFFER, 0, bytes);
            gl.bind_buffer(glow::ARRAY_BUFFER, None);
        }
        self.bounds = bounds;
        let reach =
            3.0 * (self.block.ply_radius + self.block.ply_half_width) * self.block.yarn_scale;
        for (sphere, p) in self.patch_spheres.iter_mut().zip(&self.patch_indices) {
            // The segment's two ends: the patch's middle control points.
            let a = Vec3::from_array(vertices[p[1] as usize].position);
            let b = Vec3::from_array(vertices[p[2] as usize].position);
            *sphere = ((a + b) * 0.5).extend(0.5 * (b - a).length() + reach);
        }
        crate::check_gl_error(&self.gl, "moving the cloth")
    }

    /// Patches the control stage keeps for this camera: the CPU twin of the frustum test in
    /// `render/yarn.tesc.glsl` (same spheres, same planes).
    pub fn patches_in_view(&self, camera: &Camera, width: u32, height: u32) -> u32 {
        let clip_from_world =
            camera.projection(width as f32 / height.max(1) as f32) * camera.view();
        let planes = Camera::frustum_planes(clip_from_world);
        self.patch_spheres
            .iter()
            .filter(|&&c| !outside_frustum(&planes, c, 0.0))
            .count() as u32
    }

    pub fn patch_count(&self) -> u32 {
        self.patch_count
    }

    /// Upload the cloth's ambient table (used under an environment).
    pub fn set_ambient_table(&mut self, t: AmbientImage) -> Result<(), GlError> {
        let tex = ambient_texture(&self.gl, &t)?;
        // SAFETY: replacing a texture this renderer owns, on its context.
        unsafe { self.gl.delete_texture(self.ambient_table) };
        self.ambient_table = tex;
        self.ambient_yarn_radius = Some(t.yarn_radius);
        Ok(())
    }

    /// Bytes of buffers and textures held on the GPU for this cloth.
    pub fn gpu_bytes(&self) -> usize {
        self.gpu_bytes
    }

    /// Most vertices one patch can emit with these settings.
    pub fn vertices_per_patch_max(&self, s: &RenderSettings) -> u32 {
        let n = self.real_fibers_at_full_detail(s);
        isoline_vertices(self.block.ply_count * (1 + n), self.segments_max(s))
    }

    /// Real fibers per ply drawn at λ = 1 (the isolines' cap and `fibers_limit`; the shaders'
    /// `lod_fiber_count(1.0)`).
    fn real_fibers_at_full_detail(&self, s: &RenderSettings) -> u32 {
        max_real_fibers_per_ply(self.block.ply_count, self.block.fibers_per_ply).min(s.fibers_limit)
    }

    /// Whether this frame draws the capped fibers' flyaways: asked for, the renderer has their
    /// program, and some fibers are never real (with `fibers_limit` below the isolines' cap
    /// the per-patch counts do not hold: none).
    fn draws_capped_flyaways(&self, s: &RenderSettings) -> bool {
        s.capped_flyaways
            && self.capped_program.is_some()
            && s.fibers_limit >= self.block.real_fibers_per_ply
            && self.capped.is_some()
    }

    /// Draws of 64 isolines that `most` capped fibers with a flyaway in one patch take.
    fn capped_batches(most: usize) -> u32 {
        (most as u32).div_ceil(MAX_ISOLINES)
    }

    /// Most segments one isoline can have with these settings.
    fn segments_max(&self, s: &RenderSettings) -> u32 {
        if s.forced_segments > 0 {
            s.forced_segments
        } else {
            MAX_SEGMENTS
        }
    }

    /// The programs this renderer draws with: the main one, the capped fibers' flyaways', then
    /// the halo pass's.
    fn programs(&self) -> impl Iterator<Item = &Program> {
        let halo = self.halo_programs.iter();
        std::iter::once(&self.program)
            .chain(self.capped_program.iter())
            .chain(halo.flat_map(|h| [&h.ribbons, &h.past_cores]))
    }

    /// [`Program::set_uniform_f32_array_if_used`] on every program.
    fn set_array(&self, name: &str, values: &[f32]) -> Result<(), GlError> {
        for p in self.programs() {
            p.set_uniform_f32_array_if_used(name, values)?;
        }
        Ok(())
    }

    /// Set a uniform of every program that uses it.
    fn set(&self, name: &str, v: impl Into<crate::UniformValue>) -> Result<(), GlError> {
        let v = v.into();
        for p in self.programs() {
            p.set_uniform_if_used(name, v)?;
        }
        Ok(())
    }

    /// Draw into the bound framebuffer of `width × height` (depth test on, already cleared).
    /// With shadows on, the light's shadow map is drawn first (and the framebuffer and
    /// viewport restored); with a halo program, the halo pass last.
    pub fn draw(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        s: &RenderSettings,
    ) -> Result<(), GlError> {
        self.draw_counting(camera, width, height, s, None)
    }

    /// [`YarnRenderer::draw`] inside `queries`: the GPU time of the whole draw, the primitives
    /// of its fiber ribbons (shadow passes included, the halo pass's strips not: they are no
    /// fiber segments).
    pub fn draw_measured(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        s: &RenderSettings,
        queries: &mut Queries,
    ) -> Result<QueryResults, GlError> {
        queries.begin()?;
        let drawn = self.draw_counting(camera, width, height, s, Some(&mut *queries));
        let ended = queries.end();
        drawn?;
        ended?;
        queries.results()
    }

    fn draw_counting(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        s: &RenderSettings,
        queries: Option<&mut Queries>,
    ) -> Result<(), GlError> {
        // With s.time_passes: the seconds since the last mark, once the GL has finished.
        let mut last_mark = std::time::Instant::now();
        let mut mark = || {
            if !s.time_passes {
                return 0.0;
            }
            // SAFETY: waits for the context's work; no other effect.
            unsafe { self.gl.finish() };
            let now = std::time::Instant::now();
            let t = now.duration_since(last_mark).as_secs_f64();
            last_mark = now;
            t
        };
        mark();
        let mut times = PassTimes::default();
        let env_lights = s.environment.as_ref().map_or(0, |e| e.lights.len());
        let light = if s.shadows && env_lights == 0 {
            Some(self.draw_shadow_map(s)?)
        } else {
            None
        };
        let env_views = if s.shadows && env_lights > 0 {
            self.draw_env_shadow_maps(s)?
        } else {
            Vec::new()
        };
        let view = ViewUniforms::of_camera(camera, width, height);
        self.set_uniforms(&view, s)?;
        self.set_shadow_uniforms(light.as_ref(), s)?;
        self.set_env_uniforms(s, &env_views)?;
        // The halo pass (render/yarn.tesc.glsl): with LOD off nothing stands for fibers it does
        // not draw. Its first part draws the whole-yarn ribbons, widened for their halo, which
        // the main pass then leaves out; its second the strips of halo past cores, which are no
        // fiber segments (not counted).
        let halo = self.halo_programs.as_ref().filter(|_| s.lod && s.halo_pass);
        self.set("yarn_level_in_halo_pass", halo.is_some() as i32)?;
        let maps = (light.is_some(), !env_views.is_empty());
        // Each pass over the patches it may draw (crate::patch_lists).
        let ([main, ribbons, strips, flyaways], capped_most) = match s.patch_lists {
            true => self.upload_patch_lists(&view, s, halo.is_some())?,
            // Every patch: as many draws as all capped fibers take.
            false => {
                let all = self.capped.as_ref().map_or(0, |c| c.borrow().fiber_count());
                ([Patches::All; 4], all)
            }
        };
        self.program.bind();
        let drawn = self.issue(s, maps, Draw::Fibers, main);
        self.set("yarn_level_in_halo_pass", 0)?;
        drawn?;
        // The capped fibers' flyaways (yarn_common.glsl capped_flyaway_weight_at), up to 64 of
        // their isolines a patch in each draw; counted as fiber segments.
        if let Some(capped) = self.capped_program.as_ref() {
            let batches = match self.draws_capped_flyaways(s) {
                true => Self::capped_batches(capped_most),
                false => 0,
            };
            if batches > 0 {
                capped.bind();
                let drawn = (1..=batches).try_for_each(|b| {
                    capped.set_uniform("capped_batch", b as i32)?;
                    self.issue(s, maps, Draw::CappedFlyaways, flyaways)
                });
                self.program.bind();
                drawn?;
            }
        }
        times.main_s = mark();
        if let Some(halo) = halo {
            let drawn = (|| {
                halo.ribbons.bind();
                self.issue(s, maps, Draw::HaloRibbons, ribbons)?;
                times.halo_ribbons_s = mark();
                let mut queries = queries;
                if let Some(q) = queries.as_deref_mut() {
                    q.stop_counting()?;
                }
                halo.past_cores.bind();
                if let Some(q) = queries.as_deref_mut() {
                    q.begin_counting_strips()?;
                }
                self.issue(s, maps, Draw::HaloStrips, strips)?;
                if let Some(q) = queries {
                    q.stop_counting_strips()?;
                }
                times.halo_strips_s = mark();
                Ok(())
            })();
            self.program.bind();
            drawn?;
        }
        self.pass_times.set(s.time_passes.then_some(times));
        self.opaque_alpha()
    }

    /// The patch lists of the camera passes for this view (main, halo ribbons, halo strips),
    /// written into their buffers.
    fn upload_patch_lists(
        &self,
        view: &ViewUniforms,
        s: &RenderSettings,
        halo: bool,
    ) -> Result<([Patches; 4], usize), GlError> {
        let b = &self.block;
        let inputs = ListInputs {
            planes: Camera::frustum_planes(view.clip_from_world),
            camera_position: view.camera_position,
            pixels_per_unit_at_1: view.pixels_per_unit_at_1,
            cull: s.cull,
            lod: s.lod,
            halo,
            strips: self.coverage.yarn_halo_reach > 0.0,
            capped: self.real_fibers_at_full_detail(s) < b.fibers_per_ply,
            capped_flyaways: self.draws_capped_flyaways(s),
            yarn_lod_px: s.yarn_lod_px,
            lod_width_px: s.lod_width_px,
            yarn_width: 2.0 * b.yarn_half_width * b.yarn_scale,
            fiber_width: 2.0 * b.fiber_radius,
        };
        let mut lists = PatchLists::classify(&self.patch_spheres, &inputs);
        // Only patches where some capped fiber has a flyaway (crate::capped), each counted the
        // first frame it is listed.
        let mut capped_most = 0;
        if let Some(capped) = self.capped.as_ref() {
            let mut capped = capped.borrow_mut();
            lists.flyaways.retain(|&i| {
                let n = capped.count(i as usize) as usize;
                capped_most = capped_most.max(n);
                n > 0
            });
        }
        let gl = &*self.gl;
        let mut out = [Patches::All; 4];
        for (k, list) in [&lists.main, &lists.ribbons, &lists.strips, &lists.flyaways]
            .into_iter()
            .enumerate()
        {
            let elements: Vec<u32> = list
                .iter()
                .flat_map(|&i| self.patch_indices[i as usize])
                .collect();
            let buffer = self.buffers[3 + k];
            // SAFETY: writes a buffer of this renderer through the copy-write target (no VAO
            // state changes); the slice outlives the call.
            unsafe {
                gl.bind_buffer(glow::COPY_WRITE_BUFFER, Some(buffer));
                gl.buffer_data_u8_slice(
                    glow::COPY_WRITE_BUFFER,
                    bytemuck::cast_slice(&elements),
                    glow::STREAM_DRAW,
                );
                gl.bind_buffer(glow::COPY_WRITE_BUFFER, None);
            }
            out[k] = Patches::Listed(buffer, list.len() as u32);
        }
        crate::check_gl_error(gl, "writing the patch lists")?;
        Ok((out, capped_most))
    }

    /// The wall time of each pass of the last draw, each waited for, with
    /// [`RenderSettings::time_passes`] (else `None`).
    pub fn last_pass_times(&self) -> Option<PassTimes> {
        self.pass_times.get()
    }

    /// Every sample's alpha to 1 after the yarn pass, RGB untouched: the picture is opaque
    /// wherever it is covered, whoever composites it afterwards (the viewer blits it under
    /// egui). The alpha the pass writes is its fragments' coverage (alpha-to-coverage).
    /// SAMPLE_ALPHA_TO_ONE did this until the fragment stage wrote gl_SampleMask (the halo):
    /// llvmpipe then skips it, and 63 % of the pixels of a default 320×240 frame were partly
    /// transparent in the PNG and in the viewer's blit (window vs headless 3.1/255).
    fn opaque_alpha(&self) -> Result<(), GlError> {
        let gl = &*self.gl;
        // SAFETY: a colour-masked clear of the bound draw framebuffer's first colour buffer;
        // the mask is restored.
        unsafe {
            gl.color_mask(false, false, false, true);
            gl.clear_buffer_f32_slice(glow::COLOR, 0, &[0.0, 0.0, 0.0, 1.0]);
            gl.color_mask(true, true, true, true);
        }
        crate::check_gl_error(gl, "making the yarn pass opaque")
    }

    /// The environment's uniforms: lights, their shadow views, SH, ambient table.
    fn set_env_uniforms(&self, s: &RenderSettings, views: &[LightView]) -> Result<(), GlError> {
        let Some(env) = s.environment.as_ref() else {
            return self.set("env_light_count", 0);
        };
        let bias_world = 2.0 * self.block.yarn_half_width * self.block.yarn_scale;
        for p in self.programs() {
            set_env_uniforms(
                p,
                env,
                views,
                bias_world,
                s.shadow_resolution,
                self.ambient_yarn_radius,
            )?;
        }
        Ok(())
    }

    /// Render every environment light's view, depth only, into its layer of the shadow-map
    /// array (created on first use, re-created when the count or resolution changes).
    fn draw_env_shadow_maps(&self, s: &RenderSettings) -> Result<Vec<LightView>, GlError> {
        let Some(env) = s.environment.as_ref() else {
            return Ok(Vec::new());
        };
        let n = env.lights.len().min(fibra_light::MAX_LIGHTS) as u32;
        let res = s.shadow_resolution.clamp(64, 8192);
        {
            let mut slot = self.env_shadows.borrow_mut();
            if slot
                .as_ref()
                .is_none_or(|m| m.resolution != res || m.layers != n)
            {
                *slot = None;
                *slot = Some(ShadowMapArray::new(&self.gl, res, n)?);
            }
        }
        let mut views = Vec::new();
        for (i, l) in env.lights.iter().take(n as usize).enumerate() {
            let shadows = self.env_shadows.borrow();
            let map = shadows.as_ref().expect("created just above");
            views.push(self.draw_depth_pass(s, l.direction, res, || map.bind_layer(i as u32))?);
        }
        Ok(views)
    }

    /// Like [`YarnRenderer::draw`] with the program already bound (inside a transform-feedback
    /// capture, where the program must not be re-bound). No shadows.
    pub fn draw_bound(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        s: &RenderSettings,
    ) -> Result<(), GlError> {
        self.set_uniforms(&ViewUniforms::of_camera(camera, width, height), s)?;
        self.set_shadow_uniforms(None, s)?;
        self.issue(s, (false, false), Draw::Fibers, Patches::All)
    }

    /// Render the light's view, depth only, into the shadow map (created on first use).
    fn draw_shadow_map(&self, s: &RenderSettings) -> Result<LightView, GlError> {
        let res = s.shadow_resolution.clamp(64, 8192);
        {
            let mut slot = self.shadow.borrow_mut();
            if slot.as_ref().is_none_or(|m| m.resolution != res) {
                *slot = Some(ShadowMap::new(&self.gl, res)?);
            }
        }
        let fbo = self
            .shadow
            .borrow()
            .as_ref()
            .expect("created just above")
            .fbo;
        self.draw_depth_pass(s, s.light_direction, res, || {
            // SAFETY: binding a framebuffer this renderer owns.
            unsafe { self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo)) };
            Ok(())
        })
    }

    /// The depth-only pass of a light toward `toward_light` into a `res`² map: `bind` binds
    /// its framebuffer; the previous framebuffer and viewport are restored afterwards.
    fn draw_depth_pass(
        &self,
        s: &RenderSettings,
        toward_light: Vec3,
        res: u32,
        bind: impl FnOnce() -> Result<(), GlError>,
    ) -> Result<LightView, GlError> {
        let gl = &*self.gl;
        // SAFETY: state queries on the current context, made before the pass binds its own.
        let (previous, viewport) = unsafe {
            let mut vp = [0i32; 4];
            gl.get_parameter_i32_slice(glow::VIEWPORT, &mut vp);
            (gl.get_parameter_i32(glow::DRAW_FRAMEBUFFER_BINDING), vp)
        };
        let restore = || {
            // SAFETY: restoring what was bound before (0 is the default framebuffer).
            unsafe {
                let fb = std::num::NonZeroU32::new(previous as u32).map(glow::NativeFramebuffer);
                gl.bind_framebuffer(glow::FRAMEBUFFER, fb);
                gl.viewport(viewport[0], viewport[1], viewport[2], viewport[3]);
            }
        };
        let (lo, hi) = self.bounds;
        let reach =
            3.0 * (self.block.ply_radius + self.block.ply_half_width) * self.block.yarn_scale;
        let light = LightView::new(
            (lo + hi) * 0.5,
            0.5 * (hi - lo).length() + reach,
            toward_light,
            res,
        );
        if let Err(e) = bind() {
            restore();
            return Err(e);
        }
        // SAFETY: the pass's framebuffer is bound; restored below.
        unsafe {
            gl.viewport(0, 0, res as i32, res as i32);
            gl.clear(glow::DEPTH_BUFFER_BIT);
        }
        let view = ViewUniforms {
            clip_from_world: light.clip_from_world,
            camera_position: light.camera_position,
            pixels_per_unit_at_1: light.pixels_per_unit_at_1,
        };
        // Occluders are the plies' cores, or whole yarns under 8 shadow texels: they stand for
        // the yarns' volume, and real fibers would multiply the pass's cost for little shadow.
        let occluders = RenderSettings {
            fibers_limit: 0,
            lod: true,
            yarn_lod_px: s.yarn_lod_px.max(8.0),
            ..s.clone()
        };
        self.set_uniforms(&view, &occluders)?;
        self.set_shadow_uniforms(None, &occluders)?;
        self.set("env_light_count", 0)?;
        self.set("depth_only", 1)?;
        self.program.bind();
        let drawn = self.issue(&occluders, (false, false), Draw::Fibers, Patches::All);
        self.set("depth_only", 0)?;
        restore();
        drawn?;
        Ok(light)
    }

    fn set_shadow_uniforms(
        &self,
        light: Option<&LightView>,
        s: &RenderSettings,
    ) -> Result<(), GlError> {
        let flag = |b: bool| b as i32;
        self.set("shadows_enabled", flag(light.is_some()))?;
        if let Some(l) = light {
            self.set("shadow_from_world", l.shadow_from_world())?;
            // A yarn radius of bias: yarns shadow each other, not themselves (see shadow.rs).
            self.set(
                "shadow_bias",
                2.0 * self.block.yarn_half_width * self.block.yarn_scale / l.depth_range,
            )?;
            self.set(
                "shadow_texel",
                1.0 / s.shadow_resolution.clamp(64, 8192) as f32,
            )?;
        }
        self.set("depth_only", 0)?;
        self.set("shadow_map", SHADOW_UNIT as i32)?;
        self.set("env_shadow_maps", ENV_SHADOW_UNIT as i32)?;
        self.set("ambient_table", AMBIENT_TABLE_UNIT as i32)
    }

    fn set_uniforms(&self, view: &ViewUniforms, s: &RenderSettings) -> Result<(), GlError> {
        let clip_from_world = view.clip_from_world;
        let flag = |b: bool| b as i32;
        self.set("clip_from_world", clip_from_world)?;
        self.set("camera_position", view.camera_position)?;
        for (i, p) in Camera::frustum_planes(clip_from_world).iter().enumerate() {
            self.set(&format!("frustum_planes[{i}]"), *p)?;
        }
        self.set("pixels_per_unit_at_1", view.pixels_per_unit_at_1)?;
        self.set("cull_enabled", flag(s.cull))?;
        self.set("lod_enabled", flag(s.lod))?;
        self.set("lod_width_px", s.lod_width_px)?;
        self.set("yarn_lod_px", s.yarn_lod_px)?;
        self.set("segment_px", s.segment_px)?;
        self.set("segment_bend", s.segment_bend_deg.to_radians())?;
        self.set("end_caps", flag(s.end_caps))?;
        self.set("curved_tangents", flag(s.curved_tangents))?;
        self.set("forced_segments", s.forced_segments as i32)?;
        self.set("fibers_limit", s.fibers_limit as i32)?;
        self.set("z_step", self.z_step())?;
        let cov = &self.coverage;
        self.set("yarn_visible_ao", cov.yarn_visible_ao)?;
        for (name, t) in [
            ("yarn", cov.yarn_visible_tilt),
            ("ply", cov.ply_visible_tilt),
        ] {
            self.set(
                &format!("{name}_visible_tilt_tan_mean"),
                t.mean.map(f32::tan),
            )?;
            self.set(&format!("{name}_visible_tilt_cov"), t.cov)?;
        }
        // The tables, each array in one call (yarn_common.glsl).
        self.set_array("ply_coverage", &cov.ply)?;
        self.set_array("ply_coverage_by_view", cov.by_view.as_flattened())?;
        // The whole yarn's halo, level by level.
        self.set_array("halo_profiles", cov.yarn_halo.as_flattened())?;
        self.set("yarn_halo_reach", cov.yarn_halo_reach)?;
        self.set("yarn_halo_start", cov.yarn_halo_start)?;
        // The touch rates for the bound framebuffer's samples per pixel, measured once per count.
        let samples = unsafe { self.gl.get_parameter_i32(glow::SAMPLES) }.max(1) as u32;
        let mut cache = self.touch.borrow_mut();
        let i = match cache.iter().position(|(n, _)| *n == samples) {
            Some(i) => i,
            None => {
                cache.push((samples, cov.touch(samples)));
                cache.len() - 1
            }
        };
        let touch = &cache[i].1;
        self.set_array("halo_touch_rates", touch.halo.as_flattened().as_flattened())?;
        self.set_array("ply_touch_rates", touch.ply.as_flattened().as_flattened())?;
        drop(cache);
        self.set_array("ply_undrawn", cov.ply_undrawn.as_flattened())?;
        self.set_array("ply_visible_ao", &cov.ply_visible_ao)?;
        self.set_array("ply_visible_depth", &cov.ply_visible_depth)?;
        self.set_array("yarn_visible_depth", &cov.yarn_visible_depth)?;
        for p in self.programs() {
            set_shading_uniforms(p, s)?;
        }
        self.set("pbr_ply_density", self.block.ply_optical_density())?;
        for (unit, name) in [
            "fiber_table",
            "period_table",
            "core_normal_depth",
            "core_direction_radial",
            "curve_colors",
        ]
        .iter()
        .enumerate()
        {
            self.set(name, unit as i32)?;
        }
        Ok(())
    }

    /// Draw every patch with the bound program (`what` it draws), in chunks within the vertex
    /// bound of the isolines it tessellates per patch; `(with_shadow_map, with_env_maps)`:
    /// which maps to bind.
    fn issue(
        &self,
        s: &RenderSettings,
        (with_shadow_map, with_env_maps): (bool, bool),
        what: Draw,
        patches: Patches,
    ) -> Result<(), GlError> {
        let (elements, patch_count) = match patches {
            Patches::All => (self.buffers[1], self.patch_count),
            Patches::Listed(buffer, n) => (buffer, n),
        };
        let per_patch = match what {
            Draw::Fibers => self.vertices_per_patch_max(s),
            Draw::HaloRibbons | Draw::HaloStrips => isoline_vertices(1, self.segments_max(s)),
            Draw::CappedFlyaways => isoline_vertices(MAX_ISOLINES, self.segments_max(s)),
        };
        let gl = &*self.gl;
        let per_draw = s.max_patches_per_draw.unwrap_or(u32::MAX);
        // SAFETY: binds and draws with objects owned by self on the current context; the
        // element ranges lie inside the index buffer (chunks cover 0..patch_count).
        unsafe {
            for (unit, t) in self.textures.iter().enumerate() {
                gl.active_texture(glow::TEXTURE0 + unit as u32);
                gl.bind_texture(glow::TEXTURE_2D, Some(*t));
            }
            gl.active_texture(glow::TEXTURE0 + SHADOW_UNIT);
            let shadow = self.shadow.borrow();
            let depth = match (with_shadow_map, shadow.as_ref()) {
                (true, Some(m)) => m.depth,
                _ => self.no_shadow.depth,
            };
            gl.bind_texture(glow::TEXTURE_2D, Some(depth));
            drop(shadow);
            gl.active_texture(glow::TEXTURE0 + ENV_SHADOW_UNIT);
            let env = self.env_shadows.borrow();
            let env_depth = match (with_env_maps, env.as_ref()) {
                (true, Some(m)) => m.depth,
                _ => self.no_env_shadow.depth,
            };
            gl.bind_texture(glow::TEXTURE_2D_ARRAY, Some(env_depth));
            drop(env);
            gl.active_texture(glow::TEXTURE0 + AMBIENT_TABLE_UNIT);
            gl.bind_texture(glow::TEXTURE_3D, Some(self.ambient_table));
            gl.bind_buffer_base(glow::UNIFORM_BUFFER, 0, Some(self.buffers[2]));
            gl.bind_vertex_array(Some(self.vao));
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(elements));
            gl.patch_parameter_i32(glow::PATCH_VERTICES, 4);
            gl.enable(glow::DEPTH_TEST);
            // LOD ribbons cover a fraction of their pixels (yarn.frag.glsl's alpha); every
            // other fragment has alpha 1, which covers all of its samples as before. That alpha
            // is coverage, not opacity (`opaque_alpha` sets it to 1 after the pass), so nothing
            // blends, whatever a caller left on (the viewer's egui pass does).
            gl.enable(glow::SAMPLE_ALPHA_TO_COVERAGE);
            gl.disable(glow::BLEND);
            // The strips past cores are rasterized at the pixel's center, and their fragments'
            // alpha blends over every sample of the pixel: the same light as alpha-to-coverage
            // over the same share of its samples, without llvmpipe's per-sample rasterization
            // of a pixel-thin triangle (most of the strips' cost on the distant glove:
            // BENCHMARKS.md). They write no depth. The caller's state comes back after.
            let caller = (what == Draw::HaloStrips).then(|| {
                let multisample = gl.is_enabled(glow::MULTISAMPLE);
                let depth_writes = gl.get_parameter_i32(glow::DEPTH_WRITEMASK) != 0;
                let blend_func = [
                    glow::BLEND_SRC_RGB,
                    glow::BLEND_DST_RGB,
                    glow::BLEND_SRC_ALPHA,
                    glow::BLEND_DST_ALPHA,
                ]
                .map(|e| gl.get_parameter_i32(e) as u32);
                (multisample, depth_writes, blend_func)
            });
            if caller.is_some() {
                gl.disable(glow::SAMPLE_ALPHA_TO_COVERAGE);
                gl.disable(glow::MULTISAMPLE);
                gl.enable(glow::BLEND);
                gl.blend_func_separate(
                    glow::SRC_ALPHA,
                    glow::ONE_MINUS_SRC_ALPHA,
                    glow::ZERO,
                    glow::ONE,
                );
                gl.depth_mask(false);
            }
            for (first, count) in draw_chunks(0, patch_count, per_patch) {
                let mut at = first;
                while at < first + count {
                    let n = per_draw.min(first + count - at);
                    gl.draw_elements(
                        glow::PATCHES,
                        (n * 4) as i32,
                        glow::UNSIGNED_INT,
                        (at * 16) as i32,
                    );
                    at += n;
                }
            }
            gl.disable(glow::SAMPLE_ALPHA_TO_COVERAGE);
            if let Some((multisample, depth_writes, blend_func)) = caller {
                if multisample {
                    gl.enable(glow::MULTISAMPLE);
                }
                gl.disable(glow::BLEND);
                let [a, b, c, d] = blend_func;
                gl.blend_func_separate(a, b, c, d);
                gl.depth_mask(depth_writes);
            }
            // The VAO keeps the cloth's own index buffer between draws.
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(self.buffers[1]));
            gl.bind_vertex_array(None);
            gl.active_texture(glow::TEXTURE0);
        }
        crate::check_gl_error(gl, "drawing the yarn pass")
    }

    fn z_step(&self) -> f32 {
        fibra_model::presets::DEFAULT_Z_STEP
    }
}

/// The patches a draw goes over: every patch of the cloth (its own index buffer) or a list
/// made for this frame (a buffer of `n` patches' indices, crate::patch_lists).
#[derive(Clone, Copy, Debug)]
enum Patches {
    All,
    Listed(glow::Buffer, u32),
}

/// Seconds of wall time of each pass of one draw, each waited for
/// ([`RenderSettings::time_passes`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimes {
    /// The main pass, with the shadow maps before it.
    pub main_s: f64,
    /// The halo pass's whole-yarn ribbons, widened for their halo (the main pass draws them
    /// without the halo).
    pub halo_ribbons_s: f64,
    /// The halo's strips past cores.
    pub halo_strips_s: f64,
}

/// What a draw of the yarn pass draws: the main pass's fibers and cores (or one whole-yarn
/// ribbon per patch), the capped program's draws of the capped fibers' flyaways (64 isolines
/// a patch each), or one of the halo pass's two parts, one line per patch along the yarn's
/// center (their draws hold that many times more patches), the second blended
/// ([`YarnRenderer::issue`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Draw {
    Fibers,
    CappedFlyaways,
    HaloRibbons,
    HaloStrips,
}

impl Drop for YarnRenderer {
    fn drop(&mut self) {
        // SAFETY: deleting objects this renderer created, on their context.
        unsafe {
            self.gl.delete_vertex_array(self.vao);
            for b in &self.buffers {
                self.gl.delete_buffer(*b);
            }
            for t in &self.textures {
                self.gl.delete_texture(*t);
            }
            self.gl.delete_texture(self.ambient_table);
        }
    }
}

/// The bounding sphere of every patch, as `render/yarn.tesc.glsl` computes it: the segment's
/// mid-point, half its chord plus the yarn's reach (`yarn_reach_world`).
fn patch_spheres(data: &YarnData, block: &YarnBlock) -> Vec<glam::Vec4> {
    let reach = 3.0 * (block.ply_radius + block.ply_half_width) * block.yarn_scale;
    data.indices
        .chunks(4)
        .map(|p| {
            let a = Vec3::from_array(data.vertices[p[1] as usize].position);
            let b = Vec3::from_array(data.vertices[p[2] as usize].position);
            ((a + b) * 0.5).extend(0.5 * (b - a).length() + reach)
        })
        .collect()
}

/// Bytes a cloth holds on the GPU: its buffers and tables ([`YarnData::gpu_bytes`]), the yarn
/// block, the two core-fiber images of `core_width × core_height` with their mipmaps (4/3), and
/// one colour per curve. The shadow map, when on, adds its own ([`ShadowMap::gpu_bytes`]).
pub fn gpu_bytes(data: &YarnData, core_width: u32, core_height: u32, curves: u32) -> usize {
    let core = (core_width * core_height * 4) as usize;
    data.gpu_bytes() + std::mem::size_of::<YarnBlock>() + 2 * core * 4 / 3 + curves as usize * 4
}

/// The geometry- and fragment-stage uniforms of a [`RenderSettings`] that both the yarn pass
/// and the exact-geometry pass ([`crate::fiber_lines`]) read: which fibers show, ribbon width,
/// light, shading model and its constants, AO, self-shadows, colour mode.
pub fn set_shading_uniforms(program: &Program, s: &RenderSettings) -> Result<(), GlError> {
    check_features(program, s)?;
    let flag = |b: bool| b as i32;
    let set = |name: &str, v: crate::UniformValue| program.set_uniform_if_used(name, v);
    set("show_core", flag(s.show_core).into())?;
    set("show_regular", flag(s.show_regular).into())?;
    set("show_loop", flag(s.show_loop).into())?;
    set("show_hair", flag(s.show_hair).into())?;
    set("min_width_px", s.min_width_px.into())?;
    set(
        "light_direction",
        s.light_direction.normalize_or_zero().into(),
    )?;
    set("light_color", s.light_color.into())?;
    set("ambient_color", s.ambient_color.into())?;
    set("use_kajiya_kay", flag(s.kajiya_kay).into())?;
    set("ao_enabled", flag(s.ao).into())?;
    set("ao_min", s.ao_min.into())?;
    set("specular_k", s.specular_k.into())?;
    set("specular_beta", s.specular_beta.into())?;
    set("color_mode", s.color_mode.into())?;
    set("self_shadows_enabled", flag(s.self_shadows).into())?;
    set("self_shadow_density", s.self_shadow_density.into())?;
    let on = |b: bool| if b { 1.0f32 } else { 0.0 };
    set("diffuse_on", on(s.diffuse).into())?;
    set("specular_on", on(s.specular).into())?;
    set("ambient_on", on(s.ambient).into())?;
    // The exact-geometry pass has no environment; the yarn pass sets its own after this.
    set("env_light_count", 0.into())?;
    set("env_shadow_maps", (ENV_SHADOW_UNIT as i32).into())?;
    set("ambient_table", (AMBIENT_TABLE_UNIT as i32).into())?;
    set("use_pbr", flag(s.pbr).into())?;
    set("pbr_multiple_env", s.pbr_multiple_env.into())?;
    set_fiber_uniforms(program, &s.fiber.shading())
}

/// The environment's uniforms (`shaders/render/environment.glsl`) that both the yarn pass and
/// the exact-geometry pass ([`crate::fiber_lines`]) read: the lights (radiance = irradiance / π
/// at normal incidence), their shadow views (`views`, empty without shadows; each layer's bias
/// `bias_world` world units), the SH remainder (/ π) and whether an ambient table of yarn radius
/// `ambient_yarn_radius` (yarn units) is bound. Set after [`set_shading_uniforms`], which
/// leaves `env_light_count` at 0.
pub fn set_env_uniforms(
    program: &Program,
    env: &fibra_light::LightSplit,
    views: &[LightView],
    bias_world: f32,
    shadow_resolution: u32,
    ambient_yarn_radius: Option<f32>,
) -> Result<(), GlError> {
    let set = |name: &str, v: crate::UniformValue| program.set_uniform_if_used(name, v);
    let inv_pi = 1.0 / std::f32::consts::PI;
    let n = env.lights.len().min(fibra_light::MAX_LIGHTS);
    set("env_light_count", (n.max(1) as i32).into())?;
    for i in 0..n.max(1) {
        // An environment that is all remainder still takes the environment path: one
        // black light.
        let (d, c) = env.lights.get(i).map_or((Vec3::Y, Vec3::ZERO), |l| {
            (l.direction, l.irradiance * inv_pi)
        });
        set(
            &format!("env_light_direction[{i}]"),
            d.normalize_or(Vec3::Y).into(),
        )?;
        set(&format!("env_light_color[{i}]"), c.into())?;
        if let Some(v) = views.get(i) {
            set(
                &format!("env_shadow_from_world[{i}]"),
                v.shadow_from_world().into(),
            )?;
            set(
                &format!("env_shadow_bias[{i}]"),
                (bias_world / v.depth_range).into(),
            )?;
        }
    }
    if !views.is_empty() {
        set("shadows_enabled", 1.into())?;
        set(
            "shadow_texel",
            (1.0 / shadow_resolution.clamp(64, 8192) as f32).into(),
        )?;
    }
    for (k, c) in env.remainder.coefficients.iter().enumerate() {
        set(&format!("env_sh[{k}]"), (*c * inv_pi).into())?;
    }
    set(
        "ambient_table_enabled",
        (ambient_yarn_radius.is_some() as i32).into(),
    )?;
    set(
        "ambient_yarn_radius",
        ambient_yarn_radius.unwrap_or(1.0).into(),
    )
}

/// The ambient table `t` as an RG8 3D texture, or a one-line error for a table whose size does
/// not match its texels or whose yarn radius is not positive.
pub(crate) fn ambient_texture(
    gl: &glow::Context,
    t: &AmbientImage,
) -> Result<glow::Texture, GlError> {
    let n = (t.radial * t.azimuth * t.polar) as usize;
    if n == 0 || t.rg8.len() != 2 * n || !t.yarn_radius.is_finite() || t.yarn_radius <= 0.0 {
        return Err(GlError::InvalidArgument(format!(
            "an ambient table of {}×{}×{} needs {} bytes and a positive yarn radius",
            t.radial,
            t.azimuth,
            t.polar,
            2 * n
        )));
    }
    texture_3d_rg8(gl, t.radial, t.azimuth, t.polar, t.rg8)
}

/// The fiber material's uniforms (`shaders/render/shading.glsl`, `chiang_fiber`).
pub fn set_fiber_uniforms(
    program: &Program,
    f: &fibra_model::material::FiberShading,
) -> Result<(), GlError> {
    let set = |name: &str, v: crate::UniformValue| program.set_uniform_if_used(name, v);
    set("fiber_v", f.v.into())?;
    set("fiber_s", f.s.into())?;
    set("fiber_eta", f.eta.into())?;
    set("fiber_tilt", f.tilt.into())?;
    set("fiber_sigma_a", Vec3::from_array(f.sigma_a).into())?;
    set("fiber_sigma_from_color", (f.sigma_from_color as i32).into())?;
    set("fiber_color_denominator", f.color_denominator.into())
}

/// Create and fill an RG8 3D texture (linear filtering; r and p clamped, t repeats: the
/// ambient table's azimuth is periodic).
fn texture_3d_rg8(
    gl: &glow::Context,
    w: u32,
    h: u32,
    d: u32,
    data: &[u8],
) -> Result<glow::Texture, GlError> {
    // SAFETY: object creation and upload on the current context; `data` holds w·h·d RG8 texels
    // (checked by the callers).
    unsafe {
        let t = gl.create_texture().map_err(|message| GlError::Create {
            what: "ambient table",
            message,
        })?;
        let k = glow::TEXTURE_3D;
        gl.bind_texture(k, Some(t));
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
        gl.tex_image_3d(
            k,
            0,
            glow::RG8 as i32,
            w as i32,
            h as i32,
            d as i32,
            0,
            glow::RG,
            glow::UNSIGNED_BYTE,
            Some(data),
        );
        gl.tex_parameter_i32(k, glow::TEXTURE_MIN_FILTER, glow::LINEAR as i32);
        gl.tex_parameter_i32(k, glow::TEXTURE_MAG_FILTER, glow::LINEAR as i32);
        gl.tex_parameter_i32(k, glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE as i32);
        gl.tex_parameter_i32(k, glow::TEXTURE_WRAP_T, glow::REPEAT as i32);
        gl.tex_parameter_i32(k, glow::TEXTURE_WRAP_R, glow::CLAMP_TO_EDGE as i32);
        gl.bind_texture(k, None);
        Ok(t)
    }
}

/// A new buffer object, or a one-line error.
pub(crate) fn create_buffer(gl: &glow::Context) -> Result<glow::Buffer, GlError> {
    // SAFETY: object creation on the current context.
    unsafe { gl.create_buffer() }.map_err(|message| GlError::Create {
        what: "buffer",
        message,
    })
}

/// A new vertex array object, or a one-line error.
pub(crate) fn create_vertex_array(gl: &glow::Context) -> Result<glow::VertexArray, GlError> {
    // SAFETY: object creation on the current context.
    unsafe { gl.create_vertex_array() }.map_err(|message| GlError::Create {
        what: "vertex array",
        message,
    })
}
