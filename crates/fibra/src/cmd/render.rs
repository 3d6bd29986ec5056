//! `fibra render [MODEL] -o out.png`: the real-time renderer, headless, to a PNG (or the linear
//! radiance to an `.exr`, see [`crate::hdr_out`]).

use crate::animate::{self, AnimArgs};
use crate::camera_path::{CameraArgs, CameraMotion};
use crate::cmd::sample::sample_file;
use crate::cmd::sequence::{self, parse_frame_range, ClothFrames, StillCloth};
use crate::hdr_out::{self, HdrArgs};
use crate::load::{self, ClothArgs};
use crate::video::{frame_pattern, OutputKind};
use anyhow::{bail, Context, Result};
use fibra_gen::core_texture::{cached_core_texture, CoreTextureOptions};
use fibra_gl::frame::{bind_and_clear, new_target_as, FrameSize};
use fibra_gl::yarn_block::max_real_fibers_per_ply;
use fibra_gl::yarn_renderer::{yarn_programs, YarnFeatures};
use fibra_gl::{Camera, ColorFormat, CoreImages, Framing, GlError, OffscreenTarget};
use fibra_gl::{PassTimes, Queries, RenderSettings, YarnRenderer};
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::material::FiberMaterial;
use fibra_model::samples::SampleKind;
use glam::Vec3;
use glow::HasContext;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The yarn-level model (.bcc or text curves), or a garment mesh to knit (.obj, .gltf,
    /// .glb, builtin:plane|cylinder|sphere|torus); default: the built-in knit sample. A
    /// sequence of frames: a folder, a quoted glob ('anim/frame_*.bcc') or a printf pattern
    /// (anim/frame_%04d.bcc); OBJ frames drive a knit of the first.
    pub model: Option<PathBuf>,
    /// The PNG to write, or an `.exr` of the linear radiance; for a sequence a PNG pattern
    /// (`out/%04d.png`), a `.gif` or an `.mp4`.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub hdr: HdrArgs,
    #[command(flatten)]
    pub cloth: ClothArgs,
    #[command(flatten)]
    pub view: ViewArgs,
    /// Print patches drawn, fiber segments generated and GPU time (a sequence: each frame's
    /// times).
    #[arg(long)]
    pub stats: bool,
    /// A still: render this many frames and report the mean time (benchmarks). An
    /// animation: its number of frames.
    #[arg(long)]
    pub frames: Option<u32>,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub anim: AnimArgs,
    /// Frames per second of a GIF or MP4 (and the time step of --camera-path).
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
    /// Render only frames A to B-1 of the sequence (`A..B`, `A..` to the end), numbered as in
    /// the whole sequence, so that parts of a long job can run apart.
    #[arg(long, value_name = "A..B")]
    pub frame_range: Option<String>,
}

