//! The exact-geometry reference pass: every fiber of the full CPU-generated model drawn as
//! real geometry, with the yarn pass's own ribbons and shading.
//!
//! How it works: the caller sweeps the fibers on the CPU (the same model functions and samples
//! as `fibra_gen::generate`) into [`FiberLineBatch`]es: world-space polylines of
//! [`FiberLineVertex`] (position, yarn-space z, unit tangent, fiber kind, ply, radial
//! position in the ply, curve, offset from the yarn axis and the axis' tangent), joined into one `GL_LINE_STRIP` index list with primitive
//! restart between polylines. [`FiberLines::draw`] streams each batch into one reused vertex
//! and index buffer and draws it; `shaders/render/lines.vert.glsl` fills the `TeOut` block that
//! the tessellation evaluation stage writes in the real-time pass, so
//! `render/yarn.geom.glsl` turns each segment into the same camera-facing ribbon and
//! `render/yarn.frag.glsl` shades it the same way (all its options: AO, Kajiya-Kay, the
//! physically based fiber, self-shadows from each vertex's place in its ply cross-section).
//! Nothing is approximated: no core-fiber texture, no level of detail, no cap on fibers per
//! patch, no culling. With shadows on, every fiber is drawn twice: first depth only into the
//! light's shadow map ([`FiberLines::begin_shadow`]; every real fiber an occluder, where the
//! real-time pass uses the ply cores), then shaded. Under an environment
//! (`RenderSettings::environment`) the pass reads the yarn pass's environment uniforms
//! ([`crate::yarn_renderer::set_env_uniforms`]), its ambient table
//! ([`FiberLines::set_ambient_table`]) and, with shadows, one shadow-map layer per light, each
//! batch drawn into every layer in the one depth-only sweep ([`FiberLines::draw_shadow`]).
//! What remains different
//! from the real-time pass is only the sampling along the yarn (the generator's `z_step`
//! instead of the tessellator's screen-space segments) and what is inherent to rasterizing:
//! ribbons thinner than a pixel rely on multisampling.
//!
//! Memory stays flat however large the model: a batch of a few million vertices is uploaded,
//! drawn and replaced. Draws are split into [`MAX_INDICES_PER_DRAW`] indices; consecutive
//! draws overlap by one index so that no segment is lost at a split.

use crate::camera::Camera;
use crate::shadow::ShadowMapArray;
use crate::shadow::{LightView, ShadowMap};
use crate::yarn_block::YarnBlock;
use crate::yarn_renderer::{
    ambient_texture, create_buffer, create_vertex_array, set_env_uniforms, yarn_sources,
    AmbientImage, RenderSettings, YarnFeatures, AMBIENT_TABLE_UNIT, ENV_SHADOW_UNIT,
};
use crate::{GlError, Program, Stage};
use fibra_model::cloth::Cloth;
use glam::Vec3;
use glow::HasContext;
use std::sync::Arc;

/// The primitive-restart index (`GL_PRIMITIVE_RESTART_FIXED_INDEX` for 32-bit indices).
pub const RESTART: u32 = u32::MAX;

/// Indices per draw call at most (llvmpipe is happiest with moderate draws).
pub const MAX_INDICES_PER_DRAW: usize = 1 << 16;

/// The largest offset from the ply center a vertex carries, in ply half-widths (farther hairs
/// are pulled in along the same direction; their self-shadow is nil either way).
pub const OFFSET_RANGE: f32 = 4.0;

/// Texture unit of the shadow map (units 0–2 hold the colours and the unused core images; the
/// environment's shadow-map array and ambient table use the yarn pass's units).
const SHADOW_UNIT: u32 = 5;

/// Fiber kinds as the yarn pass numbers them (`TeOut.kind`).
pub const KIND_REGULAR: u8 = 1;
pub const KIND_LOOP: u8 = 2;
pub const KIND_HAIR: u8 = 3;

/// The largest offset from the yarn axis a vertex carries, in ply half-widths (flyaway hairs
/// beyond it keep their direction; the ambient table clamps to the yarn radius anyway).
pub const YARN_OFFSET_RANGE: f32 = 16.0;

