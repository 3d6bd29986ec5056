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
};

// Yarn-space position of line `fiber` (−1 = the core) of ply `ply` at z.
vec3 yarn_point(int ply, int fiber, float z, out int period, out uint kind) {
    if (fiber < 0) {
        period = 0;
        kind = 0u;
        return ply_center_in_yarn(uint(ply), z);
    }
    int index = ply * int(yarn.fibers_per_ply) + fiber;
    FiberPoint q = fiber_point_in_yarn(index, fiber_sample(index), z);
    period = q.period;
    kind = q.kind + 1u;
    return q.p;
}

// The yarn center itself (the yarn-level LOD ribbon, kind 4).
YarnVertex eval_yarn_center(vec4 cp[4], vec3 n1, vec3 n2, float t) {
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
    v.z = segment_arc_length(t, cp[1].w, cp[2].w, length(m1) / yarn.yarn_scale, length(m2) / yarn.yarn_scale);
    return v;
}

YarnVertex eval_yarn_vertex(vec4 cp[4], vec3 n1, vec3 n2, float t, int ply, int fiber) {
    vec3 p0 = cp[0].xyz, p1 = cp[1].xyz, p2 = cp[2].xyz, p3 = cp[3].xyz;
    vec3 m1, m2;
    catmull_rom_segment(p0, p1, p2, p3, yarn.knot_alpha, m1, m2);
    vec3 center = hermite_position(p1, p2, m1, m2, t);
    vec3 d = hermite_derivative(p1, p2, m1, m2, t);
    vec3 T = unit_tangent(d, p2 - p1);
    vec3 N = frame_normal(n1, n2, T, t);
    vec3 B = cross(T, N);
    float z = segment_arc_length(t, cp[1].w, cp[2].w, length(m1) / yarn.yarn_scale, length(m2) / yarn.yarn_scale);
    int period;
    uint kind;
    vec3 p = yarn_point(ply, fiber, z, period, kind);
    // Fiber tangent: the curve's analytic tangent plus the fiber's yarn-space slope dp/dz
    // (one step of z_step/8; the frame's own turning is neglected).
    float h = 1e-3 * yarn.fiber_pitch;
    int period_h;
    uint kind_h;
    vec3 ph = yarn_point(ply, fiber, z + h, period_h, kind_h);
    vec2 dp = (ph.xy - p.xy) / h;
    YarnVertex v;
    v.position = center + yarn.yarn_scale * (p.x * N + p.y * B);
    v.tangent = normalize(T + dp.x * N + dp.y * B);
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
