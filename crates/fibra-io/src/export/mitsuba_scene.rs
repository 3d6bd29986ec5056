//! The Mitsuba 3 scene (`.xml`) written beside a Mitsuba curve file, and its options.
//!
//! How it works: the scene (format version 3.0.0) loads the curve file with a `linearcurve`
//! shape (Mitsuba resolves the relative file name against the scene's folder) and gives it
//! one BSDF: `hair` (Mitsuba's implementation of Chiang et al. 2016) or `diffuse`. Mitsuba's
//! hair BSDF reads the fiber axis from the shading frame's second tangent, which its
//! `linearcurve` sets along the segment just as `bsplinecurve` does, so it applies to
//! polyline fibers too. The scene has a `path` integrator, a `perspective` sensor with an
//! `independent` sampler and an `hdrfilm`, a `directional` emitter and a `constant`
//! environment. Without an explicit camera the sensor frames the fibers' bounding sphere,
//! seen from +Z (Y-up and X-up worlds) or from −Y (Z-up worlds).
//!
//! Element by element:
//! ```text
//! <scene version="3.0.0">
//!   <integrator type="path">          max_depth
//!   <sensor type="perspective">       fov (degrees), fov_axis "smaller", near/far clip,
//!                                     to_world = lookat(origin, target, up),
//!                                     sampler independent(sample_count), hdrfilm(width, height)
//!   <emitter type="directional">      direction (the way light travels), irradiance (RGB)
//!   <emitter type="constant">         radiance (RGB)
//!   | <emitter type="envmap">         filename (linear EXR beside the scene), to_world matrix
//!   <shape type="linearcurve">        filename = the curve file, plus the BSDF:
//!     <bsdf type="hair">              sigma_a (RGB, max component 1) × scale, roughnesses,
//!                                     int_ior (η; ext_ior 1), scale_tilt (degrees)
//!     | <bsdf type="diffuse">         reflectance (RGB)
//! ```

use std::path::Path;

use super::text::xml_escape;
use super::Bounds;
use crate::IoError;

/// An explicit camera, world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MitsubaCamera {
    /// Eye position.
    pub origin: [f32; 3],
    /// The point looked at.
    pub target: [f32; 3],
    /// The up direction (need not be unit or orthogonal to the view).
    pub up: [f32; 3],
}

/// The material given to every fiber.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FiberBsdf {
    /// Mitsuba's `hair` BSDF (Chiang et al. 2016) with the parameters of a
    /// [`fibra_model::material::FiberMaterial`].
    Hair {
        /// Absorption σ_a per unit fiber radius, linear RGB, each channel ≥ 0.
        sigma_a: [f32; 3],
        /// β_m, in [0, 1].
        longitudinal_roughness: f32,
        /// β_n, in [0, 1].
        azimuthal_roughness: f32,
        /// Index of refraction (fiber over air), > 1.
        eta: f32,
        /// Cuticle scale tilt, degrees.
        scale_tilt_deg: f32,
    },
    /// A Lambertian `diffuse` BSDF with this linear RGB reflectance, each channel in [0, 1].
    Diffuse {
        /// Reflectance.
        color: [f32; 3],
    },
}

/// An environment map light (Mitsuba's `envmap`): an equirectangular image beside the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct MitsubaEnvironment {
    /// The image's file name (OpenEXR, linear), resolved against the scene's folder.
    pub filename: String,
    /// The world-from-environment rotation, rows (identity for a Y-up world).
    pub to_world: [[f32; 3]; 3],
}

/// How the Mitsuba 3 scene is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct MitsubaOptions {
    /// The camera; `None` frames the fibers' bounding box.
    pub camera: Option<MitsubaCamera>,
    /// Field of view in degrees, along the image's smaller side.
    pub fov_deg: f32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Longest path, in bounces (hair needs many: light crosses fibers).
    pub max_depth: u32,
    /// The direction the sunlight travels (need not be unit).
    pub light_direction: [f32; 3],
    /// The sunlight's irradiance, linear RGB.
    pub light_irradiance: [f32; 3],
    /// The constant environment's radiance, linear RGB.
    pub ambient_radiance: [f32; 3],
    /// An environment map: when given it is the only light (no sun, no constant ambient).
    pub environment: Option<MitsubaEnvironment>,
    /// The fibers' material.
    pub bsdf: FiberBsdf,
}

impl FiberBsdf {
    /// The `hair` BSDF of `material` for yarns of linear colour `color`.
    pub fn hair(material: &fibra_model::material::FiberMaterial, color: [f32; 3]) -> FiberBsdf {
        FiberBsdf::Hair {
            sigma_a: material.sigma_a_for(color),
            longitudinal_roughness: material.beta_m,
            azimuthal_roughness: material.beta_n,
            eta: material.eta,
            scale_tilt_deg: material.tilt_deg,
        }
    }
}

