//! `fibra view [MODEL]`: the interactive viewer (cargo feature `viewer`, on by default).
//!
//! It takes `fibra render`'s animation and camera options (`--animate`, sequences of frames,
//! `--turntable`, `--dolly`, `--camera-path`, `--fps`, `--frame-range`) and hands the viewer
//! the same per-frame cloths (`animate::motion`) and cameras (`CameraMotion::camera`) that
//! `fibra render` draws, and the same video writer (`video::FrameWriter`) for recordings.

use crate::animate::{self, AnimArgs};
use crate::camera_path::{Base, CameraArgs, CameraMotion};
use crate::cmd::render::ViewArgs;
use crate::cmd::sample::sample_file;
use crate::cmd::sequence::{self, parse_frame_range, ClothFrames};
use crate::load::{self, ClothArgs};
use crate::video::{FrameWriter, OutputKind};
use anyhow::{bail, Result};
use fibra_gl::Framing;
use fibra_model::cloth::Cloth;
use fibra_model::samples::SampleKind;
use fibra_viewer::player::SinkFactory;
use fibra_viewer::{Animation, ClothSource, FrameSink, Model, ViewerOptions, YarnSetup};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The yarn-level model (.bcc or text curves); default: the built-in knit sample.
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub cloth: ClothArgs,
    /// --width/--height are the window's size.
    #[command(flatten)]
    pub view: ViewArgs,
    /// A still: draw this many frames in the window, then exit (scripted runs and
    /// benchmarks). An animation: its number of frames (as `fibra render`).
    #[arg(long)]
    pub frames: Option<u32>,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub anim: AnimArgs,
    /// Frames per second of playback at 1× (and of recordings; the time step of
    /// --camera-path).
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
    /// Play only frames A to B-1 of the sequence (`A..B`, `A..` to the end).
    #[arg(long, value_name = "A..B")]
    pub frame_range: Option<String>,
    /// An animation: show this frame first, paused (default: the range's first, playing).
    #[arg(long, value_name = "FRAME")]
    pub at: Option<u64>,
    /// An animation: start paused (Space plays).
    #[arg(long)]
    pub paused: bool,
    /// An animation: record every frame of the range as shown in the window to a PNG
    /// pattern (out/%04d.png), a .gif or an .mp4, then exit.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// An animation: draw this many frames in the window, then exit (scripted runs).
    #[arg(long, value_name = "N")]
    pub quit_after: Option<u32>,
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

/// An animation's frames for the viewer's build thread, asked in any order (play, scrub,
/// reverse). With temporal coherence each frame is posed from the one before, so a frame is
/// only ever made after the frames before it: going back starts again from the rest pose and
/// replays up to the frame asked (a frame is the same however the viewer got to it, and the
/// same as `fibra render`'s).
struct Source {
    frames: Box<dyn ClothFrames>,
    /// The newest cloth made (frame `next - 1`, or the one before it when that one changed
    /// nothing).
    last: Option<Cloth>,
    /// The frame `frames` makes next.
    next: u64,
}

impl ClothSource for Source {
    fn cloth(&mut self, i: u64) -> Result<Cloth, String> {
        if i + 1 == self.next {
            return self.last.clone().ok_or_else(|| "no cloth".to_string());
        }
        if i < self.next {
            if self.frames.rewind() {
                self.next = 0;
            } else {
                // Frames made independently: make this one directly.
                self.next = i;
            }
        }
        while self.next <= i {
            // `None` is "the same as the frame before's".
            if let Some(c) = self.frames.cloth(self.next).map_err(|e| format!("{e:#}"))? {
                self.last = Some(c);
            }
            self.next += 1;
        }
        self.last.clone().ok_or_else(|| "no cloth".to_string())
    }
}

/// A recording through `fibra render`'s video writer.
struct Writer(FrameWriter);

impl FrameSink for Writer {
    fn frame(&mut self, i: u64, rgba: &[u8]) -> Result<(), String> {
        self.0.frame(i, rgba).map_err(|e| format!("{e:#}"))
    }
    fn finish(self: Box<Self>) -> Result<(), String> {
        self.0.finish().map(|_| ()).map_err(|e| format!("{e:#}"))
    }
}

/// Opens recordings of `count` frames, refusing them up front when they would not fit.
fn sink(count: u64) -> SinkFactory {
    Box::new(move |path: &Path, w, h, fps| {
        let open = || -> Result<Box<dyn FrameSink>> {
            let kind = OutputKind::of(path)?;
            if kind == OutputKind::Png && count > 1 {
                bail!("{count} frames need a PNG pattern such as out/%04d.png, or a .gif or .mp4");
            }
            let what = format!("{count} frames of {w}x{h}");
            crate::disk::check_fits(path, kind.estimate_bytes(w, h, count), &what)?;
            Ok(Box::new(Writer(FrameWriter::create(path, w, h, fps)?)))
        };
        open().map_err(|e| format!("{e:#}"))
    })
}

/// What moves and how many frames, from `fibra render`'s options; `None` for a still.
type Moving = (
    Animation,
    Option<(String, u8, crate::cmd::render::ModelColors)>,
);

