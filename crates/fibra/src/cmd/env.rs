//! `fibra env`: an environment as fibra sees it (rotated, scaled), written to a file, and its
//! split into lights and a remainder; with `--ambient-table`, the fiber-level ambient table of
//! yarn types, timed (docs/lighting.md).

use crate::env_args::EnvArgs;
use anyhow::{bail, Result};
use fibra_model::yarn::FiberTable;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Write the environment (rotation and scale baked in) as OpenEXR, linear radiance: the
    /// file for Mitsuba's `envmap`.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Compute the ambient table of these yarn types (presets, Cornell configs or TOML files;
    /// `all`: every preset) and print its time and size.
    #[arg(long, value_name = "YARN", num_args = 1..)]
    pub ambient_table: Vec<String>,
    /// Seed of the yarn types' fiber tables.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

pub fn run(a: Args) -> Result<()> {
    if a.env.env.is_none() && a.ambient_table.is_empty() {
        bail!("nothing to do: give --env FILE|builtin:NAME and/or --ambient-table YARN");
    }
    if let Some(out) = &a.output {
        if a.env.env.is_none() {
            bail!("-o needs --env FILE|builtin:NAME");
        }
        if !crate::hdr_out::is_exr(out) {
            bail!("the environment is written as .exr: {}", out.display());
        }
    }
    if let Some(env) = a.env.environment()? {
        let (w, h, _) = env.equirect();
        println!(
            "environment {} ({w}x{h}, rotated {}°, scale {})",
            env.name(),
            env.rotation_deg(),
            env.scale()
        );
        let s = fibra_light::split(&env, a.env.env_lights as usize, glam::Mat3::IDENTITY);
        println!(
            "floor luminance {:.4}; {} lights (toward the light, +Y up; irradiance at normal incidence):",
            s.floor_luminance,
            s.lights.len()
        );
        for (i, l) in s.lights.iter().enumerate() {
            let d = l.direction;
            let e = l.irradiance;
            println!(
                "  {i:>2}  ({:+.3}, {:+.3}, {:+.3})  ({:.4}, {:.4}, {:.4})",
                d.x, d.y, d.z, e.x, e.y, e.z
            );
        }
        let up = s.remainder.irradiance(glam::Vec3::Y);
        let down = s.remainder.irradiance(-glam::Vec3::Y);
        println!(
            "remainder (order-2 SH) irradiance: up ({:.4}, {:.4}, {:.4}), down ({:.4}, {:.4}, {:.4})",
            up.x, up.y, up.z, down.x, down.y, down.z
        );
        if let Some(out) = &a.output {
            env.write_exr(out)?;
            println!("wrote {}", out.display());
        }
    }
    let names: Vec<String> = if a.ambient_table.iter().any(|n| n == "all") {
        fibra_model::presets::all_presets()
            .into_iter()
            .map(|p| p.name)
            .collect()
    } else {
        a.ambient_table.clone()
    };
    if !names.is_empty() {
        let opts = fibra_gen::AmbientTableOptions::default();
        println!(
            "ambient table: {}x{}x{} cells (r, azimuth, polar), {} rays a cell, straight yarn of {} radii; {} threads",
            opts.radial_bins,
            opts.azimuth_bins,
            opts.polar_bins,
            opts.rays_per_cell,
            opts.length_radii,
            std::thread::available_parallelism().map_or(1, |n| n.get())
        );
    }
    for name in names {
        let p = fibra_io::cornell::load_yarn(&name).map_err(crate::load::io)?;
        let table = FiberTable::new(&p, a.seed);
        let opts = fibra_gen::AmbientTableOptions::default();
        let cpu0 = cpu_seconds();
        let t0 = Instant::now();
        let geom = fibra_gen::ambient_table::YarnGeometry::new(&p, &table, opts.length_radii);
        let (segments, bytes) = (geom.segments.len(), geom.bytes());
        drop(geom);
        let t = fibra_gen::compute_ambient_table(&p, &table, a.seed, &opts);
        let wall = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu0;
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len().max(1) as f32;
        println!(
            "  {:<11} {:>7.2} s wall, {:>7.2} s CPU; {} fiber capsules ({:.1} MB with their grid, while computing); table {} bytes (RG8); mean V {:.3}",
            p.name,
            wall,
            cpu,
            segments,
            bytes as f64 / 1e6,
            t.gpu_bytes(),
            mean(&t.visibility)
        );
    }
    Ok(())
}

/// User + system CPU seconds of this process so far (getrusage).
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage fills the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } == 0;
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    if ok {
        tv(u.ru_utime) + tv(u.ru_stime)
    } else {
        0.0
    }
}
