//! Tone curves: linear scene radiance to display-linear values in 0..1, before sRGB encoding.
//!
//! How it works: [`Tonemap::apply`] maps one linear RGB value (after exposure) to the display's
//! linear RGB, which the caller then sRGB-encodes (IEC 61966-2-1) into the PNG.
//! - [`Tonemap::None`] clamps to 0..1: what the sRGB render target does today.
//! - [`Tonemap::Aces`] is Krzysztof Narkowicz's fit of the ACES RRT+ODT curve ("ACES Filmic Tone
//!   Mapping Curve", 2016 blog post, fitted 2015), per channel:
//!   `f(x) = x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14)`, clamped to 0..1. Applied as
//!   published, without the 0.6 pre-exposure some engines add.
//! - [`Tonemap::Agx`] is Troy Sobotka's AgX in Benjamin Wrensch's analytic approximation
//!   ("Minimal AgX Implementation", iolite engine blog, 2023): the inset matrix, log2 encoding
//!   of −12.47393..4.026069 stops (linear 0.18 lands exactly at 10/16.5), the 6th-order
//!   polynomial fit of AgX's default-contrast sigmoid, the outset (the inset's inverse), and
//!   the 2.2 power that takes the sigmoid's display-encoded output back to display-linear.
//!
//! Exposure is `2^EV` times the linear value ([`exposure_scale`]).

use glam::{Mat3, Vec3};

/// A tone curve for PNG output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tonemap {
    /// AgX (Sobotka; Wrensch's analytic approximation).
    Agx,
    /// The ACES filmic curve (Narkowicz's fit).
    Aces,
    /// Clamp to 0..1: the renderer's plain sRGB output.
    #[default]
    None,
}

/// The linear factor of an exposure of `ev` stops: `2^ev`.
pub fn exposure_scale(ev: f32) -> f32 {
    ev.exp2()
}

