// Yarn pass: how a point of a fiber, core or whole-yarn ribbon is lit, for the fragment stage
// and for the geometry stage of the halo pass's strips past cores (shaded per vertex there:
// llvmpipe's cost there was per fragment, BENCHMARKS.md). The including stage declares the
// GsOut block `gs` (its input or its output) before it.
#include "render/shading.glsl"
#include "render/shadow.glsl"
#include "render/environment.glsl"

uniform sampler2D curve_colors;        // one texel per curve, linear RGB
uniform vec3 light_direction;          // toward the light, unit
uniform vec3 light_color;
uniform vec3 ambient_color;
uniform bool use_kajiya_kay;
uniform bool ao_enabled;
uniform float ao_min;
uniform float specular_k;
uniform float specular_beta;
uniform bool self_shadows_enabled;
uniform float self_shadow_density; // σ per ply radius
// --pbr's terms are compiled only into the program built with FIBRA_PBR (yarn_program_with):
// llvmpipe runs the body of an `if (use_pbr)` whatever the uniform says (measured with
// callgrind, BENCHMARKS.md: the default shading paid +16 % of its shaders' instructions for
// the fiber albedos alone; without any --pbr code it runs 25 % fewer than before).
#ifdef FIBRA_PBR
uniform bool use_pbr;
#else
const bool use_pbr = false;
#endif
uniform float pbr_multiple_env;       // the between-fiber albedo × the yarn colour under an environment
uniform int color_mode;                // 0 yarn colour, 1 by fiber type, 2 by ply, 3 by LOD
uniform float diffuse_on;              // light components (1 on, 0 off)
uniform float specular_on;
uniform float ambient_on;

// The tangent at the point gs describes: its segment's ends' tangents blended linearly
// (gs.tangent.xyz) and bulged as the tangent turns between them (yarn.geom.glsl
// segment_bulge); s, where the point lies between the ends, is gs.tangent.w.
vec3 segment_tangent() {
    float s = gs.tangent.w;
    return normalize(gs.tangent.xyz + s * (1.0 - s) * gs.tangent_bulge.xyz);
}

// The curve's index of the point gs describes (packed: gs_out.glsl).
float gs_curve() {
    return gs.tangent_bulge.w;
}

vec3 kind_color(float kind) {
    if (kind < 0.5 || kind > 3.5) return vec3(0.8, 0.8, 0.8);
    if (kind < 1.5) return vec3(0.2, 0.45, 0.9);
    if (kind < 2.5) return vec3(0.95, 0.6, 0.1);
    return vec3(0.9, 0.15, 0.15);
}

// How much a core texel stands for fibers narrower than a pixel (0: its fibers are resolved and
// the texel's own normal is the fiber's; 1: the texel is a mip average of many fibers, whose
// normals must not be averaged before shading: fiber_diffuse_mean instead). Set in main.
float sub_pixel = 0.0;

// The physically based model's fiber albedo and between-fiber albedo (shading.glsl
// fiber_albedos, fiber_backscatter) at the fragment's colour and view. Set in main.
vec3 pbr_albedo = vec3(0.0);
vec3 pbr_between = vec3(0.0);

// Lambert's cosine of the fragment: max(N·L, 0), or over sub-pixel fibers its mean over each
// fiber's visible width (shading.glsl fiber_diffuse_mean).
float diffuse_cosine(vec3 L, vec3 N, vec3 T_shade, vec3 V) {
    float direct = max(dot(N, L), 0.0);
    return sub_pixel > 0.0 ? mix(direct, fiber_diffuse_mean(T_shade, L, V), sub_pixel) : direct;
}

// The simple model's specular of the fragment, over the spread of the fibers it stands for: a
// real fiber or a resolved core texel (sub_pixel = 0) at its own tangent with no spread; a
// whole-yarn ribbon over the tilts of the yarn's visible fibers about its axis; a sub-pixel
// core texel over its ply's visible fibers about the ply's axis, the axis and the spread
// blended in by how far its mip level averages them (sub_pixel). The axis's own highlight is
// sharper and brighter than its fibers' (measured: the glove's grazing band, drawn by
// whole-yarn ribbons, was +10 % too bright in specular). One lobe evaluation for every
// fragment, its parameters picked by selects: two lobes mixed by sub_pixel cost +16 to +27 %
// process CPU per 1280×720 frame (noisy runs), one lobe +5.5 % of the shaders' instructions
// per frame (callgrind, BENCHMARKS.md).
float fragment_specular(vec3 T_shade, vec3 L, vec3 V) {
    // A whole-yarn ribbon's pixel shows the fibers seen first of the yarn; the ribbon's own
    // axis is a core's ply center line or a whole-yarn ribbon's yarn axis.
    bool whole_yarn = kind_is_whole_yarn(gs.kind);
    vec3 T_axis = segment_tangent();
    float s = whole_yarn ? 1.0 : sub_pixel;
    // tan(s·δ̄) ≈ s·tan δ̄: the mean tilts are a few degrees.
    vec2 tan_mean = whole_yarn ? yarn_visible_tilt_tan_mean : ply_visible_tilt_tan_mean;
    vec3 cov = whole_yarn ? yarn_visible_tilt_cov : ply_visible_tilt_cov;
    vec3 axis = normalize(mix(T_shade, T_axis, s));
    return specular_over_tilts(axis, L, V, specular_k, specular_beta, tan_mean * s, cov * s);
}

