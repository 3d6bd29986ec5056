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

/// One vertex per case: σ_a (RGB), sin θ_o, a position q in the ply and a tangent in; the
/// GPU's `fiber_albedos`, `fiber_backscatter`, `fiber_ambient` and `ply_sky_visibility` out.
const ALBEDO_VERTEX: &str = r#"#version 450 core
#include "render/shading.glsl"
layout(location = 0) in vec3 sigma_in;
layout(location = 1) in float sin_o_in;
layout(location = 2) in vec3 q_in;
layout(location = 3) in vec3 t_in;
out vec3 albedo_out;
out vec3 back_out;
out vec3 between_out;
out float visibility_out;
out vec3 ambient_out;
void main() {
    fiber_albedos(sigma_in, sin_o_in, albedo_out, back_out);
    between_out = fiber_backscatter(albedo_out, back_out);
    visibility_out = ply_sky_visibility(q_in, normalize(t_in), 1.2);
    ambient_out = fiber_ambient(albedo_out, visibility_out);
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
"#;

/// self_shadow's Beer-Lambert transmittance (density `sigma` per ply radius) through the unit
/// circular ply from q, averaged over the sphere of directions, by a fine grid uniform in
/// cos θ about the fiber and in azimuth.
fn sky_visibility_by_integration(q: Vec3, t: Vec3, sigma: f32) -> f32 {
    let b1 = t.any_orthonormal_vector();
    let b2 = t.cross(b1);
    let (nc, np) = (200, 200);
    let mut sum = 0.0f64;
    for i in 0..nc {
        let c = -1.0 + (2 * i + 1) as f32 / nc as f32;
        let s = (1.0 - c * c).sqrt();
        for j in 0..np {
            let phi = std::f32::consts::TAU * (j as f32 + 0.5) / np as f32;
            let w = (b1 * phi.cos() + b2 * phi.sin()) * s + t * c;
            let lp = w - w.dot(t) * t;
            let len = lp.length();
            let tr = if len < 1e-4 {
                (-sigma * 4.0).exp()
            } else {
                let lh = lp / len;
                let d = q.dot(lh);
                let chord = -d + (d * d + 1.0 - q.dot(q).min(1.0)).max(0.0).sqrt();
                (-sigma * (chord / len).min(4.0)).exp()
            };
            sum += f64::from(tr);
        }
    }
    (sum / (nc * np) as f64) as f32
}

#[test]
fn fiber_albedos_and_the_surround_match_the_cpu_integrations() {
    use fibra_model::material::{
        fiber_albedos, fiber_albedos_at, fiber_ambient, fiber_backscatter, FiberMaterial,
    };
    let Some((_ctx, gl)) = context() else { return };
    let mut sources = ShaderSources::embedded();
    sources.insert("test/fiber_albedo.vert.glsl", ALBEDO_VERTEX);
    let program = Program::with_sources(
        &gl,
        &sources,
        &[(Stage::Vertex, "test/fiber_albedo.vert.glsl")],
        &yarn_defines(),
        Some(&[
            "albedo_out",
            "back_out",
            "between_out",
            "visibility_out",
            "ambient_out",
        ]),
    )
    .unwrap();
    let material = FiberMaterial::for_yarn("silk1").shading();
    fibra_gl::yarn_renderer::set_fiber_uniforms(&program, &material).unwrap();
    // (σ_a, sin θ_o, q in the ply, tangent): clear to dark fibers, seen across and along.
    let cases: Vec<([f32; 3], f32, Vec3, Vec3)> = vec![
        ([0.0, 0.0, 0.0], 0.0, Vec3::ZERO, Vec3::X),
        (
            [0.0096, 0.178, 0.395],
            0.0,
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::X,
        ),
        ([0.05, 0.5, 2.0], 0.3, Vec3::new(0.0, 0.0, 0.99), Vec3::Y),
        (
            [0.2, 1.0, 4.0],
            -0.6,
            Vec3::new(0.3, 0.0, -0.4),
            Vec3::new(0.0, 0.6, 0.8),
        ),
        ([0.01, 0.1, 0.3], 0.9, Vec3::new(0.7, -0.2, 0.0), Vec3::Z),
    ];
    let data: Vec<f32> = cases
        .iter()
        .flat_map(|(s, o, q, t)| {
            let mut v = s.to_vec();
            v.push(*o);
            v.extend(q.to_array());
            v.extend(t.to_array());
            v
        })
        .collect();
    // SAFETY: a fresh VAO and buffer on the current context, deleted below; the attribute
    // layout matches `data` (vec3, float, vec3, vec3 per vertex).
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
        for (i, (size, offset)) in [(3, 0), (1, 12), (3, 16), (3, 28)].into_iter().enumerate() {
            gl.enable_vertex_attrib_array(i as u32);
            gl.vertex_attrib_pointer_f32(i as u32, size, glow::FLOAT, false, 40, offset);
        }
        (vao, buffer)
    };
    let out =
        capture_transform_feedback(&program, CapturePrimitive::Points, 13, cases.len(), |gl| {
            // SAFETY: the VAO above is bound and holds cases.len() vertices.
            unsafe { gl.draw_arrays(glow::POINTS, 0, cases.len() as i32) }
        })
        .unwrap();
    // SAFETY: the objects were created above on this context.
    unsafe {
        gl.delete_buffer(buffer);
        gl.delete_vertex_array(vao);
    }
    assert_eq!(out.len(), 13 * cases.len());
    for (o, (sigma, sin_o, q, t)) in out.chunks_exact(13).zip(&cases) {
        for c in 0..3 {
            // The GPU's quadrature against the CPU's, and against the midpoint rule in h.
            let (a, b) = fiber_albedos(sigma[c], material.eta, material.s, *sin_o);
            let n = 4000;
            let fine = (0..n).fold((0.0f64, 0.0f64), |(x, y), i| {
                let h = (i as f32 + 0.5) / n as f32;
                let (ah, bh) = fiber_albedos_at(sigma[c], material.eta, material.s, *sin_o, h);
                (x + f64::from(ah) / n as f64, y + f64::from(bh) / n as f64)
            });
            let what = format!("σ_a {sigma:?} channel {c}, sin θ_o {sin_o}");
            assert!(
                (o[c] - a).abs() < 1e-4,
                "{what}: albedo GPU {} CPU {a}",
                o[c]
            );
            assert!(
                (o[3 + c] - b).abs() < 1e-4,
                "{what}: back GPU {} CPU {b}",
                o[3 + c]
            );
            assert!(
                (f64::from(o[c]) - fine.0).abs() < 2e-3,
                "{what}: {} vs {}",
                o[c],
                fine.0
            );
            assert!(
                (f64::from(o[3 + c]) - fine.1).abs() < 2e-3,
                "{what}: {} vs {}",
                o[3 + c],
                fine.1
            );
            let between = fiber_backscatter(a, b);
            assert!(
                (o[6 + c] - between).abs() < 1e-4,
                "{what}: between {} vs {between}",
                o[6 + c]
            );
            let ambient = fiber_ambient(a, o[9]);
            assert!(
                (o[10 + c] - ambient).abs() < 1e-4,
                "{what}: ambient {} vs {ambient}",
                o[10 + c]
            );
        }
        let want = sky_visibility_by_integration(*q, t.normalize(), 1.2);
        assert!(
            (o[9] - want).abs() < 0.01,
            "q {q} T {t}: sky visibility GPU {} vs integration {want}",
            o[9]
        );
    }
    // No absorption: the albedo is 1 and the surround comes back whole.
    assert!(
        out[..3].iter().all(|a| (a - 1.0).abs() < 1e-4),
        "{:?}",
        &out[..3]
    );
    assert!(
        out[10..13].iter().all(|a| (a - 1.0).abs() < 1e-3),
        "{:?}",
        &out[10..13]
    );
}