/// One polyline vertex as uploaded: 56 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FiberLineVertex {
    /// World position.
    pub position: [f32; 3],
    /// Yarn-space z.
    pub z: f32,
    /// World unit tangent as signed normalized 16-bit integers; the fourth is 0.
    pub tangent: [i16; 4],
    /// Kind (1 regular, 2 loop, 3 hair), ply, radial position × 255 (distance to the ply
    /// center over the ply half-width, clamped to 1), 0.
    pub info: [u8; 4],
    /// Curve index (selects the yarn colour).
    pub curve: f32,
    /// World offset from the ply center in ply half-widths, ÷ [`OFFSET_RANGE`], as signed
    /// normalized 16-bit integers; the fourth is 0.
    pub offset: [i16; 4],
    /// World offset from the yarn axis in ply half-widths, ÷ [`YARN_OFFSET_RANGE`], as signed
    /// normalized 16-bit integers; the fourth is 0 (the ambient table's position in the
    /// yarn cross-section, `render/yarn_eval.glsl`'s `yarn_offset`).
    pub yarn_offset: [i16; 4],
    /// The yarn axis' world unit tangent as signed normalized 16-bit integers; the fourth is 0.
    pub yarn_tangent: [i16; 4],
}

const _: () = assert!(std::mem::size_of::<FiberLineVertex>() == 56);

/// A unit or shorter vector as signed normalized 16-bit integers (w = 0).
fn snorm4(v: Vec3) -> [i16; 4] {
    let snorm = |v: f32| (v.clamp(-1.0, 1.0) * 32767.0).round() as i16;
    [snorm(v.x), snorm(v.y), snorm(v.z), 0]
}

impl FiberLineVertex {
    /// A vertex; `offset` is the world vector from the ply center in ply half-widths (its
    /// length is the radial position the AO reads). Its yarn frame is the fiber's own
    /// (on the axis, along the fiber) until [`FiberLineVertex::with_yarn_frame`].
    pub fn new(
        position: Vec3,
        z: f32,
        tangent: Vec3,
        kind: u8,
        ply: u8,
        offset: Vec3,
        curve: u32,
    ) -> FiberLineVertex {
        let t = snorm4(tangent.normalize_or_zero());
        let offset = if offset.is_finite() {
            offset
        } else {
            Vec3::ZERO
        };
        let radial = offset.length();
        let o = offset.clamp_length_max(OFFSET_RANGE) / OFFSET_RANGE;
        FiberLineVertex {
            position: position.to_array(),
            z,
            tangent: t,
            info: [kind, ply, (radial.clamp(0.0, 1.0) * 255.0).round() as u8, 0],
            curve: curve as f32,
            offset: snorm4(o),
            yarn_offset: [0; 4],
            yarn_tangent: t,
        }
    }

    /// The same vertex with its place in the yarn: `yarn_offset` the world vector from the
    /// yarn axis in ply half-widths, `yarn_tangent` the axis' tangent (what the ambient table
    /// reads under an environment).
    pub fn with_yarn_frame(self, yarn_offset: Vec3, yarn_tangent: Vec3) -> FiberLineVertex {
        let o = match yarn_offset.is_finite() {
            true => yarn_offset.clamp_length_max(YARN_OFFSET_RANGE) / YARN_OFFSET_RANGE,
            false => Vec3::ZERO,
        };
        let t = yarn_tangent.normalize_or_zero();
        FiberLineVertex {
            yarn_offset: snorm4(o),
            yarn_tangent: if t == Vec3::ZERO {
                self.tangent
            } else {
                snorm4(t)
            },
            ..self
        }
    }
}

/// Polylines ready to upload: vertices and a line-strip index list with restarts.
#[derive(Clone, Debug, Default)]
pub struct FiberLineBatch {
    pub vertices: Vec<FiberLineVertex>,
    pub indices: Vec<u32>,
    /// Line segments in the batch.
    pub segments: u64,
}

impl FiberLineBatch {
    /// Append one polyline; fewer than two vertices add nothing.
    pub fn push_strip(&mut self, strip: &[FiberLineVertex]) {
        if strip.len() < 2 {
            return;
        }
        if !self.indices.is_empty() {
            self.indices.push(RESTART);
        }
        let first = self.vertices.len() as u32;
        self.indices.extend(first..first + strip.len() as u32);
        self.vertices.extend_from_slice(strip);
        self.segments += strip.len() as u64 - 1;
    }

    pub fn clear(&mut self) {
        self.vertices.clear();
        self.indices.clear();
        self.segments = 0;
    }

    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }
}

