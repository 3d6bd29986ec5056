//! The viewer's event loop: window events in, frames out.
//!
//! How it works: [`App`] is a winit `ApplicationHandler`. `resumed` opens the window and GL
//! context ([`Gfx`]); events go to egui first and, when egui does not want them, to the camera
//! controls. Frames are drawn on demand (input, a finished build, an animation), or every
//! frame in continuous and scripted runs. Yarn changes are debounced ([`DEBOUNCE`]) and built
//! on the [`Worker`] thread; the finished cloth is uploaded on this thread, which owns the
//! context. A scripted run (`frames`) counts only *settled* frames (a cloth on screen, nothing
//! building), applies its `--set` changes after the first, and writes its screenshot on the
//! last. An animation ([`Anim`], see [`crate::player`]) asks the worker for the player's
//! frame; the frame on screen is the last one built, and its camera is that frame's.

use crate::frame::{self, GpuScene, Viewport};
use crate::input::{Command, Controls};
use crate::orbit::Orbit;
use crate::player::{CameraPath, Player, Recording, SinkFactory};
use crate::scene::{Built, Frames, Job, Model, Worker, YarnSetup};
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

/// An animation being played.
pub(crate) struct Anim {
    pub(crate) player: Player,
    /// The moving cloth (`None`: only the camera moves).
    frames: Option<Arc<Frames>>,
    camera: Option<CameraPath>,
    sink: Option<SinkFactory>,
    /// Frame 0's box and up axis: every frame's camera is framed on it.
    bounds: Option<(glam::Vec3, glam::Vec3, u8)>,
    /// The frame on screen.
    shown: Option<u64>,
    /// The frame the worker is building.
    requested: Option<u64>,
    last_tick: Option<Instant>,
    pub(crate) recording: Option<Recording>,
    /// Frames recorded by the last recording that finished.
    recorded: u64,
}

impl Anim {
    /// The frame that should be on screen: the recording's next, else the player's.
    fn wanted(&self) -> u64 {
        self.recording
            .as_ref()
            .map_or_else(|| self.player.frame(), |r| r.next)
    }

    /// Whether the frame on screen is the one wanted.
    fn on_target(&self) -> bool {
        self.shown == Some(self.wanted())
    }
}

