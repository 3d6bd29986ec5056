//! fibra-knit: yarn-level knitwear laid on a UV-mapped garment mesh, with the embedding that
//! places the same yarns on any deformed copy of the mesh. Plain geometry: no I/O, no GL.
//!
//! How it works, in the order the knitter runs:
//! 1. **Panels** ([`panels`]): every UV island is one garment panel, knitted on its own;
//!    triangles with no area in UV or in space are skipped (counted in a warning).
//! 2. **Stitch coordinates** ([`field`]): on each panel a map to stitch space `(s, r)`, one unit
//!    per stitch width `w` along the course (UV u turned by the course angle) and per row height
//!    `h` across it, sized in world units through each triangle's UV-to-surface Jacobian and
//!    integrated in the least-squares sense, so the gauge holds where the unwrap stretches.
//! 3. **Stitches**: the integer lattice of stitch space. Stitch `(c, k)` occupies
//!    `s ∈ [c, c+1]` in row `k` (centre line `r = k + ½`, its loop reaching 0.84 rows up and
//!    down into the neighbouring rows, as a real loop does); it is knitted when the whole loop's
//!    box (nine points) lies on the panel ([`locate`]). Each row's consecutive stitches form one
//!    run: **one open yarn per run** (a row of a panel, or a part of it where the panel is not
//!    convex), ending at the panel's edge as a cut selvedge; yarns are not joined from row to
//!    row. Rows alternate direction, as a flat knitter works back and forth.
//! 4. **Loops** ([`stitch`]): each stitch is the plain-knit loop of `fibra sample knit`
//!    (Crane's curve with the swatch's fitted constants, in yarn radii: 9 wide, rows 6.3 apart,
//!    legs in front, feet and head behind), scaled to the stitch's cell, with its depth signed
//!    by the pattern: a purl is a knit seen from the back, so its legs lie behind and its feet in
//!    front, and the head of a loop lies on the side opposite the legs of the stitch above that
//!    pass through it. The yarn radius follows from the gauge (`min(w/9, h/6.3)`) unless given.
//! 5. **Embedding** ([`surface`]): each run is sampled densely in stitch space, carried to the
//!    surface, resampled at equal arc length in space (control points every 1.25 yarn radii,
//!    as the swatch), and every control point is stored as (triangle, barycentrics, offset along
//!    the normal). The control points *are* the embedding evaluated on the rest mesh, so a
//!    deformed copy of the mesh (same triangles) re-evaluates them exactly.
//!
//! Limits, said plainly: panels are knitted independently and meet at seams as cut edges
//! (each side's last loop within a stitch of the seam, nothing sewn across it); no shaping
//! (increases, decreases, short rows) follows the panel outline, so a slanted edge is stepped
//! by whole stitches; doubly curved panels keep the gauge only on average (the least-squares map
//! spreads the curvature's distortion).

pub mod checks;
pub mod field;
pub mod locate;
pub mod panels;
pub mod pattern;
pub mod project;
pub mod relax;
pub mod stitch;
pub mod surface;
pub mod surfaces;

use fibra_model::mesh::TriMesh;
use fibra_model::samples::{KNIT_ROW, KNIT_STITCH_LENGTH, KNIT_WIDTH};
use field::{stitch_field, StitchField};
use glam::{DVec2, DVec3};
use locate::Locator;
use pattern::Pattern;
use rayon::prelude::*;
pub use surface::{Embed, Surface};

/// Most control points a knit may have: refused before any work beyond this.
pub const MAX_CONTROL_POINTS: f64 = 1.0e8;
/// Control points per yarn radius of yarn length (the swatch's 1.25 r spacing).
pub const SPACING_RADII: f64 = 1.25;
/// How far a loop reaches above and below its row's centre, in rows (`(h + e)/H` of the loop).
pub const LOOP_REACH_ROWS: f64 =
    (fibra_model::samples::KNIT_H + fibra_model::samples::KNIT_E) / KNIT_ROW;

