//! `fibra reference` (default): the path-traced reference, by Mitsuba 3.
//!
//! How it works: the full fiber geometry (every fiber, `fibra generate`'s polylines) goes into a
//! Mitsuba `linearcurve` file and scene through fibra-io's exporter, with the real-time
//! renderer's camera (eye, target, up, field of view), light and yarn colour:
//! - the directional light carries irradiance π·light_color, so that a Lambertian fiber of
//!   albedo ρ reflects ρ·light_color·cos θ, the real-time pass's diffuse term;
//! - the constant environment has radiance ambient_color, so an unoccluded Lambertian fiber
//!   reflects ρ·ambient_color, the real-time pass's ambient term before AO;
//! - with `--env`, both are replaced by an `envmap` emitter of the same `Environment`
//!   (fibra-light: rotated and scaled, written as a linear EXR beside the scene, turned by
//!   `world_from_env` for Z-up models), which the real-time pass splits into its lights;
//! - the material is Mitsuba's `hair` BSDF (Chiang et al. 2016) with the fiber material the
//!   real-time `--pbr` model reads (`RenderSettings::fiber`, fibra-model `material`: measured
//!   roughnesses and index per yarn, σ_a fitted to the yarn colour), or a `diffuse` BSDF of
//!   the yarn colour (`--bsdf diffuse`, the real-time pass's Lambert term).
//!
//! `python/fibra_reference.py` (embedded here, run with `python3 -c`) renders it with
//! `llvm_ad_rgb` when that variant works (it needs Debian's libllvm19) and `scalar_rgb`
//! otherwise, hiding the environment from camera rays and keeping alpha, and writes linear
//! RGBA floats. fibra composites them over the real-time background and encodes sRGB, as the
//! real-time pass's sRGB framebuffer does.

use crate::cmd::generate::write_fibers;
use crate::cmd::render::ViewArgs;
use anyhow::{bail, Context, Result};
use fibra_gen::GenOptions;
use fibra_gl::frame::{srgb8_from_linear, BACKGROUND};
use fibra_gl::{Camera, RenderSettings};
use fibra_io::export::mitsuba::MitsubaSink;
use fibra_io::export::{
    ExportOptions, FiberBsdf, MitsubaCamera, MitsubaEnvironment, MitsubaOptions,
};
use fibra_model::cloth::Cloth;
use std::path::Path;
use std::process::Command;

/// The renderer script (also usable on its own: `python3 python/fibra_reference.py -h`).
const SCRIPT: &str = include_str!("../../../../../python/fibra_reference.py");

/// The fiber material of the path-traced reference.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bsdf {
    /// Mitsuba's hair BSDF (Chiang et al. 2016) of the fiber material (`--fiber-*`).
    Hair,
    /// Lambertian, albedo = the yarn colour (the real-time pass's diffuse term).
    Diffuse,
}

/// Mitsuba variant.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// llvm_ad_rgb if it runs here, else scalar_rgb.
    Auto,
    LlvmAdRgb,
    ScalarRgb,
}

impl Variant {
    fn name(self) -> &'static str {
        match self {
            Variant::Auto => "auto",
            Variant::LlvmAdRgb => "llvm_ad_rgb",
            Variant::ScalarRgb => "scalar_rgb",
        }
    }
}

