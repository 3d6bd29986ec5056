//! A multisampled offscreen render target that resolves to a single-sample image.
//!
//! # How it works
//!
//! Two framebuffer objects: a *draw* FBO with multisampled colour and depth renderbuffers
//! (`glRenderbufferStorageMultisample`), and a *resolve* FBO with one single-sample colour
//! renderbuffer. [`OffscreenTarget::resolve`] averages the samples with `glBlitFramebuffer`;
//! [`OffscreenTarget::read_rgba8`] resolves, reads the pixels (`glReadPixels`, bottom row first)
//! and flips them so the first row is the top of the image, as PNG wants.
//!
//! The sample count is clamped to `GL_MAX_SAMPLES`; [`OffscreenTarget::samples`] reports what the
//! driver granted (0 means no multisampling). With [`ColorFormat::Srgb8Alpha8`],
//! [`OffscreenTarget::bind`] enables `GL_FRAMEBUFFER_SRGB`, so shaders write linear colour and
//! the stored bytes are sRGB-encoded. With [`ColorFormat::Rgba32F`] nothing is encoded or
//! clamped: the target holds the linear radiance the shaders write, and
//! [`OffscreenTarget::read_rgba32f`] reads it back as floats (HDR output).

use std::sync::Arc;

use glow::HasContext;

use crate::GlError;

/// Colour storage of an [`OffscreenTarget`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorFormat {
    /// `GL_RGBA8`: bytes are whatever the shader writes.
    Rgba8,
    /// `GL_SRGB8_ALPHA8`: the shader writes linear colour, bytes are sRGB-encoded.
    Srgb8Alpha8,
    /// `GL_RGBA32F`: linear floats, neither encoded nor clamped.
    Rgba32F,
}

impl ColorFormat {
    fn gl_enum(self) -> u32 {
        match self {
            ColorFormat::Rgba8 => glow::RGBA8,
            ColorFormat::Srgb8Alpha8 => glow::SRGB8_ALPHA8,
            ColorFormat::Rgba32F => glow::RGBA32F,
        }
    }
}

/// The GL objects of one size; recreated on resize.
struct Buffers {
    draw_fbo: glow::Framebuffer,
    resolve_fbo: glow::Framebuffer,
    renderbuffers: [glow::Renderbuffer; 3],
    samples: u32,
}

/// Multisampled colour + depth, resolved into a single-sample colour buffer.
pub struct OffscreenTarget {
    gl: Arc<glow::Context>,
    width: u32,
    height: u32,
    requested_samples: u32,
    format: ColorFormat,
    buffers: Buffers,
}

impl OffscreenTarget {
    /// An RGBA8 target of `width × height` pixels with up to `samples` samples per pixel.
    pub fn new(
        gl: &Arc<glow::Context>,
        width: u32,
        height: u32,
        samples: u32,
    ) -> Result<OffscreenTarget, GlError> {
        Self::with_format(gl, width, height, samples, ColorFormat::Rgba8)
    }

    /// Like [`OffscreenTarget::new`] with a chosen colour format.
    pub fn with_format(
        gl: &Arc<glow::Context>,
        width: u32,
        height: u32,
        samples: u32,
        format: ColorFormat,
    ) -> Result<OffscreenTarget, GlError> {
        let buffers = create_buffers(gl, width, height, samples, format)?;
        Ok(OffscreenTarget {
            gl: Arc::clone(gl),
            width,
            height,
            requested_samples: samples,
            format,
            buffers,
        })
    }

    /// The context this target belongs to.
    pub fn gl(&self) -> &Arc<glow::Context> {
        &self.gl
    }

    /// `(width, height)` in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Samples per pixel the driver granted (0: not multisampled).
    pub fn samples(&self) -> u32 {
        self.buffers.samples
    }

    /// The colour format.
    pub fn format(&self) -> ColorFormat {
        self.format
    }

