//! The fiber material both renderers read: the path tracer (Mitsuba 3's `hair` BSDF, Chiang et
//! al. 2016) and the real-time `--pbr` model (the same lobes in `shaders/render/shading.glsl`).
//!
//! How it works: a [`FiberMaterial`] holds the parameters of Chiang, Bitterli, Tappan & Burley,
//! "A Practical and Controllable Hair and Fur Model for Production Path Tracing" (EGSR 2016),
//! as Mitsuba names them: absorption σ_a (per unit fiber radius, linear RGB; by default fitted
//! to each yarn's colour, [`hair_sigma_a`]), longitudinal roughness β_m, azimuthal roughness
//! β_n, index of refraction η and cuticle scale tilt α. The Mitsuba scene writes these values;
//! the real-time pass gets the quantities derived from them here ([`FiberMaterial::shading`]:
//! the longitudinal variance v, the logistic scale s, η, α in radians, σ_a or the colour fit's
//! denominator), so neither side keeps constants of its own.
//!
//! Defaults per yarn come from measured data: the fiber table of Soh & Montazeri, "Neural
//! Appearance Model for Cloth Rendering" (EGSR 2024; `config/parameters.py` of their code,
//! copied as `yarn_params/neuralyarn/fiber_parameters.csv`, [`MEASURED`]). Its columns are the
//! parameters of the fiber scattering model of Khungurn, Schroeder, Zhao, Bala & Marschner,
//! "Matching Real Fabrics with Micro-Appearance Models" (TOG 2015), as their `khungurn` BSDF
//! reads them: `N` fibers per ply, `Rho` packing density (fiber radius √(ρ R²/N) in a ply of
//! radius R), `Alpha` twist factor, `R_rgb` the reflection lobe's weight C_R (a Schlick-form
//! Fresnel C_R + (1 − C_R)(1 − cos θ)^5), `TT_rgb` the transmission albedo C_TT, and three
//! Gaussian lobe widths in degrees: `R_long` and `TT_long` (longitudinal, centred at −θ_i, no
//! cuticle shift) and `TT_azim` (azimuthal, around φ = π). The R lobe is uniform in azimuth.
//! Mapping onto Chiang's parameters ([`FiberMaterial::from_measured`]):
//! - β_m: Chiang's longitudinal lobe M_p is d'Eon et al.'s (2011) with variance
//!   v = (0.726 β_m + 0.812 β_m² + 3.7 β_m^20)², a Gaussian of standard deviation √v for small v;
//!   β_m is chosen so that √v is the R lobe's width `R_long`. Chiang ties the other lobes to it
//!   (v_TT = v/4, v_TRT = 4v), so the measured `TT_long` cannot be carried as well.
//! - β_n: Chiang's azimuthal lobe is a logistic of scale
//!   s = √(π/8)(0.265 β_n + 1.194 β_n² + 5.372 β_n^22), standard deviation s·π/√3; β_n is
//!   chosen so that this is `TT_azim`.
//! - α = 0: Khungurn's lobes are not shifted, and cotton, rayon, silk and polyester fibers have
//!   no cuticle scales (Mitsuba's default of 2° is for hair).
//! - η: `R_rgb` is a fitted, coloured lobe weight (up to 0.99), which no dielectric Fresnel can
//!   carry (a textile fiber's F0 is 0.04–0.06), so η is the fiber's measured refractive index
//!   instead, the mean of the indices parallel and perpendicular to the axis (Morton & Hearle,
//!   "Physical Properties of Textile Fibres", 4th ed., 2008, optical properties: cotton
//!   1.578/1.532, viscose rayon 1.539/1.519, silk 1.591/1.538, polyester 1.725/1.537).
//! - σ_a: from the yarn's colour by Chiang's fit, as fibra's yarns have colours of their own;
//!   the table's `TT_rgb` is one dyed fabric's colour (a red silk, a magenta polyester), not
//!   the fiber type's. [`FiberMaterial::measured_sigma_a`] gives it for `--fiber-sigma-a measured`:
//!   C_TT is the straight path through the fiber's centre, exp(−2σ_a).
//!
//! Which row a yarn takes ([`measured_for`]): cotton*, polyester*, silk* their own; rayon* the
//! silk row (rayon was made and sold as "artificial silk": a smooth, lustrous filament);
//! any other yarn the cotton row (fibra's default yarn is cotton1).

