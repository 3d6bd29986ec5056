//! The viewer's camera: orbit, pan and zoom about a target, on top of `fibra_gl::Camera::frame`.
//!
//! How it works: the state is a [`Framing`] (azimuth and elevation about the model's up axis,
//! distance, target), and the camera is always `Camera::frame` of it, so the untouched view is
//! exactly the one `fibra render` draws with the same flags, and near/far planes follow the
//! model. Zoom scales the distance; pan moves the target in the view plane by the world size
//! of a pixel at the target (2·d·tan(fov/2)/height), so the model follows the cursor. The
//! target stays within the model's bounding sphere, which keeps the model between the near
//! and far planes (`Camera::frame` puts them at distance ∓ 2 × that radius).

use fibra_gl::{Camera, Framing};
use glam::Vec3;

/// Elevation stays inside ±this many degrees (the view would flip over the pole).
pub const MAX_ELEVATION_DEG: f32 = 89.0;

/// An orbiting camera around one model's box.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    lo: Vec3,
    hi: Vec3,
    up_dimension: u8,
    /// The current view; `distance`/`target` stay `None` (fitted) until zoomed or panned.
    pub framing: Framing,
    initial: Framing,
}

impl Orbit {
    /// Start at `initial` around the box `lo..hi` of a model whose up axis is `up_dimension`.
    pub fn new(lo: Vec3, hi: Vec3, up_dimension: u8, initial: Framing) -> Orbit {
        Orbit {
            lo,
            hi,
            up_dimension,
            framing: initial,
            initial,
        }
    }

    /// The camera of the current view.
    /// The model's box and up axis.
    pub fn bounds(&self) -> (Vec3, Vec3, u8) {
        (self.lo, self.hi, self.up_dimension)
    }

    pub fn camera(&self) -> Camera {
        Camera::frame(self.lo, self.hi, self.up_dimension, &self.framing)
    }

    fn center(&self) -> Vec3 {
        (self.lo + self.hi) * 0.5
    }

    fn radius(&self) -> f32 {
        (0.5 * (self.hi - self.lo).length()).max(1e-3)
    }

    /// Fix the fitted distance and target so they can be changed.
    fn resolve(&mut self) -> Camera {
        let c = self.camera();
        self.framing.distance = Some((c.eye - c.target).length());
        self.framing.target = Some(c.target);
        c
    }

