// The yarn pass's per-vertex work, shared by the render and the capture (parity) programs:
// the Hermite yarn center and frame at t, then the core fiber (ply center) or a real fiber.
#include "render/yarn_common.glsl"
#include "curve/hermite.glsl"
#include "curve/catmull_rom.glsl"
#include "curve/frame.glsl"
#include "curve/arc_length.glsl"
#include "yarn/fiber.glsl"

struct YarnVertex {
    vec3 position;   // world
    vec3 tangent;    // world, unit
    float kind;      // 0 core, 1 regular, 2 loop, 3 hair
    int period;
    float ply;
    float radial;    // distance from the ply center / ply half-width
    float z;         // yarn-space z
    vec3 offset;     // from the ply center, world, in ply half-widths (self-shadows)
    vec3 yarn_offset; // from the yarn center, world, yarn units (a core: its ply center)
    vec3 yarn_tangent; // the yarn center's tangent, world, unit
    vec3 tangent_rate; // d(tangent)/dz, world, per yarn unit (yarn.geom.glsl: the tangent between vertices)
};

// The step either side of a vertex along z (in fiber pitches) of its tangent and its rate of
// turning (eval_yarn_vertex).
const float TANGENT_RATE_STEP = 0.02;

// The slope dz/dt of the arc length's cubic (curve/arc_length.glsl) at t, s = (s0, s1, speed0,
// speed1), in yarn units per t.
float arc_speed(float t, vec4 s) {
    return (6.0 * t * t - 6.0 * t) * (s.x - s.y) + (3.0 * t * t - 4.0 * t + 1.0) * s.z
         + (3.0 * t * t - 2.0 * t) * s.w;
}

// How the yarn center's unit tangent T turns with t: (P'' − (P''·T)T) / |P'|, with P'' = 6At + 2B
// the Hermite's second derivative (curve/hermite.glsl's A, B) and d = P'(t).
vec3 center_turning(vec3 p0, vec3 p1, vec3 m0, vec3 m1, float t, vec3 d, vec3 T) {
    vec3 a = 2.0 * p0 + m0 - 2.0 * p1 + m1;
    vec3 b = -3.0 * p0 - 2.0 * m0 + 3.0 * p1 - m1;
    vec3 dd = 6.0 * a * t + 2.0 * b;
    float speed = length(d);
    return speed > 0.0 ? (dd - dot(dd, T) * T) / speed : vec3(0.0);
}

// Yarn-space position of line `fiber` (−1 = the core) of ply `ply` at z; f: the fiber's
// table entry (fiber_sample, read once per vertex), unused for the core.
vec3 yarn_point(int ply, int fiber, FiberSample f, float z, out int period, out uint kind) {
    if (fiber < 0) {
        period = 0;
        kind = 0u;
        return ply_center_in_yarn(uint(ply), z);
    }
    FiberPoint q = fiber_point_in_yarn(ply * int(yarn.fibers_per_ply) + fiber, f, z);
    period = q.period;
    kind = q.kind + 1u;
    return q.p;
}

// The yarn center itself (the yarn-level LOD ribbon, kind 4).
// `speeds`: the rest pose's |P'(0)|, |P'(1)| of the segment in yarn units (yarn_data.rs), so
// z(t) is the rest pose's at every t (reference §3.6).
YarnVertex eval_yarn_center(vec4 cp[4], vec3 n1, vec3 n2, vec2 speeds, float t) {
    vec3 m1, m2;
    catmull_rom_segment(cp[0].xyz, cp[1].xyz, cp[2].xyz, cp[3].xyz, yarn.knot_alpha, m1, m2);
    YarnVertex v;
    v.position = hermite_position(cp[1].xyz, cp[2].xyz, m1, m2, t);
    vec3 d = hermite_derivative(cp[1].xyz, cp[2].xyz, m1, m2, t);
    v.tangent = unit_tangent(d, cp[2].xyz - cp[1].xyz);
    v.kind = 4.0;
    v.period = 0;
    v.ply = 0.0;
    v.radial = 0.8;
    v.offset = vec3(0.0);
    v.yarn_offset = vec3(0.0);
    v.yarn_tangent = v.tangent;
    v.z = segment_arc_length(t, cp[1].w, cp[2].w, speeds.x, speeds.y);
    // How the tangent turns along z (eval_yarn_vertex).
    float dz_dt = arc_speed(t, vec4(cp[1].w, cp[2].w, speeds));
    v.tangent_rate = abs(dz_dt) > 1e-12 ? center_turning(cp[1].xyz, cp[2].xyz, m1, m2, t, d, v.tangent) / dz_dt : vec3(0.0);
    return v;
}

