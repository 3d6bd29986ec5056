#version 450 core
// Yarn pass, geometry stage: every fiber segment becomes a camera-facing ribbon (seed §7, §17).
// The core fiber's ribbon has the ply's width, widened by λ² as real fibers drop out with
// distance (seed §16); real fibers get their own width. A segment that crosses the free end of
// a hair period is dropped: that cuts the isoline into hairs (seed §10).
//
// Built with FIBRA_HALO_PASS (the halo pass, drawn after the main one), the line is the yarn's
// center where the yarn stands for fibers it does not draw (yarn.tesc.glsl), and the halo of
// the flyaways of those fibers reaches yarn_halo_reach past where the halo starts
// (yarn_halo_start, at most the yarn's radius) on both sides, drawn sparsely by the fragment
// stage. A whole-yarn ribbon (kind 4) is widened to that reach (no triangle more: llvmpipe's
// cost is mostly per triangle). Past cores (kind 5, drawn by the main pass) the halo is two
// strips of its own from the halo's start out (within R the fibers no core stands for: those
// beyond their own ply's E and, seen two plies one before the other, in no core's reach;
// src/coverage.rs), rasterized at pixel
// centers and blended (the fragment stage takes each pixel's share of the halo), lit here per
// vertex as a whole-yarn ribbon's edge (yarn_shading.glsl). The main pass runs none of the
// halo's work.
#include "render/yarn_common.glsl"
#include "yarn/flyaway.glsl"
layout(lines) in;
#ifdef FIBRA_HALO_PASS
layout(triangle_strip, max_vertices = 8) out;
#else
layout(triangle_strip, max_vertices = 4) out;
#endif

in TeOut {
#include "render/te_out.glsl"
} te[];

out GsOut {
#include "render/gs_out.glsl"
} gs;

#ifdef FIBRA_HALO_PAST_CORES
#include "render/yarn_shading.glsl"
#endif

uniform bool show_core;
uniform bool show_regular;
uniform bool show_loop;
uniform bool show_hair;
uniform float min_width_px; // ribbons never thinner than this many pixels (MSAA resolves them)
uniform bool end_caps;      // lengthen cores and whole-yarn ribbons at free ends (main())
uniform bool curved_tangents; // the tangent between vertices follows its turning (segment_bulge)

bool kind_shown(float kind) {
    if (kind < 0.5 || kind > 3.5) return show_core;
    if (kind < 1.5) return show_regular;
    if (kind < 2.5) return show_loop;
    return show_hair;
}

// π/4: a half-ellipse's area over its bounding rectangle's (the cores' end caps, main()).
const float END_CAP_AREA = 0.7853982;

// How far a free end's cap reaches, in the end's depth (main()): the expected cover past the
// ribbon's end line of fibers of optical depth τ through the end, over the cover the ribbon
// shows, (1 − 2(1 − e^(−τ/2))/τ) / (1 − e^(−τ)); 1/4 for few fibers, 1 for many.
float end_cap_fill(float tau) {
    if (tau < 1e-3) {
        return 0.25;
    }
    return (1.0 - 2.0 * (1.0 - exp(-0.5 * tau)) / tau) / (1.0 - exp(-tau));
}

#ifdef FIBRA_HALO_PASS
// How far (pixels) a strip past cores reaches beyond the halo: about the half diagonal of a
// pixel, so that a pixel the halo touches from outside has its center on the strip.
const float STRIP_PAD_PX = 0.75;
// gs.halo_weight and gs.halo_level of the vertices emitted next.
float emit_halo_weight = 1.0;
float emit_halo_level = 0.0;
#endif