/// Image, camera and component options (shared with `fibra view` later).
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Multisampling samples per pixel asked for (the driver may grant another count:
    /// `--stats` prints it).
    #[arg(long, default_value_t = 8)]
    pub msaa: u32,
    /// Camera azimuth about the up axis, degrees.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub azimuth: f32,
    /// Camera elevation, degrees.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub elevation: f32,
    /// Camera distance from the target (default: frame the model).
    #[arg(long)]
    pub distance: Option<f32>,
    /// Zoom factor on the framed distance (< 1 is closer).
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f32,
    /// Look-at point `x,y,z` (default: the model's center).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Vertical field of view, degrees.
    #[arg(long, default_value_t = 30.0)]
    pub fov: f32,
    /// Direction toward the light `x,y,z` (view space-independent, world axes).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light: Option<Vec3>,
    #[arg(long)]
    pub no_core: bool,
    #[arg(long)]
    pub no_regular: bool,
    #[arg(long)]
    pub no_loop: bool,
    #[arg(long)]
    pub no_hair: bool,
    #[arg(long)]
    pub no_ao: bool,
    #[arg(long)]
    pub no_lod: bool,
    #[arg(long)]
    pub no_cull: bool,
    /// Kajiya-Kay shading instead of the cylinder specular.
    #[arg(long)]
    pub kajiya_kay: bool,
    /// Shadows from other yarns (a shadow map of the light).
    #[arg(long)]
    pub shadows: bool,
    /// Self-shadowing inside each ply.
    #[arg(long)]
    pub self_shadows: bool,
    /// The physically based fiber model (Marschner et al. 2003) instead of the cylinder specular.
    #[arg(long)]
    pub pbr: bool,
    /// No halo of flyaways past the cores and whole-yarn ribbons that stand for sub-pixel
    /// fibers: faster (no halo pass is built or drawn), but distant cloth covers 2-4 % fewer
    /// pixels than its fibers.
    #[arg(long)]
    pub no_halo: bool,
    /// Leave the flyaways of the fibers the GPU's isoline cap leaves to the core (cotton1
    /// draws 20 of its 75 fibers per ply) out at full detail: the core's texture then stands
    /// for those fibers without their loops and hairs (close up, rayon3 covers 10 % fewer
    /// pixels than its fibers).
    #[arg(long)]
    pub no_capped_flyaways: bool,
    /// End the cores and whole-yarn ribbons flat at a yarn's free end, at their center line's
    /// depth: the fibers' end, seen at an angle, reaches further (a straight yarn at a
    /// distance is then about a pixel short at each end).
    #[arg(long)]
    pub no_end_caps: bool,
    /// Blend each fiber segment's tangent linearly between its two ends, as before issue 8's
    /// sixteenth pass (the default bulges it by the ends' rates of turning, as the tangent turns:
    /// the linear blend cuts across the fibers' helices and brightens the specular).
    #[arg(long)]
    pub linear_tangents: bool,
    /// With `--stats`: wait for each pass and print its wall time (main, halo ribbons, halo
    /// strips; the mean of the frames after the first): the passes' shares of the
    /// same frames, whatever else loads the machine.
    #[arg(long)]
    pub pass_times: bool,
    /// With `--frames N` (7 or more) and `--stats`: draw every second frame with this switch
    /// (no-halo: without the halo pass; no-patch-lists: each pass over every patch;
    /// no-segment-bend: segments by screen length alone; no-capped-flyaways: without the
    /// capped fibers' flyaways; no-end-caps: ribbons ending flat) and print how much longer the other
    /// frames take than their neighbours with it (median and mean of the ratios): a
    /// comparison inside one process, whatever else loads the machine.
    #[arg(long, value_enum)]
    pub alternate: Option<Alternate>,
    /// Colour fibers by type (core, regular, loop, hair), by ply or by level of detail.
    #[arg(long, value_enum, default_value = "yarn")]
    pub color_by: ColorBy,
    /// A file of per-curve colours: one `r g b` line (0..1, sRGB) per curve, cycled.
    #[arg(long)]
    pub colors: Option<PathBuf>,
    /// ω_LoD: the screen width (pixels) below which fibers drop out (seed §15).
    #[arg(long, default_value_t = 1.0)]
    pub lod_px: f32,
    /// A yarn narrower than this many pixels is drawn as one ribbon (0: never).
    #[arg(long, default_value_t = 2.5)]
    pub yarn_lod_px: f32,
    /// Target screen length of one fiber segment, pixels (the tessellation's segment count).
    #[arg(long, default_value_t = 3.0)]
    pub segment_px: f32,
    /// The most the yarn may turn within one segment, degrees: a bending patch gets at least
    /// one segment per this much of its turn (0: segments by screen length alone).
    #[arg(
        long,
        default_value_t = 30.0,
        value_name = "DEG",
        allow_negative_numbers = true
    )]
    pub segment_bend: f32,
    /// Fiber material (`--pbr` and the path tracer): longitudinal roughness β_m in [0.01, 1]
    /// (default: the yarn's measured value, fibra-model `material`).
    #[arg(long, value_name = "BETA_M")]
    pub fiber_roughness: Option<f32>,
    /// Fiber material: azimuthal roughness β_n in [0.01, 1] (default: measured).
    #[arg(long, value_name = "BETA_N")]
    pub fiber_azimuthal_roughness: Option<f32>,
    /// Fiber material: index of refraction in (1, 3] (default: the fiber's measured index).
    #[arg(long, value_name = "ETA")]
    pub fiber_ior: Option<f32>,
    /// Fiber material: cuticle scale tilt, degrees within ±10 (default 0: textile fibers).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub fiber_tilt: Option<f32>,
    /// Fiber material: absorption σ_a per fiber radius `r,g,b`, or `measured` (from the
    /// measured transmission colour); default: fitted to each yarn's colour.
    #[arg(long, value_name = "R,G,B|measured")]
    pub fiber_sigma_a: Option<String>,
    /// Environment lighting (--env and its options).
    #[command(flatten)]
    pub light_env: crate::env_args::EnvArgs,
    /// Leave the lights' diffuse term out (to look at the light components one by one).
    #[arg(long)]
    pub no_diffuse: bool,
    /// Leave the lights' specular term out.
    #[arg(long)]
    pub no_specular: bool,
    /// Leave the ambient term out (the constant ambient, or the environment's remainder).
    #[arg(long)]
    pub no_ambient: bool,
}

