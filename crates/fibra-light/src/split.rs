//! An environment split into N directional lights and a low-frequency spherical-harmonics
//! remainder: the lights get shadow maps and specular highlights, the remainder is the soft
//! light from everywhere else.
//!
//! How it works:
//! 1. **Floor and peaks.** τ is the luminance (Rec. 709 weights) that half the sphere, by solid
//!    angle, stays under: the solid-angle median. Every pixel is split into a floor
//!    `L·min(1, τ/Y)` (the light present in every direction: the dimmer half of the sphere
//!    whole, the brighter half clipped to τ, colour kept) and the peaks above it. A uniform
//!    environment is all floor (nothing to cast shadows); a studio's lamps or a sun are all peak;
//!    an overcast sky's dome above its ground is mostly peak, so its lights cast the sky's soft
//!    shadows.
//! 2. **Lights: median cut of the peaks** (Debevec, "A Median Cut Algorithm for Light Probe
//!    Sampling", SIGGRAPH 2005 poster / Graphics Gems-style note): regions are rectangles of
//!    the latitude-longitude image; a region is cut across its longer side, measured in angle
//!    (its width shrunk by the sine of its middle polar angle), at the line that halves its
//!    energy (peak luminance × solid angle, from a summed-area table). For N a power of two
//!    Debevec cuts every region each round; fibra cuts the region holding the most energy next
//!    (ties: the first), which is the same for balanced splits and gives any N in 1..=16. Each
//!    region becomes one light at the energy centroid of its pixels' directions, carrying its
//!    peaks' irradiance at normal incidence `E_i = Σ L_peak ΔΩ` (RGB). Regions with no energy
//!    give no light.
//! 3. **Remainder: order-2 spherical harmonics of the floor** (9 coefficients; Ramamoorthi &
//!    Hanrahan, "An Efficient Representation for Irradiance Environment Maps", SIGGRAPH 2001:
//!    the irradiance of any lighting is within about 3% of its projection onto l ≤ 2, because
//!    the clamped cosine's higher bands are small). Irradiance
//!    `E(n) = Σ_lm Â_l L_lm Y_lm(n)` with `Â_0 = π`, `Â_1 = 2π/3`, `Â_2 = π/4` (their Eq. 8
//!    and 12); [`Sh9::irradiance`] holds the Â_l already multiplied in.
//!
//! Energy: the lights and the floor sum to the environment exactly
//! (`Σ E_i + ∫ L_floor dω = ∫ L dω`, tested). Directions are given in the world of the model
//! (`world_from_env`), so no SH rotation is needed afterwards.

use crate::Environment;
use glam::{Mat3, Vec3};
use std::f32::consts::PI;

/// The most lights a split gives (the renderer's shadow-map array holds this many).
pub const MAX_LIGHTS: usize = 16;

/// A directional light: toward the light (unit, world) and its irradiance at normal incidence
/// (RGB, W m⁻² in the environment's units × sr).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    pub direction: Vec3,
    pub irradiance: Vec3,
}

/// Order-2 real spherical harmonics, 9 RGB coefficients, already convolved with the clamped
/// cosine: [`Sh9::irradiance`] is the irradiance on a surface of normal `n`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sh9 {
    pub coefficients: [Vec3; 9],
}

/// The 9 real SH basis functions at unit `d` (Ramamoorthi & Hanrahan 2001, Eq. 3 constants).
/// The GLSL twin is `sh9_basis` in `shaders/render/environment.glsl`.
pub fn sh9_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// The clamped cosine's convolution weights Â_l per coefficient (l = 0, 1, 1, 1, 2, …).
const A_HAT: [f32; 9] = [
    PI,
    2.0 * PI / 3.0,
    2.0 * PI / 3.0,
    2.0 * PI / 3.0,
    PI / 4.0,
    PI / 4.0,
    PI / 4.0,
    PI / 4.0,
    PI / 4.0,
];

impl Sh9 {
    /// Irradiance on a surface of unit normal `n`.
    pub fn irradiance(&self, n: Vec3) -> Vec3 {
        let b = sh9_basis(n);
        let mut e = Vec3::ZERO;
        for (c, y) in self.coefficients.iter().zip(b) {
            e += *c * y;
        }
        e
    }
}

/// An environment as lights and a remainder.
#[derive(Clone, Debug, PartialEq)]
pub struct LightSplit {
    /// At most the number asked for; fewer when the peaks run out of energy.
    pub lights: Vec<DirectionalLight>,
    pub remainder: Sh9,
    /// τ, the luminance of the floor.
    pub floor_luminance: f32,
}

