//! The yarn pass on llvmpipe: GPU fibers equal CPU fibers (transform feedback), and a small
//! cloth renders. With CI=true a missing EGL device fails instead of skipping.

#![allow(clippy::unwrap_used)]

use fibra_gl::yarn_renderer::yarn_program;
use fibra_gl::{capture_transform_feedback, CapturePrimitive, RenderSettings};
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::curve::arc_length::segment_arc_length;
use fibra_model::presets::preset;
use fibra_model::yarn::{fiber_point_in_yarn, ply_center_in_yarn};
use glam::Vec3;

const VARYINGS: [&str; 13] = [
    "TeOut.position",
    "TeOut.tangent",
    "TeOut.kind",
    "TeOut.period",
    "TeOut.ply",
    "TeOut.radial",
    "TeOut.z",
    "TeOut.curve",
    "TeOut.lambda",
    "TeOut.fiber",
    "TeOut.t",
    "TeOut.patch_id",
    "gl_Position",
];
const FLOATS: usize = 3 + 3 + 10 + 4;

fn small_cloth(flyaways: bool) -> Cloth {
    let (a, b) = small_curves();
    let raw: Vec<(bool, &[[f32; 3]])> = vec![(false, &a), (true, &b)];
    let mut p = preset("rayon4").unwrap();
    p.flyaways = flyaways;
    Cloth::new(
        &raw,
        p,
        &ClothOptions {
            yarn_radius: Some(0.09),
            seed: 3,
            ..Default::default()
        },
    )
    .unwrap()
}

/// The small cloth moved (a stretch along x and a bend in z), carried from its rest pose.
fn moved_cloth(rest: &Cloth) -> Cloth {
    let (a, b) = small_curves();
    let m = |v: Vec<[f32; 3]>| -> Vec<[f32; 3]> {
        v.into_iter()
            .map(|[x, y, z]| [1.3 * x, y, z + 0.2 * (2.0 * x).sin()])
            .collect()
    };
    let (a, b) = (m(a), m(b));
    let raw: Vec<(bool, &[[f32; 3]])> = vec![(false, &a), (true, &b)];
    rest.posed(&raw).unwrap()
}

fn small_curves() -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let a: Vec<[f32; 3]> = (0..6)
        .map(|i| [i as f32 * 0.15, 0.03 * (i as f32 * 1.3).sin(), 0.0])
        .collect();
    let b: Vec<[f32; 3]> = (0..7)
        .map(|i| {
            let t = i as f32 * std::f32::consts::TAU / 7.0;
            [0.4 * t.cos(), 0.5 + 0.4 * t.sin(), 0.05 * (2.0 * t).sin()]
        })
        .collect();
    (a, b)
}

fn dummy_core() -> (Vec<u8>, Vec<u8>) {
    (
        [128u8, 128, 128, 255].repeat(8 * 4),
        [128u8, 255, 200, 255].repeat(8 * 4),
    )
}

/// A renderer of `rest` whose program captures `varyings`, set to `pose` after the upload where
/// one is given (`set_pose`: only control points change).
fn capturing_renderer(
    gl: &std::sync::Arc<glow::Context>,
    rest: &Cloth,
    pose: Option<&Cloth>,
    varyings: &[&str],
) -> fibra_gl::YarnRenderer {
    let program = yarn_program(gl, Some(varyings)).unwrap();
    let (nd, dr) = dummy_core();
    let core = fibra_gl::CoreImages {
        width: 8,
        height: 4,
        normal_depth_coverage: &nd,
        direction_radial: &dr,
    };
    let mut r = fibra_gl::YarnRenderer::new(gl, rest, core, &[[0.8, 0.4, 0.2]], program).unwrap();
    if let Some(cloth) = pose {
        r.set_pose(cloth).unwrap();
    }
    r
}

/// The camera of the captures (culling is off: any view draws every patch).
fn capture_camera() -> fibra_gl::Camera {
    fibra_gl::Camera::frame(
        Vec3::new(-1.0, -1.0, -1.0),
        Vec3::new(1.0, 1.0, 1.0),
        1,
        &Default::default(),
    )
}