/// What every second frame goes without (`--alternate no-halo`, …).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alternate {
    #[value(name = "no-halo")]
    Halo,
    #[value(name = "no-patch-lists")]
    PatchLists,
    #[value(name = "no-segment-bend")]
    SegmentBend,
    #[value(name = "no-capped-flyaways")]
    CappedFlyaways,
    #[value(name = "no-end-caps")]
    EndCaps,
    #[value(name = "linear-tangents")]
    CurvedTangents,
}

impl Alternate {
    fn apply(self, s: &mut RenderSettings) {
        match self {
            Alternate::Halo => s.halo_pass = false,
            Alternate::PatchLists => s.patch_lists = false,
            Alternate::SegmentBend => s.segment_bend_deg = 0.0,
            Alternate::CappedFlyaways => s.capped_flyaways = false,
            Alternate::EndCaps => s.end_caps = false,
            Alternate::CurvedTangents => s.curved_tangents = false,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Alternate::Halo => "no halo",
            Alternate::PatchLists => "no patch lists",
            Alternate::SegmentBend => "no bend segments",
            Alternate::CappedFlyaways => "no capped flyaways",
            Alternate::EndCaps => "no end caps",
            Alternate::CurvedTangents => "linear tangents",
        }
    }
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum ColorBy {
    Yarn,
    Type,
    Ply,
    /// Level of detail: red = cores only, green = every real fiber, blue = whole-yarn ribbons.
    Lod,
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>().map_err(|e| format!("{t:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(*x, *y, *z)),
        _ => Err(format!("expected x,y,z, got {s:?}")),
    }
}

/// fibra's default yarn palette (sRGB): warm wool tones.
pub const PALETTE: [[f32; 3]; 6] = [
    [0.78, 0.33, 0.18],
    [0.86, 0.62, 0.30],
    [0.55, 0.18, 0.20],
    [0.90, 0.80, 0.62],
    [0.32, 0.42, 0.58],
    [0.70, 0.50, 0.35],
];

/// Per-curve colours from a file: one `r g b` line (0..1, sRGB) per curve, `#` comments.
pub fn read_colors(path: &std::path::Path) -> Result<Vec<[f32; 3]>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read colours: {}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let v: Vec<f32> = line
            .split_whitespace()
            .filter_map(|t| t.parse().ok())
            .collect();
        if v.len() != 3 || v.iter().any(|c| !(0.0..=1.0).contains(c)) {
            bail!(
                "line {}: expected three numbers in 0..1: {}",
                i + 1,
                path.display()
            );
        }
        out.push([v[0], v[1], v[2]]);
    }
    if out.is_empty() {
        bail!("no colours in {}", path.display());
    }
    Ok(out)
}

