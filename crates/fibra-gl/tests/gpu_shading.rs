//! The shading helpers of shaders/render/shading.glsl evaluated on the GPU (transform
//! feedback) against a CPU integration of what they stand for.

#![allow(clippy::unwrap_used)]

mod common;

use common::context;
use fibra_gl::shader_source::ShaderSources;
use fibra_gl::yarn_renderer::yarn_defines;
use fibra_gl::{capture_transform_feedback, CapturePrimitive, Program, Stage};
use glam::Vec3;
use glow::HasContext;

/// One vertex per case: the fiber tangent, the light and the camera directions in, the GPU's
/// `fiber_diffuse_mean` out.
const VERTEX: &str = r#"#version 450 core
#include "render/shading.glsl"
layout(location = 0) in vec3 t_in;
layout(location = 1) in vec3 l_in;
layout(location = 2) in vec3 v_in;
out float mean_out;
void main() {
    mean_out = fiber_diffuse_mean(normalize(t_in), normalize(l_in), normalize(v_in));
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
"#;

/// max(N·L, 0) averaged over the visible width of a fiber: N(v) = S·v + W·√(1 − v²), v
/// uniform in [−1, 1], W the camera direction across the fiber, S = T × W (the real fiber
/// ribbon's normal in yarn.frag.glsl), by the midpoint rule.
fn mean_by_integration(t: Vec3, l: Vec3, v: Vec3) -> f32 {
    let w = (v - v.dot(t) * t).normalize();
    let s = t.cross(w);
    let n = 20_000;
    let sum: f64 = (0..n)
        .map(|i| {
            let x = -1.0 + (2 * i + 1) as f32 / n as f32;
            let normal = s * x + w * (1.0 - x * x).max(0.0).sqrt();
            f64::from(normal.dot(l).max(0.0))
        })
        .sum();
    (sum / n as f64) as f32
}

#[test]
fn fiber_diffuse_mean_is_the_lambert_term_averaged_over_a_fiber_width() {
    let Some((_ctx, gl)) = context() else { return };
    let mut sources = ShaderSources::embedded();
    sources.insert("test/diffuse_mean.vert.glsl", VERTEX);
    let program = Program::with_sources(
        &gl,
        &sources,
        &[(Stage::Vertex, "test/diffuse_mean.vert.glsl")],
        &yarn_defines(),
        Some(&["mean_out"]),
    )
    .unwrap();
    // Cases from a fixed pseudo-random sequence: lights in front of, beside and behind the
    // fiber's visible side, tangents at every angle to the camera.
    let mut state = 0x2545_f491_u32;
    let mut unit = || loop {
        let mut c = [0.0f32; 3];
        for x in &mut c {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            *x = state as f32 / u32::MAX as f32 * 2.0 - 1.0;
        }
        let p = Vec3::from(c);
        if (0.1..1.0).contains(&p.length()) {
            return p.normalize();
        }
    };
    let mut cases: Vec<[Vec3; 3]> = (0..200).map(|_| [unit(), unit(), unit()]).collect();
    // Light behind the camera, beside the fiber, and straight behind it.
    let (t, v) = (Vec3::X, Vec3::Z);
    cases.extend([[t, v, v], [t, Vec3::Y, v], [t, -v, v]]);
    cases.retain(|[t, _, v]| t.cross(*v).length() > 0.05);
    let data: Vec<f32> = cases
        .iter()
        .flat_map(|c| c.iter().flat_map(|x| x.to_array()))
        .collect();
    // SAFETY: a fresh VAO and buffer on the current context, deleted below; the attribute
    // layout matches `data` (three vec3 per vertex).
    let (vao, buffer) = unsafe {
        let vao = gl.create_vertex_array().unwrap();
        let buffer = gl.create_buffer().unwrap();
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(buffer));
        gl.buffer_data_u8_slice(
            glow::ARRAY_BUFFER,
            bytemuck::cast_slice(&data),
            glow::STATIC_DRAW,
        );
        for i in 0..3 {
            gl.enable_vertex_attrib_array(i);
            gl.vertex_attrib_pointer_f32(i, 3, glow::FLOAT, false, 36, 12 * i as i32);
        }
        (vao, buffer)
    };
    let out =
        capture_transform_feedback(&program, CapturePrimitive::Points, 1, cases.len(), |gl| {
            // SAFETY: the VAO above is bound and holds cases.len() vertices.
            unsafe { gl.draw_arrays(glow::POINTS, 0, cases.len() as i32) }
        })
        .unwrap();
    // SAFETY: the objects were created above on this context.
    unsafe {
        gl.delete_buffer(buffer);
        gl.delete_vertex_array(vao);
    }
    assert_eq!(out.len(), cases.len());
    for (got, [t, l, v]) in out.iter().zip(&cases) {
        let want = mean_by_integration(*t, *l, *v);
        assert!(
            (got - want).abs() < 2e-3,
            "T {t} L {l} V {v}: GPU {got} vs integration {want}"
        );
    }
    let n = cases.len();
    // π/4 for a light behind the camera, 1/4 from the side, 0 from behind.
    assert!(
        (out[n - 3] - std::f32::consts::FRAC_PI_4).abs() < 1e-4,
        "{}",
        out[n - 3]
    );
    assert!((out[n - 2] - 0.25).abs() < 1e-4, "{}", out[n - 2]);
    assert!(out[n - 1].abs() < 1e-5, "{}", out[n - 1]);
}
