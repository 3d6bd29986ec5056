//! The viewer's event loop: window events in, frames out.
//!
//! How it works: [`App`] is a winit `ApplicationHandler`. `resumed` opens the window and GL
//! context ([`Gfx`]); events go to egui first and, when egui does not want them, to the camera
//! controls. Frames are drawn on demand (input, a finished build, an animation), or every
//! frame in continuous and scripted runs. Yarn changes are debounced ([`DEBOUNCE`]) and built
//! on the [`Worker`] thread; the finished cloth is uploaded on this thread, which owns the
//! context. A scripted run (`frames`) counts only *settled* frames (a cloth on screen, nothing
//! building), applies its `--set` changes after the first, and writes its screenshot on the
//! last.

use crate::frame::{self, GpuScene, Viewport};
use crate::input::{Command, Controls};
use crate::orbit::Orbit;
use crate::scene::{Built, Job, Model, Worker, YarnSetup};
use crate::ui::{self, Action, Stats, UiState};
use crate::window::GlWindow;
use crate::{RunReport, ViewerError, ViewerOptions};
use fibra_gl::{ColorFormat, OffscreenTarget, Queries, QueryResults};
use glow::HasContext;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

mod frame_loop;

/// How long a yarn parameter must stay still before the cloth is rebuilt.
pub const DEBOUNCE: Duration = Duration::from_millis(150);
/// How often to look for a finished build while one runs.
const POLL: Duration = Duration::from_millis(40);

/// Everything that needs the GL context. Field order is drop order: GL objects first.
struct Gfx {
    egui: egui_glow::EguiGlow,
    scene: Option<GpuScene>,
    target: OffscreenTarget,
    queries: Queries,
    ui_queries: Queries,
    win: GlWindow,
}

impl Gfx {
    fn new(el: &ActiveEventLoop, o: &ViewerOptions) -> Result<Gfx, ViewerError> {
        let title = format!("fibra view — {}", o.model.name);
        let win = GlWindow::new(el, &title, o.width, o.height)?;
        let gl = &win.gl;
        let (w, h) = win.size();
        let target = OffscreenTarget::with_format(gl, w, h, o.msaa, ColorFormat::Srgb8Alpha8)?;
        let egui = egui_glow::EguiGlow::new(el, Arc::clone(gl), None, None, true);
        Ok(Gfx {
            egui,
            scene: None,
            target,
            queries: Queries::new(gl)?,
            ui_queries: Queries::new(gl)?,
            win,
        })
    }
}

/// A scripted run's progress.
struct Script {
    frames: u32,
    counted: u32,
    sets: Vec<(String, String)>,
    first: Option<Instant>,
    last: Option<Instant>,
    gpu_ms: f64,
}

pub(crate) struct App {
    opts: ViewerOptions,
    ui: UiState,
    stats: Stats,
    orbit: Orbit,
    controls: Controls,
    worker: Worker,
    model: Arc<Model>,
    /// A yarn change waiting out the debounce.
    pending: Option<(YarnSetup, Instant)>,
    /// A colour change waiting out the debounce.
    recolor: Option<Instant>,
    /// A model file is being read: yarn changes wait for it.
    loading: bool,
    /// Fit the next built model in view (a newly opened one).
    reframe: bool,
    ready: Option<Result<Built, ViewerError>>,
    screenshot: bool,
    redraw: bool,
    /// Width of the panel in the last frame, pixels (0 when hidden).
    panel_px: u32,
    last_frame: Option<Instant>,
    gfx: Option<Gfx>,
    script: Option<Script>,
    pub(crate) fatal: Option<ViewerError>,
    pub(crate) report: RunReport,
}

