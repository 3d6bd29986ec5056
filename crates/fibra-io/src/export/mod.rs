//! Streaming fiber exporters: `.obj`, `.ply`, `.bcc` (polyline), `.usda`, Mitsuba 3.
//!
//! How it works: the generator hands fibers one at a time to a [`FiberSink`]: a world-space
//! polyline of at least two points and one radius. Each file sink formats the fiber into a
//! small reusable scratch buffer and writes it straight into a 1 MiB-buffered temporary file
//! ([`crate::atomic::AtomicFile`]), so memory stays flat however large the output grows: a
//! full garment is hundreds of millions of vertices. What a format needs after the bulk (the
//! PLY per-fiber counts, the USD widths and counts) goes to a temporary side file
//! ([`crate::atomic::TempFile`]) that is appended at [`FiberSink::finish`]; counts that a
//! header needs up front (PLY, BCC) are patched in by seeking back. `finish` then renames
//! the file into place; a sink dropped without `finish` leaves neither the target nor a
//! temporary file behind.
//!
//! Every sink rejects an unusable fiber (fewer than two points, a non-finite coordinate, a
//! negative or non-finite radius) with [`IoError::Export`] and never panics. Output bytes
//! depend only on the fibers and the options: the same input gives identical files.
//!
//! Each format's layout is documented field by field in its module: [`obj`], [`ply`],
//! [`bcc_pl`], [`usda`], [`mitsuba`] (with the scene in [`mitsuba_scene`]).

pub mod bcc_pl;
pub mod mitsuba;
pub mod mitsuba_scene;
pub mod obj;
pub mod ply;
mod simple;
mod text;
pub mod usda;

use std::path::{Path, PathBuf};

use crate::IoError;

pub use mitsuba_scene::{FiberBsdf, MitsubaCamera, MitsubaEnvironment, MitsubaOptions};
pub use simple::{CountingSink, MemorySink};

/// Receives fibers one by one and writes them out.
pub trait FiberSink: Send {
    /// One fiber polyline in world space (>= 2 points) with its radius.
    fn fiber(&mut self, points: &[[f32; 3]], radius: f32) -> Result<(), IoError>;
    /// Complete the output (write trailers, patch headers, rename into place).
    fn finish(self: Box<Self>) -> Result<ExportSummary, IoError>;
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ExportSummary {
    /// Fibers written.
    pub fibers: u64,
    /// Vertices written, over all fibers.
    pub vertices: u64,
    /// Bytes written, over all files.
    pub bytes: u64,
    /// The files written, main output first.
    pub files: Vec<PathBuf>,
}

/// Settings shared by all exporters.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// The up axis of the world: 0 = X, 1 = Y, 2 = Z (BCC `upDimension`, USD `upAxis`).
    pub up_dimension: u8,
    /// Metres per world unit, for USD `metersPerUnit`. The yarn models' units look like
    /// centimetres (reference §5.2), hence the default 0.01.
    pub meters_per_unit: f64,
    /// A provenance line written into each file's header or comments (BCC keeps 39 bytes).
    pub info: String,
    /// The Mitsuba 3 scene written beside a Mitsuba curve file.
    pub mitsuba: MitsubaOptions,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            up_dimension: 1,
            meters_per_unit: 0.01,
            info: String::from("fibra"),
            mitsuba: MitsubaOptions::default(),
        }
    }
}

impl ExportOptions {
    /// Checks the options that every format uses; `path` is named in the error.
    pub fn validate(&self, path: &Path) -> Result<(), IoError> {
        if self.up_dimension > 2 {
            let why = format!("up_dimension {} is not 0, 1 or 2", self.up_dimension);
            return Err(IoError::Export {
                path: path.to_path_buf(),
                why,
            });
        }
        if !(self.meters_per_unit.is_finite() && self.meters_per_unit > 0.0) {
            let why = format!(
                "meters_per_unit {} is not a positive number",
                self.meters_per_unit
            );
            return Err(IoError::Export {
                path: path.to_path_buf(),
                why,
            });
        }
        Ok(())
    }
}

