//! `fibra`: fiber-level cloth from yarn-level models.
//!
//! Subcommands: `generate` (every fiber of a model to a file), `yarn` (one straight yarn),
//! `info`, `presets`, `sample` (built-in knit and weave models), `render` (the GPU renderer: a still, or a sequence to PNGs, GIF or MP4). Errors print one line and exit
//! with status 1; progress and timings go to stderr.

mod animate;
mod camera_path;
mod cmd;
mod disk;
mod env_args;
mod hdr_out;
mod knit_args;
mod load;
mod progress;
mod tonemap;
mod video;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "fibra",
    version,
    about = "Fiber-level cloth from yarn-level models: generate, export, render."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write every fiber of every yarn of a model as world-space polylines.
    Generate(cmd::generate::Args),
    /// Write one straight yarn along +z, as the Cornell generator does.
    Yarn(cmd::yarn::Args),
    /// Describe a model: curves, control points, bounds, segment lengths, yarn radius.
    Info(cmd::info::Args),
    /// List the built-in fitted yarn presets.
    Presets(cmd::presets::Args),
    /// Knit a UV-mapped garment mesh (.obj, .gltf, .glb) into a yarn-level model.
    Knit(cmd::knit::Args),
    /// Write a built-in procedural yarn-level model (a knit swatch or a plain weave).
    Sample(cmd::sample::Args),
    /// Render a model (default: the built-in knit sample) with the real-time GPU renderer to a PNG.
    Render(cmd::render::Args),
    /// Reference render of the full fiber geometry: path traced by Mitsuba 3, or `--exact`.
    Reference(cmd::reference::Args),
    /// Mean FLIP (perceptual difference) of two PNGs, and the error map.
    Compare(cmd::compare::Args),
    /// An environment light: write it (.exr), print its lights and remainder; time the
    /// fiber-level ambient table of yarn types.
    Env(cmd::env::Args),
    /// Open a window with the cloth and every yarn parameter live (default: the knit sample).
    #[cfg(feature = "viewer")]
    View(cmd::view::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Generate(a) => cmd::generate::run(a),
        Command::Yarn(a) => cmd::yarn::run(a),
        Command::Info(a) => cmd::info::run(a),
        Command::Presets(a) => cmd::presets::run(a),
        Command::Sample(a) => cmd::sample::run(a),
        Command::Knit(a) => cmd::knit::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Reference(a) => cmd::reference::run(a),
        Command::Compare(a) => cmd::compare::run(a),
        Command::Env(a) => cmd::env::run(a),
        #[cfg(feature = "viewer")]
        Command::View(a) => cmd::view::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
