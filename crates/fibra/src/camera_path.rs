//! Cameras that move over a sequence: a turntable, a dolly into a close-up, or keyframes from
//! a file.
//!
//! How it works:
//! - `--turntable N`: frame `i` is the still camera (`--azimuth`, `--elevation`, `--zoom`, ...)
//!   with its azimuth turned by `360° · i / N` about the model's up axis, so frame 0 is the
//!   still and frame N/2 the still seen from behind; the model stays framed as at azimuth 0.
//! - `--dolly N`: the still camera's distance shrinks from the framed view to `--dolly-to` of
//!   it, geometrically (equal ratios per frame, so the picture's scale changes evenly) with a
//!   smoothstep ease at both ends.
//! - `--camera-path FILE`: keyframes (time, eye, target, up, field of view; the format is in
//!   docs/camera-path.md). Eye and target follow a Catmull-Rom spline whose knots are the key
//!   times, evaluated with the Barry-Goldman pyramid (P. J. Barry, R. N. Goldman, "A recursive
//!   evaluation algorithm for a class of Catmull-Rom splines", SIGGRAPH 1988, eq. 2 and fig. 3):
//!   it passes through every key exactly and has a continuous tangent. The ends get a phantom
//!   key mirrored through the end key (`P₋₁ = 2P₀ − P₁`, same time step). Up is the normalized
//!   linear blend of the two keys around `t`, the field of view is blended linearly. Frame `i`
//!   is at time `t₀ + i / fps`, up to the last key.
//!
//! Near and far planes follow `Camera::frame`'s rule at every frame (the model's bounding
//! sphere around the eye distance), so a path key equal to a still camera renders the same.

use anyhow::{bail, Context, Result};
use fibra_gl::{Camera, Framing};
use glam::Vec3;
use std::path::Path;

/// One keyframe of a camera path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub time: f32,
    pub eye: Vec3,
    pub target: Vec3,
    /// `None`: the model's up axis.
    pub up: Option<Vec3>,
    /// `None`: `--fov`.
    pub fov: Option<f32>,
}

/// How the camera moves.
#[derive(Clone, Debug, PartialEq)]
pub enum CameraMotion {
    Fixed,
    Turntable(u64),
    Dolly { frames: u64, to: f32 },
    Path(Vec<Key>),
}

/// What every frame's camera starts from: the still framing and the model's box.
pub struct Base {
    pub framing: Framing,
    pub lo: Vec3,
    pub hi: Vec3,
    pub up_dimension: u8,
}

impl CameraMotion {
    /// The frames this motion takes (`None`: any number, the camera does not move).
    pub fn frames(&self, fps: f32) -> Option<u64> {
        match self {
            CameraMotion::Fixed => None,
            CameraMotion::Turntable(n) => Some(*n),
            CameraMotion::Dolly { frames, .. } => Some(*frames),
            CameraMotion::Path(keys) => {
                let span = keys.last().map_or(0.0, |k| k.time) - keys[0].time;
                Some((span as f64 * fps as f64 + 1e-6).floor() as u64 + 1)
            }
        }
    }

    /// The camera of frame `i` of `n`.
    pub fn camera(&self, i: u64, n: u64, fps: f32, base: &Base) -> Camera {
        let still = |f: &Framing| Camera::frame(base.lo, base.hi, base.up_dimension, f);
        match self {
            CameraMotion::Fixed => still(&base.framing),
            CameraMotion::Turntable(frames) => {
                // The framing distance of azimuth 0, kept all the way round.
                let d = base.framing.distance.unwrap_or_else(|| {
                    let c = still(&base.framing);
                    (c.eye - c.target).length()
                });
                let f = Framing {
                    azimuth_deg: base.framing.azimuth_deg
                        + (360.0 * i as f64 / (*frames).max(1) as f64) as f32,
                    distance: Some(d),
                    ..base.framing
                };
                still(&f)
            }
            CameraMotion::Dolly { to, .. } => {
                let s = if n > 1 {
                    i as f32 / (n - 1) as f32
                } else {
                    0.0
                };
                let ease = s * s * (3.0 - 2.0 * s);
                let f = Framing {
                    zoom: base.framing.zoom * to.powf(ease),
                    distance: base.framing.distance.map(|d| d * to.powf(ease)),
                    ..base.framing
                };
                still(&f)
            }
            CameraMotion::Path(keys) => {
                let t = keys[0].time + (i as f64 / fps as f64) as f32;
                let k = evaluate(keys, t);
                let up = k.up.unwrap_or(match base.up_dimension {
                    0 => Vec3::X,
                    2 => Vec3::Z,
                    _ => Vec3::Y,
                });
                let radius = (0.5 * (base.hi - base.lo).length()).max(1e-3);
                let dist = (k.eye - k.target).length();
                Camera {
                    eye: k.eye,
                    target: k.target,
                    up,
                    fov_y_deg: k.fov.unwrap_or(base.framing.fov_y_deg),
                    near: (dist - 2.0 * radius).max(dist * 1e-3),
                    far: dist + 2.0 * radius,
                }
            }
        }
    }
}