/// The output formats, chosen from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// Wavefront OBJ: `v` lines and one `l` polyline record per fiber.
    Obj,
    /// Binary little-endian PLY: a vertex element with radius and a curve element of counts.
    Ply,
    /// Cem Yuksel's Binary Curve Collection with curve type "PL" (polyline).
    Bcc,
    /// A USD ASCII stage with one linear `BasisCurves` prim.
    Usda,
    /// A Mitsuba 3 `linearcurve` file (`.txt`) and a scene (`.xml`) beside it.
    Mitsuba,
}

impl ExportFormat {
    /// The format named by the path's extension (case-insensitive): `.obj`, `.ply`, `.bcc`,
    /// `.usda`, or `.txt`/`.xml` for Mitsuba 3 (the curve file and its scene share a stem).
    pub fn from_path(path: &Path) -> Result<Self, IoError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("obj") => Ok(ExportFormat::Obj),
            Some("ply") => Ok(ExportFormat::Ply),
            Some("bcc") => Ok(ExportFormat::Bcc),
            Some("usda") => Ok(ExportFormat::Usda),
            Some("txt") | Some("xml") => Ok(ExportFormat::Mitsuba),
            other => Err(IoError::UnknownFormat {
                path: path.to_path_buf(),
                ext: other.unwrap_or("").to_string(),
            }),
        }
    }
}

/// Opens the sink for `path`, its format chosen by [`ExportFormat::from_path`].
pub fn open_sink(path: &Path, opts: &ExportOptions) -> Result<Box<dyn FiberSink>, IoError> {
    let format = ExportFormat::from_path(path)?;
    opts.validate(path)?;
    Ok(match format {
        ExportFormat::Obj => Box::new(obj::ObjSink::create(path, opts)?),
        ExportFormat::Ply => Box::new(ply::PlySink::create(path, opts)?),
        ExportFormat::Bcc => Box::new(bcc_pl::BccPlSink::create(path, opts)?),
        ExportFormat::Usda => Box::new(usda::UsdaSink::create(path, opts)?),
        ExportFormat::Mitsuba => Box::new(mitsuba::MitsubaSink::create(path, opts)?),
    })
}

/// Why a fiber cannot be exported, or `None` when it can.
pub fn fiber_problem(points: &[[f32; 3]], radius: f32) -> Option<String> {
    if points.len() < 2 {
        return Some(format!(
            "has {} point(s), at least 2 are needed",
            points.len()
        ));
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        let p = points[i];
        return Some(format!(
            "point {i} ({}, {}, {}) is not finite",
            p[0], p[1], p[2]
        ));
    }
    if !(radius.is_finite() && radius >= 0.0) {
        return Some(format!("radius {radius} is not a finite number >= 0"));
    }
    None
}

/// Checks fiber number `index` (0-based) for a sink writing `path`.
pub(crate) fn check_fiber(
    path: &Path,
    index: u64,
    points: &[[f32; 3]],
    radius: f32,
) -> Result<(), IoError> {
    match fiber_problem(points, radius) {
        None => Ok(()),
        Some(why) => Err(IoError::Export {
            path: path.to_path_buf(),
            why: format!("fiber {index} {why}"),
        }),
    }
}

/// An axis-aligned box grown over fiber tubes (points padded by the radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: [f32; 3],
    /// Largest corner.
    pub max: [f32; 3],
}

impl Bounds {
    /// The empty box (min > max), which [`Bounds::add_fiber`] grows.
    pub const EMPTY: Bounds = Bounds {
        min: [f32::INFINITY; 3],
        max: [f32::NEG_INFINITY; 3],
    };

    /// Whether nothing was added.
    pub fn is_empty(&self) -> bool {
        self.min[0] > self.max[0]
    }

    /// Grows the box to hold every point padded by `radius` on each axis.
    pub fn add_fiber(&mut self, points: &[[f32; 3]], radius: f32) {
        for p in points {
            for ((lo, hi), c) in self.min.iter_mut().zip(self.max.iter_mut()).zip(p) {
                *lo = lo.min(c - radius);
                *hi = hi.max(c + radius);
            }
        }
    }
}

