#version 450 core
// Yarn pass, fragment stage: core-fiber texture on the core ribbons, cylinder normals on real
// fibers; ambient (with distance AO) + diffuse + cylinder specular or Kajiya-Kay; under an
// environment, N lights with shadow maps and an SH remainder through the ambient table.
//
// How the halo works: built with FIBRA_HALO_PASS, this stage draws the halo pass: whole-yarn
// ribbons widened past the yarn's radius (kind 4), and the strips yarn.geom.glsl lays past it
// where cores at λ < 1 stand for the yarn (kind 5). A pixel past the radius shows a flyaway
// with probability P in cells fixed on the cloth (sparse_alpha) and is discarded before any
// shading otherwise; one it shows is lit as a whole-yarn ribbon's edge (on the strips, per
// vertex by the geometry stage: llvmpipe's cost there is per fragment). On a widened ribbon
// v at each sample says which samples lie within the radius (interpolateAtSample): a pixel
// astride it covers the ribbon's share of those and the halo's of the others (gl_SampleMask,
// some_samples). The strips are rasterized at pixel centers and blended over each pixel's
// samples: a pixel shows the halo of the share of it the halo overlaps (strip_halo_alpha;
// per-sample rasterization of pixel-thin triangles was most of the strips' cost on llvmpipe,
// BENCHMARKS.md). The main pass runs none of this, and the halo pass none of the cores' and
// fibers' code (its two parts are programs of their own, FIBRA_HALO_RIBBONS and
// FIBRA_HALO_PAST_CORES): llvmpipe runs every instruction of a shader for every fragment,
// whatever its branches say (the halo's work in the main pass cost +45 % of a distant frame,
// BENCHMARKS.md).
#include "render/yarn_common.glsl"
#include "yarn/noise.glsl"

in GsOut {
#include "render/gs_out.glsl"
} gs;

layout(location = 0) out vec4 frag_color;

#include "render/yarn_shading.glsl"

uniform sampler2D core_normal_depth;   // rg normal.xy, b depth, a coverage
uniform sampler2D core_direction_radial; // rg direction (across, along), b radial, a coverage
uniform bool depth_only;             // the shadow-map pass: coverage only

// cos ψ of a core's fragment: the view against its ply's radial direction, both across the
// yarn (the ply's ellipse has its short axis along the radial, Zhao et al. 2016 Eq. 4); −1
// for a ply on the yarn's axis (no radial direction: the profile's mean over every ψ).
float core_cos_psi(vec3 V) {
    vec3 Ty = normalize(gs.yarn_tangent);
    vec3 r = gs.yarn_offset - dot(gs.yarn_offset, Ty) * Ty;
    vec3 w = V - dot(V, Ty) * Ty;
    float lr = length(r);
    float lw = length(w);
    return lr < 1e-6 * yarn.ply_half_width || lw < 1e-6 ? -1.0 : abs(dot(r, w)) / (lr * lw);
}

// How a pixel shows the halo's fibers, narrower than it, that cover the fraction α of it.
// Alpha-to-coverage alone spreads α evenly, every pixel its share of samples, so a sparse
// halo touches every pixel it crosses (the swatch's distant views covered 4 % more pixels
// than the exact fibers without their flyaways, FIDELITY.md). Fibers do not: a pixel holds
// some of them with a probability P ≥ α, measured on the yarn model's fibers for the pixel's
// size (yarn_common.glsl halo_touch_at: `rate` = −ln(1 − P), thinned by the halo's weight and
// the pixel's share of it), and then they cover α/P of it on average. Each pixel is drawn
// once, where its center falls in a cell of the ply's cross-section and length (a fiber's
// diameter across, HALO_CELL_LENGTH along: fixed on the cloth, so the pattern moves with it),
// and covered through alpha-to-coverage by α/P with probability P (at most α·samples, so
// that a covered pixel keeps a sample): the same light on average, and the pixels the fibers
// touch. (P was first taken as Poisson, 1 − exp(−α/w) for fibers w wide, with w 2.5 fibers
// fitted on the swatch: silk1's straight yarn then covered 2.5 % fewer pixels than its fibers
// and with one fiber rayon1's 3.4 % more, FIDELITY.md, thirteenth pass.) Cells sixteen fibers
// long draw short strokes along the yarn where single cells were a dust of dots close up.
const float HALO_CELL_LENGTH = 16.0;

