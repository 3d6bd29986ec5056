//! USD ASCII (`.usda`) fiber export: one stage holding one linear `BasisCurves` prim.
//!
//! Layout (USD's text syntax; the schema is UsdGeomBasisCurves):
//! ```text
//! #usda 1.0
//! (
//!     defaultPrim = "Fibers"
//!     doc = "fibra fibers: INFO"
//!     metersPerUnit = 0.01            ExportOptions::meters_per_unit
//!     upAxis = "Y"                    "Y" or "Z"; up_dimension 0 (X) is written as "Y" (USD
//! )                                   knows no X-up stage) and the doc string says so
//!
//! def BasisCurves "Fibers"
//! {
//!     uniform token type = "linear"       straight segments between vertices
//!     uniform token wrap = "nonperiodic"  open curves
//!     point3f[] points = [(x, y, z), ...]  every fiber's vertices, fiber after fiber
//!     float[] widths = [w, ...] (          one per vertex, w = 2·radius (USD widths are
//!         interpolation = "vertex"         diameters)
//!     )
//!     int[] curveVertexCounts = [n, ...]   vertices per fiber, in order
//!     float3[] extent = [(min), (max)]     the points' box padded by each radius
//! }
//! ```
//! How it works: attribute order within a prim is free in USD, so the points stream straight
//! into the file while the widths and counts stream into two side files; [`FiberSink::finish`]
//! closes the points array, appends both side files and the extent, and renames the file into
//! place. One line of text is written per fiber in each array.

use std::io::Write;
use std::path::Path;

use super::text::{one_line, Fmt};
use super::{Bounds, ExportOptions, ExportSummary, FiberSink, Tally};
use crate::atomic::{AtomicFile, TempFile};
use crate::IoError;

/// The name of the curves prim (and the stage's default prim).
pub const PRIM_NAME: &str = "Fibers";

/// Streams fibers into a `.usda` file.
pub struct UsdaSink {
    file: AtomicFile,
    widths: TempFile,
    counts: TempFile,
    tally: Tally,
    bounds: Bounds,
    fmt: Fmt,
    scratch: Vec<u8>,
}

/// `s` as the inside of a USD double-quoted string.
fn usd_string(s: &str) -> String {
    one_line(s).replace('\\', "\\\\").replace('"', "\\\"")
}

/// The stage metadata and the prim's opening lines, up to the open `points` array.
fn opening(opts: &ExportOptions) -> String {
    let (axis, note) = match opts.up_dimension {
        2 => ("Z", ""),
        1 => ("Y", ""),
        _ => (
            "Y",
            " (the source was X-up, which USD cannot say: upAxis is Y)",
        ),
    };
    format!(
        "#usda 1.0\n(\n    defaultPrim = \"{PRIM_NAME}\"\n    doc = \"fibra fibers: {}{note}\"\n    \
         metersPerUnit = {}\n    upAxis = \"{axis}\"\n)\n\ndef BasisCurves \"{PRIM_NAME}\"\n{{\n    \
         uniform token type = \"linear\"\n    uniform token wrap = \"nonperiodic\"\n    \
         point3f[] points = [\n",
        usd_string(&opts.info),
        opts.meters_per_unit,
    )
}

impl UsdaSink {
    /// Starts writing `path` (under a temporary name until [`FiberSink::finish`]).
    pub fn create(path: &Path, opts: &ExportOptions) -> Result<Self, IoError> {
        opts.validate(path)?;
        let mut file = AtomicFile::create(path)?;
        let widths = file.side_file("widths")?;
        let counts = file.side_file("counts")?;
        let tally = Tally::new(path);
        file.writer()
            .write_all(opening(opts).as_bytes())
            .map_err(|e| tally.write_error(e))?;
        Ok(UsdaSink {
            file,
            widths,
            counts,
            tally,
            bounds: Bounds::EMPTY,
            fmt: Fmt::default(),
            scratch: Vec::with_capacity(1 << 16),
        })
    }

