//! An environment: the radiance arriving from every direction, as an equirectangular image.
//!
//! How it works: the image is `width × height` linear RGB floats, row 0 at the zenith (+Y),
//! column 0 at −Z, longitude growing toward +X: Mitsuba's `envmap` convention, so a direction
//! `d` is at `u = atan2(d.x, −d.z)/2π`, `v = acos(d.y)/π` ([`uv_of_direction`]). The image as
//! loaded is kept; rotation (`--env-rotate`, degrees right-handed about +Y, as Mitsuba's
//! `to_world = rotate([0, 1, 0], deg)`) and scale (`--env-scale`) are baked into a second copy,
//! which is what [`Environment::radiance`], [`Environment::equirect`] and
//! [`Environment::write_exr`] see. A rotation about the up axis is a shift along the rows:
//! by a whole number of columns (a multiple of 360°/width) it is exact, otherwise each row is
//! interpolated linearly between its two nearest columns. [`Environment::radiance`] is bilinear,
//! wrapping in longitude and clamped at the poles.
//!
//! Models with Z up get the environment turned so that its +Y is their up axis
//! ([`world_from_env`]).

use crate::{builtin, rgbe, LightError};
use glam::{Mat3, Vec3};
use std::f32::consts::PI;
use std::path::Path;

/// The largest image side accepted (16384: a 16k×8k HDRI is 1.5 GiB of f32 RGB, the limit of
/// what is sensible to hold for a light).
pub const MAX_SIDE: usize = 16384;

/// The largest `--env-scale`.
pub const MAX_SCALE: f32 = 1e6;

/// An equirectangular environment (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    name: String,
    width: usize,
    height: usize,
    /// RGB as loaded or made, row 0 at the zenith.
    base: Vec<f32>,
    /// `base` rotated and scaled: what the lookups see.
    rgb: Vec<f32>,
    rotate_deg: f32,
    scale: f32,
}

/// The direction (+Y up) of equirectangular coordinates `u, v` in [0, 1] (Mitsuba's convention).
pub fn direction_of_uv(u: f32, v: f32) -> Vec3 {
    let phi = 2.0 * PI * u;
    let theta = PI * v;
    let s = theta.sin();
    Vec3::new(phi.sin() * s, theta.cos(), -phi.cos() * s)
}