float sparse_alpha(vec2 uv, float x_ply, float alpha, float rate) {
    float p = min(max(1.0 - exp(-rate), alpha), alpha * float(max(gl_NumSamples, 1)));
    float cell_x = 2.0 * yarn.fiber_radius / (yarn.ply_half_width * yarn.yarn_scale);
    float cell_z = HALO_CELL_LENGTH * cell_x * yarn.ply_half_width / yarn.fiber_pitch;
    uint key = hash_u32(uint(gs_curve() + 0.5) * 8u + uint(gs.ply + 0.5));
    ivec2 cell = ivec2(floor(uv.x / cell_z), floor(sign(uv.y) * x_ply / cell_x));
    uint h = hash_u32(key ^ hash_u32(uint(cell.x) ^ hash_u32(uint(cell.y) + 0x9e3779b9u)));
    return float(h >> 8) * (1.0 / 16777216.0) < p ? alpha / max(p, 1e-6) : 0.0;
}

// A core's covered fraction at texture coordinates uv (its λ², k): within the core's own
// extent (|uv.y| ≤ v_span) the texture's fibrous silhouette at full detail (texture_alpha:
// the texture's coverage there), blended as fibers drop out to what the ply's fibers cover
// across it, seen at cos ψ, and as sparsely as they touch the pixels there (sparse_alpha,
// ply_touch_at); nothing past it (the halo past the yarn is the halo pass's). x_ply: where uv
// lies across the ply, in E.
float core_alpha(vec2 uv, float core_lambda, float cos_psi, float texture_alpha, out float x_ply) {
    float k = core_lambda * core_lambda;
    float v_span = core_v_span(core_lambda);
    x_ply = abs(uv.y) / v_span * core_half_width_at(core_lambda) / yarn.ply_half_width;
    bool past = abs(uv.y) > v_span;
    if (past && x_ply >= 1.0) {
        return 0.0;
    }
    float pixel_fibers = length(camera_position - gs.position) / (pixels_per_unit_at_1 * 2.0 * yarn.fiber_radius);
    float rate, share;
    ply_undrawn_at(halo_level_of(core_lambda), x_ply, pixel_fibers, rate, share);
    float seen = coverage_at(x_ply, cos_psi);
    float mean = coverage_at(x_ply, -1.0);
    // The rates are over every view: the fibers cross a pixel as often as they cover it.
    rate *= mean > 0.0 ? seen / mean : 1.0;
    float c = seen * share;
    if (!past && texture_alpha >= 0.5) {
        // On a fiber of the texture: covered by it (k) and by the others (1 − k).
        return mix(c, 1.0, k);
    }
    return sparse_alpha(uv, x_ply, (1.0 - k) * c, (1.0 - k) * rate);
}

// The pixel's samples (at most 16, one bit each in a mask), and the mask of them all.
int sample_count() {
    return clamp(gl_NumSamples, 1, 16);
}

int all_samples() {
    return (1 << sample_count()) - 1;
}

#ifdef FIBRA_HALO_PASS
// The samples of this pixel whose v lies within [−1, 1] (a widened whole-yarn ribbon's own
// width), as a sample mask (v at each sample's own position, wherever the driver puts them),
// and the mean v of the others.
int samples_within_yarn(out float v_out) {
    int n = sample_count();
    int mask = 0;
    float sum = 0.0;
    for (int i = 0; i < n; i++) {
        // (One float, not uv's two: half llvmpipe's per-sample interpolation.)
        float vs = interpolateAtSample(gs.halo_v, i);
        bool inside = abs(vs) <= 1.0;
        mask |= inside ? 1 << i : 0;
        sum += inside ? 0.0 : vs;
    }
    v_out = sum / float(max(n - bitCount(mask), 1));
    return mask;
}
#endif

// The first share · |mask| samples of mask, rounded up or down at random (u ∈ [0, 1): the
// expected count is share · |mask|), at least one where share > 0 (a halo pixel already drawn
// with probability P).
int some_samples(int mask, float share, float u) {
    int keep = int(floor(clamp(share, 0.0, 1.0) * float(bitCount(mask)) + u));
    keep = share > 0.0 ? max(keep, 1) : keep;
    int out_mask = 0;
    for (int i = 0; i < sample_count(); i++) {
        bool take = (mask & (1 << i)) != 0 && bitCount(out_mask) < keep;
        out_mask |= take ? 1 << i : 0;
    }
    return out_mask;
}