// The tangent between the segment's ends T0, T1, from their turning over the segment m_i =
// (dT/dz)_i · (z1 − z0) (yarn_eval.glsl): the cubic Hermite of T0, m0, T1, m1 is the linear
// blend gs.tangent.xyz plus s(1 − s)[(m0 − m1)/2 + (1 − 2s)(T0 − T1 + (m0 + m1)/2)]; drawn is
// its even part, s(1 − s)·bulge with bulge = (m0 − m1)/2, the same at every vertex
// (yarn_shading.glsl segment_tangent). The odd part is nought at the ends and the middle and
// would take three more floats a vertex: llvmpipe's cost grew by +20 % of the glove's far frame
// with them, +3.4 % without (instructions, BENCHMARKS.md, sixteenth pass), for light within
// 0.2 points (the glove's far view +0.55 % against +0.36 %). The linear blend alone cuts across
// the fibers' helices between vertices, the yarn turning and the fiber turning about its ply at
// once, and made the glove's middle view +2.0 % too bright in specular (FIDELITY.md, sixteenth
// pass). A rate unknown at both ends (the exact pass's polylines, sample steps apart) keeps the
// linear blend (no bulge). Each m is held to MAX_SEGMENT_TURN, against a rate gone wild (a
// flyaway's kink already gives none): an S-shaped patch tilted 45° in its middle needs about
// 3.3 (the waving yarns of cli_fidelity.rs at twice the framing distance, in the default
// colour, with the whole cubic: +1.83 % in luminance held to 2, +0.88 % to 4).
const float MAX_SEGMENT_TURN = 4.0;
vec3 emit_bulge = vec3(0.0);

void segment_bulge() {
    if (!curved_tangents) {
        return;
    }
    float dz = te[1].z - te[0].z;
    vec3 m[2];
    for (int i = 0; i < 2; i++) {
        vec3 r = te[i].tangent_rate;
        vec3 mi = dot(r, r) > 0.0 ? r * dz : te[1].tangent - te[0].tangent;
        float len = length(mi);
        m[i] = len > MAX_SEGMENT_TURN ? mi * (MAX_SEGMENT_TURN / len) : mi;
    }
    emit_bulge = 0.5 * (m[0] - m[1]);
}

// The outputs of a vertex of end i at q (side: its ribbon's side, v: where it lies across).
void set_vertex(int i, vec3 q, vec3 side, float v, float kind, float lambda, float core_lambda) {
#ifdef FIBRA_HALO_PASS
    gs.halo_weight = emit_halo_weight;
    gs.halo_level = emit_halo_level;
    gs.halo_v = v;
#endif
    gs.position = q;
    gs.tangent = vec4(te[i].tangent, float(i));
    gs.side = side;
    gs.uv = vec2(te[i].z / yarn.fiber_pitch, v);
    gs.kind = kind;
    gs.radial = te[i].radial;
    gs.offset = te[i].offset;
    gs.yarn_offset = te[i].yarn_offset;
    gs.yarn_tangent = te[i].yarn_tangent;
    gs.tangent_bulge = vec4(emit_bulge, te[i].curve);
    gs.ply = te[i].ply;
    gs.lambda = lambda;
    gs.core_lambda = core_lambda;
    gl_Position = clip_from_world * vec4(q, 1.0);
}

void emit_vertex(int i, vec3 q, vec3 side, float v, float kind, float lambda, float core_lambda) {
    set_vertex(i, q, side, v, kind, lambda, core_lambda);
    EmitVertex();
}

#ifdef FIBRA_HALO_PAST_CORES
// The colour of the vertex set last: a whole-yarn ribbon's edge there, lit as the fragment
// stage lights one (yarn_shading.glsl). A strip is a pixel or less across and its pixels
// each show a flyaway or nothing: lit per fragment it cost a fifth of the trellis's distant
// frame on llvmpipe (BENCHMARKS.md).
vec3 halo_vertex_color() {
    vec3 V, T, S, W;
    ribbon_frame(V, T, S, W);
    vec3 N = ribbon_normal(S, W, clamp(gs.uv.y, -1.0, 1.0));
    return yarn_color(V, T, S, W, N, T, gs.offset, gs.radial, -1.0, 1.0, 0.0);
}
#endif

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
#ifdef FIBRA_CAPPED_FLYAWAYS
    // A capped fiber shows its flyaways only: the core's texture holds its regular periods.
    if (te[0].kind < 1.5 && te[1].kind < 1.5) {
        return;
    }
#endif
    float lambda = te[0].lambda;
    segment_bulge();
#ifdef FIBRA_HALO_PASS
    // Past cores, each end's own λ and halo weight: a segment whose ends both have none (every
    // fiber drawn, or capped fibers too wide for the halo) has no halo.
    bool band = HALO_PART == 2;
    float halo_lambda[2];
    float strip_weights[2];
    for (int i = 0; i < 2; i++) {
        float d = length(camera_position - te[i].position);
        halo_lambda[i] = band ? lod_lambda_at(d) : lambda;
        strip_weights[i] = band ? strip_halo_weight_at(d) : 0.0;
    }
    if (band && max(strip_weights[0], strip_weights[1]) <= 0.0) {
        return;
    }