/// The `(first, count)` index ranges of the draws of `n` strip indices: at most `max` each,
/// consecutive ranges sharing one index so that every segment is drawn exactly once.
pub fn strip_draws(n: usize, max: usize) -> Vec<(usize, usize)> {
    let max = max.max(2);
    let mut out = Vec::new();
    let mut at = 0;
    while at + 1 < n {
        let count = max.min(n - at);
        out.push((at, count));
        at += count - 1;
    }
    out
}

/// Compile the reference pass: `render/lines.vert.glsl` with the yarn pass's geometry and
/// fragment stages, able to draw `--pbr` and environment light too.
pub fn lines_program(gl: &Arc<glow::Context>) -> Result<Program, GlError> {
    lines_program_with(gl, YarnFeatures::ALL)
}

/// [`lines_program`], with only the `features` asked for compiled in
/// ([`crate::yarn_renderer::YarnFeatures`]; the exact pass draws no halo whatever `halo` is).
pub fn lines_program_with(
    gl: &Arc<glow::Context>,
    features: YarnFeatures,
) -> Result<Program, GlError> {
    let stages = [
        (Stage::Vertex, "render/lines.vert.glsl"),
        (Stage::Geometry, "render/yarn.geom.glsl"),
        (Stage::Fragment, "render/yarn.frag.glsl"),
    ];
    let defines = features
        .defines()
        .float("LINES_OFFSET_RANGE", OFFSET_RANGE)
        .float("LINES_YARN_OFFSET_RANGE", YARN_OFFSET_RANGE);
    Program::with_sources(gl, &yarn_sources(), &stages, &defines, None)
}

/// The shadow maps of one frame, filled by the depth-only pass: the light's map, or under an
/// environment one layer per environment light.
pub struct FiberShadow {
    /// One view per light (one for the classic light).
    pub views: Vec<LightView>,
    maps: ShadowMaps,
    /// Depth bias in world units: a yarn radius, as in the real-time pass.
    bias_world: f32,
    resolution: u32,
}

enum ShadowMaps {
    Light(ShadowMap),
    Environment(ShadowMapArray),
}

impl FiberShadow {
    /// Bind light `i`'s map (its layer) as the framebuffer.
    fn bind(&self, gl: &glow::Context, i: usize) -> Result<(), GlError> {
        match &self.maps {
            // SAFETY: binding a framebuffer this shadow map owns.
            ShadowMaps::Light(m) => unsafe { gl.bind_framebuffer(glow::FRAMEBUFFER, Some(m.fbo)) },
            ShadowMaps::Environment(a) => a.bind_layer(i as u32)?,
        }
        Ok(())
    }
}

/// The ambient table uploaded for the environment: its texture and yarn radius (yarn units).
struct AmbientTexture {
    texture: glow::Texture,
    yarn_radius: f32,
}

/// GPU objects of the reference pass: the program, the streaming buffers, the yarn block and
/// the per-curve colours.
pub struct FiberLines {
    gl: Arc<glow::Context>,
    pub program: Program,
    vao: glow::VertexArray,
    /// Vertex, index and uniform buffers.
    buffers: [glow::Buffer; 3],
    colors: glow::Texture,
    block: YarnBlock,
    /// The cloth's bounding box (the shadow map encloses it).
    bounds: (Vec3, Vec3),
    ambient: Option<AmbientTexture>,
}

/// sRGB8 texels of one colour per curve, cycling through `colors` (sRGB, 0..1).
fn palette(colors: &[[f32; 3]], curves: usize) -> Vec<u8> {
    (0..curves.max(1))
        .flat_map(|i| {
            let c = colors
                .get(i % colors.len().max(1))
                .copied()
                .unwrap_or([0.8, 0.5, 0.2]);
            [c[0], c[1], c[2], 1.0].map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        })
        .collect()
}