    /// Writes the scratch buffer to a side file.
    fn to_side(side: &mut TempFile, bytes: &[u8]) -> Result<(), IoError> {
        let path = side.path().to_path_buf();
        side.writer()
            .write_all(bytes)
            .map_err(|e| IoError::os("cannot write", path, e))
    }
}

/// Array element separator before fiber number `index` (0-based): nothing before the first,
/// otherwise `,` and a new line.
fn separator(index: u64) -> &'static [u8] {
    if index == 0 {
        b"        "
    } else {
        b",\n        "
    }
}

impl FiberSink for UsdaSink {
    fn fiber(&mut self, points: &[[f32; 3]], radius: f32) -> Result<(), IoError> {
        let index = self.tally.fibers;
        self.tally.accept(points, radius)?;
        self.bounds.add_fiber(points, radius);
        let (out, fmt) = (&mut self.scratch, &mut self.fmt);
        // Points: one line per fiber.
        out.clear();
        out.extend_from_slice(separator(index));
        for (i, p) in points.iter().enumerate() {
            out.extend_from_slice(if i == 0 { b"(" } else { b", (" });
            fmt.f32(out, p[0]);
            out.extend_from_slice(b", ");
            fmt.f32(out, p[1]);
            out.extend_from_slice(b", ");
            fmt.f32(out, p[2]);
            out.push(b')');
        }
        self.file
            .writer()
            .write_all(out)
            .map_err(|e| self.tally.write_error(e))?;
        // Widths: the same shape, w = 2·radius per vertex.
        out.clear();
        out.extend_from_slice(separator(index));
        let mut width = Vec::with_capacity(16);
        fmt.f32(&mut width, 2.0 * radius);
        width.extend_from_slice(b", ");
        for _ in points {
            out.extend_from_slice(&width);
        }
        out.truncate(out.len() - 2);
        Self::to_side(&mut self.widths, out)?;
        // Counts: one line per fiber as well (short lines parse as fast as long ones).
        out.clear();
        out.extend_from_slice(separator(index));
        fmt.u64(out, points.len() as u64);
        Self::to_side(&mut self.counts, out)
    }

    fn finish(self: Box<Self>) -> Result<ExportSummary, IoError> {
        let mut this = *self;
        let path = this.tally.path.clone();
        let w = this.file.writer();
        w.write_all(b"\n    ]\n    float[] widths = [\n")
            .map_err(|e| this.tally.write_error(e))?;
        this.widths.copy_into(this.file.writer(), &path)?;
        let counts_open = b"\n    ] (\n        interpolation = \"vertex\"\n    )\n    \
                            int[] curveVertexCounts = [\n";
        let w = this.file.writer();
        w.write_all(counts_open)
            .map_err(|e| this.tally.write_error(e))?;
        this.counts.copy_into(this.file.writer(), &path)?;
        let tail = closing(&this.bounds, &mut this.fmt);
        this.file
            .writer()
            .write_all(&tail)
            .map_err(|e| this.tally.write_error(e))?;
        let bytes = this.file.commit()?;
        Ok(this.tally.summary(bytes, vec![path]))
    }
}

/// Closes the counts array, writes the extent (zeros when empty) and closes the prim.
fn closing(bounds: &Bounds, fmt: &mut Fmt) -> Vec<u8> {
    let (min, max) = match bounds.is_empty() {
        true => ([0.0; 3], [0.0; 3]),
        false => (bounds.min, bounds.max),
    };
    let mut out = b"\n    ]\n    float3[] extent = [".to_vec();
    for (i, corner) in [min, max].iter().enumerate() {
        out.extend_from_slice(if i == 0 { b"(" } else { b", (" });
        for (k, v) in corner.iter().enumerate() {
            if k > 0 {
                out.extend_from_slice(b", ");
            }
            fmt.f32(&mut out, *v);
        }
        out.push(b')');
    }
    out.extend_from_slice(b"]\n}\n");
    out
}