impl ViewArgs {
    /// The camera for `cloth` (model up axis `up`): the one camera `render`, `view` and
    /// `reference` all use.
    pub fn camera(&self, up: u8, cloth: &Cloth) -> Camera {
        let (lo, hi) = fibra_gl::frame::cloth_bounds(cloth);
        let framing = Framing {
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
            distance: self.distance,
            target: self.target,
            fov_y_deg: self.fov,
            zoom: self.zoom,
            aspect: self.width as f32 / self.height as f32,
        };
        Camera::frame(lo, hi, up, &framing)
    }

    /// The per-curve colours: the `--colors` file, else the model's own, else the palette.
    pub fn colors_or(&self, model: ModelColors) -> Result<Vec<[f32; 3]>> {
        match (&self.colors, model) {
            (Some(p), _) => read_colors(p),
            (None, Some(c)) if !c.is_empty() => Ok(c),
            _ => Ok(PALETTE.to_vec()),
        }
    }

    /// The fiber material of `yarn` (a preset name) with the `--fiber-*` overrides.
    pub fn fiber_material(&self, yarn: &str) -> Result<FiberMaterial> {
        let mut m = FiberMaterial::for_yarn(yarn);
        if let Some(b) = self.fiber_roughness {
            m.beta_m = b;
        }
        if let Some(b) = self.fiber_azimuthal_roughness {
            m.beta_n = b;
        }
        if let Some(e) = self.fiber_ior {
            m.eta = e;
        }
        if let Some(t) = self.fiber_tilt {
            m.tilt_deg = t;
        }
        match self.fiber_sigma_a.as_deref().map(str::trim) {
            None => {}
            Some("measured") => {
                let row = fibra_model::material::measured_for(yarn);
                m.sigma_a = Some(FiberMaterial::measured_sigma_a(row));
            }
            Some(t) => {
                let v = parse_vec3(t)
                    .map_err(|e| anyhow::anyhow!("--fiber-sigma-a takes r,g,b or measured: {e}"))?;
                m.sigma_a = Some(v.to_array());
            }
        }
        m.validate()
            .map_err(|e| anyhow::anyhow!("--fiber-*: {e}"))?;
        Ok(m)
    }

    /// The render settings for a cloth of yarn `yarn` (its fiber material's defaults).
    pub fn settings(&self, yarn: &str) -> RenderSettings {
        let mut s = RenderSettings {
            show_core: !self.no_core,
            show_regular: !self.no_regular,
            show_loop: !self.no_loop,
            show_hair: !self.no_hair,
            ao: !self.no_ao,
            lod: !self.no_lod,
            cull: !self.no_cull,
            kajiya_kay: self.kajiya_kay,
            shadows: self.shadows,
            self_shadows: self.self_shadows,
            pbr: self.pbr,
            diffuse: !self.no_diffuse,
            specular: !self.no_specular,
            ambient: !self.no_ambient,
            time_passes: self.pass_times,
            capped_flyaways: !self.no_capped_flyaways,
            end_caps: !self.no_end_caps,
            curved_tangents: !self.linear_tangents,
            lod_width_px: self.lod_px,
            yarn_lod_px: self.yarn_lod_px,
            segment_px: self.segment_px,
            segment_bend_deg: self.segment_bend,
            color_mode: match self.color_by {
                ColorBy::Yarn => 0,
                ColorBy::Type => 1,
                ColorBy::Ply => 2,
                ColorBy::Lod => 3,
            },
            ..Default::default()
        };
        if let Some(l) = self.light {
            s.light_direction = l.normalize_or_zero();
        }
        // Checked by `validate`; a bad value there is refused before any render.
        if let Ok(m) = self.fiber_material(yarn) {
            s.fiber = m;
        }

        s
    }

    /// What the yarn program for `settings` (made from these options) is built with: what
    /// they use, and the halo unless `--no-halo`.
    pub fn features(&self, settings: &RenderSettings) -> YarnFeatures {
        YarnFeatures {
            halo: !self.no_halo,
            ..YarnFeatures::of_settings(settings)
        }
    }