/// The vertex array of the 56-byte [`FiberLineVertex`] layout over `vbo`, indexed by `ebo`.
fn vertex_array(
    gl: &glow::Context,
    vbo: glow::Buffer,
    ebo: glow::Buffer,
) -> Result<glow::VertexArray, GlError> {
    // SAFETY: object creation on the current context; the attribute offsets 0, 16, 24, 28, 32,
    // 40, 48 and the stride 56 are those of the `repr(C)` vertex (its size is asserted above).
    unsafe {
        let vao = create_vertex_array(gl)?;
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
        let attributes = [
            (4, glow::FLOAT, false, 0),
            (4, glow::SHORT, true, 16),
            (4, glow::UNSIGNED_BYTE, false, 24),
            (1, glow::FLOAT, false, 28),
            (4, glow::SHORT, true, 32),
            (4, glow::SHORT, true, 40),
            (4, glow::SHORT, true, 48),
        ];
        let stride = std::mem::size_of::<FiberLineVertex>() as i32;
        for (location, (size, ty, normalized, offset)) in attributes.into_iter().enumerate() {
            gl.enable_vertex_attrib_array(location as u32);
            gl.vertex_attrib_pointer_f32(location as u32, size, ty, normalized, stride, offset);
        }
        gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ebo));
        gl.bind_vertex_array(None);
        Ok(vao)
    }
}

/// A one-row `SRGB8_ALPHA8` texture of `texels` (RGBA8), nearest filtering.
fn colors_texture(gl: &glow::Context, texels: &[u8]) -> Result<glow::Texture, GlError> {
    // SAFETY: object creation and an upload of `texels.len() / 4` texels on the current context.
    unsafe {
        let t = gl.create_texture().map_err(|message| GlError::Create {
            what: "texture",
            message,
        })?;
        gl.bind_texture(glow::TEXTURE_2D, Some(t));
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
        let (internal, w) = (glow::SRGB8_ALPHA8 as i32, (texels.len() / 4) as i32);
        let data = Some(texels);
        gl.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            internal,
            w,
            1,
            0,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            data,
        );
        for p in [glow::TEXTURE_MIN_FILTER, glow::TEXTURE_MAG_FILTER] {
            gl.tex_parameter_i32(glow::TEXTURE_2D, p, glow::NEAREST as i32);
        }
        gl.bind_texture(glow::TEXTURE_2D, None);
        Ok(t)
    }
}

impl FiberLines {
    /// Set up the pass for `cloth` with per-curve colours (sRGB, cycled like the yarn pass's).
    pub fn new(
        gl: &Arc<glow::Context>,
        cloth: &Cloth,
        colors: &[[f32; 3]],
        program: Program,
    ) -> Result<FiberLines, GlError> {
        let block = YarnBlock::new(cloth);
        let buffers = [create_buffer(gl)?, create_buffer(gl)?, create_buffer(gl)?];
        // From here on the pass owns its objects: a later error drops (and deletes) them.
        let pass = FiberLines {
            gl: gl.clone(),
            vao: vertex_array(gl, buffers[0], buffers[1])?,
            colors: colors_texture(gl, &palette(colors, cloth.curves.len()))?,
            program,
            buffers,
            block,
            bounds: crate::frame::cloth_bounds(cloth),
            ambient: None,
        };
        // SAFETY: uploading the yarn block into the pass's own uniform buffer.
        unsafe {
            gl.bind_buffer(glow::UNIFORM_BUFFER, Some(buffers[2]));
            let bytes = bytemuck::bytes_of(&pass.block);
            gl.buffer_data_u8_slice(glow::UNIFORM_BUFFER, bytes, glow::STATIC_DRAW);
            gl.bind_buffer(glow::UNIFORM_BUFFER, None);
        }
        pass.program.bind_uniform_block("YarnBlock", 0)?;
        crate::check_gl_error(gl, "setting up the fiber lines pass")?;
        Ok(pass)
    }

    fn set(&self, name: &str, v: impl Into<crate::UniformValue>) -> Result<(), GlError> {
        self.program.set_uniform_if_used(name, v)
    }

    fn set_view(&self, clip_from_world: glam::Mat4, eye: Vec3, ppu: f32) -> Result<(), GlError> {
        self.program.bind();
        self.set("clip_from_world", clip_from_world)?;
        self.set("camera_position", eye)?;
        self.set("pixels_per_unit_at_1", ppu)
    }

    /// Upload the cloth's ambient table (read under an environment, as in the yarn pass).
    pub fn set_ambient_table(&mut self, t: AmbientImage) -> Result<(), GlError> {
        let texture = ambient_texture(&self.gl, &t)?;
        if let Some(old) = self.ambient.take() {
            // SAFETY: deleting a texture this pass owns, on its context.
            unsafe { self.gl.delete_texture(old.texture) };
        }
        self.ambient = Some(AmbientTexture {
            texture,
            yarn_radius: t.yarn_radius,
        });
        Ok(())
    }