impl App {
    pub(crate) fn new(opts: ViewerOptions) -> Result<App, ViewerError> {
        let model = Arc::new(opts.model.clone());
        let mut worker = Worker::new();
        worker.submit(Job::Build(Arc::clone(&model), opts.setup.clone()))?;
        let ui = UiState {
            setup: opts.setup.clone(),
            settings: opts.settings.clone(),
            colors: opts.colors.clone(),
            model_text: model
                .path
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            yarn_text: opts.setup.params.name.clone(),
            env_spec: opts.env.as_ref().map_or_else(String::new, |e| e.0.clone()),
            env_file: opts
                .env
                .as_ref()
                .filter(|e| !e.0.starts_with("builtin:"))
                .map_or_else(String::new, |e| e.0.clone()),
            env_rotate: opts.env.as_ref().map_or(0.0, |e| e.1),
            env_scale: opts.env.as_ref().map_or(1.0, |e| e.2),
            env_lights: opts.env.as_ref().map_or(8, |e| e.3),
            vsync: opts.vsync,
            continuous: false,
            show_panel: opts.show_panel,
            shot_window_size: opts.screenshot_size.is_none(),
            shot_size: opts
                .screenshot_size
                .unwrap_or((opts.width * 2, opts.height * 2)),
            message: None,
        };
        let script = opts.frames.map(|frames| Script {
            frames,
            counted: 0,
            sets: opts.sets.clone(),
            first: None,
            last: None,
            gpu_ms: 0.0,
        });
        Ok(App {
            orbit: Orbit::new(glam::Vec3::splat(-1.0), glam::Vec3::ONE, 1, opts.framing),
            ui,
            stats: Stats {
                model: model.name.clone(),
                building: true,
                ..Default::default()
            },
            controls: Controls::default(),
            worker,
            model,
            pending: None,
            recolor: None,
            loading: false,
            reframe: true,
            ready: None,
            screenshot: false,
            redraw: true,
            panel_px: 0,
            last_frame: None,
            gfx: None,
            script,
            fatal: None,
            report: RunReport::default(),
            opts,
        })
    }

    fn settled(&self) -> bool {
        self.gfx.as_ref().is_some_and(|g| g.scene.is_some())
            && !self.worker.busy()
            && self.pending.is_none()
            && self.ready.is_none()
    }

    fn message(&mut self, text: impl Into<String>, is_error: bool) {
        let text = text.into();
        if self.script.is_some() && is_error {
            eprintln!("fibra view: {text}");
        }
        self.ui.message = Some((text, is_error));
    }

    fn apply(&mut self, a: Action) {
        match a {
            Action::Yarn(setup) => {
                self.ui.setup = setup.clone();
                self.pending = Some((setup, Instant::now()));
            }
            // Re-uploading compiles the program again: wait until the picker rests.
            Action::Colors => self.recolor = Some(Instant::now()),
            Action::Open(path) => self.open(path, true),
            Action::Reload => match self.model.path.clone() {
                Some(p) => self.open(p, false),
                None => self.message("the built-in sample has no file to reload", true),
            },
            Action::Screenshot => self.screenshot = true,
            Action::Frame => self.orbit.frame_model(),
            Action::Reset => self.orbit.reset(),
            Action::Vsync => {
                if let Some(Err(e)) = self.gfx.as_ref().map(|g| g.win.set_vsync(self.ui.vsync)) {
                    self.message(format!("the driver refused the swap interval: {e}"), true);
                }
            }
            Action::Environment => self.apply_environment(),
        }
        self.redraw = true;
    }

    fn command(&mut self, c: Command, el: &ActiveEventLoop) {
        match c {
            Command::Frame => self.apply(Action::Frame),
            Command::Reset => self.apply(Action::Reset),
            Command::Reload => self.apply(Action::Reload),
            Command::Screenshot => self.apply(Action::Screenshot),
            Command::ToggleVsync => {
                self.ui.vsync = !self.ui.vsync;
                self.apply(Action::Vsync);
            }
            Command::TogglePanel => self.ui.show_panel = !self.ui.show_panel,
            Command::Quit => el.exit(),
        }
        self.redraw = true;
    }

    fn open(&mut self, path: PathBuf, reframe: bool) {
        self.ui.model_text = path.display().to_string();
        let setup = self
            .pending
            .take()
            .map_or_else(|| self.ui.setup.clone(), |(s, _)| s);
        match self.worker.submit(Job::Load(path, setup)) {
            Ok(()) => {
                self.loading = true;
                self.reframe = reframe;
            }
            Err(e) => self.message(e.to_string(), true),
        }
    }

    /// Send a debounced yarn change to the worker once it has stayed still long enough.
    fn flush_pending(&mut self, now: Instant) {
        let wait = if self.script.is_some() {
            Duration::ZERO
        } else {
            DEBOUNCE
        };
        let due = self.pending.as_ref().is_some_and(|(_, t)| now - *t >= wait);
        if due && !self.loading {
            if let Some((setup, _)) = self.pending.take() {
                if let Err(e) = self
                    .worker
                    .submit(Job::Build(Arc::clone(&self.model), setup))
                {
                    self.message(e.to_string(), true);
                }
            }
        }
    }

