//! `fibra render` of a sequence: a moving camera and/or an animated model, frame by frame, to a
//! PNG sequence, an EXR sequence (linear radiance from a float target), a GIF or an MP4 (see
//! `video`).
//!
//! How it works: one headless GL context, one off-screen target and one core texture serve
//! every frame (the yarn type and seed do not change over an animation). The first frame
//! uploads a `YarnRenderer`; a later frame whose cloth moved uploads only its control points
//! (`YarnRenderer::set_pose`: positions and frames; the patches, fiber tables, core texture and
//! colours stay); a camera-only sequence uploads once.
//! Before the first frame the output's size is estimated and refused if it would not fit on
//! the disk. Ctrl-C stops after the frame in progress: a PNG sequence keeps the frames already
//! written, a video is removed (see `video::FrameWriter`).

use crate::camera_path::{Base, CameraMotion};
use crate::cmd::render::ViewArgs;
use crate::disk;
use crate::progress;
use crate::video::{FrameWriter, OutputKind};
use anyhow::{bail, Result};
use fibra_gen::core_texture::{cached_core_texture, CoreTextureOptions};
use fibra_gl::frame::{bind_and_clear, new_target, new_target_as, FrameSize};
use fibra_gl::yarn_block::max_real_fibers_per_ply;
use fibra_gl::yarn_renderer::yarn_programs;
use fibra_gl::{ColorFormat, CoreImages, Framing, YarnRenderer};
use fibra_model::cloth::Cloth;
use glow::HasContext;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// A half-open range of frame numbers `A..B` (`A..` runs to the end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRange {
    pub start: u64,
    pub end: Option<u64>,
}

pub fn parse_frame_range(s: &str) -> Result<FrameRange, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("expected A..B (frames A to B-1), got {s:?}"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("expected A..B with whole numbers, got {s:?}"))
    };
    let start = if a.trim().is_empty() { 0 } else { num(a)? };
    let end = if b.trim().is_empty() {
        None
    } else {
        Some(num(b)?)
    };
    if end.is_some_and(|e| e <= start) {
        return Err(format!("the range {s:?} holds no frame (A..B is A to B-1)"));
    }
    Ok(FrameRange { start, end })
}

impl FrameRange {
    /// The frames of a sequence of `n` this range takes.
    pub fn clip(&self, n: u64) -> Result<std::ops::Range<u64>> {
        let end = self.end.unwrap_or(n);
        if self.start >= n || end > n {
            bail!(
                "--frame-range {}..{} is outside the sequence's {n} frames (0..{n})",
                self.start,
                end
            );
        }
        Ok(self.start..end)
    }
}

/// The cloth of each frame (`Send`: the viewer builds frames on its worker thread).
pub trait ClothFrames: Send {
    /// The number of frames (`None`: a still model, any number).
    fn frames(&self) -> Option<u64>;
    /// The cloth of frame `i`; `None` when it is the same as the frame before's. Frame 0 is
    /// made with the frames (the animation's `first` cloth) and they start past it: asked in
    /// order, they are asked from frame 1 on.
    fn cloth(&mut self, i: u64) -> Result<Option<Cloth>>;
    /// Starts again from the rest pose, so that frame 0 comes next; returns whether each
    /// frame depends on the frames before it (temporal coherence: then frames are asked in
    /// order, 1, 2, …, as a sequence renders them). Frames made independently: `false`.
    fn rewind(&mut self) -> bool {
        false
    }
}

/// A model that does not move: every frame is the first.
pub struct StillCloth;

impl ClothFrames for StillCloth {
    fn frames(&self) -> Option<u64> {
        None
    }
    fn cloth(&mut self, _i: u64) -> Result<Option<Cloth>> {
        Ok(None)
    }
}