/// CPU position of a captured vertex: curve sample, z in the GPU's form, then the yarn model.
fn cpu_position(cloth: &Cloth, patch: usize, t: f32, ply: u32, fiber: i32) -> Vec3 {
    let mut p = patch;
    let mut curve = 0;
    while p >= cloth.curves[curve].segment_count() {
        p -= cloth.curves[curve].segment_count();
        curve += 1;
    }
    let c = &cloth.curves[curve];
    let s = c.sample(p, t);
    // The rest pose's arc length and end speeds (the cloth's own when it does not move).
    let z = segment_arc_length(
        t,
        cloth.yarn_z(curve, c.arc_length[p]),
        cloth.yarn_z(curve, c.arc_length[p + 1]),
        c.rest_speeds[p][0] / cloth.yarn_scale,
        c.rest_speeds[p][1] / cloth.yarn_scale,
    );
    let q = if fiber < 0 {
        ply_center_in_yarn(&cloth.consts, ply, z)
    } else {
        let (f, row) = cloth.table.fiber(ply, fiber as u32);
        fiber_point_in_yarn(&cloth.consts, f, row, z).p
    };
    cloth.world_from_yarn(&s, q)
}

#[test]
fn gpu_fibers_equal_cpu_fibers() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    // The last case moves the cloth after the upload (`set_pose`: only control points change).
    for (flyaways, moved) in [(false, false), (true, false), (true, true)] {
        let rest = small_cloth(flyaways);
        let cloth = if moved {
            moved_cloth(&rest)
        } else {
            rest.clone()
        };
        let r = capturing_renderer(&gl, &rest, moved.then_some(&cloth), &VARYINGS);
        let settings = RenderSettings {
            lod: false,
            cull: false,
            forced_segments: 4,
            ..Default::default()
        };
        let cam = capture_camera();
        let max = (r.patch_count() * r.vertices_per_patch_max(&settings) * 2) as usize;
        let data =
            capture_transform_feedback(&r.program, CapturePrimitive::Lines, FLOATS, max, |_| {
                let s = RenderSettings {
                    max_patches_per_draw: Some(u32::MAX),
                    ..settings.clone()
                };
                r.draw_bound(&cam, 64, 64, &s).unwrap();
            })
            .unwrap();
        let verts = data.len() / FLOATS;
        let (plies, fibers, segments) = (2u32, 31i32, 4u32);
        // plies × (core + fibers) × segments × 2 ends
        let per_patch = (plies * (1 + fibers as u32) * segments * 2) as usize;
        assert_eq!(
            verts,
            r.patch_count() as usize * per_patch,
            "every isoline segment captured"
        );
        // Each (patch, ply, fiber, segment) exactly once, both ends labelled alike and at
        // t = j/segments and (j+1)/segments (llvmpipe's tessellator is 16.16 fixed point), so
        // the CPU side below is rebuilt for every line of every patch, none twice.
        let mut seen = std::collections::HashSet::new();
        for seg in data.chunks_exact(2 * FLOATS) {
            let (a, b) = (&seg[..FLOATS], &seg[FLOATS..]);
            let label = |v: &[f32]| (v[15], v[8], v[13]);
            assert_eq!(label(a), label(b), "both ends on one line of one patch");
            let (patch, ply, fiber) = (a[15] as u32, a[8] as u32, a[13] as i32);
            assert_eq!(
                (patch as f32, ply as f32, fiber as f32),
                label(a),
                "integer labels"
            );
            assert!(patch < r.patch_count() && ply < plies, "{:?}", label(a));
            assert!((-1..fibers).contains(&fiber), "fiber {fiber}");
            let (t0, t1) = (a[14].min(b[14]), a[14].max(b[14]));
            let j = (t0 * segments as f32).round() as u32;
            let ulp16 = 1.0 / 65536.0;
            assert!(j < segments, "t {t0}");
            assert!((t0 - j as f32 / segments as f32).abs() <= ulp16, "t {t0}");
            assert!(
                (t1 - (j + 1) as f32 / segments as f32).abs() <= ulp16,
                "t {t1}"
            );
            assert!(
                seen.insert((patch, ply, fiber, j)),
                "{patch}/{ply}/{fiber}/{j} twice"
            );
        }
        assert_eq!(
            seen.len(),
            verts / 2,
            "every (patch, ply, fiber, segment) once"
        );
        let flyaway_vertices = data.chunks(FLOATS).filter(|v| v[6] > 1.5).count();
        assert_eq!(
            flyaway_vertices > 0,
            flyaways,
            "loop and hair vertices present exactly when flyaways are on"
        );
        let mut worst = 0.0f32;
        let scale = cloth.yarn_radius;
        for v in data.chunks(FLOATS) {
            let pos = Vec3::new(v[0], v[1], v[2]);
            let (ply, fiber, t, patch) = (v[8] as u32, v[13] as i32, v[14], v[15] as usize);
            let cpu = cpu_position(&cloth, patch, t, ply, fiber);
            worst = worst.max((cpu - pos).length() / scale);
        }
        println!(
            "flyaways {flyaways}, moved {moved}: {verts} vertices, worst |GPU − CPU| = {worst:.2e} yarn radii"
        );
        assert!(
            worst < 2e-3,
            "GPU and CPU fibers differ by {worst} yarn radii"
        );
    }
}

