// surf4's vertex and fragment math (docs/DESIGN.md §5-§7), written once in the common subset
// of GLSL 4.50 and GLM C++: core/shade/shading.h compiles it into the splatter; the GL backend
// pastes it in.
//
// The subset, so that both compilers read this file alike and round alike:
//  - types float, int, vec2, vec4 and structs of them; + - * / on floats, comparisons,
//    & | >> << and ?: on non-negative ints; float choices only through surf4_select; constructors vec2(..), vec4(..), float(int), int(float);
//    floatBitsToInt and intBitsToFloat. No other built-in function: GLSL leaves min/max/clamp
//    of NaN undefined, and pow, exp2, log2, atan and determinant differ between glibc, glm and
//    Mesa (llvmpipe's pow is off by up to ~150 ulp, its determinant sums in another order), so
//    what is needed is written out here in plain arithmetic with a fixed evaluation order.
//  - Every float literal carries an f suffix (an unsuffixed literal is a double in C++) and is
//    given to 9 significant digits, so both parsers read the same float.
//  - SURF4_PRECISE marks each variable whose rounding must match: `precise` in GLSL (forbids
//    fusing a*b+c into an FMA); empty in C++, where -ffp-contract=off does the same.
//  - SURF4_FN opens every function: `inline` in C++ (this file is included by headers), empty
//    in GLSL.
//  - The colormap table is read with SURF4_COLORMAP_FETCH(i) (a vec4, rgb used), and reaches
//    the functions that read it through SURF4_COLORMAP_PARAM / SURF4_COLORMAP_ARG: in C++ an
//    extra pointer parameter, in GLSL empty (the table is a uniform array or a texture there).
//  - Both operands of every choice are computed before it, so nothing is evaluated on one side
//    only (no division by zero, and the C++ loop has no branches to vectorise around).
//  - Pasting into GLSL: after `#version 450 core`, define
//        #define SURF4_PRECISE precise
//        #define SURF4_FN
//        #define SURF4_COLORMAP_PARAM
//        #define SURF4_COLORMAP_ARG
//        #define SURF4_COLORMAP_FETCH(i) texelFetch(u_colormap, (i), 0)   (or a uniform vec4[256])
//    then this file verbatim; the shaders call surf4_ndc (vertex) and surf4_shade (fragment)
//    with uniforms filled from raster/splatter.h's FrameUniforms, and leave the viewport
//    transform, point rule and compositing to GL (the splatter mirrors those in C++).
//  - The caller guarantees: the frame (v1, v2) and the point are finite; t is not NaN (the CPU
//    evaluates t for both backends and replaces NaN by -inf); D >= 0 or D >= 3e38 for "none".

// ---- Scalar helpers with NaN behaviour fixed by IEEE comparisons (NaN compares false).

// surf4_select(a, b, c) = c ? b : a, a pure selection (GLSL's mix with a bool). Every choice in
// this file goes through it: in C++ it is bitwise, so the optimiser cannot turn it back into
// branches (jump threading across chained ?: defeats if-conversion and the loop stays scalar).
#ifdef __cplusplus
SURF4_FN float surf4_select(float a, float b, bool c) {
  int mask = -int(c);
  return intBitsToFloat((floatBitsToInt(a) & ~mask) | (floatBitsToInt(b) & mask));
}
#else
float surf4_select(float a, float b, bool c) { return mix(a, b, c); }
#endif

SURF4_FN float surf4_min(float a, float b) { return surf4_select(b, a, a < b); }
SURF4_FN float surf4_abs(float a) { return surf4_select(a, -a, a < 0.0f); }
// Clamp to [0, 1]; NaN -> 0.
SURF4_FN float surf4_clamp01(float a) {
  float lo = surf4_select(0.0f, a, a > 0.0f);
  return surf4_select(1.0f, lo, lo < 1.0f);
}

// ⟨a, b⟩ summed left to right: ((x + y) + z) + w.
SURF4_FN float surf4_dot(vec4 a, vec4 b) {
  SURF4_PRECISE float s = a.x * b.x;
  s = s + a.y * b.y;
  s = s + a.z * b.z;
  s = s + a.w * b.w;
  return s;
}

// ---- Vertex stage (docs/DESIGN.md §5): Φ(p) = Π(γR(p − c)) in normalised device coordinates.