    pub fn validate(&self) -> Result<()> {
        if !(16..=8192).contains(&self.width) || !(16..=8192).contains(&self.height) {
            bail!(
                "--width and --height must be 16..=8192, got {}x{}",
                self.width,
                self.height
            );
        }
        if !(self.fov > 1.0 && self.fov < 170.0) {
            bail!("--fov must be between 1 and 170 degrees, got {}", self.fov);
        }
        if !(self.zoom.is_finite() && self.zoom > 0.0)
            || self.distance.is_some_and(|d| !(d.is_finite() && d > 0.0))
        {
            bail!("--zoom and --distance must be positive numbers");
        }
        if !(self.segment_px.is_finite() && self.segment_px >= 0.5) {
            bail!(
                "--segment-px must be a number >= 0.5, got {}",
                self.segment_px
            );
        }
        if !(self.segment_bend >= 0.0 && self.segment_bend <= 180.0) {
            bail!(
                "--segment-bend must be between 0 (off) and 180 degrees, got {}",
                self.segment_bend
            );
        }
        if !(self.lod_px.is_finite() && self.lod_px > 0.0) {
            bail!("--lod-px must be a positive number, got {}", self.lod_px);
        }
        self.fiber_material("cotton1")?;
        self.light_env.validate()?;
        Ok(())
    }
}

/// A model with its cloth: from a file, or the built-in knit sample.
/// Per-curve colours a model carries (a knit with `--knit-colors`).
pub type ModelColors = Option<Vec<[f32; 3]>>;

/// Also the model's own per-curve colours, if it has them.
pub fn cloth_of(
    model: Option<&std::path::Path>,
    args: &ClothArgs,
) -> Result<(u8, Cloth, ModelColors)> {
    match model {
        Some(p) => {
            let l = load::cloth(p, args)?;
            Ok((l.model.up_dimension, l.cloth, l.colors))
        }
        None => {
            let file = sample_file(SampleKind::Knit, None, None);
            let params = load::yarn(&args.yarn)?;
            let opts = ClothOptions {
                seed: args.yarn.seed,
                yarn_radius: args.yarn_radius,
                parameterization: args.parameterization_for(file.curve_type),
            };
            Ok((
                file.up_dimension,
                Cloth::new(&load::raw_curves(&file), params, &opts)?,
                None,
            ))
        }
    }
}

/// The fiber-level ambient table of `cloth`'s yarn type (computed once per type and seed,
/// cached), handed to `upload` (the yarn pass's or the exact pass's `set_ambient_table`).
pub fn with_ambient_image(
    cloth: &Cloth,
    upload: impl FnOnce(fibra_gl::yarn_renderer::AmbientImage) -> Result<(), GlError>,
) -> Result<()> {
    let t = fibra_gen::cached_ambient_table(
        &cloth.params,
        cloth.seed,
        &cloth.table,
        &fibra_gen::AmbientTableOptions::default(),
    );
    let rg8 = t.rg8();
    upload(fibra_gl::yarn_renderer::AmbientImage {
        radial: t.radial_bins,
        azimuth: t.azimuth_bins,
        polar: t.polar_bins,
        yarn_radius: t.yarn_radius,
        rg8: &rg8,
    })?;
    Ok(())
}

/// The fiber-level ambient table of `cloth`'s yarn type, uploaded to `renderer`.
pub fn upload_ambient_table(renderer: &mut YarnRenderer, cloth: &Cloth) -> Result<()> {
    with_ambient_image(cloth, |img| renderer.set_ambient_table(img))
}

