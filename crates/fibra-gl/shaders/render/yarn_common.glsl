// Declarations every yarn-pass stage shares: the yarn block and view uniforms.
#include "generated/yarn_block.glsl"
#include "render/view.glsl"

// The halo pass's program (FIBRA_HALO_PASS) draws whole-yarn ribbons (kind 4) and the strips
// of halo past cores (kind 5) and nothing else: its stages leave out the cores' and the real
// fibers' code at compile time, since llvmpipe runs both sides of a branch (BENCHMARKS.md:
// the cores' two texture reads ran in every halo fragment), nor its two parts each other's.
#ifdef FIBRA_HALO_PASS
const bool HALO_PASS = true;
// The halo pass is two programs, one per draw: part 1 (FIBRA_HALO_RIBBONS) the whole-yarn
// ribbons widened for their halo, part 2 (FIBRA_HALO_PAST_CORES) the strips of halo past
// cores (yarn.tesc.glsl).
#ifdef FIBRA_HALO_RIBBONS
const int HALO_PART = 1;
#else
const int HALO_PART = 2;
#endif
#else
const bool HALO_PASS = false;
#endif

// A yarn's free end is marked in the curve index its vertex carries (yarn.tese.glsl), which
// every reader rounds: the end caps of yarn.geom.glsl.
const float FREE_END_MARK = 0.25;

bool is_free_end(float curve) {
    return fract(curve) > 0.5 * FREE_END_MARK;
}

// Whether a primitive of kind `kind` is a core, or a whole-yarn ribbon (kind 4, or the halo
// pass's strips, kind 5, shaded as one).
bool kind_is_core(float kind) {
    return !HALO_PASS && kind < 0.5;
}

bool kind_is_whole_yarn(float kind) {
    return HALO_PASS || kind > 3.5;
}

uniform int fibers_limit; // real fibers per ply at most (≤ yarn.real_fibers_per_ply)
uniform bool lod_enabled;
uniform float lod_width_px; // ω_LoD

// λ of seed §15 from the fiber's and the ply's screen widths.
float lod_lambda(float w_fiber, float w_ply, float w_lod) {
    if (w_lod <= w_fiber) {
        return 1.0;
    }
    if (w_ply <= w_lod) {
        return 0.0;
    }
    return (w_fiber / w_lod) * (w_ply - w_lod) / (w_ply - w_fiber);
}

// λ at `dist` world units from the camera (1 with LOD off): the ply's and the fiber's widths
// in pixels there (seed §15).
float lod_lambda_at(float dist) {
    float px_per_unit = pixels_per_unit_at_1 / max(dist, 1e-6);
    float w_ply = 2.0 * yarn.ply_half_width * yarn.yarn_scale * px_per_unit;
    float w_fiber = 2.0 * yarn.fiber_radius * px_per_unit;
    return lod_enabled ? lod_lambda(w_fiber, w_ply, lod_width_px) : 1.0;
}

// Real fibers per ply at level of detail λ, as a real number: n_max·λ² (seed §15). The
// tessellation draws round(n) of them, outermost first, as before; the last one drawn fades
// in (fiber_fade), so fibers come and go over a range of λ instead of popping.
float lod_fiber_count(float lambda) {
    float n_max = float(min(int(yarn.real_fibers_per_ply), fibers_limit));
    return n_max * lambda * lambda;
}

// Width factor of real fiber `fiber` (0 = outermost) in a patch at λ: fiber j is drawn from
// n = j + 0.5 on (round(n) > j) and widens from 0 there to its full width at n = j + 1.
float fiber_fade(float lambda, float fiber) {
    return lambda >= 1.0 ? 1.0 : clamp(2.0 * (lod_fiber_count(lambda) - fiber - 0.5), 0.0, 1.0);
}

// How far fibers reach from the yarn center, world units (plies, loops and hairs).
float yarn_reach_world() {
    return 3.0 * (yarn.ply_radius + yarn.ply_half_width) * yarn.yarn_scale;
}

// The core ribbon's level of detail (seed §16: as real fibers drop out with distance the core
// grows by λ²). At full detail (λ = 1) the ribbon spans the inner fibers (core_half_width) and
// carries the whole texture, whose v ∈ [0, 1] is the ply's [−E, E]; the inner fibers fill
// the middle core_half_width/E of it. As λ² falls the ribbon widens to the whole ply E and the
// texture is cut to the inner fibers' own span, so they are stretched over it and stand for
// every fiber of the ply (inner and outer) instead of leaving the outer ring empty.
// core_half_width_at: the ribbon's half-width (yarn units); core_v_span: the half-range of the
// texture's v across it (1: all of it, core_half_width/E: the inner fibers only).
float core_half_width_at(float lambda) {
    return mix(yarn.ply_half_width, yarn.core_half_width, lambda * lambda);
}

