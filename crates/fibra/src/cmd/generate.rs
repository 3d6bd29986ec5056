//! `fibra generate MODEL -o OUT`: every fiber of every yarn, streamed to a file.

use crate::animate::{self, AnimArgs, Motion};
use crate::cmd::sequence::parse_frame_range;
use crate::load::{self, ClothArgs};
use crate::progress;
use crate::video::{frame_pattern, pattern_path};
use anyhow::{bail, Context, Result};
use fibra_gen::{generate, GenOptions, GenStats};
use fibra_io::export::usda::UsdaAnimSink;
use fibra_io::export::{open_sink, CountingSink, ExportOptions, FiberSink};
use fibra_model::cloth::Cloth;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The yarn-level model (.bcc, or a text curve file); or a sequence of frames: a folder, a
    /// quoted glob ('anim/frame_*.bcc') or a printf pattern (anim/frame_%04d.bcc).
    pub model: PathBuf,
    /// Output: .obj, .ply, .bcc, .usda, or .txt (Mitsuba 3 curves, with a scene .xml beside it).
    /// An animation writes one .usda file with time-sampled points (out/anim.usda), or one file
    /// per frame: give a pattern such as out/frame_%04d.obj.
    #[arg(short, long, required_unless_present = "count")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub anim: AnimArgs,
    /// The number of frames of --animate (default 48).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Frames per second of a time-sampled USD animation (its timeCodesPerSecond).
    #[arg(long, default_value_t = 24.0)]
    pub fps: f32,
    /// Write only frames A to B-1 of an animation (`A..B`, `A..`).
    #[arg(long, value_name = "A..B")]
    pub frame_range: Option<String>,
    /// Write nothing: count the vertices and report the rate (for benchmarks).
    #[arg(long, conflicts_with = "output")]
    pub count: bool,
    #[command(flatten)]
    pub cloth: ClothArgs,
    #[command(flatten)]
    pub detail: DetailArgs,
}

/// How much of the yarn model to generate.
#[derive(clap::Args, Clone, Debug)]
pub struct DetailArgs {
    /// Fibers per ply, outermost first (default: all of the yarn type, full detail).
    #[arg(long)]
    pub fibers_per_ply: Option<u32>,
    /// Sample spacing along the yarn in yarn units (default: the yarn type's z_step).
    #[arg(long, allow_negative_numbers = true)]
    pub step: Option<f32>,
}

impl DetailArgs {
    pub fn options(&self) -> Result<GenOptions> {
        if let Some(s) = self.step {
            if !(s.is_finite() && s > 0.0) {
                bail!("--step must be a positive number, got {s}");
            }
        }
        if self.fibers_per_ply == Some(0) {
            bail!("--fibers-per-ply must be at least 1 (0 would write an empty file)");
        }
        Ok(GenOptions {
            fibers_per_ply: self.fibers_per_ply,
            step: self.step,
            ..Default::default()
        })
    }
}

pub fn run(a: Args) -> Result<()> {
    let opts = a.detail.options()?;
    if let Some(m) = animate::motion(Some(&a.model), &a.cloth, &a.anim, a.frames)? {
        return run_sequence(&a, &opts, m);
    }
    if a.frame_range.is_some() {
        bail!("--frame-range needs an animated input (--animate, or a sequence of frames)");
    }
    let load::Loaded { model, cloth, .. } = load::cloth(&a.model, &a.cloth)?;
    let info = format!(
        "fibra generate {} yarn {} seed {}",
        a.model.display(),
        cloth.params.name,
        a.cloth.yarn.seed
    );
    let export = ExportOptions {
        up_dimension: model.up_dimension,
        info,
        ..Default::default()
    };
    let sink: Box<dyn FiberSink> = match &a.output {
        Some(out) => {
            let vertices = estimate_vertices(&cloth, &opts);
            crate::disk::check_fits(
                out,
                estimate_bytes(out, vertices),
                &format!("about {vertices} fiber vertices"),
            )?;
            // Ctrl-C is caught before the temporary output exists (see progress::interrupted).
            progress::interrupted();
            open_sink(out, &export).map_err(load::io)?
        }
        None => Box::new(CountingSink::default()),
    };
    write_fibers(&cloth, &opts, sink, a.output.as_deref())
}