/// Streams an animation into one `.usda` file: the same `BasisCurves` prim with its points
/// (and its extent) time-sampled, one sample per frame, so Blender and Houdini play it.
///
/// ```text
/// (   ... the still stage's metadata, and
///     startTimeCode = A   endTimeCode = B   timeCodesPerSecond = fps   framesPerSecond = fps )
/// def BasisCurves "Fibers" {
///     point3f[] points.timeSamples = {
///         A: [(x, y, z), ...],           one array per frame, in the still layout
///         ...
///     }
///     float[] widths = [...] (interpolation = "vertex")     from the first frame: every frame
///     int[] curveVertexCounts = [...]                         must have the same fibers and
///     float3[] extent.timeSamples = { A: [(min), (max)], ... }  vertex counts
/// }
/// ```
/// How it works: frames arrive in order ([`UsdaAnimSink::begin_frame`], the fibers,
/// [`UsdaAnimSink::end_frame`]); points stream into the file, the first frame's widths and
/// counts into side files, and every later frame is checked against the first frame's counts
/// (one clear error naming the frame and the fiber). [`UsdaAnimSink::finish`] closes the
/// samples, appends widths, counts and the per-frame extents, and renames the file into place;
/// an error or an interruption before that leaves no file.
pub struct UsdaAnimSink {
    file: AtomicFile,
    widths: TempFile,
    counts: TempFile,
    tally: Tally,
    fmt: Fmt,
    scratch: Vec<u8>,
    /// Vertices of each fiber of the first frame.
    first_counts: Vec<usize>,
    /// The frame being written: its time code, fibers so far and bounds.
    frame: Option<(u64, usize, Bounds)>,
    frames: u64,
    extents: Vec<(u64, Bounds)>,
}

