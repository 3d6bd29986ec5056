//! Environment lighting on llvmpipe, component by component (issue 11, point 5): a 3 × 2 knit
//! under the built-in studio, as goldens of each light component alone and all together:
//! the environment lights' diffuse term, their shadow maps, their self-shadows through the
//! ambient table, the ambient (SH remainder × ambient table), the specular term; and the
//! relations between them that must hold whatever the goldens are: a component alone never
//! outshines all of them together (every term adds light), shadows and the ambient table only
//! take light away, and the split's light count changes the picture.
//!
//! Goldens live in `tests/golden/` (`FIBRA_UPDATE_GOLDENS=1 cargo test -p fibra-gl --test
//! gpu_light` rewrites them; look at each before committing).

#![allow(clippy::unwrap_used)]

mod common;

use common::GOLDEN;
use fibra_gl::frame::{cloth_bounds, render_frame, FrameSize};
use fibra_gl::yarn_renderer::AmbientImage;
use fibra_gl::{Camera, Framing, RenderSettings, YarnRenderer};
use fibra_light::Environment;

const SIZE: FrameSize = FrameSize {
    width: 192,
    height: 144,
    msaa: 4,
};

fn setup(gl: &std::sync::Arc<glow::Context>) -> (YarnRenderer, Camera, fibra_model::cloth::Cloth) {
    let cloth = common::knit_cloth(3, 2, "cotton1");
    let mut r = common::renderer(gl, &cloth);
    let t = fibra_gen::cached_ambient_table(
        &cloth.params,
        cloth.seed,
        &cloth.table,
        &fibra_gen::AmbientTableOptions::default(),
    );
    let rg8 = t.rg8();
    r.set_ambient_table(AmbientImage {
        radial: t.radial_bins,
        azimuth: t.azimuth_bins,
        polar: t.polar_bins,
        yarn_radius: t.yarn_radius,
        rg8: &rg8,
    })
    .unwrap();
    let (lo, hi) = cloth_bounds(&cloth);
    let cam = Camera::frame(
        lo,
        hi,
        1,
        &Framing {
            zoom: 0.9,
            aspect: SIZE.width as f32 / SIZE.height as f32,
            ..Default::default()
        },
    );
    (r, cam, cloth)
}

fn studio(lights: usize) -> fibra_light::LightSplit {
    let env = Environment::builtin("builtin:studio").unwrap();
    fibra_light::split(&env, lights, fibra_light::world_from_env(1))
}

/// Settings with only the named components on.
fn only(
    diffuse: bool,
    specular: bool,
    ambient: bool,
    shadows: bool,
    self_shadows: bool,
) -> RenderSettings {
    RenderSettings {
        environment: Some(studio(8)),
        diffuse,
        specular,
        ambient,
        shadows,
        self_shadows,
        ao: true,
        ..Default::default()
    }
}

fn mean(img: &[u8]) -> f64 {
    img.chunks(4)
        .map(|p| p[0] as f64 + p[1] as f64 + p[2] as f64)
        .sum::<f64>()
        / (img.len() / 4) as f64
}

