//! Environments made by fibra itself, so that environment lighting works with no download.
//!
//! How it works: each is computed at the centre of every pixel of a 512 × 256 equirectangular
//! image (0.7° a pixel), in the +Y-up environment frame (front +Z: toward the default camera).
//!
//! - `studio`: a photo studio. A warm key light, a disc of 8° angular radius (soft edge from 6°
//!   to 10°), from the upper right front, toward (0.4, 0.6, 0.7): fibra's default light
//!   direction; a cool soft fill, a cos² lobe of 40° half width, from the left, low; a dim grey
//!   background, a little brighter overhead than at the floor. The lobes are normalized on the
//!   pixel grid to their irradiance at normal incidence: key 0.85·π (a white Lambertian surface
//!   facing it is 0.85 bright, as under fibra's default light of colour 0.85), fill 0.25·π.
//! - `overcast`: the CIE standard overcast sky (Moon & Spencer 1942; CIE S 011/E:2003, sky
//!   type 1): `L(θ) = L_z (1 + 2 cos θ)/3` with θ from the zenith, `L_z = 1`, so the horizontal
//!   illuminance is `E_h = 7π L_z/9` (∫ over the hemisphere of L cos θ). Below the horizon a
//!   grey Lambertian ground of albedo 0.2 lit by that sky: `L_g = 0.2 · E_h/π = 0.2 · 7/9`.

use glam::Vec3;
use std::f32::consts::PI;

/// The built-in environments' names.
pub const NAMES: [&str; 2] = ["studio", "overcast"];

/// The built-ins' image size.
pub const WIDTH: usize = 512;
pub const HEIGHT: usize = 256;

/// The key light's direction in `studio` (toward the light; fibra's default light direction).
pub fn studio_key_direction() -> Vec3 {
    Vec3::new(0.4, 0.6, 0.7).normalize()
}

/// The fill light's direction in `studio`.
pub fn studio_fill_direction() -> Vec3 {
    Vec3::new(-0.75, 0.2, 0.55).normalize()
}

/// Irradiance at normal incidence of the studio's key and fill (see the module documentation).
pub const STUDIO_KEY_IRRADIANCE: f32 = 0.85 * PI;
pub const STUDIO_FILL_IRRADIANCE: f32 = 0.25 * PI;

/// The CIE overcast sky's zenith radiance and the ground's albedo.
pub const OVERCAST_ZENITH: f32 = 1.0;
pub const OVERCAST_GROUND_ALBEDO: f32 = 0.2;

/// The built-in `name`: width, height, RGB (row 0 at the zenith); `None` for an unknown name.
pub fn make(name: &str) -> Option<(usize, usize, Vec<f32>)> {
    let rgb = match name {
        "studio" => studio(),
        "overcast" => overcast(),
        _ => return None,
    };
    Some((WIDTH, HEIGHT, rgb))
}

fn directions() -> impl Iterator<Item = (usize, Vec3)> {
    (0..WIDTH * HEIGHT).map(|i| {
        let (x, y) = (i % WIDTH, i / WIDTH);
        let d = crate::direction_of_uv(
            (x as f32 + 0.5) / WIDTH as f32,
            (y as f32 + 0.5) / HEIGHT as f32,
        );
        (y, d)
    })
}

fn row_solid_angle(y: usize) -> f32 {
    let t0 = PI * y as f32 / HEIGHT as f32;
    let t1 = PI * (y + 1) as f32 / HEIGHT as f32;
    2.0 * PI / WIDTH as f32 * (t0.cos() - t1.cos())
}