impl Default for MitsubaOptions {
    fn default() -> Self {
        MitsubaOptions {
            camera: None,
            fov_deg: 30.0,
            width: 640,
            height: 480,
            spp: 64,
            max_depth: 16,
            light_direction: [-0.4, -1.0, -0.6],
            light_irradiance: [3.0; 3],
            ambient_radiance: [0.3; 3],
            environment: None,
            bsdf: FiberBsdf::hair(
                &fibra_model::material::FiberMaterial::default(),
                [0.75, 0.6, 0.45],
            ),
        }
    }
}

fn bad(path: &Path, why: String) -> IoError {
    IoError::Export {
        path: path.to_path_buf(),
        why,
    }
}

fn in_range(v: &[f32], lo: f32, hi: f32, lo_open: bool) -> bool {
    v.iter()
        .all(|&x| x.is_finite() && x <= hi && if lo_open { x > lo } else { x >= lo })
}

impl MitsubaOptions {
    /// Checks every value Mitsuba would reject or that makes no picture.
    pub fn validate(&self, path: &Path) -> Result<(), IoError> {
        if !(self.fov_deg.is_finite() && self.fov_deg > 0.0 && self.fov_deg < 180.0) {
            return Err(bad(
                path,
                format!("mitsuba fov_deg {} is not in (0, 180)", self.fov_deg),
            ));
        }
        if self.width == 0 || self.height == 0 || self.spp == 0 || self.max_depth == 0 {
            let (w, h, s, d) = (self.width, self.height, self.spp, self.max_depth);
            let why = format!("mitsuba width {w}, height {h}, spp {s}, max_depth {d} must be > 0");
            return Err(bad(path, why));
        }
        let dir = self.light_direction;
        if !in_range(&dir, f32::MIN, f32::MAX, false) || dir.iter().all(|&c| c == 0.0) {
            return Err(bad(
                path,
                format!("mitsuba light_direction {dir:?} is not a direction"),
            ));
        }
        if !in_range(&self.light_irradiance, 0.0, f32::MAX, false)
            || !in_range(&self.ambient_radiance, 0.0, f32::MAX, false)
        {
            return Err(bad(
                path,
                "mitsuba light values must be finite and >= 0".into(),
            ));
        }
        let ok = match self.bsdf {
            FiberBsdf::Hair {
                sigma_a,
                longitudinal_roughness: m,
                azimuthal_roughness: n,
                eta,
                scale_tilt_deg: tilt,
            } => {
                in_range(&sigma_a, 0.0, f32::MAX, false)
                    && in_range(&[m, n], 0.0, 1.0, false)
                    && eta.is_finite()
                    && eta > 1.0
                    && tilt.is_finite()
                    && tilt.abs() < 90.0
            }
            FiberBsdf::Diffuse { color } => in_range(&color, 0.0, 1.0, false),
        };
        if !ok {
            return Err(bad(
                path,
                format!("mitsuba bsdf {:?} is out of range", self.bsdf),
            ));
        }
        Ok(())
    }
}

pub use fibra_model::material::hair_sigma_a;

fn vec3(v: [f32; 3]) -> String {
    format!("{}, {}, {}", v[0], v[1], v[2])
}

