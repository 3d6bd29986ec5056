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

/// Runs `shader` (a vertex stage writing the float `mean_out`) once per row of `data`, whose
/// floats are the vertex attributes of the given sizes in order; the GPU's `mean_out` per row.
fn run_cases(
    gl: &std::sync::Arc<glow::Context>,
    name: &str,
    shader: &str,
    sizes: &[i32],
    data: &[f32],
) -> Vec<f32> {
    run_cases_with(gl, name, shader, sizes, data, &["mean_out"], 1, |_| ())
}

/// [`run_cases`] with the named outputs (`floats` in all per row) and a hook to set uniforms
/// on the linked program.
#[allow(clippy::too_many_arguments)]
fn run_cases_with(
    gl: &std::sync::Arc<glow::Context>,
    name: &str,
    shader: &str,
    sizes: &[i32],
    data: &[f32],
    outputs: &[&str],
    floats: usize,
    setup: impl FnOnce(&Program),
) -> Vec<f32> {
    let mut sources = ShaderSources::embedded();
    sources.insert(name, shader);
    let program = Program::with_sources(
        gl,
        &sources,
        &[(Stage::Vertex, name)],
        &yarn_defines(),
        Some(outputs),
    )
    .unwrap();
    setup(&program);
    let stride: i32 = sizes.iter().sum();
    let rows = data.len() / stride as usize;
    // SAFETY: a fresh VAO and buffer on the current context, deleted below; the attribute
    // layout matches `data` (`sizes` floats per attribute, `stride` per vertex).
    let (vao, buffer) = unsafe {
        let vao = gl.create_vertex_array().unwrap();
        let buffer = gl.create_buffer().unwrap();
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(buffer));
        gl.buffer_data_u8_slice(
            glow::ARRAY_BUFFER,
            bytemuck::cast_slice(data),
            glow::STATIC_DRAW,
        );
        let mut offset = 0;
        for (i, &n) in sizes.iter().enumerate() {
            gl.enable_vertex_attrib_array(i as u32);
            gl.vertex_attrib_pointer_f32(i as u32, n, glow::FLOAT, false, 4 * stride, 4 * offset);
            offset += n;
        }
        (vao, buffer)
    };
    let out = capture_transform_feedback(&program, CapturePrimitive::Points, floats, rows, |gl| {
        // SAFETY: the VAO above is bound and holds `rows` vertices.
        unsafe { gl.draw_arrays(glow::POINTS, 0, rows as i32) }
    })
    .unwrap();
    // SAFETY: the objects were created above on this context.
    unsafe {
        gl.delete_buffer(buffer);
        gl.delete_vertex_array(vao);
    }
    assert_eq!(out.len(), floats * rows);
    out
}

/// Unit vectors from a fixed pseudo-random sequence (xorshift32).
fn units(state: &mut u32) -> impl FnMut() -> Vec3 + '_ {
    move || loop {
        let mut c = [0.0f32; 3];
        for x in &mut c {
            *state ^= *state << 13;
            *state ^= *state >> 17;
            *state ^= *state << 5;
            *x = *state as f32 / u32::MAX as f32 * 2.0 - 1.0;
        }
        let p = Vec3::from(c);
        if (0.1..1.0).contains(&p.length()) {
            return p.normalize();
        }
    }
}