    /// Turn by `azimuth` and `elevation` degrees.
    pub fn rotate(&mut self, azimuth_deg: f32, elevation_deg: f32) {
        let f = &mut self.framing;
        f.azimuth_deg = (f.azimuth_deg + azimuth_deg).rem_euclid(360.0);
        f.elevation_deg =
            (f.elevation_deg + elevation_deg).clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG);
    }

    /// Multiply the distance by `factor` (< 1 moves closer), within 1/100..100 model radii.
    pub fn zoom(&mut self, factor: f32) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        self.resolve();
        let r = self.radius();
        let d = self.framing.distance.unwrap_or(r) * factor;
        self.framing.distance = Some(d.clamp(0.01 * r, 100.0 * r));
    }

    /// Move the view by `dx`, `dy` pixels (right, down) of a viewport `height` pixels tall.
    pub fn pan_pixels(&mut self, dx: f32, dy: f32, height: u32) {
        let c = self.resolve();
        let forward = (c.target - c.eye).normalize_or_zero();
        let right = forward.cross(c.up).normalize_or_zero();
        let up = right.cross(forward);
        let dist = (c.eye - c.target).length();
        let per_px = 2.0 * dist * (0.5 * c.fov_y_deg.to_radians()).tan() / height.max(1) as f32;
        let moved = c.target + (-dx * right + dy * up) * per_px;
        let off = moved - self.center();
        let r = self.radius();
        let clamped = if off.length() > r {
            self.center() + off.normalize() * r
        } else {
            moved
        };
        self.framing.target = Some(clamped);
    }

    /// Fit the whole model in view, keeping the direction of view.
    pub fn frame_model(&mut self) {
        self.framing.distance = None;
        self.framing.target = None;
        self.framing.zoom = 1.0;
    }

    /// Back to the starting view (at the current aspect ratio).
    pub fn reset(&mut self) {
        self.framing = Framing {
            aspect: self.framing.aspect,
            ..self.initial
        };
    }

    /// Follow the image's width / height (the fitted distance depends on it).
    pub fn set_aspect(&mut self, aspect: f32) {
        if aspect.is_finite() && aspect > 0.0 {
            self.framing.aspect = aspect;
        }
    }

    /// A new model's box: keep the angles, fit the new model.
    pub fn set_bounds(&mut self, lo: Vec3, hi: Vec3, up_dimension: u8) {
        let same = (lo, hi, up_dimension) == (self.lo, self.hi, self.up_dimension);
        (self.lo, self.hi, self.up_dimension) = (lo, hi, up_dimension);
        if !same {
            self.frame_model();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit() -> Orbit {
        let f = Framing {
            azimuth_deg: 20.0,
            elevation_deg: 10.0,
            zoom: 0.8,
            ..Default::default()
        };
        Orbit::new(Vec3::new(-2.0, -1.0, -0.5), Vec3::new(2.0, 1.0, 0.5), 1, f)
    }

    fn project(c: &Camera, p: Vec3, aspect: f32) -> Vec3 {
        (c.projection(aspect) * c.view()).project_point3(p)
    }

    #[test]
    fn untouched_view_is_the_headless_camera() {
        let o = orbit();
        let f = o.framing;
        assert_eq!(o.camera(), Camera::frame(o.lo, o.hi, 1, &f));
    }

    #[test]
    fn zoom_scales_the_distance_and_keeps_the_target() {
        let mut o = orbit();
        let before = o.camera();
        o.zoom(0.5);
        let after = o.camera();
        let d0 = (before.eye - before.target).length();
        let d1 = (after.eye - after.target).length();
        assert!((d1 / d0 - 0.5).abs() < 1e-4, "{d1} / {d0}");
        assert!((after.target - before.target).length() < 1e-5);
        o.zoom(1e-9);
        assert!((o.camera().eye - o.camera().target).length() >= 0.01 * o.radius() * 0.999);
    }

    #[test]
    fn pan_moves_the_target_with_the_cursor() {
        let mut o = orbit();
        let c0 = o.camera();
        let p0 = project(&c0, c0.target, 1.0);
        o.pan_pixels(40.0, 0.0, 400);
        let c1 = o.camera();
        // The old target now sits 40 px (0.2 of the half-height 200 px) right of the center.
        let p1 = project(&c1, c0.target, 1.0);
        assert!((p1.x - p0.x - 0.2).abs() < 1e-3, "{p0} {p1}");
        assert!((p1.y - p0.y).abs() < 1e-3, "{p0} {p1}");
        // Panning far stops at the bounding sphere.
        o.pan_pixels(1e6, -1e6, 400);
        let t = o.camera().target;
        assert!((t - o.center()).length() <= o.radius() * 1.0001);
    }

    #[test]
    fn rotation_wraps_azimuth_and_clamps_elevation() {
        let mut o = orbit();
        o.rotate(350.0, 200.0);
        assert!((o.framing.azimuth_deg - 10.0).abs() < 1e-3);
        assert_eq!(o.framing.elevation_deg, MAX_ELEVATION_DEG);
        let c = o.camera();
        assert!(c.eye.is_finite() && c.up.is_finite());
    }

    #[test]
    fn frame_and_reset_restore_the_fit() {
        let mut o = orbit();
        o.zoom(3.0);
        o.pan_pixels(10.0, 10.0, 100);
        o.rotate(15.0, 0.0);
        o.frame_model();
        let fitted = o.camera();
        assert!((fitted.target - o.center()).length() < 1e-6);
        assert_eq!(o.framing.azimuth_deg, 35.0);
        // Every corner of the box is on screen.
        for i in 0..8 {
            let p = Vec3::new(
                if i & 1 == 0 { o.lo.x } else { o.hi.x },
                if i & 2 == 0 { o.lo.y } else { o.hi.y },
                if i & 4 == 0 { o.lo.z } else { o.hi.z },
            );
            let q = project(&fitted, p, o.framing.aspect);
            assert!(q.x.abs() <= 1.0 && q.y.abs() <= 1.0, "{p} at {q}");
        }
        o.set_aspect(2.0);
        o.reset();
        assert_eq!(o.framing.aspect, 2.0);
        o.set_aspect(orbit().framing.aspect);
        assert_eq!(o, orbit());
    }
}