/// One row of the measured fiber table (Soh & Montazeri 2024, Khungurn et al. 2015 model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredFiber {
    pub name: &'static str,
    /// Fibers per ply.
    pub n: u32,
    /// Packing density.
    pub rho: f32,
    /// Twist factor.
    pub alpha: f32,
    /// Reflection lobe weight C_R (RGB).
    pub r: [f32; 3],
    /// Transmission albedo C_TT (RGB).
    pub tt: [f32; 3],
    /// Longitudinal R lobe width, degrees.
    pub r_long_deg: f32,
    /// Longitudinal TT lobe width, degrees.
    pub tt_long_deg: f32,
    /// Azimuthal TT lobe width, degrees.
    pub tt_azim_deg: f32,
}

const fn row(
    name: &'static str,
    n: u32,
    rho: f32,
    alpha: f32,
    r: [f32; 3],
    tt: [f32; 3],
    widths: [f32; 3],
) -> MeasuredFiber {
    MeasuredFiber {
        name,
        n,
        rho,
        alpha,
        r,
        tt,
        r_long_deg: widths[0],
        tt_long_deg: widths[1],
        tt_azim_deg: widths[2],
    }
}

/// The measured table, row for row as `fiber_parameters.csv` (a test checks it against the file).
#[rustfmt::skip]
pub const MEASURED: [MeasuredFiber; 5] = [
    row("fleece", 300, 0.300, 0.240, [0.040, 0.087, 0.087], [0.452, 0.725, 0.948], [7.238, 10.000, 25.989]),
    row("gabardine", 450, 0.250, 0.120, [0.185, 0.047, 0.069], [0.999, 0.330, 0.354], [2.141, 10.000, 23.548]),
    row("silk", 300, 0.200, 0.000, [0.745, 0.008, 0.07], [0.62, 0.553, 0.562], [1.000, 10.000, 19.823]),
    row("cotton", 600, 0.350, 0.060, [0.989, 0.959, 0.874], [0.999, 0.999, 0.999], [1.000, 27.197, 38.269]),
    row("polyester", 200, 0.400, 0.200, [0.700, 0.700, 0.700], [0.600, 0.000, 0.800], [5.238, 10.000, 25.000]),
];

/// The measured row a yarn (preset name) takes; see the module notes.
pub fn measured_for(yarn: &str) -> &'static MeasuredFiber {
    let y = yarn.to_ascii_lowercase();
    let name = ["cotton", "polyester", "silk"]
        .into_iter()
        .find(|f| y.starts_with(f))
        .unwrap_or(if y.starts_with("rayon") {
            "silk"
        } else {
            "cotton"
        });
    MEASURED
        .iter()
        .find(|r| r.name == name)
        .unwrap_or(&MEASURED[3])
}

/// The fiber's refractive index, the mean of ∥ and ⊥ (Morton & Hearle 2008), by yarn name.
pub fn fiber_ior(yarn: &str) -> f32 {
    let y = yarn.to_ascii_lowercase();
    let (par, perp) = if y.starts_with("polyester") {
        (1.725, 1.537)
    } else if y.starts_with("silk") {
        (1.591, 1.538)
    } else if y.starts_with("rayon") {
        (1.539, 1.519)
    } else {
        (1.578, 1.532)
    };
    0.5 * (par + perp)
}

/// The hair absorption σ_a (per unit fiber radius) that makes a fiber mass look `color` (linear
/// RGB): σ_a = (ln C / (5.969 − 0.215 β_n + 2.532 β_n² − 10.73 β_n³ + 5.574 β_n⁴ + 0.245 β_n⁵))²,
/// the fit of Chiang et al. 2016 (also pbrt-v3's `SigmaAFromReflectance`).
pub fn hair_sigma_a(color: [f32; 3], beta_n: f32) -> [f32; 3] {
    let d = color_fit_denominator(beta_n);
    color.map(|c| (c.clamp(1e-6, 1.0).ln() / d).powi(2))
}

