// Environment lighting (crates/fibra-light/src/split.rs; docs/lighting.md): N directional
// lights, each with a layer of a shadow-map array, and an order-2 spherical-harmonics
// remainder; the fiber-level ambient table (crates/fibra-gen/src/ambient_table.rs).
// Compiled in only with FIBRA_ENV (yarn_program_with): llvmpipe ran yarn.frag.glsl's
// environment branch behind `env_light_count == 0` whatever the count said (a third of the
// default frame at 1280×720, BENCHMARKS.md). Without it the count is the constant 0.
#ifdef FIBRA_ENV
uniform int env_light_count;                         // 0: the single light, constant ambient
#else
const int env_light_count = 0;
#endif
uniform vec3 env_light_direction[ENV_MAX_LIGHTS];    // toward the light, unit
uniform vec3 env_light_color[ENV_MAX_LIGHTS];        // irradiance at normal incidence / π
uniform mat4 env_shadow_from_world[ENV_MAX_LIGHTS];
uniform float env_shadow_bias[ENV_MAX_LIGHTS];
uniform sampler2DArrayShadow env_shadow_maps;
uniform vec3 env_sh[9];                              // SH irradiance coefficients / π
uniform bool ambient_table_enabled;
uniform sampler3D ambient_table;                     // r: visibility, g: cosine visibility
uniform float ambient_yarn_radius;                   // R, yarn units

// The 9 real SH basis functions at unit d (Ramamoorthi & Hanrahan 2001). Twin:
// fibra-light split.rs sh9_basis.
vec3 sh9_irradiance(vec3 d) {
    float b[9] = float[9](
        0.282095,
        0.488603 * d.y,
        0.488603 * d.z,
        0.488603 * d.x,
        1.092548 * d.x * d.y,
        1.092548 * d.y * d.z,
        0.315392 * (3.0 * d.z * d.z - 1.0),
        1.092548 * d.x * d.z,
        0.546274 * (d.x * d.x - d.y * d.y));
    vec3 e = vec3(0.0);
    for (int i = 0; i < 9; i++) {
        e += env_sh[i] * b[i];
    }
    return max(e, vec3(0.0));
}

// Light i's shadow-map visibility: one bilinear depth-compare tap at four offsets (a 2×2-texel
// PCF), the layer's own bias.
float env_shadow_visibility(int i, vec3 world) {
    if (!shadows_enabled) {
        return 1.0;
    }
    vec4 q = env_shadow_from_world[i] * vec4(world, 1.0);
    vec3 p = q.xyz / q.w;
    float sum = 0.0;
    for (int k = 0; k < 4; k++) {
        vec2 o = (vec2(k & 1, k >> 1) - 0.5) * shadow_texel;
        sum += texture(env_shadow_maps, vec4(p.xy + o, float(i), p.z - env_shadow_bias[i]));
    }
    return 0.25 * sum;
}

// The ambient table at a point `yarn_pos` (from the yarn axis, in yarn radii R, world
// vector) for direction `w` about the yarn tangent `Ty`: (visibility along w, cosine-weighted
// visibility of the hemisphere about w). Texture axes: s = r, t = (Δφ + π)/2π, p = (cos θ + 1)/2,
// Δφ measured from the point's outward radial direction toward Ty × e_r. Twin:
// fibra-gen ambient_table.rs AmbientTable::cell_at.
vec2 ambient_lookup(vec3 yarn_pos, vec3 Ty, vec3 w) {
    vec3 radial = yarn_pos - dot(yarn_pos, Ty) * Ty;
    float r = length(radial);
    vec3 e_r = r > 1e-5 ? radial / r : normalize(abs(Ty.x) < 0.9 ? cross(Ty, vec3(1.0, 0.0, 0.0)) : cross(Ty, vec3(0.0, 1.0, 0.0)));
    float ct = clamp(dot(w, Ty), -1.0, 1.0);
    vec3 wp = w - ct * Ty;
    float dphi = atan(dot(cross(e_r, wp), Ty), dot(e_r, wp));
    vec3 st = vec3(clamp(r, 0.0, 1.0), (dphi + FIBRA_PI) / FIBRA_TAU, 0.5 * (ct + 1.0));
    return texture(ambient_table, st).rg;
}

// Visibility v seen through the light the yarn's own fibers pass on (interreflection between
// fibers of albedo rho): Jimenez, Wu, Pesce & Jarabo, "Practical Real-Time Strategies for
// Accurate Indirect Occlusion" (SIGGRAPH 2016 course; GTAO), Eq. 10, the cubic fit of
// multi-bounce occlusion, max(v, ((a v + b) v + c) v) with a = 2.0404 rho - 0.3324,
// b = -4.7951 rho + 0.6417, c = 2.7552 rho + 0.6903, per colour channel.
vec3 multi_bounce(float v, vec3 rho) {
    vec3 a = 2.0404 * rho - 0.3324;
    vec3 b = -4.7951 * rho + 0.6417;
    vec3 c = 2.7552 * rho + 0.6903;
    return max(vec3(v), ((a * v + b) * v + c) * v);
}