/// The camera options of a sequence.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct CameraArgs {
    /// Orbit the model about its up axis in N frames (frame 0 is the still camera).
    #[arg(long, value_name = "N", conflicts_with_all = ["dolly", "camera_path"])]
    pub turntable: Option<u64>,
    /// Move from the framed full view into a close-up in N frames.
    #[arg(long, value_name = "N", conflicts_with = "camera_path")]
    pub dolly: Option<u64>,
    /// The close-up of --dolly: this fraction of the framed distance.
    #[arg(long, default_value_t = 0.1, requires = "dolly")]
    pub dolly_to: f32,
    /// Camera keyframes: `time eye target [up] [fov]` per line (docs/camera-path.md).
    #[arg(long, value_name = "FILE")]
    pub camera_path: Option<std::path::PathBuf>,
}

impl CameraArgs {
    pub fn motion(&self) -> Result<CameraMotion> {
        if let Some(n) = self.turntable {
            if !(2..=100_000).contains(&n) {
                bail!("--turntable takes 2..=100000 frames, got {n}");
            }
            return Ok(CameraMotion::Turntable(n));
        }
        if let Some(n) = self.dolly {
            if !(2..=100_000).contains(&n) {
                bail!("--dolly takes 2..=100000 frames, got {n}");
            }
            if !(self.dolly_to.is_finite() && self.dolly_to > 0.0 && self.dolly_to < 1.0) {
                bail!("--dolly-to must be in (0, 1), got {}", self.dolly_to);
            }
            return Ok(CameraMotion::Dolly {
                frames: n,
                to: self.dolly_to,
            });
        }
        if let Some(p) = &self.camera_path {
            return Ok(CameraMotion::Path(read_path(p)?));
        }
        Ok(CameraMotion::Fixed)
    }
}

/// Read a camera path file (see docs/camera-path.md).
pub fn read_path(path: &Path) -> Result<Vec<Key>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the camera path {}", path.display()))?;
    parse_path(&text).map_err(|e| anyhow::anyhow!("{e}: {}", path.display()))
}

pub fn parse_path(text: &str) -> Result<Vec<Key>> {
    let mut keys: Vec<Key> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let v: Vec<f32> = line
            .split_whitespace()
            .map(|t| t.parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow::anyhow!("line {}: not a number in {line:?}", n + 1))?;
        if !matches!(v.len(), 7 | 8 | 10 | 11) || v.iter().any(|x| !x.is_finite()) {
            bail!(
                "line {}: expected `time eye_x eye_y eye_z target_x target_y target_z [up_x up_y up_z] [fov]`, got {} numbers",
                n + 1,
                v.len()
            );
        }
        let v3 = |i: usize| Vec3::new(v[i], v[i + 1], v[i + 2]);
        let up = (v.len() >= 10).then(|| v3(7));
        let fov = match v.len() {
            8 => Some(v[7]),
            11 => Some(v[10]),
            _ => None,
        };
        let key = Key {
            time: v[0],
            eye: v3(1),
            target: v3(4),
            up,
            fov,
        };
        if (key.eye - key.target).length() < 1e-6 {
            bail!("line {}: the eye is at the target", n + 1);
        }
        if up.is_some_and(|u| u.cross(key.target - key.eye).length() < 1e-6 * u.length()) {
            bail!("line {}: up is zero or along the view direction", n + 1);
        }
        if fov.is_some_and(|f| !(f > 1.0 && f < 170.0)) {
            bail!("line {}: the field of view must be 1..170 degrees", n + 1);
        }
        if let Some(prev) = keys.last() {
            if key.time <= prev.time {
                bail!("line {}: key times must increase", n + 1);
            }
        }
        keys.push(key);
    }
    if keys.len() < 2 {
        bail!("a camera path needs at least two keys, got {}", keys.len());
    }
    Ok(keys)
}

/// Barry-Goldman evaluation of the Catmull-Rom segment `p1..p2` with knots `t0..t3` at `t`.
fn catmull_rom(p: [Vec3; 4], k: [f32; 4], t: f32) -> Vec3 {
    let lerp = |a: Vec3, b: Vec3, ta: f32, tb: f32| {
        if (tb - ta).abs() < 1e-12 {
            a
        } else {
            a * ((tb - t) / (tb - ta)) + b * ((t - ta) / (tb - ta))
        }
    };
    let a1 = lerp(p[0], p[1], k[0], k[1]);
    let a2 = lerp(p[1], p[2], k[1], k[2]);
    let a3 = lerp(p[2], p[3], k[2], k[3]);
    let b1 = lerp(a1, a2, k[0], k[2]);
    let b2 = lerp(a2, a3, k[1], k[3]);
    lerp(b1, b2, k[1], k[2])
}