/// What a render measured.
pub struct FrameStats {
    pub patches: u32,
    /// Patches that survive frustum culling.
    pub patches_drawn: u32,
    pub primitives: u64,
    /// Triangles of the halo's strips past cores drawn.
    pub halo_strip_triangles: u64,
    /// With `--pass-times`: each pass's wall time, the mean of the frames after the first.
    pub pass_times: Option<PassTimes>,
    /// With `--alternate`: each frame's wall time, and whether it had the switch on.
    pub frame_times: Vec<(f64, bool)>,
    pub gpu_ns: u64,
    /// Wall time of the first frame (includes shader compilation on llvmpipe).
    pub first_frame_s: f64,
    /// Mean wall time of the later frames (the first if only one).
    pub frame_s: f64,
    pub gpu_bytes: usize,
    /// Samples per pixel the driver granted for `--msaa` (GL_SAMPLES of the target: llvmpipe
    /// grants one count whatever is asked).
    pub samples: u32,
    /// GL_RENDERER.
    pub renderer: String,
}

/// Render `cloth` headless: RGBA8 rows top first, and the stats of the last frame.
pub fn render_rgba(
    up: u8,
    cloth: &Cloth,
    view: &ViewArgs,
    colors: &[[f32; 3]],
    frames: u32,
) -> Result<(Vec<u8>, FrameStats)> {
    let read = |t: &OffscreenTarget| t.read_rgba8();
    render_with(
        up,
        cloth,
        view,
        colors,
        frames,
        ColorFormat::Srgb8Alpha8,
        read,
    )
}

/// Like [`render_rgba`] into a target of `format`, read back by `read` (floats for HDR).
pub fn render_with<T>(
    up: u8,
    cloth: &Cloth,
    view: &ViewArgs,
    colors: &[[f32; 3]],
    frames: u32,
    format: ColorFormat,
    read: impl FnOnce(&OffscreenTarget) -> Result<T, GlError>,
) -> Result<(T, FrameStats)> {
    view.validate()?;
    let ctx = fibra_headless::HeadlessContext::new()?;
    let gl = ctx.gl_arc();
    let real = max_real_fibers_per_ply(cloth.params.ply_count, cloth.params.fibers_per_ply);
    let core = cached_core_texture(
        &cloth.params,
        cloth.seed,
        &cloth.table,
        &CoreTextureOptions {
            first_inner: real,
            ..Default::default()
        },
    );
    let core_img = CoreImages {
        width: core.width,
        height: core.height,
        normal_depth_coverage: &core.normal_depth_coverage,
        direction_radial: &core.direction_radial,
    };
    let settings = RenderSettings {
        environment: view.light_env.split(up)?,
        ..view.settings(&cloth.params.name)
    };
    let mut renderer = YarnRenderer::new(
        &gl,
        cloth,
        core_img,
        colors,
        yarn_programs(&gl, view.features(&settings))?,
    )?;
    if settings.environment.is_some() {
        upload_ambient_table(&mut renderer, cloth)?;
    }
    let camera = view.camera(up, cloth);
    let target = new_target_as(
        &gl,
        FrameSize {
            width: view.width,
            height: view.height,
            msaa: view.msaa,
        },
        format,
    )?;
    let mut queries = Queries::new(&gl)?;
    let mut last = None;
    let mut times = Vec::new();
    let mut passes = Vec::new();
    let mut switched = settings.clone();
    if let Some(alt) = view.alternate {
        alt.apply(&mut switched);
    }
    for i in 0..frames.max(1) {
        let start = Instant::now();
        bind_and_clear(&target);
        // With --alternate, odd frames have the switch on.
        let s = match view.alternate.is_some() && i % 2 == 1 {
            true => &switched,
            false => &settings,
        };
        let r = renderer.draw_measured(&camera, view.width, view.height, s, &mut queries)?;
        // SAFETY: waits for the frame on the current context, so the wall time is the frame's.
        unsafe { gl.finish() };
        times.push(start.elapsed().as_secs_f64());
        passes.extend(renderer.last_pass_times());
        last = Some(r);
    }
    if view.alternate.is_some() && frames.max(1).is_multiple_of(2) {
        // The picture is a default frame's, not the switched last one's (not timed).
        bind_and_clear(&target);
        renderer.draw(&camera, view.width, view.height, &settings)?;
    }
    target.resolve();
    let rgba = read(&target)?;
    let r = last.context("no frame rendered")?;
    // The first frame includes llvmpipe's shader compilation; later frames are the steady state.
    let steady = if times.len() > 1 {
        &times[1..]
    } else {
        &times[..]
    };
    let stats = FrameStats {
        patches: renderer.patch_count(),
        patches_drawn: if settings.cull {
            renderer.patches_in_view(&camera, view.width, view.height)
        } else {
            renderer.patch_count()
        },
        primitives: r.primitives_generated,
        halo_strip_triangles: r.halo_strip_triangles,
        frame_times: match view.alternate {
            Some(_) => times
                .iter()
                .enumerate()
                .map(|(i, &t)| (t, i % 2 == 1))
                .collect(),
            None => Vec::new(),
        },
        pass_times: mean_pass_times(if passes.len() > 1 {
            &passes[1..]
        } else {
            &passes
        }),
        gpu_ns: r.elapsed_ns,
        first_frame_s: times[0],
        frame_s: steady.iter().sum::<f64>() / steady.len() as f64,
        gpu_bytes: renderer.gpu_bytes(),
        samples: target.samples(),
        renderer: ctx.renderer_info().renderer,
    };
    Ok((rgba, stats))
}

