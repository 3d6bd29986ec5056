//! GPU tests of programs: driver errors mapped to file:line, link errors, uniforms, std140.
mod common;

use common::context;
use fibra_gl::{GlError, GlIntrospection, Program, ShaderDefines, ShaderSources, Stage};

const VERT_OK: &str = "#version 450 core\nvoid main() { gl_Position = vec4(0.0); }\n";
const FRAG_OK: &str = "#version 450 core\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n";

/// The error of building `stages` from `sources` in a fresh context (panics if it links).
fn build_error(sources: &ShaderSources, stages: &[(Stage, &str)]) -> GlError {
    let (_ctx, gl) = context().expect("callers check for a GPU first");
    match Program::with_sources(&gl, sources, stages, &ShaderDefines::new(), None) {
        Ok(p) => panic!("expected {p:?} to fail"),
        Err(e) => e,
    }
}

#[test]
fn compile_error_in_an_included_file_names_that_file_and_line() {
    if fibra_headless::require_gpu_for_tests().is_none() {
        return;
    }
    let sources = ShaderSources::from_memory(
        "test/",
        &[
            ("main.frag.glsl", "#version 450 core\n// comment\n#include \"lib/colour.glsl\"\nout vec4 o;\nvoid main() { o = colour(); }\n"),
            ("lib/colour.glsl", "// Colours.\n\nvec4 colour() {\n    return vec4(undefined_thing, 1.0);\n}\n"),
        ],
    );
    let e = build_error(&sources, &[(Stage::Vertex, "v.glsl")]);
    assert!(matches!(e, GlError::ShaderNotFound(_)), "{e}");
    let mut sources = sources;
    sources.insert("v.glsl", VERT_OK);
    let e = build_error(
        &sources,
        &[
            (Stage::Vertex, "v.glsl"),
            (Stage::Fragment, "main.frag.glsl"),
        ],
    );
    let msg = e.to_string();
    eprintln!("{msg}");
    assert!(
        matches!(
            e,
            GlError::Compile {
                stage: Stage::Fragment,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.starts_with("fragment shader failed to compile: "),
        "{msg}"
    );
    assert!(msg.contains("test/lib/colour.glsl:4:"), "{msg}");
    assert!(
        !msg.contains("main.frag.glsl:4"),
        "an error blamed on the wrong file: {msg}"
    );
    assert!(msg.contains("undefined_thing"), "{msg}");
    assert!(msg.ends_with(": test/main.frag.glsl"), "{msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
}

#[test]
fn compile_error_after_an_include_keeps_the_entry_line() {
    if fibra_headless::require_gpu_for_tests().is_none() {
        return;
    }
    let sources = ShaderSources::from_memory(
        "test/",
        &[
            ("v.glsl", "#version 450 core\n#include \"a.glsl\"\n#include \"a.glsl\"\nvoid main() {\n  gl_Position = vec4(a());\n  int x = nope;\n}\n"),
            ("a.glsl", "float a() {\n  return 1.0;\n}\n"),
        ],
    );
    let e = build_error(&sources, &[(Stage::Vertex, "v.glsl")]);
    assert!(e.to_string().contains("test/v.glsl:6:"), "{e}");
}

#[test]
fn link_errors_name_the_stages() {
    if fibra_headless::require_gpu_for_tests().is_none() {
        return;
    }
    let sources = ShaderSources::from_memory(
        "test/",
        &[
            ("v.glsl", "#version 450 core\nfloat missing_function();\nvoid main() { gl_Position = vec4(missing_function()); }\n"),
            ("f.glsl", FRAG_OK),
        ],
    );
    let e = build_error(
        &sources,
        &[(Stage::Vertex, "v.glsl"), (Stage::Fragment, "f.glsl")],
    );
    let msg = e.to_string();
    assert!(matches!(e, GlError::Link { .. }), "{msg}");
    assert!(
        msg.ends_with("vertex=test/v.glsl, fragment=test/f.glsl"),
        "{msg}"
    );
}

#[test]
fn uniforms_are_found_by_name_and_missing_ones_are_errors() {
    let Some((_ctx, gl)) = context() else { return };
    let sources = ShaderSources::from_memory(
        "test/",
        &[
            ("v.glsl", "#version 450 core\nuniform mat4 u_m;\nuniform vec3 u_v;\nvoid main() { gl_Position = u_m * vec4(u_v, 1.0); }\n"),
            ("f.glsl", "#version 450 core\nuniform int u_i;\nout vec4 o;\nvoid main() { o = vec4(float(u_i)); }\n"),
        ],
    );
    let stages = [(Stage::Vertex, "v.glsl"), (Stage::Fragment, "f.glsl")];
    let p = Program::with_sources(&gl, &sources, &stages, &ShaderDefines::new(), None)
        .unwrap_or_else(|e| panic!("{e}"));
    p.set_uniform("u_m", glam::Mat4::IDENTITY).expect("mat4");
    p.set_uniform("u_v", glam::Vec3::ONE).expect("vec3");
    p.set_uniform("u_i", 3).expect("int");
    fibra_gl::check_gl_error(&gl, "setting uniforms").expect("types match");
    let e = p.set_uniform("u_nope", 1.0f32).expect_err("not declared");
    assert_eq!(e.to_string(), "uniform not active in the program: u_nope");
    assert!(!p.has_uniform("u_nope") && p.has_uniform("u_i"));
}

#[test]
fn rust_defines_reach_glsl() {
    let Some((_ctx, gl)) = context() else { return };
    // The shader only compiles if the define arrives with the value Rust gave it.
    let sources = ShaderSources::from_memory(
        "test/",
        &[("v.glsl", "#version 450 core\n#if MAX_TESS_VERTICES_PER_DRAW != 65536u || MAX_ISOLINES != 64\n#error defines missing\n#endif\nvoid main() { gl_Position = vec4(RADIUS); }\n")],
    );
    let defines = ShaderDefines::new()
        .int("MAX_ISOLINES", 64)
        .float("RADIUS", 0.25);
    Program::with_sources(&gl, &sources, &[(Stage::Vertex, "v.glsl")], &defines, None)
        .unwrap_or_else(|e| panic!("{e}"));
    let wrong = ShaderDefines::new()
        .int("MAX_ISOLINES", 32)
        .float("RADIUS", 0.25);
    let e = Program::with_sources(&gl, &sources, &[(Stage::Vertex, "v.glsl")], &wrong, None)
        .expect_err("#error fires");
    assert!(e.to_string().contains("test/v.glsl:3:"), "{e}");
}

const BLOCK: &str = "#version 450 core
layout(std140) uniform Params {
    vec3 a;
    float b;
    vec2 c;
    mat4 m;
    float arr[3];
    int last;
};
void main() { gl_Position = m * vec4(a * b, c.x + arr[1] + float(last)); }
";

/// The Rust side of `Params`: offsets by std140 (GL 4.5 core §7.6.2.2): vec3 at 0, float packs
/// into its 4th slot at 12, vec2 at 16, mat4 (4 × vec4 columns) at 32, float[3] with a 16-byte
/// stride at 96, int at 144.
const PARAMS: [(&str, usize); 6] = [
    ("a", 0),
    ("b", 12),
    ("c", 16),
    ("m", 32),
    ("arr[0]", 96),
    ("last", 144),
];

#[test]
fn std140_layout_check_accepts_the_right_offsets_and_names_wrong_ones() {
    let Some((ctx, gl)) = context() else { return };
    // SAFETY: the loader is this context's own eglGetProcAddress.
    let intro = unsafe { GlIntrospection::load(|n| ctx.get_proc_address(n)) }.expect("loader");
    let sources = ShaderSources::from_memory("test/", &[("v.glsl", BLOCK)]);
    let p = Program::with_sources(
        &gl,
        &sources,
        &[(Stage::Vertex, "v.glsl")],
        &ShaderDefines::new(),
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let layout = p.uniform_block_layout(&intro, "Params").expect("block");
    eprintln!("{layout:?}");
    p.check_std140(&intro, "Params", &PARAMS, Some(layout.size))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(layout.size >= 148, "size {}", layout.size);
    let mut wrong = PARAMS;
    wrong[3] = ("m", 16);
    let e = p
        .check_std140(&intro, "Params", &wrong, None)
        .expect_err("m is at 32");
    assert_eq!(
        e.to_string(),
        "std140 layout mismatch (m: Rust offset 16, GL offset 32): Params"
    );
    let e = p
        .check_std140(&intro, "Params", &PARAMS[..5], Some(1))
        .expect_err("last missing, size");
    assert!(
        e.to_string()
            .contains("last: GL offset 144, missing on the Rust side"),
        "{e}"
    );
    assert!(e.to_string().contains("size: Rust 1, GL"), "{e}");
    p.bind_uniform_block("Params", 3).expect("binding 3");
    assert!(matches!(
        p.bind_uniform_block("Nope", 0),
        Err(GlError::BlockNotFound(_))
    ));
}

#[test]
fn a_yarn_program_without_pbr_or_the_environment_refuses_settings_that_ask_for_them() {
    use fibra_gl::yarn_renderer::{check_features, yarn_program_with, YarnFeatures};
    use fibra_gl::RenderSettings;
    let Some((_ctx, gl)) = context() else { return };
    let pbr = RenderSettings {
        pbr: true,
        ..RenderSettings::default()
    };
    let env = RenderSettings {
        environment: Some(fibra_light::LightSplit {
            lights: vec![fibra_light::DirectionalLight {
                direction: glam::Vec3::Z,
                irradiance: glam::Vec3::ONE,
            }],
            remainder: Default::default(),
            floor_luminance: 0.0,
        }),
        ..RenderSettings::default()
    };
    let simple = RenderSettings::default();
    let build = |features| yarn_program_with(&gl, None, features).unwrap();
    let full = build(YarnFeatures::ALL);
    let no_pbr = build(YarnFeatures {
        pbr: false,
        ..YarnFeatures::ALL
    });
    let no_env = build(YarnFeatures {
        environment: false,
        ..YarnFeatures::ALL
    });
    // What settings need is what they get: the default render neither.
    assert_eq!(
        YarnFeatures::of_settings(&simple),
        YarnFeatures {
            pbr: false,
            environment: false,
            halo: true
        }
    );
    assert_eq!(
        YarnFeatures::of_settings(&env),
        YarnFeatures {
            pbr: false,
            ..YarnFeatures::ALL
        }
    );
    // A lean program holds none of its switch's uniforms; the full one does.
    assert!(!no_pbr.has_uniform("use_pbr") && full.has_uniform("use_pbr"));
    assert!(!no_env.has_uniform("env_light_count") && full.has_uniform("env_light_count"));
    assert!(!no_env.has_uniform("env_sh[0]") && full.has_uniform("env_sh[0]"));
    let err = check_features(&no_pbr, &pbr).unwrap_err().to_string();
    assert!(err.contains("--pbr"), "{err}");
    let err = check_features(&no_env, &env).unwrap_err().to_string();
    assert!(err.contains("environment"), "{err}");
    assert!(check_features(&no_pbr, &env).is_ok() && check_features(&no_env, &pbr).is_ok());
    for p in [&full, &no_pbr, &no_env] {
        assert!(check_features(p, &simple).is_ok());
    }
    assert!(check_features(&full, &pbr).is_ok() && check_features(&full, &env).is_ok());
}
