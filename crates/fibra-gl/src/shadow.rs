//! Shadow map of a directional light (Wu & Yuksel 2017's first shadow component).
//!
//! How it works: the yarn pass itself is drawn once more, depth only, from the light: an
//! orthographic view along the light direction that encloses the cloth's bounding sphere. The
//! geometry stage turns ribbons toward `camera_position`, so for this pass it is put far out
//! along the light direction (ribbons face the light), and `pixels_per_unit_at_1` is scaled so
//! that the level of detail follows the shadow map's own texel size. The fragment stage of the
//! main pass compares each fragment's light-space depth against the map with a 3×3 PCF
//! (`render/shadow.glsl`). The depth bias is a yarn radius: a yarn does not shadow itself
//! through the map (that is the self-shadow term's job), only other yarns do.

use crate::GlError;
use glam::{Mat4, Vec3};
use glow::HasContext;
use std::sync::Arc;

/// A depth texture and its framebuffer.
pub struct ShadowMap {
    gl: Arc<glow::Context>,
    pub fbo: glow::Framebuffer,
    pub depth: glow::Texture,
    pub resolution: u32,
}

/// The view of a directional light over a bounding sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightView {
    pub clip_from_world: Mat4,
    /// Far out along the light direction: where ribbons turn to.
    pub camera_position: Vec3,
    pub pixels_per_unit_at_1: f32,
    /// World units per unit of stored depth (for the bias).
    pub depth_range: f32,
}

impl LightView {
    /// Light `toward_light` (unit, pointing at the light) over the sphere `center`, `radius`,
    /// rendered into a map of `resolution`².
    pub fn new(center: Vec3, radius: f32, toward_light: Vec3, resolution: u32) -> LightView {
        let l = toward_light.normalize_or_zero();
        let l = if l == Vec3::ZERO { Vec3::Z } else { l };
        let up = if l.cross(Vec3::Y).length() > 1e-3 {
            Vec3::Y
        } else {
            Vec3::X
        };
        let eye = center + l * (2.0 * radius);
        let view = Mat4::look_at_rh(eye, center, up);
        let proj = Mat4::orthographic_rh_gl(-radius, radius, -radius, radius, 0.0, 4.0 * radius);
        let far = 1000.0 * radius;
        LightView {
            clip_from_world: proj * view,
            camera_position: center + l * far,
            pixels_per_unit_at_1: resolution as f32 / (2.0 * radius) * far,
            depth_range: 4.0 * radius,
        }
    }

    /// World → shadow-map texture coordinates and depth, all in [0, 1].
    pub fn shadow_from_world(&self) -> Mat4 {
        Mat4::from_translation(Vec3::splat(0.5))
            * Mat4::from_scale(Vec3::splat(0.5))
            * self.clip_from_world
    }
}

impl ShadowMap {
    pub fn new(gl: &Arc<glow::Context>, resolution: u32) -> Result<ShadowMap, GlError> {
        let create = |what: &'static str| move |message: String| GlError::Create { what, message };
        // SAFETY: object creation and setup on the current context; deleted on drop.
        unsafe {
            let depth = gl.create_texture().map_err(create("shadow map"))?;
            gl.bind_texture(glow::TEXTURE_2D, Some(depth));
            let r = resolution as i32;
            gl.tex_storage_2d(glow::TEXTURE_2D, 1, glow::DEPTH_COMPONENT32F, r, r);
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MIN_FILTER,
                glow::LINEAR as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MAG_FILTER,
                glow::LINEAR as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_WRAP_S,
                glow::CLAMP_TO_BORDER as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_WRAP_T,
                glow::CLAMP_TO_BORDER as i32,
            );
            gl.tex_parameter_f32_slice(glow::TEXTURE_2D, glow::TEXTURE_BORDER_COLOR, &[1.0; 4]);
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_COMPARE_MODE,
                glow::COMPARE_REF_TO_TEXTURE as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_COMPARE_FUNC,
                glow::LEQUAL as i32,
            );
            gl.bind_texture(glow::TEXTURE_2D, None);
            let fbo = gl
                .create_framebuffer()
                .map_err(create("shadow framebuffer"))?;
            // The check binds the map's framebuffer: the caller's binding is put back.
            let previous = gl.get_parameter_i32(glow::DRAW_FRAMEBUFFER_BINDING);
            let previous = std::num::NonZeroU32::new(previous as u32).map(glow::NativeFramebuffer);
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
            gl.framebuffer_texture_2d(
                glow::FRAMEBUFFER,
                glow::DEPTH_ATTACHMENT,
                glow::TEXTURE_2D,
                Some(depth),
                0,
            );
            gl.draw_buffers(&[glow::NONE]);
            gl.read_buffer(glow::NONE);
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, previous);
            if status != glow::FRAMEBUFFER_COMPLETE {
                gl.delete_framebuffer(fbo);
                gl.delete_texture(depth);
                return Err(GlError::Create {
                    what: "shadow framebuffer",
                    message: format!("incomplete: 0x{status:x}"),
                });
            }
            Ok(ShadowMap {
                gl: gl.clone(),
                fbo,
                depth,
                resolution,
            })
        }
    }

    /// Bytes the map holds on the GPU.
    pub fn gpu_bytes(&self) -> usize {
        (self.resolution as usize).pow(2) * 4
    }
}

