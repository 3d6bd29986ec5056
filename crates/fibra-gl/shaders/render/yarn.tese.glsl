#version 450 core
// Yarn pass, tessellation evaluation: isoline j of a patch is, per ply, the core fiber
// (first line) or real fiber j−1 (outermost first), seed §17; built with
// FIBRA_CAPPED_FLYAWAYS a fiber the cap leaves to the core; in the halo pass the yarn center.
#include "render/yarn_eval.glsl"
layout(isolines, equal_spacing) in;
in vec4 tc_position_z[];
in vec4 tc_normal_curve[];
in vec2 tc_speeds[];
patch in float tc_lambda;
patch in float tc_fibers_per_ply;
patch in float tc_yarn_level;
#ifdef FIBRA_CAPPED_FLYAWAYS
patch in vec4 tc_capped[MAX_ISOLINES / 4];
#endif

out TeOut {
#include "render/te_out.glsl"
} te;

void main() {
    int per_ply = 1 + int(tc_fibers_per_ply);
    int line = int(round(gl_TessCoord.y * gl_TessLevelOuter[0]));
    int ply = line / per_ply;
    int fiber = line % per_ply - 1;
#ifdef FIBRA_CAPPED_FLYAWAYS
    // A capped fiber with a flyaway in this patch (yarn.tesc.glsl).
    int index = int(tc_capped[line / 4][line % 4]);
    ply = index / int(yarn.fibers_per_ply);
    fiber = index % int(yarn.fibers_per_ply);
#endif
    vec4 cp[4] = vec4[4](tc_position_z[0], tc_position_z[1], tc_position_z[2], tc_position_z[3]);
    // The rest pose's end speeds of this segment: z(t) of a material point is fixed in motion.
    vec2 speeds = vec2(tc_speeds[1].x, tc_speeds[2].y);
#ifdef FIBRA_HALO_PASS
    // The halo pass: the yarn center only (yarn.tesc.glsl), a whole-yarn ribbon (kind 4) or
    // the line of the halo past cores (kind 5).
    YarnVertex v = eval_yarn_center(cp, tc_normal_curve[1].xyz, tc_normal_curve[2].xyz, speeds, gl_TessCoord.x);
    v.kind = HALO_PART == 2 ? 5.0 : 4.0;
#else
    YarnVertex v = eval_yarn_vertex(cp, tc_normal_curve[1].xyz, tc_normal_curve[2].xyz, speeds, gl_TessCoord.x, ply, fiber);
    if (tc_yarn_level > 0.5) {
        // Yarn-level LOD: one ribbon along the yarn center (kind 4).
        v = eval_yarn_center(cp, tc_normal_curve[1].xyz, tc_normal_curve[2].xyz, speeds, gl_TessCoord.x);
    }
#endif
    te.position = v.position;
    te.tangent = v.tangent;
    te.kind = v.kind;
    te.period = float(v.period);
    te.ply = v.ply;
    te.radial = v.radial;
    te.z = v.z;
    te.curve = tc_normal_curve[1].w;
    te.lambda = tc_lambda;
    te.fiber = float(fiber);
    te.t = gl_TessCoord.x;
    te.patch_id = float(gl_PrimitiveID);
    te.offset = v.offset;
    te.yarn_offset = v.yarn_offset;
    te.yarn_tangent = v.yarn_tangent;
    te.tangent_rate = v.tangent_rate;
    // An open curve's padding points hold negative speeds (src/yarn_data.rs FREE_END_SPEED):
    // a free end is marked in the curve's index, which is read rounded (a varying of its own
    // cost 3 % of the glove's far frame in instructions: FIDELITY.md, twelfth pass).
    bool free_start = gl_TessCoord.x == 0.0 && tc_speeds[0].x < 0.0;
    bool free_finish = gl_TessCoord.x == 1.0 && tc_speeds[3].x < 0.0;
    te.curve += free_start || free_finish ? FREE_END_MARK : 0.0;
    gl_Position = clip_from_world * vec4(v.position, 1.0);
}