/// The camera framing `bounds` (its bounding sphere fits the smaller field of view).
fn auto_camera(bounds: &Bounds, up_dimension: u8, fov_deg: f32) -> MitsubaCamera {
    let mut up = [0.0; 3];
    up[usize::from(up_dimension.min(2))] = 1.0;
    let view_from = if up_dimension == 2 {
        [0.0, -1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    if bounds.is_empty() {
        return MitsubaCamera {
            origin: view_from.map(|c| 5.0 * c),
            target: [0.0; 3],
            up,
        };
    }
    let center: [f32; 3] = std::array::from_fn(|k| 0.5 * (bounds.min[k] + bounds.max[k]));
    let r = (0..3)
        .map(|k| (bounds.max[k] - bounds.min[k]).powi(2))
        .sum::<f32>()
        .sqrt()
        * 0.5;
    // A sphere of radius r fills a view cone of half-angle θ from distance r / sin θ.
    let distance = 1.05 * r.max(1e-6) / (0.5 * fov_deg.to_radians()).sin();
    let origin = std::array::from_fn(|k| center[k] + distance * view_from[k]);
    MitsubaCamera {
        origin,
        target: center,
        up,
    }
}

/// An indenting line writer for the scene.
struct Xml {
    out: String,
    depth: usize,
}

impl Xml {
    fn line(&mut self, s: &str) {
        for _ in 0..self.depth {
            self.out.push_str("    ");
        }
        self.out.push_str(s);
        self.out.push('\n');
    }
    fn open(&mut self, s: &str) {
        self.line(s);
        self.depth += 1;
    }
    fn close(&mut self, s: &str) {
        self.depth = self.depth.saturating_sub(1);
        self.line(s);
    }
    /// A property element: `<KIND name="NAME" value="VALUE"/>`.
    fn prop(&mut self, kind: &str, name: &str, value: impl std::fmt::Display) {
        self.line(&format!("<{kind} name=\"{name}\" value=\"{value}\"/>"));
    }
}

/// The scene XML loading `curve_file` (a file name beside the scene).
pub fn scene_xml(
    opts: &MitsubaOptions,
    info: &str,
    up_dimension: u8,
    curve_file: &str,
    bounds: &Bounds,
) -> String {
    let mut x = Xml {
        out: String::new(),
        depth: 0,
    };
    x.line("<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    x.line(&format!(
        "<!-- fibra fibers: {} -->",
        xml_escape(info).replace("--", "- -")
    ));
    x.open("<scene version=\"3.0.0\">");
    x.open("<integrator type=\"path\">");
    x.prop("integer", "max_depth", opts.max_depth);
    x.close("</integrator>");
    sensor(&mut x, opts, up_dimension, bounds);
    match &opts.environment {
        Some(env) => {
            x.open("<emitter type=\"envmap\">");
            x.prop("string", "filename", xml_escape(&env.filename));
            x.open("<transform name=\"to_world\">");
            let m = env.to_world;
            let rows: Vec<String> = (0..4)
                .map(|r| match r {
                    3 => "0 0 0 1".to_string(),
                    _ => format!("{} {} {} 0", m[r][0], m[r][1], m[r][2]),
                })
                .collect();
            x.line(&format!("<matrix value=\"{}\"/>", rows.join(" ")));
            x.close("</transform>");
            x.close("</emitter>");
        }
        None => {
            x.open("<emitter type=\"directional\">");
            x.prop("vector", "direction", vec3(opts.light_direction));
            x.prop("rgb", "irradiance", vec3(opts.light_irradiance));
            x.close("</emitter>");
            x.open("<emitter type=\"constant\">");
            x.prop("rgb", "radiance", vec3(opts.ambient_radiance));
            x.close("</emitter>");
        }
    }
    x.open("<shape type=\"linearcurve\">");
    x.prop("string", "filename", xml_escape(curve_file));
    bsdf(&mut x, &opts.bsdf);
    x.close("</shape>");
    x.close("</scene>");
    x.out
}

/// The perspective sensor, its sampler and film; clip planes from the camera and the box.
fn sensor(x: &mut Xml, opts: &MitsubaOptions, up_dimension: u8, bounds: &Bounds) {
    let cam = opts
        .camera
        .unwrap_or_else(|| auto_camera(bounds, up_dimension, opts.fov_deg));
    let eye_to_target: f32 = (0..3)
        .map(|k| (cam.target[k] - cam.origin[k]).powi(2))
        .sum();
    let size: f32 = match bounds.is_empty() {
        true => 1.0,
        false => (0..3)
            .map(|k| (bounds.max[k] - bounds.min[k]).powi(2))
            .sum::<f32>()
            .sqrt(),
    };
    let far = 2.0 * (eye_to_target.sqrt() + size).max(1e-3);
    x.open("<sensor type=\"perspective\">");
    x.prop("float", "fov", opts.fov_deg);
    x.prop("string", "fov_axis", "smaller");
    x.prop("float", "near_clip", far * 1e-5);
    x.prop("float", "far_clip", far);
    x.open("<transform name=\"to_world\">");
    let (o, t, u) = (vec3(cam.origin), vec3(cam.target), vec3(cam.up));
    x.line(&format!(
        "<lookat origin=\"{o}\" target=\"{t}\" up=\"{u}\"/>"
    ));
    x.close("</transform>");
    x.open("<sampler type=\"independent\">");
    x.prop("integer", "sample_count", opts.spp);
    x.close("</sampler>");
    x.open("<film type=\"hdrfilm\">");
    x.prop("integer", "width", opts.width);
    x.prop("integer", "height", opts.height);
    x.close("</film>");
    x.close("</sensor>");
}

fn bsdf(x: &mut Xml, bsdf: &FiberBsdf) {
    match *bsdf {
        FiberBsdf::Hair {
            sigma_a: sigma,
            longitudinal_roughness,
            azimuthal_roughness,
            eta,
            scale_tilt_deg,
        } => {
            // Written as a colour of max component 1 times `scale`, so that spectral variants,
            // which reject RGB reflectances above 1, accept it too.
            let scale = sigma.iter().fold(0.0f32, |a, &b| a.max(b));
            let (unit, scale) = match scale > 0.0 {
                true => (sigma.map(|s| s / scale), scale),
                false => (sigma, 1.0),
            };
            x.open("<bsdf type=\"hair\">");
            x.prop("rgb", "sigma_a", vec3(unit));
            x.prop("float", "scale", scale);
            x.prop("float", "longitudinal_roughness", longitudinal_roughness);
            x.prop("float", "azimuthal_roughness", azimuthal_roughness);
            // Mitsuba's η is int_ior / ext_ior (ext_ior defaults to air's 1.000277).
            x.prop("float", "int_ior", eta);
            x.prop("float", "ext_ior", 1.0);
            x.prop("float", "scale_tilt", scale_tilt_deg);
            x.close("</bsdf>");
        }
        FiberBsdf::Diffuse { color } => {
            x.open("<bsdf type=\"diffuse\">");
            x.prop("rgb", "reflectance", vec3(color));
            x.close("</bsdf>");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_camera_sees_the_whole_box() {
        let b = Bounds {
            min: [-1.0, -2.0, -1.0],
            max: [1.0, 2.0, 1.0],
        };
        let cam = auto_camera(&b, 1, 30.0);
        assert_eq!(cam.target, [0.0; 3]);
        assert_eq!(cam.up, [0.0, 1.0, 0.0]);
        let r = 6.0f32.sqrt();
        let half_angle = (r / cam.origin[2]).asin().to_degrees();
        assert!(cam.origin[2] > r && half_angle < 15.0, "{cam:?}");
        let z_up = auto_camera(&b, 2, 30.0);
        assert!(z_up.origin[1] < -r && z_up.up == [0.0, 0.0, 1.0]);
    }

    #[test]
    fn options_are_checked() {
        let p = Path::new("s.xml");
        assert!(MitsubaOptions::default().validate(p).is_ok());
        let o = MitsubaOptions {
            width: 0,
            ..MitsubaOptions::default()
        };
        assert!(o.validate(p).is_err());
        let o = MitsubaOptions {
            light_direction: [0.0; 3],
            ..MitsubaOptions::default()
        };
        assert!(o.validate(p).is_err());
        let bsdf = FiberBsdf::Hair {
            sigma_a: [0.1, 0.5, 0.5],
            longitudinal_roughness: 0.3,
            azimuthal_roughness: 0.3,
            eta: 1.0,
            scale_tilt_deg: 0.0,
        };
        assert!(MitsubaOptions {
            bsdf,
            ..MitsubaOptions::default()
        }
        .validate(p)
        .is_err());
    }

    #[test]
    fn scene_names_the_curve_file_and_settings() {
        let opts = MitsubaOptions {
            width: 64,
            height: 48,
            spp: 4,
            ..MitsubaOptions::default()
        };
        let b = Bounds {
            min: [0.0; 3],
            max: [1.0; 3],
        };
        let xml = scene_xml(&opts, "a<b> -- c", 1, "fib&ers.txt", &b);
        assert!(xml.contains("<scene version=\"3.0.0\">"));
        assert!(xml.contains("<string name=\"filename\" value=\"fib&amp;ers.txt\"/>"));
        assert!(xml.contains("<integer name=\"width\" value=\"64\"/>"));
        assert!(xml.contains("<integer name=\"sample_count\" value=\"4\"/>"));
        assert!(xml.contains("<bsdf type=\"hair\">"));
        assert!(xml.contains("<!-- fibra fibers: a&lt;b&gt; - - c -->"));
        assert!(xml.contains("<emitter type=\"constant\">") && !xml.contains("envmap"));
        let env = MitsubaOptions {
            environment: Some(MitsubaEnvironment {
                filename: "e&nv.exr".into(),
                to_world: [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
            }),
            ..opts
        };
        let xml = scene_xml(&env, "", 1, "f.txt", &b);
        assert!(xml.contains("<emitter type=\"envmap\">"));
        assert!(xml.contains("<string name=\"filename\" value=\"e&amp;nv.exr\"/>"));
        assert!(xml.contains("<matrix value=\"1 0 0 0 0 0 -1 0 0 1 0 0 0 0 0 1\"/>"));
        assert!(!xml.contains("directional") && !xml.contains("constant"));
    }
}
