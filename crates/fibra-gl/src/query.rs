//! GPU timer and primitive-count queries around a span of draws.
//!
//! # How it works
//!
//! [`Queries`] owns one `GL_TIME_ELAPSED` and two `GL_PRIMITIVES_GENERATED` query objects.
//! [`Queries::begin`] / [`Queries::end`] bracket the draws ([`Queries::stop_counting`] ends
//! the primitive count early, for draws that are no fiber segments, and the second count,
//! [`Queries::begin_counting_strips`] to [`Queries::stop_counting_strips`], takes the halo's
//! strips past cores); [`Queries::results`] waits for the GPU and returns nanoseconds and the
//! primitive counts. `GL_PRIMITIVES_GENERATED` counts the
//! primitives leaving the last vertex-processing stage: geometry-shader output when there is a
//! geometry shader (a triangle strip of 4 vertices counts 2), otherwise tessellation output
//! (an isoline of `n` segments counts `n` lines).
//!
//! Only one query per target may be active at a time, so do not nest [`Queries`] spans, nor put
//! one around [`crate::capture_transform_feedback`] (which uses its own).

use std::sync::Arc;

use glow::HasContext;

use crate::GlError;

/// What a [`Queries`] span measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct QueryResults {
    /// GPU time between begin and end, in nanoseconds.
    pub elapsed_ns: u64,
    /// `GL_PRIMITIVES_GENERATED` between begin and end (or `stop_counting`).
    pub primitives_generated: u64,
    /// The triangles of the halo's strips past cores that were drawn (0 without them).
    pub halo_strip_triangles: u64,
}

/// A reusable pair of timer and primitive queries. Deleted on drop.
pub struct Queries {
    gl: Arc<glow::Context>,
    time: glow::Query,
    primitives: glow::Query,
    strips: glow::Query,
    active: bool,
    /// The primitive query is active (from begin to stop_counting or end).
    counting: bool,
    /// The strips' query is active, and it was used in this span.
    counting_strips: bool,
    strips_counted: bool,
}

impl Queries {
    /// Creates the two query objects.
    pub fn new(gl: &Arc<glow::Context>) -> Result<Queries, GlError> {
        let create = |message| GlError::Create {
            what: "query",
            message,
        };
        // SAFETY: object creation on the current context.
        let (time, primitives, strips) =
            unsafe { (gl.create_query(), gl.create_query(), gl.create_query()) };
        match (time, primitives, strips) {
            (Ok(time), Ok(primitives), Ok(strips)) => Ok(Queries {
                gl: Arc::clone(gl),
                time,
                primitives,
                strips,
                active: false,
                counting: false,
                counting_strips: false,
                strips_counted: false,
            }),
            (time, primitives, strips) => {
                // SAFETY: deleting a query this function made, which nothing else uses.
                unsafe {
                    time.iter()
                        .chain(&primitives)
                        .chain(&strips)
                        .for_each(|q| gl.delete_query(*q))
                };
                Err(create("glGenQueries failed".into()))
            }
        }
    }

    /// Starts measuring. Fails if this span is already active.
    pub fn begin(&mut self) -> Result<(), GlError> {
        if self.active {
            return Err(GlError::InvalidArgument(
                "Queries::begin twice without end".into(),
            ));
        }
        // SAFETY: the queries belong to this context and are not active (checked above; other
        // active queries of the same targets are a GL error, checked below).
        unsafe {
            self.gl.begin_query(glow::TIME_ELAPSED, self.time);
            self.gl
                .begin_query(glow::PRIMITIVES_GENERATED, self.primitives);
        }
        self.active = true;
        self.counting = true;
        self.strips_counted = false;
        crate::check_gl_error(&self.gl, "beginning GPU queries")
    }