/// An animation: one file per frame, named by the output's printf pattern.
fn run_sequence(a: &Args, opts: &GenOptions, mut m: Motion) -> Result<()> {
    let n = m.frames.frames().unwrap_or(1);
    let range = match a.frame_range.as_deref() {
        Some(r) => parse_frame_range(r)
            .map_err(|e| anyhow::anyhow!("--frame-range: {e}"))?
            .clip(n)?,
        None => 0..n,
    };
    let Some(out) = &a.output else {
        // --count: count frame 0 (every frame has its vertex count, give or take the samples).
        let sink = Box::new(CountingSink::default());
        return write_fibers(&m.first, opts, sink, None);
    };
    let usda = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("usda"));
    if usda && frame_pattern(out).is_none() {
        return write_usd_animation(a, opts, m, range, out);
    }
    let pat = frame_pattern(out).with_context(|| {
        format!(
            "an animation of {n} frames writes a file per frame: give a pattern such as frame_%04d.{}, not {}",
            out.extension().map_or("obj".into(), |e| e.to_string_lossy()),
            out.display()
        )
    })?;
    let vertices = estimate_vertices(&m.first, opts);
    let count = range.end - range.start;
    let first_out = pattern_path(&pat, range.start);
    crate::disk::check_fits(
        &first_out,
        estimate_bytes(&first_out, vertices).saturating_mul(count),
        &format!("{count} frames of about {vertices} fiber vertices"),
    )?;
    progress::interrupted();
    let started = Instant::now();
    for i in 0..range.end {
        // Frame 0 is `m.first`; the frames start past it.
        if let Some(c) = if i == 0 { None } else { m.frames.cloth(i)? } {
            m.first = c;
        }
        if i < range.start {
            continue;
        }
        let path = pattern_path(&pat, i);
        let export = ExportOptions {
            up_dimension: m.up,
            info: format!(
                "fibra generate {} frame {i} yarn {} seed {}",
                a.model.display(),
                m.first.params.name,
                a.cloth.yarn.seed
            ),
            ..Default::default()
        };
        let sink = open_sink(&path, &export).map_err(load::io)?;
        let label = frame_label(i - range.start, count, started.elapsed().as_secs_f64());
        write_fibers_as(&m.first, opts, sink, Some(&path), &label).with_context(|| {
            format!(
                "frame {i} of {}: frames {}..{i} are complete",
                out.display(),
                range.start
            )
        })?;
    }
    Ok(())
}

