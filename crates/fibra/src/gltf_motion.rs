//! A glTF animation (morph targets, skinning, node animation) driving a knitted garment.
//!
//! How it works: the still pose of the file (`fibra_io::mesh::read_mesh`) is knitted once, as
//! `fibra knit` would; frame `i` of `n` poses the mesh at `t = t₀ + (t₁ − t₀) · i / (n − 1)`
//! over the span of the file's first animation ([`fibra_io::gltf_pose`]) and moves the knit
//! onto it with `Knit::place_on` (each control point keeps its place on its triangle, as an OBJ
//! sequence does). `--frames` sets `n`; by default one frame per 1/24 s of the span (24 is
//! `--fps`'s default), first and last key included. Every frame's cloth is built with the
//! knit's yarn radius (or `--yarn-radius`).

use crate::animate::Builder;
use crate::animate::{AnimArgs, Motion};
use crate::cmd::sequence::ClothFrames;
use crate::knit_args::knit_colors;
use crate::load::{self, ClothArgs};
use anyhow::{bail, Context, Result};
use fibra_io::gltf_pose::Gltf;
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::mesh::TriMesh;
use std::path::{Path, PathBuf};

struct Posed {
    gltf: Gltf,
    rest: TriMesh,
    knit: fibra_knit::Knit,
    path: PathBuf,
    args: ClothArgs,
    /// Poses each frame from the one before, from the knit on the still pose (temporal
    /// coherence), or from scratch with `--no-coherence`.
    build: Builder,
    span: (f32, f32),
    frames: u64,
}

impl Posed {
    fn time(&self, i: u64) -> f32 {
        let (a, b) = self.span;
        match self.frames {
            0 | 1 => a,
            n => a + (b - a) * (i as f64 / (n - 1) as f64) as f32,
        }
    }
}

impl ClothFrames for Posed {
    fn frames(&self) -> Option<u64> {
        Some(self.frames)
    }
    fn cloth(&mut self, i: u64) -> Result<Option<Cloth>> {
        let t = self.time(i);
        let mesh = self.gltf.mesh_at(Some(t)).map_err(load::io)?;
        let (v0, t0) = (self.rest.positions.len(), self.rest.tris.len());
        let (v, tn) = (mesh.positions.len(), mesh.tris.len());
        if (v, tn) != (v0, t0) || mesh.tris != self.rest.tris {
            bail!(
                "frame {i} (t = {t} s) of {} has {v} vertices and {tn} triangles, the still pose {v0} and {t0}",
                self.path.display()
            );
        }
        let curves = self.knit.place_on(&mesh);
        let m = self.args.knit.model_of(&self.knit, curves);
        self.build.cloth(&m, i).map(Some)
    }
    fn rewind(&mut self) -> bool {
        self.build.rewind()
    }
}

/// Whether `path` is a glTF file (by its extension).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// The motion of an animated glTF garment, or `None` when the file has no animation.
pub fn motion(
    path: &Path,
    args: &ClothArgs,
    anim: &AnimArgs,
    frames: Option<u64>,
) -> Result<Option<Motion>> {
    let gltf = Gltf::open(path).map_err(load::io)?;
    let Some(span) = gltf.span else {
        return Ok(None);
    };
    if anim.animate.is_some() {
        bail!(
            "--animate moves a still model; this glTF file is animated by itself: {}",
            path.display()
        );
    }
    if anim.rest.is_some() {
        bail!("--rest is for yarn-level frames: an animated glTF garment's rest pose is its knit on the still pose");
    }
    let frames = frames.unwrap_or(((span.1 - span.0) as f64 * 24.0).round() as u64 + 1);
    if !(1..=100_000).contains(&frames) {
        bail!("--frames must be 1..=100000, got {frames}");
    }
    let (rest, knit, _) = args.knit.knit(path, args.yarn_radius)?;
    let colors = (knit.options.coloring != fibra_knit::Coloring::None).then(|| knit_colors(&knit));
    let model = args.knit.model_of(&knit, Vec::new());
    let opts = ClothOptions {
        seed: args.yarn.seed,
        yarn_radius: Some(args.yarn_radius.unwrap_or(knit.yarn_radius as f32)),
        parameterization: args.parameterization_for(model.curve_type),
    };
    let params = load::yarn(&args.yarn)?;
    let still = args.knit.model_of(&knit, knit.place_on(&rest));
    let rest_cloth = Cloth::new(&load::raw_curves(&still), params.clone(), &opts)
        .with_context(|| format!("cannot build the still pose of {}", path.display()))?;
    let mut posed = Posed {
        gltf,
        rest,
        knit,
        path: path.to_path_buf(),
        args: args.clone(),
        build: Builder::with(params, opts, &rest_cloth, !anim.no_coherence),
        span,
        frames,
    };
    let first = posed.cloth(0)?.context("frame 0")?;
    Ok(Some(Motion {
        up: model.up_dimension,
        first,
        colors,
        frames: Box::new(posed),
    }))
}