/// sRGB decoding (IEC 61966-2-1).
fn linear_from_srgb(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Mitsuba's field of view is along the image's smaller side; fibra's is vertical.
pub fn mitsuba_fov_deg(fov_y_deg: f32, width: u32, height: u32) -> f32 {
    if width >= height {
        fov_y_deg
    } else {
        let half = (0.5 * fov_y_deg.to_radians()).tan() * width as f32 / height as f32;
        2.0 * half.atan().to_degrees()
    }
}

/// The Mitsuba options that reproduce the real-time view and lighting.
pub fn mitsuba_options(
    camera: &Camera,
    view: &ViewArgs,
    settings: &RenderSettings,
    color_srgb: [f32; 3],
    bsdf: Bsdf,
    spp: u32,
    max_depth: u32,
) -> MitsubaOptions {
    let color = color_srgb.map(linear_from_srgb);
    let pi = std::f32::consts::PI;
    MitsubaOptions {
        camera: Some(MitsubaCamera {
            origin: camera.eye.to_array(),
            target: camera.target.to_array(),
            up: camera.up.to_array(),
        }),
        fov_deg: mitsuba_fov_deg(camera.fov_y_deg, view.width, view.height),
        width: view.width,
        height: view.height,
        spp,
        max_depth,
        light_direction: (-settings.light_direction.normalize_or_zero()).to_array(),
        light_irradiance: (settings.light_color * pi).to_array(),
        ambient_radiance: settings.ambient_color.to_array(),
        environment: None,
        bsdf: match bsdf {
            // The real-time `--pbr` model reads the same material (RenderSettings::fiber).
            Bsdf::Hair => FiberBsdf::hair(&settings.fiber, color.map(|c| c.clamp(1e-3, 1.0))),
            Bsdf::Diffuse => FiberBsdf::Diffuse { color },
        },
    }
}

/// The `envmap` of the environment image `file` (beside the scene) for a model whose up axis
/// is `up`: the real-time pass's `world_from_env` rotation as Mitsuba's `to_world`.
pub fn mitsuba_environment(file: &Path, up: u8) -> MitsubaEnvironment {
    let m = fibra_light::world_from_env(u32::from(up));
    MitsubaEnvironment {
        filename: file
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        to_world: std::array::from_fn(|r| std::array::from_fn(|c| m.col(c)[r])),
    }
}

/// Export every fiber and the scene: `scene` (`.xml`) and its curve file (`.txt`) beside it.
pub fn write_scene(cloth: &Cloth, up: u8, opts: MitsubaOptions, scene: &Path) -> Result<()> {
    let export = ExportOptions {
        up_dimension: up,
        info: format!("fibra reference, yarn {}", cloth.params.name),
        mitsuba: opts,
        ..Default::default()
    };
    let sink = MitsubaSink::create(scene, &export).map_err(crate::load::io)?;
    write_fibers(cloth, &GenOptions::default(), Box::new(sink), Some(scene))
}

/// Render `scene` with Mitsuba 3: linear RGBA, rows top first.
pub fn render_scene(scene: &Path, variant: Variant) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    let raw = scene.with_extension("rgba32f");
    let python = std::env::var("FIBRA_PYTHON").unwrap_or_else(|_| "python3".into());
    let status = Command::new(&python)
        .args(["-c", SCRIPT])
        .env("FIBRA_CALLER", "1")
        .arg(scene)
        .arg(&raw)
        .args(["--variant", variant.name()])
        .status()
        .with_context(|| format!("cannot run {python} (Mitsuba 3 needs Python 3)"))?;
    match status.code() {
        Some(0) => {}
        Some(3) => bail!(
            "Mitsuba 3 is not installed: pip install mitsuba (or --scene-only to write the scene and render it elsewhere)"
        ),
        _ => bail!("Mitsuba failed ({status}) on {}", scene.display()),
    }
    let bytes = std::fs::read(&raw).with_context(|| format!("cannot read {}", raw.display()))?;
    let _ = std::fs::remove_file(&raw);
    parse_rgba32f(&bytes).with_context(|| format!("bad Mitsuba output: {}", raw.display()))
}

/// The script's raw output: `FIBRAF32`, width and height (u32 LE), then RGBA f32 LE.
pub fn parse_rgba32f(b: &[u8]) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    if b.len() < 16 || &b[..8] != b"FIBRAF32" {
        bail!("not a FIBRAF32 image");
    }
    let word = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    let (w, h) = (word(8), word(12));
    let n = w as usize * h as usize;
    if b.len() != 16 + 16 * n {
        bail!("{} bytes is not a {w}x{h} RGBA f32 image", b.len());
    }
    let px = b[16..]
        .chunks_exact(16)
        .map(|p| {
            std::array::from_fn(|k| {
                f32::from_le_bytes([p[4 * k], p[4 * k + 1], p[4 * k + 2], p[4 * k + 3]])
            })
        })
        .collect();
    Ok((w, h, px))
}