    /// Upload a finished build; the old cloth stays on screen if the upload fails.
    fn take_built(&mut self, r: Result<Built, ViewerError>) -> Result<(), ViewerError> {
        self.loading = false;
        let built = match r {
            Ok(b) => b,
            Err(e) => {
                self.message(e.to_string(), true);
                return self.require_scene(e);
            }
        };
        let Some(g) = self.gfx.as_mut() else {
            return Ok(());
        };
        let (lo, hi, up) = (built.lo, built.hi, built.model.up_dimension);
        let (model, took) = (Arc::clone(&built.model), built.took);
        let warnings = built.cloth.warnings.join("; ");
        let ambient = self.ui.settings.environment.is_some();
        match GpuScene::upload(&g.win.gl, built, &self.ui.colors, ambient) {
            Ok(s) => g.scene = Some(s),
            Err(e) => {
                self.message(e.to_string(), true);
                return self.require_scene(e);
            }
        }
        if !Arc::ptr_eq(&model, &self.model) {
            g.win
                .window
                .set_title(&format!("fibra view — {}", model.name));
        }
        self.orbit.set_bounds(lo, hi, up);
        if std::mem::take(&mut self.reframe) {
            self.orbit.frame_model();
            self.orbit.framing.zoom = self.opts.framing.zoom;
        }
        self.stats.model = model.name.clone();
        self.stats.build_ms = took.as_secs_f64() * 1e3;
        self.model = model;
        let note = format!("built {} in {:.0} ms", self.model.name, self.stats.build_ms);
        self.message(
            if warnings.is_empty() {
                note
            } else {
                format!("{note}: {warnings}")
            },
            false,
        );
        Ok(())
    }

    /// A scripted run cannot go on without a cloth; an interactive one keeps the old one.
    fn require_scene(&mut self, e: ViewerError) -> Result<(), ViewerError> {
        let none = self.gfx.as_ref().is_none_or(|g| g.scene.is_none());
        if self.script.is_some() || none && self.opts.frames.is_some() {
            Err(e)
        } else {
            Ok(())
        }
    }

    /// Upload the cloth again with the panel's colours once they have stayed still.
    fn flush_recolor(&mut self, now: Instant) {
        if self.recolor.is_some_and(|t| now - t >= DEBOUNCE) {
            self.recolor = None;
            if let Err(e) = self.reupload() {
                self.message(e.to_string(), true);
            }
            self.redraw = true;
        }
    }

    /// The panel's environment as `fibra render --env` makes it: loaded, rotated, scaled and
    /// split into lights in the model's world; the cloth is uploaded again when the ambient
    /// table comes into use.
    fn apply_environment(&mut self) {
        let had = self.ui.settings.environment.is_some();
        if self.ui.env_spec.is_empty() {
            self.ui.settings.environment = None;
        } else {
            let made = fibra_light::Environment::from_spec(&self.ui.env_spec)
                .and_then(|e| e.with_rotation(self.ui.env_rotate))
                .and_then(|e| e.with_scale(self.ui.env_scale));
            match made {
                Ok(env) => {
                    let lights = self.ui.env_lights.clamp(1, fibra_light::MAX_LIGHTS as u32);
                    let up = u32::from(self.model.up_dimension);
                    self.ui.settings.environment = Some(fibra_light::split(
                        &env,
                        lights as usize,
                        fibra_light::world_from_env(up),
                    ));
                }
                Err(e) => {
                    self.ui.env_spec.clear();
                    self.ui.settings.environment = None;
                    self.message(e.to_string(), true);
                }
            }
        }
        if self.ui.settings.environment.is_some() != had {
            self.recolor = Some(Instant::now());
        }
    }

    fn reupload(&mut self) -> Result<(), ViewerError> {
        let Some(g) = self.gfx.as_mut() else {
            return Ok(());
        };
        if let Some(old) = g.scene.take() {
            let ambient = self.ui.settings.environment.is_some();
            g.scene = Some(GpuScene::upload(
                &g.win.gl,
                old.built,
                &self.ui.colors,
                ambient,
            )?);
        }
        Ok(())
    }
}