/// The camera of a path at time `t` (clamped to the keys' span).
pub fn evaluate(keys: &[Key], t: f32) -> Key {
    let n = keys.len();
    let t = t.clamp(keys[0].time, keys[n - 1].time);
    // The segment keys[j]..keys[j+1] holding t; exactly at a key, that key is returned.
    if let Some(k) = keys.iter().find(|k| k.time == t) {
        return *k;
    }
    let j = (0..n - 1).find(|&j| t < keys[j + 1].time).unwrap_or(n - 2);
    // Neighbours, with mirrored phantoms at the ends.
    let at = |i: isize| -> (Vec3, Vec3, f32) {
        if i < 0 {
            let (a, b) = (keys[0], keys[1]);
            (
                2.0 * a.eye - b.eye,
                2.0 * a.target - b.target,
                2.0 * a.time - b.time,
            )
        } else if i as usize >= n {
            let (a, b) = (keys[n - 1], keys[n - 2]);
            (
                2.0 * a.eye - b.eye,
                2.0 * a.target - b.target,
                2.0 * a.time - b.time,
            )
        } else {
            let k = keys[i as usize];
            (k.eye, k.target, k.time)
        }
    };
    let ji = j as isize;
    let q = [at(ji - 1), at(ji), at(ji + 1), at(ji + 2)];
    let knots = [q[0].2, q[1].2, q[2].2, q[3].2];
    let eye = catmull_rom([q[0].0, q[1].0, q[2].0, q[3].0], knots, t);
    let target = catmull_rom([q[0].1, q[1].1, q[2].1, q[3].1], knots, t);
    let (a, b) = (keys[j], keys[j + 1]);
    let s = (t - a.time) / (b.time - a.time);
    let up = match (a.up, b.up) {
        (Some(u), Some(v)) => Some((u.normalize() * (1.0 - s) + v.normalize() * s).normalize()),
        (u, v) => u.or(v),
    };
    let fov = match (a.fov, b.fov) {
        (Some(f), Some(g)) => Some(f * (1.0 - s) + g * s),
        (f, g) => f.or(g),
    };
    Key {
        time: t,
        eye,
        target,
        up,
        fov,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn keys() -> Vec<Key> {
        parse_path(
            "# t eye target up fov\n\
             0.0  0 0 5   0 0 0   0 1 0  30\n\
             0.7  4 1 3   0 0.2 0  0 1 0  25\n\
             1.5  5 0 -1  0 0 0   0 1 0  20\n\
             2.0  0 2 -5  0.1 0 0 0 1 0  30\n",
        )
        .unwrap()
    }

    #[test]
    fn the_spline_hits_every_key_exactly() {
        let ks = keys();
        for k in &ks {
            let e = evaluate(&ks, k.time);
            assert_eq!(e.eye, k.eye);
            assert_eq!(e.target, k.target);
            assert_eq!(e.fov, k.fov);
        }
        // Also through the interpolation formula (just off the key, within float rounding).
        for k in &ks[1..ks.len() - 1] {
            let e = evaluate(&ks, k.time - 1e-4);
            assert!(
                (e.eye - k.eye).length() < 2e-3,
                "{:?} vs {:?}",
                e.eye,
                k.eye
            );
        }
    }

    #[test]
    fn the_spline_is_smooth_across_keys() {
        let ks = keys();
        let h = 1e-3;
        for k in &ks[1..ks.len() - 1] {
            let t = k.time;
            let left = (evaluate(&ks, t).eye - evaluate(&ks, t - h).eye) / h;
            let right = (evaluate(&ks, t + h).eye - evaluate(&ks, t).eye) / h;
            assert!(
                (left - right).length() < 0.05 * left.length().max(1.0),
                "tangent jumps at {t}: {left:?} vs {right:?}"
            );
        }
        // Not a straight line: the middle of the first segment leaves the chord.
        let m = evaluate(&ks, 0.35).eye;
        let chord = (ks[0].eye + ks[1].eye) * 0.5;
        assert!((m - chord).length() > 1e-2);
    }

    #[test]
    fn bad_paths_are_refused() {
        assert!(parse_path("0 0 0 5 0 0 0\n").is_err());
        assert!(parse_path("0 0 0 5 0 0 0\n0 1 0 5 0 0 0\n").is_err());
        assert!(parse_path("0 0 0 5 0 0 0\n1 0 0 5 0 0 x\n").is_err());
        assert!(parse_path("0 0 0 5 0 0 0\n1 0 0 0 0 0 0\n").is_err());
        assert!(parse_path("0 0 0 5 0 0 0 200\n1 0 0 4 0 0 0 30\n").is_err());
        assert_eq!(
            parse_path("0 0 0 5 0 0 0\n1 0 0 4 0 0 0\n").unwrap().len(),
            2
        );
    }

    #[test]
    fn path_frames_span_the_keys() {
        let m = CameraMotion::Path(keys());
        assert_eq!(m.frames(10.0), Some(21));
        assert_eq!(CameraMotion::Turntable(12).frames(24.0), Some(12));
    }
}
