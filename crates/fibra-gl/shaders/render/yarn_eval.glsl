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
// The span in t (centered on the vertex) over which the yarn center's own turning is taken
// (cheap: no fiber point).
const float CENTER_RATE_STEP = 0.02;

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
    v.tangent = unit_tangent(hermite_derivative(cp[1].xyz, cp[2].xyz, m1, m2, t), cp[2].xyz - cp[1].xyz);
    v.kind = 4.0;
    v.period = 0;
    v.ply = 0.0;
    v.radial = 0.8;
    v.offset = vec3(0.0);
    v.yarn_offset = vec3(0.0);
    v.yarn_tangent = v.tangent;
    v.z = segment_arc_length(t, cp[1].w, cp[2].w, speeds.x, speeds.y);
    // How the tangent turns along z (eval_yarn_vertex): central, a step either side.
    float ta = t - 0.5 * CENTER_RATE_STEP, tb = t + 0.5 * CENTER_RATE_STEP;
    vec3 Ta = unit_tangent(hermite_derivative(cp[1].xyz, cp[2].xyz, m1, m2, ta), cp[2].xyz - cp[1].xyz);
    vec3 Tb = unit_tangent(hermite_derivative(cp[1].xyz, cp[2].xyz, m1, m2, tb), cp[2].xyz - cp[1].xyz);
    float dz = segment_arc_length(tb, cp[1].w, cp[2].w, speeds.x, speeds.y) - segment_arc_length(ta, cp[1].w, cp[2].w, speeds.x, speeds.y);
    v.tangent_rate = abs(dz) > 1e-9 ? (Tb - Ta) / dz : vec3(0.0);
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
    // one to follow it between vertices (yarn.geom.glsl segment_bend_terms: the chord's linear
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
    // The tangent a step before and after along the yarn center, its frame and the slope
    // carried there (central: the center turns unevenly within a patch).
    vec3 raws[2];
    float zs[2];
    for (int k = 0; k < 2; k++) {
        float tk = t + (k == 0 ? -0.5 : 0.5) * CENTER_RATE_STEP;
        vec3 Tk = unit_tangent(hermite_derivative(p1, p2, m1, m2, tk), p2 - p1);
        vec3 Nk = frame_normal(n1, n2, Tk, tk);
        vec3 Bk = cross(Tk, Nk);
        zs[k] = segment_arc_length(tk, cp[1].w, cp[2].w, speeds.x, speeds.y);
        vec2 dpk = dp + ddp * (zs[k] - z);
        raws[k] = Tk + dpk.x * Nk + dpk.y * Bk;
    }
    float dz = zs[1] - zs[0];
    vec3 tangent = normalize(raw);
    YarnVertex v;
    v.position = center + yarn.yarn_scale * (p.x * N + p.y * B);
    v.tangent = tangent;
    v.tangent_rate = abs(dz) > 1e-9 ? (normalize(raws[1]) - normalize(raws[0])) / dz : vec3(0.0);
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