#endif
    float half_yarn;
    if (kind_is_whole_yarn(kind)) {
        // Yarn-level LOD: the whole yarn as one ribbon.
        half_yarn = yarn.yarn_half_width;
    } else if (kind_is_core(kind)) {
        // Core: from the inner fibers' extent at full detail to the whole ply at λ = 0 (seed
        // §16), by the λ of each end (below), so that neighbouring patches meet.
        half_yarn = core_half_width_at(lambda);
    } else {
        half_yarn = yarn.fiber_radius / yarn.yarn_scale;
    }
    vec3 sides[2];
    float half_ws[2];
    float cap_half_ws[2];
    float v_spans[2];
    float core_lambdas[2];
    for (int i = 0; i < 2; i++) {
        vec3 p = te[i].position;
        vec3 view = normalize(camera_position - p);
        vec3 side = cross(te[i].tangent, view);
        float len = length(side);
        sides[i] = len > 1e-6 ? side / len : normalize(cross(te[i].tangent, vec3(0.0, 0.0, 1.0) + view));
        float dist = length(camera_position - p);
        float min_half = 0.5 * min_width_px * dist / pixels_per_unit_at_1;
        // A core's λ at this end (1 with LOD off; the exact pass draws no cores).
        core_lambdas[i] = kind_is_core(kind) ? lod_lambda_at(dist) : lambda;
        v_spans[i] = 1.0;
        if (kind_is_core(kind)) {
            half_yarn = core_half_width_at(core_lambdas[i]);
            v_spans[i] = core_v_span(core_lambdas[i]);
        }
        float half_w = max(half_yarn * yarn.yarn_scale, (kind_is_core(kind) || kind_is_whole_yarn(kind)) ? 0.0 : min_half);
        if (!kind_is_core(kind) && !kind_is_whole_yarn(kind)) {
            // The fiber fading in or out with λ: a narrower ribbon covers less of its pixels.
            half_w *= fiber_fade(lambda, te[0].fiber);
#ifdef FIBRA_CAPPED_FLYAWAYS
            // A capped fiber's flyaway widening in as the capped fibers' halo fades out.
            half_w *= capped_flyaway_weight_at(dist);
#endif
        }
        cap_half_ws[i] = half_w;
        if (kind_is_core(kind) && core_lambdas[i] < 1.0) {
            // Standing for fibers not drawn (λ < 1), the core spans its whole ply: past its
            // texture's extent (v_span) the fibers not drawn cover their share sparsely there
            // (yarn.frag.glsl core_alpha), their loops and hairs within the ply's semi-axis.
            v_spans[i] *= yarn.ply_half_width / max(half_yarn, 1e-12);
            half_w = yarn.ply_half_width * yarn.yarn_scale;
        }
        half_ws[i] = half_w;
    }
    // A core or whole-yarn ribbon ends flat at its center line's depth, where the fibers it
    // stands for end on a cross-section across the yarn (semi-axes a across, b in depth). Seen
    // at an angle, a row at v (in a) of that end reaches past the line by up to
    // b·sqrt(1 − v²)·|T·V| along the yarn (T the yarn's tangent, V toward the camera), but only
    // the fibers there deeper than that cover it: Beer-Lambert through the uniform fibers, at
    // depth d past the line a pixel sees the share (D − d)/2D of the row's optical depth τ (D =
    // the row's half-depth), so its expected cover integrates to D·(1 − 2(1 − e^(−τ/2))/τ), where
    // the ribbon shows 1 − e^(−τ) (end_cap_fill). At a free end the ribbon is lengthened by
    // that, averaged over the rows (π/4) with τ through the center: 2 N W / (π a) for N fibers W
    // wide in an ellipse (FIDELITY.md, twelfth pass: the straight yarns' LOD pictures were a
    // pixel short at each end). A ply's cross-section is its ellipse scaled to the ribbon's
    // half-width a (depth b = a·e_short/e_long), the whole yarn's a disc (b = a).
    vec3 caps[2] = vec3[2](vec3(0.0), vec3(0.0));
    if (end_caps && (kind_is_core(kind) || kind_is_whole_yarn(kind))) {
        bool core = kind_is_core(kind);
        float depth_ratio = core
            ? min(yarn.ellipse_short, yarn.ellipse_long) / max(max(yarn.ellipse_short, yarn.ellipse_long), 1e-9)
            : 1.0;
        for (int i = 0; i < 2; i++) {
            if (is_free_end(te[i].curve)) {
                vec3 view = normalize(camera_position - te[i].position);
                vec3 axis = te[i].yarn_tangent;
                float along = dot(axis, view);
                vec3 outward = axis - along * view;
                float len = length(outward);
                float a = cap_half_ws[i];
                float fibers = core
                    ? float(yarn.fibers_per_ply) - lod_fiber_count(core_lambdas[i])
                    : float(yarn.ply_count * yarn.fibers_per_ply);
                float tau = 4.0 * fibers * yarn.fiber_radius / (FIBRA_PI * max(a, 1e-12));
                if (len > 1e-6) {
                    float reach = END_CAP_AREA * depth_ratio * a * abs(along) * end_cap_fill(tau);
                    caps[i] = (i == 0 ? -1.0 : 1.0) * (reach / len) * outward;
                }
            }
        }
    }