/// The denominator of [`hair_sigma_a`]'s fit.
pub fn color_fit_denominator(beta_n: f32) -> f32 {
    let b = beta_n;
    5.969 - 0.215 * b + 2.532 * b.powi(2) - 10.73 * b.powi(3)
        + 5.574 * b.powi(4)
        + 0.245 * b.powi(5)
}

/// Chiang's longitudinal standard deviation √v for roughness β_m.
pub fn longitudinal_sd(beta_m: f32) -> f32 {
    0.726 * beta_m + 0.812 * beta_m.powi(2) + 3.7 * beta_m.powi(20)
}

/// Chiang's azimuthal logistic scale s for roughness β_n.
pub fn logistic_scale(beta_n: f32) -> f32 {
    (std::f32::consts::PI / 8.0).sqrt()
        * (0.265 * beta_n + 1.194 * beta_n.powi(2) + 5.372 * beta_n.powi(22))
}

/// The β in [0, 1] at which the increasing `f` reaches `target` (bisection; clamped).
fn invert(f: impl Fn(f32) -> f32, target: f32) -> f32 {
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The fiber material of both renderers (Chiang et al. 2016's parameters, Mitsuba's names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberMaterial {
    /// Absorption per unit fiber radius, linear RGB; `None`: fitted to each yarn's colour.
    pub sigma_a: Option<[f32; 3]>,
    /// Longitudinal roughness β_m, in [0, 1].
    pub beta_m: f32,
    /// Azimuthal roughness β_n, in [0, 1].
    pub beta_n: f32,
    /// Index of refraction η (fiber over air), in (1, 3].
    pub eta: f32,
    /// Cuticle scale tilt α, degrees, in [−10, 10].
    pub tilt_deg: f32,
}

impl Default for FiberMaterial {
    /// The default yarn's (cotton1's) material.
    fn default() -> Self {
        FiberMaterial::for_yarn("cotton1")
    }
}

/// What the real-time shader reads, all derived from one [`FiberMaterial`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberShading {
    /// Longitudinal variance v of the R lobe (TT v/4, TRT and beyond 4v).
    pub v: f32,
    /// Azimuthal logistic scale s.
    pub s: f32,
    pub eta: f32,
    /// Cuticle tilt, radians.
    pub tilt: f32,
    /// σ_a when given (else the zero vector).
    pub sigma_a: [f32; 3],
    /// Whether σ_a comes from each yarn's colour.
    pub sigma_from_color: bool,
    /// [`color_fit_denominator`] of β_n.
    pub color_denominator: f32,
}

impl FiberMaterial {
    /// The material of a measured row with refractive index `eta` (see the module notes).
    pub fn from_measured(m: &MeasuredFiber, eta: f32) -> FiberMaterial {
        let r_long = m.r_long_deg.to_radians();
        let tt_azim = m.tt_azim_deg.to_radians();
        let s = tt_azim * 3f32.sqrt() / std::f32::consts::PI;
        FiberMaterial {
            sigma_a: None,
            beta_m: invert(longitudinal_sd, r_long),
            beta_n: invert(logistic_scale, s),
            eta,
            tilt_deg: 0.0,
        }
    }

    /// The default material of a yarn (preset name).
    pub fn for_yarn(yarn: &str) -> FiberMaterial {
        FiberMaterial::from_measured(measured_for(yarn), fiber_ior(yarn))
    }

    /// σ_a from the measured row's transmission albedo: C_TT = exp(−2σ_a) (C_TT ≥ 0.01).
    pub fn measured_sigma_a(m: &MeasuredFiber) -> [f32; 3] {
        m.tt.map(|t| -0.5 * t.clamp(0.01, 1.0).ln())
    }

    /// σ_a for a yarn of linear colour `color`: the given σ_a, else Chiang's fit of the colour.
    pub fn sigma_a_for(&self, color: [f32; 3]) -> [f32; 3] {
        self.sigma_a
            .unwrap_or_else(|| hair_sigma_a(color, self.beta_n))
    }

    /// One-line description of the first bad value, if any.
    pub fn validate(&self) -> Result<(), String> {
        let unit = |x: f32| x.is_finite() && (0.0..=1.0).contains(&x);
        if !unit(self.beta_m) || self.beta_m < 0.01 {
            return Err(format!(
                "fiber longitudinal roughness must be in [0.01, 1], got {}",
                self.beta_m
            ));
        }
        if !unit(self.beta_n) || self.beta_n < 0.01 {
            return Err(format!(
                "fiber azimuthal roughness must be in [0.01, 1], got {}",
                self.beta_n
            ));
        }
        if !(self.eta.is_finite() && self.eta > 1.0 && self.eta <= 3.0) {
            return Err(format!(
                "fiber index of refraction must be in (1, 3], got {}",
                self.eta
            ));
        }
        if !(self.tilt_deg.is_finite() && self.tilt_deg.abs() <= 10.0) {
            return Err(format!(
                "fiber cuticle tilt must be within ±10 degrees, got {}",
                self.tilt_deg
            ));
        }
        if let Some(s) = self.sigma_a {
            if !s.iter().all(|x| x.is_finite() && (0.0..=100.0).contains(x)) {
                return Err(format!(
                    "fiber absorption sigma_a must be three numbers in [0, 100], got {s:?}"
                ));
            }
        }
        Ok(())
    }

    /// The quantities the real-time shader reads.
    pub fn shading(&self) -> FiberShading {
        FiberShading {
            v: longitudinal_sd(self.beta_m).powi(2),
            s: logistic_scale(self.beta_n),
            eta: self.eta,
            tilt: self.tilt_deg.to_radians(),
            sigma_a: self.sigma_a.unwrap_or([0.0; 3]),
            sigma_from_color: self.sigma_a.is_none(),
            color_denominator: color_fit_denominator(self.beta_n),
        }
    }
}

/// Nodes of 8-point Gauss-Legendre quadrature on [0, 1] (the GLSL `FIBER_ALBEDO_NODES`).
pub const FIBER_ALBEDO_NODES: [f32; 8] = [
    0.019_855_07,
    0.101_666_76,
    0.237_233_79,
    0.408_282_67,
    0.591_717_3,
    0.762_766_2,
    0.898_333_25,
    0.980_144_9,
];

/// Weights of [`FIBER_ALBEDO_NODES`] (they sum to 1).
pub const FIBER_ALBEDO_WEIGHTS: [f32; 8] = [
    0.050_614_268,
    0.111_190_52,
    0.156_853_32,
    0.181_341_89,
    0.181_341_89,
    0.156_853_32,
    0.111_190_52,
    0.050_614_268,
];

/// Dielectric Fresnel reflectance at cosine `cos_i` from air into index `eta`.
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let c = cos_i.clamp(0.0, 1.0);
    let sin_t2 = (1.0 - c * c) / (eta * eta);
    if sin_t2 >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t2).sqrt();
    let rs = (c - eta * cos_t) / (c + eta * cos_t);
    let rp = (eta * c - cos_t) / (eta * c + cos_t);
    0.5 * (rs * rs + rp * rp)
}

