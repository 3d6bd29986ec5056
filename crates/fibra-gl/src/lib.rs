//! fibra's OpenGL renderer: the machinery under the yarn draw code.
//!
//! This crate takes a `glow::Context` and never creates one (see `fibra-headless` for a
//! headless context, `fibra-viewer` for a window). All `unsafe` GL calls of the renderer live
//! here, each with the reason it is sound.
//!
//! - [`shader_source`]: `#include` resolution over embedded `.glsl` files, `#line` mapping of
//!   driver errors back to `file.glsl:LINE`, and `#define`s generated from Rust constants.
//! - [`program`]: compiling and linking stage sets, uniforms, uniform block bindings.
//! - [`layout`]: uniform-block layouts from the driver, to check `#[repr(C)]` mirrors.
//! - [`target`]: multisampled offscreen render target with resolve and RGBA8 read-back.
//! - [`query`]: GPU timer and primitive-count queries.
//! - [`feedback`]: transform-feedback capture for GPU-vs-CPU parity tests.
//! - [`patch_lists`]: which patches each camera pass may draw, found on the CPU.
//! - [`chunks`]: splitting patch draws under llvmpipe's tessellation vertex limit.
//! - [`image`]: PNG writing/reading and image comparison for tests.
//!
//! Every GL object wrapper keeps an `Arc<glow::Context>` and deletes its object on drop: drop
//! them on the context's thread, before the context itself.

pub mod camera;
pub mod capped;
pub mod chunks;
pub mod coverage;
mod error;
pub mod feedback;
pub mod fiber_lines;
pub mod frame;
pub mod image;
pub mod layout;
pub mod patch_lists;
pub mod program;
pub mod query;
pub mod shader_source;
pub mod shadow;
pub mod target;
pub mod yarn_block;
pub mod yarn_data;
pub mod yarn_renderer;

pub use camera::{Camera, Framing};
pub use chunks::{draw_chunks, isoline_vertices, patches_per_draw, MAX_TESS_VERTICES_PER_DRAW};
pub use error::{check_gl_error, GlError};
pub use feedback::{capture_transform_feedback, CapturePrimitive};
pub use image::{
    changed_share, compare_images, compare_to_golden, max_diff, mean_abs_diff, read_png, write_png,
    ImageDiff, Tolerance, CHANGE_LEVEL,
};
pub use layout::{BlockLayout, GlIntrospection};
pub use program::{Program, Stage, UniformValue};
pub use query::{Queries, QueryResults};
pub use shader_source::{ResolvedShader, ShaderDefines, ShaderSources};
pub use target::{ColorFormat, OffscreenTarget};
pub use yarn_renderer::{CoreImages, PassTimes, RenderSettings, YarnRenderer};
