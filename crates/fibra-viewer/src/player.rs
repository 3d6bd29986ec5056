//! Playing an animation in the viewer: a sequence of cloths and/or a moving camera, with
//! play, pause, scrub, speed, loop, and a recording of what is shown.
//!
//! How it works: an [`Animation`] is handed in by the caller (the `fibra` command builds it
//! from the same options as `fibra render`): the number of frames, the frame rate, where each
//! frame's cloth comes from ([`ClothSource`], run on the viewer's build thread) and each
//! frame's camera ([`CameraPath`]). The [`Player`] is pure logic: a clock in frames that
//! advances by `dt · fps · speed` while playing, wraps at the end of the range when looping
//! and stops on the last frame otherwise; scrubbing sets the clock. The viewer asks the build
//! thread for the player's frame; the frame on screen is the last one built (a slow build
//! drops frames rather than slowing the clock), and the camera is always that frame's, so
//! cloth and camera never disagree. A [`Recording`] steps through every frame of the range
//! once, waits for each to be built and drawn, and hands the pixels shown to a
//! [`FrameSink`] (the `fibra` command's video writer, the one `fibra render` uses).

use fibra_gl::{Camera, Framing};
use fibra_model::cloth::Cloth;
use glam::Vec3;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Each frame's cloth of an animated model.
pub trait ClothSource: Send {
    /// The cloth of frame `i`, built as `fibra render` builds that frame.
    fn cloth(&mut self, i: u64) -> Result<Cloth, String>;
}

/// The camera of frame `i`, from the viewer's current framing and frame 0's box
/// (`lo`, `hi`, up axis), as `fibra render` frames a sequence.
pub type CameraPath = Box<dyn Fn(u64, &Framing, Vec3, Vec3, u8) -> Camera + Send>;

/// Where recorded frames go (RGBA8 rows top first, all of one size).
pub trait FrameSink {
    /// Frame number `i` of the sequence.
    fn frame(&mut self, i: u64, rgba: &[u8]) -> Result<(), String>;
    /// Complete the file; dropping a sink without finishing leaves nothing behind.
    fn finish(self: Box<Self>) -> Result<(), String>;
}

/// Opens a [`FrameSink`]: path, width, height, frames per second.
pub type SinkFactory =
    Box<dyn Fn(&Path, u32, u32, f32) -> Result<Box<dyn FrameSink>, String> + Send>;

/// An animation to play.
pub struct Animation {
    /// Frames of the whole sequence.
    pub frames: u64,
    /// The part played (`--frame-range`), inside `0..frames`.
    pub range: Range<u64>,
    /// Frames per second at speed 1 (and of recordings).
    pub fps: f32,
    /// The cloth of each frame; `None` when only the camera moves.
    pub cloth: Option<Box<dyn ClothSource>>,
    /// The camera of each frame; `None` when the camera is the user's.
    pub camera: Option<CameraPath>,
    /// Opens recordings.
    pub sink: Option<SinkFactory>,
    /// Frame 0's box and up axis, on which every frame's camera is framed (`None`: the box
    /// of the cloth shown).
    pub bounds: Option<(Vec3, Vec3, u8)>,
}

impl std::fmt::Debug for Animation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Animation")
            .field("frames", &self.frames)
            .field("range", &self.range)
            .field("fps", &self.fps)
            .field("moving_cloth", &self.cloth.is_some())
            .field("moving_camera", &self.camera.is_some())
            .finish()
    }
}

/// The play/pause/scrub/speed/loop state.
#[derive(Clone, Debug, PartialEq)]
pub struct Player {
    /// The frames played.
    pub range: Range<u64>,
    pub fps: f32,
    pub playing: bool,
    /// Multiplies `fps` (negative plays backwards).
    pub speed: f32,
    pub looping: bool,
    /// Position in frames (fractional between frames).
    clock: f64,
}

/// Speeds the panel offers.
pub const SPEEDS: [f32; 7] = [-1.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];

impl Player {
    /// At the first frame of `range`, paused.
    pub fn new(range: Range<u64>, fps: f32) -> Player {
        let range = range.start..range.end.max(range.start + 1);
        Player {
            clock: range.start as f64,
            range,
            fps,
            playing: false,
            speed: 1.0,
            looping: true,
        }
    }

    /// The frame to show.
    pub fn frame(&self) -> u64 {
        (self.clock.floor() as u64).clamp(self.range.start, self.range.end - 1)
    }

    /// Frames in the range.
    pub fn len(&self) -> u64 {
        self.range.end - self.range.start
    }

    /// Whether the range is one frame.
    pub fn is_empty(&self) -> bool {
        self.len() <= 1
    }

