//! fibra-io: everything that reads or writes a file.
//!
//! - [`bcc`]: Cem Yuksel's Binary Curve Collection (yarn-level models), read and write.
//! - [`text_curves`]: fibra's plain-text curve format, for curves from anywhere.
//! - [`cornell`]: the Cornell procedural-yarn `config.txt` format, and fibra's TOML yarn files.
//! - [`export`]: streaming fiber sinks (`.obj`, `.ply`, `.bcc`, `.usda`, Mitsuba 3).
//! - [`mesh`]: garment meshes (Wavefront OBJ, glTF 2.0) with their UV unwrap.
//! - [`atomic`]: outputs written under a temporary name and renamed when complete.

pub mod atomic;
pub mod bcc;
pub mod cornell;
pub mod error;
pub mod export;
pub mod gltf_pose;
pub mod mesh;
pub mod text_curves;

pub use bcc::read_model;
pub use error::IoError;
