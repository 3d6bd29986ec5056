//! `fibra reference --exact`: the rasterized exact-geometry reference (every fiber real, the
//! real-time pass's ribbons and shading, no core texture, no LOD, no culling; with `--shadows`
//! every fiber also casts into the light's shadow map). With `--env` it is lit as
//! `fibra render --env` is: the environment's lights (each with its shadow map under
//! `--shadows`, every fiber an occluder), the SH remainder and the fiber-level ambient table.

use super::lines::{sweep, SweepStats};
use crate::cmd::render::{with_ambient_image, ViewArgs};
use anyhow::Result;
use fibra_gl::fiber_lines::{lines_program_with, FiberLines};
use fibra_gl::frame::{bind_and_clear, new_target_as, FrameSize};
use fibra_gl::{Camera, ColorFormat, GlError, OffscreenTarget, RenderSettings};
use fibra_model::cloth::Cloth;

/// Vertices per uploaded batch: 3 Mi × 56 bytes = 168 MiB of vertex buffer at most.
const BATCH_VERTICES: usize = 3 << 20;

/// Render the exact reference of `cloth` seen by `camera`: RGBA8 rows, top first.
pub fn render_exact(
    cloth: &Cloth,
    camera: &Camera,
    up: u8,
    view: &ViewArgs,
    colors: &[[f32; 3]],
) -> Result<(Vec<u8>, SweepStats)> {
    let read = |t: &OffscreenTarget| t.read_rgba8();
    render_exact_as(
        cloth,
        camera,
        up,
        view,
        colors,
        ColorFormat::Srgb8Alpha8,
        read,
    )
}

/// Like [`render_exact`] into a target of `format`, read back by `read` (floats for HDR).
/// `up` is the model's up axis (the environment's orientation).
pub fn render_exact_as<T>(
    cloth: &Cloth,
    camera: &Camera,
    up: u8,
    view: &ViewArgs,
    colors: &[[f32; 3]],
    format: ColorFormat,
    read: impl FnOnce(&OffscreenTarget) -> Result<T, GlError>,
) -> Result<(T, SweepStats)> {
    view.validate()?;
    let ctx = fibra_headless::HeadlessContext::new()?;
    let gl = ctx.gl_arc();
    let settings = RenderSettings {
        environment: view.light_env.split(up)?,
        ..view.settings(&cloth.params.name)
    };
    let program = lines_program_with(&gl, view.features(&settings))?;
    let mut pass = FiberLines::new(&gl, cloth, colors, program)?;
    if settings.environment.is_some() {
        with_ambient_image(cloth, |img| pass.set_ambient_table(img))?;
    }
    let size = FrameSize {
        width: view.width,
        height: view.height,
        msaa: view.msaa,
    };
    let target = new_target_as(&gl, size, format)?;
    bind_and_clear(&target);
    // Shadows: every fiber into the light's map (or each environment light's) first, then the
    // frame (two sweeps).
    let shadow = match settings.shadows {
        true => {
            let sh = pass.begin_shadow(&settings)?;
            sweep(cloth, BATCH_VERTICES, |batch| {
                Ok(pass.draw_shadow(&sh, batch)?)
            })?;
            target.bind();
            Some(sh)
        }
        false => None,
    };
    pass.begin(camera, view.width, view.height, &settings, shadow.as_ref())?;
    let stats = sweep(cloth, BATCH_VERTICES, |batch| Ok(pass.draw(batch)?))?;
    target.resolve();
    let image = read(&target)?;
    Ok((image, stats))
}
