//! `fibra compare REFERENCE TEST [-o error.png]`: mean LDR-FLIP (Andersson et al. 2020) of two
//! PNGs at a fixed viewing condition, and its error map.
//!
//! The number goes to stdout alone (scripts read it); a description goes to stderr. FLIP
//! depends on the pixels per degree of visual angle: the default 67 is FLIP's reference setup
//! (a 0.7 m wide 3840-pixel monitor seen from 0.7 m), so numbers from different machines and
//! image sizes are measured alike. `--stats` adds each image's mean luminance and the fraction
//! of its pixels off the background (what a picture that goes darker or thinner changes).

use anyhow::{bail, Context, Result};
use fibra_flip::{flip, SrgbImage, DEFAULT_PPD};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The reference image (PNG).
    pub reference: PathBuf,
    /// The image to judge against it (PNG, same size).
    pub test: PathBuf,
    /// Pixels per degree of visual angle.
    #[arg(long, default_value_t = DEFAULT_PPD)]
    pub ppd: f32,
    /// Write the FLIP error map (magma: black = no visible difference) to this PNG.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print `FLIP  LUM_REF  LUM_TEST  COVER_REF  COVER_TEST` (tab-separated): mean linear
    /// luminance (Rec. 709) of each image and the fraction of pixels off the renderer's
    /// background (a channel more than 8/255 away).
    #[arg(long)]
    pub stats: bool,
}

/// A channel further than this from the background makes a pixel covered.
const COVER_THRESHOLD: u8 = 8;

/// Mean luminance and covered fraction of an RGBA8 image.
fn stats(rgba: &[u8]) -> (f64, f64) {
    let bg = fibra_gl::frame::background_rgba8();
    (
        fibra_gl::frame::mean_luminance(rgba),
        fibra_gl::frame::foreground_fraction(rgba, bg, COVER_THRESHOLD),
    )
}

fn read(path: &Path) -> Result<(SrgbImage, (f64, f64))> {
    let (w, h, rgba) = fibra_gl::read_png(path)?;
    let img = SrgbImage::from_rgba8(w as usize, h as usize, &rgba)
        .with_context(|| format!("{}", path.display()))?;
    Ok((img, stats(&rgba)))
}

pub fn run(a: Args) -> Result<()> {
    if !(a.ppd.is_finite() && a.ppd > 0.0) {
        bail!("--ppd must be a positive number, got {}", a.ppd);
    }
    let ((r, sr), (t, st)) = (read(&a.reference)?, read(&a.test)?);
    let map = flip(&r, &t, a.ppd)
        .with_context(|| format!("{} vs {}", a.reference.display(), a.test.display()))?;
    if let Some(out) = &a.output {
        fibra_gl::write_png(
            out,
            map.width as u32,
            map.height as u32,
            &map.to_magma_rgba8(),
        )?;
    }
    let mean = map.mean();
    if a.stats {
        println!(
            "{mean:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}",
            sr.0, st.0, sr.1, st.1
        );
        eprintln!(
            "luminance {:.4} vs {:.4} ({:+.1} %), covered {:.4} vs {:.4} ({:+.1} %)",
            st.0,
            sr.0,
            100.0 * (st.0 / sr.0.max(1e-12) - 1.0),
            st.1,
            sr.1,
            100.0 * (st.1 / sr.1.max(1e-12) - 1.0)
        );
    } else {
        println!("{mean:.6}");
    }
    eprintln!(
        "mean FLIP {mean:.4} (LDR-FLIP, {} ppd): {} vs {}",
        a.ppd,
        a.test.display(),
        a.reference.display()
    );
    Ok(())
}