impl UsdaAnimSink {
    /// Starts writing `path` for the frames `start ..= end` played at `fps`.
    pub fn create(
        path: &Path,
        opts: &ExportOptions,
        start: u64,
        end: u64,
        fps: f32,
    ) -> Result<Self, IoError> {
        opts.validate(path)?;
        if !(fps.is_finite() && fps > 0.0) || end < start {
            return Err(IoError::Export {
                path: path.to_path_buf(),
                why: format!("an animation needs fps > 0 and frames in order (fps {fps}, frames {start}..={end})"),
            });
        }
        let mut file = AtomicFile::create(path)?;
        let widths = file.side_file("widths")?;
        let counts = file.side_file("counts")?;
        let tally = Tally::new(path);
        let still = opening(opts);
        let mut fmt = Fmt::default();
        let mut rate = Vec::new();
        fmt.f32(&mut rate, fps);
        let rate = String::from_utf8_lossy(&rate).into_owned();
        let head = still
            .replacen(
                "\n)\n\ndef",
                &format!(
                    "\n    startTimeCode = {start}\n    endTimeCode = {end}\n    \
                     timeCodesPerSecond = {rate}\n    framesPerSecond = {rate}\n)\n\ndef"
                ),
                1,
            )
            .replacen(
                "point3f[] points = [\n",
                "point3f[] points.timeSamples = {\n",
                1,
            );
        file.writer()
            .write_all(head.as_bytes())
            .map_err(|e| tally.write_error(e))?;
        Ok(UsdaAnimSink {
            file,
            widths,
            counts,
            tally,
            fmt,
            scratch: Vec::with_capacity(1 << 16),
            first_counts: Vec::new(),
            frame: None,
            frames: 0,
            extents: Vec::new(),
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), IoError> {
        let r = self.file.writer().write_all(bytes);
        r.map_err(|e| self.tally.write_error(e))
    }

    /// Opens the points sample of time code `time` (after the last frame's).
    pub fn begin_frame(&mut self, time: u64) -> Result<(), IoError> {
        if self.frame.is_some() || self.extents.last().is_some_and(|(t, _)| *t >= time) {
            return Err(IoError::Export {
                path: self.tally.path.clone(),
                why: format!("frame {time} out of order"),
            });
        }
        let mut head = Vec::new();
        head.extend_from_slice(if self.frames == 0 {
            b"        "
        } else {
            b",\n        "
        });
        self.fmt.u64(&mut head, time);
        head.extend_from_slice(b": [\n");
        self.write(&head)?;
        self.frame = Some((time, 0, Bounds::EMPTY));
        Ok(())
    }

    /// One fiber of the open frame.
    pub fn fiber(&mut self, points: &[[f32; 3]], radius: f32) -> Result<(), IoError> {
        let Some((time, index, mut bounds)) = self.frame else {
            return Err(IoError::Export {
                path: self.tally.path.clone(),
                why: "a fiber outside a frame".into(),
            });
        };
        let first = self.frames == 0;
        if !first && self.first_counts.get(index) != Some(&points.len()) {
            return Err(IoError::Export {
                path: self.tally.path.clone(),
                why: format!(
                    "frame {time}: fiber {index} has {} vertices, the first frame's {} (time samples need the same fibers in every frame)",
                    points.len(),
                    self.first_counts.get(index).map_or("none".into(), |n| n.to_string())
                ),
            });
        }
        self.tally.accept(points, radius)?;
        bounds.add_fiber(points, radius);
        self.frame = Some((time, index + 1, bounds));
        let mut out = std::mem::take(&mut self.scratch);
        out.clear();
        out.extend_from_slice(if index == 0 {
            b"            "
        } else {
            b",\n            "
        });
        for (i, p) in points.iter().enumerate() {
            out.extend_from_slice(if i == 0 { b"(" } else { b", (" });
            for (k, v) in p.iter().enumerate() {
                if k > 0 {
                    out.extend_from_slice(b", ");
                }
                self.fmt.f32(&mut out, *v);
            }
            out.push(b')');
        }
        let written = self.write(&out);
        if written.is_ok() && first {
            self.first_counts.push(points.len());
            out.clear();
            out.extend_from_slice(separator(index as u64));
            let mut width = Vec::with_capacity(16);
            self.fmt.f32(&mut width, 2.0 * radius);
            width.extend_from_slice(b", ");
            for _ in points {
                out.extend_from_slice(&width);
            }
            out.truncate(out.len() - 2);
            UsdaSink::to_side(&mut self.widths, &out)?;
            out.clear();
            out.extend_from_slice(separator(index as u64));
            self.fmt.u64(&mut out, points.len() as u64);
            UsdaSink::to_side(&mut self.counts, &out)?;
        }
        self.scratch = out;
        written
    }

    /// Closes the open frame (it must have as many fibers as the first).
    pub fn end_frame(&mut self) -> Result<(), IoError> {
        let Some((time, fibers, bounds)) = self.frame.take() else {
            return Err(IoError::Export {
                path: self.tally.path.clone(),
                why: "no frame to end".into(),
            });
        };
        if self.frames > 0 && fibers != self.first_counts.len() {
            return Err(IoError::Export {
                path: self.tally.path.clone(),
                why: format!(
                    "frame {time} has {fibers} fibers, the first frame {}",
                    self.first_counts.len()
                ),
            });
        }
        self.write(b"\n        ]")?;
        self.extents.push((time, bounds));
        self.frames += 1;
        Ok(())
    }

    /// Completes the file: widths, counts and extents after the samples, then renamed into
    /// place. Fibers and vertices in the summary are over all frames.
    pub fn finish(mut self) -> Result<ExportSummary, IoError> {
        if self.frame.is_some() || self.frames == 0 {
            return Err(IoError::Export {
                path: self.tally.path.clone(),
                why: "an animation needs at least one complete frame".into(),
            });
        }
        let path = self.tally.path.clone();
        self.write(b"\n    }\n    float[] widths = [\n")?;
        self.widths.copy_into(self.file.writer(), &path)?;
        self.write(
            b"\n    ] (\n        interpolation = \"vertex\"\n    )\n    int[] curveVertexCounts = [\n",
        )?;
        self.counts.copy_into(self.file.writer(), &path)?;
        let mut out = b"\n    ]\n    float3[] extent.timeSamples = {\n".to_vec();
        for (k, (time, b)) in self.extents.iter().enumerate() {
            let (min, max) = if b.is_empty() {
                ([0.0; 3], [0.0; 3])
            } else {
                (b.min, b.max)
            };
            out.extend_from_slice(if k == 0 { b"        " } else { b",\n        " });
            self.fmt.u64(&mut out, *time);
            out.extend_from_slice(b": [");
            for (i, corner) in [min, max].iter().enumerate() {
                out.extend_from_slice(if i == 0 { b"(" } else { b", (" });
                for (j, v) in corner.iter().enumerate() {
                    if j > 0 {
                        out.extend_from_slice(b", ");
                    }
                    self.fmt.f32(&mut out, *v);
                }
                out.push(b')');
            }
            out.push(b']');
        }
        out.extend_from_slice(b"\n    }\n}\n");
        self.write(&out)?;
        let bytes = self.file.commit()?;
        Ok(self.tally.summary(bytes, vec![path]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_animation_is_one_stage_with_time_sampled_points() {
        let dir = std::env::temp_dir().join(format!("fibra_usda_anim_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.usda");
        let mut s = UsdaAnimSink::create(&path, &ExportOptions::default(), 3, 4, 24.0).unwrap();
        for (t, dx) in [(3u64, 0.0f32), (4, 0.5)] {
            s.begin_frame(t).unwrap();
            s.fiber(&[[dx, 0.0, 0.0], [dx + 1.0, 0.0, 0.0]], 0.1)
                .unwrap();
            s.fiber(&[[0.0, dx, 0.0], [0.0, 1.0, 0.0], [0.0, 2.0, 0.0]], 0.1)
                .unwrap();
            s.end_frame().unwrap();
        }
        let summary = s.finish().unwrap();
        assert_eq!((summary.fibers, summary.vertices), (4, 10));
        let text = std::fs::read_to_string(&path).unwrap();
        for want in [
            "startTimeCode = 3\n",
            "endTimeCode = 4\n",
            "timeCodesPerSecond = 24\n",
            "point3f[] points.timeSamples = {\n        3: [\n            (0, 0, 0), (1, 0, 0)",
            "        4: [\n            (0.5, 0, 0), (1.5, 0, 0)",
            "int[] curveVertexCounts = [\n        2,\n        3\n    ]",
            "float3[] extent.timeSamples = {\n        3: [",
        ] {
            assert!(text.contains(want), "missing {want:?} in\n{text}");
        }
        // A later frame with other vertex counts is refused and leaves no file.
        let bad = dir.join("b.usda");
        let mut s = UsdaAnimSink::create(&bad, &ExportOptions::default(), 0, 1, 24.0).unwrap();
        s.begin_frame(0).unwrap();
        s.fiber(&[[0.0; 3], [1.0, 0.0, 0.0]], 0.1).unwrap();
        s.end_frame().unwrap();
        s.begin_frame(1).unwrap();
        let e = s
            .fiber(&[[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], 0.1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("frame 1: fiber 0 has 3 vertices, the first frame's 2"),
            "{e}"
        );
        drop(s);
        assert!(!bad.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn doc_strings_are_escaped_and_x_up_is_noted() {
        let opts = ExportOptions {
            up_dimension: 0,
            info: "a \"quoted\"\nline \\ here".into(),
            ..ExportOptions::default()
        };
        let text = opening(&opts);
        assert!(text.contains("doc = \"fibra fibers: a \\\"quoted\\\" line \\\\ here (the source"));
        assert!(text.contains("upAxis = \"Y\""));
        assert!(text.contains("metersPerUnit = 0.01\n"));
        let z = opening(&ExportOptions {
            up_dimension: 2,
            ..ExportOptions::default()
        });
        assert!(z.contains("upAxis = \"Z\"") && !z.contains("X-up"));
    }
}
