//! `--env`, `--env-rotate`, `--env-scale`, `--env-lights`: environment lighting on the command
//! line (fibra-light; docs/lighting.md).

use anyhow::{bail, Result};
use fibra_light::{Environment, LightSplit, MAX_LIGHTS};

/// The environment options of `render` and `view`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct EnvArgs {
    /// Light the cloth by an environment: an equirectangular .hdr or .exr image, or
    /// builtin:studio / builtin:overcast (made by fibra). Replaces the light, the constant
    /// ambient and the distance AO.
    #[arg(long, value_name = "FILE|builtin:NAME")]
    pub env: Option<String>,
    /// Turn the environment about the model's up axis, degrees (right-handed).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub env_rotate: f32,
    /// Multiply the environment's radiance.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub env_scale: f32,
    /// Directional lights the environment is split into (1–16), each with a shadow map under
    /// --shadows; the rest is a spherical-harmonics remainder.
    #[arg(long, default_value_t = 8)]
    pub env_lights: u32,
}

impl EnvArgs {
    /// One-line errors for values out of range (checked before anything is loaded).
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_LIGHTS as u32).contains(&self.env_lights) {
            bail!(
                "--env-lights must be 1 to {MAX_LIGHTS}, got {}",
                self.env_lights
            );
        }
        if self.env.is_none()
            && (self.env_rotate != 0.0 || self.env_scale != 1.0 || self.env_lights != 8)
        {
            bail!("--env-rotate, --env-scale and --env-lights need --env FILE|builtin:NAME");
        }
        Ok(())
    }

    /// The environment, rotated and scaled; `None` without `--env`.
    pub fn environment(&self) -> Result<Option<Environment>> {
        self.validate()?;
        let Some(spec) = &self.env else {
            return Ok(None);
        };
        let env = Environment::from_spec(spec)?
            .with_rotation(self.env_rotate)?
            .with_scale(self.env_scale)?;
        Ok(Some(env))
    }

    /// The environment split into lights and a remainder, in the world of a model whose up
    /// axis is `up` (BCC `upDimension`).
    pub fn split(&self, up: u8) -> Result<Option<LightSplit>> {
        Ok(self.environment()?.map(|env| {
            fibra_light::split(
                &env,
                self.env_lights as usize,
                fibra_light::world_from_env(up as u32),
            )
        }))
    }
}
