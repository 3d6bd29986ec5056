//! Mouse and keyboard to camera moves and viewer commands.
//!
//! How it works: held keys move the camera at fixed rates per second (scaled by the frame's
//! time step), so motion is smooth and the same at any frame rate; mouse drags move it by
//! fixed amounts per pixel. Bindings: left drag orbits, right or middle drag (or shift + left)
//! pans, the wheel zooms; arrows orbit, shift + arrows pan, +/− and PageUp/PageDown zoom.
//! One-shot keys are [`Command`]s: see [`command_for_key`].

use crate::orbit::Orbit;
use winit::dpi::PhysicalPosition;
use winit::event::{MouseButton, MouseScrollDelta};
use winit::keyboard::{Key, NamedKey};

/// Degrees per second of held-key orbiting.
const ORBIT_DEG_PER_S: f32 = 90.0;
/// Degrees per pixel of drag.
const ORBIT_DEG_PER_PX: f32 = 0.4;
/// Viewport heights per second of held-key panning.
const PAN_HEIGHTS_PER_S: f32 = 0.5;
/// Distance factor per second of held-key zooming (in or out).
const ZOOM_PER_S: f32 = 2.5;
/// Distance factor per wheel line.
const ZOOM_PER_LINE: f32 = 0.9;
/// Pixels of a pixel-precise wheel delta that count as one line.
const PIXELS_PER_LINE: f32 = 40.0;

/// One-shot actions bound to keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// F: fit the model in view.
    Frame,
    /// Home: back to the starting view.
    Reset,
    /// R: read the model file again.
    Reload,
    /// P: write a screenshot.
    Screenshot,
    /// V: vsync on/off.
    ToggleVsync,
    /// Tab: show/hide the panel.
    TogglePanel,
    /// Space: play/pause an animation.
    TogglePlay,
    /// `,` / `.`: one animation frame back / on.
    StepBack,
    StepForward,
    /// Escape: quit.
    Quit,
}

/// The command a key press gives, if any.
pub fn command_for_key(key: &Key) -> Option<Command> {
    match key {
        Key::Named(NamedKey::Home) => Some(Command::Reset),
        Key::Named(NamedKey::Tab) => Some(Command::TogglePanel),
        Key::Named(NamedKey::Escape) => Some(Command::Quit),
        Key::Named(NamedKey::Space) => Some(Command::TogglePlay),
        Key::Character(c) => match c.to_lowercase().as_str() {
            "f" => Some(Command::Frame),
            "r" => Some(Command::Reload),
            "p" => Some(Command::Screenshot),
            "v" => Some(Command::ToggleVsync),
            "," => Some(Command::StepBack),
            "." => Some(Command::StepForward),
            _ => None,
        },
        _ => None,
    }
}

/// Keys that act while held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Held {
    Left,
    Right,
    Up,
    Down,
    ZoomIn,
    ZoomOut,
}

fn held_for_key(key: &Key) -> Option<Held> {
    match key {
        Key::Named(NamedKey::ArrowLeft) => Some(Held::Left),
        Key::Named(NamedKey::ArrowRight) => Some(Held::Right),
        Key::Named(NamedKey::ArrowUp) => Some(Held::Up),
        Key::Named(NamedKey::ArrowDown) => Some(Held::Down),
        Key::Named(NamedKey::PageUp) => Some(Held::ZoomIn),
        Key::Named(NamedKey::PageDown) => Some(Held::ZoomOut),
        Key::Character(c) if c == "+" || c == "=" => Some(Held::ZoomIn),
        Key::Character(c) if c == "-" || c == "_" => Some(Held::ZoomOut),
        _ => None,
    }
}

/// What the mouse is dragging.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    Orbit,
    Pan,
}

/// Input state between events.
#[derive(Debug, Default)]
pub struct Controls {
    held: Vec<Held>,
    drag: Option<Drag>,
    cursor: Option<PhysicalPosition<f64>>,
    /// Shift is down.
    pub shift: bool,
}

impl Controls {
    /// A key went down or up; a press may give a command.
    pub fn key(&mut self, key: &Key, pressed: bool, repeat: bool) -> Option<Command> {
        if let Some(h) = held_for_key(key) {
            self.held.retain(|&k| k != h);
            if pressed {
                self.held.push(h);
            }
            return None;
        }
        (pressed && !repeat).then(|| command_for_key(key)).flatten()
    }

    /// The last cursor position seen, window pixels.
    pub fn cursor_position(&self) -> Option<PhysicalPosition<f64>> {
        self.cursor
    }

    /// Forget held keys and drags (focus lost).
    pub fn release_all(&mut self) {
        self.held.clear();
        self.drag = None;
    }

    /// Whether something moves the camera every frame.
    pub fn active(&self) -> bool {
        !self.held.is_empty()
    }

