//! Knitting a garment mesh on load: the options every model-taking command shares, and the
//! step from a mesh file to a yarn-level model (what `fibra knit` writes, and what `render`,
//! `view`, `generate`, `reference` and `info` build their cloth from when given a mesh).

use anyhow::{bail, Context, Result};
use fibra_io::bcc::{BccFile, RawCurve};
use fibra_knit::pattern::Pattern;
use fibra_knit::project::{project, Projection};
use fibra_knit::surfaces::BuiltIn;
use fibra_knit::{Coloring, Knit, KnitOptions, PanelSpace};
use fibra_model::mesh::TriMesh;
use std::path::Path;

/// How to knit a mesh (used when a command is given a `.obj`, `.gltf` or `.glb` file).
#[derive(clap::Args, Clone, Debug)]
pub struct KnitArgs {
    /// Knitting gauge: stitches x rows per 10 cm.
    #[arg(long, default_value = "22x30", value_parser = parse_gauge)]
    pub gauge: (f64, f64),
    /// The mesh's length unit.
    #[arg(long, value_enum, default_value = "m")]
    pub units: Units,
    /// Stitch width in model units (overrides --gauge; give --row-height with it).
    #[arg(long, requires = "row_height")]
    pub stitch_width: Option<f64>,
    /// Row height in model units (overrides --gauge; give --stitch-width with it).
    #[arg(long, requires = "stitch_width")]
    pub row_height: Option<f64>,
    /// Course (row) direction, degrees from the UV u axis.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub course_angle: f64,
    /// Run courses horizontally (across --up) on every panel, whatever the UV layout; the
    /// default runs them along UV u (turned by --course-angle).
    #[arg(long)]
    pub course_up: bool,
    /// Stitch pattern: stockinette, reverse, garter, rib1x1, rib2x2, seed, or a file of
    /// k/p rows (a chart: top line = top row).
    #[arg(long, default_value = "stockinette")]
    pub pattern: String,
    /// After the placement, push yarns that come too close apart along the normal (helps the
    /// knit/purl patterns: garter, rib; about a minute on a whole garment).
    #[arg(long)]
    pub relax: bool,
    /// Make UVs for a mesh that has none: planar, cylindrical or box projection.
    #[arg(long, value_enum)]
    pub project: Option<ProjectArg>,
    /// The mesh's up axis (for projections and the camera).
    #[arg(long, value_enum, default_value = "y")]
    pub up: Axis,
    /// Colour the yarns: a stripe every --stripe-rows rows, one colour per panel, or per
    /// pattern cell (knit and purl apart, or by --color-chart); cycles the palette.
    #[arg(long, value_enum, default_value = "none")]
    pub knit_colors: KnitColors,
    /// Rows per stripe with --knit-colors stripes.
    #[arg(long, default_value_t = 4)]
    pub stripe_rows: u32,
    /// A chart of palette indices 0-9 per stitch (top line = top row), for --knit-colors cells.
    #[arg(long)]
    pub color_chart: Option<std::path::PathBuf>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Units {
    M,
    Cm,
    Mm,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum ProjectArg {
    Planar,
    Cylindrical,
    Box,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Axis {
    X,
    Y,
    Z,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum KnitColors {
    None,
    Stripes,
    Panel,
    Cells,
}

fn parse_gauge(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected STITCHESxROWS per 10 cm, e.g. 22x30, got {s:?}"))?;
    let n = |t: &str| t.trim().parse::<f64>().map_err(|e| format!("{t:?}: {e}"));
    // Out-of-range numbers are refused later, as one line ([`KnitOptions::from_gauge`]).
    Ok((n(a)?, n(b)?))
}

/// fibra's default yarn palette, for knit colours (the renderer's own).
pub use crate::cmd::render::PALETTE;

/// A built-in surface name given as a model: `builtin:plane`, `builtin:cylinder`, ….
pub fn builtin_surface(path: &Path) -> Option<BuiltIn> {
    path.to_str()?
        .strip_prefix("builtin:")
        .and_then(BuiltIn::from_name)
}

/// Whether a model path names a mesh to knit (a mesh file or a built-in surface).
pub fn is_mesh(path: &Path) -> bool {
    builtin_surface(path).is_some() || fibra_io::mesh::is_mesh_path(path)
}

impl KnitArgs {
    fn up_index(&self) -> u8 {
        match self.up {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The knitter's options, with the yarn radius the cloth was given.
    pub fn options(&self, yarn_radius: Option<f32>) -> Result<KnitOptions> {
        let metres = match self.units {
            Units::M => 1.0,
            Units::Cm => 0.01,
            Units::Mm => 0.001,
        };
        let mut o = KnitOptions::from_gauge(self.gauge.0, self.gauge.1, metres)?;
        if let (Some(w), Some(h)) = (self.stitch_width, self.row_height) {
            if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
                bail!("--stitch-width and --row-height must be positive numbers, got {w} and {h}");
            }
            o.stitch_width = w;
            o.row_height = h;
        }
        o.course_angle_deg = self.course_angle;
        o.course_up = self.course_up.then(|| usize::from(self.up_index()));
        o.pattern = match Pattern::built_in(&self.pattern) {
            Some(p) => p,
            None => {
                let p = Path::new(&self.pattern);
                if !p.is_file() {
                    bail!(
                        "--pattern `{}` is neither a built-in pattern ({}) nor a file",
                        self.pattern,
                        fibra_knit::pattern::BUILT_IN.join(", ")
                    );
                }
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("cannot read the pattern: {}", p.display()))?;
                text.parse::<Pattern>()
                    .map_err(|e| anyhow::anyhow!("{e}: {}", p.display()))?
            }
        };
        o.yarn_radius = yarn_radius.map(f64::from);
        o.relax = self.relax;
        o.coloring = match self.knit_colors {
            KnitColors::None => Coloring::None,
            KnitColors::Stripes => {
                if self.stripe_rows == 0 {
                    bail!("--stripe-rows must be at least 1");
                }
                Coloring::Stripes(self.stripe_rows)
            }
            KnitColors::Panel => Coloring::Panel,
            KnitColors::Cells => Coloring::Cells(match &self.color_chart {
                Some(p) => Some(read_chart(p)?),
                None => None,
            }),
        };
        if self.color_chart.is_some() && self.knit_colors != KnitColors::Cells {
            bail!("--color-chart goes with --knit-colors cells");
        }
        Ok(o)
    }

    /// Read (or make) the mesh named by `path`, with UVs.
    pub fn mesh(&self, path: &Path) -> Result<TriMesh> {
        let mut mesh = match builtin_surface(path) {
            Some(b) => b.mesh(64),
            None => fibra_io::mesh::read_mesh(path).map_err(crate::load::io)?,
        };
        if let Some(how) = self.project {
            let how = match how {
                ProjectArg::Planar => Projection::Planar,
                ProjectArg::Cylindrical => Projection::Cylindrical,
                ProjectArg::Box => Projection::Box,
            };
            project(&mut mesh, how, usize::from(self.up_index()));
        } else if !mesh.has_uvs() {
            bail!(
                "the mesh has no UVs: unwrap it, or pass --project planar|cylindrical|box: {}",
                path.display()
            );
        }
        Ok(mesh)
    }

    /// Knit the mesh named by `path`; warnings go to stderr. Also each panel's stitch space,
    /// which measuring the knit needs (`fibra knit --report`).
    pub fn knit(
        &self,
        path: &Path,
        yarn_radius: Option<f32>,
    ) -> Result<(TriMesh, Knit, Vec<PanelSpace>)> {
        let mesh = self.mesh(path)?;
        let opts = self.options(yarn_radius)?;
        let (knit, spaces) = fibra_knit::knit_with_spaces(&mesh, &opts)
            .map_err(|e| anyhow::anyhow!("cannot knit the mesh: {e}: {}", path.display()))?;
        for w in &knit.warnings {
            eprintln!("warning: {w}: {}", path.display());
        }
        Ok((mesh, knit, spaces))
    }

    /// A knit as a yarn-level model (uniform Catmull-Rom curves, the mesh's up axis).
    pub fn model_of(&self, knit: &Knit, curves: Vec<Vec<[f32; 3]>>) -> BccFile {
        let mut f = BccFile::new(
            curves
                .into_iter()
                .map(|points| RawCurve {
                    closed: false,
                    points,
                })
                .collect(),
            &format!(
                "fibra knit {} {:.0}x{:.0}",
                knit.options.pattern.name, self.gauge.0, self.gauge.1
            ),
        );
        f.up_dimension = self.up_index();
        f
    }
}

/// The colour of every yarn of a knit, from the palette.
pub fn knit_colors(knit: &Knit) -> Vec<[f32; 3]> {
    knit.yarns
        .iter()
        .map(|y| PALETTE[y.color as usize % PALETTE.len()])
        .collect()
}

/// A chart of palette indices: lines of digits, top line = top row.
fn read_chart(path: &Path) -> Result<Vec<Vec<u8>>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the colour chart: {}", path.display()))?;
    fibra_knit::pattern::parse_chart(&text, "colour chart", |c| {
        c.to_digit(10)
            .map(|d| d as u8)
            .ok_or_else(|| format!("`{c}` is not a palette index 0-9"))
    })
    .map_err(|e| anyhow::anyhow!("{e}: {}", path.display()))
}