YarnVertex eval_yarn_vertex(vec4 cp[4], vec3 n1, vec3 n2, vec2 speeds, float t, int ply, int fiber) {
    vec3 p0 = cp[0].xyz, p1 = cp[1].xyz, p2 = cp[2].xyz, p3 = cp[3].xyz;
    vec3 m1, m2;
    catmull_rom_segment(p0, p1, p2, p3, yarn.knot_alpha, m1, m2);
    vec3 center = hermite_position(p1, p2, m1, m2, t);
    vec3 d = hermite_derivative(p1, p2, m1, m2, t);
    vec3 T = unit_tangent(d, p2 - p1);
    vec3 N = frame_normal(n1, n2, T, t);
    vec3 B = cross(T, N);
    float z = segment_arc_length(t, cp[1].w, cp[2].w, speeds.x, speeds.y);
    FiberSample f = FiberSample(0u, 0.0, 0.0, 0.0, 0u, 0u);
    if (fiber >= 0) {
        f = fiber_sample(ply * int(yarn.fibers_per_ply) + fiber);
    }
    int period;
    uint kind;
    vec3 p = yarn_point(ply, fiber, f, z, period, kind);
    // Fiber tangent: the curve's analytic tangent plus the fiber's yarn-space slope dp/dz (the
    // frame's own turning is neglected), and how it turns along z, for the stages after this
    // one to follow it between vertices (yarn.geom.glsl segment_bulge: the chord's linear
    // blend of its ends' tangents cut across the fibers' helices and the yarn's bends, +2.0 %
    // in luminance on the glove, FIDELITY.md, sixteenth pass). Central differences a step H
    // either side: dp/dz and d²p/dz² to (2πH/α)²/6 and /12 of a helix of pitch α (0.26 % and
    // 0.13 %), z's rounding (a float of the curve's arc length, a few hundred yarn units at
    // most) under 1 % of H. Where a loop or hair period starts or ends within H (a flyaway's
    // kink) the side within the vertex's own period gives the slope, and no rate.
    float big_h = TANGENT_RATE_STEP * abs(yarn.fiber_pitch);
    int period_a, period_b;
    uint kind_a, kind_b;
    vec3 pa = yarn_point(ply, fiber, f, z - big_h, period_a, kind_a);
    vec3 pb = yarn_point(ply, fiber, f, z + big_h, period_b, kind_b);
    bool smooth_a = period_a == period || (kind_a == kind && kind <= 1u);
    bool smooth_b = period_b == period || (kind_b == kind && kind <= 1u);
    vec2 dp;
    vec2 ddp = vec2(0.0);
    if (smooth_a && smooth_b) {
        dp = (pb.xy - pa.xy) / (2.0 * big_h);
        ddp = (pb.xy - 2.0 * p.xy + pa.xy) / (big_h * big_h);
    } else if (smooth_b) {
        dp = (pb.xy - p.xy) / big_h;
    } else {
        dp = (p.xy - pa.xy) / big_h;
    }
    vec3 raw = T + dp.x * N + dp.y * B;
    // Its turning along z: raw' = T' + d²p/dz²·(N, B) + dp/dz·(N', B'). T' is the center's
    // (center_turning); N = the end normals' blend n made ⟂ T (curve/frame.glsl), so with u =
    // n − (n·T)T, u' = (n2 − n1) − ((n2 − n1)·T + n·T')T − (n·T)T' and N' = (u' − (u'·N)N)/|u|;
    // B' = T' × N + T × N'. Then the unit tangent's share of it (below).
    float dz_dt = arc_speed(t, vec4(cp[1].w, cp[2].w, speeds));
    vec3 raw_turn = vec3(0.0);
    if (abs(dz_dt) > 1e-12) {
        vec3 T_t = center_turning(p1, p2, m1, m2, t, d, T);
        vec3 n = mix(n1, n2, t);
        vec3 u = n - dot(n, T) * T;
        vec3 du = (n2 - n1) - (dot(n2 - n1, T) + dot(n, T_t)) * T - dot(n, T) * T_t;
        float lu = length(u);
        vec3 N_t = lu > 1e-6 ? (du - dot(du, N) * N) / lu : vec3(0.0);
        vec3 B_t = cross(T_t, N) + cross(T, N_t);
        raw_turn = (T_t + dp.x * N_t + dp.y * B_t) / dz_dt + ddp.x * N + ddp.y * B;
    }
    vec3 tangent = normalize(raw);
    YarnVertex v;
    v.position = center + yarn.yarn_scale * (p.x * N + p.y * B);
    v.tangent = tangent;
    v.tangent_rate = (raw_turn - dot(raw_turn, tangent) * tangent) / length(raw);
    v.kind = float(kind);
    v.period = period;
    v.ply = float(ply);
    vec3 c = ply_center_in_yarn(uint(ply), z);
    v.radial = length(p.xy - c.xy) / yarn.ply_half_width;
    vec2 o = (p.xy - c.xy) / yarn.ply_half_width;
    v.offset = o.x * N + o.y * B;
    v.yarn_offset = p.x * N + p.y * B;
    v.yarn_tangent = T;
    v.z = z;
    return v;
}