struct Surf4View {
  vec4 m1;         // rows 1 and 2 of R: the screen axes
  vec4 m2;
  vec4 center;     // c
  vec2 ndc_scale;  // γ times the screen-to-NDC factor per axis (core/view/view.h)
};

SURF4_FN vec2 surf4_ndc(vec4 p, Surf4View v) {
  SURF4_PRECISE vec4 d = p - v.center;
  SURF4_PRECISE float x = surf4_dot(v.m1, d) * v.ndc_scale.x;
  SURF4_PRECISE float y = surf4_dot(v.m2, d) * v.ndc_scale.y;
  return vec2(x, y);
}

// What GL's fixed-function viewport transform computes for viewport (0, 0, W, H), with
// half_size = (W/2, H/2): window = ndc·half + half, origin bottom-left. The GL vertex shader
// does not call this (GL does it after the shader); the splatter does, to land where GL lands.
SURF4_FN vec2 surf4_window(vec2 ndc, vec2 half_size) {
  SURF4_PRECISE float x = ndc.x * half_size.x + half_size.x;
  SURF4_PRECISE float y = ndc.y * half_size.y + half_size.y;
  return vec2(x, y);
}

// ---- pow(x, k) for x in [0, 1], k >= 0, as exp2(k·log2 x) written out (no library calls, so
// the splatter's loop vectorises and both backends round the same). Relative error below
// 1e-6 + 1.2e-7·|k·log2 x|, the second term being y = k·log2 x's own float rounding.

// log2 x for a normal float x > 0: x = 2^e·m, m moved into [√½, √2), ln m = 2·atanh z with
// z = (m − 1)/(m + 1), |z| < 0.172, by its series to z⁹ (next term < 3e-9 relative).
SURF4_FN float surf4_log2_positive(float x) {
  int bits = floatBitsToInt(x);
  int e = (bits >> 23) - 127;
  float m = intBitsToFloat((bits & 8388607) | 1065353216);
  bool high = m > 1.41421354f;
  float m_half = m * 0.5f;
  m = surf4_select(m, m_half, high);
  float ef = float(e) + surf4_select(0.0f, 1.0f, high);
  SURF4_PRECISE float z = (m - 1.0f) / (m + 1.0f);
  SURF4_PRECISE float z2 = z * z;
  SURF4_PRECISE float series = 0.222222224f;            // 2/9
  series = series * z2 + 0.285714298f;                   // 2/7
  series = series * z2 + 0.400000006f;                   // 2/5
  series = series * z2 + 0.666666687f;                   // 2/3
  series = series * z2 + 2.0f;
  SURF4_PRECISE float ln_m = series * z;
  SURF4_PRECISE float result = ef + ln_m * 1.44269502f;  // 1/ln 2
  return result;
}

// 2^y for y <= 0 (y below -126 gives 2^-126 times the fraction; NaN gives 2^-126): y = n + f
// with n = round(y), f in (-½, ½]; 2^f = e^u, u = f·ln 2, by Taylor to u⁷ (error < 6e-9).
SURF4_FN float surf4_exp2_nonpositive(float y) {
  float yc = surf4_select(-126.0f, y, y > -126.0f);
  yc = surf4_select(0.0f, yc, yc < 0.0f);
  int n = int(yc - 0.5f);  // truncation toward zero: n in [-126, 0]
  SURF4_PRECISE float f = yc - float(n);
  SURF4_PRECISE float u = f * 0.693147182f;
  SURF4_PRECISE float p = 0.000198412701f;  // 1/7!
  p = p * u + 0.00138888892f;               // 1/6!
  p = p * u + 0.00833333377f;               // 1/5!
  p = p * u + 0.0416666679f;                // 1/4!
  p = p * u + 0.166666672f;                 // 1/3!
  p = p * u + 0.5f;
  p = p * u + 1.0f;
  p = p * u + 1.0f;
  SURF4_PRECISE float result = p * intBitsToFloat((n + 127) << 23);
  return result;
}

