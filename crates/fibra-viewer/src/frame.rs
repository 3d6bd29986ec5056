//! Drawing one frame: the scene into a multisampled offscreen target, then onto the window.
//!
//! How it works: the scene is drawn exactly as `fibra render` draws it (an sRGB multisampled
//! [`OffscreenTarget`], the same clear colour, `YarnRenderer::draw`), resolved, and copied into
//! the window's back buffer right of the panel ([`Viewport`]) with `glBlitFramebuffer` while
//! `GL_FRAMEBUFFER_SRGB` is off, so the bytes land unchanged (Mesa, like the GL 4.4+ rules,
//! converts on blits only with it on). A screenshot at the view's size reads those bytes back
//! before the panel is painted; larger ones draw the scene again through
//! `fibra_gl::frame::render_frame`.

use crate::scene::Built;
use crate::ViewerError;
use fibra_gl::frame::{render_frame, FrameSize};
use fibra_gl::yarn_renderer::{yarn_programs, YarnFeatures};
use fibra_gl::{
    Camera, CoreImages, OffscreenTarget, Queries, QueryResults, RenderSettings, YarnRenderer,
};
use glow::HasContext;
use std::sync::Arc;

/// A cloth on the GPU, with what it was built from (for re-uploads with new colours).
pub struct GpuScene {
    pub renderer: YarnRenderer,
    pub built: Built,
}

impl GpuScene {
    /// Upload `built` with per-curve `colors` (sRGB, cycled); with `ambient`, also the yarn
    /// type's fiber-level ambient table and the program's environment lighting (computed once
    /// per yarn type).
    pub fn upload(
        gl: &Arc<glow::Context>,
        built: Built,
        colors: &[[f32; 3]],
        ambient: bool,
    ) -> Result<GpuScene, ViewerError> {
        let core = &built.core;
        let images = CoreImages {
            width: core.width,
            height: core.height,
            normal_depth_coverage: &core.normal_depth_coverage,
            direction_radial: &core.direction_radial,
        };
        // `--pbr` stays a switch of the panel; the environment's code is compiled in only with
        // the ambient table (an environment on or off uploads the cloth again, app.rs), as
        // `fibra render` builds its program (YarnFeatures).
        let program = yarn_programs(
            gl,
            YarnFeatures {
                environment: ambient,
                ..YarnFeatures::ALL
            },
        )?;
        let mut renderer = YarnRenderer::new(gl, &built.cloth, images, colors, program)?;
        if ambient {
            let c = &built.cloth;
            let t = fibra_gen::cached_ambient_table(
                &c.params,
                c.seed,
                &c.table,
                &fibra_gen::AmbientTableOptions::default(),
            );
            let rg8 = t.rg8();
            renderer.set_ambient_table(fibra_gl::yarn_renderer::AmbientImage {
                radial: t.radial_bins,
                azimuth: t.azimuth_bins,
                polar: t.polar_bins,
                yarn_radius: t.yarn_radius,
                rg8: &rg8,
            })?;
        }
        Ok(GpuScene { renderer, built })
    }
}

/// Bind `target`, clear it and draw `scene` (nothing but the background without one).
pub fn draw_scene(
    gl: &glow::Context,
    target: &OffscreenTarget,
    scene: Option<&GpuScene>,
    camera: &Camera,
    settings: &RenderSettings,
    queries: &mut Queries,
) -> Result<QueryResults, ViewerError> {
    target.bind();
    let [r, g, b] = fibra_gl::frame::BACKGROUND;
    // SAFETY: clearing the bound framebuffer of the current context.
    unsafe {
        gl.clear_color(r, g, b, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
    }
    let Some(scene) = scene else {
        return Ok(QueryResults::default());
    };
    let (w, h) = target.size();
    Ok(scene
        .renderer
        .draw_measured(camera, w, h, settings, queries)?)
}

/// Where the scene lies in the window: right of the panel, full height (pixels).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Viewport {
    /// First column (the panel's width).
    pub x: u32,
    pub width: u32,
    pub height: u32,
}