/// Over the real-time background (linear, premultiplied-alpha "over"), then sRGB8.
pub fn tone_map(px: &[[f32; 4]]) -> Vec<u8> {
    px.iter()
        .flat_map(|p| {
            let a = p[3].clamp(0.0, 1.0);
            let c: [u8; 3] =
                std::array::from_fn(|k| srgb8_from_linear(p[k] + (1.0 - a) * BACKGROUND[k]));
            [c[0], c[1], c[2], 255]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fov_is_converted_for_portrait_images() {
        assert_eq!(mitsuba_fov_deg(30.0, 800, 600), 30.0);
        let f = mitsuba_fov_deg(30.0, 300, 600);
        let expect = 2.0 * ((15.0f32).to_radians().tan() * 0.5).atan().to_degrees();
        assert!((f - expect).abs() < 1e-4 && f < 30.0);
    }

    #[test]
    fn raw_images_parse_and_tone_map_over_the_background() {
        let mut b = b"FIBRAF32".to_vec();
        b.extend(2u32.to_le_bytes());
        b.extend(1u32.to_le_bytes());
        for v in [0.5f32, 0.5, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0] {
            b.extend(v.to_le_bytes());
        }
        let (w, h, px) = parse_rgba32f(&b).unwrap();
        assert_eq!((w, h, px.len()), (2, 1, 2));
        let rgba = tone_map(&px);
        assert_eq!(&rgba[..4], &[188, 188, 188, 255]);
        assert_eq!(&rgba[4..], &fibra_gl::frame::background_rgba8());
        assert!(parse_rgba32f(&b[..20]).is_err());
        assert!(parse_rgba32f(b"NOTRIGHT00000000").is_err());
    }

    #[test]
    fn lighting_matches_the_real_time_terms() {
        let s = RenderSettings::default();
        let cam = Camera {
            eye: glam::Vec3::Z,
            target: glam::Vec3::ZERO,
            up: glam::Vec3::Y,
            fov_y_deg: 30.0,
            near: 0.1,
            far: 10.0,
        };
        let view = crate::cmd::reference::tests::view_args(&["--width", "64", "--height", "32"]);
        let o = mitsuba_options(&cam, &view, &s, [1.0, 0.5, 0.0], Bsdf::Diffuse, 4, 2);
        let l = s.light_direction.normalize();
        assert!((glam::Vec3::from_array(o.light_direction) + l).length() < 1e-6);
        assert!((o.light_irradiance[0] - std::f32::consts::PI * s.light_color.x).abs() < 1e-6);
        assert_eq!(
            o.bsdf,
            FiberBsdf::Diffuse {
                color: [1.0, linear_from_srgb(0.5), 0.0]
            }
        );
        assert_eq!((o.width, o.height, o.fov_deg), (64, 32, 30.0));
    }

    /// The `hair` element's value of property `name` in a scene.
    fn xml_value(xml: &str, name: &str) -> String {
        let key = format!("name=\"{name}\" value=\"");
        let at = xml
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in {xml}"))
            + key.len();
        xml[at..].split('"').next().unwrap().to_string()
    }

    /// A uniform's float values as the linked yarn program holds them.
    fn uniform(program: &fibra_gl::Program, name: &str, n: usize) -> Vec<f32> {
        use glow::HasContext;
        assert!(program.has_uniform(name), "the shader does not read {name}");
        let gl = program.gl();
        let mut v = vec![0.0; n];
        // SAFETY: reads a uniform of a linked program on the current context.
        unsafe {
            let loc = gl.get_uniform_location(program.raw(), name).unwrap();
            gl.get_uniform_f32(program.raw(), &loc, &mut v);
        }
        v
    }

    #[test]
    fn path_tracer_and_real_time_read_one_fiber_material() {
        let cam = Camera {
            eye: glam::Vec3::Z,
            target: glam::Vec3::ZERO,
            up: glam::Vec3::Y,
            fov_y_deg: 30.0,
            near: 0.1,
            far: 10.0,
        };
        let ctx = fibra_headless::HeadlessContext::new().expect("EGL (Mesa llvmpipe)");
        let gl = ctx.gl_arc();
        let program = fibra_gl::yarn_renderer::yarn_program(&gl, None).unwrap();
        let overrides = [
            "--fiber-roughness",
            "0.37",
            "--fiber-azimuthal-roughness",
            "0.21",
            "--fiber-ior",
            "1.83",
            "--fiber-tilt",
            "3.5",
            "--fiber-sigma-a",
            "0.4,0.9,1.7",
        ];
        let cases: [(&str, &[&str]); 3] =
            [("cotton1", &[]), ("polyester1", &[]), ("silk1", &overrides)];
        let mut etas = Vec::new();
        for (yarn, args) in cases {
            let view = crate::cmd::reference::tests::view_args(args);
            let settings = view.settings(yarn);
            let m = settings.fiber;
            if args.is_empty() {
                assert_eq!(m, fibra_model::material::FiberMaterial::for_yarn(yarn));
            } else {
                assert_eq!(
                    (m.beta_m, m.beta_n, m.eta, m.tilt_deg),
                    (0.37, 0.21, 1.83, 3.5)
                );
                assert_eq!(m.sigma_a, Some([0.4, 0.9, 1.7]));
            }
            etas.push(m.eta);
            // The path tracer's scene.
            let color = [0.6, 0.3, 0.2];
            let o = mitsuba_options(&cam, &view, &settings, color, Bsdf::Hair, 4, 2);
            let b = fibra_io::export::Bounds {
                min: [0.0; 3],
                max: [1.0; 3],
            };
            let xml = fibra_io::export::mitsuba_scene::scene_xml(&o, "t", 1, "f.txt", &b);
            let num = |name: &str| xml_value(&xml, name).parse::<f32>().unwrap();
            assert_eq!(num("longitudinal_roughness"), m.beta_m, "{yarn}");
            assert_eq!(num("azimuthal_roughness"), m.beta_n, "{yarn}");
            assert_eq!(num("int_ior"), m.eta, "{yarn}");
            assert_eq!(num("ext_ior"), 1.0);
            assert_eq!(num("scale_tilt"), m.tilt_deg, "{yarn}");
            let unit: Vec<f32> = xml_value(&xml, "sigma_a")
                .split(',')
                .map(|t| t.trim().parse().unwrap())
                .collect();
            let want = m.sigma_a_for(color.map(linear_from_srgb));
            for k in 0..3 {
                let got = unit[k] * num("scale");
                assert!(
                    (got - want[k]).abs() <= 1e-5 * want[k].max(1.0),
                    "{yarn} σ_a {got} vs {want:?}"
                );
            }
            // The real-time pass's uniforms, from the same settings.
            program.bind();
            fibra_gl::yarn_renderer::set_shading_uniforms(&program, &settings).unwrap();
            let sh = m.shading();
            assert_eq!(uniform(&program, "fiber_v", 1), [sh.v], "{yarn}");
            assert_eq!(uniform(&program, "fiber_s", 1), [sh.s], "{yarn}");
            assert_eq!(uniform(&program, "fiber_eta", 1), [m.eta], "{yarn}");
            assert_eq!(
                uniform(&program, "fiber_tilt", 1),
                [m.tilt_deg.to_radians()]
            );
            assert_eq!(uniform(&program, "fiber_sigma_a", 3), sh.sigma_a.to_vec());
            assert_eq!(
                uniform(&program, "fiber_color_denominator", 1),
                [fibra_model::material::color_fit_denominator(m.beta_n)]
            );
        }
        // Measured defaults differ per yarn (the index of refraction at least).
        assert!(etas[0] != etas[1] && etas[1] != etas[2], "{etas:?}");
    }
}