pub(crate) struct App {
    opts: ViewerOptions,
    pub(crate) anim: Option<Anim>,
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

/// The top-left `size` of a `width`-wide RGBA8 image.
fn crop(rgba: &[u8], width: u32, size: (u32, u32)) -> Vec<u8> {
    let (row, keep) = (width as usize * 4, size.0 as usize * 4);
    rgba.chunks_exact(row)
        .take(size.1 as usize)
        .flat_map(|r| &r[..keep])
        .copied()
        .collect()
}

impl App {
    pub(crate) fn new(mut opts: ViewerOptions) -> Result<App, ViewerError> {
        let model = Arc::new(opts.model.clone());
        let mut worker = Worker::new();
        let anim = opts.animation.take().map(|a| {
            let mut player = Player::new(a.range.clone(), a.fps);
            player.seek(opts.start_frame);
            player.playing = opts.play;
            Anim {
                player,
                frames: a.cloth.map(|source| {
                    Arc::new(Frames {
                        source: std::sync::Mutex::new(source),
                        setup: opts.setup.clone(),
                    })
                }),
                camera: a.camera,
                sink: a.sink,
                bounds: a.bounds,
                shown: None,
                requested: None,
                last_tick: None,
                recording: opts
                    .record
                    .clone()
                    .map(|p| Recording::new(p, a.range.clone(), false)),
                recorded: 0,
            }
        });
        match anim
            .as_ref()
            .and_then(|a| a.frames.clone().map(|f| (f, a.wanted())))
        {
            Some((frames, k)) => {
                let job = Job::Frame(Arc::clone(&model), frames, k, opts.setup.clone());
                worker.submit(job)?;
            }
            None => worker.submit(Job::Build(Arc::clone(&model), opts.setup.clone()))?,
        }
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
            player: None,
            record_path: opts
                .record
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| {
                    let p = crate::player::next_free_name(Path::new("."), "mp4");
                    p.display().to_string()
                }),
            recording: None,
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
            anim,
        })
    }

    fn settled(&self) -> bool {
        self.gfx.as_ref().is_some_and(|g| g.scene.is_some())
            && !self.worker.busy()
            && self.pending.is_none()
            && self.ready.is_none()
            && self.anim.as_ref().is_none_or(Anim::on_target)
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
            Action::Record(path) => self.start_recording(path),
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
            Command::TogglePlay | Command::StepBack | Command::StepForward => {
                if let Some(a) = self.anim.as_mut().filter(|a| a.recording.is_none()) {
                    match c {
                        Command::TogglePlay => a.player.toggle(),
                        Command::StepBack => a.player.step(-1),
                        _ => a.player.step(1),
                    }
                }
            }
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
                let model = Arc::clone(&self.model);
                let job = match self.anim.as_mut() {
                    Some(a) if a.frames.is_some() => {
                        let k = a.wanted();
                        a.requested = Some(k);
                        let frames = a.frames.clone().expect("checked");
                        Job::Frame(model, frames, k, setup)
                    }
                    _ => Job::Build(model, setup),
                };
                if let Err(e) = self.worker.submit(job) {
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
        let (mut lo, mut hi, mut up) = (built.lo, built.hi, built.model.up_dimension);
        let (model, took, frame) = (Arc::clone(&built.model), built.took, built.frame);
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
        match self.anim.as_mut() {
            // A still model opened while an animation played ends the animation.
            Some(a) if frame.is_none() && a.frames.is_some() => self.anim = None,
            Some(a) => {
                a.shown = frame.or(a.shown);
                // Every frame is framed on frame 0's box, as `fibra render` frames a sequence.
                if let Some(b) = a.bounds {
                    (lo, hi, up) = b;
                }
            }
            None => {}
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
        let note = match frame {
            Some(k) => format!("frame {k}: {note}"),
            None => note,
        };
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

    /// Advance the player and ask for the frame it wants; `true` when a redraw is due.
    fn tick_animation(&mut self, now: Instant) -> bool {
        let Some(a) = self.anim.as_mut() else {
            return false;
        };
        let dt = a.last_tick.map_or(0.0, |t| (now - t).as_secs_f64());
        a.last_tick = Some(now);
        if a.recording.is_none() {
            a.player.tick(dt);
        }
        let k = a.wanted();
        match &a.frames {
            None => {
                let moved = a.shown != Some(k);
                a.shown = Some(k);
                moved
            }
            Some(frames) => {
                if a.shown != Some(k) && a.requested != Some(k) && !self.loading {
                    let job = Job::Frame(
                        Arc::clone(&self.model),
                        Arc::clone(frames),
                        k,
                        self.ui.setup.clone(),
                    );
                    match self.worker.submit(job) {
                        Ok(()) => a.requested = Some(k),
                        Err(e) => {
                            self.message(e.to_string(), true);
                        }
                    }
                }
                false
            }
        }
    }

    /// The camera of the frame on screen.
    fn camera(&self, orbit: &Orbit) -> fibra_gl::Camera {
        match self.anim.as_ref() {
            Some(Anim {
                camera: Some(path),
                shown: Some(k),
                ..
            }) => {
                let (lo, hi, up) = orbit.bounds();
                path(*k, &orbit.framing, lo, hi, up)
            }
            _ => orbit.camera(),
        }
    }

    /// Start recording the animation's range to `path`.
    fn start_recording(&mut self, path: PathBuf) {
        let Some(a) = self.anim.as_mut() else {
            return self.message("nothing moves: a recording needs an animation", true);
        };
        if a.sink.is_none() {
            return self.message("this viewer was started without a video writer", true);
        }
        let was = a.player.playing;
        a.player.playing = false;
        a.recording = Some(Recording::new(path, a.player.range.clone(), was));
    }

    /// Hand the pixels of the frame on screen to the recording; finish it after the last.
    fn record(&mut self, (w, h): (u32, u32), rgba: Vec<u8>) -> Result<(), ViewerError> {
        let Some(a) = self.anim.as_mut() else {
            return Ok(());
        };
        let fps = a.player.fps;
        let (Some(rec), Some(factory)) = (a.recording.as_mut(), a.sink.as_ref()) else {
            return Ok(());
        };
        // H.264 in yuv420p wants even sides: the last odd column or row is left out.
        let (ew, eh) = (w & !1, h & !1);
        let rgba = crop(&rgba, w, (ew, eh));
        let step = (|| -> Result<bool, String> {
            match rec.size {
                None => {
                    rec.sink = Some(factory(&rec.path, ew, eh, fps)?);
                    rec.size = Some((ew, eh));
                }
                Some(s) if s != (ew, eh) => {
                    return Err(format!(
                        "the view changed size from {}x{} to {ew}x{eh} during the recording",
                        s.0, s.1
                    ))
                }
                Some(_) => {}
            }
            let sink = rec.sink.as_mut().ok_or("the recording is closed")?;
            sink.frame(rec.next, &rgba)?;
            rec.next += 1;
            Ok(rec.next >= rec.end)
        })();
        let done = match step {
            Ok(false) => return Ok(()),
            Ok(true) => rec
                .sink
                .take()
                .map_or(Ok(()), |s| s.finish())
                .map(|()| rec.end - rec.start),
            Err(e) => Err(e),
        };
        let rec = a.recording.take().expect("recording");
        a.player.playing = rec.was_playing;
        let scripted = self.opts.record.is_some();
        match done {
            Ok(n) => {
                a.recorded = n;
                self.message(
                    format!("recorded {n} frames to {}", rec.path.display()),
                    false,
                );
                Ok(())
            }
            Err(e) => {
                let e = format!("recording {}: {e}; nothing written", rec.path.display());
                if scripted {
                    return Err(ViewerError::BadParam(e));
                }
                self.message(e, true);
                Ok(())
            }
        }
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