    /// Reallocates for a new size (contents are lost). Same size: nothing happens.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), GlError> {
        if (width, height) == (self.width, self.height) {
            return Ok(());
        }
        let buffers = create_buffers(&self.gl, width, height, self.requested_samples, self.format)?;
        delete_buffers(&self.gl, &self.buffers);
        self.buffers = buffers;
        (self.width, self.height) = (width, height);
        Ok(())
    }

    /// Binds the multisampled FBO for drawing, sets the viewport to the whole target, and sets
    /// `GL_FRAMEBUFFER_SRGB` to match the format.
    pub fn bind(&self) {
        // SAFETY: the FBO belongs to this context and is complete (checked at creation).
        unsafe {
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, Some(self.buffers.draw_fbo));
            self.gl
                .viewport(0, 0, self.width as i32, self.height as i32);
            if self.format == ColorFormat::Srgb8Alpha8 {
                self.gl.enable(glow::FRAMEBUFFER_SRGB);
            } else {
                self.gl.disable(glow::FRAMEBUFFER_SRGB);
            }
        }
    }

    /// The single-sample FBO holding the resolved image (e.g. to blit onto a window).
    pub fn resolved_framebuffer(&self) -> glow::Framebuffer {
        self.buffers.resolve_fbo
    }

    /// Averages the samples into the resolve FBO. Leaves the resolve FBO bound for reading.
    pub fn resolve(&self) {
        let (w, h) = (self.width as i32, self.height as i32);
        // SAFETY: both FBOs belong to this context, are complete and of equal size and format,
        // which is what a multisample-resolving blit requires (GL 4.5 core §18.3.1).
        unsafe {
            let gl = &*self.gl;
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.buffers.draw_fbo));
            gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, Some(self.buffers.resolve_fbo));
            gl.blit_framebuffer(
                0,
                0,
                w,
                h,
                0,
                0,
                w,
                h,
                glow::COLOR_BUFFER_BIT,
                glow::NEAREST,
            );
            gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, None);
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.buffers.resolve_fbo));
        }
    }

    /// Resolves and reads the image as RGBA8, `width × height × 4` bytes, top row first.
    pub fn read_rgba8(&self) -> Result<Vec<u8>, GlError> {
        self.resolve();
        let row = self.width as usize * 4;
        let mut pixels = vec![0u8; row * self.height as usize];
        // SAFETY: the resolve FBO is bound for reading; `pixels` holds exactly width × height
        // RGBA8 pixels at pack alignment 1, and no pixel-pack buffer is bound, so GL writes
        // into `pixels` and nowhere else.
        unsafe {
            let gl = &*self.gl;
            gl.bind_buffer(glow::PIXEL_PACK_BUFFER, None);
            gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            gl.read_pixels(
                0,
                0,
                self.width as i32,
                self.height as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(&mut pixels),
            );
        }
        crate::check_gl_error(&self.gl, "reading the offscreen target")?;
        // glReadPixels returns the bottom row first; flip to top row first.
        let flipped = pixels.chunks_exact(row).rev().flatten().copied().collect();
        Ok(flipped)
    }

    /// Resolves and reads the image as linear RGBA floats, `width × height × 4` values, top row
    /// first. On an 8-bit target the values are the stored bytes / 255 (still sRGB-encoded on
    /// [`ColorFormat::Srgb8Alpha8`]); on [`ColorFormat::Rgba32F`] they are what the shaders wrote.
    pub fn read_rgba32f(&self) -> Result<Vec<f32>, GlError> {
        self.resolve();
        let row = self.width as usize * 4;
        let mut pixels = vec![0f32; row * self.height as usize];
        // SAFETY: as in `read_rgba8`: the resolve FBO is bound for reading and `pixels` holds
        // exactly width × height RGBA float pixels (4-byte values, any pack alignment fits), no
        // pixel-pack buffer is bound, so GL writes into `pixels` and nowhere else.
        unsafe {
            let gl = &*self.gl;
            gl.bind_buffer(glow::PIXEL_PACK_BUFFER, None);
            gl.pixel_store_i32(glow::PACK_ALIGNMENT, 4);
            gl.read_pixels(
                0,
                0,
                self.width as i32,
                self.height as i32,
                glow::RGBA,
                glow::FLOAT,
                glow::PixelPackData::Slice(bytemuck::cast_slice_mut(&mut pixels)),
            );
        }
        crate::check_gl_error(&self.gl, "reading the offscreen target as floats")?;
        let flipped = pixels.chunks_exact(row).rev().flatten().copied().collect();
        Ok(flipped)
    }
}

impl Drop for OffscreenTarget {
    fn drop(&mut self) {
        delete_buffers(&self.gl, &self.buffers);
    }
}

impl std::fmt::Debug for OffscreenTarget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OffscreenTarget")
            .field("size", &(self.width, self.height))
            .field("samples", &self.buffers.samples)
            .field("format", &self.format)
            .finish()
    }
}

