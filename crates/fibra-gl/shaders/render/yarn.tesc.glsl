#version 450 core
// Yarn pass, tessellation control: frustum culling and level of detail per yarn segment
// (seed §15, Wu & Yuksel 2017). Isoline count = K·(1 + n): per ply one core fiber and n real
// fibers, n = n_max·λ²; segments per isoline from the segment's screen length. Built with
// FIBRA_HALO_PASS (the halo pass), the whole-yarn ribbons or the yarn's center past cores;
// with FIBRA_CAPPED_FLYAWAYS, the flyaways of the fibers the isolines' cap leaves out.
#include "render/yarn_common.glsl"
layout(vertices = 4) out;
in vec4 v_position_z[];
in vec4 v_normal_curve[];
in vec2 v_speeds[];
out vec4 tc_position_z[];
out vec4 tc_normal_curve[];
out vec2 tc_speeds[];
patch out float tc_lambda;
patch out float tc_fibers_per_ply;
patch out float tc_yarn_level; // 1: the line is the yarn's center (a whole-yarn ribbon below yarn_lod_px, or the halo pass)

uniform bool cull_enabled;
uniform float yarn_lod_px;       // a yarn narrower than this is one ribbon (0: never)
uniform float segment_px;        // target screen length of one fiber segment
uniform float segment_bend;      // > 0: the most the yarn turns within one segment, radians
uniform int forced_segments;     // > 0: fixed segments per isoline (tests)
uniform float z_step;            // finest sample spacing along the yarn, yarn units

#ifdef FIBRA_HALO_PASS
// The halo pass's segments past cores, in segment_px (main).
const float HALO_SEGMENT_SCALE = 4.0;
#else
uniform bool yarn_level_in_halo_pass; // whole-yarn ribbons are drawn by the halo pass
#endif

#ifdef FIBRA_CAPPED_FLYAWAYS
#include "yarn/fiber.glsl"
// The capped fibers this patch draws, by index into the fiber table, four a vector (a patch
// output takes a vector slot, and llvmpipe has 30: yarn.tese.glsl).
patch out vec4 tc_capped[MAX_ISOLINES / 4];

// Whether fiber `index` has a loop or hair period within z ∈ [lo, hi] (its migration
// periods there, yarn/fiber.glsl fiber_point_in_yarn; more than MAX_PERIODS_CHECKED: assumed
// so). Twin: src/capped.rs.
bool flyaway_within(int index, float lo, float hi) {
    FiberSample f = fiber_sample(index);
    float a = migration_phase(lo, yarn.fiber_pitch, yarn.migration_rate, f.theta0);
    float b = migration_phase(hi, yarn.fiber_pitch, yarn.migration_rate, f.theta0);
    int first = migration_period(min(a, b));
    int last = migration_period(max(a, b));
    if (last - first > MAX_PERIODS_CHECKED) {
        return true;
    }
    for (int p = first; p <= last; p++) {
        uint kind = period_entry(index, f, p).kind;
        if (kind == PERIOD_LOOP || kind == PERIOD_HAIR) {
            return true;
        }
    }
    return false;
}
#endif