// The ply's optical density for the physically based model's surround, per ply half-width
// (self_shadow's unit): 2 N r_f / (π b) from the yarn model (Rust: YarnBlock::ply_optical_density,
// which says why), set once per draw.
uniform float pbr_ply_density;

// One light's reflected radiance per unit light colour: the shading model's diffuse and
// specular terms, each scaled by its component switch.
vec3 light_response(vec3 L, vec3 N, vec3 T_shade, vec3 V, vec3 base, float ao) {
    if (use_pbr) {
        // One fiber's scattering as the path tracer's hair BSDF (Chiang et al. 2016, the same
        // FiberMaterial) under the light's irradiance π·light_color (`fibra reference`'s
        // directional light), plus light scattered back between fibers as a diffuse term of
        // the albedo the fiber material gives (Zinke et al. 2008's backscattering, pbr_between).
        vec3 single = chiang_fiber(T_shade, N, L, V, fiber_sigma_a_of(base));
        return FIBRA_PI * single * specular_on + pbr_between * diffuse_cosine(L, N, T_shade, V) * diffuse_on;
    } else if (use_kajiya_kay) {
        vec2 kk = kajiya_kay(T_shade, L, V, 38.0);
        return base * kk.x * mix(1.0, ao, 0.5) * diffuse_on + vec3(0.6 * kk.y * specular_k / 0.2) * specular_on;
    }
    float diffuse = diffuse_cosine(L, N, T_shade, V);
    float specular = fragment_specular(T_shade, L, V);
    return base * diffuse * mix(1.0, ao, 0.5) * diffuse_on + vec3(specular) * specular_on;
}

// The frame the point gs describes is lit in: V toward the camera, T along its ribbon, S across
// it and W the ribbon's normal, toward the camera.
void ribbon_frame(out vec3 V, out vec3 T, out vec3 S, out vec3 W) {
    V = normalize(camera_position - gs.position);
    T = segment_tangent();
    S = normalize(gs.side);
    W = normalize(V - dot(V, T) * T);
}

// A fiber's or a whole-yarn ribbon's normal at v across its ribbon (−1 … 1): a thin cylinder's,
// turning from the side S through the ribbon normal W.
vec3 ribbon_normal(vec3 S, vec3 W, float v) {
    return normalize(S * v + W * sqrt(max(1.0 - v * v, 0.0)));
}

