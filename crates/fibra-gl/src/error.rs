//! The crate's error type. Messages are one line, with the path (or name) last.

use glow::HasContext;

/// Everything that can go wrong in `fibra-gl`.
#[derive(Debug, thiserror::Error)]
pub enum GlError {
    /// An entry or `#include`d shader file is not in the source map.
    #[error("shader file not found: {0}")]
    ShaderNotFound(String),
    /// A malformed `#include`, a misplaced `#version`, or a bad define; `at` is `file:line`.
    #[error("{message}: {at}")]
    Preprocess {
        /// What is wrong.
        message: String,
        /// Where, as `path:line` (or the define's name).
        at: String,
    },
    /// The driver rejected a stage; `log` is the driver log with locations as `path:line`.
    #[error("{stage} shader failed to compile: {log}: {entry}")]
    Compile {
        /// The stage that failed.
        stage: crate::Stage,
        /// The rewritten driver log, lines joined with " | ".
        log: String,
        /// The stage's entry file.
        entry: String,
    },
    /// The driver could not link the stages; `stages` names each stage and its entry file.
    #[error("program failed to link: {log}: {stages}")]
    Link {
        /// The rewritten driver log, lines joined with " | ".
        log: String,
        /// `vertex=debug/x.vert.glsl, fragment=...`.
        stages: String,
    },
    /// A uniform that the linked program does not have (compilers drop unused ones).
    #[error("uniform not active in the program: {0}")]
    UniformNotFound(String),
    /// A uniform block that the linked program does not have.
    #[error("uniform block not active in the program: {0}")]
    BlockNotFound(String),
    /// Rust's view of a std140 block disagrees with the driver's.
    #[error("std140 layout mismatch ({details}): {block}")]
    LayoutMismatch {
        /// Each disagreement, e.g. "m: Rust offset 16, GL offset 32".
        details: String,
        /// The block name.
        block: String,
    },
    /// The driver could not create an object (buffer, framebuffer, query, ...).
    #[error("cannot create GL {what}: {message}")]
    Create {
        /// The object kind.
        what: &'static str,
        /// The driver's message.
        message: String,
    },
    /// A bad size or argument given to a GL helper.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A framebuffer is incomplete (`glCheckFramebufferStatus`).
    #[error("framebuffer incomplete (status 0x{0:04x})")]
    FramebufferIncomplete(u32),
    /// `glGetError` reported an error after an operation.
    #[error("GL error 0x{code:04x} after {what}")]
    Gl {
        /// The `glGetError` code.
        code: u32,
        /// The operation that preceded it.
        what: String,
    },
    /// A transform feedback buffer was too small for what the draw generated.
    #[error("transform feedback overflow: {generated} primitives generated, {written} written")]
    CaptureOverflow {
        /// Primitives the draw generated.
        generated: u64,
        /// Primitives that fit in the buffer.
        written: u64,
    },
    /// Reading or writing a file (image, shader folder) failed.
    #[error("file error ({message}): {path}")]
    Io {
        /// What failed.
        message: String,
        /// The file.
        path: String,
    },
    /// Two images differ more than the tolerance allows; `path` is the written `.diff.png`.
    #[error("images differ (mean {mean:.3}, max {max}, changed {changed:.3} of the foreground; allowed mean {allowed_mean}, max {allowed_max}, changed {allowed_changed}): {path}")]
    ImageMismatch {
        /// Mean absolute channel difference.
        mean: f64,
        /// Largest channel difference.
        max: u8,
        /// Changed pixels as a share of the foreground pixels (see `fibra_gl::ImageDiff`).
        changed: f64,
        /// Allowed mean.
        allowed_mean: f64,
        /// Allowed max.
        allowed_max: u8,
        /// Allowed share of changed pixels.
        allowed_changed: f64,
        /// The diff image written beside the expected one.
        path: String,
    },
}

/// Returns [`GlError::Gl`] if `glGetError` reports an error (clearing all queued errors).
pub fn check_gl_error(gl: &glow::Context, what: &str) -> Result<(), GlError> {
    let mut first = glow::NO_ERROR;
    // Bounded: a lost context may report GL_CONTEXT_LOST on every call.
    for _ in 0..32 {
        // SAFETY: glGetError has no preconditions beyond a current context, which every
        // caller of this crate must have on this thread.
        let code = unsafe { gl.get_error() };
        if code == glow::NO_ERROR {
            break;
        }
        if first == glow::NO_ERROR {
            first = code;
        }
    }
    if first == glow::NO_ERROR {
        Ok(())
    } else {
        Err(GlError::Gl {
            code: first,
            what: what.to_string(),
        })
    }
}
