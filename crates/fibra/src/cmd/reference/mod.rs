//! `fibra reference [MODEL] -o ref.png`: what the real-time picture stands for.
//!
//! How it works: with `--exact`, every fiber of the full CPU-generated model is rasterized as
//! real geometry with the real-time pass's own ribbons and shading ([`exact`]): what remains
//! between it and `fibra render` is what the real-time approximations cost (core texture,
//! LOD, fiber cap). By default the same fibers are path traced by Mitsuba 3 ([`path`]):
//! what remains is the shading model, shadows and multiple scattering. Both take
//! `fibra render`'s options and build the same [`Camera`] ([`camera_of`]), so the three
//! images line up pixel for pixel and `fibra compare` can measure them.

pub mod exact;
pub mod lines;
pub mod path;

use crate::cmd::render::{cloth_of, ViewArgs};
use crate::hdr_out::{self, HdrArgs};
use crate::load::ClothArgs;
use anyhow::{bail, Context, Result};
use fibra_gl::{Camera, ColorFormat, OffscreenTarget};
use fibra_model::cloth::Cloth;
use path::{Bsdf, Variant};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The yarn-level model (.bcc or text curves); default: the built-in knit sample.
    pub model: Option<PathBuf>,
    /// The PNG to write (with `--exact` also an `.exr` of the linear radiance).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Tone curve and exposure (with `--exact` only).
    #[command(flatten)]
    pub hdr: HdrArgs,
    #[command(flatten)]
    pub cloth: ClothArgs,
    #[command(flatten)]
    pub view: ViewArgs,
    /// Rasterize every fiber as real geometry with the real-time shading (no Mitsuba).
    #[arg(long)]
    pub exact: bool,
    /// Write the Mitsuba scene (OUTPUT with .xml, curves in .txt beside it) and stop.
    #[arg(long, conflicts_with = "exact")]
    pub scene_only: bool,
    /// Keep the Mitsuba scene beside the output after rendering.
    #[arg(long)]
    pub keep_scene: bool,
    /// Path-traced samples per pixel.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Longest light path in bounces (2: direct light only, no multiple scattering).
    #[arg(long, default_value_t = 16)]
    pub max_depth: u32,
    /// The fibers' material in the path tracer.
    #[arg(long, value_enum, default_value = "hair")]
    pub bsdf: Bsdf,
    /// Mitsuba variant.
    #[arg(long, value_enum, default_value = "auto")]
    pub variant: Variant,
}

/// The camera of `fibra render` for this cloth and these options.
pub fn camera_of(up: u8, cloth: &Cloth, view: &ViewArgs) -> Camera {
    view.camera(up, cloth)
}

