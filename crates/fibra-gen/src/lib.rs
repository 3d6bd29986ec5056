//! fibra-gen: CPU generation of fiber-level geometry.
//!
//! How it works: for each yarn curve the generator first samples the curve once
//! ([`sampling::CurveSamples`]: position, rotation-minimizing frame and yarn-space z at every
//! sample, spaced `z_step` yarn units apart), then sweeps every fiber of the yarn type along
//! those samples with [`fibra_model::yarn::fiber_point_in_yarn`] and maps the points to world
//! space. Fibers are independent, so a window of them is built in parallel with rayon, and the
//! finished polylines are handed to the sink in a fixed order (curve, ply, fiber, outermost
//! first): the output is byte-identical whatever the thread count. The window is sized so that
//! at most about 64 MiB of vertices are in flight: memory does not grow with the output.
//! A hair period's free end does not join the next period, so the polyline is cut there
//! ([`fibra_model::yarn::flyaway::segment_breaks`]); one fiber can give several polylines.

pub mod ambient_table;
pub mod core_texture;
pub mod generate;
pub mod sampling;

pub use ambient_table::{
    cached_ambient_table, compute_ambient_table, AmbientTable, AmbientTableOptions,
};
pub use core_texture::{
    bake_core_texture, cached_core_texture, fiber_point_in_ply, CoreTexel, CoreTexture,
    CoreTextureOptions,
};
pub use generate::{generate, straight_yarn_cloth, GenOptions, GenStats};
pub use sampling::CurveSamples;