/// An animation into one `.usda` stage whose points are time-sampled, one sample per frame
/// (time code = frame number; `--fps` sets timeCodesPerSecond). Every frame has the first
/// frame's fibers and vertex counts: with temporal coherence the samples sit at the rest pose's
/// arc lengths, so the counts do not change as the yarns stretch (`--no-coherence` may break
/// this, and is then refused naming the frame).
fn write_usd_animation(
    a: &Args,
    opts: &GenOptions,
    mut m: Motion,
    range: std::ops::Range<u64>,
    out: &Path,
) -> Result<()> {
    let vertices = estimate_vertices(&m.first, opts);
    let count = range.end - range.start;
    crate::disk::check_fits(
        out,
        estimate_bytes(out, vertices).saturating_mul(count),
        &format!("{count} frames of about {vertices} fiber vertices"),
    )?;
    // Ctrl-C is caught before the temporary output exists (see progress::interrupted).
    let stop = progress::interrupted();
    let export = ExportOptions {
        up_dimension: m.up,
        info: format!(
            "fibra generate {} frames {}..{} yarn {} seed {}",
            a.model.display(),
            range.start,
            range.end,
            m.first.params.name,
            a.cloth.yarn.seed
        ),
        ..Default::default()
    };
    let mut sink =
        UsdaAnimSink::create(out, &export, range.start, range.end - 1, a.fps).map_err(load::io)?;
    let bar = progress::bar(count, "frames");
    let start = Instant::now();
    let mut per_frame = GenStats::default();
    for i in 0..range.end {
        // Frame 0 is `m.first`; the frames start past it.
        if let Some(c) = if i == 0 { None } else { m.frames.cloth(i)? } {
            m.first = c;
        }
        if i < range.start {
            continue;
        }
        sink.begin_frame(i).map_err(load::io)?;
        per_frame = generate(&m.first, opts, &|_, _| {}, |p: &[[f32; 3]], r| {
            if stop.load(Ordering::Relaxed) {
                bail!("interrupted");
            }
            sink.fiber(p, r).map_err(load::io)
        })
        .context("no file written")?;
        sink.end_frame().map_err(load::io)?;
        bar.inc(1);
    }
    let summary = sink.finish().map_err(load::io)?;
    bar.finish_and_clear();
    eprintln!(
        "wrote {} ({} bytes): {count} frames as time samples {}..={} at {} fps, {} polylines and {} vertices a frame, in {:.2} s",
        out.display(),
        summary.bytes,
        range.start,
        range.end - 1,
        a.fps,
        per_frame.polylines,
        per_frame.vertices,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The vertices `generate` will write, without sweeping a fiber: per curve, the samples
/// `CurveSamples` takes (`ceil(segment length / step)` per segment, one more at the end) times
/// the fibers of every ply.
pub fn estimate_vertices(cloth: &Cloth, opts: &GenOptions) -> u64 {
    let t = &cloth.table;
    let per_ply = opts
        .fibers_per_ply
        .map_or(t.fibers_per_ply, |n| n.min(t.fibers_per_ply)) as u64;
    let fibers = t.ply_count as u64 * per_ply;
    let step = (opts.step.unwrap_or(cloth.params.z_step) * cloth.yarn_scale).max(1e-9) as f64;
    let samples: f64 = cloth
        .curves
        .iter()
        .map(|c| {
            c.arc_length
                .windows(2)
                .map(|w| ((w[1] - w[0]) as f64 / step).ceil().max(1.0))
                .sum::<f64>()
                + 1.0
        })
        .sum();
    (samples * fibers as f64).min(u64::MAX as f64 / 64.0) as u64
}

/// The bytes of `vertices` fiber vertices in the format of `out`, on the high side: measured
/// on the knit sample (bytes per vertex: OBJ 40, PLY 16, BCC 12, USDA 51, Mitsuba text 45),
/// plus a fifth.
pub fn estimate_bytes(out: &Path, vertices: u64) -> u64 {
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let per_vertex = match ext.as_deref() {
        Some("ply") => 20,
        Some("bcc") => 15,
        Some("usda") | Some("usd") => 62,
        Some("txt") => 54,
        _ => 48,
    };
    vertices.saturating_mul(per_vertex) + 64 * 1024
}

/// The progress bar's label of frame `done + 1` of `count`, with the whole sequence's time
/// left estimated from the `elapsed` seconds of the `done` frames finished (the bar's own ETA
/// is the frame's).
pub fn frame_label(done: u64, count: u64, elapsed: f64) -> String {
    let eta = match done {
        0 => String::new(),
        d => {
            let left = elapsed / d as f64 * (count - d) as f64;
            format!(", sequence ETA {}", progress::duration(left))
        }
    };
    format!("frame {}/{count}{eta}: fibers", done + 1)
}

/// Generate `cloth` into `sink` with a progress bar, Ctrl-C handling and a summary line.
pub fn write_fibers(
    cloth: &Cloth,
    opts: &GenOptions,
    sink: Box<dyn FiberSink>,
    out: Option<&Path>,
) -> Result<()> {
    write_fibers_as(cloth, opts, sink, out, "fibers")
}

/// [`write_fibers`] with the progress bar labelled `label`.
fn write_fibers_as(
    cloth: &Cloth,
    opts: &GenOptions,
    mut sink: Box<dyn FiberSink>,
    out: Option<&Path>,
    label: &str,
) -> Result<()> {
    let stop = progress::interrupted();
    let total = cloth.curves.len() as u64 * cloth.table.fibers.len() as u64;
    let bar = progress::bar(total, label);
    let start = Instant::now();
    let stats: GenStats = generate(
        cloth,
        opts,
        &|done, _| bar.set_position(done),
        |p: &[[f32; 3]], r| {
            if stop.load(Ordering::Relaxed) {
                bail!("interrupted");
            }
            sink.fiber(p, r).map_err(load::io)
        },
    )
    .with_context(|| match out {
        Some(o) => format!("nothing written to {}", o.display()),
        None => "generation stopped".to_string(),
    })?;
    let summary = sink.finish().map_err(load::io)?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let where_ = out.map_or("counted".to_string(), |o| {
        format!("wrote {} ({} bytes)", o.display(), summary.bytes)
    });
    eprintln!(
        "{where_}: {} fibers, {} polylines, {} vertices in {:.2} s ({:.1} M vertices/s)",
        stats.fibers,
        stats.polylines,
        stats.vertices,
        secs,
        stats.vertices as f64 / secs / 1e6
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::frame_label;

    #[test]
    fn a_sequence_label_counts_frames_and_estimates_the_time_left() {
        assert_eq!(frame_label(0, 10, 0.0), "frame 1/10: fibers");
        // 2 frames in 30 s: 8 more take 120 s.
        assert_eq!(
            frame_label(2, 10, 30.0),
            "frame 3/10, sequence ETA 2m 00s: fibers"
        );
        assert_eq!(
            frame_label(9, 10, 4.5),
            "frame 10/10, sequence ETA 0m 00s: fibers"
        );
        assert_eq!(
            frame_label(1, 3, 3725.0),
            "frame 2/3, sequence ETA 2h 04m: fibers"
        );
    }
}