/// The equirectangular coordinates of direction `d` (need not be unit): `u` in [0, 1),
/// `v` in [0, 1].
pub fn uv_of_direction(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or_zero();
    let mut u = d.x.atan2(-d.z) / (2.0 * PI);
    if u < 0.0 {
        u += 1.0;
    }
    if u >= 1.0 {
        u -= 1.0;
    }
    (u, d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// The rotation that takes environment directions (+Y up, front +Z) to the world of a model
/// whose up axis is `up_dimension` (BCC `upDimension`: 2 = Z, otherwise Y). For Z up the front
/// is −Y, as the camera's default front view (fibra-gl `camera.rs`).
pub fn world_from_env(up_dimension: u32) -> Mat3 {
    if up_dimension == 2 {
        // +Y → +Z, +Z → −Y: a quarter turn about +X.
        Mat3::from_rotation_x(0.5 * PI)
    } else {
        Mat3::IDENTITY
    }
}

impl Environment {
    /// An environment from an equirectangular RGB image (row 0 at the zenith). Values must be
    /// finite; negative ones (filtering ringing in some EXRs) are set to 0.
    pub fn from_equirect(
        name: &str,
        width: usize,
        height: usize,
        mut rgb: Vec<f32>,
    ) -> Result<Environment, LightError> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(LightError::Invalid(format!(
                "{name}: an environment image must be 1 to {MAX_SIDE} pixels on a side, got {width}×{height}"
            )));
        }
        if rgb.len() != width * height * 3 {
            return Err(LightError::Invalid(format!(
                "{name}: {} floats is not a {width}×{height} RGB image",
                rgb.len()
            )));
        }
        if let Some(i) = rgb.iter().position(|v| !v.is_finite()) {
            return Err(LightError::Invalid(format!(
                "{name}: pixel ({}, {}) is not a finite radiance",
                (i / 3) % width,
                (i / 3) / width
            )));
        }
        for v in &mut rgb {
            *v = v.max(0.0);
        }
        Ok(Environment {
            name: name.to_string(),
            width,
            height,
            base: rgb.clone(),
            rgb,
            rotate_deg: 0.0,
            scale: 1.0,
        })
    }

    /// Loads an equirectangular image: Radiance RGBE (`.hdr`, `.pic`) or OpenEXR (`.exr`, its
    /// first RGB(A) layer), by extension.
    pub fn load(path: &Path) -> Result<Environment, LightError> {
        let name = path.display().to_string();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let (w, h, rgb) = match ext.as_str() {
            "hdr" | "pic" => {
                let bytes = std::fs::read(path).map_err(|e| LightError::Read {
                    path: name.clone(),
                    message: e.to_string(),
                })?;
                rgbe::decode(&bytes).map_err(|message| LightError::Format {
                    path: name.clone(),
                    message,
                })?
            }
            "exr" => read_exr(path)?,
            _ => {
                return Err(LightError::Invalid(format!(
                    "{name}: an environment is a .hdr or .exr equirectangular image, or builtin:{}",
                    builtin::NAMES.join("|builtin:")
                )))
            }
        };
        Environment::from_equirect(&name, w, h, rgb)
    }

    /// A built-in environment made by fibra: `studio` or `overcast` (see [`builtin`]), with or
    /// without the `builtin:` prefix.
    pub fn builtin(name: &str) -> Result<Environment, LightError> {
        let short = name.strip_prefix("builtin:").unwrap_or(name);
        let (w, h, rgb) = builtin::make(short).ok_or_else(|| {
            LightError::Invalid(format!(
                "unknown built-in environment {name:?}: builtin:{}",
                builtin::NAMES.join(", builtin:")
            ))
        })?;
        Environment::from_equirect(&format!("builtin:{short}"), w, h, rgb)
    }

    /// `builtin:NAME` or a file path (the `--env` argument).
    pub fn from_spec(spec: &str) -> Result<Environment, LightError> {
        if spec.starts_with("builtin:") {
            Environment::builtin(spec)
        } else {
            Environment::load(Path::new(spec))
        }
    }

    /// This environment rotated `deg` degrees right-handed about +Y (replaces any earlier
    /// rotation; Mitsuba's `to_world = rotate([0, 1, 0], deg)`).
    pub fn with_rotation(mut self, deg: f32) -> Result<Environment, LightError> {
        if !deg.is_finite() {
            return Err(LightError::Invalid(format!(
                "--env-rotate must be a finite number of degrees, got {deg}"
            )));
        }
        self.rotate_deg = deg;
        self.bake();
        Ok(self)
    }

    /// This environment with its radiance multiplied by `scale` (replaces any earlier scale).
    pub fn with_scale(mut self, scale: f32) -> Result<Environment, LightError> {
        if !(scale.is_finite() && (0.0..=MAX_SCALE).contains(&scale)) {
            return Err(LightError::Invalid(format!(
                "--env-scale must be a finite number from 0 to {MAX_SCALE}, got {scale}"
            )));
        }
        self.scale = scale;
        self.bake();
        Ok(self)
    }

    /// Rotation and scale applied to `base` → `rgb`.
    fn bake(&mut self) {
        let (w, h) = (self.width, self.height);
        // L_rot(d) = L(R_y(−α) d); R_y(−α) adds α to the longitude: column i reads the base at
        // i + α/2π · w.
        let shift = (self.rotate_deg / 360.0).rem_euclid(1.0) as f64 * w as f64;
        let whole = shift.floor() as usize;
        let t = (shift - shift.floor()) as f32;
        for y in 0..h {
            let row = &self.base[y * w * 3..(y + 1) * w * 3];
            let out = &mut self.rgb[y * w * 3..(y + 1) * w * 3];
            for x in 0..w {
                let a = (x + whole) % w;
                let b = (a + 1) % w;
                for c in 0..3 {
                    let v = if t == 0.0 {
                        row[a * 3 + c]
                    } else {
                        row[a * 3 + c] * (1.0 - t) + row[b * 3 + c] * t
                    };
                    out[x * 3 + c] = v * self.scale;
                }
            }
        }
    }

    /// `builtin:NAME` or the path it was loaded from.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The rotation about +Y, degrees.
    pub fn rotation_deg(&self) -> f32 {
        self.rotate_deg
    }

    /// The radiance scale.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// The image as rotated and scaled: width, height, RGB floats (row 0 at the zenith).
    pub fn equirect(&self) -> (usize, usize, &[f32]) {
        (self.width, self.height, &self.rgb)
    }

    /// Pixel `(x, y)` of [`Environment::equirect`].
    pub fn pixel(&self, x: usize, y: usize) -> Vec3 {
        let i = (y * self.width + x) * 3;
        Vec3::new(self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }

    /// The direction through the centre of pixel `(x, y)`.
    pub fn pixel_direction(&self, x: usize, y: usize) -> Vec3 {
        direction_of_uv(
            (x as f32 + 0.5) / self.width as f32,
            (y as f32 + 0.5) / self.height as f32,
        )
    }

    /// The solid angle of a pixel of row `y`, steradians: exactly `2π/w · (cos θ₀ − cos θ₁)`
    /// for the row's polar band θ₀..θ₁ (the rows' solid angles sum to 4π).
    pub fn row_solid_angle(&self, y: usize) -> f32 {
        let t0 = PI * y as f32 / self.height as f32;
        let t1 = PI * (y + 1) as f32 / self.height as f32;
        2.0 * PI / self.width as f32 * (t0.cos() - t1.cos())
    }

    /// The radiance arriving from direction `dir` (need not be unit), bilinear.
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        let (u, v) = uv_of_direction(dir);
        let (w, h) = (self.width, self.height);
        let fx = u * w as f32 - 0.5;
        let fy = (v * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let x0 = fx.floor();
        let tx = fx - x0;
        let x0 = (x0 as i64).rem_euclid(w as i64) as usize;
        let x1 = (x0 + 1) % w;
        let y0 = fy.floor() as usize;
        let y1 = (y0 + 1).min(h - 1);
        let ty = fy - y0 as f32;
        let top = self.pixel(x0, y0) * (1.0 - tx) + self.pixel(x1, y0) * tx;
        let bottom = self.pixel(x0, y1) * (1.0 - tx) + self.pixel(x1, y1) * tx;
        top * (1.0 - ty) + bottom * ty
    }

    /// The irradiance on a surface of unit normal `n`, `∫ L(ω) max(n·ω, 0) dω`, summed over the
    /// pixels (a reference for the light split's tests; O(pixels)).
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for y in 0..self.height {
            let mut row = Vec3::ZERO;
            for x in 0..self.width {
                let c = n.dot(self.pixel_direction(x, y));
                if c > 0.0 {
                    row += self.pixel(x, y) * c;
                }
            }
            sum += row * self.row_solid_angle(y);
        }
        sum
    }

    /// The image as an OpenEXR file (32-bit float RGB, ZIP-compressed, lossless).
    pub fn exr_bytes(&self) -> Result<Vec<u8>, LightError> {
        use exr::prelude::{Encoding, Image, SpecificChannels, Vec2, WritableImage};
        let w = self.width;
        let rgb = &self.rgb;
        let pixels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let i = (y * w + x) * 3;
            (rgb[i], rgb[i + 1], rgb[i + 2])
        });
        let image =
            Image::from_encoded_channels((w, self.height), Encoding::SMALL_LOSSLESS, pixels);
        let mut bytes = std::io::Cursor::new(Vec::new());
        image
            .write()
            .to_buffered(&mut bytes)
            .map_err(|e| LightError::Invalid(format!("cannot encode the environment EXR: {e}")))?;
        Ok(bytes.into_inner())
    }

    /// Writes [`Environment::equirect`] (rotation and scale baked in) to `path` as OpenEXR, for
    /// Mitsuba's `envmap` emitter with no `to_world` or `scale` of its own. Written beside the
    /// target and renamed into place: never a half-written file.
    pub fn write_exr(&self, path: &Path) -> Result<(), LightError> {
        let write_err = |e: std::io::Error| LightError::Write {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        let bytes = self.exr_bytes()?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        };
        let file = path.file_name().ok_or_else(|| LightError::Write {
            path: path.display().to_string(),
            message: "not a file name".into(),
        })?;
        let tmp = dir.join(format!(
            ".{}.{}.tmp",
            file.to_string_lossy(),
            std::process::id()
        ));
        std::fs::write(&tmp, &bytes).map_err(write_err)?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            write_err(e)
        })
    }
}