// x^k for x in [0, 1] (clamped; NaN -> 0), k >= 0. 0^k = 0 for k > 0 and x^0 = 1 (also 0^0,
// as C's pow). Subnormal x counts as 0, as on GPUs that flush them.
SURF4_FN float surf4_pow01(float x, float k) {
  float xc = surf4_clamp01(x);
  bool positive = xc >= 1.17549435e-38f;
  SURF4_PRECISE float y = k * surf4_log2_positive(surf4_select(1.0f, xc, positive));
  float r = surf4_exp2_nonpositive(y);
  r = surf4_select(0.0f, r, positive);
  return surf4_select(1.0f, r, k > 0.0f);
}

// ---- Fragment stage (docs/DESIGN.md §6, §7).

struct Surf4Shading {
  vec4 r1;            // first observer vector: row 4 of R (W)
  vec4 r2;            // second observer vector: row 3 of R (Z)
  float ambient;      // Ia
  float specular;     // ks >= 0
  float silhouette;   // ki >= 0
  float boundary;     // kb >= 0
  float range_lo;     // colormap coordinate u = clamp((t − range_lo)·range_scale, 0, 1)
  float range_scale;
  float domain_colouring;  // 0: t through the colormap; k >= 1: t is a packed complex value, k − 1 argument steps
};

// cos²α for the angle α between r and the tangent plane spanned by the orthonormal frame
// (v1, v2). docs/DESIGN.md §6 defines r̃ = ⟨r,v1⟩v1 + ⟨r,v2⟩v2 and cos α = ⟨r, r̃⟩/‖r̃‖
// (0 when r̃ = 0); for an orthonormal frame ⟨r, r̃⟩ = ‖r̃‖² = a² + b² with a = ⟨r,v1⟩,
// b = ⟨r,v2⟩, so
// cos²α = a² + b² (clamped to 1 against rounding; exactly 0 when r̃ = 0). The splatter's input
// frames are orthonormalised once (raster/splat_points.h), and so must the GL backend's be.
SURF4_FN float surf4_cos2_to_plane(vec4 r, vec4 v1, vec4 v2) {
  SURF4_PRECISE float a = surf4_dot(r, v1);
  SURF4_PRECISE float b = surf4_dot(r, v2);
  SURF4_PRECISE float c2 = a * a + b * b;
  return surf4_min(c2, 1.0f);
}

// det[v1 v2 r1 r2] (columns), by Laplace expansion along the first two columns: the sum over
// the six row pairs (i, j) of ± (v1_i v2_j − v1_j v2_i)·(r1_k r2_l − r1_l r2_k), {k, l} the
// complementary rows, summed in the order written.
SURF4_FN float surf4_det_frame_observers(vec4 v1, vec4 v2, vec4 r1, vec4 r2) {
  SURF4_PRECISE float p12 = v1.x * v2.y - v1.y * v2.x;
  SURF4_PRECISE float p13 = v1.x * v2.z - v1.z * v2.x;
  SURF4_PRECISE float p14 = v1.x * v2.w - v1.w * v2.x;
  SURF4_PRECISE float p23 = v1.y * v2.z - v1.z * v2.y;
  SURF4_PRECISE float p24 = v1.y * v2.w - v1.w * v2.y;
  SURF4_PRECISE float p34 = v1.z * v2.w - v1.w * v2.z;
  SURF4_PRECISE float q12 = r1.x * r2.y - r1.y * r2.x;
  SURF4_PRECISE float q13 = r1.x * r2.z - r1.z * r2.x;
  SURF4_PRECISE float q14 = r1.x * r2.w - r1.w * r2.x;
  SURF4_PRECISE float q23 = r1.y * r2.z - r1.z * r2.y;
  SURF4_PRECISE float q24 = r1.y * r2.w - r1.w * r2.y;
  SURF4_PRECISE float q34 = r1.z * r2.w - r1.w * r2.z;
  SURF4_PRECISE float det = p12 * q34;
  det = det - p13 * q24;
  det = det + p14 * q23;
  det = det + p23 * q14;
  det = det - p24 * q13;
  det = det + p34 * q12;
  return det;
}