/// A lobe `shape(cos angle to axis)` scaled so that its irradiance on a surface facing `axis`
/// is `irradiance`, summed on the pixel grid.
fn lobe(axis: Vec3, irradiance: f32, shape: impl Fn(f32) -> f32) -> Vec<f32> {
    let values: Vec<f32> = directions().map(|(_, d)| shape(d.dot(axis))).collect();
    let e: f64 = directions()
        .zip(&values)
        .map(|((y, d), &v)| (v * d.dot(axis).max(0.0) * row_solid_angle(y)) as f64)
        .sum();
    let k = irradiance / e as f32;
    values.into_iter().map(|v| v * k).collect()
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn studio() -> Vec<f32> {
    let key_color = Vec3::new(1.0, 0.96, 0.9);
    let fill_color = Vec3::new(0.85, 0.92, 1.0);
    // Key: a disc, full inside 6°, gone past 10°.
    let key = lobe(studio_key_direction(), STUDIO_KEY_IRRADIANCE, |c| {
        let angle = c.clamp(-1.0, 1.0).acos().to_degrees();
        1.0 - smoothstep(6.0, 10.0, angle)
    });
    // Fill: cos² of the angle scaled to reach 0 at 40°.
    let fill = lobe(studio_fill_direction(), STUDIO_FILL_IRRADIANCE, |c| {
        let angle = c.clamp(-1.0, 1.0).acos();
        let t = angle / 40f32.to_radians();
        if t < 1.0 {
            (0.5 * PI * t).cos().powi(2)
        } else {
            0.0
        }
    });
    let mut rgb = Vec::with_capacity(WIDTH * HEIGHT * 3);
    for ((_, d), (k, f)) in directions().zip(key.iter().zip(&fill)) {
        // Background: 0.02 at the floor to 0.05 overhead, neutral grey.
        let bg = 0.02 + 0.03 * (0.5 + 0.5 * d.y);
        let c = Vec3::splat(bg) + key_color * *k + fill_color * *f;
        rgb.extend(c.to_array());
    }
    rgb
}

/// The CIE overcast sky's radiance toward direction `d` (+Y up), ground below the horizon.
pub fn overcast_radiance(d: Vec3) -> f32 {
    if d.y >= 0.0 {
        OVERCAST_ZENITH * (1.0 + 2.0 * d.y) / 3.0
    } else {
        OVERCAST_GROUND_ALBEDO * 7.0 / 9.0 * OVERCAST_ZENITH
    }
}

fn overcast() -> Vec<f32> {
    directions()
        .flat_map(|(_, d)| [overcast_radiance(d); 3])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Environment;

    #[test]
    fn the_overcast_sky_has_the_cie_horizontal_illuminance() {
        let env = Environment::builtin("overcast").unwrap();
        let e = env.irradiance(Vec3::Y);
        let expected = 7.0 * PI / 9.0 * OVERCAST_ZENITH;
        assert!(
            (e.x - expected).abs() < 0.005 * expected,
            "{e} vs {expected}"
        );
        // (1 + 2 cos θ)/3: 1 at the zenith, 2/3 at 60° from it, 1/3 at the horizon.
        let z = env.radiance(Vec3::Y).x;
        let at60 = env.radiance(Vec3::new(3f32.sqrt() / 2.0, 0.5, 0.0)).x;
        let horizon = env.radiance(Vec3::new(1.0, 0.02, 0.0)).x;
        assert!((z - 1.0).abs() < 0.01, "{z}");
        assert!((at60 - 2.0 / 3.0).abs() < 0.01, "{at60}");
        assert!((horizon - 1.0 / 3.0).abs() < 0.02, "{horizon}");
        let g = env.radiance(-Vec3::Y).x;
        assert!((g - 0.2 * expected / PI).abs() < 1e-4, "{g}");
        // Looking up from below, the ground reflects back what it got.
        let up = env.irradiance(-Vec3::Y).x;
        assert!((up - 0.2 * expected).abs() < 0.01 * expected, "{up}");
    }

    #[test]
    fn the_studio_key_and_fill_have_their_irradiance() {
        let env = Environment::builtin("builtin:studio").unwrap();
        let key = studio_key_direction();
        let e = env.irradiance(key);
        // The key's 0.85π (the warm white's green is 0.96), the background's ~0.035π and a
        // little of the fill; nothing else.
        assert!(e.y > 0.96 * STUDIO_KEY_IRRADIANCE, "{e}");
        assert!(e.y < 0.96 * STUDIO_KEY_IRRADIANCE + 0.15 * PI, "{e}");
        // The key is the brightest direction, warm; the fill is cool.
        let k = env.radiance(key);
        let f = env.radiance(studio_fill_direction());
        assert!(k.x > 10.0 * f.x && k.x > k.z, "{k} {f}");
        assert!(f.z > f.x);
        // The background is dim.
        let back = env.radiance(-Vec3::Z);
        assert!(back.max_element() < 0.06, "{back}");
    }

    #[test]
    fn unknown_builtins_are_refused_by_name() {
        let e = Environment::builtin("builtin:sunset")
            .unwrap_err()
            .to_string();
        assert!(e.contains("sunset") && e.contains("builtin:studio"), "{e}");
    }
}