/// Rec. 709 luminance.
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Split `env` into `n` (clamped to 1..=16) lights and an SH remainder, directions turned by
/// `world_from_env` (see the module documentation). Deterministic.
#[allow(clippy::needless_range_loop)] // pixel loops index several arrays by (x, y)
pub fn split(env: &Environment, n: usize, world_from_env: Mat3) -> LightSplit {
    let n = n.clamp(1, MAX_LIGHTS);
    let (w, h, _) = env.equirect();
    let solid: Vec<f32> = (0..h).map(|y| env.row_solid_angle(y)).collect();
    // 1. τ: the solid-angle median of luminance.
    let lum: Vec<f32> = (0..w * h)
        .map(|i| luminance(env.pixel(i % w, i / w)))
        .collect();
    let mut order: Vec<usize> = (0..w * h).collect();
    order.sort_by(|&a, &b| lum[a].total_cmp(&lum[b]).then(a.cmp(&b)));
    let mut acc = 0.0f64;
    let mut tau = 0.0;
    for &i in &order {
        acc += solid[i / w] as f64;
        tau = lum[i];
        if acc >= 2.0 * PI as f64 {
            break;
        }
    }
    let floor_of = |c: Vec3, y: f32| if y > tau { c * (tau / y) } else { c };
    // Peaks' energy per pixel and the summed-area table over it.
    let mut peak = vec![Vec3::ZERO; w * h];
    let mut energy = vec![0.0f64; w * h];
    let mut remainder = Sh9::default();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let c = env.pixel(x, y);
            let f = floor_of(c, lum[i]);
            peak[i] = c - f;
            energy[i] = (luminance(peak[i]) * solid[y]) as f64;
            let d = world_from_env * env.pixel_direction(x, y);
            for (k, b) in sh9_basis(d).iter().enumerate() {
                remainder.coefficients[k] += f * (b * solid[y] * A_HAT[k]);
            }
        }
    }
    let sat = Sat::new(&energy, w, h);
    // 2. Median cut, most energetic region first.
    let mut regions = vec![Region {
        x0: 0,
        x1: w,
        y0: 0,
        y1: h,
    }];
    while regions.len() < n {
        let best = regions
            .iter()
            .enumerate()
            .filter(|(_, r)| r.pixels() > 1)
            .map(|(i, r)| (i, sat.sum(r)))
            .filter(|(_, e)| *e > 0.0)
            .fold(None::<(usize, f64)>, |a, b| match a {
                Some(a) if a.1 >= b.1 => Some(a),
                _ => Some(b),
            });
        let Some((i, _)) = best else { break };
        let (a, b) = cut(&regions[i], &sat, w, h);
        regions[i] = a;
        regions.push(b);
    }
    let mut lights = Vec::new();
    for r in &regions {
        let mut centroid = Vec3::ZERO;
        let mut irradiance = Vec3::ZERO;
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let i = y * w + x;
                if energy[i] > 0.0 {
                    centroid += env.pixel_direction(x, y) * energy[i] as f32;
                    irradiance += peak[i] * solid[y];
                }
            }
        }
        if luminance(irradiance) <= 0.0 {
            continue;
        }
        let direction = (world_from_env * centroid).normalize_or(world_from_env * Vec3::Y);
        lights.push(DirectionalLight {
            direction,
            irradiance,
        });
    }
    LightSplit {
        lights,
        remainder,
        floor_luminance: tau,
    }
}

#[derive(Clone, Copy, Debug)]
struct Region {
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
}

impl Region {
    fn pixels(&self) -> usize {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }
}

/// Summed-area table: `s[(y)(w+1) + x]` = Σ over rows < y, columns < x.
struct Sat {
    s: Vec<f64>,
    w: usize,
}

impl Sat {
    fn new(v: &[f64], w: usize, h: usize) -> Sat {
        let mut s = vec![0.0; (w + 1) * (h + 1)];
        for y in 0..h {
            let mut row = 0.0;
            for x in 0..w {
                row += v[y * w + x];
                s[(y + 1) * (w + 1) + x + 1] = s[y * (w + 1) + x + 1] + row;
            }
        }
        Sat { s, w }
    }

    fn rect(&self, x0: usize, x1: usize, y0: usize, y1: usize) -> f64 {
        let at = |x: usize, y: usize| self.s[y * (self.w + 1) + x];
        at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0)
    }

    fn sum(&self, r: &Region) -> f64 {
        self.rect(r.x0, r.x1, r.y0, r.y1)
    }
}