    /// The shading uniforms the yarn pass sets (LOD, culling and the core texture do not
    /// apply), the environment's when `s.environment` is on, and the textures they sample.
    fn set_shading(&self, s: &RenderSettings, shadow: Option<&FiberShadow>) -> Result<(), GlError> {
        let flag = |b: bool| b as i32;
        crate::yarn_renderer::set_shading_uniforms(&self.program, s)?;
        self.program
            .set_uniform_if_used("pbr_ply_density", self.block.ply_optical_density())?;
        self.set("depth_only", 0)?;
        let light_map = shadow.and_then(|sh| match &sh.maps {
            ShadowMaps::Light(m) => Some((sh, m)),
            ShadowMaps::Environment(_) => None,
        });
        self.set("shadows_enabled", flag(light_map.is_some()))?;
        if let Some((sh, m)) = light_map {
            self.set("shadow_from_world", sh.views[0].shadow_from_world())?;
            self.set("shadow_bias", sh.bias_world / sh.views[0].depth_range)?;
            self.set("shadow_texel", 1.0 / m.resolution as f32)?;
        }
        let env_maps = shadow.and_then(|sh| match &sh.maps {
            ShadowMaps::Environment(a) => Some((sh, a)),
            ShadowMaps::Light(_) => None,
        });
        if let Some(env) = s.environment.as_ref() {
            let (views, bias, res) = env_maps.map_or((&[][..], 0.0, 1), |(sh, _)| {
                (&sh.views[..], sh.bias_world, sh.resolution)
            });
            let radius = self.ambient.as_ref().map(|a| a.yarn_radius);
            set_env_uniforms(&self.program, env, views, bias, res, radius)?;
        }
        // Units 1 and 2 stay empty: the core texture is never sampled for real fibers.
        for (unit, name) in ["curve_colors", "core_normal_depth", "core_direction_radial"]
            .iter()
            .enumerate()
        {
            self.set(name, unit as i32)?;
        }
        self.set("shadow_map", SHADOW_UNIT as i32)?;
        let depth = light_map.map(|(_, m)| m.depth);
        let env_depth = env_maps.map(|(_, a)| a.depth);
        let table = self.ambient.as_ref().map(|a| a.texture);
        // SAFETY: binding textures this frame's shadow maps and this pass own (or none) on the
        // current context.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + SHADOW_UNIT);
            self.gl.bind_texture(glow::TEXTURE_2D, depth);
            self.gl.active_texture(glow::TEXTURE0 + ENV_SHADOW_UNIT);
            self.gl.bind_texture(glow::TEXTURE_2D_ARRAY, env_depth);
            self.gl.active_texture(glow::TEXTURE0 + AMBIENT_TABLE_UNIT);
            self.gl.bind_texture(glow::TEXTURE_3D, table);
            self.gl.active_texture(glow::TEXTURE0);
        }
        Ok(())
    }

    /// Bind the program and set the view and shading uniforms of a frame; `shadow` holds the
    /// maps filled by [`FiberLines::begin_shadow`] and [`FiberLines::draw_shadow`], and the
    /// batches drawn after it.
    pub fn begin(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        s: &RenderSettings,
        shadow: Option<&FiberShadow>,
    ) -> Result<(), GlError> {
        let clip_from_world =
            camera.projection(width as f32 / height.max(1) as f32) * camera.view();
        self.set_view(
            clip_from_world,
            camera.eye,
            camera.pixels_per_unit_at_1(height),
        )?;
        self.set_shading(s, shadow)
    }

    /// Start the depth-only pass: the new shadow maps, cleared, of the light, or under an
    /// environment (`s.environment`) of each of its lights, seen over the cloth's bounding
    /// sphere as the yarn pass sees them. Draw every batch with [`FiberLines::draw_shadow`],
    /// then bind the frame's target again and call [`FiberLines::begin`] with the maps.
    pub fn begin_shadow(&self, s: &RenderSettings) -> Result<FiberShadow, GlError> {
        let res = s.shadow_resolution.clamp(64, 8192);
        let directions: Vec<Vec3> = match s.environment.as_ref() {
            Some(env) => env
                .lights
                .iter()
                .take(fibra_light::MAX_LIGHTS)
                .map(|l| l.direction)
                .collect(),
            None => vec![s.light_direction],
        };
        let maps = match s.environment {
            Some(_) => ShadowMaps::Environment(ShadowMapArray::new(
                &self.gl,
                res,
                directions.len() as u32,
            )?),
            None => ShadowMaps::Light(ShadowMap::new(&self.gl, res)?),
        };
        let (lo, hi) = self.bounds;
        let b = &self.block;
        let reach = 3.0 * (b.ply_radius + b.ply_half_width) * b.yarn_scale;
        let radius = 0.5 * (hi - lo).length() + reach;
        let views = directions
            .iter()
            .map(|d| LightView::new((lo + hi) * 0.5, radius, *d, res))
            .collect();
        let sh = FiberShadow {
            views,
            maps,
            bias_world: 2.0 * b.yarn_half_width * b.yarn_scale,
            resolution: res,
        };
        for i in 0..sh.views.len() {
            sh.bind(&self.gl, i)?;
            // SAFETY: clears the map's own framebuffer (bound just above).
            unsafe {
                self.gl.viewport(0, 0, res as i32, res as i32);
                self.gl.clear(glow::DEPTH_BUFFER_BIT);
            }
        }
        let no_env = RenderSettings {
            environment: None,
            ..s.clone()
        };
        self.program.bind();
        self.set_shading(&no_env, None)?;
        self.set("depth_only", 1)?;
        Ok(sh)
    }

    /// Draw `batch`, depth only, into every map of `sh` (after [`FiberLines::begin_shadow`]).
    pub fn draw_shadow(&self, sh: &FiberShadow, batch: &FiberLineBatch) -> Result<(), GlError> {
        for (i, light) in sh.views.iter().enumerate() {
            sh.bind(&self.gl, i)?;
            // SAFETY: the map's framebuffer is bound; its viewport is the map.
            unsafe {
                self.gl
                    .viewport(0, 0, sh.resolution as i32, sh.resolution as i32)
            };
            self.set_view(
                light.clip_from_world,
                light.camera_position,
                light.pixels_per_unit_at_1,
            )?;
            self.draw(batch)?;
        }
        Ok(())
    }

    /// Upload `batch` and draw it into the bound framebuffer (after [`FiberLines::begin`]).
    pub fn draw(&self, batch: &FiberLineBatch) -> Result<(), GlError> {
        if batch.indices.len() < 2 {
            return Ok(());
        }
        let gl = &*self.gl;
        // SAFETY: uploads and draws with objects owned by self on the current context; every
        // index is below the vertex count or the restart index, and the ranges lie inside the
        // index buffer (strip_draws covers 0..len).
        unsafe {
            gl.bind_vertex_array(Some(self.vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.buffers[0]));
            let v: &[u8] = bytemuck::cast_slice(&batch.vertices);
            gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, v, glow::STREAM_DRAW);
            let i: &[u8] = bytemuck::cast_slice(&batch.indices);
            gl.buffer_data_u8_slice(glow::ELEMENT_ARRAY_BUFFER, i, glow::STREAM_DRAW);
            gl.bind_buffer_base(glow::UNIFORM_BUFFER, 0, Some(self.buffers[2]));
            gl.active_texture(glow::TEXTURE0);
            gl.bind_texture(glow::TEXTURE_2D, Some(self.colors));
            gl.enable(glow::DEPTH_TEST);
            gl.enable(glow::PRIMITIVE_RESTART_FIXED_INDEX);
            for (first, count) in strip_draws(batch.indices.len(), MAX_INDICES_PER_DRAW) {
                gl.draw_elements(
                    glow::LINE_STRIP,
                    count as i32,
                    glow::UNSIGNED_INT,
                    (first * 4) as i32,
                );
            }
            gl.disable(glow::PRIMITIVE_RESTART_FIXED_INDEX);
            gl.bind_vertex_array(None);
        }
        crate::check_gl_error(gl, "drawing the fiber lines pass")
    }
}