float core_v_span(float lambda) {
    return mix(yarn.core_half_width / yarn.ply_half_width, 1.0, lambda * lambda);
}

// Covered fraction across one ply (src/coverage.rs: the union of the model's fibers, averaged
// along the yarn), 16 bins from the ply's center out to its semi-axis E. A core that stands
// for all of its ply's fibers (λ < 1) covers this much of each pixel (alpha-to-coverage).
uniform float ply_coverage[16];
// smoothstep(radial) of distance_ao averaged over the fibers seen first across a yarn.
uniform float yarn_visible_ao;
// The tilts (radians; x across, toward W × T, y toward the camera W) of the fibers seen first
// across a yarn from its axis: the tangents of their mean and their covariance (xx, xy, yy)
// (src/coverage.rs TiltSpread): what a whole-yarn ribbon's pixel averages its specular over.
uniform vec2 yarn_visible_tilt_tan_mean;
uniform vec3 yarn_visible_tilt_cov;
// The same for the fibers seen first of one ply, from its center line: what a core texel that
// averages many sub-pixel fibers shows.
uniform vec2 ply_visible_tilt_tan_mean;
uniform vec3 ply_visible_tilt_cov;

// smoothstep(radial) of distance_ao for the fiber seen first across one ply (same bins): what
// a core that stands for all of its ply's fibers shows of their AO (src/coverage.rs).
uniform float ply_visible_ao[16];

// A 16-bin profile from the ply's center (x = 0) to its span (|x| = 1), linear between the
// bins' centers, clamped at the center; past the last bin's center it falls to 0 at |x| = 1
// (`to_zero`) or holds the last bin's value.
float profile_at(float p[16], float x, bool to_zero) {
    float f = clamp(abs(x), 0.0, 1.0) * 16.0 - 0.5;
    int i = int(floor(f));
    float w = f - float(i);
    float a = p[clamp(i, 0, 15)];
    float b = p[clamp(i + 1, 0, 15)];
    if (i >= 15) {
        return to_zero ? mix(a, 0.0, w) : a;
    }
    return mix(a, b, w);
}

// Covered fraction of the halo (src/coverage.rs `yarn_halo`), the flyaways no core stands
// for: 8 bins from where it starts, S (yarn_halo_start R, at most R), to S + (HALO_SPAN − 1)·E
// (Rust: coverage::HALO_SPAN), at x = 1 + (distance − S)/E, at 5 levels: of the fibers not
// drawn when 0, ¼, ½, ¾ or all of the real fibers are (level 0's whole-yarn ribbons cover
// everything within R).
const float HALO_SPAN = 2.0;
uniform float halo_profiles[HALO_LEVELS * 8];
// How often the halo's flyaways touch a pixel (src/coverage.rs `halo_touch`), per level (as
// halo_profiles), bin (the same 8) and pixel size, a square 2^(s − 1) fiber diameters wide at
// scale s < TOUCH_SCALES: the rate −ln(1 − P) of the probability P that a pixel centered there
// holds some of a flyaway, measured on the yarn model's fibers.
uniform float halo_touch_rates[HALO_LEVELS * 8 * TOUCH_SCALES];

float halo_touch_entry(int level, int bin, int scale) {
    return halo_touch_rates[(level * 8 + bin) * TOUCH_SCALES + scale];
}

// Where a pixel `pixel_fibers` fiber diameters wide falls among the touch rates' scales: the
// scale s below it and the weight u of s + 1 (log-linear between scales), and the factor past
// the largest (a count of crossings grows with the pixel's width).
void touch_scale(float pixel_fibers, out int s, out float u, out float grow) {
    float t = log2(max(pixel_fibers, 1e-6)) + 1.0;
    float tc = clamp(t, 0.0, float(TOUCH_SCALES - 1));
    s = min(int(floor(tc)), TOUCH_SCALES - 2);
    u = tc - float(s);
    grow = exp2(max(t - float(TOUCH_SCALES - 1), 0.0));
}

// The touch rate at level `level`, x = ax ≥ 1 (as halo_level_at, held at the first and last
// bins' centers), of a pixel `pixel_fibers` fiber diameters wide.
float halo_touch_at(int level, float ax, float pixel_fibers) {
    float f = clamp((ax - 1.0) / (HALO_SPAN - 1.0) * 8.0 - 0.5, 0.0, 7.0);
    int i = min(int(floor(f)), 6);
    float w = f - float(i);
    int s;
    float u, grow;
    touch_scale(pixel_fibers, s, u, grow);
    float a = mix(halo_touch_entry(level, i, s), halo_touch_entry(level, i, s + 1), u);
    float b = mix(halo_touch_entry(level, i + 1, s), halo_touch_entry(level, i + 1, s + 1), u);
    return mix(a, b, w) * grow;
}