fn animation(a: &Args) -> Result<Option<Moving>> {
    let motion = a.camera.motion()?;
    let anim_frames = a.frames.map(u64::from).or(motion.frames(a.fps));
    let moving = animate::motion(a.model.as_deref(), &a.cloth, &a.anim, anim_frames)?;
    if moving.is_none() && motion == CameraMotion::Fixed {
        if a.record.is_some() || a.at.is_some() || a.frame_range.is_some() || a.paused {
            bail!("--record, --at, --paused and --frame-range need an animation (--animate, a sequence of frames or a camera path)");
        }
        return Ok(None);
    }
    if a.quit_after == Some(0) {
        bail!("--quit-after must be at least 1");
    }
    let n = sequence::frame_count(
        motion.frames(a.fps),
        moving.as_ref().and_then(|m| m.frames.frames()),
    )?;
    if n == 0 {
        bail!("the sequence has no frames");
    }
    let range = match a.frame_range.as_deref() {
        Some(r) => parse_frame_range(r)
            .map_err(|e| anyhow::anyhow!("--frame-range: {e}"))?
            .clip(n)?,
        None => 0..n,
    };
    let count = range.end - range.start;
    if let Some(out) = &a.record {
        // Refused up front, at the window's size (the view is at most that).
        let kind = OutputKind::of(out)?;
        if kind == OutputKind::Png && count > 1 {
            bail!(
                "{count} frames need a PNG pattern such as out/%04d.png, or a .gif or .mp4: {}",
                out.display()
            );
        }
        let (w, h) = (a.view.width, a.view.height);
        let what = format!("{count} frames of at most {w}x{h}");
        crate::disk::check_fits(out, kind.estimate_bytes(w, h, count), &what)?;
    }
    let fps = a.fps;
    let camera: Option<fibra_viewer::player::CameraPath> = match motion {
        CameraMotion::Fixed => None,
        m => Some(Box::new(move |i, framing: &Framing, lo, hi, up| {
            let base = Base {
                framing: *framing,
                lo,
                hi,
                up_dimension: up,
            };
            m.camera(i, n, fps, &base)
        })),
    };
    let (cloth, bounds, model): (Option<Box<dyn ClothSource>>, _, _) = match moving {
        Some(mut m) => {
            let (lo, hi) = fibra_gl::frame::cloth_bounds(&m.first);
            let name = a.model.as_ref().map_or_else(
                || "built-in knit sample".into(),
                |p| p.display().to_string(),
            );
            let colors = m.colors.take();
            (
                Some(Box::new(Source {
                    frames: m.frames,
                    last: Some(m.first),
                    next: 1,
                })),
                Some((lo, hi, m.up)),
                Some((format!("{name} (animated)"), m.up, colors)),
            )
        }
        None => (None, None, None),
    };
    let anim = Animation {
        frames: n,
        range: range.clone(),
        fps,
        cloth,
        camera,
        sink: Some(sink(count)),
        bounds,
    };
    Ok(Some((anim, model)))
}

pub fn run(a: Args) -> Result<()> {
    a.view.validate()?;
    let moving = animation(&a)?;
    let (model, own, knit_radius) = match &moving {
        Some((_, Some((name, up, colors)))) => {
            let model = Model {
                name: name.clone(),
                path: None,
                up_dimension: *up,
                curves: Vec::new(),
            };
            (model, colors.clone(), None)
        }
        _ => model(a.model.as_deref(), &a.cloth)?,
    };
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
        frames: match &moving {
            Some(_) => a.quit_after,
            None => a.frames,
        },
        screenshot: a.screenshot.clone(),
        screenshot_size: a.screenshot_size,
        sets,
        start_frame: a
            .at
            .or(moving.as_ref().map(|(m, _)| m.range.start))
            .unwrap_or(0),
        play: !a.paused && a.at.is_none(),
        record: a.record.clone(),
        animation: moving.map(|(m, _)| m),
        env: v.light_env.env.clone().map(|spec| {
            let e = &v.light_env;
            (spec, e.env_rotate, e.env_scale, e.env_lights)
        }),
    };
    let scripted = options.frames.is_some();
    let recording = a.record.clone();
    let r = fibra_viewer::run(options)?;
    if let Some(p) = recording {
        eprintln!("recorded {} frames to {}", r.frames, p.display());
    }
    if scripted {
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::animate::Deform;
    use clap::Parser;

    #[derive(Parser)]
    struct Args {
        #[command(flatten)]
        cloth: ClothArgs,
    }

    /// The control points and frames of a cloth, bit for bit.
    fn pose(c: &Cloth) -> String {
        format!("{:?}", c.curves)
    }

    fn source(coherent: bool) -> Source {
        let args = Args::parse_from(["t"]).cloth;
        let anim = AnimArgs {
            animate: Some(Deform::Twist),
            wavelength: 0.5,
            no_coherence: !coherent,
            ..Default::default()
        };
        let m = animate::motion(None, &args, &anim, Some(8))
            .unwrap()
            .unwrap();
        Source {
            frames: m.frames,
            last: Some(m.first),
            next: 1,
        }
    }

    #[test]
    fn a_frame_is_the_same_however_the_viewer_gets_to_it() {
        for coherent in [true, false] {
            // Played in order, as `fibra render` makes them.
            let mut played = source(coherent);
            let in_order: Vec<String> = (0..8).map(|i| pose(&played.cloth(i).unwrap())).collect();
            assert_ne!(in_order[0], in_order[5], "the twist moves the cloth");
            // Scrubbed: forward jumps, back, the same frame twice, back to 0.
            let mut scrubbed = source(coherent);
            for i in [5, 2, 2, 7, 3, 0, 6, 1] {
                assert_eq!(
                    pose(&scrubbed.cloth(i).unwrap()),
                    in_order[i as usize],
                    "frame {i}, coherent {coherent}"
                );
            }
        }
    }
}
