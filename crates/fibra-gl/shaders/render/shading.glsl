// Fiber shading (seed §12–13; Wu & Yuksel 2017; reference §3.4–3.5).

// Cylinder specular of seed §12: k·cos(φ/2)·exp(−θ_h²/(2β²)), with θ_h the half angle of the
// longitudinal angles of L and V to the fiber tangent T, and φ the azimuth between L and V
// about T (reference §3.4: θ_h = (acos(L·T) + acos(V·T))/2 − π/2).
float cylinder_specular(vec3 T, vec3 L, vec3 V, float k, float beta) {
    float theta_h = 0.5 * (acos(clamp(dot(L, T), -1.0, 1.0)) + acos(clamp(dot(V, T), -1.0, 1.0))) - 0.5 * FIBRA_PI;
    vec3 lp = L - dot(L, T) * T;
    vec3 vp = V - dot(V, T) * T;
    float cos_phi = dot(lp, vp) / max(length(lp) * length(vp), 1e-6);
    float cos_half_phi = sqrt(clamp(0.5 * (1.0 + cos_phi), 0.0, 1.0));
    return k * cos_half_phi * exp(-theta_h * theta_h / (2.0 * beta * beta));
}

// cylinder_specular averaged over fibers whose tangents tilt from the axis T by δ = (δx, δy)
// radians (toward X = W × T across, toward the camera direction W), δ ~ N(δ̄, cov) (cov: xx,
// xy, yy; tan_mean = tan δ̄): the highlight of a bundle of sub-pixel fibers (src/coverage.rs
// TiltSpread). The axis is first turned by the mean tilt, to T_m = T + tan δ̄x X + tan δ̄y W
// (normalized); about it, with θ = asin(·T), the half
// angle is θ_h = −(θ_L + θ_V)/2, and to first order in ε = δ − mean a tangent
// T' = T_m + εx X + εy W moves sin θ_L by L·X εx + L·W εy and sin θ_V by V·W εy (V·X = 0), so
// θ_h' = θ_h − g·ε with g = ½ (L·X / cos θ_L, L·W / cos θ_L + V·W / cos θ_V). θ_h' is normal, of
// mean θ_h and variance s² = gᵀ cov g, and the Gaussian lobe's average over it is
// β/√(β² + s²) · exp(−θ_h² / (2(β² + s²))) (two Gaussians convolved). The azimuthal factor
// cos(φ/2) is T_m's (second order in ε).
float specular_over_tilts(vec3 T, vec3 L, vec3 V, float k, float beta, vec2 tan_mean, vec3 cov) {
    // No branch (llvmpipe would run both sides): a camera along the axis is clamped.
    vec3 w0 = V - dot(V, T) * T;
    vec3 W0 = w0 / max(length(w0), 1e-5);
    vec3 Tm = normalize(T + tan_mean.x * cross(W0, T) + tan_mean.y * W0);
    float sin_l = clamp(dot(L, Tm), -1.0, 1.0);
    float sin_v = clamp(dot(V, Tm), -1.0, 1.0);
    float cos_l = sqrt(max(1.0 - sin_l * sin_l, 0.0));
    float cos_v = sqrt(max(1.0 - sin_v * sin_v, 0.0));
    // W, X about T_m; L·W and L·X from W = (V − sin θ_V T_m) / cos θ_V.
    vec3 W = (V - sin_v * Tm) / max(cos_v, 1e-5);
    vec3 X = cross(W, Tm);
    // θ_L + θ_V in one atan: its sine and cosine from the two angles'.
    float theta_h = -0.5 * atan(sin_l * cos_v + cos_l * sin_v, cos_l * cos_v - sin_l * sin_v);
    float cl = max(cos_l, 0.1);
    vec2 g = 0.5 * vec2(dot(L, X) / cl, dot(L, W) / cl + cos_v / max(cos_v, 0.1));
    float s2 = g.x * g.x * cov.x + 2.0 * g.x * g.y * cov.y + g.y * g.y * cov.z;
    float b2 = beta * beta + max(s2, 0.0);
    // cos φ between L and V about T_m: (L·V − sin θ_L sin θ_V) / (cos θ_L cos θ_V).
    float cos_phi = (dot(L, V) - sin_l * sin_v) / max(cos_l * cos_v, 1e-6);
    float cos_half_phi = sqrt(clamp(0.5 * (1.0 + cos_phi), 0.0, 1.0));
    return k * cos_half_phi * beta * inversesqrt(b2) * exp(-theta_h * theta_h / (2.0 * b2));
}