// How often the fibers of a ply not drawn touch a pixel where none drawn shows
// (src/coverage.rs `ply_touch`), per level (as halo_profiles), bin across the ply (the same 16
// as ply_coverage) and pixel scale (as halo_touch_rates), and the share of the ply's covered
// fraction they cover where no fiber drawn does (`ply_undrawn`, per level and bin): what a
// core that stands for its ply's fibers not drawn is drawn with.
uniform float ply_touch_rates[HALO_LEVELS * 16 * TOUCH_SCALES];
uniform float ply_undrawn[HALO_LEVELS * 16];

// Bin i of a 16-bin profile across the ply at x (in E) and the weight w of bin i + 1, held at
// the center and past the last bin's center (as profile_at).
void ply_bin(float x, out int i, out float w) {
    float f = clamp(abs(x) * 16.0 - 0.5, 0.0, 15.0);
    i = min(int(floor(f)), 14);
    w = f - float(i);
}

float ply_touch_entry(int level, int i, int s, float u) {
    int a = (level * 16 + i) * TOUCH_SCALES + s;
    return mix(ply_touch_rates[a], ply_touch_rates[a + 1], u);
}

// The touch rate and the undrawn share at level `level` (real: between the rows) at x, for a
// pixel `pixel_fibers` fiber diameters wide.
void ply_undrawn_at(float level, float x, float pixel_fibers, out float rate, out float share) {
    int l = min(int(level), HALO_LEVELS - 2);
    float t = level - float(l);
    int i;
    float w;
    ply_bin(x, i, w);
    int s;
    float u, grow;
    touch_scale(pixel_fibers, s, u, grow);
    float r0 = mix(ply_touch_entry(l, i, s, u), ply_touch_entry(l, i + 1, s, u), w);
    float r1 = mix(ply_touch_entry(l + 1, i, s, u), ply_touch_entry(l + 1, i + 1, s, u), w);
    rate = mix(r0, r1, t) * grow;
    float q0 = mix(ply_undrawn[l * 16 + i], ply_undrawn[l * 16 + i + 1], w);
    float q1 = mix(ply_undrawn[(l + 1) * 16 + i], ply_undrawn[(l + 1) * 16 + i + 1], w);
    share = mix(q0, q1, t);
}

// How far past where the halo starts the halo pass reaches, in E (src/coverage.rs halo_reach:
// where the profiles, zero beyond, hold 95 % of it).
uniform float yarn_halo_reach;
// Where the halo starts, in yarn radii (src/coverage.rs yarn_halo_start, at most 1): the
// strips past cores start there, and the halo's x counts E from it.
uniform float yarn_halo_start;

// The covered fraction across the ply by the view's angle ψ from the ply's radial direction
// (src/coverage.rs `by_view`): 4 bins of 22.5° from 0° (the ply's long semi-axis toward the
// sides) to 90° (its short one), 16 bins across each.
uniform float ply_coverage_by_view[64];

float view_profile_at(int view, float x) {
    float f = clamp(abs(x), 0.0, 1.0) * 16.0 - 0.5;
    int i = int(floor(f));
    float w = f - float(i);
    float a = ply_coverage_by_view[view * 16 + clamp(i, 0, 15)];
    float b = ply_coverage_by_view[view * 16 + clamp(i + 1, 0, 15)];
    return i >= 15 ? a : (f < 0.0 ? a : mix(a, b, w));
}

// The covered fraction at |x| E from the ply's center (x < 1), seen at cos ψ from its radial
// direction (< 0: unknown, the mean over every ψ), linear between bins.
float coverage_at(float x, float cos_psi) {
    if (cos_psi < 0.0) {
        return profile_at(ply_coverage, x, false);
    }
    float v = clamp(acos(min(cos_psi, 1.0)) / (0.5 * FIBRA_PI) * 4.0 - 0.5, 0.0, 3.0);
    int j = min(int(floor(v)), 2);
    return mix(view_profile_at(j, x), view_profile_at(j + 1, x), v - float(j));
}