fn check_output(a: &Args) -> Result<()> {
    a.view.validate()?;
    a.hdr.validate(&a.output)?;
    if a.hdr.wants_float(&a.output) && !a.exact {
        bail!("EXR output, --tonemap and --exposure need --exact (the path tracer writes a PNG)");
    }
    let png = hdr_out::is_exr(&a.output)
        || a.output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png && !a.scene_only {
        bail!("the output must be a .png file: {}", a.output.display());
    }
    if a.spp == 0 || a.max_depth == 0 {
        bail!("--spp and --max-depth must be at least 1");
    }
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    check_output(&a)?;
    let (up, cloth, own) = cloth_of(a.model.as_deref(), &a.cloth)?;
    let colors = a.view.colors_or(own)?;
    let camera = camera_of(up, &cloth, &a.view);
    let start = Instant::now();
    if a.exact {
        let (w, h) = (a.view.width, a.view.height);
        let st = if a.hdr.wants_float(&a.output) {
            let read = |t: &OffscreenTarget| t.read_rgba32f();
            let f32s = ColorFormat::Rgba32F;
            let (linear, st) =
                exact::render_exact_as(&cloth, &camera, up, &a.view, &colors, f32s, read)?;
            hdr_out::write_still(&a.output, w, h, &linear, &a.hdr)?;
            st
        } else {
            let (rgba, st) = exact::render_exact(&cloth, &camera, up, &a.view, &colors)?;
            fibra_gl::write_png(&a.output, w, h, &rgba)?;
            st
        };
        eprintln!(
            "wrote {} (exact reference: {} polylines, {} fiber segments, {:.2} s)",
            a.output.display(),
            st.polylines,
            st.segments,
            start.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    path_traced(&a, up, &cloth, &camera, &colors, start)
}

fn path_traced(
    a: &Args,
    up: u8,
    cloth: &Cloth,
    camera: &Camera,
    colors: &[[f32; 3]],
    start: Instant,
) -> Result<()> {
    if cloth.curves.len() > 1 && colors.len() > 1 {
        eprintln!(
            "warning: the path-traced reference gives every yarn the first colour (one material); pass --colors with one colour to compare like with like"
        );
    }
    let settings = a.view.settings(&cloth.params.name);
    let mut opts = path::mitsuba_options(
        camera,
        &a.view,
        &settings,
        colors[0],
        a.bsdf,
        a.spp,
        a.max_depth,
    );
    let scene: PathBuf = match a.scene_only || a.keep_scene {
        true => a.output.with_extension("xml"),
        false => temp_scene(&a.output),
    };
    // `--env`: the same environment (rotated and scaled as the real-time pass sees it) as the
    // scene's only light, an `envmap` of a linear EXR beside the scene.
    let env_file = match a.view.light_env.environment()? {
        Some(env) => {
            let file = scene.with_extension("env.exr");
            env.write_exr(&file)
                .with_context(|| format!("cannot write {}", file.display()))?;
            opts.environment = Some(path::mitsuba_environment(&file, up));
            Some(file)
        }
        None => None,
    };
    let written = path::write_scene(cloth, up, opts, &scene);
    if written.is_err() && !a.keep_scene && !a.scene_only {
        if let Some(f) = &env_file {
            let _ = std::fs::remove_file(f);
        }
    }
    written?;
    if a.scene_only {
        eprintln!(
            "wrote {} and its curves; render it with: python3 python/fibra_reference.py {} OUT.png",
            scene.display(),
            scene.display()
        );
        return Ok(());
    }
    let rendered = path::render_scene(&scene, a.variant);
    if !a.keep_scene {
        remove_scene(&scene);
        if let Some(f) = &env_file {
            let _ = std::fs::remove_file(f);
        }
    }
    let (w, h, px) = rendered?;
    fibra_gl::write_png(&a.output, w, h, &path::tone_map(&px))?;
    eprintln!(
        "wrote {} (path-traced reference, {} spp, {:.1} s)",
        a.output.display(),
        a.spp,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A scene path beside the output, hidden, unique to this process.
fn temp_scene(output: &Path) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or("ref".into(), |s| s.to_string_lossy().into_owned());
    output.with_file_name(format!(".{stem}.{}.mitsuba.xml", std::process::id()))
}

fn remove_scene(scene: &Path) {
    let _ = std::fs::remove_file(scene);
    let _ = std::fs::remove_file(scene.with_extension("txt"));
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Wrap {
        #[command(flatten)]
        cloth: ClothArgs,
        #[command(flatten)]
        view: ViewArgs,
    }

    fn parse(args: &[&str]) -> Wrap {
        let mut all = vec!["x"];
        all.extend_from_slice(args);
        Wrap::parse_from(all)
    }

    pub fn view_args(args: &[&str]) -> ViewArgs {
        parse(args).view
    }

    #[test]
    fn temp_scene_is_hidden_beside_the_output() {
        let p = temp_scene(Path::new("out/ref.png"));
        assert_eq!(p.parent(), Some(Path::new("out")));
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(".ref.") && name.ends_with(".mitsuba.xml"),
            "{name}"
        );
    }

    #[test]
    fn camera_frames_like_render() {
        let cloth = cloth_of(None, &parse(&[]).cloth).unwrap().1;
        let v = view_args(&["--azimuth", "30", "--zoom", "0.5"]);
        let c = camera_of(1, &cloth, &v);
        let far = camera_of(1, &cloth, &view_args(&["--azimuth", "30"]));
        let (d, d_far) = ((c.eye - c.target).length(), (far.eye - far.target).length());
        assert!((d - 0.5 * d_far).abs() < 1e-3 * d_far, "{d} vs {d_far}");
        assert_eq!(c.target, far.target);
    }
}