// A fiber's Lambert diffuse averaged over its visible width: max(N·L, 0) with the cylinder
// normal N(v) = S·v + W·√(1 − v²), v uniform in [−1, 1] (W: the camera direction across the
// fiber, S = T × W). That is what a pixel shows of fibers narrower than it (the exact pass
// shades each fiber ribbon at the centroid of the samples it covers, so sub-pixel fibers average
// over v). With v = sin φ and L⊥ = ρ·(sin φ₀ S + cos φ₀ W), φ₀ ∈ [0, π]:
// ½∫ max(ρ cos(φ − φ₀), 0) cos φ dφ over [−π/2, π/2] = ¼ ρ (sin φ₀ + (π − φ₀) cos φ₀)
// (the lit part of the half-cylinder is φ ∈ [φ₀ − π/2, π/2]). π/4 for a light behind the camera,
// 1/4 for one from the side, 0 from behind. Used where a core texel stands for many fibers.
float fiber_diffuse_mean(vec3 T, vec3 L, vec3 V) {
    vec3 w = V - dot(V, T) * T;
    float wl = length(w);
    vec3 W = wl > 1e-5 ? w / wl : normalize(abs(T.x) < 0.9 ? cross(T, vec3(1.0, 0.0, 0.0)) : cross(T, vec3(0.0, 1.0, 0.0)));
    vec3 S = cross(T, W);
    float a = dot(L, S);
    float b = dot(L, W);
    float rho = sqrt(a * a + b * b);
    if (rho < 1e-6) {
        return 0.0;
    }
    float phi0 = acos(clamp(b / rho, -1.0, 1.0));
    return 0.25 * (abs(a) + (FIBRA_PI - phi0) * b);
}

// Kajiya & Kay 1989: diffuse sin(T, L), specular sin(T, H)^p (reference §3.4).
vec2 kajiya_kay(vec3 T, vec3 L, vec3 V, float p) {
    vec3 H = normalize(L + V);
    float tl = dot(T, L);
    float th = dot(T, H);
    return vec2(sqrt(max(1.0 - tl * tl, 0.0)), pow(sqrt(max(1.0 - th * th, 0.0)), p));
}

// Distance-based ambient occlusion (seed §13): fibers deep in a ply see less ambient light.
float distance_ao(float radial, float ao_min) {
    return mix(ao_min, 1.0, smoothstep(0.0, 1.0, radial));
}

// Self-shadowing inside a ply (after Wu & Yuksel's TVCG 2019 self-shadow term, in closed form
// instead of their precomputed texture): light reaching a fiber at normalized position q in
// its ply's circular cross-section crosses the chord ℓ = −q·L̂ + √((q·L̂)² + 1 − |q|²) of ply
// material (L̂: the light direction in the cross-section plane), 1/|L⊥| longer in 3D; the
// transmittance is Beer-Lambert, exp(−σ·ℓ/|L⊥|), with σ the ply's optical density per radius.
float self_shadow(vec3 q, vec3 T, vec3 L, float sigma) {
    vec3 lp = L - dot(L, T) * T;
    float len = length(lp);
    if (len < 1e-4) {
        return exp(-sigma * 4.0);
    }
    vec3 lh = lp / len;
    float s = dot(q, lh);
    float r2 = min(dot(q, q), 1.0);
    float chord = -s + sqrt(max(s * s + 1.0 - r2, 0.0));
    return exp(-sigma * min(chord / len, 4.0));
}