// I = Ia + Is·fs·fb clamped to [0, 1] (docs/DESIGN.md §6), D the boundary distance (>= 3e38: none).
SURF4_FN float surf4_illumination(vec4 v1, vec4 v2, float D, Surf4Shading s) {
  float c1 = surf4_cos2_to_plane(s.r1, v1, v2);
  float c2 = surf4_cos2_to_plane(s.r2, v1, v2);
  SURF4_PRECISE float one_minus = 1.0f - c1 * c2;
  float specular = surf4_pow01(one_minus, s.specular);
  float det = surf4_abs(surf4_det_frame_observers(v1, v2, s.r1, s.r2));
  SURF4_PRECISE float fs = surf4_min(1.0f, s.silhouette * det);
  // "No boundary" is fb = 1 outright: kb·∞ would be NaN for kb = 0.
  SURF4_PRECISE float fb_finite = surf4_clamp01(s.boundary * D);
  float fb = surf4_select(fb_finite, 1.0f, D >= 3.0e38f);
  SURF4_PRECISE float lit = s.ambient + specular * fs * fb;
  return surf4_clamp01(lit);
}

// g(t): the colormap at u = clamp((t − lo)·scale, 0, 1), linear between its 256 entries.
SURF4_FN vec4 surf4_colormap(float t, Surf4Shading s SURF4_COLORMAP_PARAM) {
  SURF4_PRECISE float u = surf4_clamp01((t - s.range_lo) * s.range_scale);
  SURF4_PRECISE float x = u * 255.0f;
  int i0 = int(x);
  int i1 = i0 < 255 ? i0 + 1 : 255;
  SURF4_PRECISE float f = x - float(i0);
  vec4 c0 = SURF4_COLORMAP_FETCH(i0);
  vec4 c1 = SURF4_COLORMAP_FETCH(i1);
  SURF4_PRECISE vec4 c = c0 + (c1 - c0) * f;
  return c;
}

// The fragment colour from the point's colour T(p) = g(t): T(p)·I (docs/DESIGN.md §7), alpha 1. T(p)
// does not depend on the view, so the splatter computes it once per point (surf4_colormap)
// and runs only this per frame; the result is the same as surf4_shade's.
SURF4_FN vec4 surf4_shade_base(vec4 v1, vec4 v2, vec4 base, float D, Surf4Shading s) {
  float lit = surf4_illumination(v1, v2, D, s);
  SURF4_PRECISE vec4 shaded = vec4(base.x * lit, base.y * lit, base.z * lit, 1.0f);
  return shaded;
}

// ---- Domain colouring (docs/DESIGN.md §7, "Domain colouring"): the enhanced phase portrait of
// a complex value w. The CPU packs w into t (core/shade/domain_colouring.h): t = k + b with
// k = floor(2048·phase), phase = arg(w)/2π mod 1, and b = the fraction of log2|w| rounded down to
// a multiple of 1/4096, both exact in a float; t < 0 marks an undefined w. Hue: the (cyclic)
// colormap at the phase; lightness: a sawtooth rising from 0.55 to 1 across every band
// 2^n <= |w| < 2^(n+1), times, with `steps` > 0 argument steps, one rising from 0.75 to 1 across
// every 1/steps of a turn. Undefined values are mid-grey.
SURF4_FN vec4 surf4_domain_colour(float t, float steps SURF4_COLORMAP_PARAM) {
  bool defined = t >= 0.0f;
  float tc = surf4_select(0.0f, t, defined);
  int k = int(tc);
  SURF4_PRECISE float band = tc - float(k);
  SURF4_PRECISE float phase = (float(k) + 0.5f) * 0.000488281250f;  // 1/2048
  SURF4_PRECISE float x = phase * 255.0f;
  int i0 = int(x);
  int i1 = i0 < 255 ? i0 + 1 : 255;
  SURF4_PRECISE float f = x - float(i0);
  vec4 c0 = SURF4_COLORMAP_FETCH(i0);
  vec4 c1 = SURF4_COLORMAP_FETCH(i1);
  SURF4_PRECISE vec4 hue = c0 + (c1 - c0) * f;
  SURF4_PRECISE float modulus = 0.550000012f + 0.449999988f * band;
  SURF4_PRECISE float turns = steps * phase;
  int whole = int(turns);
  SURF4_PRECISE float step_fraction = turns - float(whole);
  SURF4_PRECISE float stepped = 0.75f + 0.25f * step_fraction;
  float argument = surf4_select(1.0f, stepped, steps > 0.5f);
  SURF4_PRECISE float light = modulus * argument;
  SURF4_PRECISE vec4 lit = vec4(hue.x * light, hue.y * light, hue.z * light, 1.0f);
  return vec4(surf4_select(0.5f, lit.x, defined), surf4_select(0.5f, lit.y, defined),
              surf4_select(0.5f, lit.z, defined), 1.0f);
}