fn logistic_cdf(x: f32, s: f32) -> f32 {
    1.0 / (1.0 + (-x / s).exp())
}

/// ∫ N_p(Δφ) dΔφ over |Δφ| < π/2 for Chiang's azimuthal lobe about `phi` (a logistic of scale
/// `s` trimmed to [−π, π] about it), by its CDF over the half circle's image, wrapped (the
/// GLSL `fiber_np_back`).
pub fn np_back(phi: f32, s: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let phi = phi - TAU * ((phi + PI) / TAU).floor();
    let (a, b) = (-0.5 * PI - phi, 0.5 * PI - phi);
    let (lo, hi) = (logistic_cdf(-PI, s), logistic_cdf(PI, s));
    let v = if a < -PI {
        (logistic_cdf(b, s) - lo) + (hi - logistic_cdf(a + TAU, s))
    } else if b > PI {
        (hi - logistic_cdf(a, s)) + (logistic_cdf(b - TAU, s) - lo)
    } else {
        logistic_cdf(b, s) - logistic_cdf(a, s)
    };
    v / (hi - lo)
}

/// One fiber's (albedo, backward albedo) at offset `h` ∈ [0, 1) across it, for absorption
/// `sigma_a` (per radius), index `eta`, logistic scale `s`, seen at sin θ_o = `sin_o`: the
/// attenuations A_p of Chiang et al. 2016 summed (∫ f cos θ_i dω_i = Σ_p A_p, each M_p and N_p
/// being normalized), and the share of each lobe leaving on the incoming side, |Δφ| < π/2
/// ([`np_back`]; the remainder A_3, uniform in azimuth, half). See [`fiber_albedos`].
pub fn fiber_albedos_at(sigma_a: f32, eta: f32, s: f32, sin_o: f32, h: f32) -> (f32, f32) {
    use std::f32::consts::PI;
    let sin_o = sin_o.clamp(-0.999, 0.999);
    let cos_o = (1.0 - sin_o * sin_o).sqrt();
    let sin_t = sin_o / eta;
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let eta_p = (eta * eta - sin_o * sin_o).max(0.0).sqrt() / cos_o;
    let gamma_o = h.asin();
    let sin_gt = h / eta_p;
    let cos_gt = (1.0 - sin_gt * sin_gt).max(0.0).sqrt();
    let gamma_t = sin_gt.clamp(-1.0, 1.0).asin();
    let tr = (-sigma_a * (2.0 * cos_gt / cos_t.max(1e-4))).exp();
    let f = fresnel_dielectric(cos_o * (1.0 - h * h).max(0.0).sqrt(), eta);
    let a1 = (1.0 - f) * (1.0 - f) * tr;
    let a2 = a1 * tr * f;
    let a3 = a2 * f * tr / (1.0 - tr * f).max(1e-4);
    let back = f * np_back(-2.0 * gamma_o, s)
        + a1 * np_back(2.0 * gamma_t - 2.0 * gamma_o + PI, s)
        + a2 * np_back(4.0 * gamma_t - 2.0 * gamma_o, s)
        + 0.5 * a3;
    (f + a1 + a2 + a3, back)
}

