#version 450 core
// Exact-geometry reference pass, vertex stage: one vertex of a CPU-generated fiber polyline
// (src/fiber_lines.rs), handed to the yarn pass's own geometry and fragment stages
// (render/yarn.geom.glsl, render/yarn.frag.glsl) in the TeOut block that
// render/yarn.tese.glsl writes, so the same ribbons and shading apply to every fiber.
#include "render/yarn_common.glsl"
layout(location = 0) in vec4 position_z; // world position, yarn-space z
layout(location = 1) in vec4 tangent;    // world tangent (snorm16), w unused
layout(location = 2) in vec4 info;       // kind (1 regular, 2 loop, 3 hair), ply, radial × 255, 0
layout(location = 3) in float curve;
layout(location = 4) in vec4 offset_in;  // from the ply center, world, ÷ LINES_OFFSET_RANGE (snorm16)
layout(location = 5) in vec4 yarn_offset_in; // from the yarn axis, world, ply half-widths ÷ LINES_YARN_OFFSET_RANGE
layout(location = 6) in vec4 yarn_tangent_in; // the yarn axis' world tangent (snorm16)

out TeOut {
#include "render/te_out.glsl"
} te;

void main() {
    te.position = position_z.xyz;
    te.tangent = normalize(tangent.xyz);
    te.kind = info.x;
    // The CPU already cut polylines at hair ends: one period per strip, no segment breaks.
    te.period = 0.0;
    te.ply = info.y;
    te.radial = info.z / 255.0;
    te.z = position_z.w;
    te.curve = curve;
    te.lambda = 1.0;
    te.fiber = 0.0;
    te.t = 0.0;
    te.patch_id = 0.0;
    // Where the fiber lies in its ply's cross-section, world, in ply half-widths (self-shadows).
    te.offset = offset_in.xyz * LINES_OFFSET_RANGE;
    // Where the fiber lies relative to the yarn axis, world directions, yarn units, and the
    // axis' tangent (the ambient table under an environment), as render/yarn_eval.glsl sets
    // them for a real fiber.
    te.yarn_offset = yarn_offset_in.xyz * (LINES_YARN_OFFSET_RANGE * yarn.ply_half_width);
    te.yarn_tangent = normalize(yarn_tangent_in.xyz);
    // Unknown: the polyline's vertices are a sample step apart, and its tangent is blended
    // linearly between them (yarn.geom.glsl).
    te.tangent_rate = vec3(0.0);
    gl_Position = clip_from_world * vec4(position_z.xyz, 1.0);
}