// T(p): the colormap's g(t), or the domain colouring of the packed t when the uniforms say so.
SURF4_FN vec4 surf4_point_colour(float t, Surf4Shading s SURF4_COLORMAP_PARAM) {
  vec4 mapped = surf4_colormap(t, s SURF4_COLORMAP_ARG);
  vec4 domain = surf4_domain_colour(t, s.domain_colouring - 1.0f SURF4_COLORMAP_ARG);
  bool use_domain = s.domain_colouring > 0.5f;
  return vec4(surf4_select(mapped.x, domain.x, use_domain), surf4_select(mapped.y, domain.y, use_domain),
              surf4_select(mapped.z, domain.z, use_domain), 1.0f);
}

// The fragment colour: T(p)·I (docs/DESIGN.md §7), alpha 1.
SURF4_FN vec4 surf4_shade(vec4 v1, vec4 v2, float t, float D, Surf4Shading s SURF4_COLORMAP_PARAM) {
  return surf4_shade_base(v1, v2, surf4_point_colour(t, s SURF4_COLORMAP_ARG), D, s);
}

// ---- Surfels (docs/DESIGN.md §5, "Surfels"): the tangent disc a point stands for, mapped by
// the view to a screen ellipse, rasterised with a truncated Gaussian weight. The splatter and
// the GL mirror both call these two functions, so footprint and weight are written once.

// The footprint's screen covariance in px², as vec4(Vxx, Vxy, Vyy, 0). The disc's Gaussian has
// σ = sigma (world units) along the orthonormal frame (v1, v2); the view maps tangent
// coordinates u to window pixels by the 2×2 matrix J = diag(sx, sy)·[⟨m1,v1⟩ ⟨m1,v2⟩;
// ⟨m2,v1⟩ ⟨m2,v2⟩], sx, sy = γ·(NDC scale)·(W/2, H/2) the pixels per world unit, so
// V = σ²·J·Jᵀ + ½·I: the low-pass of ½ px² (EWA's screen filter) keeps an edge-on disc at least
// about 2·√½ ≈ 1.4 px wide out to its truncation (q = 4, below), so no point vanishes. σ² is
// capped so that σ·(pixels per unit) <= 30 px (an isolated point with a huge radius stays a
// splat of <= 61 px half-width, inside every GL point-size limit). A zero frame (degenerate,
// docs/DESIGN.md §6) gives J = 0: the low-pass alone. The fourth component is the disc's own
// √det(σ²·J·Jᵀ) = σ²·|det J| in px² (its projected size before the low-pass), at least
// 1/64 px² (so an edge-on or degenerate disc keeps a positive weight): surf4_surfel_conic
// uses it to keep each footprint's integral that of the unfiltered disc.
SURF4_FN vec4 surf4_surfel_covariance(vec4 v1, vec4 v2, float sigma, Surf4View v, vec2 half_size) {
  SURF4_PRECISE float sx = v.ndc_scale.x * half_size.x;
  SURF4_PRECISE float sy = v.ndc_scale.y * half_size.y;
  SURF4_PRECISE float j11 = surf4_dot(v.m1, v1) * sx;
  SURF4_PRECISE float j12 = surf4_dot(v.m1, v2) * sx;
  SURF4_PRECISE float j21 = surf4_dot(v.m2, v1) * sy;
  SURF4_PRECISE float j22 = surf4_dot(v.m2, v2) * sy;
  SURF4_PRECISE float s2_wanted = sigma * sigma;
  SURF4_PRECISE float s2_cap = 1800.0f / (sx * sx + sy * sy);
  float s2 = surf4_min(s2_wanted, s2_cap);
  SURF4_PRECISE float vxx = s2 * (j11 * j11 + j12 * j12) + 0.5f;
  SURF4_PRECISE float vxy = s2 * (j11 * j21 + j12 * j22);
  SURF4_PRECISE float vyy = s2 * (j21 * j21 + j22 * j22) + 0.5f;
  SURF4_PRECISE float det_j = j11 * j22 - j12 * j21;
  SURF4_PRECISE float own = s2 * surf4_abs(det_j);
  float own_floored = surf4_select(own, 0.015625f, own < 0.015625f);
  return vec4(vxx, vxy, vyy, own_floored);
}