/// A fiber's (albedo, backward albedo) seen at sin θ_o = `sin_o`, averaged over h uniform in
/// [−1, 1] (what a pixel shows of fibers narrower than it): A_p is even in h and the halves
/// swap with h → −h alike, so the mean over [0, 1] by [`FIBER_ALBEDO_NODES`]. The albedo is 1
/// for σ_a = 0 (F + (1 − F)² T / (1 − T F) = 1 at T = 1). The real-time `--pbr` model's ambient
/// and between-fiber terms read it (`shaders/render/shading.glsl` fiber_albedos, the same
/// quadrature; Zinke et al. 2008's a_f = albedo − a_b, a_b the backward one).
pub fn fiber_albedos(sigma_a: f32, eta: f32, s: f32, sin_o: f32) -> (f32, f32) {
    FIBER_ALBEDO_NODES
        .iter()
        .zip(FIBER_ALBEDO_WEIGHTS)
        .fold((0.0, 0.0), |(a, b), (&h, w)| {
            let (ah, bh) = fiber_albedos_at(sigma_a, eta, s, sin_o, h);
            (a + w * ah, b + w * bh)
        })
}

/// Light scattered back toward its side by the fibers behind a fiber, Zinke, Yuksel, Weber &
/// Keyser, "Dual Scattering Approximation for Fast Multiple Scattering in Hair" (SIGGRAPH
/// 2008), their average backscattering attenuation A_b = A_1 + A_3: one backward
/// scattering between an even number of forward ones, A_1 = a_b a_f² / (1 − a_f²), and three
/// backward ones, A_3 = a_b³ a_f² / (1 − a_f²)³, a_f = albedo − a_b (the GLSL
/// `fiber_backscatter`).
pub fn fiber_backscatter(albedo: f32, back: f32) -> f32 {
    let af = (albedo - back).max(0.0);
    let d = (1.0 - af * af).max(1e-4);
    back * af * af / d + back.powi(3) * af * af / d.powi(3)
}