/// With `--alternate`: each frame without the switch (from the fifth on: the first ones hold
/// shader compilation) against the mean of the two with it beside it, as (median, mean) of
/// `(its time / theirs) − 1`, and the number of such frames.
fn alternate_ratios(frames: &[(f64, bool)]) -> Option<(f64, f64, usize)> {
    let mut r: Vec<f64> = (4..frames.len().saturating_sub(1))
        .filter(|&i| !frames[i].1)
        .map(|i| frames[i].0 / (0.5 * (frames[i - 1].0 + frames[i + 1].0)) - 1.0)
        .collect();
    if r.is_empty() {
        return None;
    }
    r.sort_by(f64::total_cmp);
    let n = r.len();
    let median = if n % 2 == 1 {
        r[n / 2]
    } else {
        0.5 * (r[n / 2 - 1] + r[n / 2])
    };
    Some((median, r.iter().sum::<f64>() / n as f64, n))
}

/// The mean of each pass's times (None: none timed).
fn mean_pass_times(p: &[PassTimes]) -> Option<PassTimes> {
    let n = p.len() as f64;
    let mean = |f: fn(&PassTimes) -> f64| p.iter().map(f).sum::<f64>() / n;
    (!p.is_empty()).then(|| PassTimes {
        main_s: mean(|t| t.main_s),
        halo_ribbons_s: mean(|t| t.halo_ribbons_s),
        halo_strips_s: mean(|t| t.halo_strips_s),
    })
}