/// Common streaming bookkeeping: counts, and the path used in error messages.
#[derive(Debug)]
pub(crate) struct Tally {
    pub(crate) path: PathBuf,
    pub(crate) fibers: u64,
    pub(crate) vertices: u64,
}

impl Tally {
    pub(crate) fn new(path: &Path) -> Self {
        Tally {
            path: path.to_path_buf(),
            fibers: 0,
            vertices: 0,
        }
    }

    /// Validates the next fiber; on success counts it.
    pub(crate) fn accept(&mut self, points: &[[f32; 3]], radius: f32) -> Result<(), IoError> {
        check_fiber(&self.path, self.fibers, points, radius)?;
        self.fibers += 1;
        self.vertices += points.len() as u64;
        Ok(())
    }

    /// An OS error while writing this sink's output.
    pub(crate) fn write_error(&self, e: std::io::Error) -> IoError {
        IoError::os("cannot write", &self.path, e)
    }

    pub(crate) fn summary(&self, bytes: u64, files: Vec<PathBuf>) -> ExportSummary {
        ExportSummary {
            fibers: self.fibers,
            vertices: self.vertices,
            bytes,
            files,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_extensions() {
        let f = |p: &str| ExportFormat::from_path(Path::new(p));
        assert_eq!(f("a/b.obj").ok(), Some(ExportFormat::Obj));
        assert_eq!(f("B.PLY").ok(), Some(ExportFormat::Ply));
        assert_eq!(f("x.bcc").ok(), Some(ExportFormat::Bcc));
        assert_eq!(f("x.usda").ok(), Some(ExportFormat::Usda));
        assert_eq!(f("x.txt").ok(), Some(ExportFormat::Mitsuba));
        assert_eq!(f("x.xml").ok(), Some(ExportFormat::Mitsuba));
        for bad in ["x.usd", "x", "x.obj.gz"] {
            assert!(
                matches!(f(bad), Err(IoError::UnknownFormat { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn bad_fibers_are_named() {
        assert!(fiber_problem(&[[0.0; 3], [1.0; 3]], 0.1).is_none());
        assert!(fiber_problem(&[[0.0; 3]], 0.1).is_some_and(|w| w.contains("1 point")));
        assert!(fiber_problem(&[], 0.1).is_some());
        let nan = fiber_problem(&[[0.0; 3], [0.0, f32::NAN, 0.0]], 0.1);
        assert!(nan.is_some_and(|w| w.contains("point 1")));
        assert!(fiber_problem(&[[0.0; 3], [f32::INFINITY, 0.0, 0.0]], 0.1).is_some());
        assert!(fiber_problem(&[[0.0; 3], [1.0; 3]], -0.1).is_some());
        assert!(fiber_problem(&[[0.0; 3], [1.0; 3]], f32::NAN).is_some());
        let err = check_fiber(Path::new("o.ply"), 7, &[[0.0; 3]], 0.1).expect_err("bad");
        assert!(err.to_string().starts_with("fiber 7 has 1 point"));
        assert!(err.to_string().ends_with("o.ply"));
    }

    #[test]
    fn options_are_checked() {
        let p = Path::new("o.obj");
        assert!(ExportOptions::default().validate(p).is_ok());
        let up = ExportOptions {
            up_dimension: 3,
            ..ExportOptions::default()
        };
        assert!(up.validate(p).is_err());
        let mpu = ExportOptions {
            meters_per_unit: 0.0,
            ..ExportOptions::default()
        };
        assert!(mpu.validate(p).is_err());
    }

    #[test]
    fn bounds_pad_by_radius() {
        let mut b = Bounds::EMPTY;
        assert!(b.is_empty());
        b.add_fiber(&[[0.0, 1.0, 2.0], [1.0, -1.0, 2.0]], 0.5);
        assert!(!b.is_empty());
        assert_eq!(b.min, [-0.5, -1.5, 1.5]);
        assert_eq!(b.max, [1.5, 1.5, 2.5]);
    }
}