/// Depth maps of up to [`fibra_light::MAX_LIGHTS`] lights in one 2D array texture (one layer
/// a light; the environment lights' maps), and the framebuffer that renders into a layer.
pub struct ShadowMapArray {
    gl: Arc<glow::Context>,
    pub fbo: glow::Framebuffer,
    pub depth: glow::Texture,
    pub resolution: u32,
    pub layers: u32,
}

impl ShadowMapArray {
    pub fn new(
        gl: &Arc<glow::Context>,
        resolution: u32,
        layers: u32,
    ) -> Result<ShadowMapArray, GlError> {
        let create = |what: &'static str| move |message: String| GlError::Create { what, message };
        let layers = layers.max(1);
        // SAFETY: object creation and setup on the current context; deleted on drop.
        unsafe {
            let depth = gl.create_texture().map_err(create("shadow map array"))?;
            let t = glow::TEXTURE_2D_ARRAY;
            gl.bind_texture(t, Some(depth));
            let r = resolution as i32;
            gl.tex_storage_3d(t, 1, glow::DEPTH_COMPONENT32F, r, r, layers as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_MIN_FILTER, glow::LINEAR as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_MAG_FILTER, glow::LINEAR as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_WRAP_S, glow::CLAMP_TO_BORDER as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_WRAP_T, glow::CLAMP_TO_BORDER as i32);
            gl.tex_parameter_f32_slice(t, glow::TEXTURE_BORDER_COLOR, &[1.0; 4]);
            gl.tex_parameter_i32(
                t,
                glow::TEXTURE_COMPARE_MODE,
                glow::COMPARE_REF_TO_TEXTURE as i32,
            );
            gl.tex_parameter_i32(t, glow::TEXTURE_COMPARE_FUNC, glow::LEQUAL as i32);
            gl.bind_texture(t, None);
            let fbo = gl
                .create_framebuffer()
                .map_err(create("shadow array framebuffer"))?;
            let map = ShadowMapArray {
                gl: gl.clone(),
                fbo,
                depth,
                resolution,
                layers,
            };
            // The check binds the map's framebuffer: the caller's binding is put back.
            let previous = gl.get_parameter_i32(glow::DRAW_FRAMEBUFFER_BINDING);
            let checked = map.bind_layer(0);
            let fb = std::num::NonZeroU32::new(previous as u32).map(glow::NativeFramebuffer);
            gl.bind_framebuffer(glow::FRAMEBUFFER, fb);
            checked?;
            Ok(map)
        }
    }

    /// Binds the framebuffer with layer `layer` as its depth attachment.
    pub fn bind_layer(&self, layer: u32) -> Result<(), GlError> {
        let gl = &self.gl;
        // SAFETY: binds objects this array owns on their context.
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.fbo));
            gl.framebuffer_texture_layer(
                glow::FRAMEBUFFER,
                glow::DEPTH_ATTACHMENT,
                Some(self.depth),
                0,
                layer.min(self.layers - 1) as i32,
            );
            gl.draw_buffers(&[glow::NONE]);
            gl.read_buffer(glow::NONE);
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(GlError::Create {
                    what: "shadow array framebuffer",
                    message: format!("incomplete: 0x{status:x}"),
                });
            }
        }
        Ok(())
    }

    /// Bytes the maps hold on the GPU.
    pub fn gpu_bytes(&self) -> usize {
        (self.resolution as usize).pow(2) * 4 * self.layers as usize
    }
}

impl Drop for ShadowMapArray {
    fn drop(&mut self) {
        // SAFETY: deleting objects this array created, on their context.
        unsafe {
            self.gl.delete_framebuffer(self.fbo);
            self.gl.delete_texture(self.depth);
        }
    }
}

impl Drop for ShadowMap {
    fn drop(&mut self) {
        // SAFETY: deleting objects this map created, on their context.
        unsafe {
            self.gl.delete_framebuffer(self.fbo);
            self.gl.delete_texture(self.depth);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_light_view_encloses_the_sphere() {
        let v = LightView::new(
            Vec3::new(1.0, 2.0, 3.0),
            2.0,
            Vec3::new(0.3, 0.8, 0.5),
            1024,
        );
        let m = v.shadow_from_world();
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            let p = m.project_point3(Vec3::new(1.0, 2.0, 3.0) + 1.99 * d);
            assert!(p.min_element() >= 0.0 && p.max_element() <= 1.0, "{d}: {p}");
        }
        // Points nearer the light have smaller depth.
        let near =
            m.project_point3(Vec3::new(1.0, 2.0, 3.0) + Vec3::new(0.3, 0.8, 0.5).normalize());
        let far = m.project_point3(Vec3::new(1.0, 2.0, 3.0) - Vec3::new(0.3, 0.8, 0.5).normalize());
        assert!(near.z < far.z);
    }
}