// The halo at level `level` (halo_profiles' row), x = ax ≥ 1, linear between bin centers.
float halo_level_at(int level, float ax) {
    float f = (ax - 1.0) / (HALO_SPAN - 1.0) * 8.0 - 0.5;
    if (f >= 8.0) {
        return 0.0;
    }
    int i = int(floor(f));
    float w = f - float(i);
    float a = halo_profiles[level * 8 + clamp(i, 0, 7)];
    float b = i >= 7 ? 0.0 : halo_profiles[level * 8 + clamp(i + 1, 0, 7)];
    return f < 0.0 ? a : mix(a, b, w);
}

// Whether some fibers of a ply are never real, even at λ = 1: the isolines' cap (MAX_ISOLINES,
// fibers_limit) leaves them to the core, whose texture holds them but not their flyaways past
// the yarn (cotton1 draws 20 of its 75 per ply). Their halo is drawn at every distance
// (yarn.tesc.glsl, src/patch_lists.rs `capped`).
bool fibers_capped() {
    return lod_fiber_count(1.0) < float(yarn.fibers_per_ply);
}

// The weight of the halo past cores at `dist`: 1 where λ < 1 (the fibers not drawn there), and
// for capped fibers past λ = 1 falling to 0 where a fiber is CAPPED_HALO_LOD_WIDTHS ω_LoD wide
// (src/coverage.rs): there the halo's cells (a fiber's diameter across, yarn.frag.glsl
// sparse_alpha) are slabs of several pixels where the exact fibers are hairs one can follow
// (looked at: the trellis at 640×480).
float strip_halo_weight_at(float dist) {
    if (!lod_enabled) {
        return 0.0;
    }
    float w_fiber = 2.0 * yarn.fiber_radius * pixels_per_unit_at_1 / max(dist, 1e-6);
    if (w_fiber < lod_width_px) {
        return 1.0;
    }
    float fade = (CAPPED_HALO_LOD_WIDTHS - w_fiber / lod_width_px) / (CAPPED_HALO_LOD_WIDTHS - 1.0);
    return fibers_capped() ? clamp(fade, 0.0, 1.0) : 0.0;
}

// The capped fibers' flyaways (their loop and hair periods) drawn as real fibers, by a program
// of their own (FIBRA_CAPPED_FLYAWAYS, src/yarn_renderer.rs) after the main pass: the core's
// texture holds the capped fibers' bodies but not the loops and hairs past them, which fill
// the gaps between plies the exact fibers show (rayon3 at full detail covered 10 % less than
// its fibers, FIDELITY.md, eleventh pass). Drawn where a fiber is over ω_LoD wide, widening
// from nothing there to its full width at CAPPED_HALO_LOD_WIDTHS ω_LoD, where the capped
// fibers' halo (strip_halo_weight_at) has faded out: the two add up to one at every
// distance. With LOD off (no halo) in full.
#ifdef FIBRA_CAPPED_FLYAWAYS
// Draw b (1, 2, …) of a frame's capped flyaways: the (b−1)·64th capped fiber with a
// flyaway in the patch on (yarn.tesc.glsl).
uniform int capped_batch;
#endif

// Real fibers per ply at λ = 1 (the tessellation's round(n) there): the cap leaves the others
// to the core.
int full_detail_fibers() {
    return int(floor(lod_fiber_count(1.0) + 0.5));
}

// The capped fibers' flyaways' width factor at `dist`: 1 − strip_halo_weight_at's capped fade.
float capped_flyaway_weight_at(float dist) {
    if (!lod_enabled) {
        return 1.0;
    }
    float w_fiber = 2.0 * yarn.fiber_radius * pixels_per_unit_at_1 / max(dist, 1e-6);
    return clamp((w_fiber / lod_width_px - 1.0) / (CAPPED_HALO_LOD_WIDTHS - 1.0), 0.0, 1.0);
}

// The halo level (0 … HALO_LEVELS − 1, real) where the share of the real fibers drawn at λ
// is: the rows the halo pass reads between.
float halo_level_of(float lambda) {
    float drawn = lod_fiber_count(lambda) / max(float(yarn.real_fibers_per_ply), 1.0);
    return clamp(drawn, 0.0, 1.0) * float(HALO_LEVELS - 1);
}

float visible_ao_at(float x) {
    return profile_at(ply_visible_ao, x, false);
}

// The mean height toward the camera of the center of the fiber seen first across one ply,
// over the ply's semi-axis E (same bins; src/coverage.rs): where a core that stands for all
// of its ply's fibers looks the ambient table up under an environment.
uniform float ply_visible_depth[16];

float visible_depth_at(float x) {
    return profile_at(ply_visible_depth, x, false);
}

// The same for the fiber seen first across a whole yarn, over its radius R, 16 bins from the
// axis out to R (src/coverage.rs `yarn_visible_depth`): where a whole-yarn ribbon looks the
// ambient table up.
uniform float yarn_visible_depth[16];
