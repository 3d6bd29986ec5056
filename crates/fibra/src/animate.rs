//! Animated input: built-in deformations of any model, sequences of yarn-level frames, and
//! mesh sequences driving a knitted garment.
//!
//! How it works:
//! - `--animate wave|stretch|twist|bend` moves the control points of frame 0's model. Sizes
//!   are relative to the model: `L` is the longest side of its bounding box, `a` the axis of
//!   that side, `n` the box's thinnest axis, `c` its center; frame `i` has the phase
//!   `φ = 2π i / period` (`--period` in frames, default: the whole sequence, so it loops).
//!   - wave: `p += n̂ · A L sin(2π (p_a − c_a) / (λ L) − φ)`, a wave travelling along `a`;
//!   - stretch: `p_a = c_a + (p_a − c_a)(1 + A sin φ)`;
//!   - twist (Barr, "Global and local deformations of solid primitives", SIGGRAPH 1984, §2.3):
//!     a rotation about the line through `c` along `a` by `θ = 2π A sin φ · (p_a − c_a) / L`;
//!   - bend (Barr 1984, §2.4): the `a` axis is bent into a circular arc in the (a, n) plane,
//!     turning by `Θ = π A sin φ` over the length `L` (curvature `k = Θ / L`): the point at
//!     `s = p_a − c_a`, `m = p_n − c_n` goes to `c + â (R − m) sin(ks) + n̂ (R − (R − m) cos(ks))`
//!     with `R = 1/k`, which keeps lengths along the neutral line `m = 0`.
//!
//!   Pure arithmetic on the points in a fixed order: the same options give the same frames.
//! - A sequence of yarn-level frames (a folder, a quoted glob `anim/frame_*.bcc`, or a printf
//!   pattern `anim/frame_%04d.bcc`) is read one frame at a time.
//! - A sequence of meshes (OBJ, same forms) knits frame 0 and moves the knit onto every later
//!   frame with `Knit::place_on` (the embedding of every control point on the mesh); an
//!   animated glTF garment does the same with its poses (`gltf_motion`).
//! - Every frame must have frame 0's curves and control points (meshes: its vertices and
//!   triangles); the first that does not is refused in one line naming it and both counts.
//! - Every frame's cloth is built with frame 0's yarn radius, so the yarn keeps its thickness
//!   when the model stretches.
//! - Temporal coherence (reference §3.6): every frame is [`Cloth::posed`] from the frame before,
//!   starting from a rest pose (`--rest FILE`; else the undeformed model for `--animate`, frame
//!   0 for a sequence): fiber phases come from the rest pose's arc length and stay on their
//!   material points, frames are carried from frame to frame (no flips), and the fiber tables
//!   are the rest pose's. Frames are therefore made in order (a `--frame-range` still runs
//!   through the frames before it, without rendering them). `--no-coherence` rebuilds arc
//!   length and frames on every frame instead (fibers slide along a stretching yarn), for
//!   comparison.

use crate::cmd::sample::sample_file;
use crate::cmd::sequence::ClothFrames;
use crate::knit_args::{is_mesh, knit_colors};
use crate::load::{self, ClothArgs};
use anyhow::{bail, Context, Result};
use fibra_io::bcc::BccFile;
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::samples::SampleKind;
use glam::Vec3;
use std::path::{Path, PathBuf};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Deform {
    Wave,
    Stretch,
    Twist,
    Bend,
}