#ifndef FIBRA_HALO_PASS
    for (int i = 0; i < 2; i++) {
        for (int s = -1; s <= 1; s += 2) {
            float h = half_ws[i];
            emit_vertex(i, te[i].position + caps[i] + float(s) * h * sides[i], sides[i], float(s) * v_spans[i] * h / max(h, 1e-12), kind, lambda, core_lambdas[i]);
        }
    }
    EndPrimitive();
#else
    // v keeps the ribbon's slope across, so |v| past 1 is beyond the yarn's radius; reach:
    // yarn_halo_reach·E past the halo's start, yarn_halo_start radii (src/coverage.rs
    // halo_reach).
    float reach_world = yarn_halo_reach * yarn.ply_half_width * yarn.yarn_scale;
    if (!band) {
        for (int i = 0; i < 2; i++) {
            for (int s = -1; s <= 1; s += 2) {
                float h = half_ws[i];
                float outer = max(h, yarn_halo_start * h + reach_world);
                emit_vertex(i, te[i].position + caps[i] + float(s) * outer * sides[i], sides[i], float(s) * outer / max(h, 1e-12), kind, lambda, lambda);
            }
        }
        EndPrimitive();
        return;
    }
#ifdef FIBRA_HALO_PAST_CORES
    // Past cores, the whole yarn's halo of the fibers they do not draw: its level at the share
    // drawn, which already leaves out the flyaways of the real fibers drawn, so weighed by 1
    // (strip_halo_weight_at; it was weighed by 1 − λ² as well, which counted the drawn fibers
    // twice: FIDELITY.md, ninth pass), and past λ = 1 the capped fibers' halo fading out.
    // (Drawn with MSAA, a strip's pixels kept at least one sample each where they showed a
    // flyaway, and a fitted 0.7 made up for it: FIDELITY.md, sixth and seventh passes.)
    // Each strip reaches a pixel past the halo (STRIP_PAD_PX), so that every pixel the halo
    // overlaps from outside has its center on the strip: the fragment stage takes its share of
    // the pixel (strip_halo_alpha), v in yarn radii as on a ribbon, from yarn_halo_start. (A
    // pixel astride R with its center within had none when the strips started at R, the cores
    // covering most of it: FIDELITY.md, seventh pass.)
    for (int s = -1; s <= 1; s += 2) {
        for (int i = 0; i < 2; i++) {
            float h = half_ws[i];
            float pad = STRIP_PAD_PX * length(camera_position - te[i].position) / pixels_per_unit_at_1;
            emit_halo_weight = strip_weights[i];
            emit_halo_level = halo_level_of(halo_lambda[i]);
            // The inner vertex (where the halo starts) and the outer, lit alike, as the yarn's
            // edge.
            set_vertex(i, te[i].position + float(s) * yarn_halo_start * h * sides[i], sides[i], float(s) * yarn_halo_start, kind, lambda, halo_lambda[i]);
            vec3 color = halo_vertex_color();
            gs.halo_color = color;
            EmitVertex();
            float outer = yarn_halo_start * h + reach_world + pad;
            set_vertex(i, te[i].position + float(s) * outer * sides[i], sides[i], float(s) * outer / max(h, 1e-12), kind, lambda, halo_lambda[i]);
            gs.halo_color = color;
            EmitVertex();
        }
        EndPrimitive();
    }
#endif
#endif
}