pub fn run(a: Args) -> Result<()> {
    a.view.validate()?;
    a.hdr.validate(&a.output)?;
    // `out/%04d.exr` is an EXR sequence (linear frames); any other `.exr` is a still.
    let exr_sequence = hdr_out::is_exr(&a.output) && frame_pattern(&a.output).is_some();
    let exr = hdr_out::is_exr(&a.output) && !exr_sequence;
    let kind = match exr {
        true => OutputKind::Png,
        false => OutputKind::of(&a.output)?,
    };
    let still_only = |what: &str| -> Result<()> {
        if !exr_sequence && (exr || !a.hdr.is_default()) {
            bail!("EXR output, --tonemap and --exposure are for a still image, not {what}");
        }
        if a.view.alternate.is_some() {
            bail!("--alternate compares the frames of a still, not {what}");
        }
        Ok(())
    };
    let motion = a.camera.motion()?;
    let range = a
        .frame_range
        .as_deref()
        .map(parse_frame_range)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--frame-range: {e}"))?;
    let anim_frames = a.frames.map(u64::from).or(motion.frames(a.fps));
    let camera_moves = motion != CameraMotion::Fixed;
    // A sequence of an animation, or of a still model seen by a moving camera.
    let sequence = |up, first: &Cloth, cloth: &mut dyn ClothFrames, colors: &[[f32; 3]]| {
        sequence::render(
            sequence::Sequence {
                up,
                first,
                cloth,
                camera: motion,
                view: &a.view,
                colors,
                fps: a.fps,
                range,
                stats: a.stats,
                exposure_ev: a.hdr.exposure,
            },
            &a.output,
        )
    };
    if let Some(mut m) = animate::motion(a.model.as_deref(), &a.cloth, &a.anim, anim_frames)? {
        still_only("an animation")?;
        let colors = a.view.colors_or(m.colors.take())?;
        return sequence(m.up, &m.first, m.frames.as_mut(), &colors);
    }
    if camera_moves || kind != OutputKind::Png || a.frame_range.is_some() {
        still_only("a sequence")?;
        let (up, cloth, own) = cloth_of(a.model.as_deref(), &a.cloth)?;
        let colors = a.view.colors_or(own)?;
        return sequence(up, &cloth, &mut StillCloth, &colors);
    }
    let frames = a.frames.unwrap_or(1);
    if let Some(alt) = a.view.alternate {
        if !a.stats || frames < 7 {
            bail!("--alternate compares frames: it needs --stats and --frames 7 or more");
        }
        if alt == Alternate::Halo && (a.view.no_halo || a.view.no_lod) {
            bail!("--alternate no-halo needs the halo (not --no-halo or --no-lod)");
        }
    }
    // An EXR holds 16 bytes a pixel before its (lossless) compression.
    let bytes = match exr {
        true => u64::from(a.view.width) * u64::from(a.view.height) * 16 + 64 * 1024,
        false => kind.estimate_bytes(a.view.width, a.view.height, 1),
    };
    crate::disk::check_fits(&a.output, bytes, if exr { "one EXR" } else { "one PNG" })?;
    let (up, cloth, own) = cloth_of(a.model.as_deref(), &a.cloth)?;
    let colors = a.view.colors_or(own)?;
    let (w, h) = (a.view.width, a.view.height);
    let st = if a.hdr.wants_float(&a.output) {
        let read = |t: &OffscreenTarget| t.read_rgba32f();
        let f32s = ColorFormat::Rgba32F;
        let (linear, st) = render_with(up, &cloth, &a.view, &colors, frames, f32s, read)?;
        hdr_out::write_still(&a.output, w, h, &linear, &a.hdr)?;
        st
    } else {
        let (rgba, st) = render_rgba(up, &cloth, &a.view, &colors, frames)?;
        fibra_gl::write_png(&a.output, w, h, &rgba)?;
        st
    };
    if a.stats {
        eprintln!(
            "patches {} of {} drawn | fiber segments generated {} ({} ribbon triangles, GL_PRIMITIVES_GENERATED) | halo strips {} triangles | GPU time {:.1} ms | frame {:.1} ms wall ({} frames, first {:.1} ms) | GPU memory {:.2} MB | MSAA {} samples ({} asked) | {}",
            st.patches_drawn,
            st.patches,
            st.primitives / 2,
            st.primitives,
            st.halo_strip_triangles,
            st.gpu_ns as f64 / 1e6,
            st.frame_s * 1e3,
            frames.max(1),
            st.first_frame_s * 1e3,
            st.gpu_bytes as f64 / 1e6,
            st.samples,
            a.view.msaa,
            st.renderer
        );
        if let (Some(alt), Some((median, mean, n))) =
            (a.view.alternate, alternate_ratios(&st.frame_times))
        {
            eprintln!(
                "default frames against the two beside them with {}: median {:+.1} %, mean {:+.1} % ({n} frames)",
                alt.label(),
                median * 100.0,
                mean * 100.0
            );
        }
        if let Some(p) = st.pass_times {
            eprintln!(
                "passes, each waited for: main {:.1} ms | halo ribbons {:.1} ms | halo strips {:.1} ms",
                p.main_s * 1e3,
                p.halo_ribbons_s * 1e3,
                p.halo_strips_s * 1e3
            );
        }
    }
    eprintln!(
        "wrote {} ({}x{})",
        a.output.display(),
        a.view.width,
        a.view.height
    );
    Ok(())
}
