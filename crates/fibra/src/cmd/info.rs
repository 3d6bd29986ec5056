//! `fibra info MODEL`: what a model holds and what fibra would make of it.

use crate::load::{self, ClothArgs};
use anyhow::Result;
use fibra_io::bcc::{BccFile, CurveType};
use fibra_model::cloth::RadiusSource;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The yarn-level model (.bcc, or a text curve file), or a garment mesh to knit.
    pub model: PathBuf,
    #[command(flatten)]
    pub cloth: ClothArgs,
}

/// Segment-length statistics over the raw control polygon.
pub struct SegmentStats {
    pub count: usize,
    pub zero_length: usize,
    pub min: f32,
    pub mean: f32,
    pub max: f32,
    pub total: f64,
}

pub fn segment_stats(m: &BccFile) -> SegmentStats {
    let mut s = SegmentStats {
        count: 0,
        zero_length: 0,
        min: f32::INFINITY,
        mean: 0.0,
        max: 0.0,
        total: 0.0,
    };
    for c in &m.curves {
        let n = c.points.len();
        let segs = if c.closed { n } else { n.saturating_sub(1) };
        for i in 0..segs {
            let (a, b) = (
                glam::Vec3::from_array(c.points[i]),
                glam::Vec3::from_array(c.points[(i + 1) % n]),
            );
            let l = (b - a).length();
            s.count += 1;
            if l == 0.0 {
                s.zero_length += 1;
            }
            s.min = s.min.min(l);
            s.max = s.max.max(l);
            s.total += l as f64;
        }
    }
    s.mean = if s.count > 0 {
        (s.total / s.count as f64) as f32
    } else {
        0.0
    };
    s
}

pub fn run(a: Args) -> Result<()> {
    let load::Loaded {
        model: m,
        cloth,
        knit,
        ..
    } = load::cloth(&a.model, &a.cloth)?;
    let closed = m.curves.iter().filter(|c| c.closed).count();
    let (mut lo, mut hi) = (
        glam::Vec3::splat(f32::INFINITY),
        glam::Vec3::splat(f32::NEG_INFINITY),
    );
    for p in m.curves.iter().flat_map(|c| &c.points) {
        lo = lo.min(glam::Vec3::from_array(*p));
        hi = hi.max(glam::Vec3::from_array(*p));
    }
    let s = segment_stats(&m);
    let axis = ["x", "y", "z"]
        .get(m.up_dimension as usize)
        .copied()
        .unwrap_or("?");
    let kind = match m.curve_type {
        CurveType::CatmullRom => "C0 (uniform Catmull-Rom)",
        CurveType::Polyline => "PL (polyline)",
    };
    println!("model            {}", a.model.display());
    if let Some(k) = knit {
        println!("{}", k.about);
    }
    println!("file info        {:?}", m.info_text());
    println!("curve type       {kind}");
    println!("up axis          {axis} (upDimension {})", m.up_dimension);
    println!("curves           {} ({closed} closed)", m.curves.len());
    println!("control points   {}", m.control_point_count());
    println!(
        "bounding box     [{:.3}, {:.3}, {:.3}] .. [{:.3}, {:.3}, {:.3}]",
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
    );
    println!(
        "size             {:.3} x {:.3} x {:.3}",
        hi.x - lo.x,
        hi.y - lo.y,
        hi.z - lo.z
    );
    println!(
        "segments         {} ({} zero-length)",
        s.count, s.zero_length
    );
    println!(
        "segment length   min {:.4} mean {:.4} max {:.4}",
        s.min, s.mean, s.max
    );
    println!("yarn length      {:.1}", s.total);
    let how = match cloth.radius_source {
        RadiusSource::Given => "given",
        RadiusSource::Estimated => "estimated: half the median distance to the nearest other yarn",
        RadiusSource::YarnUnits => "the yarn type's own: nothing to estimate from",
    };
    println!("yarn radius      {:.4} ({how})", cloth.yarn_radius);
    let p = &cloth.params;
    println!(
        "yarn type        {} ({} plies x {} fibers, scale {:.3} model units per yarn unit)",
        p.name, p.ply_count, p.fibers_per_ply, cloth.yarn_scale
    );
    let step = p.z_step * cloth.yarn_scale;
    let samples: f64 = cloth
        .curves
        .iter()
        .map(|c| (c.length() / step) as f64)
        .sum();
    let fibers = cloth.table.fibers.len() as f64 * cloth.curves.len() as f64;
    println!(
        "full detail      {:.0} fibers, about {:.1} M vertices (sample step {:.4})",
        fibers,
        samples * cloth.table.fibers.len() as f64 / 1e6,
        step
    );
    let data = fibra_gl::yarn_data::YarnData::new(&cloth);
    let core = fibra_gen::core_texture::CoreTextureOptions::default();
    let bytes = fibra_gl::yarn_renderer::gpu_bytes(
        &data,
        core.width,
        core.height,
        cloth.curves.len() as u32,
    );
    println!(
        "GPU memory       {:.2} MB ({} patches; control points {:.2} MB, fiber tables {:.2} MB; + {:.1} MB with a 1024² shadow map)",
        bytes as f64 / 1e6,
        data.patch_count(),
        (data.vertices.len() * 32 + data.indices.len() * 4) as f64 / 1e6,
        (data.fiber_table.len() + data.period_table.len()) as f64 * 4.0 / 1e6,
        1024.0 * 1024.0 * 4.0 / 1e6
    );
    if cloth.curves.len() < m.curves.len() {
        println!("skipped curves   {}", m.curves.len() - cloth.curves.len());
    }
    Ok(())
}