/// Narkowicz's ACES fit of one channel (see the module text), clamped to 0..1. Negative input
/// is black (the rational function alone turns −1 into 1.25).
pub fn aces(x: f32) -> f32 {
    let x = x.max(0.0);
    let (a, b, c, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
    ((x * (a * x + b)) / (x * (c * x + d) + e)).clamp(0.0, 1.0)
}

/// AgX's log2 range, stops (Wrensch 2023).
const AGX_MIN_EV: f32 = -12.473_93;
const AGX_MAX_EV: f32 = 4.026_069;

/// The AgX inset matrix (Wrensch 2023), column by column as published (GLSL `mat3`).
fn agx_inset() -> Mat3 {
    Mat3::from_cols_array(&[
        0.842_479_06,
        0.042_328_242,
        0.042_375_655,
        0.078_433_6,
        0.878_468_64,
        0.078_433_6,
        0.079_223_745,
        0.079_166_13,
        0.879_143,
    ])
}

/// Wrensch's 6th-order polynomial fit of AgX's default-contrast sigmoid, on 0..1.
pub fn agx_contrast(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x
        - 0.00232
}

/// AgX of one linear RGB value: display-linear RGB in 0..1 (see the module text).
pub fn agx(rgb: Vec3) -> Vec3 {
    let v = agx_inset() * rgb;
    let encode = |c: f32| {
        let ev = c.max(1e-10).log2().clamp(AGX_MIN_EV, AGX_MAX_EV);
        agx_contrast((ev - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV))
    };
    let v = Vec3::new(encode(v.x), encode(v.y), encode(v.z));
    let v = agx_inset().inverse() * v;
    v.clamp(Vec3::ZERO, Vec3::ONE).powf(2.2)
}

impl Tonemap {
    /// The curve named `agx`, `aces` or `none` (any case), or a one-line error.
    pub fn from_name(name: &str) -> Result<Tonemap, String> {
        match name.to_ascii_lowercase().as_str() {
            "agx" => Ok(Tonemap::Agx),
            "aces" => Ok(Tonemap::Aces),
            "none" => Ok(Tonemap::None),
            _ => Err(format!("--tonemap must be agx, aces or none, got {name:?}")),
        }
    }

    /// The display-linear value (0..1) of linear `rgb` (exposure already applied).
    pub fn apply(self, rgb: Vec3) -> Vec3 {
        match self {
            Tonemap::None => rgb.clamp(Vec3::ZERO, Vec3::ONE),
            Tonemap::Aces => Vec3::new(aces(rgb.x), aces(rgb.y), aces(rgb.z)),
            Tonemap::Agx => agx(rgb),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exposure_is_powers_of_two() {
        assert_eq!(exposure_scale(0.0), 1.0);
        assert_eq!(exposure_scale(1.0), 2.0);
        assert_eq!(exposure_scale(-2.0), 0.25);
    }

    #[test]
    fn aces_matches_the_fitted_curve_at_known_points() {
        // f(1) = 2.54 / 3.16, f(0.18) = 0.18·0.4818 / (0.18·1.0274 + 0.14), by hand.
        assert!((aces(1.0) - 2.54 / 3.16).abs() < 1e-6, "{}", aces(1.0));
        let want = 0.18 * 0.4818 / (0.18 * 1.0274 + 0.14);
        assert!((aces(0.18) - want).abs() < 1e-6, "{} vs {want}", aces(0.18));
        assert_eq!(aces(0.0), 0.0);
        assert_eq!(aces(1e6), 1.0, "clamped at white");
        assert_eq!(aces(-1.0), 0.0, "clamped at black");
        let mut last = 0.0;
        for i in 1..200 {
            let y = aces(i as f32 * 0.05);
            assert!(y >= last, "monotonic");
            last = y;
        }
    }

    #[test]
    fn agx_maps_middle_grey_through_the_published_sigmoid() {
        // Linear 0.18 grey: the inset rows sum to ~1, so each channel is ~0.18, whose log2 is
        // −2.47393 = 10 stops above AGX_MIN_EV: x = 10/16.5. The polynomial by hand at x:
        let x: f64 = 10.0 / 16.5;
        let p = 15.5 * x.powi(6) - 40.14 * x.powi(5) + 31.96 * x.powi(4) - 6.868 * x.powi(3)
            + 0.4298 * x * x
            + 0.1191 * x
            - 0.00232;
        // Grey in, grey out (the outset undoes the inset on equal channels), then ^2.2.
        let want = p.powf(2.2) as f32;
        let got = agx(Vec3::splat(0.18));
        for c in got.to_array() {
            assert!((c - want).abs() < 2e-3, "{got} vs {want}");
        }
        assert!((agx_contrast(x as f32) as f64 - p).abs() < 1e-6);
        // The sigmoid's ends: black stays near black, far highlights reach white.
        assert!(agx(Vec3::ZERO).max_element() < 1e-3);
        assert!(agx(Vec3::splat(1e4)).min_element() > 0.95);
        // Monotonic along grey.
        let mut last = 0.0;
        for i in 0..100 {
            let y = agx(Vec3::splat(0.01 * 1.1f32.powi(i))).x;
            assert!(y >= last - 1e-6, "monotonic at step {i}: {y} < {last}");
            last = y;
        }
    }

    #[test]
    fn names_parse_and_others_are_refused() {
        assert_eq!(Tonemap::from_name("agx"), Ok(Tonemap::Agx));
        assert_eq!(Tonemap::from_name("ACES"), Ok(Tonemap::Aces));
        assert_eq!(Tonemap::from_name("none"), Ok(Tonemap::None));
        assert!(Tonemap::from_name("reinhard").is_err());
        assert!(Tonemap::from_name("").is_err());
    }

    #[test]
    fn none_clamps_and_the_curves_differ() {
        let v = Vec3::new(0.5, 2.0, -1.0);
        assert_eq!(Tonemap::None.apply(v), Vec3::new(0.5, 1.0, 0.0));
        let g = Vec3::splat(0.5);
        assert_ne!(Tonemap::Aces.apply(g), Tonemap::None.apply(g));
        assert_ne!(Tonemap::Agx.apply(g), Tonemap::None.apply(g));
        assert_ne!(Tonemap::Agx.apply(g), Tonemap::Aces.apply(g));
    }
}