// The physically based fiber model: the hair BSDF of Chiang, Bitterli, Tappan & Burley, "A
// Practical and Controllable Hair and Fur Model for Production Path Tracing" (EGSR 2016), term
// for term as Mitsuba 3's `hair` plugin evaluates it (the path tracer's material), with the
// same parameters (fibra-model `FiberMaterial::shading`): lobes p = 0 (R), 1 (TT), 2 (TRT) and
// the remainder, each M_p(θ_i, θ_o) · A_p · N_p(Δφ), the remainder's N being 1/(2π).
// - M_p: d'Eon, Francois, Hill, Letteri & Aubry 2011 (longitudinal, variance v_p; v_TT = v/4,
//   v_TRT = 4v), with the incoming direction rotated by the cuticle tilt (−2α, α, 4α);
// - A_p: dielectric Fresnel F at cos θ_o·cos γ_o, A_0 = F, A_1 = (1 − F)² T, A_2 = A_1 T F,
//   A_3 = A_2 F T / (1 − T F), T = exp(−σ_a · 2 cos γ_t / cos θ_t);
// - N_p: a logistic of scale s trimmed to [−π, π] around Φ = 2p γ_t − 2γ_o + pπ.
// h is where the view ray meets the fiber across its width (sin γ_o): from the shading normal.
uniform float fiber_v;
uniform float fiber_s;
uniform float fiber_eta;
uniform float fiber_tilt;
uniform vec3 fiber_sigma_a;
uniform bool fiber_sigma_from_color;
uniform float fiber_color_denominator;

// σ_a of a fiber mass of linear colour c (Chiang et al. 2016's fit, fibra-model `hair_sigma_a`).
vec3 fiber_sigma_a_of(vec3 c) {
    if (!fiber_sigma_from_color) {
        return fiber_sigma_a;
    }
    vec3 l = log(clamp(c, vec3(1e-6), vec3(1.0))) / fiber_color_denominator;
    return l * l;
}

// Modified Bessel function I0 and its logarithm (series and asymptotic forms, pbrt-v3 §hair).
float fiber_i0(float x) {
    float val = 0.0;
    float x2i = 1.0;
    float ifact = 1.0;
    float i4 = 1.0;
    for (int i = 0; i < 10; ++i) {
        if (i > 1) ifact *= float(i);
        val += x2i / (i4 * ifact * ifact);
        x2i *= x * x;
        i4 *= 4.0;
    }
    return val;
}

float fiber_log_i0(float x) {
    if (x > 12.0) {
        return x + 0.5 * (-log(2.0 * FIBRA_PI) + log(1.0 / x) + 1.0 / (8.0 * x));
    }
    return log(fiber_i0(x));
}

float fiber_mp(float cos_i, float cos_o, float sin_i, float sin_o, float v) {
    float a = cos_i * cos_o / v;
    float b = sin_i * sin_o / v;
    if (v <= 0.1) {
        return exp(fiber_log_i0(a) - b - 1.0 / v + 0.6931 + log(1.0 / (2.0 * v)));
    }
    return exp(-b) * fiber_i0(a) / (sinh(1.0 / v) * 2.0 * v);
}

float fiber_logistic(float x, float s) {
    x = abs(x);
    float e = exp(-x / s);
    return e / (s * (1.0 + e) * (1.0 + e));
}

float fiber_logistic_cdf(float x, float s) {
    return 1.0 / (1.0 + exp(-x / s));
}

float fiber_np(float dphi, float p, float s, float gamma_o, float gamma_t) {
    float d = dphi - (2.0 * p * gamma_t - 2.0 * gamma_o + p * FIBRA_PI);
    d = d - FIBRA_TAU * floor((d + FIBRA_PI) / FIBRA_TAU);
    return fiber_logistic(d, s) / (fiber_logistic_cdf(FIBRA_PI, s) - fiber_logistic_cdf(-FIBRA_PI, s));
}