    /// Starts the strips' count, after [`Queries::stop_counting`] (one primitive query may be
    /// active at a time). Does nothing outside a span or while the first count runs.
    pub fn begin_counting_strips(&mut self) -> Result<(), GlError> {
        if self.active && !self.counting && !self.counting_strips {
            // SAFETY: no primitive query is active (the first count has stopped).
            unsafe { self.gl.begin_query(glow::PRIMITIVES_GENERATED, self.strips) };
            self.counting_strips = true;
            self.strips_counted = true;
        }
        crate::check_gl_error(&self.gl, "beginning the strips' count")
    }

    /// Ends the strips' count. Does nothing unless it runs.
    pub fn stop_counting_strips(&mut self) -> Result<(), GlError> {
        if self.counting_strips {
            // SAFETY: our strips' query is the active one of its target.
            unsafe { self.gl.end_query(glow::PRIMITIVES_GENERATED) };
            self.counting_strips = false;
        }
        crate::check_gl_error(&self.gl, "ending the strips' count")
    }

    /// Ends the primitive count within an active span (the timer goes on to [`Queries::end`]):
    /// the draws after it are timed but not counted. Does nothing outside a span or twice.
    pub fn stop_counting(&mut self) -> Result<(), GlError> {
        if self.counting {
            // SAFETY: our primitive query is the active one of its target (begin succeeded).
            unsafe { self.gl.end_query(glow::PRIMITIVES_GENERATED) };
            self.counting = false;
        }
        crate::check_gl_error(&self.gl, "ending the primitive count")
    }

    /// Stops measuring. Fails if no span is active.
    pub fn end(&mut self) -> Result<(), GlError> {
        if !self.active {
            return Err(GlError::InvalidArgument(
                "Queries::end without begin".into(),
            ));
        }
        self.stop_counting()?;
        self.stop_counting_strips()?;
        // SAFETY: the timer target has our query active (begin succeeded).
        unsafe { self.gl.end_query(glow::TIME_ELAPSED) };
        self.active = false;
        crate::check_gl_error(&self.gl, "ending GPU queries")
    }

    /// Waits for the GPU and returns the last span's results.
    pub fn results(&self) -> Result<QueryResults, GlError> {
        if self.active {
            return Err(GlError::InvalidArgument(
                "Queries::results before end".into(),
            ));
        }
        Ok(QueryResults {
            elapsed_ns: query_u64(&self.gl, self.time),
            primitives_generated: query_u64(&self.gl, self.primitives),
            halo_strip_triangles: if self.strips_counted {
                query_u64(&self.gl, self.strips)
            } else {
                0
            },
        })
    }

    /// `begin`, `draw`, `end`, `results` in one call.
    pub fn measure(&mut self, draw: impl FnOnce()) -> Result<QueryResults, GlError> {
        self.begin()?;
        draw();
        self.end()?;
        self.results()
    }
}

/// A query's 64-bit result, waiting for it (`glGetQueryObjectui64v`, `GL_QUERY_RESULT`).
pub(crate) fn query_u64(gl: &glow::Context, query: glow::Query) -> u64 {
    let mut value: u64 = 0;
    // SAFETY: with no buffer bound to GL_QUERY_BUFFER the "offset" is a client pointer, here
    // to `value`, a live u64 that GL writes exactly 8 bytes into before returning.
    unsafe {
        gl.bind_buffer(glow::QUERY_BUFFER, None);
        gl.get_query_parameter_u64_with_offset(
            query,
            glow::QUERY_RESULT,
            &mut value as *mut u64 as usize,
        );
    }
    value
}

impl Drop for Queries {
    fn drop(&mut self) {
        // SAFETY: the queries belong to this context; an active one is ended first, as
        // deleting an active query would end it anyway.
        unsafe {
            if self.counting || self.counting_strips {
                self.gl.end_query(glow::PRIMITIVES_GENERATED);
            }
            if self.active {
                self.gl.end_query(glow::TIME_ELAPSED);
            }
            self.gl.delete_query(self.time);
            self.gl.delete_query(self.primitives);
            self.gl.delete_query(self.strips);
        }
    }
}
