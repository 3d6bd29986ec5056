//! Temporal coherence on llvmpipe (issue 10 point 2): a cloth carried through a rigid motion
//! (`Cloth::posed` frame after frame, uploaded with `YarnRenderer::set_pose`) and seen by a
//! camera and light that move with it gives the same image. With CI=true a missing EGL device
//! fails instead of skipping.

#![allow(clippy::unwrap_used)]

mod common;

use fibra_gl::frame::{cloth_bounds, render_frame, FrameSize};
use fibra_gl::{mean_abs_diff, Camera, Framing, RenderSettings};
use fibra_model::cloth::Cloth;
use fibra_model::samples::{sample_model, SampleKind, SampleOptions};
use glam::{Quat, Vec3};

fn knit_curves() -> Vec<(bool, Vec<[f32; 3]>)> {
    let opts = SampleOptions {
        columns: 3,
        rows: 2,
        ..SampleOptions::default_for(SampleKind::Knit)
    };
    sample_model(SampleKind::Knit, &opts)
        .into_iter()
        .map(|c| (c.closed, c.points))
        .collect()
}

fn raw(c: &[(bool, Vec<[f32; 3]>)]) -> Vec<(bool, &[[f32; 3]])> {
    c.iter().map(|(k, p)| (*k, p.as_slice())).collect()
}

fn save(name: &str, size: FrameSize, img: &[u8]) {
    let path = common::output_dir().join(format!("{name}.png"));
    fibra_gl::write_png(&path, size.width, size.height, img).unwrap();
}

#[test]
fn rigid_motion_of_model_camera_and_light_gives_the_same_image() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let shape = knit_curves();
    let rest: Cloth = common::cloth(&raw(&shape), "cotton1", Some(0.15));
    let mut r = common::renderer(&gl, &rest);
    let size = FrameSize {
        width: 192,
        height: 144,
        msaa: 4,
    };
    let (lo, hi) = cloth_bounds(&rest);
    let cam = Camera::frame(
        lo,
        hi,
        1,
        &Framing {
            zoom: 0.9,
            aspect: size.width as f32 / size.height as f32,
            ..Default::default()
        },
    );
    let plain = RenderSettings::default();
    let shadowed = RenderSettings {
        shadows: true,
        self_shadows: true,
        ..RenderSettings::default()
    };
    let (before, _) = render_frame(&r, &cam, &plain, size).unwrap();
    let (before_shadowed, _) = render_frame(&r, &cam, &shadowed, size).unwrap();

    // Twelve frames of a turn about a tilted axis and a shift, each posed from the one before.
    let axis = Vec3::new(0.3, 0.8, 0.5).normalize();
    let (angle, shift) = (1.2f32, Vec3::new(0.5, -0.3, 0.4));
    let mut cloth = rest.clone();
    let frames = 12;
    for k in 1..=frames {
        let f = k as f32 / frames as f32;
        let q = Quat::from_axis_angle(axis, angle * f);
        let moved: Vec<(bool, Vec<[f32; 3]>)> = shape
            .iter()
            .map(|(c, p)| {
                let m = p
                    .iter()
                    .map(|x| (q * Vec3::from_array(*x) + shift * f).to_array())
                    .collect();
                (*c, m)
            })
            .collect();
        cloth = cloth.posed(&raw(&moved)).unwrap();
    }
    r.set_pose(&cloth).unwrap();
    let q = Quat::from_axis_angle(axis, angle);
    // The model moved but not the camera: a different picture (the test can fail).
    let (unmoved_camera, _) = render_frame(&r, &cam, &plain, size).unwrap();
    let moved_cam = Camera {
        eye: q * cam.eye + shift,
        target: q * cam.target + shift,
        up: q * cam.up,
        ..cam
    };
    let moved = |s: &RenderSettings| RenderSettings {
        light_direction: q * s.light_direction,
        ..s.clone()
    };
    let (after, _) = render_frame(&r, &moved_cam, &moved(&plain), size).unwrap();
    let (after_shadowed, _) = render_frame(&r, &moved_cam, &moved(&shadowed), size).unwrap();
    save("motion_rigid_before", size, &before);
    save("motion_rigid_after", size, &after);
    save("motion_rigid_shadowed_after", size, &after_shadowed);
    let other = mean_abs_diff(&before, &unmoved_camera);
    assert!(
        other > 5.0,
        "moving the model alone must change the picture: {other}"
    );
    // With shadows the shadow map is framed on the moved cloth, with its own axes, so its
    // texels fall elsewhere: the same bound must hold.
    for (what, a, b) in [
        ("default", &before, &after),
        (
            "shadow map and self-shadows",
            &before_shadowed,
            &after_shadowed,
        ),
    ] {
        let d = mean_abs_diff(a, b);
        println!("rigid motion, {what}: mean |Δ| {d:.4}/255 per channel (model moved alone: {other:.2}/255)");
        assert!(
            d <= 0.5,
            "{what}: model, camera and light moved together change the picture by {d:.3}/255 per channel"
        );
    }
}