/// Debevec's cut: across the longer side in angle, where the energy halves.
fn cut(r: &Region, sat: &Sat, w: usize, h: usize) -> (Region, Region) {
    let theta_mid = PI * (r.y0 + r.y1) as f32 / (2.0 * h as f32);
    let width_angle = 2.0 * PI * (r.x1 - r.x0) as f32 / w as f32 * theta_mid.sin();
    let height_angle = PI * (r.y1 - r.y0) as f32 / h as f32;
    let total = sat.sum(r);
    let along_x = (width_angle >= height_angle && r.x1 - r.x0 > 1) || r.y1 - r.y0 == 1;
    if along_x {
        // The first column c where the energy left of c reaches half; at least one column
        // each side.
        let mut c = r.x0 + 1;
        while c < r.x1 - 1 && sat.rect(r.x0, c, r.y0, r.y1) < 0.5 * total {
            c += 1;
        }
        (Region { x1: c, ..*r }, Region { x0: c, ..*r })
    } else {
        let mut c = r.y0 + 1;
        while c < r.y1 - 1 && sat.rect(r.x0, r.x1, r.y0, c) < 0.5 * total {
            c += 1;
        }
        (Region { y1: c, ..*r }, Region { y0: c, ..*r })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin;

    fn total(env: &Environment) -> Vec3 {
        let (w, h, _) = env.equirect();
        let mut s = Vec3::ZERO;
        for y in 0..h {
            for x in 0..w {
                s += env.pixel(x, y) * env.row_solid_angle(y);
            }
        }
        s
    }

    #[test]
    fn lights_and_floor_hold_the_environment_s_energy() {
        for name in builtin::NAMES {
            let env = Environment::builtin(name).unwrap();
            for n in [1, 4, 16] {
                let s = split(&env, n, Mat3::IDENTITY);
                assert!(s.lights.len() <= n);
                let lights: Vec3 = s.lights.iter().map(|l| l.irradiance).sum();
                // ∫ L_floor dω = 4π · the l = 0 coefficient · Y_00 / Â_0.
                let floor = s.remainder.coefficients[0] * (4.0 * PI * 0.282_095 / PI);
                let all = total(&env);
                let err = (lights + floor - all).abs().max_element() / all.max_element();
                assert!(err < 1e-3, "{name} {n}: {} vs {all}", lights + floor);
            }
        }
    }

    #[test]
    fn a_uniform_environment_is_all_remainder() {
        let env = Environment::from_equirect("u", 64, 32, vec![0.5; 64 * 32 * 3]).unwrap();
        let s = split(&env, 8, Mat3::IDENTITY);
        assert!(s.lights.is_empty(), "{:?}", s.lights);
        for n in [
            Vec3::X,
            Vec3::Y,
            -Vec3::Z,
            Vec3::new(0.3, -0.8, 0.5).normalize(),
        ] {
            let e = s.remainder.irradiance(n);
            assert!((e.x - 0.5 * PI).abs() < 0.005, "{n}: {e}");
        }
    }

    #[test]
    fn the_studio_key_is_the_brightest_light() {
        let env = Environment::builtin("studio").unwrap();
        let key = builtin::studio_key_direction();
        for n in [4, 8, 16] {
            let s = split(&env, n, Mat3::IDENTITY);
            // The key's energy lands on lights within 10° of it.
            let near: Vec3 = s
                .lights
                .iter()
                .filter(|l| l.direction.dot(key) > 10f32.to_radians().cos())
                .map(|l| l.irradiance)
                .sum();
            assert!(
                (near.y - 0.96 * builtin::STUDIO_KEY_IRRADIANCE).abs() < 0.1 * 2.67,
                "{n}: {near}"
            );
        }
    }

    /// The split's irradiance (lights' clamped cosines + the SH remainder) against the
    /// environment's own, on normals over the sphere. The tolerance is what a delta light can
    /// do for a region it stands for: exact for the compact studio lamps, a few percent where one
    /// light stands for a wide patch of sky.
    #[test]
    fn the_split_s_irradiance_matches_the_environment_s() {
        for (name, n, tol) in [
            ("studio", 8, 0.05),
            ("overcast", 16, 0.04),
            ("overcast", 4, 0.1),
        ] {
            let env = Environment::builtin(name).unwrap();
            let s = split(&env, n, Mat3::IDENTITY);
            let mut worst = 0.0f32;
            for k in 0..26 {
                let normal =
                    crate::direction_of_uv((k as f32 * 0.382) % 1.0, (k as f32 + 0.5) / 26.0);
                let truth = env.irradiance(normal);
                let mut e = s.remainder.irradiance(normal);
                for l in &s.lights {
                    e += l.irradiance * l.direction.dot(normal).max(0.0);
                }
                let scale = env
                    .irradiance(Vec3::Y)
                    .max_element()
                    .max(truth.max_element());
                worst = worst.max((e - truth).abs().max_element() / scale);
            }
            assert!(worst < tol, "{name} {n}: worst {worst}");
        }
    }

    #[test]
    fn the_world_turn_turns_the_lights_and_the_remainder() {
        let env = Environment::builtin("overcast").unwrap();
        let m = crate::world_from_env(2);
        let s = split(&env, 4, m);
        let y = split(&env, 4, Mat3::IDENTITY);
        for (a, b) in s.lights.iter().zip(&y.lights) {
            assert!((a.direction - m * b.direction).length() < 1e-5);
        }
        // The sky is now over +Z.
        assert!(s.remainder.irradiance(Vec3::Z).x > s.remainder.irradiance(-Vec3::Z).x);
        assert_eq!(split(&env, 4, m), s, "deterministic");
    }
}
