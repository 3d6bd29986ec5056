//! fibra-light: the light a cloth is rendered under.
//!
//! How it works: an [`Environment`] is an equirectangular (latitude-longitude) image of the
//! radiance arriving from every direction, loaded from a Radiance `.hdr` ([`rgbe`]) or an
//! OpenEXR file, or made by fibra itself ([`builtin`]: a photo studio, a CIE overcast sky), then
//! rotated about the up axis and scaled. Its directions follow Mitsuba's `envmap` convention
//! (+Y up, `u = atan2(x, −z)/2π`, `v = acos(y)/π`), so the file [`Environment::write_exr`] writes
//! is the same light for the path tracer. The environment is an input, like a BCC file: it sits
//! beside the yarn model in the data flow, has no GL and no yarn in it, and the renderer, the
//! exporters and the viewer all read it from here.

pub mod builtin;
pub mod environment;
pub mod rgbe;
pub mod split;

pub use environment::{direction_of_uv, uv_of_direction, world_from_env, Environment};
pub use split::{split, DirectionalLight, LightSplit, Sh9, MAX_LIGHTS};

/// What can go wrong reading or making an environment: one line each.
#[derive(Debug, thiserror::Error)]
pub enum LightError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: {message}")]
    Format { path: String, message: String },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("{0}")]
    Invalid(String),
}