#ifdef FIBRA_HALO_PASS
// The halo's α/P at v past a yarn's radius where the pixel shows a flyaway, else 0
// (sparse_alpha), of a share of the pixel: the whole yarn's halo at x = 1 + (distance − S)/E,
// S where it starts (yarn_halo_start; v is in yarn radii R, held at S for the center of a
// pixel astride it: on a widened ribbon, whose own width is R, |v| > 1 there), past cores
// (kind 5) of the fibers not drawn there (yarn.geom.glsl).
float halo_alpha_at(float v, float share) {
    float x = 1.0 + max(abs(v) - yarn_halo_start, 0.0) * yarn.yarn_half_width / yarn.ply_half_width;
    int i = min(int(gs.halo_level), HALO_LEVELS - 2);
    float t = gs.halo_level - float(i);
    float a = gs.halo_weight * mix(halo_level_at(i, x), halo_level_at(i + 1, x), t);
    float pixel_fibers = length(camera_position - gs.position) / (pixels_per_unit_at_1 * 2.0 * yarn.fiber_radius);
    float rate = gs.halo_weight * share * mix(halo_touch_at(i, x, pixel_fibers), halo_touch_at(i + 1, x, pixel_fibers), t);
    return sparse_alpha(vec2(gs.uv.x, v), x, a * share, rate);
}
#endif

#ifdef FIBRA_HALO_PAST_CORES
// A strip past cores is rasterized at pixel centers and blended over the pixel's samples
// (YarnRenderer::issue), drawn about a pixel past the halo (yarn.geom.glsl): a pixel shows
// the halo of the share of it that lies within [S, S + reach] across (S where the halo
// starts; its footprint in v, |∇v| wide), at the middle of that share: the fibers of that
// share cross it (sparse_alpha), the light of the share when they do.
float strip_halo_alpha() {
    float v = abs(gs.halo_v);
    float half_footprint = 0.5 * length(vec2(dFdx(gs.halo_v), dFdy(gs.halo_v)));
    float v_reach = yarn_halo_start + yarn_halo_reach * yarn.ply_half_width / yarn.yarn_half_width;
    float lo = max(v - half_footprint, yarn_halo_start);
    float hi = min(v + half_footprint, v_reach);
    if (hi <= lo) {
        return 0.0;
    }
    float share = (hi - lo) / max(2.0 * half_footprint, 1e-6);
    return halo_alpha_at(sign(gs.halo_v) * 0.5 * (lo + hi), share);
}
#endif