// The colour of the point gs describes, seen along V: T its tangent, S its ribbon's side and W
// its ribbon normal (toward the camera), N and T_shade the normal and tangent it is lit by,
// q its place in the ply's cross-section (ply half-widths), radial its distance from the
// ply's center, ao_w the distance AO's weight where it is not smoothstep(radial) (−1), k a
// core's λ² and x_ply where a core's point lies across its ply, in E.
vec3 yarn_color(vec3 V, vec3 T, vec3 S, vec3 W, vec3 N, vec3 T_shade, vec3 q, float radial, float ao_w, float k, float x_ply) {
    vec3 base = texelFetch(curve_colors, ivec2(int(gs_curve() + 0.5), 0), 0).rgb;
    if (color_mode == 1) {
        base = kind_color(gs.kind);
    } else if (color_mode == 3) {
        // Level of detail: red at λ = 0 (cores only), green at λ = 1 (every real fiber),
        // blue for whole-yarn ribbons.
        base = kind_is_whole_yarn(gs.kind) ? vec3(0.15, 0.3, 0.95) : mix(vec3(0.95, 0.15, 0.1), vec3(0.2, 0.9, 0.2), gs.lambda);
    } else if (color_mode == 2) {
        base = vec3(0.9, 0.3, 0.2) * float(gs.ply == 0.0) + vec3(0.2, 0.8, 0.3) * float(gs.ply == 1.0) + vec3(0.2, 0.4, 0.95) * float(gs.ply >= 2.0);
    }
    if (kind_is_whole_yarn(gs.kind)) {
        q = N - dot(N, T) * T;
        // A whole-yarn ribbon stands for sub-pixel fibers whose normals turn about each fiber,
        // not about the yarn: the ribbon's own cylinder normal would light the part of it that
        // neighbouring yarns leave visible (the side facing up and out at grazing views) as
        // the side of one thick cylinder.
        sub_pixel = 1.0;
    }
    if (use_pbr) {
        vec3 back;
        fiber_albedos(fiber_sigma_a_of(base), dot(V, T_shade), pbr_albedo, back);
        // Under an environment the lights keep the fitted constant × the yarn colour: the
        // material's backscattering (local only: nothing of what passes through the shadowing
        // yarns) left the knit swatch 29 % too dark there (FIDELITY.md).
        pbr_between = env_light_count == 0 ? fiber_backscatter(pbr_albedo, back) : base * pbr_multiple_env;
    }
    vec3 color;
    if (env_light_count == 0) {
        vec3 L = normalize(light_direction);
        float ao = ao_enabled ? (ao_w >= 0.0 ? mix(ao_min, 1.0, ao_w) : distance_ao(radial, ao_min)) : 1.0;
        if (ao_enabled && kind_is_whole_yarn(gs.kind)) {
            // A whole-yarn ribbon: the AO of the fibers a camera sees of the yarn (coverage.rs).
            ao = mix(ao_min, 1.0, yarn_visible_ao);
        }
        float visibility = shadow_visibility(gs.position);
        if (self_shadows_enabled) {
            visibility *= self_shadow(q, T, L, self_shadow_density);
        }
        vec3 direct = light_color * light_response(L, N, T_shade, V, base, ao);
        // The physically based model's ambient: the constant surround (the path tracer's
        // `constant` emitter) scattered by the fiber's own albedo and between fibers
        // (shading.glsl fiber_ambient) over the share of the sphere its ply leaves open, not
        // the yarn colour's Lambert term (a thin yarn passes on far more of the light from
        // behind it than a semi-infinite fiber mass of that colour: FIDELITY.md).
        vec3 ambient_albedo = use_pbr ? fiber_ambient(pbr_albedo, ao_enabled ? ply_sky_visibility(q, T, pbr_ply_density) : 1.0) : base * ao;
        color = ambient_albedo * ambient_color * ambient_on + direct * visibility;
    } else {
        // Where the fragment is in its yarn's cross-section, in yarn radii (ambient table).
        vec3 Ty = normalize(gs.yarn_tangent);
        vec3 yarn_pos;
        if (kind_is_core(gs.kind)) {
            // Standing for the whole ply (λ < 1) the core self-shadows as the fibers a camera
            // sees first of it: at their mean center, x across the ply and the front fiber's
            // height toward the camera (src/coverage.rs), not at the inner fibers of its
            // texture (which lie under those fibers: measured, the swatch under the studio
            // kept ×0.49 of its light with self-shadows where the exact pass keeps ×0.61).
            vec3 q_front = S * (sign(gs.uv.y) * min(x_ply, 1.0)) + W * visible_depth_at(x_ply);
            yarn_pos = (gs.yarn_offset + mix(q_front, q, k) * yarn.ply_half_width) / ambient_yarn_radius;
        } else if (kind_is_whole_yarn(gs.kind)) {
            // A whole-yarn ribbon self-shadows as the fibers a camera sees first of its yarn:
            // at their mean center, across the yarn where the fragment lies and their height
            // toward the camera (src/coverage.rs yarn_visible_depth), not at 0.9 of the radius
            // on its normal's side, where the light meets few fibers (measured under the
            // studio with self-shadows: the trellis's far view kept ×0.86 of the lights, its
            // fibers ×0.66, FIDELITY.md).
            float x = clamp(gs.uv.y, -1.0, 1.0);
            vec3 q_front = S * x + W * profile_at(yarn_visible_depth, x, false);
            yarn_pos = q_front * yarn.yarn_half_width / ambient_yarn_radius;
        } else {
            yarn_pos = gs.yarn_offset / ambient_yarn_radius;
        }
        // The SH remainder's irradiance at N, through the fiber-level ambient table.
        // The table's visibilities are of opaque fibers; what the fibers pass on between them
        // is added back by the multi-bounce fit (environment.glsl multi_bounce).
        bool table = ao_enabled && ambient_table_enabled;
        float table_n = table ? ambient_lookup(yarn_pos, Ty, N).g : 1.0;
        if (use_pbr) {
            // The physically based model: the remainder's mean radiance over the sphere
            // (env_sh[0] · Y_00, of irradiance / π), scattered by the fiber from every side as
            // the classic light's constant surround (shading.glsl fiber_ambient).
            vec3 mean_radiance = max(env_sh[0] * 0.282095, vec3(0.0));
            // Its visible share: the ambient table's cosine visibilities about N and −N
            // together cover the sphere (without the table, the ply's closed form).
            float v_sky = 1.0;
            if (ao_enabled) {
                v_sky = ambient_table_enabled ? 0.5 * (table_n + ambient_lookup(yarn_pos, Ty, -N).g) : ply_sky_visibility(q, T, pbr_ply_density);
            }
            color = fiber_ambient(pbr_albedo, v_sky) * mean_radiance * ambient_on;
        } else {
            vec3 a = table ? multi_bounce(table_n, base) : vec3(1.0);
            color = base * sh9_irradiance(N) * a * ambient_on;
        }
        for (int i = 0; i < env_light_count; i++) {
            vec3 L = env_light_direction[i];
            vec3 visibility = vec3(env_shadow_visibility(i, gs.position));
            if (self_shadows_enabled) {
                visibility *= ambient_table_enabled ? multi_bounce(ambient_lookup(yarn_pos, Ty, L).r, base) : vec3(self_shadow(q, T, L, self_shadow_density));
            }
            color += env_light_color[i] * light_response(L, N, T_shade, V, base, 1.0) * visibility;
        }
    }
    return color;
}