void main() {
    tc_position_z[gl_InvocationID] = v_position_z[gl_InvocationID];
    tc_normal_curve[gl_InvocationID] = v_normal_curve[gl_InvocationID];
    tc_speeds[gl_InvocationID] = v_speeds[gl_InvocationID];
    if (gl_InvocationID != 0) {
        return;
    }
    vec3 p1 = v_position_z[1].xyz;
    vec3 p2 = v_position_z[2].xyz;
    vec3 center = 0.5 * (p1 + p2);
    float reach = yarn_reach_world();
    float radius = 0.5 * length(p2 - p1) + reach;
    bool visible = true;
    if (cull_enabled) {
        for (int i = 0; i < 6; i++) {
            if (dot(frustum_planes[i].xyz, center) + frustum_planes[i].w < -radius) {
                visible = false;
            }
        }
    }
    float dist = max(length(center - camera_position), 1e-6);
    float px_per_unit = pixels_per_unit_at_1 / dist;
    float lambda = lod_lambda_at(dist);
    // The last fiber drawn fades in (yarn.geom.glsl, fiber_fade).
    int n = int(floor(lod_fiber_count(lambda) + 0.5));
    float w_yarn = 2.0 * yarn.yarn_half_width * yarn.yarn_scale * px_per_unit;
    bool yarn_level = lod_enabled && w_yarn < yarn_lod_px;
    int isolines = yarn_level ? 1 : int(yarn.ply_count) * (1 + n);
    float len_px = length(p2 - p1) * px_per_unit;
    float len_yarn = abs(v_position_z[2].w - v_position_z[1].w);
    int finest = max(1, int(ceil(len_yarn / z_step)));
    // Segments by screen length, and where the yarn bends at least one per segment_bend of the
    // turn between the patch's end tangents (estimated from its Catmull-Rom chords), up to one
    // per pixel of the patch: with one segment per patch a knit loop is drawn as its control
    // polygon, inside the curve the exact pass draws (the glove's patches turn by 45° at the
    // median). Measured against the exact pass: the glove's middle view +3.4 % luminance with
    // segments by length alone, +1.1 % with 30°. Sub-pixel patches get no more: at the far
    // views that doubled the segments and cost +27 to +31 % of the frame, for the glove's far
    // view +2.0 % → +0.5 % (FIDELITY.md, ninth pass).
    vec3 chord_a = p2 - v_position_z[0].xyz;
    vec3 chord_b = v_position_z[3].xyz - p1;
    float chords = length(chord_a) * length(chord_b);
    float bend = acos(chords > 0.0 ? clamp(dot(chord_a, chord_b) / chords, -1.0, 1.0) : 1.0);
    int by_length = int(ceil(len_px / segment_px));
    int by_bend = segment_bend > 0.0 ? min(int(ceil(bend / segment_bend)), int(ceil(len_px))) : 1;
    int segments = forced_segments > 0 ? forced_segments : clamp(max(by_length, by_bend), 1, min(finest, MAX_SEGMENTS));
#ifdef FIBRA_HALO_PASS
    // The halo pass (yarn.geom.glsl, BENCHMARKS.md), in two draws of a program each
    // (HALO_PART). Part 1: the whole-yarn ribbons, widened for their halo (the main pass leaves
    // them to it). Part 2: the yarn's center where its cores stand for fibers they do not draw
    // (a halo weight at the patch's farthest point: λ < 1 there, or capped fibers narrower than
    // 2 ω_LoD, yarn_common.glsl strip_halo_weight_at; the geometry stage weighs each segment's
    // ends), for
    // the strips of halo past its radius, in segments HALO_SEGMENT_SCALE times longer than the
    // fibers': their inner edge is the yarn's ragged outline, not an edge of theirs, and
    // llvmpipe's cost is mostly per triangle. Either way the line is the yarn's center.
    if (HALO_PART == 1) {
        isolines = yarn_level ? 1 : 0;
    } else {
        isolines = !yarn_level && yarn_halo_reach > 0.0 && strip_halo_weight_at(dist + radius) > 0.0 ? 1 : 0;
        if (forced_segments <= 0) {
            segments = clamp(int(ceil(len_px / (HALO_SEGMENT_SCALE * segment_px))), 1, min(finest, MAX_SEGMENTS));
        }
    }
    n = 0;
    float yarn_line = 1.0;
#else
    // With a halo pass the whole-yarn ribbons are its own (part 1).
    isolines = yarn_level && yarn_level_in_halo_pass ? 0 : isolines;
#ifdef FIBRA_CAPPED_FLYAWAYS
    // The capped fibers' flyaways (yarn_common.glsl capped_flyaway_weight_at), where a fiber at
    // the patch's nearest point is over ω_LoD wide: one isoline per capped fiber with a loop
    // or hair period within the patch (most have none), 64 a draw, listed for the next stage.
    int count = 0;
    int listed[MAX_ISOLINES];
    if (!yarn_level && capped_flyaway_weight_at(dist - radius) > 0.0) {
        int m = int(yarn.fibers_per_ply);
        int skip = MAX_ISOLINES * (capped_batch - 1);
        float z1 = v_position_z[1].w, z2 = v_position_z[2].w;
        for (int ply = 0; ply < int(yarn.ply_count) && count < MAX_ISOLINES; ply++) {
            for (int f = full_detail_fibers(); f < m && count < MAX_ISOLINES; f++) {
                int index = ply * m + f;
                if (flyaway_within(index, min(z1, z2), max(z1, z2))) {
                    if (skip > 0) {
                        skip--;
                    } else {
                        listed[count++] = index;
                    }
                }
            }
        }
    }
    for (int i = 0; i < MAX_ISOLINES / 4; i++) {
        ivec4 q = ivec4(listed[4 * i], listed[4 * i + 1], listed[4 * i + 2], listed[4 * i + 3]);
        tc_capped[i] = vec4(q);
    }
    isolines = count;
#endif
    float yarn_line = yarn_level ? 1.0 : 0.0;
#endif
    tc_lambda = lambda;
    tc_fibers_per_ply = yarn_level ? 0.0 : float(n);
    tc_yarn_level = yarn_line;
    gl_TessLevelOuter[0] = visible ? float(isolines) : 0.0;
    gl_TessLevelOuter[1] = visible ? float(segments) : 0.0;
}
