//! Temporal coherence on the CPU twin (issue 10 point 2, reference §3.6): a cloth moved with
//! `Cloth::posed` keeps its rest pose's fiber phases and carries its frames, so a rigid motion
//! moves every fiber vertex rigidly and a uniform stretch keeps each fiber's helix phase at each
//! material point.

#![allow(clippy::unwrap_used)]

use fibra_gen::sampling::CurveSamples;
use fibra_gen::{generate, GenOptions};
use fibra_model::cloth::{Cloth, ClothOptions};
use fibra_model::presets::preset;
use fibra_model::samples::{sample_model, SampleKind, SampleOptions};
use glam::{DQuat, DVec3, Vec3};

fn swatch() -> Vec<(bool, Vec<[f32; 3]>)> {
    let opts = SampleOptions {
        columns: 3,
        rows: 3,
        ..SampleOptions::default_for(SampleKind::Knit)
    };
    sample_model(SampleKind::Knit, &opts)
        .into_iter()
        .map(|c| (c.closed, c.points))
        .collect()
}

fn raw(curves: &[(bool, Vec<[f32; 3]>)]) -> Vec<(bool, &[[f32; 3]])> {
    curves.iter().map(|(c, p)| (*c, p.as_slice())).collect()
}

fn map(curves: &[(bool, Vec<[f32; 3]>)], f: impl Fn(DVec3) -> DVec3) -> Vec<(bool, Vec<[f32; 3]>)> {
    curves
        .iter()
        .map(|(c, p)| {
            let q = p
                .iter()
                .map(|x| f(Vec3::from_array(*x).as_dvec3()).as_vec3().to_array())
                .collect();
            (*c, q)
        })
        .collect()
}

fn rest(curves: &[(bool, Vec<[f32; 3]>)]) -> Cloth {
    Cloth::new(
        &raw(curves),
        preset("cotton1").unwrap(),
        &ClothOptions {
            seed: 3,
            yarn_radius: Some(0.15),
            ..Default::default()
        },
    )
    .unwrap()
}

fn fibers(c: &Cloth) -> Vec<Vec<[f32; 3]>> {
    let mut out = Vec::new();
    let opts = GenOptions {
        fibers_per_ply: Some(12),
        ..Default::default()
    };
    generate(c, &opts, &|_, _| {}, |p: &[[f32; 3]], _| {
        out.push(p.to_vec());
        Ok::<(), ()>(())
    })
    .unwrap();
    out
}

#[test]
fn rigid_motion_moves_every_fiber_vertex_rigidly() {
    let shape = swatch();
    let rest_cloth = rest(&shape);
    let axis = DVec3::new(0.3, 0.8, 0.5).normalize();
    let (angle, shift) = (1.1, DVec3::new(0.4, -0.25, 0.3));
    // Eight small steps, each frame carried from the one before, as an animation does.
    let steps = 8;
    let mut cloth = rest_cloth.clone();
    for k in 1..=steps {
        let q = DQuat::from_axis_angle(axis, angle * k as f64 / steps as f64);
        let s = shift * (k as f64 / steps as f64);
        let moved = map(&shape, |p| q * p + s);
        cloth = cloth.posed(&raw(&moved)).unwrap();
    }
    let q = DQuat::from_axis_angle(axis, angle);
    // The frames are carried, not rebuilt: a motion that turns the swatch about a yarn's own
    // tangent is recovered too (the smallest rotation of each tangent alone would miss it).
    let c0 = &rest_cloth.curves[1];
    let c1 = &cloth.curves[1];
    for i in 0..c0.point_count() {
        let want = (q * c0.normals[i].as_dvec3()).as_vec3();
        let e = (want - c1.normals[i]).length();
        assert!(e < 1e-5, "normal {i}: {e}");
    }
    let (a, b) = (fibers(&rest_cloth), fibers(&cloth));
    assert_eq!(a.len(), b.len(), "the same fibers in both poses");
    let mut worst = 0.0f64;
    let mut count = 0usize;
    for (fa, fb) in a.iter().zip(&b) {
        assert_eq!(fa.len(), fb.len(), "the same vertices per fiber");
        for (va, vb) in fa.iter().zip(fb) {
            let want = q * Vec3::from_array(*va).as_dvec3() + shift;
            worst = worst.max((want - Vec3::from_array(*vb).as_dvec3()).length());
            count += 1;
        }
    }
    let r = f64::from(rest_cloth.yarn_radius);
    println!(
        "rigid motion: {count} fiber vertices, worst {:.2e} yarn radii from the rigid map",
        worst / r
    );
    assert!(count > 10_000, "{count} vertices");
    assert!(
        worst <= 1e-5 * r,
        "a fiber vertex leaves the rigid motion by {:.3e} yarn radii",
        worst / r
    );
}

