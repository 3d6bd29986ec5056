//! Where the frames of a sequence go: a PNG sequence, an EXR sequence, an animated GIF or an
//! H.264 MP4, picked by the output's extension.
//!
//! How it works:
//! - An EXR sequence (`out/%04d.exr`) is like a PNG sequence, each frame linear radiance
//!   (RGBA32F, see [`crate::hdr_out::exr_bytes`]) from a float target, written atomically.
//! - A PNG sequence (`out/%04d.png`, printf-style `%d` / `%0Nd`) writes each frame at once, by
//!   its absolute frame number (so the parts of a job split with `--frame-range` join), each
//!   atomically (temporary name, renamed when complete). An interrupted run keeps every frame
//!   finished so far.
//! - A GIF is encoded in-process by the `gif` crate (pure Rust; NeuQuant palette per frame) into
//!   a hidden temporary file beside the target, renamed when the last frame is in.
//! - An MP4 is encoded by Debian's `ffmpeg` (libx264, yuv420p, `+faststart`, so browsers play
//!   it), run as a subprocess that reads raw RGBA frames on its stdin and writes a hidden
//!   temporary file beside the target, renamed when ffmpeg has finished successfully.
//! - A writer dropped before [`FrameWriter::finish`] (an error, Ctrl-C) kills the encoder and
//!   removes its temporary file: no half-written video is ever left.

use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The Debian package that provides the MP4 encoder.
pub const FFMPEG_PACKAGE: &str = "ffmpeg";

/// What kind of output a path names.
#[derive(Clone, Debug, PartialEq)]
pub enum OutputKind {
    /// One PNG (a still).
    Png,
    /// A PNG per frame: the path holds a printf pattern (`%04d`).
    PngSequence,
    /// A linear-radiance OpenEXR per frame: the path holds a printf pattern (`%04d`).
    ExrSequence,
    Gif,
    Mp4,
}

impl OutputKind {
    pub fn of(path: &Path) -> Result<OutputKind> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") if frame_pattern(path).is_some() => Ok(OutputKind::PngSequence),
            Some("png") => Ok(OutputKind::Png),
            Some("exr") if frame_pattern(path).is_some() => Ok(OutputKind::ExrSequence),
            Some("gif") => Ok(OutputKind::Gif),
            Some("mp4") => Ok(OutputKind::Mp4),
            _ => bail!(
                "the output must be .png, a PNG or EXR sequence such as out/%04d.png, .gif or .mp4: {}",
                path.display()
            ),
        }
    }

    /// A rough size of `frames` frames of `width × height` in this format, bytes, on the high
    /// side (refusing a job that would fit is better than filling the disk): PNG at most the
    /// raw RGBA (deflate never grows incompressible data by more than a few bytes per block),
    /// GIF one byte per pixel (8-bit indices before LZW), H.264 at CRF 18 0.1 byte per pixel
    /// (measured on fibra's frames: about 0.02).
    pub fn estimate_bytes(&self, width: u32, height: u32, frames: u64) -> u64 {
        let px = width as u64 * height as u64;
        let per_frame = match self {
            OutputKind::Png | OutputKind::PngSequence => px * 4 + 1024,
            // 16 bytes a pixel before the (lossless) compression.
            OutputKind::ExrSequence => px * 16 + 1024,
            OutputKind::Gif => px + 1024,
            OutputKind::Mp4 => px / 10 + 1024,
        };
        per_frame * frames + 64 * 1024
    }
}

/// The printf conversion in a path's file name: (prefix, zero-pad width, suffix), for `%d`,
/// `%Nd` and `%0Nd` (one conversion; `%%` is a literal percent).
pub fn frame_pattern(path: &Path) -> Option<(String, usize, String)> {
    let s = path.to_string_lossy();
    let bytes = s.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            if bytes.get(i + 1) == Some(&b'%') {
                i += 2;
                continue;
            }
            let mut j = i + 1;
            while j < bytes.len() && bytes[j].is_ascii_digit() {
                j += 1;
            }
            if bytes.get(j) == Some(&b'd') {
                let width = s[i + 1..j].parse::<usize>().unwrap_or(0);
                return Some((
                    s[..i].replace("%%", "%"),
                    width,
                    s[j + 1..].replace("%%", "%"),
                ));
            }
        }
        i += 1;
    }
    None
}

/// The path of frame `n` of a pattern from [`frame_pattern`].
pub fn pattern_path(p: &(String, usize, String), n: u64) -> PathBuf {
    PathBuf::from(format!("{}{:0w$}{}", p.0, n, p.2, w = p.1))
}

