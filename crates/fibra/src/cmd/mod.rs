//! One module per subcommand.

pub mod compare;
pub mod env;
pub mod generate;
pub mod info;
pub mod knit;
pub mod presets;
pub mod reference;
pub mod render;
pub mod sample;
pub mod sequence;
#[cfg(feature = "viewer")]
pub mod view;
pub mod yarn;