#[test]
fn fiber_diffuse_mean_is_the_lambert_term_averaged_over_a_fiber_width() {
    let Some((_ctx, gl)) = context() else { return };
    // Cases from a fixed pseudo-random sequence: lights in front of, beside and behind the
    // fiber's visible side, tangents at every angle to the camera.
    let mut state = 0x2545_f491_u32;
    let mut unit = units(&mut state);
    let mut cases: Vec<[Vec3; 3]> = (0..200).map(|_| [unit(), unit(), unit()]).collect();
    // Light behind the camera, beside the fiber, and straight behind it.
    let (t, v) = (Vec3::X, Vec3::Z);
    cases.extend([[t, v, v], [t, Vec3::Y, v], [t, -v, v]]);
    cases.retain(|[t, _, v]| t.cross(*v).length() > 0.05);
    let data: Vec<f32> = cases
        .iter()
        .flat_map(|c| c.iter().flat_map(|x| x.to_array()))
        .collect();
    let out = run_cases(
        &gl,
        "test/diffuse_mean.vert.glsl",
        VERTEX,
        &[3, 3, 3],
        &data,
    );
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

/// A vertex stage of the tilt tests: one vertex per case, the axis, light and camera
/// directions, the tilts' mean and covariance in, `mean_out` out, `main` as given.
macro_rules! tilts_vertex {
    ($main:literal) => {
        concat!(
            r#"#version 450 core
#include "render/shading.glsl"
layout(location = 0) in vec3 t_in;
layout(location = 1) in vec3 l_in;
layout(location = 2) in vec3 v_in;
layout(location = 3) in vec2 mean_in;
layout(location = 4) in vec3 cov_in;
out float mean_out;
"#,
            $main
        )
    };
}

/// `specular_over_tilts`, the closed form.
const TILTS_VERTEX: &str = tilts_vertex!(
    r#"void main() {
    mean_out = specular_over_tilts(normalize(t_in), normalize(l_in), normalize(v_in), 0.25, 0.2, tan(mean_in), cov_in);
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
"#
);

/// cylinder_specular itself averaged over tilted tangents, over a fine grid of ±4σ along the
/// tilts' principal axes weighted by the normal density (what the closed form stands for,
/// with no linearization).
const TILTS_GRID_VERTEX: &str = tilts_vertex!(
    r#"void main() {
    vec3 T = normalize(t_in), L = normalize(l_in), V = normalize(v_in);
    vec3 W = normalize(V - dot(V, T) * T);
    vec3 X = cross(W, T);
    // Principal axes of the covariance.
    float a = cov_in.x, b = cov_in.y, c = cov_in.z;
    float tr = 0.5 * (a + c), d = sqrt(max(0.25 * (a - c) * (a - c) + b * b, 0.0));
    float l1 = tr + d, l2 = max(tr - d, 0.0);
    vec2 e1 = abs(b) > 1e-9 ? normalize(vec2(l1 - c, b)) : (a >= c ? vec2(1.0, 0.0) : vec2(0.0, 1.0));
    vec2 e2 = vec2(-e1.y, e1.x);
    float sum = 0.0, wsum = 0.0;
    for (int i = -40; i <= 40; i++) {
        for (int j = -40; j <= 40; j++) {
            float u = 0.1 * float(i), w = 0.1 * float(j);
            float wt = exp(-0.5 * (u * u + w * w));
            vec2 t = mean_in + e1 * (u * sqrt(l1)) + e2 * (w * sqrt(l2));
            vec3 Tt = normalize(cos(length(t)) * T + sin(length(t)) * (length(t) > 0.0 ? (t.x * X + t.y * W) / length(t) : vec3(0.0)));
            sum += wt * cylinder_specular(Tt, L, V, 0.25, 0.2);
            wsum += wt;
        }
    }
    mean_out = sum / wsum;
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
"#
);

#[test]
fn specular_over_tilts_is_the_cylinder_specular_averaged_over_a_bundle_of_tilted_fibers() {
    let Some((_ctx, gl)) = context() else { return };
    let mut state = 0x1234_5678_u32;
    let mut unit = units(&mut state);
    // Spreads like the fibers a camera sees of a ply and of a yarn (src/coverage.rs: cotton1's
    // yarn, mean −5°, σ 7° and 9°; its plies, σ 4°), and none.
    let spreads: [([f32; 2], [f32; 3]); 4] = [
        ([-0.089, -0.001], [0.0152, 0.001, 0.0249]),
        ([0.031, 0.006], [0.0048, 0.0, 0.0057]),
        ([0.0, 0.05], [0.01, -0.004, 0.006]),
        ([0.0, 0.0], [0.0, 0.0, 0.0]),
    ];
    let mut data = Vec::new();
    let mut n = 0;
    for k in 0..160 {
        let (t, l, v) = (unit(), unit(), unit());
        if t.cross(v).length() < 0.3 || t.dot(l).abs() > 0.95 {
            continue;
        }
        let (mean, cov) = spreads[k % spreads.len()];
        for x in [
            t.to_array().as_slice(),
            &l.to_array(),
            &v.to_array(),
            &mean,
            &cov,
        ] {
            data.extend_from_slice(x);
        }
        n += 1;
    }
    let sizes = [3, 3, 3, 2, 3];
    let got = run_cases(&gl, "test/tilts.vert.glsl", TILTS_VERTEX, &sizes, &data);
    let want = run_cases(
        &gl,
        "test/tilts_grid.vert.glsl",
        TILTS_GRID_VERTEX,
        &sizes,
        &data,
    );
    assert_eq!(got.len(), n);
    let mut worst = 0.0f32;
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        // Against the lobe's peak k = 0.25: the closed form is first order in the tilts.
        worst = worst.max((g - w).abs());
        assert!(
            (g - w).abs() < 0.006,
            "case {i}: closed form {g} vs grid {w}"
        );
    }
    println!("{n} cases, worst difference {worst:.5} of the peak 0.25");
    // Not a constant: the cases span dark and bright parts of the lobe.
    let (lo, hi) = want
        .iter()
        .fold((1.0f32, 0.0f32), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(lo < 0.02 && hi > 0.15, "{lo} .. {hi}");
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
    let material = FiberMaterial::for_yarn("silk1").shading();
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
    let out = run_cases_with(
        &gl,
        "test/fiber_albedo.vert.glsl",
        ALBEDO_VERTEX,
        &[3, 1, 3, 3],
        &data,
        &[
            "albedo_out",
            "back_out",
            "between_out",
            "visibility_out",
            "ambient_out",
        ],
        13,
        |program| fibra_gl::yarn_renderer::set_fiber_uniforms(program, &material).unwrap(),
    );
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