impl Drop for FiberLines {
    fn drop(&mut self) {
        // SAFETY: deleting objects this pass created, on their context.
        unsafe {
            self.gl.delete_vertex_array(self.vao);
            for b in self.buffers {
                self.gl.delete_buffer(b);
            }
            self.gl.delete_texture(self.colors);
            if let Some(a) = &self.ambient {
                self.gl.delete_texture(a.texture);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32) -> FiberLineVertex {
        FiberLineVertex::new(
            Vec3::new(x, 0.0, 0.0),
            x,
            Vec3::X,
            KIND_REGULAR,
            0,
            Vec3::Y * 0.5,
            0,
        )
    }

    #[test]
    fn strips_are_joined_with_restarts() {
        let mut b = FiberLineBatch::default();
        b.push_strip(&[v(0.0), v(1.0), v(2.0)]);
        b.push_strip(&[v(5.0)]);
        b.push_strip(&[v(3.0), v(4.0)]);
        assert_eq!(b.indices, vec![0, 1, 2, RESTART, 3, 4]);
        assert_eq!((b.vertices.len(), b.segments), (5, 3));
        b.clear();
        assert!(b.is_empty() && b.indices.is_empty() && b.segments == 0);
    }

    #[test]
    fn vertex_packs_tangent_kind_and_radial() {
        let off = Vec3::new(1.7, 0.0, 0.0);
        let p = FiberLineVertex::new(Vec3::ONE, 2.0, Vec3::new(0.0, 3.0, 4.0), 3, 1, off, 9);
        assert_eq!(p.tangent, [0, 19660, 26214, 0]);
        assert_eq!(p.info, [3, 1, 255, 0]);
        assert_eq!((p.z, p.curve), (2.0, 9.0));
        assert_eq!(
            p.offset,
            [(1.7 / OFFSET_RANGE * 32767.0f32).round() as i16, 0, 0, 0]
        );
        let q = FiberLineVertex::new(Vec3::ZERO, 0.0, Vec3::X, 1, 0, Vec3::new(0.3, 0.4, 0.0), 0);
        assert_eq!(q.info[2], 128);
        let far =
            FiberLineVertex::new(Vec3::ZERO, 0.0, Vec3::X, 3, 0, Vec3::new(0.0, -9.0, 0.0), 0);
        assert_eq!(
            far.offset,
            [0, -32767, 0, 0],
            "far hairs keep their direction"
        );
        let nan = FiberLineVertex::new(Vec3::ZERO, 0.0, Vec3::X, 1, 0, Vec3::NAN, 0);
        assert_eq!((nan.info[2], nan.offset), (0, [0; 4]));
    }

    #[test]
    fn yarn_frame_packs_offset_and_axis_tangent() {
        let p = v(0.0);
        assert_eq!(
            (p.yarn_offset, p.yarn_tangent),
            ([0; 4], p.tangent),
            "on the axis"
        );
        let q = p.with_yarn_frame(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 0.0, 5.0));
        let two = (2.0 / YARN_OFFSET_RANGE * 32767.0f32).round() as i16;
        assert_eq!(q.yarn_offset, [0, two, 0, 0]);
        assert_eq!(q.yarn_tangent, [0, 0, 32767, 0]);
        assert_eq!(
            (q.position, q.tangent, q.offset),
            (p.position, p.tangent, p.offset)
        );
        let far = p.with_yarn_frame(Vec3::new(-100.0, 0.0, 0.0), Vec3::ZERO);
        assert_eq!(
            far.yarn_offset,
            [-32767, 0, 0, 0],
            "far hairs keep their direction"
        );
        assert_eq!(
            far.yarn_tangent, p.tangent,
            "no axis: the fiber's own tangent"
        );
        let nan = p.with_yarn_frame(Vec3::NAN, Vec3::X);
        assert_eq!(nan.yarn_offset, [0; 4]);
    }

    #[test]
    fn split_draws_share_one_index_and_cover_every_segment() {
        for (n, max) in [(0, 4), (1, 4), (2, 4), (10, 4), (9, 4), (100, 2), (7, 100)] {
            let draws = strip_draws(n, max);
            let segs: usize = draws.iter().map(|(_, c)| c - 1).sum();
            assert_eq!(segs, n.saturating_sub(1), "{n} {max}: {draws:?}");
            assert!(draws.iter().all(|&(f, c)| c <= max && f + c <= n && c >= 2));
            for w in draws.windows(2) {
                assert_eq!(w[0].0 + w[0].1 - 1, w[1].0);
            }
        }
    }

    #[test]
    fn palette_cycles_colours() {
        let p = palette(&[[1.0, 0.0, 0.0], [0.0, 0.5, 1.0]], 3);
        assert_eq!(p, vec![255, 0, 0, 255, 0, 128, 255, 255, 255, 0, 0, 255]);
    }
}
