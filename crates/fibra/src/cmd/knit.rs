//! `fibra knit MESH -o OUT.bcc`: knit a UV-mapped garment mesh into a yarn-level model.

use crate::knit_args::{knit_colors, KnitArgs};
use anyhow::{bail, Result};
use fibra_knit::checks;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The garment: .obj, .gltf or .glb with UVs, or builtin:plane|cylinder|sphere|torus.
    pub mesh: PathBuf,
    /// The yarn-level model to write: .bcc, or .txt (fibra's text curves).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub knit: KnitArgs,
    /// Yarn radius in model units (default: the largest the gauge allows).
    #[arg(long, allow_negative_numbers = true)]
    pub yarn_radius: Option<f32>,
    /// Place the knit on this deformed copy of the mesh (same triangles) instead.
    #[arg(long)]
    pub deformed: Option<PathBuf>,
    /// Where to write the per-yarn colours (default: beside the output, `.colors.txt`), with
    /// --knit-colors.
    #[arg(long)]
    pub colors_out: Option<PathBuf>,
    /// Measure the knit: closest approach of yarns, gauge, surface distance, coverage.
    #[arg(long)]
    pub report: bool,
}

pub fn run(a: Args) -> Result<()> {
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("bcc") | Some("txt")) {
        bail!(
            "the output must be a .bcc or .txt file: {}",
            a.output.display()
        );
    }
    if let Some(r) = a.yarn_radius {
        if !(r.is_finite() && r > 0.0) {
            bail!("--yarn-radius must be a positive number, got {r}");
        }
    }
    let start = Instant::now();
    let (mesh, knit, spaces) = a.knit.knit(&a.mesh, a.yarn_radius)?;
    let knit_s = start.elapsed().as_secs_f64();
    let curves = match &a.deformed {
        Some(d) => {
            let def = a.knit.mesh(d)?;
            fibra_knit::surface::same_topology(&mesh, &def)
                .map_err(|e| anyhow::anyhow!("{e}: {}", d.display()))?;
            knit.place_on(&def)
        }
        None => knit.yarns.iter().map(|y| y.points.clone()).collect(),
    };
    let file = a.knit.model_of(&knit, curves);
    if ext.as_deref() == Some("txt") {
        fibra_io::text_curves::write_text_curves(&a.output, &file).map_err(crate::load::io)?;
    } else {
        fibra_io::bcc::write_bcc(&a.output, &file).map_err(crate::load::io)?;
    }
    let colored = knit.options.coloring != fibra_knit::Coloring::None;
    if colored || a.colors_out.is_some() {
        let path = a
            .colors_out
            .clone()
            .unwrap_or_else(|| a.output.with_extension("colors.txt"));
        let mut text =
            String::from("# fibra knit: one sRGB colour per yarn (fibra render --colors)\n");
        for c in knit_colors(&knit) {
            text.push_str(&format!("{:.4} {:.4} {:.4}\n", c[0], c[1], c[2]));
        }
        fibra_io::atomic::write_atomic(&path, text.as_bytes()).map_err(crate::load::io)?;
        eprintln!(
            "wrote {} (colours, {} yarns)",
            path.display(),
            knit.yarns.len()
        );
    }
    let o = &knit.options;
    eprintln!(
        "wrote {}: {} panels, {} stitches, {} yarns, {} control points; {} at {:.4} x {:.4} model units per stitch, yarn radius {:.5} ({:.2} s)",
        a.output.display(),
        knit.panels.len(),
        knit.stitches,
        knit.yarns.len(),
        knit.control_points(),
        o.pattern,
        o.stitch_width,
        o.row_height,
        knit.yarn_radius,
        knit_s
    );
    if let Some(r) = &knit.relax {
        eprintln!(
            "relaxed: closest control points {:.3} -> {:.3} yarn radii ({} points moved, {} iterations)",
            r.before, r.after, r.moved, r.iterations
        );
    }
    if a.report {
        report(&mesh, &knit, &spaces);
    }
    Ok(())
}

/// The knit's measurements, on stdout.
fn report(
    mesh: &fibra_model::mesh::TriMesh,
    knit: &fibra_knit::Knit,
    spaces: &[fibra_knit::PanelSpace],
) {
    let contact = checks::contact_distances(knit);
    println!("closest other yarn (yarn radii)   {contact}");
    let surf = checks::surface_distances(mesh, knit);
    println!("distance to the mesh (yarn radii) {surf}");
    let (ws, hs) = checks::gauge(mesh, knit, spaces, 0.10);
    let frac = |v: &[f64], want: f64| {
        v.iter()
            .filter(|&&x| (x / want - 1.0).abs() <= 0.10)
            .count() as f64
            / v.len().max(1) as f64
    };
    println!(
        "gauge (unwrap stretch < 10 %)     {} stitches: width within 10 % on {:.1} %, height on {:.1} %",
        ws.len(),
        100.0 * frac(&ws, knit.options.stitch_width),
        100.0 * frac(&hs, knit.options.row_height)
    );
    let cov = checks::centroid_distances(mesh, knit, spaces);
    let w = knit.options.stitch_width;
    let far = cov.iter().filter(|&&d| d > w).count();
    println!(
        "coverage                          {} of {} triangle centroids farther than one stitch from a yarn (max {:.2} stitches)",
        far,
        cov.len(),
        cov.iter().copied().fold(0.0, f64::max) / w
    );
    for (i, p) in knit.panels.iter().enumerate() {
        println!(
            "panel {i:<3} {:>6} triangles {:>8.4} area {:>7} stitches {:>4} rows{}",
            p.triangles,
            p.area,
            p.stitches,
            p.rows,
            if p.flipped > 0 {
                format!(" ({} folded triangles)", p.flipped)
            } else {
                String::new()
            }
        );
    }
}