/// The light of a uniform surround a fiber of albedo `albedo` returns among fibers of the
/// same albedo that hide 1 − `visible` of its sphere: L = ā (v L_a + (1 − v) L), so
/// L / L_a = ā v / (1 − ā (1 − v)) (the GLSL `fiber_ambient`; 1 for ā = 1, the furnace).
pub fn fiber_ambient(albedo: f32, visible: f32) -> f32 {
    albedo * visible / (1.0 - albedo * (1.0 - visible)).max(1e-4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughnesses_reproduce_the_measured_lobe_widths() {
        for m in &MEASURED {
            let f = FiberMaterial::from_measured(m, 1.55);
            let sd = longitudinal_sd(f.beta_m).to_degrees();
            assert!((sd - m.r_long_deg).abs() < 1e-3, "{}: {sd}", m.name);
            let logistic_sd = logistic_scale(f.beta_n) * std::f32::consts::PI / 3f32.sqrt();
            assert!(
                (logistic_sd.to_degrees() - m.tt_azim_deg).abs() < 1e-3,
                "{}",
                m.name
            );
            assert!(f.validate().is_ok(), "{}: {f:?}", m.name);
        }
        // Cotton: a sharp R lobe (1°), a wide TT lobe (38°).
        let c = FiberMaterial::for_yarn("cotton1");
        assert!(
            c.beta_m < 0.03 && c.beta_n > 0.55 && c.beta_n < 0.65,
            "{c:?}"
        );
        assert!((c.eta - 1.555).abs() < 1e-6 && c.tilt_deg == 0.0);
    }

    #[test]
    fn yarns_take_their_rows() {
        assert_eq!(measured_for("cotton2").name, "cotton");
        assert_eq!(measured_for("Polyester1").name, "polyester");
        assert_eq!(measured_for("silk2").name, "silk");
        assert_eq!(measured_for("rayon3").name, "silk");
        assert_eq!(measured_for("my yarn").name, "cotton");
        assert!(fiber_ior("polyester1") > fiber_ior("rayon1"));
        assert_ne!(
            FiberMaterial::for_yarn("rayon1"),
            FiberMaterial::for_yarn("silk1")
        );
    }

    #[test]
    fn absorption_from_colour_and_from_the_table() {
        let m = FiberMaterial::default();
        let s = m.sigma_a_for([0.9, 0.5, 0.1]);
        assert!(s[0] < s[1] && s[1] < s[2]);
        assert_eq!(hair_sigma_a([1.0; 3], 0.3), [0.0; 3]);
        let fixed = FiberMaterial {
            sigma_a: Some([0.1, 0.2, 0.3]),
            ..m
        };
        assert_eq!(fixed.sigma_a_for([0.9, 0.5, 0.1]), [0.1, 0.2, 0.3]);
        let poly = FiberMaterial::measured_sigma_a(measured_for("polyester1"));
        assert!((poly[0] - (-0.5 * 0.6f32.ln())).abs() < 1e-6 && poly[1] > poly[2]);
        assert!(m.shading().sigma_from_color && !fixed.shading().sigma_from_color);
    }

    #[test]
    fn bad_values_are_refused() {
        let m = FiberMaterial::default();
        for bad in [
            FiberMaterial { beta_m: 1.5, ..m },
            FiberMaterial { beta_m: 0.0, ..m },
            FiberMaterial {
                beta_n: f32::NAN,
                ..m
            },
            FiberMaterial { eta: 1.0, ..m },
            FiberMaterial {
                tilt_deg: 45.0,
                ..m
            },
            FiberMaterial {
                sigma_a: Some([0.1, -1.0, 0.0]),
                ..m
            },
        ] {
            let e = bad.validate().unwrap_err();
            assert!(e.starts_with("fiber ") && !e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn fiber_albedos_conserve_energy_and_absorb_with_sigma() {
        use std::f32::consts::PI;
        let m = FiberMaterial::for_yarn("silk1").shading();
        for sin_o in [0.0, 0.4, -0.7] {
            let (a, b) = fiber_albedos(0.0, m.eta, m.s, sin_o);
            assert!((a - 1.0).abs() < 1e-4, "no absorption: albedo {a}");
            assert!(b > 0.0 && b < a, "{b}");
            let mut last = a;
            for sigma in [0.05, 0.2, 0.5, 1.0, 3.0] {
                let (a, b) = fiber_albedos(sigma, m.eta, m.s, sin_o);
                assert!(a < last && b < a && b > 0.0, "sigma {sigma}: {a} {b}");
                last = a;
            }
        }
        // The quadrature against the midpoint rule, and the closed-form backward share
        // against N_p integrated over Δφ.
        for (sigma, sin_o) in [(0.0, 0.0), (0.18, 0.2), (0.8, -0.5)] {
            let n = 4000;
            let (mut a, mut b) = (0.0f64, 0.0f64);
            for i in 0..n {
                let h = (i as f32 + 0.5) / n as f32;
                let (ah, bh) = fiber_albedos_at(sigma, m.eta, m.s, sin_o, h);
                a += f64::from(ah) / n as f64;
                b += f64::from(bh) / n as f64;
            }
            let (ga, gb) = fiber_albedos(sigma, m.eta, m.s, sin_o);
            assert!((f64::from(ga) - a).abs() < 2e-3, "{ga} vs {a}");
            assert!((f64::from(gb) - b).abs() < 2e-3, "{gb} vs {b}");
        }
        for (phi, s) in [(0.0, 0.2), (PI, 0.3), (2.5, 0.6), (-2.0, 1.0), (7.0, 0.4)] {
            let lobe = |x: f32| {
                let d = x - phi;
                let d = d - std::f32::consts::TAU * ((d + PI) / std::f32::consts::TAU).floor();
                let e = (-d.abs() / s).exp();
                e / (s * (1.0 + e) * (1.0 + e)) / (logistic_cdf(PI, s) - logistic_cdf(-PI, s))
            };
            let n = 20_000;
            let half: f32 = (0..n)
                .map(|i| lobe(-0.5 * PI + PI * (i as f32 + 0.5) / n as f32) * PI / n as f32)
                .sum();
            assert!(
                (np_back(phi, s) - half).abs() < 1e-4,
                "phi {phi} s {s}: {} vs {half}",
                np_back(phi, s)
            );
        }
    }

    #[test]
    fn between_fiber_terms_have_their_limits() {
        // No absorption: a uniform surround comes back whole whatever the occlusion.
        for v in [0.05, 0.3, 1.0] {
            assert!((fiber_ambient(1.0, v) - 1.0).abs() < 1e-5);
            assert!((fiber_ambient(0.6, v) - 0.6 * v / (1.0 - 0.6 * (1.0 - v))).abs() < 1e-6);
        }
        assert!(fiber_ambient(0.6, 1.0) == 0.6 && fiber_ambient(0.0, 0.5) == 0.0);
        // Backscattering grows with the forward albedo and vanishes without a backward one.
        assert_eq!(fiber_backscatter(0.8, 0.0), 0.0);
        assert!(fiber_backscatter(0.9, 0.1) > fiber_backscatter(0.6, 0.1));
        let (af, ab) = (0.7f32, 0.1f32);
        let d = 1.0 - af * af;
        let want = ab * af * af / d + ab.powi(3) * af * af / d.powi(3);
        assert!((fiber_backscatter(af + ab, ab) - want).abs() < 1e-6);
    }
}
