//! A headless OpenGL 4.x context: no window, no display server, no surface.
//!
//! # How it works
//!
//! EGL's *device* platform (`EGL_EXT_platform_device`) opens a display straight on a rendering
//! device, here Mesa's software rasteriser llvmpipe (or a real GPU where one exists). We query the
//! devices, open an EGL display on the first one that gives us a context, pick a config with *no*
//! surface type (we never draw to an EGL surface), create an OpenGL core context (4.5, falling
//! back to 4.3 and 4.0) and make it current without a surface (`EGL_KHR_surfaceless_context`).
//! `glow` then loads its function pointers through `eglGetProcAddress`. All drawing goes to
//! framebuffer objects (see `fibra_gl::OffscreenTarget`).
//!
//! # Threads
//!
//! An OpenGL context is current on one thread. [`HeadlessContext`] is neither `Send` nor `Sync`
//! (glutin's current context is not): create it on the thread that draws and keep it there.
//! Several contexts in one process are fine, one per thread (each test thread makes its own);
//! they share nothing.
//!
//! ```compile_fail,E0277
//! fn needs_send<T: Send>() {}
//! needs_send::<fibra_headless::HeadlessContext>(); // a context stays on its thread
//! ```
//!
//! The same lines compile for a type that is `Send`, so the block above fails for the missing
//! `Send` alone (stable rustdoc does not check the error code; these doctests run in
//! `scripts/test.sh` through `cargo test --doc`):
//!
//! ```
//! fn needs_send<T: Send>() {}
//! needs_send::<fibra_headless::RendererInfo>();
//! ```

use std::ffi::{c_void, CStr, CString};
use std::sync::Arc;
use std::time::{Duration, Instant};

use glow::HasContext;
use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::config::{Api, ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::display::GlDisplay;

/// The Debian packages that provide a software EGL device.
const INSTALL_HINT: &str = "install Debian packages libegl1 libegl-mesa0 libgl1-mesa-dri";

/// OpenGL versions we ask for, best first. 4.0 is the floor: tessellation shaders are core there.
const GL_VERSIONS: [(u8, u8); 3] = [(4, 5), (4, 3), (4, 0)];

/// Why no headless context could be made. Messages are one line.
#[derive(Debug, thiserror::Error)]
pub enum HeadlessError {
    /// The EGL library is missing or cannot enumerate devices.
    #[error("cannot enumerate EGL devices ({0}): {INSTALL_HINT}")]
    NoEgl(String),
    /// EGL works but lists no device.
    #[error("no EGL device found: {INSTALL_HINT}")]
    NoDevice,
    /// Every device failed; the message is the last device's failure.
    #[error("no EGL device gave an OpenGL 4.x core context: {0}")]
    NoContext(String),
}

/// The driver's identification strings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RendererInfo {
    /// `GL_VENDOR`, e.g. "Mesa".
    pub vendor: String,
    /// `GL_RENDERER`, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub renderer: String,
    /// `GL_VERSION`, e.g. "4.5 (Core Profile) Mesa 22.3.6".
    pub version: String,
}

impl std::fmt::Display for RendererInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} / {} / {}", self.vendor, self.renderer, self.version)
    }
}

/// An OpenGL core context current on the creating thread, with no default framebuffer.
///
/// Field order is drop order: the `glow` handle first, then the EGL context, then the display.
pub struct HeadlessContext {
    gl: Arc<glow::Context>,
    _context: PossiblyCurrentContext,
    display: Display,
    gl_version: (u8, u8),
    created_in: Duration,
}

impl HeadlessContext {
    /// Opens the first EGL device that gives an OpenGL 4.x core context and makes it current.
    pub fn new() -> Result<HeadlessContext, HeadlessError> {
        let start = Instant::now();
        let devices: Vec<Device> = Device::query_devices()
            .map_err(|e| HeadlessError::NoEgl(e.to_string()))?
            .collect();
        if devices.is_empty() {
            return Err(HeadlessError::NoDevice);
        }
        let mut last_error = String::new();
        for device in &devices {
            match open_device(device) {
                Ok((display, context, gl, gl_version)) => {
                    return Ok(HeadlessContext {
                        gl: Arc::new(gl),
                        _context: context,
                        display,
                        gl_version,
                        created_in: start.elapsed(),
                    })
                }
                Err(e) => {
                    let name = device.name().unwrap_or("unnamed device");
                    last_error = format!("{name}: {e}");
                }
            }
        }
        Err(HeadlessError::NoContext(last_error))
    }

    /// The `glow` function table of this context (valid on the creating thread only).
    pub fn gl(&self) -> &glow::Context {
        &self.gl
    }

    /// A shared handle to the `glow` function table, for renderers that keep one.
    pub fn gl_arc(&self) -> Arc<glow::Context> {
        Arc::clone(&self.gl)
    }

    /// The address of GL or EGL function `name` (null if unknown), for entry points `glow`
    /// does not wrap (e.g. `fibra_gl::GlIntrospection::load`).
    pub fn get_proc_address(&self, name: &CStr) -> *const c_void {
        self.display.get_proc_address(name)
    }

    /// The OpenGL version that was asked for and granted (major, minor).
    pub fn gl_version(&self) -> (u8, u8) {
        self.gl_version
    }

    /// How long [`HeadlessContext::new`] took (device query, display, context, loading).
    pub fn creation_time(&self) -> Duration {
        self.created_in
    }

    /// `GL_VENDOR`, `GL_RENDERER` and `GL_VERSION`.
    pub fn renderer_info(&self) -> RendererInfo {
        // SAFETY: the context is current on this thread (HeadlessContext is !Send) and
        // glGetString with these enums has no preconditions beyond a current context.
        unsafe {
            RendererInfo {
                vendor: self.gl.get_parameter_string(glow::VENDOR),
                renderer: self.gl.get_parameter_string(glow::RENDERER),
                version: self.gl.get_parameter_string(glow::VERSION),
            }
        }
    }
}