// The conic of a covariance and the point's weight: vec4(a, 2b, c, A·k) with [a b; b c] = V⁻¹,
// A = `weight`, the point's share of its sheet, 1/(sampling density around it) normalised to a
// mean of 1 (core/render/surfel.h): it makes one sheet's weights sum to about the same
// everywhere, so that `mean` blends overlapping sheets without mottling; and k = cov.w/√det V
// (EWA's normalisation): the low-pass spreads the disc's weight over a wider footprint instead
// of adding to it, so the footprint's integral is that of the disc alone and a sheet's sum per
// pixel is the same at every image size. Without k, where the low-pass dominates (small images,
// dense points) each weight's integral grows by √det V/cov.w, which differs between neighbours
// in R⁴ (their σ and frames differ) and breaks the partition of unity: the overlaps of sheets
// turn to a pixel-sized grain. det V >= ¼ (the low-pass), so the divisions are safe.
SURF4_FN vec4 surf4_surfel_conic(vec4 cov, float weight) {
  SURF4_PRECISE float det = cov.x * cov.z - cov.y * cov.y;
  SURF4_PRECISE float inv = 1.0f / det;
  SURF4_PRECISE float a = cov.z * inv;
  SURF4_PRECISE float b2 = -2.0f * cov.y * inv;
  SURF4_PRECISE float c = cov.x * inv;
  SURF4_PRECISE float k = cov.w / sqrt(det);
  return vec4(a, b2, c, weight * k);
}

// The weight at offset d (pixel centre − the point's window position) of a footprint with
// conic (a, 2b, c, weight): q = a·dx² + 2b·dx·dy + c·dy², w = weight·(e^(−q/2) − e^(−2)) for
// q < 4 (the Gaussian truncated at 2σ and lowered to reach 0 there, so it has no step), else 0.
// The bracket is evaluated as (1 − t)·P(t), t = q/4, P a cubic fitted to it (minimax on
// [0, 1): absolute error below 2.3e-4, 0.03 % of the peak 0.865, far below one 8-bit level):
// no exponential per pixel, which is the splatter's innermost loop. A pixel is covered by the
// point exactly when w > 0 (q < 4 and weight > 0). surf4_surfel_profile(q) is that bracket alone
// (meaningful for 0 <= q < 4); the density of the surfel estimate (core/render/surfel.cpp) uses
// it too, so the weights it normalises are the footprints' own profile.
// In C++ they are templates, so that the estimate can run them on 8 lanes at once (GCC's vector
// types), with the same operations in the same order. surf4_surfel_profile_t(t) is the bracket
// at t = q/4 (for 0 <= t < 1): the estimate scales its 1/σ² by 1/4 instead of each q (the same
// t bit for bit, a power of two), one multiplication fewer in its innermost loop.
#ifdef __cplusplus
#define SURF4_PROFILE_SCALAR Scalar
template <typename Scalar>
#else
#define SURF4_PROFILE_SCALAR float
#endif
SURF4_FN SURF4_PROFILE_SCALAR surf4_surfel_profile_t(SURF4_PROFILE_SCALAR t) {
  SURF4_PRECISE SURF4_PROFILE_SCALAR p = -0.253784964f * t + 0.777212566f;
  p = p * t - 1.12382713f;
  p = p * t + 0.864439162f;
  SURF4_PRECISE SURF4_PROFILE_SCALAR bracket = (1.0f - t) * p;
  return bracket;
}
#ifdef __cplusplus
template <typename Scalar>
#endif
SURF4_FN SURF4_PROFILE_SCALAR surf4_surfel_profile(SURF4_PROFILE_SCALAR q) {
  SURF4_PRECISE SURF4_PROFILE_SCALAR t = q * 0.25f;
  return surf4_surfel_profile_t(t);
}
#undef SURF4_PROFILE_SCALAR

SURF4_FN float surf4_surfel_weight(vec2 d, vec4 conic) {
  SURF4_PRECISE float q = (conic.x * d.x + conic.y * d.y) * d.x + conic.z * d.y * d.y;
  SURF4_PRECISE float w = surf4_surfel_profile(q) * conic.w;
  float inside = surf4_select(0.0f, w, q < 4.0f);
  return surf4_select(0.0f, inside, inside > 0.0f);
}