impl Viewport {
    /// The part of a `window` (width, height) right of the first `panel` columns, at least
    /// 16 pixels wide.
    pub fn beside_panel(window: (u32, u32), panel: u32) -> Viewport {
        let x = panel.min(window.0.saturating_sub(16));
        Viewport {
            x,
            width: (window.0 - x).max(1),
            height: window.1.max(1),
        }
    }
}

/// Clear the whole window to the background, then resolve `target` and copy it into the
/// window at `view`, byte for byte.
pub fn blit_to_window(gl: &glow::Context, target: &OffscreenTarget, view: Viewport) {
    target.resolve();
    let [r, g, b, _] = fibra_gl::frame::background_rgba8().map(|c| f32::from(c) / 255.0);
    let (w, h) = target.size();
    let (x, w, h) = (view.x as i32, w as i32, h as i32);
    // SAFETY: the resolve FBO is bound for reading (resolve leaves it so); the default
    // framebuffer is the window's, holding x + w × h, single-sampled like the source.
    unsafe {
        gl.disable(glow::FRAMEBUFFER_SRGB);
        gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, None);
        gl.clear_color(r, g, b, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT);
        gl.blit_framebuffer(
            0,
            0,
            w,
            h,
            x,
            0,
            x + w,
            h,
            glow::COLOR_BUFFER_BIT,
            glow::NEAREST,
        );
        gl.bind_framebuffer(glow::FRAMEBUFFER, None);
    }
}

/// Read the scene's part of the window's back buffer, RGBA8 rows top first.
pub fn read_window(gl: &glow::Context, view: Viewport) -> Result<Vec<u8>, ViewerError> {
    let row = view.width as usize * 4;
    let mut pixels = vec![0u8; row * view.height as usize];
    // SAFETY: the default framebuffer is bound for reading; `pixels` holds width × height
    // RGBA8 pixels at pack alignment 1 and no pixel-pack buffer is bound.
    unsafe {
        gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None);
        gl.read_buffer(glow::BACK);
        gl.bind_buffer(glow::PIXEL_PACK_BUFFER, None);
        gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
        gl.read_pixels(
            view.x as i32,
            0,
            view.width as i32,
            view.height as i32,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelPackData::Slice(&mut pixels),
        );
    }
    fibra_gl::check_gl_error(gl, "reading the window")?;
    Ok(pixels.chunks_exact(row).rev().flatten().copied().collect())
}

/// Draw the scene into a fresh `width × height` target and read it (larger screenshots).
pub fn render_image(
    gl: &glow::Context,
    scene: Option<&GpuScene>,
    camera: &Camera,
    (width, height): (u32, u32),
    msaa: u32,
    settings: &RenderSettings,
) -> Result<Vec<u8>, ViewerError> {
    let scene = scene.ok_or_else(|| ViewerError::BadParam("no cloth to draw yet".into()))?;
    let size = FrameSize {
        width,
        height,
        msaa,
    };
    let (rgba, _) = render_frame(&scene.renderer, camera, settings, size)?;
    // SAFETY: unbinding, back to the window's framebuffer.
    unsafe { gl.bind_framebuffer(glow::FRAMEBUFFER, None) };
    Ok(rgba)
}

/// Bytes of an offscreen target's renderbuffers: multisampled colour and depth, one resolve.
pub fn target_bytes(target: &OffscreenTarget) -> usize {
    let (w, h) = target.size();
    let samples = target.samples().max(1) as usize;
    w as usize * h as usize * 4 * (2 * samples + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_viewport_is_what_the_panel_leaves() {
        let v = Viewport::beside_panel((800, 600), 300);
        assert_eq!((v.x, v.width, v.height), (300, 500, 600));
        assert_eq!(Viewport::beside_panel((800, 600), 0).width, 800);
        // A panel wider than the window still leaves 16 columns.
        let v = Viewport::beside_panel((100, 50), 400);
        assert_eq!((v.x, v.width), (84, 16));
    }
}