/// The options of a built-in animation.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct AnimArgs {
    /// Animate the model with a built-in deformation.
    #[arg(long, value_enum)]
    pub animate: Option<Deform>,
    /// Strength: wave height / L, stretch fraction, twist turns, bend half-turns (default 0.05,
    /// 0.1, 0.25, 0.5).
    #[arg(long, requires = "animate", allow_negative_numbers = true)]
    pub amplitude: Option<f32>,
    /// Wave length as a fraction of the model's longest side L.
    #[arg(long, default_value_t = 0.5, requires = "animate")]
    pub wavelength: f32,
    /// Frames of one cycle (default: the whole sequence).
    #[arg(long, requires = "animate")]
    pub period: Option<f32>,
    /// The rest pose of an animation (a yarn-level model with the frames' curves and control
    /// points): fiber phases come from its arc length and frames start from its frames
    /// (default: the undeformed model for --animate, frame 0 of a sequence).
    #[arg(long, value_name = "FILE")]
    pub rest: Option<PathBuf>,
    /// Rebuild arc length and frames on every frame of an animation (no temporal coherence:
    /// fibers slide along moving yarns), for comparison.
    #[arg(long)]
    pub no_coherence: bool,
}

/// A deformation with its sizes fixed from frame 0's model.
#[derive(Clone, Copy, Debug)]
pub struct Deformation {
    pub kind: Deform,
    pub amplitude: f32,
    pub wavelength: f32,
    pub period: f32,
    center: Vec3,
    length: f32,
    along: usize,
    normal: usize,
}