float fiber_fresnel(float cos_i, float eta) {
    float c = clamp(cos_i, 0.0, 1.0);
    float sin_t2 = (1.0 - c * c) / (eta * eta);
    if (sin_t2 >= 1.0) return 1.0;
    float cos_t = sqrt(1.0 - sin_t2);
    float rs = (c - eta * cos_t) / (c + eta * cos_t);
    float rp = (eta * c - cos_t) / (eta * c + cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

// Where a ray that meets the fiber at h = sin γ_o goes, and how much of it each lobe carries
// (Chiang et al. 2016 §4: γ_t from the modified index η' of Bravais, the path's transmittance
// T through the fiber's absorption σ_a, Fresnel's F at the surface; A_0 = F,
// A_1 = (1 − F)² T, A_2 = A_1 T F, A_3 = A_2 F T / (1 − T F)), at the camera's longitudinal
// angle (sin_o = V·T, cos_o). Shared by chiang_fiber and fiber_albedos; fibra-model
// material.rs `fiber_albedos_at` computes the same per channel.
struct FiberAttenuation {
    float gamma_o;
    float gamma_t;
    float f;   // A_0
    vec3 a1;
    vec3 a2;
    vec3 a3;
};

FiberAttenuation fiber_attenuation(float h, float sin_o, float cos_o, vec3 sigma_a) {
    float eta = fiber_eta;
    float sin_t = sin_o / eta;
    float cos_t = sqrt(max(1.0 - sin_t * sin_t, 0.0));
    float eta_p = sqrt(max(eta * eta - sin_o * sin_o, 0.0)) / max(cos_o, 1e-4);
    float sin_gt = h / eta_p;
    float cos_gt = sqrt(max(1.0 - sin_gt * sin_gt, 0.0));
    FiberAttenuation a;
    a.gamma_o = asin(h);
    a.gamma_t = asin(clamp(sin_gt, -1.0, 1.0));
    vec3 tr = exp(-sigma_a * (2.0 * cos_gt / max(cos_t, 1e-4)));
    a.f = fiber_fresnel(cos_o * sqrt(max(1.0 - h * h, 0.0)), eta);
    a.a1 = (1.0 - a.f) * (1.0 - a.f) * tr;
    a.a2 = a.a1 * tr * a.f;
    a.a3 = a.a2 * a.f * tr / max(vec3(1.0) - tr * a.f, vec3(1e-4));
    return a;
}

// The BSDF value times the cosine term (what Mitsuba's `hair` eval returns): the radiance
// toward V is this × the irradiance from L. T: fiber axis; N: shading normal (sets h).
vec3 chiang_fiber(vec3 T, vec3 N, vec3 L, vec3 V, vec3 sigma_a) {
    vec3 vp = V - dot(V, T) * T;
    float vlen = length(vp);
    if (vlen < 1e-5) return vec3(0.0);
    vec3 Z = vp / vlen;            // toward the camera in the cross-section
    vec3 Y = cross(T, Z);          // across the fiber
    vec3 n = N - dot(N, T) * T;
    // h = sin γ_o, γ_o the camera's azimuth less the normal's (Mitsuba's `gamma`).
    float h = clamp(-dot(n, Y) / max(length(n), 1e-6), -0.999, 0.999);
    float sin_o = clamp(dot(V, T), -1.0, 1.0);
    float cos_o = sqrt(max(1.0 - sin_o * sin_o, 0.0));
    float sin_i = clamp(dot(L, T), -1.0, 1.0);
    float cos_i = sqrt(max(1.0 - sin_i * sin_i, 0.0));
    // Azimuths in the (Z, Y) plane: the camera at 0.
    float phi_i = atan(dot(L, Y), dot(L, Z));
    float dphi = phi_i;
    FiberAttenuation at = fiber_attenuation(h, sin_o, cos_o, sigma_a);
    float gamma_o = at.gamma_o;
    float gamma_t = at.gamma_t;
    vec3 a0 = vec3(at.f);
    vec3 a1 = at.a1;
    vec3 a2 = at.a2;
    vec3 a3 = at.a3;
    float s2a = sin(fiber_tilt), c2a = cos(fiber_tilt);
    float s2a1 = 2.0 * c2a * s2a, c2a1 = c2a * c2a - s2a * s2a;
    float s2a2 = 2.0 * c2a1 * s2a1, c2a2 = c2a1 * c2a1 - s2a1 * s2a1;
    // The camera direction rotated by the scales, per lobe (Mitsuba's reframe_with_scales).
    float so0 = sin_o * c2a1 - cos_o * s2a1, co0 = abs(cos_o * c2a1 + sin_o * s2a1);
    float so1 = sin_o * c2a + cos_o * s2a, co1 = abs(cos_o * c2a - sin_o * s2a);
    float so2 = sin_o * c2a2 + cos_o * s2a2, co2 = abs(cos_o * c2a2 - sin_o * s2a2);
    float v = fiber_v;
    float s = fiber_s;
    vec3 value = fiber_mp(cos_i, co0, sin_i, so0, v) * a0 * fiber_np(dphi, 0.0, s, gamma_o, gamma_t);
    value += fiber_mp(cos_i, co1, sin_i, so1, 0.25 * v) * a1 * fiber_np(dphi, 1.0, s, gamma_o, gamma_t);
    value += fiber_mp(cos_i, co2, sin_i, so2, 4.0 * v) * a2 * fiber_np(dphi, 2.0, s, gamma_o, gamma_t);
    value += fiber_mp(cos_i, cos_o, sin_i, sin_o, 4.0 * v) * a3 / FIBRA_TAU;
    return max(value, vec3(0.0));
}

// A fiber's albedo seen from V, and its backward part: the BSDF integrated over incoming
// directions with the cosine, ∫ f(ω_i, ω_o) cos θ_i dω_i = Σ_p A_p(h) (Chiang et al. 2016:
// each M_p is normalized over θ_i, each N_p over φ), averaged over where the view ray meets
// the fiber, h uniform in [−1, 1] (what a pixel shows of fibers narrower than it), at the
// camera's longitudinal angle (sin θ_o = V·T). The backward albedo a_b is the share of it
// that leaves on the incoming side, |Δφ| < π/2 (Zinke, Yuksel, Weber & Keyser, "Dual
// Scattering Approximation for Fast Multiple Scattering in Hair", SIGGRAPH 2008: a_b and
// a_f = albedo − a_b): per lobe the trimmed logistic N_p integrated over that half circle in
// closed form (fiber_np_back), the remainder A_3 (N = 1/2π) half. A_p is even in h and the
// halves swap with h → −h alike, so the mean over [0, 1] by 8-point Gauss-Legendre
// (fibra-model `fiber_albedos`, the same nodes). The albedo is 1 for σ_a = 0 (the lobes
// together conserve energy: F + (1 − F)² T / (1 − T F) = 1 at T = 1).
const float FIBER_ALBEDO_NODES[8] = float[8](0.0198550718, 0.1016667613, 0.2372337950, 0.4082826788, 0.5917173212, 0.7627662050, 0.8983332387, 0.9801449282);
const float FIBER_ALBEDO_WEIGHTS[8] = float[8](0.0506142681, 0.1111905172, 0.1568533229, 0.1813418917, 0.1813418917, 0.1568533229, 0.1111905172, 0.0506142681);

// ∫ N_p(Δφ) dΔφ over |Δφ| < π/2: the logistic of scale s about Φ, trimmed to [−π, π] about
// it (fiber_np), integrated by its CDF over the half circle's image, wrapped; lo and hi are
// the CDF at −π and π (the trimming, the same for every lobe).
float fiber_np_back(float phi, float s, float lo, float hi) {
    phi = phi - FIBRA_TAU * floor((phi + FIBRA_PI) / FIBRA_TAU);
    float a = -0.5 * FIBRA_PI - phi;
    float b = 0.5 * FIBRA_PI - phi;
    float v;
    if (a < -FIBRA_PI) {
        v = (fiber_logistic_cdf(b, s) - lo) + (hi - fiber_logistic_cdf(a + FIBRA_TAU, s));
    } else if (b > FIBRA_PI) {
        v = (hi - fiber_logistic_cdf(a, s)) + (fiber_logistic_cdf(b - FIBRA_TAU, s) - lo);
    } else {
        v = fiber_logistic_cdf(b, s) - fiber_logistic_cdf(a, s);
    }
    return v / (hi - lo);
}

// (albedo, backward albedo) per colour channel, as above.
void fiber_albedos(vec3 sigma_a, float sin_o, out vec3 albedo, out vec3 back) {
    sin_o = clamp(sin_o, -0.999, 0.999);
    float cos_o = sqrt(1.0 - sin_o * sin_o);
    float s = fiber_s;
    float lo = fiber_logistic_cdf(-FIBRA_PI, s);
    float hi = fiber_logistic_cdf(FIBRA_PI, s);
    albedo = vec3(0.0);
    back = vec3(0.0);
    for (int i = 0; i < 8; ++i) {
        FiberAttenuation at = fiber_attenuation(FIBER_ALBEDO_NODES[i], sin_o, cos_o, sigma_a);
        float gamma_o = at.gamma_o;
        float gamma_t = at.gamma_t;
        float f = at.f;
        vec3 a1 = at.a1;
        vec3 a2 = at.a2;
        vec3 a3 = at.a3;
        float w = FIBER_ALBEDO_WEIGHTS[i];
        albedo += w * (f + a1 + a2 + a3);
        back += w * (f * fiber_np_back(-2.0 * gamma_o, s, lo, hi) + a1 * fiber_np_back(2.0 * gamma_t - 2.0 * gamma_o + FIBRA_PI, s, lo, hi) + a2 * fiber_np_back(4.0 * gamma_t - 2.0 * gamma_o, s, lo, hi) + 0.5 * a3);
    }
}

// Light scattered back toward its side by the fibers behind a fiber, after Zinke et al. 2008
// (their average backscattering attenuation A_b, the local multiple scattering): paths of one
// backward scattering between an even number of forward ones, A_1 = a_b a_f² / (1 − a_f²),
// plus those of three backward ones, A_3 = a_b³ a_f² / (1 − a_f²)³; a_f = albedo − a_b. The
// albedo of the physically based model's between-fiber term (yarn.frag.glsl light_response).
vec3 fiber_backscatter(vec3 albedo, vec3 back) {
    vec3 af = max(albedo - back, vec3(0.0));
    vec3 d = max(vec3(1.0) - af * af, vec3(1e-4));
    return back * af * af / d + back * back * back * af * af / (d * d * d);
}

// Light of a uniform surround scattered by a fiber among others of the same albedo ā, which
// hide a share 1 − ao of its sphere (ao: the AO's visible share): the fiber's neighbours
// send it their own radiance L over what they hide, the surround's L_a over the rest, and
// L = ā (ao L_a + (1 − ao) L), so L = L_a ā ao / (1 − ā (1 − ao)), the sum of the bounces
// between fibers (the relation Jimenez et al. 2016 fit for surfaces, environment.glsl
// multi_bounce). For ā = 1 it is L_a whatever the occlusion (the furnace: nothing absorbs).
vec3 fiber_ambient(vec3 albedo, float ao) {
    return albedo * ao / max(vec3(1.0) - albedo * (1.0 - ao), vec3(1e-4));
}

// The share of a uniform surround that reaches position q of a ply through the ply itself:
// self_shadow's Beer-Lambert transmittance averaged over the sphere of directions, uniform
// in cos θ about T (4 midpoint nodes in |cos θ|: ±cos θ cross the same chord) and in the
// azimuth φ from q's direction across T (8 midpoint nodes on [0, π]: ±φ alike). With ρ = |q⊥|
// self_shadow's chord is −ρ cos φ + √(ρ² cos² φ + 1 − |q|²), 1/sin θ longer in 3D: the ply that
// dims the light in self_shadow hides the surround alike.
float ply_sky_visibility(vec3 q, vec3 T, float sigma) {
    float rho = length(q - dot(q, T) * T);
    float r2 = min(dot(q, q), 1.0);
    float sum = 0.0;
    for (int i = 0; i < 4; ++i) {
        float c = (float(i) + 0.5) / 4.0;
        float len = sqrt(1.0 - c * c);
        for (int j = 0; j < 8; ++j) {
            float phi = FIBRA_PI * (float(j) + 0.5) / 8.0;
            float d = rho * cos(phi);
            float chord = -d + sqrt(max(d * d + 1.0 - r2, 0.0));
            sum += exp(-sigma * min(chord / len, 4.0));
        }
    }
    return sum / 32.0;
}

