#version 450 core
// Yarn pass, geometry stage: every fiber segment becomes a camera-facing ribbon (seed §7, §17).
// The core fiber's ribbon has the ply's width, widened by λ² as real fibers drop out with
// distance (seed §16); real fibers get their own width. A segment that crosses the free end of
// a hair period is dropped: that cuts the isoline into hairs (seed §10). A core standing for
// its ply's fibers (λ < 1) is widened past the ply (ply_halo_reach), a whole-yarn ribbon past
// the yarn (yarn_halo_reach): the halo of the flyaways of the fibers not drawn, which the
// fragment stage draws sparsely beyond the ribbon's own edge.
#include "render/yarn_common.glsl"
#include "yarn/flyaway.glsl"
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

in TeOut {
#include "render/te_out.glsl"
} te[];

out GsOut {
#include "render/gs_out.glsl"
} gs;

uniform bool show_core;
uniform bool show_regular;
uniform bool show_loop;
uniform bool show_hair;
uniform bool depth_only;         // the shadow-map pass (yarn.frag.glsl): no halo
uniform float min_width_px; // ribbons never thinner than this many pixels (MSAA resolves them)

bool kind_shown(float kind) {
    if (kind < 0.5 || kind > 3.5) return show_core;
    if (kind < 1.5) return show_regular;
    if (kind < 2.5) return show_loop;
    return show_hair;
}

void emit_vertex(int i, vec3 q, vec3 side, float v, float kind, float lambda, float core_lambda) {
    gs.position = q;
    gs.tangent = te[i].tangent;
    gs.side = side;
    gs.uv = vec2(te[i].z / yarn.fiber_pitch, v);
    gs.kind = kind;
    gs.radial = te[i].radial;
    gs.curve = te[i].curve;
    gs.ply = te[i].ply;
    gs.offset = te[i].offset;
    gs.yarn_offset = te[i].yarn_offset;
    gs.yarn_tangent = te[i].yarn_tangent;
    gs.lambda = lambda;
    gs.core_lambda = core_lambda;
    gl_Position = clip_from_world * vec4(q, 1.0);
    EmitVertex();
}

void main() {
    // Hair periods end in a free tip: no segment joins them to the next period.
    if (segment_breaks(int(te[0].period), int(te[1].period), te[0].kind > 2.5)) {
        return;
    }
    // A segment's kind is its start's (a loop or hair period starts at a trough).
    float kind = te[0].kind;
    if (!kind_shown(kind)) {
        return;
    }
    float lambda = te[0].lambda;
    float half_yarn;
    float v_span = 1.0;
    if (kind > 3.5) {
        // Yarn-level LOD: the whole yarn as one ribbon.
        half_yarn = yarn.yarn_half_width;
    } else if (kind < 0.5) {
        // Core: from the inner fibers' extent at full detail to the whole ply at λ = 0 (seed
        // §16), by the λ of each end (below), so that neighbouring patches meet.
        half_yarn = core_half_width_at(lambda);
    } else {
        half_yarn = yarn.fiber_radius / yarn.yarn_scale;
    }
    // The halo (yarn.frag.glsl sparse_alpha) widens the ribbon itself rather than adding
    // strips: v keeps its slope across, so |v| past v_span (a core) or past 1 (a whole-yarn
    // ribbon) is beyond the fibers' own extent. A core widens only on the side away from the
    // yarn's axis: the other lies over the yarn's own plies, where hairs change neither what
    // is covered nor, much, its light (a ply on the axis: both sides).
#ifdef FIBRA_NO_HALO
    bool halo = false;
#else
    bool halo = !depth_only && (kind > 3.5 || kind < 0.5);
#endif
    float out_side = 0.0;
    bool on_axis = length(te[0].yarn_offset) < 1e-6 * yarn.ply_half_width;
    // A core widens at both ends where either stands for its ply's fibers (λ < 1), as the
    // fragment stage reads it from the interpolated λ.
    bool core_halo = kind < 0.5 && ply_halo_reach > 0.0
        && min(lod_lambda_at(length(camera_position - te[0].position)), lod_lambda_at(length(camera_position - te[1].position))) < 1.0;
    for (int i = 0; i < 2; i++) {
        vec3 p = te[i].position;
        vec3 view = normalize(camera_position - p);
        vec3 side = cross(te[i].tangent, view);
        float len = length(side);
        side = len > 1e-6 ? side / len : normalize(cross(te[i].tangent, vec3(0.0, 0.0, 1.0) + view));
        if (i == 0) {
            out_side = dot(side, te[0].yarn_offset);
        }
        float dist = length(camera_position - p);
        float min_half = 0.5 * min_width_px * dist / pixels_per_unit_at_1;
        // A core's λ at this end (1 with LOD off; the exact pass draws no cores).
        float core_lambda = kind < 0.5 ? lod_lambda_at(dist) : lambda;
        if (kind < 0.5) {
            half_yarn = core_half_width_at(core_lambda);
            v_span = core_v_span(core_lambda);
        }
        float half_w = max(half_yarn * yarn.yarn_scale, (kind < 0.5 || kind > 3.5) ? 0.0 : min_half);
        if (kind > 0.5 && kind < 3.5) {
            // The fiber fading in or out with λ: a narrower ribbon covers less of its pixels.
            half_w *= fiber_fade(lambda, te[0].fiber);
        }
        // How far each side reaches (world units): the halo ends (1 + ply_halo_reach)·E from a
        // ply's center, yarn_halo_reach·E past a whole yarn's radius (src/coverage.rs
        // halo_reach).
        float outer = half_w;
        if (halo && kind > 3.5) {
            outer = half_w + yarn_halo_reach * yarn.ply_half_width * yarn.yarn_scale;
        } else if (halo && core_halo) {
            outer = (1.0 + ply_halo_reach) * yarn.ply_half_width * yarn.yarn_scale;
        }
        for (int s = -1; s <= 1; s += 2) {
            bool widen = kind > 3.5 || on_axis || float(s) * out_side > 0.0;
            float reach = widen ? outer : half_w;
            emit_vertex(i, p + float(s) * reach * side, side, float(s) * v_span * reach / max(half_w, 1e-12), kind, lambda, core_lambda);
        }
    }
    EndPrimitive();
}