impl std::fmt::Debug for HeadlessContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeadlessContext")
            .field("gl_version", &self.gl_version)
            .field("created_in", &self.created_in)
            .finish_non_exhaustive()
    }
}

/// Display, current context, loaded `glow` and granted version for one device.
type Opened = (Display, PossiblyCurrentContext, glow::Context, (u8, u8));

/// Opens a display on `device`, creates the best core context it allows and makes it current.
fn open_device(device: &Device) -> Result<Opened, String> {
    // SAFETY: `None` is the documented argument for a device display without a DRM fd.
    let display = unsafe { Display::with_device(device, None) }.map_err(|e| e.to_string())?;
    let template = ConfigTemplateBuilder::new()
        .with_surface_type(ConfigSurfaceTypes::empty())
        .with_api(Api::OPENGL)
        .build();
    // SAFETY: the template has no native window, so there is no window handle to outlive.
    let config = unsafe { display.find_configs(template) }
        .map_err(|e| e.to_string())?
        .next()
        .ok_or("no EGL config for OpenGL without a surface")?;
    let mut last_error = String::new();
    for (major, minor) in GL_VERSIONS {
        let attributes = ContextAttributesBuilder::new()
            .with_context_api(ContextApi::OpenGl(Some(Version::new(major, minor))))
            .with_profile(GlProfile::Core)
            .build(None);
        // SAFETY: the config came from this display and no window handle is involved.
        let context = match unsafe { display.create_context(&config, &attributes) } {
            Ok(c) => c,
            Err(e) => {
                last_error = format!("OpenGL {major}.{minor} core: {e}");
                continue;
            }
        };
        let context = context
            .make_current_surfaceless()
            .map_err(|e| format!("make current without a surface: {e}"))?;
        // SAFETY: the context is current on this thread; eglGetProcAddress returns pointers
        // valid for it (EGL 1.5 returns core functions too).
        let gl = unsafe {
            glow::Context::from_loader_function(|name| {
                let name = CString::new(name).expect("GL function names have no NUL byte");
                display.get_proc_address(&name)
            })
        };
        return Ok((display, context, gl, (major, minor)));
    }
    Err(last_error)
}

/// Whether we run under CI (`CI=true` or `CI=1`), as `fibra_testdata::in_ci` reads it.
fn in_ci() -> bool {
    matches!(std::env::var("CI").as_deref(), Ok("true") | Ok("1"))
}

/// A context for a GPU test, or `None` after a loud SKIPPED line when there is no EGL device.
///
/// # Panics
/// When `CI=true` (or `CI=1`) and no context can be made: GPU tests must not skip in CI.
pub fn require_gpu_for_tests() -> Option<HeadlessContext> {
    match HeadlessContext::new() {
        Ok(ctx) => Some(ctx),
        Err(e) => {
            if in_ci() {
                panic!("GPU test cannot run under CI=true: {e}");
            }
            eprintln!("SKIPPED: GPU test needs an OpenGL 4 context: {e}");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn context_reports_a_core_4x_renderer() {
        let Some(ctx) = require_gpu_for_tests() else {
            return;
        };
        let info = ctx.renderer_info();
        eprintln!(
            "renderer: {info}; context created in {:?}",
            ctx.creation_time()
        );
        assert!(!info.renderer.is_empty());
        assert!(info.version.starts_with('4'), "GL_VERSION {}", info.version);
        let (major, _) = ctx.gl_version();
        assert_eq!(major, 4);
    }

    #[test]
    fn contexts_on_several_threads_work_at_once() {
        let handles: Vec<_> = (0..3)
            .map(|_| {
                std::thread::spawn(|| {
                    let Some(ctx) = require_gpu_for_tests() else {
                        return true;
                    };
                    ctx.renderer_info().version.starts_with('4')
                })
            })
            .collect();
        for h in handles {
            assert!(h.join().expect("thread did not panic"));
        }
    }

    /// Runs `probe_without_egl` in a child process whose EGL has no vendor library.
    fn run_probe(ci: bool) -> std::process::Output {
        let mut cmd = std::process::Command::new(std::env::current_exe().expect("test binary"));
        cmd.args([
            "--ignored",
            "--exact",
            "tests::probe_without_egl",
            "--nocapture",
        ])
        // glvnd loads only the vendor libraries listed here: none that exist.
        .env(
            "__EGL_VENDOR_LIBRARY_FILENAMES",
            "/nonexistent/egl_vendor.json",
        )
        .env_remove("CI");
        if ci {
            cmd.env("CI", "true");
        }
        cmd.output().expect("child test runs")
    }

    #[test]
    #[ignore = "run by missing_egl_skips_loudly_but_fails_under_ci in a child process"]
    fn probe_without_egl() {
        assert!(
            require_gpu_for_tests().is_none(),
            "EGL should be unavailable here"
        );
    }

    #[test]
    fn missing_egl_skips_loudly_but_fails_under_ci() {
        let skipped = run_probe(false);
        let text = String::from_utf8_lossy(&skipped.stderr);
        assert!(skipped.status.success(), "{text}");
        assert!(
            text.contains("SKIPPED: GPU test needs an OpenGL 4 context"),
            "{text}"
        );
        let failed = run_probe(true);
        let text = String::from_utf8_lossy(&failed.stderr);
        assert!(!failed.status.success(), "CI=true must fail: {text}");
        assert!(text.contains("GPU test cannot run under CI=true"), "{text}");
    }
}
