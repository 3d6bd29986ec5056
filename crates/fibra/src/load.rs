//! Loading what every command needs: a model, a yarn type, and the cloth made of both.

use crate::cmd::render::ModelColors;
use crate::knit_args::{is_mesh, knit_colors, KnitArgs};
use anyhow::{bail, Context, Result};
use fibra_io::bcc::{BccFile, CurveType};
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::curve::Parameterization;
use fibra_model::YarnParams;
use std::path::Path;

/// Options shared by the commands that build fibers.
#[derive(clap::Args, Clone, Debug)]
pub struct YarnArgs {
    /// Yarn type: a built-in preset (see `fibra presets`), a Cornell config.txt or a fibra TOML file.
    #[arg(long, default_value = "cotton1")]
    pub yarn: String,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Leave out loop and hair fibers.
    #[arg(long)]
    pub no_flyaways: bool,
}

/// Options for building a cloth from a model.
#[derive(clap::Args, Clone, Debug)]
pub struct ClothArgs {
    #[command(flatten)]
    pub yarn: YarnArgs,
    /// Yarn radius in model units (default: estimated from the model, see `fibra info`).
    #[arg(long, allow_negative_numbers = true)]
    pub yarn_radius: Option<f32>,
    /// Catmull-Rom knot spacing (default: uniform for C0 curves, centripetal for polylines).
    #[arg(long, value_enum)]
    pub parameterization: Option<Param>,
    /// How a garment mesh given as the model is knitted.
    #[command(flatten)]
    pub knit: KnitArgs,
}

impl ClothArgs {
    /// The knot spacing for curves of `kind`: the one asked for, else uniform for Catmull-Rom
    /// (`C0`) files and centripetal for polylines (`PL`), whose points a fiber sweep needs
    /// smoothly joined (a tangent at every point), without the overshoot uniform spacing gives
    /// on uneven points.
    pub fn parameterization_for(&self, kind: CurveType) -> Parameterization {
        match (self.parameterization, kind) {
            (Some(p), _) => p.into(),
            (None, CurveType::CatmullRom) => Parameterization::Uniform,
            (None, CurveType::Polyline) => Parameterization::Centripetal,
        }
    }
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Param {
    Uniform,
    Centripetal,
    Chordal,
}

impl From<Param> for Parameterization {
    fn from(p: Param) -> Self {
        match p {
            Param::Uniform => Parameterization::Uniform,
            Param::Centripetal => Parameterization::Centripetal,
            Param::Chordal => Parameterization::Chordal,
        }
    }
}

/// A fibra-io error as one anyhow error without a cause chain. `IoError`'s message already
/// holds its cause (the OS error, the bad parameter) and the CLI prints chains (`{:#}`), so
/// converting with `?` would print the cause twice, after the path.
pub fn io(e: fibra_io::IoError) -> anyhow::Error {
    anyhow::Error::msg(e.to_string())
}

/// The yarn type named by `args`.
pub fn yarn(args: &YarnArgs) -> Result<YarnParams> {
    let mut p = fibra_io::cornell::load_yarn(&args.yarn).map_err(io)?;
    if args.no_flyaways {
        p.flyaways = false;
    }
    Ok(p)
}

/// A model file as read, or a garment mesh as knitted on load.
pub struct ModelFile {
    pub file: BccFile,
    /// Per-curve colours the model carries (a knit with `--knit-colors`).
    pub colors: ModelColors,
    /// What the knitter made, for a mesh.
    pub knit: Option<KnitInfo>,
}

/// A knitted mesh's description (for `fibra info`) and its yarn radius (the gauge's, or the
/// one given), which the cloth takes instead of estimating one.
pub struct KnitInfo {
    pub about: String,
    pub yarn_radius: f32,
}

/// Read a model file: a yarn-level model, or a garment mesh knitted on load.
pub fn model(path: &Path, args: &ClothArgs) -> Result<ModelFile> {
    if !is_mesh(path) {
        return Ok(ModelFile {
            file: fibra_io::read_model(path).map_err(io)?,
            colors: None,
            knit: None,
        });
    }
    let (mesh, knit, _) = args.knit.knit(path, args.yarn_radius)?;
    let curves = knit.yarns.iter().map(|y| y.points.clone()).collect();
    let colors = (knit.options.coloring != fibra_knit::Coloring::None).then(|| knit_colors(&knit));
    let o = &knit.options;
    let about = format!(
        "mesh             {} triangles, area {:.4}, {} panels (UV islands)\n\
         knit             {}, {} stitches in {} yarns (one per row run), stitch {:.5} x {:.5} model units, yarn radius {:.5}",
        mesh.tris.len(),
        mesh.area(),
        knit.panels.len(),
        o.pattern,
        knit.stitches,
        knit.yarns.len(),
        o.stitch_width,
        o.row_height,
        knit.yarn_radius
    );
    Ok(ModelFile {
        file: args.knit.model_of(&knit, curves),
        colors,
        knit: Some(KnitInfo {
            about,
            yarn_radius: knit.yarn_radius as f32,
        }),
    })
}

/// What a command loads: the model, its cloth, and per-curve colours when the model carries
/// them (a knit with `--knit-colors`).
pub struct Loaded {
    pub model: BccFile,
    pub cloth: Cloth,
    pub colors: ModelColors,
    /// What the knitter made, for a mesh.
    pub knit: Option<KnitInfo>,
}

/// Curves of a model in the form the cloth builder takes.
pub fn raw_curves(m: &BccFile) -> Vec<(bool, &[[f32; 3]])> {
    m.curves
        .iter()
        .map(|c| (c.closed, c.points.as_slice()))
        .collect()
}

/// Refuse control polygons whose segment lengths overflow f32 (coordinates beyond about
/// ±1e19 pass the reader, but every length, frame and fiber made from them would be inf or
/// NaN): say so here, naming the model, rather than at the first exported fiber.
fn check_extent(m: &BccFile, path: &Path) -> Result<()> {
    for (i, c) in m.curves.iter().enumerate() {
        let n = c.points.len();
        let segs = if c.closed { n } else { n.saturating_sub(1) };
        for k in 0..segs {
            let a = glam::Vec3::from_array(c.points[k]);
            let b = glam::Vec3::from_array(c.points[(k + 1) % n]);
            if !(b - a).length().is_finite() {
                bail!(
                    "curve {i} point {k}: the segment's length overflows f32 (coordinates too large): {}",
                    path.display()
                );
            }
        }
    }
    Ok(())
}

/// A cloth from a model file (or a mesh, knitted) and cloth options; warnings go to stderr.
pub fn cloth(path: &Path, args: &ClothArgs) -> Result<Loaded> {
    if let Some(r) = args.yarn_radius {
        if !(r.is_finite() && r > 0.0) {
            bail!("--yarn-radius must be a positive number, got {r}");
        }
    }
    let ModelFile {
        file: m,
        colors,
        knit,
    } = model(path, args)?;
    check_extent(&m, path)?;
    let params = yarn(&args.yarn)?;
    let opts = ClothOptions {
        seed: args.yarn.seed,
        yarn_radius: args.yarn_radius.or(knit.as_ref().map(|k| k.yarn_radius)),
        parameterization: args.parameterization_for(m.curve_type),
    };
    let cloth = Cloth::new(&raw_curves(&m), params, &opts)
        .with_context(|| format!("cannot build the cloth of {}", path.display()))?;
    for w in &cloth.warnings {
        eprintln!("warning: {w}: {}", path.display());
    }
    Ok(Loaded {
        model: m,
        cloth,
        colors,
        knit,
    })
}
