//! fibra-model: plain data and math for fiber-level cloth. No I/O, no GL.
//!
//! - [`curve`]: Catmull-Rom and cubic Hermite yarn curves, arc length, and rotation-minimizing
//!   frames (the yarn-space → world-space map of seed §4–6).
//! - [`yarn`]: the procedural yarn model of Zhao et al. 2016 as pure functions, one file per
//!   equation group, each the twin of a GLSL function of the same name in `shaders/yarn/`.
//! - [`mesh`]: a triangle mesh with a UV unwrap, the garment a knit is laid on.
//! - [`params`] and [`presets`]: the model's parameters and the nine fitted presets.
//! - [`material`]: the fiber material both renderers read, with measured defaults per yarn.
//! - [`gpu`]: `#[repr(C)]` mirrors of the structs the renderer uploads.

pub mod cloth;
pub mod curve;
pub mod material;
pub mod mesh;
pub mod params;
pub mod presets;
pub mod samples;
pub mod scale;
pub mod yarn;

pub use params::{Gaussian, YarnParams};

/// Errors of the model crate.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    /// A yarn parameter is out of its domain: the field and what is wrong.
    #[error("yarn parameter `{0}` {1}")]
    BadParam(&'static str, String),
    /// A curve cannot be built: which curve and why.
    #[error("curve {index}: {why}")]
    BadCurve { index: usize, why: String },
}