/// A hidden temporary name beside `path`.
fn temporary(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .with_context(|| format!("not a file path: {}", path.display()))?;
    Ok(path.with_file_name(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

enum Encoder {
    Png(PathBuf),
    PngSequence((String, usize, String)),
    ExrSequence((String, usize, String)),
    Gif {
        tmp: PathBuf,
        encoder: Option<gif::Encoder<std::io::BufWriter<std::fs::File>>>,
        delay_cs: u16,
    },
    Mp4 {
        tmp: PathBuf,
        child: Option<Child>,
    },
}

/// Takes frames one by one and writes them to the output.
pub struct FrameWriter {
    out: PathBuf,
    width: u32,
    height: u32,
    encoder: Encoder,
    written: u64,
    finished: bool,
}

impl FrameWriter {
    /// Open the output `out` for frames of `width × height` at `fps` frames per second.
    pub fn create(out: &Path, width: u32, height: u32, fps: f32) -> Result<FrameWriter> {
        if !(fps.is_finite() && fps > 0.0 && fps <= 240.0) {
            bail!("--fps must be a number in (0, 240], got {fps}");
        }
        let kind = OutputKind::of(out)?;
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                bail!("the output folder does not exist: {}", dir.display());
            }
        }
        let encoder = match kind {
            OutputKind::Png => Encoder::Png(out.to_path_buf()),
            OutputKind::PngSequence => Encoder::PngSequence(
                frame_pattern(out).context("a PNG sequence needs a %d pattern")?,
            ),
            OutputKind::ExrSequence => Encoder::ExrSequence(
                frame_pattern(out).context("an EXR sequence needs a %d pattern")?,
            ),
            OutputKind::Gif => {
                if width > u16::MAX as u32 || height > u16::MAX as u32 {
                    bail!("a GIF is at most 65535 pixels wide and high");
                }
                let tmp = temporary(out)?;
                let file = std::fs::File::create(&tmp)
                    .with_context(|| format!("cannot create {}", out.display()))?;
                let mut enc = gif::Encoder::new(
                    std::io::BufWriter::new(file),
                    width as u16,
                    height as u16,
                    &[],
                );
                let set = enc.as_mut().map(|e| e.set_repeat(gif::Repeat::Infinite));
                if let Err(e) = set {
                    let _ = std::fs::remove_file(&tmp);
                    bail!("cannot write {}: {e}", out.display());
                }
                Encoder::Gif {
                    tmp,
                    encoder: enc.ok(),
                    // GIF delays are in hundredths of a second.
                    delay_cs: (100.0 / fps).round().clamp(2.0, 65535.0) as u16,
                }
            }
            OutputKind::Mp4 => {
                // yuv420p halves the chroma resolution: both sides must be even.
                if width % 2 == 1 || height % 2 == 1 {
                    bail!(
                        "an MP4 (H.264 yuv420p) needs an even width and height, got {width}x{height}"
                    );
                }
                let tmp = temporary(out)?;
                let mut cmd = Command::new("ffmpeg");
                // Its own process group: a terminal's Ctrl-C reaches fibra alone, which stops
                // between frames and removes the temporary file, instead of ffmpeg finishing
                // a truncated video.
                #[cfg(unix)]
                std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
                let child = cmd
                    .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
                    .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
                    .args(["-s", &format!("{width}x{height}")])
                    .args(["-framerate", &format!("{fps}")])
                    .args(["-i", "pipe:0"])
                    .args(["-c:v", "libx264", "-preset", "medium", "-crf", "18"])
                    .args(["-pix_fmt", "yuv420p", "-movflags", "+faststart"])
                    .args(["-threads", "1", "-f", "mp4"])
                    .arg(&tmp)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn();
                let child = match child {
                    Ok(c) => c,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
                        "MP4 output needs ffmpeg, not found on PATH: install the Debian package `{FFMPEG_PACKAGE}` (scripts/test.sh does)"
                    ),
                    Err(e) => bail!("cannot start ffmpeg: {e}"),
                };
                Encoder::Mp4 {
                    tmp,
                    child: Some(child),
                }
            }
        };
        Ok(FrameWriter {
            out: out.to_path_buf(),
            width,
            height,
            encoder,
            written: 0,
            finished: false,
        })
    }

    /// Add frame number `n` (RGBA8, top row first).
    pub fn frame(&mut self, n: u64, rgba: &[u8]) -> Result<()> {
        let (w, h) = (self.width, self.height);
        match &mut self.encoder {
            Encoder::Png(p) => {
                if self.written > 0 {
                    bail!(
                        "a sequence needs a PNG pattern such as out/%04d.png, or a .gif or .mp4: {}",
                        p.display()
                    );
                }
                fibra_gl::write_png(p, w, h, rgba)?;
            }
            Encoder::PngSequence(pat) => {
                fibra_gl::write_png(&pattern_path(pat, n), w, h, rgba)?;
            }
            Encoder::ExrSequence(_) => {
                bail!("an EXR sequence takes linear frames, not RGBA8")
            }
            Encoder::Gif {
                encoder, delay_cs, ..
            } => {
                let mut px = rgba.to_vec();
                // Speed 10: the gif crate's default trade of palette quality for time.
                let mut f = gif::Frame::from_rgba_speed(w as u16, h as u16, &mut px, 10);
                f.delay = *delay_cs;
                encoder
                    .as_mut()
                    .context("GIF encoder closed")?
                    .write_frame(&f)
                    .with_context(|| format!("cannot write {}", self.out.display()))?;
            }
            Encoder::Mp4 { child, .. } => {
                let c = child.as_mut().context("ffmpeg closed")?;
                let stdin = c.stdin.as_mut().context("ffmpeg stdin closed")?;
                if stdin.write_all(rgba).is_err() {
                    let why = ffmpeg_failure(child.take());
                    bail!("ffmpeg failed on {}: {why}", self.out.display());
                }
            }
        }
        self.written += 1;
        Ok(())
    }

    /// Whether this writer takes linear float frames ([`FrameWriter::frame_linear`]).
    pub fn wants_linear(&self) -> bool {
        matches!(self.encoder, Encoder::ExrSequence(_))
    }

    /// Add frame number `n` of an EXR sequence: linear RGBA floats (top row first), RGB × `scale`.
    pub fn frame_linear(&mut self, n: u64, linear: &[f32], scale: f32) -> Result<()> {
        let Encoder::ExrSequence(pat) = &self.encoder else {
            bail!("only an EXR sequence takes linear frames");
        };
        let path = pattern_path(pat, n);
        let bytes = crate::hdr_out::exr_bytes(self.width, self.height, linear, scale)?;
        fibra_io::atomic::write_atomic(&path, &bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        self.written += 1;
        Ok(())
    }

    /// Complete the output: close the encoder and rename the temporary file onto the target.
    pub fn finish(mut self) -> Result<u64> {
        let out = self.out.clone();
        match &mut self.encoder {
            Encoder::Png(_) | Encoder::PngSequence(_) | Encoder::ExrSequence(_) => {}
            Encoder::Gif { tmp, encoder, .. } => {
                let enc = encoder.take().context("GIF encoder closed")?;
                let file = enc
                    .into_inner()
                    .and_then(|w| w.into_inner().map_err(|e| e.into_error()))
                    .with_context(|| format!("cannot write {}", out.display()))?;
                file.sync_all()
                    .with_context(|| format!("cannot write {}", out.display()))?;
                std::fs::rename(&*tmp, &out)
                    .with_context(|| format!("cannot write {}", out.display()))?;
            }
            Encoder::Mp4 { tmp, child } => {
                let mut c = child.take().context("ffmpeg closed")?;
                drop(c.stdin.take());
                let result = c.wait_with_output().context("ffmpeg did not finish")?;
                if !result.status.success() {
                    let msg = String::from_utf8_lossy(&result.stderr);
                    bail!(
                        "ffmpeg failed on {}: {}",
                        out.display(),
                        first_line(&msg, result.status)
                    );
                }
                std::fs::rename(&*tmp, &out)
                    .with_context(|| format!("cannot write {}", out.display()))?;
            }
        }
        self.finished = true;
        Ok(self.written)
    }
}

fn first_line(msg: &str, status: std::process::ExitStatus) -> String {
    msg.lines()
        .find(|l| !l.trim().is_empty())
        .map_or_else(|| format!("{status}"), |l| l.trim().to_string())
}

/// Why ffmpeg stopped taking frames: its first error line.
fn ffmpeg_failure(child: Option<Child>) -> String {
    let Some(mut c) = child else {
        return "ffmpeg closed".into();
    };
    drop(c.stdin.take());
    match c.wait_with_output() {
        Ok(o) => first_line(&String::from_utf8_lossy(&o.stderr), o.status),
        Err(e) => e.to_string(),
    }
}

impl Drop for FrameWriter {
    fn drop(&mut self) {
        if self.finished {
            return;
        }
        match &mut self.encoder {
            Encoder::Gif { tmp, encoder, .. } => {
                drop(encoder.take());
                let _ = std::fs::remove_file(&*tmp);
            }
            Encoder::Mp4 { tmp, child } => {
                if let Some(mut c) = child.take() {
                    let _ = c.kill();
                    let _ = c.wait();
                }
                let _ = std::fs::remove_file(&*tmp);
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns() {
        let p = frame_pattern(Path::new("out/%04d.png")).unwrap();
        assert_eq!(pattern_path(&p, 7), PathBuf::from("out/0007.png"));
        let p = frame_pattern(Path::new("a%%b_%d.png")).unwrap();
        assert_eq!(pattern_path(&p, 12), PathBuf::from("a%b_12.png"));
        assert!(frame_pattern(Path::new("out.png")).is_none());
        assert!(frame_pattern(Path::new("100%.png")).is_none());
    }
}
