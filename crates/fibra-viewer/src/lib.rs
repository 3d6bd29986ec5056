//! fibra's interactive viewer: the cloth in a window, every yarn parameter live.
//!
//! `fibra view [MODEL]` opens a window (winit + glutin, X11) and draws the cloth with the
//! same renderer as `fibra render` ([`fibra_gl::YarnRenderer`]), with an egui side panel for
//! the yarn type and rendering switches and an overlay of frame and GPU times. This is the
//! only fibra crate that links winit and egui; the `fibra` binary has it behind its `viewer`
//! feature.
//!
//! - [`scene`]: models, yarn setups and the background cloth builder.
//! - [`params`]: the table of yarn parameters shared by the panel and `--set KEY=VALUE`.
//! - [`orbit`] and [`input`]: the camera and its controls.
//! - [`player`]: playing an animation (play, pause, scrub, speed, loop) and recording it.
//! - `frame`, `window`, `ui`, `app`: drawing, the GL window, the panel, the event loop.
//!
//! Scripted runs ([`ViewerOptions::frames`]) draw a number of frames in a real window, write
//! a screenshot and return timings: the test hook and the FPS benchmark.

mod app;
mod error;
mod frame;
pub mod input;
pub mod orbit;
pub mod params;
pub mod player;
pub mod scene;
mod ui;
mod window;

pub use error::ViewerError;
pub use player::{Animation, ClothSource, FrameSink, Player};
pub use scene::{Model, YarnSetup};

use fibra_gl::{Framing, RenderSettings};
use std::path::PathBuf;
use winit::event_loop::EventLoop;
use winit::platform::x11::EventLoopBuilderExtX11;

/// What to show and how.
#[derive(Debug)]
pub struct ViewerOptions {
    pub model: Model,
    pub setup: YarnSetup,
    /// The starting view (as `fibra render`'s camera flags).
    pub framing: Framing,
    pub settings: RenderSettings,
    /// Per-curve colours, sRGB, cycled over the curves.
    pub colors: Vec<[f32; 3]>,
    /// The window's inner size, physical pixels.
    pub width: u32,
    pub height: u32,
    /// Multisampling samples per pixel of the scene.
    pub msaa: u32,
    pub vsync: bool,
    pub show_panel: bool,
    /// Draw this many settled frames, then exit (scripted runs).
    pub frames: Option<u32>,
    /// Where screenshots go (scripted: written after the last frame; else the P key's file).
    pub screenshot: Option<PathBuf>,
    /// Screenshots at this size through the offscreen path (default: the window's size).
    pub screenshot_size: Option<(u32, u32)>,
    /// `KEY=VALUE` yarn changes a scripted run makes after its first frame, as the panel does.
    pub sets: Vec<(String, String)>,
    /// An animation to play (a moving model and/or camera); `None`: a still.
    pub animation: Option<Animation>,
    /// The animation's first frame shown.
    pub start_frame: u64,
    /// Start playing (else paused on `start_frame`).
    pub play: bool,
    /// Record the animation's range to this file (PNG pattern, .gif, .mp4), then exit.
    pub record: Option<PathBuf>,
    /// The environment `settings.environment` was made from, for the panel's picker:
    /// (`--env` spec, rotation in degrees, scale, light count); `None`: the classic light.
    pub env: Option<(String, f32, f32, u32)>,
}

/// What a run measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunReport {
    /// Settled frames drawn (scripted runs).
    pub frames: u32,
    /// Mean wall time between settled frames (two or more frames).
    pub seconds_per_frame: Option<f64>,
    /// Mean GPU time of the yarn pass, milliseconds.
    pub gpu_ms: f64,
    /// The window's drawable size.
    pub size: (u32, u32),
    /// `GL_RENDERER`.
    pub renderer: String,
    /// The scripted run's screenshot.
    pub screenshot: Option<PathBuf>,
}

fn env_set(name: &str) -> bool {
    std::env::var_os(name).is_some_and(|v| !v.is_empty())
}

/// Check the options before a window opens.
fn check(o: &ViewerOptions) -> Result<(), ViewerError> {
    let bad = |m: String| Err(ViewerError::BadParam(m));
    if o.frames == Some(0) {
        return bad("`frames` must be at least 1".into());
    }
    if !o.sets.is_empty() && o.frames.is_none_or(|f| f < 2) {
        return bad("`--set` changes need a scripted run of 2 or more frames".into());
    }
    if let Some(a) = &o.animation {
        if a.range.start >= a.range.end || a.range.end > a.frames {
            return bad(format!(
                "the frame range {}..{} is outside the animation's {} frames",
                a.range.start, a.range.end, a.frames
            ));
        }
        if !a.range.contains(&o.start_frame) {
            return bad(format!(
                "the first frame shown ({}) is outside the frames played ({}..{})",
                o.start_frame, a.range.start, a.range.end
            ));
        }
        if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 240.0) {
            return bad(format!("--fps must be a number in (0, 240], got {}", a.fps));
        }
    }
    if o.record.is_some() && o.animation.as_ref().is_none_or(|a| a.sink.is_none()) {
        return bad(
            "a recording needs an animation (--animate, a sequence or a camera path)".into(),
        );
    }
    let mut probe = o.setup.clone();
    for (k, v) in &o.sets {
        params::set_by_key(&mut probe, k, v)?;
    }
    o.setup.check()
}

/// winit's "os error at FILE:LINE: WHAT" as "WHAT (DISPLAY=...)".
fn display_error(text: &str) -> String {
    let what = text
        .strip_prefix("os error at ")
        .and_then(|rest| rest.split_once(": "))
        .map_or(text, |(_, what)| what);
    let display = std::env::var("DISPLAY").unwrap_or_default();
    format!("{what} (DISPLAY={display})")
}

/// Open the window and run until it is closed (or the scripted frames are drawn).
pub fn run(options: ViewerOptions) -> Result<RunReport, ViewerError> {
    check(&options)?;
    if !env_set("DISPLAY") && !env_set("WAYLAND_DISPLAY") {
        return Err(ViewerError::NoDisplay(
            "no display server (DISPLAY is not set)".into(),
        ));
    }
    let event_loop = EventLoop::builder()
        .with_any_thread(true)
        .build()
        .map_err(|e| ViewerError::NoDisplay(display_error(&e.to_string())))?;
    let mut app = app::App::new(options)?;
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window(e.to_string()))?;
    match app.fatal.take() {
        Some(e) => Err(e),
        None => Ok(app.report.clone()),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn winit_locations_are_left_out_of_display_errors() {
        let e = super::display_error("os error at /x/mod.rs:788: Failed to open connection: no");
        assert!(
            e.starts_with("Failed to open connection: no (DISPLAY="),
            "{e}"
        );
        assert!(super::display_error("plain").starts_with("plain (DISPLAY="));
    }
}