impl Deformation {
    pub fn new(args: &AnimArgs, kind: Deform, model: &BccFile, frames: u64) -> Result<Self> {
        let amplitude = args.amplitude.unwrap_or(match kind {
            Deform::Wave => 0.05,
            Deform::Stretch => 0.1,
            Deform::Twist => 0.25,
            Deform::Bend => 0.5,
        });
        if !(amplitude.is_finite() && amplitude.abs() <= 10.0) {
            bail!("--amplitude must be a number in -10..10, got {amplitude}");
        }
        if kind == Deform::Stretch && amplitude.abs() >= 1.0 {
            bail!("--amplitude of a stretch must be in (-1, 1), got {amplitude}");
        }
        if !(args.wavelength.is_finite() && args.wavelength > 0.0) {
            bail!(
                "--wavelength must be a positive number, got {}",
                args.wavelength
            );
        }
        let period = args.period.unwrap_or(frames as f32);
        if !(period.is_finite() && period > 0.0) {
            bail!("--period must be a positive number of frames, got {period}");
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for p in model.curves.iter().flat_map(|c| &c.points) {
            lo = lo.min(Vec3::from_array(*p));
            hi = hi.max(Vec3::from_array(*p));
        }
        if lo.x > hi.x {
            bail!("the model has no control points to animate");
        }
        let size = hi - lo;
        let along = (0..3)
            .max_by(|&a, &b| size[a].total_cmp(&size[b]))
            .unwrap_or(0);
        let normal = (0..3)
            .filter(|&i| i != along)
            .min_by(|&a, &b| size[a].total_cmp(&size[b]))
            .unwrap_or(2);
        Ok(Deformation {
            kind,
            amplitude,
            wavelength: args.wavelength,
            period,
            center: (lo + hi) * 0.5,
            length: size[along].max(1e-6),
            along,
            normal,
        })
    }

    /// The point `p` at frame `i`.
    pub fn apply(&self, p: [f32; 3], i: u64) -> [f32; 3] {
        let tau = std::f64::consts::TAU;
        let phase = (tau * (i as f64 / self.period as f64)) as f32;
        let (a, n) = (self.along, self.normal);
        let mut q = Vec3::from_array(p);
        let s = q[a] - self.center[a];
        let l = self.length;
        match self.kind {
            Deform::Wave => {
                let x = tau as f32 * s / (self.wavelength * l) - phase;
                q[n] += self.amplitude * l * x.sin();
            }
            // At sin φ = 0 (frame 0) stretch, twist and bend leave the points untouched
            // (c + (p − c) would round).
            Deform::Stretch if phase.sin() != 0.0 => {
                q[a] = self.center[a] + s * (1.0 + self.amplitude * phase.sin());
            }
            Deform::Twist if phase.sin() != 0.0 => {
                let theta = tau as f32 * self.amplitude * phase.sin() * s / l;
                let (u, v) = ((a + 1) % 3, (a + 2) % 3);
                let (du, dv) = (q[u] - self.center[u], q[v] - self.center[v]);
                let (sn, cs) = theta.sin_cos();
                q[u] = self.center[u] + cs * du - sn * dv;
                q[v] = self.center[v] + sn * du + cs * dv;
            }
            Deform::Bend => {
                // In f64 and in the forms that stay exact as k → 0 (R = 1/k grows without
                // bound): (R − m) sin θ = sin θ / k − m sin θ and
                // R − (R − m) cos θ = 2 sin²(θ/2) / k + m cos θ.
                let k =
                    std::f64::consts::PI * self.amplitude as f64 * (phase as f64).sin() / l as f64;
                if k != 0.0 {
                    let (s, m) = (s as f64, (q[n] - self.center[n]) as f64);
                    let theta = k * s;
                    let (sn, cs) = theta.sin_cos();
                    let half = (0.5 * theta).sin();
                    q[a] = (self.center[a] as f64 + sn / k - m * sn) as f32;
                    q[n] = (self.center[n] as f64 + 2.0 * half * half / k + m * cs) as f32;
                }
            }
            Deform::Stretch | Deform::Twist => {}
        }
        q.to_array()
    }
}

/// The frame files a sequence spec names, in order: `None` when `spec` is one model file.
pub fn sequence_files(spec: &Path) -> Result<Option<Vec<PathBuf>>> {
    let s = spec.to_string_lossy();
    let name = spec
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let files = if spec.is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(spec)
            .with_context(|| format!("cannot read the folder {}", spec.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && is_frame_file(p))
            .collect();
        v.sort();
        if let Some(first) = v.first().and_then(|p| p.extension()).map(|e| e.to_owned()) {
            if v.iter().any(|p| p.extension() != Some(first.as_os_str())) {
                bail!(
                    "the folder mixes model formats (keep one extension): {}",
                    spec.display()
                );
            }
        }
        v
    } else if let Some(pat) = crate::video::frame_pattern(spec) {
        let start = (0..=1u64)
            .find(|&k| crate::video::pattern_path(&pat, k).is_file())
            .unwrap_or(0);
        (start..)
            .map(|k| crate::video::pattern_path(&pat, k))
            .take_while(|p| p.is_file())
            .collect()
    } else if name.contains('*') || name.contains('?') {
        let dir = match spec.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if dir.to_string_lossy().contains(['*', '?']) {
            bail!("only the file name may hold * or ?: {s}");
        }
        let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
            .with_context(|| format!("cannot read the folder {}", dir.display()))?
            .filter_map(|e| e.ok())
            .filter(|e| glob_match(&name, &e.file_name().to_string_lossy()))
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .collect();
        v.sort();
        v
    } else {
        return Ok(None);
    };
    if files.is_empty() {
        bail!("no frames found: {s}");
    }
    Ok(Some(files))
}

fn is_frame_file(p: &Path) -> bool {
    let ext = p
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    matches!(ext.as_deref(), Some("bcc" | "txt" | "obj"))
}

/// `*` (any run) and `?` (any one character) against a whole name.
fn glob_match(pat: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pat.chars().collect(), name.chars().collect());
    let (mut i, mut j, mut star, mut mark) = (0, 0, None, 0);
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            mark = j;
            i += 1;
        } else if let Some(s) = star {
            i = s + 1;
            mark += 1;
            j = mark;
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

/// Frame 0 of an animated input, and the frames after it.
pub struct Motion {
    pub up: u8,
    pub first: Cloth,
    pub colors: Option<Vec<[f32; 3]>>,
    pub frames: Box<dyn ClothFrames>,
}

fn counts(m: &BccFile) -> (usize, usize) {
    (
        m.curves.len(),
        m.curves.iter().map(|c| c.points.len()).sum(),
    )
}

/// Refuse frame `i` unless its curves have frame 0's control point counts.
fn same_topology(first: &BccFile, m: &BccFile, i: u64, path: &Path) -> Result<()> {
    let (c0, p0) = counts(first);
    let (c, p) = counts(m);
    if (c, p) != (c0, p0) {
        bail!(
            "frame {i} ({}) has {c} curves and {p} control points, frame 0 has {c0} curves and {p0}",
            path.display()
        );
    }
    for (k, (a, b)) in first.curves.iter().zip(&m.curves).enumerate() {
        if a.points.len() != b.points.len() || a.closed != b.closed {
            bail!(
                "frame {i} ({}): curve {k} has {} control points, frame 0's has {}",
                path.display(),
                b.points.len(),
                a.points.len()
            );
        }
    }
    Ok(())
}

/// Builds each frame's cloth: posed from the frame before (temporal coherence), or, without
/// coherence, from scratch with frame 0's options and yarn radius.
pub(crate) struct Builder {
    params: fibra_model::YarnParams,
    opts: ClothOptions,
    /// The pose before (at first the rest pose); `None` without coherence.
    last: Option<Cloth>,
    /// The rest pose, kept to start again from it ([`Builder::rewind`]); `None` without
    /// coherence.
    rest: Option<Cloth>,
}

impl Builder {
    fn new(args: &ClothArgs, model: &BccFile, rest: &Cloth, coherent: bool) -> Result<Builder> {
        Ok(Builder {
            params: load::yarn(&args.yarn)?,
            opts: ClothOptions {
                seed: args.yarn.seed,
                yarn_radius: Some(rest.yarn_radius),
                parameterization: args.parameterization_for(model.curve_type),
            },
            last: coherent.then(|| rest.clone()),
            rest: coherent.then(|| rest.clone()),
        })
    }
    /// A builder of glTF poses: `params` and `opts` as for the rest pose `rest`.
    pub(crate) fn with(
        params: fibra_model::YarnParams,
        opts: ClothOptions,
        rest: &Cloth,
        coherent: bool,
    ) -> Builder {
        Builder {
            params,
            opts,
            last: coherent.then(|| rest.clone()),
            rest: coherent.then(|| rest.clone()),
        }
    }
    /// Starts again from the rest pose; whether frames depend on the ones before them.
    pub(crate) fn rewind(&mut self) -> bool {
        self.last.clone_from(&self.rest);
        self.rest.is_some()
    }
    pub(crate) fn cloth(&mut self, m: &BccFile, i: u64) -> Result<Cloth> {
        let raw = load::raw_curves(m);
        match &self.last {
            Some(before) => {
                let c = before
                    .posed(&raw)
                    .with_context(|| format!("frame {i} does not fit the rest pose"))?;
                self.last = Some(c.clone());
                Ok(c)
            }
            None => Cloth::new(&raw, self.params.clone(), &self.opts)
                .with_context(|| format!("cannot build the cloth of frame {i}")),
        }
    }
}

/// The rest pose named by `--rest`, checked against frame 0's model, as a cloth.
fn rest_cloth(path: &Path, args: &ClothArgs, first: &BccFile, radius: f32) -> Result<Cloth> {
    if is_mesh(path) {
        bail!(
            "--rest takes a yarn-level model (.bcc, .txt), not a mesh: {}",
            path.display()
        );
    }
    let m = load::model(path, args)?.file;
    let ((c0, p0), (c, p)) = (counts(first), counts(&m));
    let same = (c, p) == (c0, p0)
        && first
            .curves
            .iter()
            .zip(&m.curves)
            .all(|(a, b)| a.points.len() == b.points.len() && a.closed == b.closed);
    if !same {
        bail!(
            "the rest pose {} has {c} curves and {p} control points, frame 0 has {c0} curves and {p0} (or a curve differs)",
            path.display()
        );
    }
    let opts = ClothOptions {
        seed: args.yarn.seed,
        yarn_radius: Some(radius),
        parameterization: args.parameterization_for(m.curve_type),
    };
    Cloth::new(&load::raw_curves(&m), load::yarn(&args.yarn)?, &opts)
        .with_context(|| format!("cannot build the rest pose {}", path.display()))
}

struct Deformed {
    model: BccFile,
    deform: Deformation,
    build: Builder,
    frames: u64,
}

impl ClothFrames for Deformed {
    fn rewind(&mut self) -> bool {
        self.build.rewind()
    }
    fn frames(&self) -> Option<u64> {
        Some(self.frames)
    }
    fn cloth(&mut self, i: u64) -> Result<Option<Cloth>> {
        let mut m = self.model.clone();
        for c in &mut m.curves {
            for p in &mut c.points {
                *p = self.deform.apply(*p, i);
            }
        }
        self.build.cloth(&m, i).map(Some)
    }
}

struct Files {
    first: BccFile,
    paths: Vec<PathBuf>,
    args: ClothArgs,
    build: Builder,
}

impl ClothFrames for Files {
    fn rewind(&mut self) -> bool {
        self.build.rewind()
    }
    fn frames(&self) -> Option<u64> {
        Some(self.paths.len() as u64)
    }
    fn cloth(&mut self, i: u64) -> Result<Option<Cloth>> {
        let path = &self.paths[i as usize];
        let m = load::model(path, &self.args)?.file;
        same_topology(&self.first, &m, i, path)?;
        self.build.cloth(&m, i).map(Some)
    }
}

struct Meshes {
    knit: fibra_knit::Knit,
    first: fibra_model::mesh::TriMesh,
    paths: Vec<PathBuf>,
    args: ClothArgs,
    build: Builder,
}

impl ClothFrames for Meshes {
    fn rewind(&mut self) -> bool {
        self.build.rewind()
    }
    fn frames(&self) -> Option<u64> {
        Some(self.paths.len() as u64)
    }
    fn cloth(&mut self, i: u64) -> Result<Option<Cloth>> {
        let path = &self.paths[i as usize];
        let mesh = self.args.knit.mesh(path)?;
        let (v0, t0) = (self.first.positions.len(), self.first.tris.len());
        let (v, t) = (mesh.positions.len(), mesh.tris.len());
        if (v, t) != (v0, t0) || mesh.tris != self.first.tris {
            bail!(
                "frame {i} ({}) has {v} vertices and {t} triangles, frame 0 has {v0} vertices and {t0} triangles{}",
                path.display(),
                if (v, t) == (v0, t0) { " joined otherwise" } else { "" }
            );
        }
        let curves = self.knit.place_on(&mesh);
        let m = self.args.knit.model_of(&self.knit, curves);
        self.build.cloth(&m, i).map(Some)
    }
}

/// The animated input of `model` (a file, a sequence spec, or the built-in knit sample), or
/// `None` when it does not move. `frames`: `--frames` (built-in deformations; default 48).
pub fn motion(
    model: Option<&Path>,
    args: &ClothArgs,
    anim: &AnimArgs,
    frames: Option<u64>,
) -> Result<Option<Motion>> {
    let seq = match model {
        Some(p) => sequence_files(p)?,
        None => None,
    };
    if let Some(paths) = seq {
        if anim.animate.is_some() {
            bail!("--animate moves one model; a sequence of frames moves by itself");
        }
        if frames.is_some_and(|f| f != paths.len() as u64) {
            bail!(
                "--frames {} but the sequence has {} frames",
                frames.unwrap_or(0),
                paths.len()
            );
        }
        if is_mesh(&paths[0]) {
            if anim.rest.is_some() {
                bail!("--rest is for yarn-level frames: a mesh sequence's rest pose is its knit on the first mesh");
            }
            let (mesh, knit, _) = args.knit.knit(&paths[0], args.yarn_radius)?;
            let l = load::cloth(&paths[0], args)?;
            let colors = l.colors.or_else(|| {
                (knit.options.coloring != fibra_knit::Coloring::None).then(|| knit_colors(&knit))
            });
            let build = Builder::new(args, &l.model, &l.cloth, !anim.no_coherence)?;
            return Ok(Some(Motion {
                up: l.model.up_dimension,
                first: l.cloth,
                colors,
                frames: Box::new(Meshes {
                    knit,
                    first: mesh,
                    paths,
                    args: args.clone(),
                    build,
                }),
            }));
        }
        let l = load::cloth(&paths[0], args)?;
        let (build, first) = match &anim.rest {
            Some(r) => {
                let rest = rest_cloth(r, args, &l.model, l.cloth.yarn_radius)?;
                let mut b = Builder::new(args, &l.model, &rest, !anim.no_coherence)?;
                let first = b.cloth(&l.model, 0)?;
                (b, first)
            }
            None => (
                Builder::new(args, &l.model, &l.cloth, !anim.no_coherence)?,
                l.cloth,
            ),
        };
        return Ok(Some(Motion {
            up: l.model.up_dimension,
            first,
            colors: l.colors,
            frames: Box::new(Files {
                first: l.model,
                paths,
                args: args.clone(),
                build,
            }),
        }));
    }
    if let Some(p) = model.filter(|p| crate::gltf_motion::is_gltf(p)) {
        if let Some(m) = crate::gltf_motion::motion(p, args, anim, frames)? {
            return Ok(Some(m));
        }
    }
    let Some(kind) = anim.animate else {
        return Ok(None);
    };
    let frames = frames.unwrap_or(48);
    if !(1..=100_000).contains(&frames) {
        bail!("--frames must be 1..=100000, got {frames}");
    }
    let (model, colors, knit_radius) = match model {
        Some(p) => {
            let m = load::model(p, args)?;
            (m.file, m.colors, m.knit.map(|k| k.yarn_radius))
        }
        None => (sample_file(SampleKind::Knit, None, None), None, None),
    };
    let deform = Deformation::new(anim, kind, &model, frames)?;
    let mut deformed = Deformed {
        build: Builder {
            params: load::yarn(&args.yarn)?,
            opts: ClothOptions {
                seed: args.yarn.seed,
                yarn_radius: args.yarn_radius,
                parameterization: args.parameterization_for(model.curve_type),
            },
            last: None,
            rest: None,
        },
        model,
        deform,
        frames,
    };
    // The rest pose with the model's own radius (given, knitted or estimated on it).
    deformed.build.opts.yarn_radius = args.yarn_radius.or(knit_radius);
    let rest = deformed.build.cloth(&deformed.model, 0)?;
    let rest = match &anim.rest {
        Some(r) => rest_cloth(r, args, &deformed.model, rest.yarn_radius)?,
        None => rest,
    };
    deformed.build.opts.yarn_radius = Some(rest.yarn_radius);
    if !anim.no_coherence {
        deformed.build.last = Some(rest.clone());
        deformed.build.rest = Some(rest);
    }
    let first = deformed.cloth(0)?.context("frame 0")?;
    Ok(Some(Motion {
        up: deformed.model.up_dimension,
        first,
        colors,
        frames: Box::new(deformed),
    }))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("frame_*.bcc", "frame_0001.bcc"));
        assert!(glob_match("f?.obj", "f1.obj"));
        assert!(!glob_match("f?.obj", "f12.obj"));
        assert!(!glob_match("frame_*.bcc", "frame_0001.obj"));
        assert!(glob_match("*", "x"));
    }

    fn model() -> BccFile {
        sample_file(SampleKind::Knit, None, None)
    }

    fn args(kind: Deform) -> (AnimArgs, Deform) {
        (
            AnimArgs {
                animate: Some(kind),
                wavelength: 0.5,
                ..Default::default()
            },
            kind,
        )
    }

    #[test]
    fn frame_zero_is_the_rest_pose_and_a_period_returns_to_it() {
        let m = model();
        for kind in [Deform::Stretch, Deform::Twist, Deform::Bend] {
            let (mut a, k) = args(kind);
            a.wavelength = 0.5;
            let d = Deformation::new(&a, k, &m, 10).unwrap();
            for p in m.curves.iter().flat_map(|c| &c.points).step_by(37) {
                assert_eq!(d.apply(*p, 0), *p, "{kind:?} at frame 0");
                let back = Vec3::from_array(d.apply(*p, 10));
                assert!(
                    (back - Vec3::from_array(*p)).length() < 1e-4,
                    "{kind:?} after one period"
                );
            }
            let moved = m
                .curves
                .iter()
                .flat_map(|c| &c.points)
                .filter(|p| {
                    (Vec3::from_array(d.apply(**p, 3)) - Vec3::from_array(**p)).length() > 1e-2
                })
                .count();
            assert!(moved > 100, "{kind:?} moves points at frame 3: {moved}");
        }
    }

    #[test]
    fn each_deformation_does_what_it_says() {
        let m = model();
        let pts: Vec<Vec3> = m
            .curves
            .iter()
            .flat_map(|c| &c.points)
            .map(|p| Vec3::from_array(*p))
            .collect();
        // Stretch: lengths along the long axis (x here) scale by 1 + A sin φ at φ = π/2.
        let (a, k) = args(Deform::Stretch);
        let d = Deformation::new(&a, k, &m, 4).unwrap();
        let p = *pts.iter().min_by(|a, b| a.x.total_cmp(&b.x)).unwrap();
        let q = *pts.iter().max_by(|a, b| a.x.total_cmp(&b.x)).unwrap();
        let (dp, dq) = (
            Vec3::from_array(d.apply(p.to_array(), 1)),
            Vec3::from_array(d.apply(q.to_array(), 1)),
        );
        assert!(((dq.x - dp.x) / (q.x - p.x) - 1.1).abs() < 1e-4);
        assert_eq!((dp.y, dp.z), (p.y, p.z));
        // Twist: distances to the twist axis are kept, the axis coordinate too.
        let (a, k) = args(Deform::Twist);
        let d = Deformation::new(&a, k, &m, 4).unwrap();
        for p in pts.iter().step_by(50) {
            let t = Vec3::from_array(d.apply(p.to_array(), 1));
            let c = d.center;
            assert!((t.x - p.x).abs() < 1e-6);
            let r0 = ((p.y - c.y).powi(2) + (p.z - c.z).powi(2)).sqrt();
            let r1 = ((t.y - c.y).powi(2) + (t.z - c.z).powi(2)).sqrt();
            assert!((r0 - r1).abs() < 1e-4);
        }
        // Bend: the neutral line keeps its length; the ends turn by ±Θ/2 = ±π/4 at A = 0.5.
        let (a, k) = args(Deform::Bend);
        let d = Deformation::new(&a, k, &m, 4).unwrap();
        let line: Vec<Vec3> = (0..=100)
            .map(|j| {
                let mut p = d.center;
                p.x += d.length * (j as f32 / 100.0 - 0.5);
                Vec3::from_array(d.apply(p.to_array(), 1))
            })
            .collect();
        let len: f32 = line.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        assert!(
            (len - d.length).abs() < 1e-3 * d.length,
            "{len} vs {}",
            d.length
        );
        let end = (line[100] - line[99]).normalize();
        let angle = end.z.atan2(end.x).abs();
        assert!(
            (angle - std::f32::consts::FRAC_PI_4).abs() < 0.02,
            "{angle}"
        );
        // Wave: displacement along the thin axis only, at most A L.
        let (a, k) = args(Deform::Wave);
        let d = Deformation::new(&a, k, &m, 4).unwrap();
        let mut peak = 0.0f32;
        for p in &pts {
            let t = Vec3::from_array(d.apply(p.to_array(), 2));
            assert_eq!((t.x, t.y), (p.x, p.y));
            peak = peak.max((t.z - p.z).abs());
        }
        assert!(
            peak <= 0.05 * d.length + 1e-5 && peak > 0.04 * d.length,
            "{peak}"
        );
    }
}