#[test]
fn each_light_component_matches_its_golden_and_they_add_up() {
    let Some((ctx, gl)) = common::context() else {
        return;
    };
    let (r, cam, _cloth) = setup(&gl);
    let render = |s: &RenderSettings| render_frame(&r, &cam, s, SIZE).unwrap().0;
    let cases = [
        ("light_env_diffuse", only(true, false, false, false, false)),
        ("light_shadow_map", only(true, false, false, true, false)),
        ("light_self_shadows", only(true, false, false, false, true)),
        (
            "light_ambient_table",
            only(false, false, true, false, false),
        ),
        ("light_specular", only(false, true, false, false, false)),
        ("light_all", only(true, true, true, true, true)),
    ];
    let mut images = Vec::new();
    for (name, s) in &cases {
        let img = render(s);
        let diff = common::check_golden(&ctx, name, SIZE, &img, GOLDEN);
        println!("{name}: mean {:.1}, vs golden {diff:?}", mean(&img));
        let path = common::output_dir().join(format!("{name}.png"));
        fibra_gl::write_png(&path, SIZE.width, SIZE.height, &img).unwrap();
        images.push(img);
    }
    // Every term adds light: with shadows off, all terms together are at least as bright as
    // each alone, pixel by pixel (1/255 for rounding; alpha-to-coverage edges may differ by a
    // sample, so 0.5% of pixels may break it).
    let together = render(&only(true, true, true, false, false));
    for (k, (name, _)) in cases
        .iter()
        .enumerate()
        .filter(|(k, _)| [0, 3, 4].contains(k))
    {
        let darker = together
            .chunks(4)
            .zip(images[k].chunks(4))
            .filter(|(a, b)| (0..3).any(|c| a[c] as i32 + 1 < b[c] as i32))
            .count();
        assert!(
            darker as f64 <= 0.005 * (SIZE.width * SIZE.height) as f64,
            "{name}: {darker} pixels brighter alone than with every term"
        );
    }
    // Shadows and self-shadows only take light away, and take some.
    let (diffuse, shadowed, selfs) = (mean(&images[0]), mean(&images[1]), mean(&images[2]));
    assert!(
        shadowed < diffuse - 0.5 && selfs < diffuse - 0.5,
        "{diffuse} {shadowed} {selfs}"
    );
    // The ambient table takes some of the remainder away.
    let open = render(&RenderSettings {
        ao: false,
        ..only(false, false, true, false, false)
    });
    assert!(
        mean(&images[3]) < mean(&open) - 0.5,
        "{} {}",
        mean(&images[3]),
        mean(&open)
    );
    // The specular alone is dark but not black.
    let spec = mean(&images[4]);
    assert!(spec > 1.0 && spec < diffuse, "{spec}");
}

#[test]
fn the_light_count_changes_the_picture_and_one_light_is_the_key() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let (r, cam, _cloth) = setup(&gl);
    let with = |n: usize| {
        let s = RenderSettings {
            environment: Some(studio(n)),
            ..Default::default()
        };
        render_frame(&r, &cam, &s, SIZE).unwrap().0
    };
    let (one, sixteen) = (with(1), with(16));
    let d = fibra_gl::mean_abs_diff(&one, &sixteen);
    assert!(d > 0.5, "1 and 16 lights give the same picture ({d})");
    // Nothing lights the cloth when the studio is scaled to 0.
    let dark = {
        let env = Environment::builtin("builtin:studio")
            .unwrap()
            .with_scale(0.0)
            .unwrap();
        let s = RenderSettings {
            environment: Some(fibra_light::split(&env, 8, fibra_light::world_from_env(1))),
            ..Default::default()
        };
        render_frame(&r, &cam, &s, SIZE).unwrap().0
    };
    let bg = fibra_gl::frame::background_rgba8();
    let lit = dark
        .chunks(4)
        .filter(|p| (0..3).any(|c| p[c] as i32 > bg[c] as i32 + 2))
        .count();
    assert_eq!(lit, 0, "{lit} pixels lit by a black environment");
}

/// The classic light's shadow map still works beside the environment's (its framebuffer is
/// created mid-frame: the caller's target must be bound again afterwards).
#[test]
fn the_classic_shadow_map_still_darkens() {
    let Some((_ctx, gl)) = common::context() else {
        return;
    };
    let (r, cam, _cloth) = setup(&gl);
    let plain = render_frame(&r, &cam, &RenderSettings::default(), SIZE)
        .unwrap()
        .0;
    let shadowed = RenderSettings {
        shadows: true,
        ..Default::default()
    };
    let img = render_frame(&r, &cam, &shadowed, SIZE).unwrap().0;
    assert!(
        mean(&img) < mean(&plain) - 0.2,
        "{} {}",
        mean(&img),
        mean(&plain)
    );
}