#[test]
fn uniform_stretch_keeps_each_fibers_helix_phase_at_each_material_point() {
    let shape = swatch();
    let rest_cloth = rest(&shape);
    let k = 1.3;
    let center = DVec3::new(0.1, 0.2, 0.0);
    let stretched = map(&shape, |p| center + (p - center) * k);
    let posed = rest_cloth.posed(&raw(&stretched)).unwrap();
    // Without coherence (arc length and frames rebuilt on the stretched pose), for contrast.
    let rebuilt = Cloth::new(
        &raw(&stretched),
        rest_cloth.params.clone(),
        &ClothOptions {
            seed: 3,
            yarn_radius: Some(rest_cloth.yarn_radius),
            ..Default::default()
        },
    )
    .unwrap();
    let step = rest_cloth.params.z_step;
    let pitch = rest_cloth.params.fiber_pitch.abs();
    let mut rebuilt_drift = 0.0f32;
    for curve in 0..rest_cloth.curves.len() {
        let a = CurveSamples::new(&rest_cloth, curve, step);
        let b = CurveSamples::new(&posed, curve, step);
        assert_eq!(a.len(), b.len(), "the same material points");
        for i in 0..a.len() {
            // The fiber's yarn-space point depends on z alone; its world offset from the yarn
            // center is yarn_scale·(x N + y B): the same z, N and B give the same helix phase.
            assert_eq!(a.z[i], b.z[i], "curve {curve} sample {i}: z moved");
            assert!((a.normal[i] - b.normal[i]).length() < 1e-5, "normal {i}");
            assert!(
                (a.binormal[i] - b.binormal[i]).length() < 1e-5,
                "binormal {i}"
            );
            let want = (center + (a.position[i].as_dvec3() - center) * k).as_vec3();
            assert!((want - b.position[i]).length() < 1e-5, "position {i}");
        }
        let c = CurveSamples::new(&rebuilt, curve, step);
        let last = c.len() - 1;
        rebuilt_drift = rebuilt_drift.max((c.z[last] - a.z[a.len() - 1]).abs());
    }
    // The rebuilt variant's fibers slide: at the yarn's end its phase is off by whole turns.
    assert!(
        rebuilt_drift > 2.0 * pitch,
        "rebuilding arc length shifts the end's z by {rebuilt_drift} (fiber pitch {pitch})"
    );
}

#[test]
fn a_still_model_is_its_own_rest_pose() {
    let shape = swatch();
    let c = rest(&shape);
    let same = c.posed(&raw(&shape)).unwrap();
    assert!(
        fibers(&c) == fibers(&same),
        "a pose equal to the rest moves nothing"
    );
    // Half the swatch still, half moved: the still curves keep every fiber bit for bit.
    let mut half = shape.clone();
    for p in &mut half[0].1 {
        p[2] += 0.05 * p[0].sin();
    }
    let part = c.posed(&raw(&half)).unwrap();
    for (k, (a, b)) in c.curves.iter().zip(&part.curves).enumerate() {
        assert_eq!(
            a.normals == b.normals,
            k > 0,
            "curve {k}: frames kept exactly iff it did not move"
        );
    }
}

#[test]
fn a_pose_with_other_counts_is_refused() {
    let shape = swatch();
    let c = rest(&shape);
    let mut fewer = shape.clone();
    fewer[1].1.pop();
    let e = c.posed(&raw(&fewer)).unwrap_err().to_string();
    assert!(e.contains("curve 1") && e.contains("rest pose"), "{e}");
    assert!(c.posed(&raw(&shape[..2])).is_err());
}