/// Errors of the knitter: one line each.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum KnitError {
    #[error("{0}")]
    BadMesh(String),
    #[error("{0}")]
    BadOption(String),
    #[error("the knit would have about {estimate:.3e} control points ({stitches:.3e} stitches), over the limit of {limit:.0e}: use a coarser gauge")]
    TooLarge {
        estimate: f64,
        stitches: f64,
        limit: f64,
    },
    #[error("no stitch fits on any panel (the panels are smaller than one stitch: {w} × {h} model units)")]
    NoStitches { w: f64, h: f64 },
}

/// How the yarns are coloured (an index into a palette for each yarn).
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Coloring {
    /// One colour.
    #[default]
    None,
    /// A new colour every `n` rows.
    Stripes(u32),
    /// One colour per panel.
    Panel,
    /// A colour per pattern cell: knit and purl stitches apart, or a chart of palette indices
    /// (`chart[row][column]`, row 0 at the bottom, repeated) when given. Yarns are cut where
    /// the colour changes, as intarsia knitting does.
    Cells(Option<Vec<Vec<u8>>>),
}

/// What to knit and how.
#[derive(Clone, Debug, PartialEq)]
pub struct KnitOptions {
    /// Stitch width, model units.
    pub stitch_width: f64,
    /// Row height, model units.
    pub row_height: f64,
    /// Course direction in UV, degrees from u.
    pub course_angle_deg: f64,
    /// Run courses across this up axis (0 x, 1 y, 2 z) instead of along UV.
    pub course_up: Option<usize>,
    pub pattern: Pattern,
    /// Yarn radius in model units (default: from the gauge).
    pub yarn_radius: Option<f64>,
    pub coloring: Coloring,
    /// Push yarns that come too close apart after the placement ([`relax`]); off by default
    /// (it helps the knit/purl patterns, costs a minute on a whole garment).
    pub relax: bool,
}

impl KnitOptions {
    /// Options for a gauge of `stitches` × `rows` per 10 cm on a mesh in `metres_per_unit`.
    pub fn from_gauge(stitches: f64, rows: f64, metres_per_unit: f64) -> Result<Self, KnitError> {
        if !(stitches.is_finite() && rows.is_finite() && stitches > 0.0 && rows > 0.0) {
            return Err(KnitError::BadOption(format!(
                "the gauge must be two positive numbers of stitches and rows per 10 cm, got {stitches}x{rows}"
            )));
        }
        Ok(KnitOptions {
            stitch_width: 0.1 / stitches / metres_per_unit,
            row_height: 0.1 / rows / metres_per_unit,
            course_angle_deg: 0.0,
            course_up: None,
            pattern: Pattern::built_in("stockinette").expect("built in"),
            yarn_radius: None,
            coloring: Coloring::None,
            relax: false,
        })
    }

    /// The yarn radius: given, or the largest the loop geometry allows at this gauge.
    pub fn radius(&self) -> f64 {
        self.yarn_radius
            .unwrap_or_else(|| (self.stitch_width / KNIT_WIDTH).min(self.row_height / KNIT_ROW))
    }

    fn validate(&self) -> Result<(), KnitError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(self.stitch_width) || !ok(self.row_height) {
            return Err(KnitError::BadOption(format!(
                "stitch width and row height must be positive numbers, got {} and {}",
                self.stitch_width, self.row_height
            )));
        }
        if !self.course_angle_deg.is_finite() {
            return Err(KnitError::BadOption(
                "--course-angle must be a number".into(),
            ));
        }
        if self.yarn_radius.is_some_and(|r| !ok(r)) {
            return Err(KnitError::BadOption(
                "--yarn-radius must be a positive number".into(),
            ));
        }
        Ok(())
    }
}

/// One yarn of the knit: a run of stitches of one row of one panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Yarn {
    /// Control points in model units (Catmull-Rom, open).
    pub points: Vec<[f32; 3]>,
    /// Where each control point sits on the mesh.
    pub embed: Vec<Embed>,
    pub panel: u32,
    pub row: i64,
    /// First and last stitch column (inclusive), in knitting order of the lattice.
    pub columns: (i64, i64),
    /// Palette index of the yarn's colour.
    pub color: u32,
}

