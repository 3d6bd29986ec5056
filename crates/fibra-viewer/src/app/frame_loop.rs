//! The `ApplicationHandler` of [`App`]: events, redraws, screenshots, the scripted run.

use super::*;

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(el, &self.opts) {
            Ok(g) => {
                // SAFETY: string queries on the context just made current.
                self.stats.renderer = unsafe { g.win.gl.get_parameter_string(glow::RENDERER) };
                self.report.renderer = self.stats.renderer.clone();
                if let Err(e) = g.win.set_vsync(self.ui.vsync) {
                    self.ui.message = Some((format!("vsync: {e}"), true));
                }
                self.gfx = Some(g);
            }
            Err(e) => self.fail(el, e),
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = self.gfx.as_mut() else {
            return;
        };
        let response = g.egui.on_window_event(&g.win.window, &event);
        self.redraw |= response.repaint;
        let height = g.win.size().1;
        // The pointer belongs to the panel when it is over it (judged by the last frame's
        // layout, as egui's own pointer state may be frames old on a slow renderer) or
        // dragging one of its widgets.
        let over_panel = self
            .controls
            .cursor_position()
            .is_some_and(|p| p.x < f64::from(self.panel_px));
        let wants_keys = g.egui.egui_ctx.wants_keyboard_input();
        let wants_pointer = over_panel || g.egui.egui_ctx.is_using_pointer();
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw_frame(el) {
                    self.fail(el, e);
                }
            }
            WindowEvent::Resized(size) => {
                g.win.resize(size.width, size.height);
                self.redraw = true;
            }
            WindowEvent::DroppedFile(path) => self.apply(Action::Open(path)),
            WindowEvent::Focused(false) => self.controls.release_all(),
            WindowEvent::ModifiersChanged(m) => self.controls.shift = m.state().shift_key(),
            WindowEvent::KeyboardInput { event: k, .. }
                if !wants_keys || k.state == ElementState::Released =>
            {
                let pressed = k.state == ElementState::Pressed;
                if let Some(c) = self.controls.key(&k.logical_key, pressed, k.repeat) {
                    self.command(c, el);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                if !pressed || !wants_pointer {
                    self.controls.button(button, pressed);
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.redraw |= self.controls.cursor(position, &mut self.orbit, height);
            }
            WindowEvent::MouseWheel { delta, .. } if !wants_pointer => {
                self.redraw |= self.controls.wheel(delta, &mut self.orbit);
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, el: &ActiveEventLoop) {
        let now = Instant::now();
        self.flush_pending(now);
        self.flush_recolor(now);
        if self.ready.is_none() {
            self.ready = self.worker.poll();
        }
        self.redraw |= self.tick_animation(now);
        let busy = self.worker.busy() || self.pending.is_some() || self.recolor.is_some();
        // While an animation plays, wake up once a frame (or to poll its builds).
        let playing = self.anim.as_ref().and_then(|a| {
            let rate = f64::from(a.player.fps * a.player.speed.abs());
            (a.player.playing || a.recording.is_some())
                .then(|| Duration::from_secs_f64((1.0 / rate.max(1.0)).min(POLL.as_secs_f64())))
        });
        let every_frame = self.script.is_some() || self.ui.continuous || self.controls.active();
        if every_frame || self.redraw || self.ready.is_some() {
            self.redraw = false;
            if let Some(g) = &self.gfx {
                g.win.window.request_redraw();
            }
        }
        el.set_control_flow(if every_frame {
            ControlFlow::Poll
        } else if let Some(wait) = playing {
            ControlFlow::WaitUntil(now + wait)
        } else if busy {
            ControlFlow::WaitUntil(now + POLL)
        } else {
            ControlFlow::Wait
        });
    }

    fn exiting(&mut self, _el: &ActiveEventLoop) {
        if let Some(g) = self.gfx.as_mut() {
            g.egui.destroy();
        }
        // GL objects go before the window and context (field order of Gfx).
        self.gfx = None;
    }
}

impl App {
    fn fail(&mut self, el: &ActiveEventLoop, e: ViewerError) {
        self.fatal.get_or_insert(e);
        el.exit();
    }

    fn redraw_frame(&mut self, el: &ActiveEventLoop) -> Result<(), ViewerError> {
        let now = Instant::now();
        if let Some(r) = self.ready.take() {
            self.take_built(r)?;
            // One more frame, so the overlay shows the new cloth's numbers.
            self.redraw = true;
        }
        self.stats.building = self.worker.busy() || self.pending.is_some() || self.loading;
        let settled = self.settled();
        let dt = self.last_frame.map_or(0.0, |t| (now - t).as_secs_f32());
        let height = self.gfx.as_ref().map_or(1, |g| g.win.size().1);
        self.controls.tick(&mut self.orbit, dt, height);
        let last = self
            .script
            .as_ref()
            .is_some_and(|s| settled && s.counted + 1 >= s.frames);
        let recording = settled && self.anim.as_ref().is_some_and(|a| a.recording.is_some());
        let (actions, shown) = self.draw(last, recording)?;
        if let Some((size, rgba)) = shown {
            self.record(size, rgba)?;
            if self.opts.record.is_some()
                && self.anim.as_ref().is_some_and(|a| a.recording.is_none())
            {
                self.report.frames = self.anim.as_ref().map_or(0, |a| a.recorded as u32);
                el.exit();
            }
        }
        for a in actions {
            self.apply(a);
        }
        let smooth = |old: f64, new: f64| {
            if old == 0.0 {
                new
            } else {
                0.8 * old + 0.2 * new
            }
        };
        let s = &mut self.stats;
        s.frame_ms = smooth(s.frame_ms, now.elapsed().as_secs_f64() * 1e3);
        if let Some(prev) = self.last_frame.replace(now) {
            s.interval_ms = smooth(s.interval_ms, (now - prev).as_secs_f64() * 1e3);
        }
        s.continuous = self.ui.continuous || self.script.is_some();
        if settled {
            self.script_step(el)?;
        }
        Ok(())
    }

    /// Draw one frame; `last` takes the scripted run's screenshot, `record` returns the
    /// scene's pixels as shown (for the recording).
    #[allow(clippy::type_complexity)]
    fn draw(
        &mut self,
        last: bool,
        record: bool,
    ) -> Result<(Vec<Action>, Option<((u32, u32), Vec<u8>)>), ViewerError> {
        let (actions, view) = self.run_ui()?;
        self.panel_px = view.x;
        self.orbit
            .set_aspect(view.width as f32 / view.height as f32);
        let camera = self.camera(&self.orbit);
        let g = self
            .gfx
            .as_mut()
            .ok_or(ViewerError::Window("no window".into()))?;
        g.target.resize(view.width, view.height)?;
        let gl = Arc::clone(&g.win.gl);
        let (scene, settings) = (g.scene.as_ref(), &self.ui.settings);
        let yarn = frame::draw_scene(&gl, &g.target, scene, &camera, settings, &mut g.queries)?;
        frame::blit_to_window(&gl, &g.target, view);
        let shown = match record {
            true => Some(((view.width, view.height), frame::read_window(&gl, view)?)),
            false => None,
        };
        // A scripted run writes a screenshot only when it was given a path.
        let scripted_shot = last && self.opts.screenshot.is_some();
        let shot = (scripted_shot || std::mem::take(&mut self.screenshot))
            .then(|| self.take_screenshot(view, last));
        let g = self
            .gfx
            .as_mut()
            .ok_or(ViewerError::Window("no window".into()))?;
        let ui_time = g.ui_queries.measure(|| g.egui.paint(&g.win.window))?;
        g.win.swap()?;
        self.update_stats(view, yarn, ui_time);
        match shot {
            Some(Err(e)) if last => return Err(e),
            Some(Err(e)) => self.message(e.to_string(), true),
            Some(Ok(p)) => self.message(format!("wrote {}", p.display()), false),
            None => {}
        }
        Ok((actions, shown))
    }

    /// Lay out the panel and overlay; returns the panel's actions and where the scene goes.
    fn run_ui(&mut self) -> Result<(Vec<Action>, Viewport), ViewerError> {
        let g = self
            .gfx
            .as_mut()
            .ok_or(ViewerError::Window("no window".into()))?;
        // The panel edits a copy of the player; it goes back after the panel ran (not while
        // recording, which steps the frames itself).
        let recording = self.anim.as_ref().and_then(|a| a.recording.as_ref());
        self.ui.recording = recording.map(|r| (r.next - r.start, r.end - r.start));
        self.ui.player = self.anim.as_ref().map(|a| a.player.clone());
        let (ui, stats) = (&mut self.ui, &self.stats);
        let mut actions = Vec::new();
        let mut panel_px = 0;
        g.egui.run(&g.win.window, |ctx| {
            if ui.show_panel {
                actions = ui::panel(ctx, ui);
                let left = ctx.available_rect().min.x * ctx.pixels_per_point();
                panel_px = left.round().max(0.0) as u32;
            }
            ui::overlay(ctx, stats);
        });
        self.redraw |= g.egui.egui_ctx.has_requested_repaint();
        if let (Some(a), Some(p)) = (self.anim.as_mut(), self.ui.player.take()) {
            if a.recording.is_none() && a.player != p {
                a.player = p;
                self.redraw = true;
            }
        }
        Ok((actions, Viewport::beside_panel(g.win.size(), panel_px)))
    }

    fn update_stats(&mut self, view: Viewport, yarn: QueryResults, ui_time: QueryResults) {
        let Some(g) = self.gfx.as_ref() else {
            return;
        };
        let s = &mut self.stats;
        s.yarn_gpu_ms = yarn.elapsed_ns as f64 / 1e6;
        s.ui_gpu_ms = ui_time.elapsed_ns as f64 / 1e6;
        s.triangles = yarn.primitives_generated;
        s.patches = g.scene.as_ref().map_or(0, |sc| sc.renderer.patch_count());
        // The renderer's shadow map (a 32-bit depth texture) is created on first use.
        let shadow = if self.ui.settings.shadows {
            (self.ui.settings.shadow_resolution.clamp(64, 8192) as usize).pow(2) * 4
        } else {
            0
        };
        s.cloth_bytes = g.scene.as_ref().map_or(0, |sc| sc.renderer.gpu_bytes()) + shadow;
        s.target_bytes = frame::target_bytes(&g.target);
        (s.size, s.samples) = ((view.width, view.height), g.target.samples());
    }

    /// Write the scene (without the panel) to a PNG: the view's pixels as on screen, or a
    /// larger image drawn through the offscreen path.
    fn take_screenshot(&mut self, view: Viewport, scripted: bool) -> Result<PathBuf, ViewerError> {
        let g = self
            .gfx
            .as_ref()
            .ok_or(ViewerError::Window("no window".into()))?;
        let path = self
            .opts
            .screenshot
            .clone()
            .unwrap_or_else(|| next_free_name(Path::new(".")));
        let (size, rgba) = if self.ui.shot_window_size {
            let img = frame::read_window(&g.win.gl, view)?;
            ((view.width, view.height), img)
        } else {
            let size = self.ui.shot_size;
            let mut orbit = self.orbit.clone();
            orbit.set_aspect(size.0 as f32 / size.1 as f32);
            let (scene, settings) = (g.scene.as_ref(), &self.ui.settings);
            let img = frame::render_image(
                &g.win.gl,
                scene,
                &self.camera(&orbit),
                size,
                self.opts.msaa,
                settings,
            )?;
            (size, img)
        };
        fibra_gl::write_png(&path, size.0, size.1, &rgba)?;
        if scripted {
            self.report.screenshot = Some(path.clone());
        }
        Ok(path)
    }

    /// Count a settled frame of a scripted run; apply its changes after the first, stop after
    /// the last.
    fn script_step(&mut self, el: &ActiveEventLoop) -> Result<(), ViewerError> {
        let Some(s) = self.script.as_mut() else {
            return Ok(());
        };
        let now = Instant::now();
        s.counted += 1;
        s.first.get_or_insert(now);
        s.last = Some(now);
        s.gpu_ms += self.stats.yarn_gpu_ms;
        self.report.frames = s.counted;
        self.report.gpu_ms = s.gpu_ms / s.counted as f64;
        if let (Some(a), Some(b)) = (s.first, s.last) {
            if s.counted > 1 {
                self.report.seconds_per_frame =
                    Some((b - a).as_secs_f64() / (s.counted - 1) as f64);
            }
        }
        self.report.size = self.stats.size;
        if s.counted >= s.frames {
            el.exit();
            return Ok(());
        }
        if s.counted == 1 && !s.sets.is_empty() {
            let mut setup = self.ui.setup.clone();
            for (k, v) in std::mem::take(&mut s.sets) {
                crate::params::set_by_key(&mut setup, &k, &v)?;
            }
            self.apply(Action::Yarn(setup));
        }
        Ok(())
    }
}

/// `fibra-view-NNN.png` in `dir`, the first that does not exist.
fn next_free_name(dir: &Path) -> PathBuf {
    crate::player::next_free_name(dir, "png")
}
