//! `fibra view [MODEL]`: the interactive viewer (cargo feature `viewer`, on by default).

use crate::cmd::render::ViewArgs;
use crate::cmd::sample::sample_file;
use crate::load::{self, ClothArgs};
use anyhow::Result;
use fibra_gl::Framing;
use fibra_model::samples::SampleKind;
use fibra_viewer::{Model, ViewerOptions, YarnSetup};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The yarn-level model (.bcc or text curves); default: the built-in knit sample.
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub cloth: ClothArgs,
    /// --width/--height are the window's size.
    #[command(flatten)]
    pub view: ViewArgs,
    /// Draw this many frames in the window, then exit (scripted runs and benchmarks).
    #[arg(long)]
    pub frames: Option<u32>,
    /// Screenshot PNG: written after the last of --frames; otherwise where the P key writes.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Screenshots of WIDTHxHEIGHT through the offscreen path (default: the window's size).
    #[arg(long, value_parser = parse_size)]
    pub screenshot_size: Option<(u32, u32)>,
    /// Change a yarn parameter after the first frame, as the panel does (repeatable; needs
    /// --frames 2 or more). Keys: the panel's, e.g. ply_count, fibers_per_ply, beta.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Do not wait for vertical blank (V toggles it).
    #[arg(long)]
    pub no_vsync: bool,
    /// Start with the side panel hidden (Tab toggles it).
    #[arg(long)]
    pub no_panel: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let n = |t: &str| t.trim().parse::<u32>().map_err(|e| format!("{t:?}: {e}"));
    let (w, h) = (n(w)?, n(h)?);
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(format!("sizes must be 16..=8192, got {w}x{h}"));
    }
    Ok((w, h))
}

/// The model, the colours it carries and, for a knitted mesh, its yarn radius.
fn model(
    path: Option<&std::path::Path>,
    cloth: &ClothArgs,
) -> Result<(Model, crate::cmd::render::ModelColors, Option<f32>)> {
    Ok(match path {
        Some(p) if crate::knit_args::is_mesh(p) => {
            let m = load::model(p, cloth)?;
            let model = Model {
                name: format!("{} (knitted)", p.display()),
                path: None,
                up_dimension: m.file.up_dimension,
                curves: m
                    .file
                    .curves
                    .into_iter()
                    .map(|c| (c.closed, c.points))
                    .collect(),
            };
            (model, m.colors, m.knit.map(|k| k.yarn_radius))
        }
        Some(p) => (Model::load(p)?, None, None),
        None => {
            let file = sample_file(SampleKind::Knit, None, None);
            let model = Model {
                name: "built-in knit sample".into(),
                path: None,
                up_dimension: file.up_dimension,
                curves: file
                    .curves
                    .into_iter()
                    .map(|c| (c.closed, c.points))
                    .collect(),
            };
            (model, None, None)
        }
    })
}

pub fn run(a: Args) -> Result<()> {
    a.view.validate()?;
    let (model, own, knit_radius) = model(a.model.as_deref(), &a.cloth)?;
    let colors = a.view.colors_or(own)?;
    let sets = a
        .sets
        .iter()
        .map(|s| fibra_viewer::params::split_assignment(s).map(|(k, v)| (k.into(), v.into())))
        .collect::<Result<Vec<_>, _>>()?;
    let v = &a.view;
    let params = load::yarn(&a.cloth.yarn)?;
    let settings = v.settings(&params.name);
    let options_up = model.up_dimension;
    let options = ViewerOptions {
        model,
        setup: YarnSetup {
            params,
            seed: a.cloth.yarn.seed,
            yarn_radius: a.cloth.yarn_radius.or(knit_radius),
            radius_scale: 1.0,
            parameterization: a
                .cloth
                .parameterization_for(fibra_io::bcc::CurveType::CatmullRom),
        },
        framing: Framing {
            azimuth_deg: v.azimuth,
            elevation_deg: v.elevation,
            distance: v.distance,
            target: v.target,
            fov_y_deg: v.fov,
            zoom: v.zoom,
            aspect: v.width as f32 / v.height as f32,
        },
        settings: fibra_gl::RenderSettings {
            environment: v.light_env.split(options_up)?,
            ..settings
        },
        colors,
        width: v.width,
        height: v.height,
        msaa: v.msaa,
        vsync: !a.no_vsync,
        show_panel: !a.no_panel,
        frames: a.frames,
        screenshot: a.screenshot.clone(),
        screenshot_size: a.screenshot_size,
        sets,
        env: v.light_env.env.clone().map(|spec| {
            let e = &v.light_env;
            (spec, e.env_rotate, e.env_scale, e.env_lights)
        }),
    };
    let r = fibra_viewer::run(options)?;
    if a.frames.is_some() {
        let per = r.seconds_per_frame.map_or_else(
            || "one frame".to_string(),
            |s| format!("{:.1} ms per frame ({:.2} FPS)", s * 1e3, 1.0 / s),
        );
        eprintln!(
            "fibra view: {} frames at {}x{}: {per}, GPU yarn pass {:.1} ms | {}",
            r.frames, r.size.0, r.size.1, r.gpu_ms, r.renderer
        );
    }
    if let Some(p) = &r.screenshot {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