/// Per panel figures.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelInfo {
    pub triangles: usize,
    pub area: f64,
    pub stitches: usize,
    pub rows: usize,
    /// Triangles folded over in stitch space (0 for a good unwrap).
    pub flipped: usize,
}

/// A knitted garment.
#[derive(Clone, Debug)]
pub struct Knit {
    pub yarns: Vec<Yarn>,
    pub yarn_radius: f64,
    pub options: KnitOptions,
    pub panels: Vec<PanelInfo>,
    /// Every knitted stitch: (panel, column, row, stitch-space → surface triangle).
    pub stitches: usize,
    pub warnings: Vec<String>,
    /// What the relaxation did (`None` when it was off).
    pub relax: Option<relax::RelaxReport>,
}

/// A knitted panel's stitch space, kept to measure the knit ([`Knit::measure`] and tests).
pub struct PanelSpace {
    pub field: StitchField,
    pub tris: Vec<u32>,
    pub locator: Locator,
}

impl PanelSpace {
    /// Embed the stitch-space point `(s, r)` at offset `z` (model units).
    pub fn embed(&self, s: f64, r: f64, z: f64) -> Option<Embed> {
        let h = self.locator.locate(DVec2::new(s, r))?;
        Some(Embed {
            tri: self.tris[h.tri as usize],
            bary: h.bary.map(|b| b as f32),
            offset: z as f32,
        })
    }

    /// Whether `(s, r)` lies on the panel.
    pub fn contains(&self, s: f64, r: f64) -> bool {
        self.locator.inside(DVec2::new(s, r)).is_some()
    }
}

/// Triangles worth knitting: some area in UV and in space.
fn usable_triangles(mesh: &TriMesh) -> (Vec<bool>, usize) {
    let mut skipped = 0;
    let keep = mesh
        .tris
        .iter()
        .zip(&mesh.uv_tris)
        .map(|(p, u)| {
            let q = p.map(|i| DVec3::from(mesh.positions[i as usize].map(f64::from)));
            let t = u.map(|i| DVec2::from(mesh.uvs[i as usize].map(f64::from)));
            let a3 = (q[1] - q[0]).cross(q[2] - q[0]).length();
            let auv = (t[1] - t[0]).perp_dot(t[2] - t[0]).abs();
            let scale3 = (q[1] - q[0])
                .length_squared()
                .max((q[2] - q[0]).length_squared());
            let scale_uv = (t[1] - t[0])
                .length_squared()
                .max((t[2] - t[0]).length_squared());
            let ok = a3 > 1e-12 * scale3 && auv > 1e-12 * scale_uv && a3 > 0.0 && auv > 0.0;
            skipped += usize::from(!ok);
            ok
        })
        .collect();
    (keep, skipped)
}

/// Stitches a mesh would hold at these options, and the control points (an estimate from
/// the surface area, before any work).
pub fn estimate(mesh: &TriMesh, opts: &KnitOptions) -> (f64, f64) {
    let stitches = mesh.area() / (opts.stitch_width * opts.row_height);
    let per_stitch = KNIT_STITCH_LENGTH / SPACING_RADII;
    (stitches, stitches * per_stitch)
}

/// Knit `mesh` (which must have UVs: see [`project`] otherwise).
pub fn knit(mesh: &TriMesh, opts: &KnitOptions) -> Result<Knit, KnitError> {
    knit_with_spaces(mesh, opts).map(|(k, _)| k)
}