    /// Advance the clock by `dt` seconds if playing; returns the frame to show.
    pub fn tick(&mut self, dt: f64) -> u64 {
        if !(self.playing && dt.is_finite() && dt > 0.0) {
            return self.frame();
        }
        let (a, b) = (self.range.start as f64, self.range.end as f64);
        let mut c = self.clock + dt * self.fps as f64 * self.speed as f64;
        if self.looping {
            c = a + (c - a).rem_euclid(b - a);
        } else if c >= b || c < a {
            // Stop on the end the clock ran into.
            c = if c >= b { b - 1.0 } else { a };
            self.playing = false;
        }
        self.clock = c;
        self.frame()
    }

    /// Scrub to frame `i` (clamped into the range); playing or paused stays as it was.
    pub fn seek(&mut self, i: u64) {
        self.clock = i.clamp(self.range.start, self.range.end - 1) as f64;
    }

    /// One frame forward or back (`delta`), wrapping when looping; pauses.
    pub fn step(&mut self, delta: i64) {
        self.playing = false;
        let (a, n) = (self.range.start as i64, self.len() as i64);
        let mut k = self.frame() as i64 - a + delta;
        k = if self.looping {
            k.rem_euclid(n)
        } else {
            k.clamp(0, n - 1)
        };
        self.clock = (a + k) as f64;
    }

    /// Play or pause; playing from the last frame of a non-looping range starts again.
    pub fn toggle(&mut self) {
        self.playing = !self.playing;
        if self.playing && !self.looping && self.speed > 0.0 && self.frame() + 1 >= self.range.end {
            self.clock = self.range.start as f64;
        }
    }
}

/// A recording in progress: every frame of the range, once, in order.
pub struct Recording {
    pub path: PathBuf,
    pub start: u64,
    /// The next frame to record.
    pub next: u64,
    pub end: u64,
    /// Opened at the first frame (its size fixes the video's).
    pub sink: Option<Box<dyn FrameSink>>,
    pub size: Option<(u32, u32)>,
    /// Whether the player was playing before (it plays on afterwards).
    pub was_playing: bool,
}

impl Recording {
    /// Record `range` to `path`.
    pub fn new(path: PathBuf, range: Range<u64>, was_playing: bool) -> Recording {
        Recording {
            path,
            start: range.start,
            next: range.start,
            end: range.end,
            sink: None,
            size: None,
            was_playing,
        }
    }
}

/// `fibra-view-NNN.EXT` in `dir`, the first that does not exist.
pub fn next_free_name(dir: &Path, ext: &str) -> PathBuf {
    (1..)
        .map(|n| dir.join(format!("fibra-view-{n:03}.{ext}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(format!("fibra-view.{ext}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paused_player_stays_and_a_playing_one_advances_at_fps_times_speed() {
        let mut p = Player::new(0..48, 24.0);
        assert_eq!(p.tick(1.0), 0, "paused");
        p.toggle();
        assert_eq!(p.tick(0.5), 12);
        p.speed = 2.0;
        assert_eq!(p.tick(0.25), 24);
        p.toggle();
        assert_eq!(p.tick(10.0), 24, "paused again");
        // Small steps add up exactly as one big one.
        let (mut a, mut b) = (Player::new(0..48, 24.0), Player::new(0..48, 24.0));
        a.toggle();
        b.toggle();
        for _ in 0..10 {
            a.tick(0.1);
        }
        assert_eq!(a.frame(), b.tick(1.0));
    }

    #[test]
    fn looping_wraps_and_a_single_pass_stops_on_the_last_frame() {
        let mut p = Player::new(10..20, 10.0);
        p.toggle();
        assert_eq!(p.tick(1.25), 12, "10 + 12.5 frames wraps to 12");
        p.speed = -1.0;
        assert_eq!(
            p.tick(0.5),
            17,
            "backwards through the start wraps to the end"
        );
        let mut q = Player::new(10..20, 10.0);
        q.looping = false;
        q.toggle();
        assert_eq!(q.tick(5.0), 19);
        assert!(!q.playing, "stopped at the end");
        q.toggle();
        assert_eq!(q.frame(), 10, "play again from the start");
        assert!(q.playing);
    }

    #[test]
    fn scrubbing_and_stepping_clamp_into_the_range() {
        let mut p = Player::new(5..9, 24.0);
        p.seek(7);
        assert_eq!(p.frame(), 7);
        p.seek(100);
        assert_eq!(p.frame(), 8);
        p.seek(0);
        assert_eq!(p.frame(), 5);
        p.toggle();
        p.step(-1);
        assert!(!p.playing, "stepping pauses");
        assert_eq!(p.frame(), 8, "looping: back from the first is the last");
        p.looping = false;
        p.step(5);
        assert_eq!(p.frame(), 8);
        p.step(-2);
        assert_eq!(p.frame(), 6);
        // Scrubbing while playing keeps playing from there.
        p.toggle();
        p.seek(5);
        assert_eq!(p.tick(1.5 / 24.0), 6);
    }

    #[test]
    fn a_one_frame_range_never_moves() {
        let mut p = Player::new(3..3, 24.0);
        assert_eq!((p.range.clone(), p.len()), (3..4, 1));
        p.toggle();
        assert_eq!(p.tick(7.3), 3);
        assert!(p.is_empty());
    }
}