/// Allocates and checks both FBOs, or deletes what it made and fails.
fn create_buffers(
    gl: &glow::Context,
    width: u32,
    height: u32,
    samples: u32,
    format: ColorFormat,
) -> Result<Buffers, GlError> {
    // SAFETY: parameter queries with no preconditions beyond a current context.
    let (max_size, max_samples) = unsafe {
        (
            gl.get_parameter_i32(glow::MAX_RENDERBUFFER_SIZE),
            gl.get_parameter_i32(glow::MAX_SAMPLES),
        )
    };
    if width == 0 || height == 0 || width > max_size as u32 || height > max_size as u32 {
        return Err(GlError::InvalidArgument(format!(
            "offscreen target size {width}×{height} outside 1..={max_size}"
        )));
    }
    let samples = samples.min(max_samples.max(0) as u32);
    let renderbuffers = allocate_renderbuffers(gl, width, height, samples, format)?;
    // SAFETY: framebuffer creation on the current context; `renderbuffers` have storage.
    let fbos = unsafe { (gl.create_framebuffer(), gl.create_framebuffer()) };
    let (draw_fbo, resolve_fbo) = match fbos {
        (Ok(d), Ok(r)) => (d, r),
        (d, r) => {
            // SAFETY: deleting objects this function created and nothing else uses.
            unsafe {
                d.into_iter()
                    .chain(r)
                    .for_each(|f| gl.delete_framebuffer(f));
                renderbuffers
                    .into_iter()
                    .for_each(|r| gl.delete_renderbuffer(r));
            }
            return Err(GlError::Create {
                what: "framebuffer",
                message: "glGenFramebuffers failed".into(),
            });
        }
    };
    let mut buffers = Buffers {
        draw_fbo,
        resolve_fbo,
        renderbuffers,
        samples: 0,
    };
    let rb = renderbuffers;
    let attach = [
        (draw_fbo, glow::COLOR_ATTACHMENT0, rb[0]),
        (draw_fbo, glow::DEPTH_ATTACHMENT, rb[1]),
        (resolve_fbo, glow::COLOR_ATTACHMENT0, rb[2]),
    ];
    // SAFETY: attaching renderbuffers of this context to its FBOs, then a status query; on an
    // incomplete FBO everything made here is deleted before returning.
    unsafe {
        for (fbo, point, r) in attach {
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
            gl.framebuffer_renderbuffer(glow::FRAMEBUFFER, point, glow::RENDERBUFFER, Some(r));
        }
        for fbo in [draw_fbo, resolve_fbo] {
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            if status != glow::FRAMEBUFFER_COMPLETE {
                gl.bind_framebuffer(glow::FRAMEBUFFER, None);
                delete_buffers(gl, &buffers);
                return Err(GlError::FramebufferIncomplete(status));
            }
        }
        // GL_SAMPLES of the bound (complete) draw framebuffer: what the driver granted.
        gl.bind_framebuffer(glow::FRAMEBUFFER, Some(draw_fbo));
        buffers.samples = gl.get_parameter_i32(glow::SAMPLES).max(0) as u32;
        gl.bind_framebuffer(glow::FRAMEBUFFER, None);
    }
    Ok(buffers)
}

/// Multisampled colour, multisampled depth and single-sample colour storage.
fn allocate_renderbuffers(
    gl: &glow::Context,
    width: u32,
    height: u32,
    samples: u32,
    format: ColorFormat,
) -> Result<[glow::Renderbuffer; 3], GlError> {
    let (w, h, s) = (width as i32, height as i32, samples as i32);
    let storage = [
        (format.gl_enum(), s),
        (glow::DEPTH_COMPONENT24, s),
        (format.gl_enum(), 0),
    ];
    let mut made = Vec::new();
    for (internal, s) in storage {
        // SAFETY: creation and storage allocation with sizes and sample counts checked by the
        // caller against GL_MAX_RENDERBUFFER_SIZE and GL_MAX_SAMPLES.
        unsafe {
            match gl.create_renderbuffer() {
                Ok(r) => {
                    gl.bind_renderbuffer(glow::RENDERBUFFER, Some(r));
                    gl.renderbuffer_storage_multisample(glow::RENDERBUFFER, s, internal, w, h);
                    made.push(r);
                }
                Err(message) => {
                    made.into_iter().for_each(|r| gl.delete_renderbuffer(r));
                    let what = "renderbuffer";
                    return Err(GlError::Create { what, message });
                }
            }
        }
    }
    gl_unbind_renderbuffer(gl);
    let rb = [made[0], made[1], made[2]];
    crate::check_gl_error(gl, "allocating offscreen renderbuffers").inspect_err(|_| {
        // SAFETY: deleting the renderbuffers made above, which nothing else uses.
        unsafe { rb.into_iter().for_each(|r| gl.delete_renderbuffer(r)) }
    })?;
    Ok(rb)
}

fn gl_unbind_renderbuffer(gl: &glow::Context) {
    // SAFETY: unbinding has no preconditions.
    unsafe { gl.bind_renderbuffer(glow::RENDERBUFFER, None) };
}

fn delete_buffers(gl: &glow::Context, b: &Buffers) {
    // SAFETY: these objects were created by this context and are not used afterwards.
    unsafe {
        gl.delete_framebuffer(b.draw_fbo);
        gl.delete_framebuffer(b.resolve_fbo);
        for r in b.renderbuffers {
            gl.delete_renderbuffer(r);
        }
    }
}