/// [`knit`], also returning each panel's stitch space (to measure the knit).
pub fn knit_with_spaces(
    mesh: &TriMesh,
    opts: &KnitOptions,
) -> Result<(Knit, Vec<PanelSpace>), KnitError> {
    opts.validate()?;
    mesh.validate().map_err(KnitError::BadMesh)?;
    if !mesh.has_uvs() {
        return Err(KnitError::BadMesh(
            "the mesh has no UVs: unwrap it, or pass --project planar|cylindrical|box".into(),
        ));
    }
    let (stitches_est, points_est) = estimate(mesh, opts);
    if points_est.is_nan() || points_est > MAX_CONTROL_POINTS {
        return Err(KnitError::TooLarge {
            estimate: points_est,
            stitches: stitches_est,
            limit: MAX_CONTROL_POINTS,
        });
    }
    let mut warnings = Vec::new();
    let (keep, skipped) = usable_triangles(mesh);
    if skipped > 0 {
        warnings.push(format!(
            "skipped {skipped} degenerate triangles (no area in UV or in space)"
        ));
    }
    let panels = panels::find_panels(mesh, &keep);
    if panels.tris.is_empty() {
        return Err(KnitError::BadMesh(
            "no triangle has area in UV and in space".into(),
        ));
    }
    let radius = opts.radius();
    if let Some(r) = opts.yarn_radius {
        let fit = (opts.stitch_width / KNIT_WIDTH).min(opts.row_height / KNIT_ROW);
        if r > 1.05 * fit {
            warnings.push(format!(
                "yarn radius {r} is thicker than the gauge allows ({fit:.4}): neighbouring yarns will pass through each other"
            ));
        }
    }
    let surface = Surface::new(mesh);
    let course = match opts.course_up {
        Some(axis) => {
            let mut up = DVec3::ZERO;
            up[axis.min(2)] = 1.0;
            field::Course::Up(up)
        }
        None => field::Course::Uv(opts.course_angle_deg.to_radians()),
    };
    let spaces: Vec<PanelSpace> = panels
        .tris
        .par_iter()
        .map(|tris| {
            let field = stitch_field(
                mesh,
                &panels.weld,
                tris,
                course,
                opts.stitch_width,
                opts.row_height,
            );
            let images = field
                .tri_local
                .iter()
                .map(|ids| ids.map(|i| field.sr[i as usize]))
                .collect();
            PanelSpace {
                locator: Locator::new(images),
                field,
                tris: tris.clone(),
            }
        })
        .collect();
    let mut yarns = Vec::new();
    let mut infos = Vec::new();
    let mut total = 0;
    for (pi, space) in spaces.iter().enumerate() {
        let runs = stitch::runs(space, &opts.pattern, &opts.coloring, pi as u32);
        let n_stitches: usize = runs.iter().map(|r| (r.c1 - r.c0 + 1) as usize).sum();
        total += n_stitches;
        let rows = runs
            .iter()
            .map(|r| r.row)
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        if space.field.flipped > 0 {
            warnings.push(format!(
                "panel {pi}: {} triangles fold over in stitch space (a stretched unwrap); stitches there may overlap",
                space.field.flipped
            ));
        }
        infos.push(PanelInfo {
            triangles: space.tris.len(),
            area: space
                .tris
                .iter()
                .map(|&t| {
                    let q = mesh.tris[t as usize]
                        .map(|i| DVec3::from(mesh.positions[i as usize].map(f64::from)));
                    0.5 * (q[1] - q[0]).cross(q[2] - q[0]).length()
                })
                .sum(),
            stitches: n_stitches,
            rows,
            flipped: space.field.flipped,
        });
        let built: Vec<Yarn> = runs
            .par_iter()
            .filter_map(|run| stitch::build_yarn(space, &surface, run, opts, radius))
            .collect();
        yarns.extend(built);
    }
    let relaxed = opts
        .relax
        .then(|| relax::relax(&mut yarns, &surface, radius));
    if yarns.is_empty() {
        return Err(KnitError::NoStitches {
            w: opts.stitch_width,
            h: opts.row_height,
        });
    }
    Ok((
        Knit {
            yarns,
            yarn_radius: radius,
            options: opts.clone(),
            panels: infos,
            stitches: total,
            warnings,
            relax: relaxed,
        },
        spaces,
    ))
}

impl Knit {
    /// Control points in all.
    pub fn control_points(&self) -> usize {
        self.yarns.iter().map(|y| y.points.len()).sum()
    }

    /// The same yarns placed on `deformed` (same triangles as the rest mesh).
    pub fn place_on(&self, deformed: &TriMesh) -> Vec<Vec<[f32; 3]>> {
        let s = Surface::new(deformed);
        self.yarns
            .par_iter()
            .map(|y| y.embed.iter().map(|e| s.eval(e)).collect())
            .collect()
    }
}