/// The first RGB(A) layer of an OpenEXR file as RGB floats, top row first.
fn read_exr(path: &Path) -> Result<(usize, usize, Vec<f32>), LightError> {
    use exr::prelude::{read_first_rgba_layer_from_file, Vec2};
    let name = path.display().to_string();
    if let Err(e) = std::fs::metadata(path) {
        return Err(LightError::Read {
            path: name,
            message: e.to_string(),
        });
    }
    struct Rgb {
        w: usize,
        data: Vec<f32>,
    }
    let image = read_first_rgba_layer_from_file(
        path,
        |size: Vec2<usize>, _| {
            let (w, h) = (size.width(), size.height());
            // Refuse absurd sizes before allocating.
            let n = if w <= MAX_SIDE && h <= MAX_SIDE {
                w * h * 3
            } else {
                0
            };
            Rgb {
                w,
                data: vec![0.0; n],
            }
        },
        |img: &mut Rgb, pos: Vec2<usize>, (r, g, b, _a): (f32, f32, f32, f32)| {
            let i = (pos.y() * img.w + pos.x()) * 3;
            if i + 2 < img.data.len() {
                img.data[i] = r;
                img.data[i + 1] = g;
                img.data[i + 2] = b;
            }
        },
    )
    .map_err(|e| LightError::Format {
        path: name.clone(),
        message: e.to_string(),
    })?;
    let size = image.layer_data.size;
    let (w, h) = (size.width(), size.height());
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(LightError::Invalid(format!(
            "{name}: an environment image must be at most {MAX_SIDE} pixels on a side, got {w}×{h}"
        )));
    }
    Ok((w, h, image.layer_data.channel_data.pixels.data))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uv_and_direction_are_inverse_and_follow_mitsuba() {
        // u = 0 is −Z, u = 1/4 is +X, v = 0 the zenith.
        assert!((direction_of_uv(0.0, 0.5) - Vec3::NEG_Z).length() < 1e-6);
        assert!((direction_of_uv(0.25, 0.5) - Vec3::X).length() < 1e-6);
        assert!((direction_of_uv(0.5, 0.5) - Vec3::Z).length() < 1e-6);
        assert!((direction_of_uv(0.3, 0.0) - Vec3::Y).length() < 1e-6);
        for (u, v) in [(0.1, 0.2), (0.6, 0.7), (0.9, 0.45), (0.5, 0.99)] {
            let (u2, v2) = uv_of_direction(direction_of_uv(u, v));
            assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "{u} {v}");
        }
    }

    #[test]
    fn world_from_env_puts_the_zenith_on_the_model_up_axis() {
        assert!((world_from_env(2) * Vec3::Y - Vec3::Z).length() < 1e-6);
        assert!((world_from_env(2) * Vec3::Z + Vec3::Y).length() < 1e-6);
        assert_eq!(world_from_env(1), Mat3::IDENTITY);
    }

    #[test]
    fn the_rows_solid_angles_sum_to_the_sphere() {
        let env = Environment::from_equirect("t", 8, 5, vec![1.0; 8 * 5 * 3]).unwrap();
        let total: f32 = (0..5).map(|y| env.row_solid_angle(y) * 8.0).sum();
        assert!((total - 4.0 * PI).abs() < 1e-4, "{total}");
        // A uniform sky of radiance 1: irradiance π on any surface.
        let e = env.irradiance(Vec3::new(0.3, 0.9, 0.1).normalize());
        assert!((e.x - PI).abs() < 0.08, "{e}");
    }

    fn one_bright_column(w: usize, h: usize, col: usize) -> Environment {
        let mut rgb = vec![0.0; w * h * 3];
        for y in 0..h {
            rgb[(y * w + col) * 3] = 1.0;
        }
        Environment::from_equirect("t", w, h, rgb).unwrap()
    }

    #[test]
    fn rotation_turns_the_light_about_up_right_handed() {
        let (w, h) = (36, 18);
        // The column facing +X (u = 1/4).
        // Column 9 starts at +X (u = 1/4).
        let env = one_bright_column(w, h, 9);
        let d = env.pixel_direction(9, 7);
        assert!(env.radiance(d).x > 0.99);
        // +90° about +Y takes +X to −Z: column 9 to column 0.
        let rot = env.clone().with_rotation(90.0).unwrap();
        let turned = Mat3::from_rotation_y(0.5 * PI) * d;
        assert!((turned - rot.pixel_direction(0, 7)).length() < 1e-5);
        assert!(rot.radiance(turned).x > 0.99, "{}", rot.radiance(turned));
        assert!(rot.radiance(d).x < 1e-6);
        // Rotating by whole columns is exact; a full turn is the identity.
        assert_eq!(
            env.clone().with_rotation(360.0).unwrap().equirect().2,
            env.equirect().2
        );
        // A half column splits the column in two.
        let half = env.clone().with_rotation(5.0).unwrap();
        assert!((half.pixel(8, 3).x - 0.5).abs() < 1e-5 && (half.pixel(9, 3).x - 0.5).abs() < 1e-5);
        // Rotation replaces the previous one.
        assert_eq!(
            rot.with_rotation(0.0).unwrap().equirect().2,
            env.equirect().2
        );
    }

    #[test]
    fn scale_multiplies_and_bad_values_are_refused() {
        let env = one_bright_column(8, 4, 2);
        let s = env.clone().with_scale(2.5).unwrap();
        assert_eq!(s.pixel(2, 1).x, 2.5);
        assert!(env.clone().with_scale(-1.0).is_err());
        assert!(env.clone().with_scale(f32::NAN).is_err());
        assert!(env.clone().with_rotation(f32::INFINITY).is_err());
        assert!(Environment::from_equirect("t", 2, 2, vec![f32::NAN; 12]).is_err());
        assert!(Environment::from_equirect("t", 2, 2, vec![0.0; 11]).is_err());
        assert!(Environment::from_equirect("t", 0, 2, vec![]).is_err());
    }

    #[test]
    fn radiance_is_bilinear_and_wraps_in_longitude() {
        let (w, h) = (4, 2);
        let mut rgb = vec![0.0; w * h * 3];
        rgb[0] = 1.0; // column 0 (u in [0, 1/4)), top row
        let env = Environment::from_equirect("t", w, h, rgb).unwrap();
        // The seam between column 3 and column 0 (u = 0, −Z side) on the top row's centre line.
        let d = direction_of_uv(0.0, 0.25);
        assert!(
            (env.radiance(d).x - 0.5).abs() < 1e-5,
            "{}",
            env.radiance(d)
        );
        let d = direction_of_uv(0.125, 0.25);
        assert!((env.radiance(d).x - 1.0).abs() < 1e-5);
    }
}