    /// Apply held keys over `dt` seconds; `true` when the camera moved.
    pub fn tick(&self, orbit: &mut Orbit, dt: f32, height: u32) -> bool {
        let dt = dt.clamp(0.0, 0.25);
        for h in &self.held {
            let (x, y) = match h {
                Held::Left => (-1.0, 0.0),
                Held::Right => (1.0, 0.0),
                Held::Up => (0.0, 1.0),
                Held::Down => (0.0, -1.0),
                Held::ZoomIn => {
                    orbit.zoom(ZOOM_PER_S.powf(-dt));
                    continue;
                }
                Held::ZoomOut => {
                    orbit.zoom(ZOOM_PER_S.powf(dt));
                    continue;
                }
            };
            if self.shift {
                let px = PAN_HEIGHTS_PER_S * height as f32 * dt;
                orbit.pan_pixels(x * px, -y * px, height);
            } else {
                orbit.rotate(-x * ORBIT_DEG_PER_S * dt, y * ORBIT_DEG_PER_S * dt);
            }
        }
        !self.held.is_empty()
    }

    /// A mouse button changed.
    pub fn button(&mut self, button: MouseButton, pressed: bool) {
        self.drag = match (pressed, button) {
            (false, _) => None,
            (true, MouseButton::Left) if !self.shift => Some(Drag::Orbit),
            (true, MouseButton::Left | MouseButton::Right | MouseButton::Middle) => Some(Drag::Pan),
            (true, _) => self.drag,
        };
    }

    /// The cursor moved; `true` when the camera moved.
    pub fn cursor(&mut self, to: PhysicalPosition<f64>, orbit: &mut Orbit, height: u32) -> bool {
        let from = self.cursor.replace(to);
        let (Some(from), Some(drag)) = (from, self.drag) else {
            return false;
        };
        let (dx, dy) = ((to.x - from.x) as f32, (to.y - from.y) as f32);
        match drag {
            Drag::Orbit => orbit.rotate(-dx * ORBIT_DEG_PER_PX, dy * ORBIT_DEG_PER_PX),
            Drag::Pan => orbit.pan_pixels(dx, dy, height),
        }
        true
    }

    /// The wheel turned; `true` when the camera moved.
    pub fn wheel(&self, delta: MouseScrollDelta, orbit: &mut Orbit) -> bool {
        let lines = match delta {
            MouseScrollDelta::LineDelta(_, y) => y,
            MouseScrollDelta::PixelDelta(p) => p.y as f32 / PIXELS_PER_LINE,
        };
        if lines == 0.0 {
            return false;
        }
        orbit.zoom(ZOOM_PER_LINE.powf(lines));
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_gl::Framing;
    use glam::Vec3;

    fn orbit() -> Orbit {
        Orbit::new(Vec3::splat(-1.0), Vec3::splat(1.0), 1, Framing::default())
    }

    #[test]
    fn keys_give_commands_once() {
        let mut c = Controls::default();
        let f = Key::Character("F".into());
        assert_eq!(c.key(&f, true, false), Some(Command::Frame));
        assert_eq!(c.key(&f, true, true), None, "auto-repeat");
        assert_eq!(c.key(&f, false, false), None);
        assert_eq!(
            command_for_key(&Key::Named(NamedKey::Escape)),
            Some(Command::Quit)
        );
        assert_eq!(command_for_key(&Key::Character("x".into())), None);
    }

    #[test]
    fn held_keys_move_in_proportion_to_time() {
        let mut c = Controls::default();
        let left = Key::Named(NamedKey::ArrowLeft);
        c.key(&left, true, false);
        let (mut a, mut b) = (orbit(), orbit());
        c.tick(&mut a, 0.1, 600);
        c.tick(&mut b, 0.05, 600);
        c.tick(&mut b, 0.05, 600);
        assert!((a.framing.azimuth_deg - b.framing.azimuth_deg).abs() < 1e-3);
        assert!(
            (a.framing.azimuth_deg - 9.0).abs() < 1e-3,
            "{}",
            a.framing.azimuth_deg
        );
        c.key(&left, false, false);
        assert!(!c.active() && !c.tick(&mut a, 0.1, 600));
    }

    #[test]
    fn drags_orbit_or_pan_and_the_wheel_zooms() {
        let mut c = Controls::default();
        let mut o = orbit();
        let at = |x: f64| PhysicalPosition::new(x, 100.0);
        assert!(!c.cursor(at(0.0), &mut o, 600), "no drag yet");
        c.button(MouseButton::Left, true);
        assert!(c.cursor(at(10.0), &mut o, 600));
        assert!((o.framing.azimuth_deg - 356.0).abs() < 1e-3);
        c.button(MouseButton::Left, false);
        c.button(MouseButton::Right, true);
        let t0 = o.camera().target;
        c.cursor(at(30.0), &mut o, 600);
        assert!((o.camera().target - t0).length() > 0.0);
        let d0 = (o.camera().eye - o.camera().target).length();
        assert!(c.wheel(MouseScrollDelta::LineDelta(0.0, 2.0), &mut o));
        let d1 = (o.camera().eye - o.camera().target).length();
        assert!((d1 / d0 - 0.81).abs() < 1e-3, "{d1} {d0}");
    }
}