void main() {
#ifndef FIBRA_HALO_PAST_CORES
    gl_SampleMask[0] = -1;
#endif
    if (depth_only && gs.kind > 0.5) {
        frag_color = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    // x_ply: where the fragment lies across a core's ply, in E; halo_alpha: the halo pass's
    // α/P (below), −1 in the main pass.
    float x_ply = 0.0;
    float halo_alpha = -1.0;
#ifdef FIBRA_HALO_PAST_CORES
    // Whether a pixel of the halo shows a flyaway is decided before anything is shaded, since
    // most show none; on a strip, of the share of the pixel it covers (strip_halo_alpha).
    halo_alpha = strip_halo_alpha();
    if (halo_alpha < 0.0625) {
        discard;
    }
#elif defined(FIBRA_HALO_PASS)
    // Whether a pixel of the halo shows a flyaway is decided before anything is shaded, since
    // most show none. A widened ribbon's samples within the yarn's radius (inside) are the
    // ribbon's: a pixel with some of them is the ribbon's, or astride its edge.
    float v_out = 0.0;
    int inside = samples_within_yarn(v_out);
    bool astride = inside != 0 && inside != all_samples();
    // The halo at the pixel's center, or for a pixel astride, at its samples' past the edge.
    float halo_out = halo_alpha_at(inside == 0 ? gs.uv.y : v_out, 1.0);
    if (inside == 0) {
        halo_alpha = halo_out;
        if (halo_alpha < 0.0625) {
            discard;
        }
    }
#endif
#ifdef FIBRA_HALO_PAST_CORES
    // The strips past cores are lit per vertex (yarn.geom.glsl): a whole-yarn ribbon's edge.
    vec3 color = gs.halo_color;
    float alpha = halo_alpha;
#else
    vec3 V, T, S, W;
    ribbon_frame(V, T, S, W);
    float v = clamp(gs.uv.y, -1.0, 1.0);
    vec3 N;
    vec3 T_shade = T;
    float radial;
    float ao_w = -1.0;  // the distance AO's weight where it is not smoothstep(radial)
    vec3 q = gs.offset; // position in the ply cross-section, ply half-widths
    float alpha = 1.0;  // covered fraction of the pixel (alpha-to-coverage)
    // A core's λ² (its texture's share against the ply it stands for) and where the fragment
    // lies across its ply, in E.
    float k = 1.0;
    if (kind_is_core(gs.kind)) {
        k = gs.core_lambda * gs.core_lambda;
        float v_span = core_v_span(gs.core_lambda);
        // Past the core's own extent (the halo) the texture's edge texel shades it.
        v = clamp(gs.uv.y, -v_span, v_span);
        vec2 st = vec2(gs.uv.x, 0.5 + 0.5 * v);
        vec4 nd = texture(core_normal_depth, st);
        if (depth_only) {
            // The shadow map: the texture's fibrous silhouette, no halo.
            if (abs(gs.uv.y) > v_span || nd.a < 0.5) {
                discard;
            }
            frag_color = vec4(0.0, 0.0, 0.0, 1.0);
            return;
        }
        if (halo_alpha < 0.0) {
            // Within the core's own extent (x_ply ≤ 1).
            alpha = core_alpha(gs.uv, gs.core_lambda, core_cos_psi(V), nd.a, x_ply);
        } else {
            alpha = halo_alpha;
        }
        if (alpha < 0.0625) {
            // Full detail: the texture's fibrous silhouette (alpha test).
            discard;
        }
        vec4 dr = texture(core_direction_radial, st);
        vec2 n2 = nd.rg * 2.0 - 1.0;
        N = normalize(S * n2.x + T * n2.y + W * sqrt(max(1.0 - dot(n2, n2), 0.0)));
        vec2 d2 = dr.rg * 2.0 - 1.0;
        T_shade = normalize(S * d2.x + T * d2.y);
        // The texture's radial is over E and premultiplied by coverage (b/a: the mean radial of
        // the fibers a mip texel covers); on a ribbon widened past the inner fibers (LOD) its
        // texels stand for fibers out to the ply's surface (yarn_common.glsl, core_v_span).
        radial = min(dr.b / max(dr.a, 1.0 / 255.0) / core_v_span(gs.core_lambda), 1.0);
        // Standing for the whole ply (λ < 1) the core shows the AO of the fibers a camera sees
        // first of it (outer ones, mostly), not of the inner fibers its texture holds.
        ao_w = mix(visible_ao_at(x_ply), smoothstep(0.0, 1.0, radial), k);
        q = normalize(N - dot(N, T) * T) * radial;
        // A fiber is `across` texels wide in the texture; once the mip level read here averages
        // that many texels (footprint 2^lod), a texel is no longer one fiber's normal.
        float across = float(textureSize(core_normal_depth, 0).y) * yarn.fiber_radius / (yarn.ply_half_width * yarn.yarn_scale);
        sub_pixel = smoothstep(0.5, 2.0, exp2(textureQueryLod(core_normal_depth, st).y) / max(across, 1e-3));
    } else {
        if (kind_is_whole_yarn(gs.kind)) {
            // A whole-yarn ribbon's halo: the pixels its flyaways touch.
            alpha = halo_alpha >= 0.0 ? halo_alpha : 1.0;
        }
        // A real fiber is a thin cylinder: its normal turns across the ribbon.
        N = ribbon_normal(S, W, v);
        radial = gs.radial;
    }
    vec3 color = yarn_color(V, T, S, W, N, T_shade, q, radial, ao_w, k, x_ply);
#endif
#ifdef FIBRA_HALO_RIBBONS
    // Alpha-to-coverage would pick the samples of a pixel whatever its triangle covers, and
    // round a small share down to none of them: a pixel astride a widened ribbon's edge covers
    // the ribbon's share of the samples within it and the halo's of the others; then
    // alpha-to-coverage keeps every sample of the mask. A pixel wholly past the edge goes
    // through alpha-to-coverage. (The strips past cores are rasterized at the pixel's center
    // and blended by alpha over all of its samples: YarnRenderer::issue.)
    uvec2 pixel = uvec2(gl_FragCoord.xy);
    float u = float(hash_u32(pixel.x ^ hash_u32(pixel.y + 0x68e31da4u)) >> 8) * (1.0 / 16777216.0);
    if (astride) {
        // (A whole-yarn ribbon covers all of its samples within its radius: alpha 1.)
        gl_SampleMask[0] = inside | some_samples(all_samples() & ~inside, halo_out, u);
        alpha = 1.0;
    }
#endif
    frag_color = vec4(color, depth_only ? 1.0 : alpha);
}