/// What a sequence is made of.
pub struct Sequence<'a> {
    pub up: u8,
    /// The cloth of frame 0: the camera is framed on it and the core texture made from it.
    pub first: &'a Cloth,
    pub cloth: &'a mut dyn ClothFrames,
    pub camera: CameraMotion,
    pub view: &'a ViewArgs,
    pub colors: &'a [[f32; 3]],
    pub fps: f32,
    pub range: Option<FrameRange>,
    /// Print each frame's times (cloth build and upload, render, encode) on stderr.
    pub stats: bool,
    /// Exposure of an EXR sequence's frames, stops (`hdr_out`; 0 for other outputs).
    pub exposure_ev: f32,
}

/// The number of frames of a sequence: the camera's and the animation's must agree.
pub fn frame_count(camera: Option<u64>, cloth: Option<u64>) -> Result<u64> {
    match (camera, cloth) {
        (Some(c), Some(a)) if c != a => bail!(
            "the camera moves over {c} frames but the animation has {a}: give them the same number"
        ),
        (Some(n), _) | (None, Some(n)) => Ok(n),
        (None, None) => Ok(1),
    }
}

/// Render the sequence to `out`.
pub fn render(seq: Sequence, out: &Path) -> Result<()> {
    let view = seq.view;
    view.validate()?;
    let kind = OutputKind::of(out)?;
    let n = frame_count(seq.camera.frames(seq.fps), seq.cloth.frames())?;
    if n == 0 {
        bail!("the sequence has no frames");
    }
    let range = match seq.range {
        Some(r) => r.clip(n)?,
        None => 0..n,
    };
    let count = range.end - range.start;
    if kind == OutputKind::Png && count > 1 {
        bail!(
            "{count} frames need a PNG pattern such as out/%04d.png, or a .gif or .mp4: {}",
            out.display()
        );
    }
    let estimate = kind.estimate_bytes(view.width, view.height, count);
    disk::check_fits(
        out,
        estimate,
        &format!("{count} frames of {}x{}", view.width, view.height),
    )?;
    // Ctrl-C is caught before any output exists (see progress::interrupted).
    let stop = progress::interrupted();

    let (lo, hi) = fibra_gl::frame::cloth_bounds(seq.first);
    let base = Base {
        framing: Framing {
            azimuth_deg: view.azimuth,
            elevation_deg: view.elevation,
            distance: view.distance,
            target: view.target,
            fov_y_deg: view.fov,
            zoom: view.zoom,
            aspect: view.width as f32 / view.height as f32,
        },
        lo,
        hi,
        up_dimension: seq.up,
    };
    let ctx = fibra_headless::HeadlessContext::new()?;
    let gl = ctx.gl_arc();
    let params = &seq.first.params;
    let real = max_real_fibers_per_ply(params.ply_count, params.fibers_per_ply);
    let core = cached_core_texture(
        params,
        seq.first.seed,
        &seq.first.table,
        &CoreTextureOptions {
            first_inner: real,
            ..Default::default()
        },
    );
    let core_img = || CoreImages {
        width: core.width,
        height: core.height,
        normal_depth_coverage: &core.normal_depth_coverage,
        direction_radial: &core.direction_radial,
    };
    let size = FrameSize {
        width: view.width,
        height: view.height,
        msaa: view.msaa,
    };
    let target = match kind == OutputKind::ExrSequence {
        true => new_target_as(&gl, size, ColorFormat::Rgba32F)?,
        false => new_target(&gl, size)?,
    };
    let scale = crate::tonemap::exposure_scale(seq.exposure_ev);
    let settings = fibra_gl::RenderSettings {
        environment: view.light_env.split(seq.up)?,
        ..view.settings(&seq.first.params.name)
    };
    let mut writer = FrameWriter::create(out, view.width, view.height, seq.fps)?;
    let bar = progress::bar(count, "frames");
    let start = Instant::now();
    let mut renderer: Option<YarnRenderer> = None;
    let (mut render_s, mut encode_s, mut build_s) = (0.0, 0.0, 0.0);
    let mut done = 0u64;
    let mut pending: Option<Cloth> = None;
    // Frames before the range still advance an animation that is only told what changed.
    for i in 0..range.end {
        let t0 = Instant::now();
        let next = if i == 0 { None } else { seq.cloth.cloth(i)? };
        if i < range.start {
            if next.is_some() {
                pending = next;
            }
            continue;
        }
        let next = next.or_else(|| pending.take());
        let r = match (renderer.as_mut(), next) {
            // Same curves and control points: only the control points are uploaded again
            // (the fiber tables, the core texture and the ambient table stay).
            (Some(r), Some(c)) => {
                r.set_pose(&c)?;
                r
            }
            (Some(r), None) => r,
            (None, c) => {
                let c = c.as_ref().unwrap_or(seq.first);
                let mut r = YarnRenderer::new(
                    &gl,
                    c,
                    core_img(),
                    seq.colors,
                    yarn_programs(&gl, view.features(&settings))?,
                )?;
                if settings.environment.is_some() {
                    crate::cmd::render::upload_ambient_table(&mut r, c)?;
                }
                renderer.insert(r)
            }
        };
        build_s += t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let camera = seq.camera.camera(i, n, seq.fps, &base);
        bind_and_clear(&target);
        r.draw(&camera, view.width, view.height, &settings)?;
        // SAFETY: waits for the frame on the current context.
        unsafe { gl.finish() };
        target.resolve();
        let t2 = if writer.wants_linear() {
            let linear = target.read_rgba32f()?;
            render_s += t1.elapsed().as_secs_f64();
            let t2 = Instant::now();
            writer.frame_linear(i, &linear, scale)?;
            t2
        } else {
            let rgba = target.read_rgba8()?;
            render_s += t1.elapsed().as_secs_f64();
            let t2 = Instant::now();
            writer.frame(i, &rgba)?;
            t2
        };
        encode_s += t2.elapsed().as_secs_f64();
        if seq.stats {
            bar.suspend(|| {
                eprintln!(
                    "frame {i}: cloth {:.3} s, render {:.3} s, encode {:.3} s",
                    (t1 - t0).as_secs_f64(),
                    (t2 - t1).as_secs_f64(),
                    t2.elapsed().as_secs_f64()
                )
            });
        }
        done += 1;
        bar.inc(1);
        if stop.load(Ordering::SeqCst) && i + 1 < range.end {
            bar.finish_and_clear();
            return Err(interrupted(&kind, out, range.start, done, writer));
        }
    }
    let t2 = Instant::now();
    writer.finish()?;
    encode_s += t2.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let size = if matches!(kind, OutputKind::PngSequence | OutputKind::ExrSequence) {
        String::new()
    } else {
        format!(
            ", {} bytes",
            std::fs::metadata(out).map(|m| m.len()).unwrap_or(0)
        )
    };
    eprintln!(
        "wrote {} (frames {}..{} of {n}, {}x{}, {} fps{size}) in {secs:.2} s: {:.3} s/frame render, {:.3} s/frame cloth upload, encode {encode_s:.2} s",
        out.display(),
        range.start,
        range.end,
        view.width,
        view.height,
        seq.fps,
        render_s / done.max(1) as f64,
        build_s / done.max(1) as f64,
    );
    Ok(())
}

/// The error of an interrupted sequence: a PNG sequence keeps its frames, a video is removed.
fn interrupted(
    kind: &OutputKind,
    out: &Path,
    first: u64,
    done: u64,
    writer: FrameWriter,
) -> anyhow::Error {
    drop(writer);
    if matches!(kind, OutputKind::PngSequence | OutputKind::ExrSequence) {
        anyhow::anyhow!(
            "interrupted: kept the {done} finished frames {first}..{} of {}",
            first + done,
            out.display()
        )
    } else {
        anyhow::anyhow!("interrupted: nothing written to {}", out.display())
    }
}