/// The rate of turning each vertex hands on (`TeOut.tangent_rate`, render/yarn_eval.glsl) is the
/// derivative along z of the tangents the evaluation stage makes: over each of 32 short
/// segments a patch, the change of the captured tangents over the change of z agrees with the
/// mean of the two ends' rates within 1 % of the largest rate (the tangent between vertices
/// follows it, render/yarn.geom.glsl `segment_bulge`). Measured: 0.2 % for the cores, 0.3 %
/// for the fibers; with one-sided differences (a step of 0.02 α ahead) it was 6 and 9 %, and
/// with the frame carried without its twist 2.4 and 2.6 %. The cores and the real fibers, the
/// cloth still and moved; no flyaways (a period's end is a kink, where no rate is given).
#[test]
fn each_vertex_hands_on_how_its_tangent_turns() {
    let Some(ctx) = fibra_headless::require_gpu_for_tests() else {
        return;
    };
    let gl = ctx.gl_arc();
    const RATE_VARYINGS: [&str; 5] = [
        "TeOut.tangent",
        "TeOut.z",
        "TeOut.fiber",
        "TeOut.tangent_rate",
        "gl_Position",
    ];
    const N: usize = 3 + 1 + 1 + 3 + 4;
    for moved in [false, true] {
        let rest = small_cloth(false);
        let cloth = if moved {
            moved_cloth(&rest)
        } else {
            rest.clone()
        };
        let r = capturing_renderer(&gl, &rest, moved.then_some(&cloth), &RATE_VARYINGS);
        let settings = RenderSettings {
            lod: false,
            cull: false,
            forced_segments: 32,
            max_patches_per_draw: Some(u32::MAX),
            ..Default::default()
        };
        let cam = capture_camera();
        let max = (r.patch_count() * r.vertices_per_patch_max(&settings) * 2) as usize;
        let data = capture_transform_feedback(&r.program, CapturePrimitive::Lines, N, max, |_| {
            r.draw_bound(&cam, 64, 64, &settings).unwrap();
        })
        .unwrap();
        let v3 = |v: &[f32], i: usize| Vec3::new(v[i], v[i + 1], v[i + 2]);
        let mut worst = 0.0f32;
        for (kind, cores) in [("cores", true), ("fibers", false)] {
            let (mut kind_worst, mut kind_rates) = (0.0f32, 0.0f32);
            for seg in data.chunks_exact(2 * N) {
                let (a, b) = (&seg[..N], &seg[N..]);
                if (a[4] < 0.0) != cores {
                    continue;
                }
                let dz = b[3] - a[3];
                let fd = (v3(b, 0) - v3(a, 0)) / dz;
                let mean = 0.5 * (v3(a, 5) + v3(b, 5));
                kind_worst = kind_worst.max((fd - mean).length());
                kind_rates = kind_rates.max(mean.length());
            }
            println!(
                "moved {moved}, {kind}: largest rate {kind_rates:.3} per yarn unit, worst |Δtangent/Δz − mean rate| {kind_worst:.4}"
            );
            assert!(kind_rates > 1.0, "{kind}: the tangents turn");
            worst = worst.max(kind_worst / kind_rates);
        }
        assert!(
            worst < 0.01,
            "moved {moved}: the rates miss the tangents' turning by {:.1} % of the largest",
            100.0 * worst
        );
    }
}
