// The illumination model (DESIGN §4): the lecture's empirical, local Phong
// equation, written once, generic in the lane type F (float or simd::FloatL):
//
//   I = mE + sA⊗mA + Σ_k att_k·spot_k·shadow_k·[lA_k⊗mA + lD_k⊗mD·max(n·l_k,0)
//                                              + f_k·lS_k⊗mS·Σ_k^h],   f_k = 0 where n·l_k ≤ 0
//   Σ = max(v·r, 0), r = 2(n·l)n − l   (SpecularModel::Phong)
//   Σ = max(n·ĥ, 0), ĥ = (l+v)/|l+v|   (SpecularModel::Blinn)
//
// Sources: the lecture (../shared/000_e8a1beb47fc5c1f1.txt, "Phongův osvětlovací model": ambient,
// diffuse = Lambert, specular with r or the halfway vector, emission); J. Blinn, "Models of Light
// Reflection for Computer Synthesized Pictures", SIGGRAPH 1977 (the halfway vector); OpenGL 2.1
// specification §2.14.1 (per-light ambient term, attenuation 1/(kc + kl·d + kq·d²), spot cutoff
// and exponent); KHR_lights_punctual (range window clamp(1 − (d/range)⁴, 0, 1)², the smooth cone).
//
// Inputs per point (one per lane): position p (world units), unit normal n, unit view vector v
// (towards the eye), material mA, mD, mS, mE (linear RGB) and shininess h ≥ 0 — per lane, since
// deferred shading has per-pixel materials. Lights come as PreparedLight (built once per frame by
// prepareLights): flat float fields the lanes broadcast, no variant, no virtual call.
//
// Light models:
//  - Directional: l = −direction, att = 1, no range window.
//  - Point/spot/area samples: att = 1 (None), 1/max(d, 1e-4)² (InverseSquare: no inf at the
//    light), 1/max(kc + kl·d + kq·d², 1e-8) (Polynomial), times the range window when the range
//    is finite; exactly 0 where d ≥ range (so tile/cluster light culling is exact).
//  - Spot, OpenGL: max(−l·dir, 0)^exponent where −l·dir ≥ cos(cutoff), else 0.
//  - Spot, Smooth: t = clamp((cosθ − cosOuter)/(cosInner − cosOuter), 0, 1), spot = t². This is
//    the squared ramp of the KHR_lights_punctual reference code (not smoothstep), chosen because
//    it is what the extension specifies, so glTF scenes match other viewers; cosInner − cosOuter
//    is clamped below at 1e-3 as in that code.
//  - Area (rectangle, disk): `samples` point lights at Hammersley points on the area (mapped to
//    the disk by Shirley–Chiu's concentric map), deterministic; each carries 1/N of the light's
//    colours and emits like a Lambertian area element: its intensity falls as cos of the angle to
//    the emitter normal, max(cos, 0) one-sided or |cos| two-sided. Seen along the normal from far
//    away the N samples add up to one point light of the same intensity.
//
// Kernel (detail::accumulateLights): lights go in groups of four, computed side by side as
// PerLight<F, 4> values (simd/per_light.h), so the out-of-order core always has four independent
// chains (+30% over one light at a time, LightLoop::OneByOne); one range test and
// early-out per group. Groups of four point lights with no cone take a shorter path when they
// share inverse-square attenuation (GroupKind::Point: attenuation (1/d)²) or have none but the
// range window (GroupKind::Windowed: the many-light benchmarks' lights): no w, no cone code, no
// attenuation reciprocal; any other group and the last count % 4 lights take the general one. No
// square root or division per light: 1/d by rsqrt (14-bit estimate + one Newton step); Blinn works
// with σ² so that pow needs no |l + v| and one reciprocal (estimate + Newton), polynomial
// attenuation another; fastPow uses AVX-512's exponent/mantissa instructions. About 46 FMA-class
// operations per 16 pixel-light pairs in the point path (the machine does two per cycle), a third
// of them in fastPow.
//
// AVX2 (detail::shadeParts): FloatL is two __m256 there, and GCC 12's fixed_size<16> keeps its
// masks as bitsets (a vmovmskps per compare, a bits-to-vector conversion per select) and spills
// the four-light interleave; so shade<FloatL> splits the pack into two 8-lane native registers
// (simd::FloatH), runs the same kernel on each and joins the results. The estimates are 12-bit
// there (vrcpps, vrsqrtps; one Newton step still lands within 2e-7, see simd.h), the
// exponent tools bit fields. The Shadow callback still answers per FloatL pack: both halves read
// one cached answer per light, asked only for lights some half needs.
//
// Precision: shade<FloatL> and shade<float> use fastPow (relative error < 3e-5 measured, < 1e-4
// promised, see fast_math.h) and Newton-refined estimates (~2 ulp); against shadeScalar
// (std::pow, the oracle) they agree within 2e-4 relative + 1e-6 absolute per channel
// (tests/shading_test.cpp; the worst case of the random test is 0.21 of that tolerance). The
// tolerance is what the highlight needs, not the pow: σ^h turns a relative error ε of σ into
// h·ε, so at h = 256 a few ulp of σ are ~1e-4. This is also why Blinn's |l + v|² is formed from
// l + v: the shorter 1 + 2·v·l + v·v loses ~1e-7/|l + v|² where l ≈ −v (grazing back light)
// and misses the tolerance there. No NaN or inf for finite inputs, including zero-length
// normals, p at a light's position, h = 0, h = 1e6, lights behind the surface and v parallel
// to l.
//
// Cost (bench/shading_bench.cpp, Blinn, per-pixel h, range window, 64 point lights, 1280×720,
// 2-core Zen 5, FTZ/DAZ on): about 1.2e9 pixel-light evaluations/s on one core, 2.2e9 on two
// (0.5e9 / 0.9e9 with a square root, a division and the Cephes polynomials), i.e. ~36 cycles per
// 16 pairs at the machine's ~3.1 GHz against ~23 for the FMA-class operations alone. Spot
// lights with polynomial attenuation (general path) reach about 0.8× the point path; std::pow
// per pair (shadeScalar) 0.03e9. With AVX2 (2-core Zen 3, a machine shared with two builds,
// medians of 5): 0.40–0.42e9 on one core with the native halves, against 0.13e9 for the same
// kernel on fixed_size<16> (Forward+ with 1024 small lights: lighting pass ~70–90 ms against
// ~105–140 ms).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "math/vec.h"
#include "scene/light.h"
#include "scene/render_settings.h"
#include "shading/fast_math.h"
#include "simd/simd.h"

namespace lucerna::shading {

using lucerna::SpecularModel;  // scene/render_settings.h: Phong (reflected vector), Blinn

// How the lane kernel walks the light list: one light per iteration, or four lights interleaved
// per iteration (independent dependency chains, one early-out test per group; DESIGN §8).
enum class LightLoop { OneByOne, Interleaved4 };

// ---------------------------------------------------------------------------------------------
// Vec3 of lanes: the few operators the kernel needs.
template <class F>
struct Vec3T {
    F x, y, z;
};
template <class F>
inline Vec3T<F> operator+(const Vec3T<F>& a, const Vec3T<F>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class F>
inline Vec3T<F> operator-(const Vec3T<F>& a, const Vec3T<F>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class F>
inline Vec3T<F> operator*(const Vec3T<F>& a, const F& s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <class F>
inline Vec3T<F> operator*(const Vec3T<F>& a, const Vec3T<F>& b) {  // ⊗, component-wise
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <class F>
inline F dot(const Vec3T<F>& a, const Vec3T<F>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class F>
inline Vec3T<F> broadcast(Vec3f v) {
    return {F(v.x), F(v.y), F(v.z)};
}
inline Vec3f toVec3f(const Vec3T<float>& v) {
    return {v.x, v.y, v.z};
}

// One surface point per lane.
template <class F>
struct SurfaceT {
    Vec3T<F> position, normal, view;                // p, unit n, unit v (towards the eye)
    Vec3T<F> ambient, diffuse, specular, emission;  // mA, mD, mS, mE
    F shininess;                                    // h ≥ 0
};

// The four sums of the equation separately (debug views); total() is I.
template <class F>
struct ShadeTerms {
    Vec3T<F> ambient, diffuse, specular, emission;
    Vec3T<F> total() const { return ambient + diffuse + specular + emission; }
};

// ---------------------------------------------------------------------------------------------
// A light as the kernel sees it: every lucerna::Light becomes one PreparedLight, except an area
// light, which becomes `samples` of them. 27 floats + a few flags (~128 bytes).
struct PreparedLight {
    enum class Kind : uint8_t { Directional, Local };
    enum class Cone : uint8_t { None, OpenGL, Smooth, Lambert };

    Kind kind = Kind::Local;
    Cone cone = Cone::None;
    Attenuation::Model model = Attenuation::Model::None;
    bool twoSided = false;    // Lambert cone only: |cos| instead of max(cos, 0)
    bool hasAmbient = false;  // ambient colour non-zero (skips three FMAs per light when not)
    // The kernel's short paths (detail::GroupKind): Local, Cone::None and InverseSquare
    // attenuation (Point) or none but the range window (Windowed); General otherwise.
    enum class Path : uint8_t { General, Point, Windowed };
    Path path = Path::General;
    int source = 0;  // index of the lucerna::Light it came from

    // Local: position. Directional: the unit vector towards the light (−direction).
    // The kernel reads both as the homogeneous position (position, w): L = position − p·w.
    Vec3f position{0, 0, 0};
    float w = 1.0f;
    Color3f ambient{0.0f}, diffuse{0.0f}, specular{0.0f};  // × intensity (× 1/N for samples)

    // Attenuation 1/max(kc + kl·d + kq·d², kMinDenominator): None → (1,0,0), InverseSquare →
    // (0,0,1), Polynomial → the light's coefficients.
    float kc = 1.0f, kl = 0.0f, kq = 0.0f;
    float range = std::numeric_limits<float>::infinity();
    float range2 = std::numeric_limits<float>::infinity();  // range², d² ≥ range2 → exactly 0
    float invRange2 = 0.0f;                                 // 1/range² (0: no window)

    // Cone: spot = [c ≥ cosCutoff] · clamp(c·coneScale + coneOffset, 0, 1)^coneExponent with
    // c = −l·axis (c = |c| when twoSided). The original parameters are kept for the reference.
    Vec3f axis{0, 0, -1};  // direction the light travels (spot axis, emitter normal)
    float cosCutoff = -2.0f, coneScale = 0.0f, coneOffset = 1.0f, coneExponent = 0.0f;
    float spotExponent = 0.0f;                // OpenGL exponent
    float cosInner = 1.0f, cosOuter = -1.0f;  // Smooth cone

    bool rangeLimited() const { return range < std::numeric_limits<float>::infinity(); }
};

inline constexpr float kMinDistance = 1e-4f;     // InverseSquare: d clamped below here
inline constexpr float kMinDenominator = 1e-8f;  // = kMinDistance², the attenuation divisor
inline constexpr float kMinConeWidth = 1e-3f;    // cosInner − cosOuter, as in KHR's code

// Builds the flat form once per frame. `areaSamples` > 0 overrides AreaLight::samples (the
// render setting); otherwise each area light uses its own count. Throws lucerna::Error for
// negative attenuation coefficients, a non-positive range or a sample count < 1.
std::vector<PreparedLight> prepareLights(std::span<const Light> lights, int areaSamples = 0);

// An area light's surface (rectangle or disk) in an orthonormal frame (u, v, normal): where
// prepareLights puts its samples, and what the ray-traced methods sample and hit.
struct AreaSurface {
    AreaLight::Shape shape = AreaLight::Shape::Rectangle;
    Vec3f centre{0, 0, 0}, u{1, 0, 0}, v{0, 0, 1}, normal{0, -1, 0};
    float halfWidth = 0.5f, halfHeight = 0.5f, radius = 0.5f;
    bool twoSided = false;

    float area() const;
    // The point of s ∈ [0, 1)²: the rectangle's (u, v) square, or the disk by Shirley–Chiu's
    // concentric map; uniform in area for uniform s.
    Vec3f point(Vec2f s) const;
    // The t of origin + t·direction on the emitter (its emitting side, or either when two-sided)
    // in (0, tMax), or −1.
    float intersect(Vec3f origin, Vec3f direction, float tMax) const;
};
// Throws lucerna::Error for a light that is not an area light or has a zero normal.
AreaSurface areaSurface(const Light& light);
// One point of an area light as the kernel lights with it: the light's colours × intensity ×
// scale at `position`, emitting like a Lambertian element about the light's normal.
PreparedLight prepareAreaSample(const Light& light, int source, Vec3f position, float scale);

// ---------------------------------------------------------------------------------------------
// The scalar reference (test oracle): the textbook formula with std::pow, one light at a time.
struct SurfacePoint {
    Vec3f position, normal, view;
    Color3f ambient, diffuse, specular, emission;
    float shininess = 0.0f;
};
struct ScalarTerms {
    Color3f ambient, diffuse, specular, emission;
    Color3f total() const { return ambient + diffuse + specular + emission; }
};
float referenceAttenuation(const PreparedLight& light, float d);
float referenceSpot(const PreparedLight& light, Vec3f l);
// shadow: one factor per prepared light, or empty for "unshadowed" (all 1).
ScalarTerms shadeScalar(const SurfacePoint& s, Color3f sceneAmbient,
                        std::span<const PreparedLight> lights, SpecularModel model,
                        std::span<const float> shadow = {});

// ---------------------------------------------------------------------------------------------
// The generic core.

// Shadow callbacks: shadow(k) returns the factor of prepared light k for every lane (F). The
// default type means "no shadows" and costs nothing.
struct Unshadowed {};

namespace detail {

// Σ over lights of the light-side factors; the material colours multiply once at the end.
template <class F>
struct LightSums {
    Vec3T<F> ambient{F(0.0f), F(0.0f), F(0.0f)};
    Vec3T<F> diffuse{F(0.0f), F(0.0f), F(0.0f)};
    Vec3T<F> specular{F(0.0f), F(0.0f), F(0.0f)};
};

template <class F>
inline void addScaled(Vec3T<F>& acc, Color3f c, const F& s) {
    acc.x = acc.x + F(c.x) * s;
    acc.y = acc.y + F(c.y) * s;
    acc.z = acc.z + F(c.z) * s;
}

// What every light needs of the pack, computed once per shade() call instead of once per light.
template <class F>
struct PackTerms {
    Vec3T<F> position, normal, view;
    F nv;        // n·v
    F exponent;  // Blinn: h/2, the power of σ² = (n·ĥ)², which needs no square root; Phong: h
};

// The three straight-line paths of the kernel. Point: every light of the group is a point light
// with inverse-square attenuation and no cone (the common case of glTF scenes): L = position − p,
// attenuation (1/d)², no reciprocal, no cone code. Windowed: point lights with no attenuation but
// the range window (the many-light benchmarks, lights of a fixed range): attenuation window².
// General: every light (directional, polynomial, spot cones, area samples).
enum class GroupKind { Point, Windowed, General };

template <int N>
inline GroupKind groupKind(const PreparedLight* lk) {
    const PreparedLight::Path path = lk[0].path;
    for (int j = 1; j < N; ++j)
        if (lk[j].path != path) return GroupKind::General;
    return path == PreparedLight::Path::Point      ? GroupKind::Point
           : path == PreparedLight::Path::Windowed ? GroupKind::Windowed
                                                   : GroupKind::General;
}

// Light j's field `member` in component j.
template <class F, int N, class T>
inline PerLight<F, N> perLight(const PreparedLight* lk, T PreparedLight::*member) {
    PerLight<F, N> r;
    for (int j = 0; j < N; ++j) r.v[j] = F(lk[j].*member);
    return r;
}
template <class F, int N>
inline Vec3T<PerLight<F, N>> perLight(const PreparedLight* lk, Vec3f PreparedLight::*member) {
    Vec3T<PerLight<F, N>> r;
    for (int j = 0; j < N; ++j) r.x.v[j] = F((lk[j].*member).x);
    for (int j = 0; j < N; ++j) r.y.v[j] = F((lk[j].*member).y);
    for (int j = 0; j < N; ++j) r.z.v[j] = F((lk[j].*member).z);
    return r;
}
// A pixel quantity, the same for every light.
template <int N, class F>
inline Vec3T<PerLight<F, N>> forEachLight(const Vec3T<F>& a) {
    return {PerLight<F, N>(a.x), PerLight<F, N>(a.y), PerLight<F, N>(a.z)};
}
template <class F, int N>
inline Vec3T<F> lightPart(const Vec3T<PerLight<F, N>>& a, int j) {
    return {a.x.v[j], a.y.v[j], a.z.v[j]};
}

// The spot cone of one light (also the Lambert emission of area samples): the choices between
// cone types and exponents are uniform per light, so they are branches, not masks.
template <class F>
inline F spotFactor(const PreparedLight& light, const Vec3T<F>& L, const F& invD) {
    F c = -dot(L, broadcast<F>(light.axis)) * invD;
    if (light.twoSided) c = simd::max(c, -c);
    const F t = simd::clamp01(c * F(light.coneScale) + F(light.coneOffset));
    const F spot = light.coneExponent == 1.0f   ? t
                   : light.coneExponent == 2.0f ? t * t
                                                : fastPow(t, F(light.coneExponent));
    return simd::select(c >= F(light.cosCutoff), spot, F(0.0f));
}

// Adds lights [begin, end) to `out`, N at a time (N = 1 or 4, end − begin a multiple of N), all
// of one GroupKind. The sums stay in registers for the whole run; one call per run of groups.
//
// The N lights of a group are computed side by side as PerLight<F, N> values (component j is
// light j), so every statement below issues N independent instructions. The range test of the
// group comes first: one early-out per group, and exactly 0 beyond the range. Inactive lanes
// are only excluded from the early-out; whatever they sum is discarded by shadeImpl.
//
// Per light, no square root and no division (each ~5 cycles of a single unit per 16 lanes on
// Zen 5, against 2 FMAs per cycle): 1/d = rsqrt(d²) (estimate + Newton, simd::rsqrt); the unit
// l is never formed, only n·l = (n·L)/d; Blinn's σ = n·ĥ = (n·l + n·v)/|l + v|, so σ² needs one
// reciprocal and pow(σ², h/2) = σ^h needs no square root; Phong's v·r = 2(n·l)(n·v) − v·l.
// Not inlined into shadeImpl: one flattened function per (N, model, kind) keeps compile time and
// register allocation sane.
template <int N, SpecularModel M, GroupKind Kind, class F, class Shadow>
[[gnu::noinline]] LUCERNA_FLATTEN void accumulateLights(const PreparedLight* lights, int begin,
                                                        int end, const PackTerms<F>& s,
                                                        const simd::Mask<F>& active,
                                                        const Shadow& shadow, LightSums<F>& out) {
    using G = PerLight<F, N>;  // one F per light of the group
    using P = PreparedLight;
    const G zero(0.0f), one(1.0f);
    LightSums<F> sums = out;
    for (int k = begin; k < end; k += N) {
        const PreparedLight* lk = lights + k;

        // L = position − p·w (w = 0: directional, L is the unit vector towards the light), and
        // the range test d² < range²; skip the group if no lane is lit.
        const Vec3T<G> p = forEachLight<N>(s.position);
        Vec3T<G> L;
        if constexpr (Kind != GroupKind::General) {
            L = perLight<F, N>(lk, &P::position) - p;
        } else {
            L = perLight<F, N>(lk, &P::position) - p * perLight<F, N>(lk, &P::w);
        }
        const G d2 = dot(L, L);
        const G range2 = perLight<F, N>(lk, &P::range2);
        if (!simd::any(simd::Mask<G>(active) && d2 < range2)) continue;

        // 1/d with d ≥ kMinDistance (no inf at the light), and n·l.
        const G d2c = simd::max(d2, G(kMinDenominator));
        const G invD = simd::rsqrt(d2c);
        const G nl = dot(forEachLight<N>(s.normal), L) * invD;

        // Attenuation 1/max(kc + kl·d + kq·d², 1e-8) (inverse square: (1/d)², the same clamp)
        // times the range window clamp(1 − (d²/range²)², 0, 1)².
        const G q = d2 * perLight<F, N>(lk, &P::invRange2);
        const G window = simd::max(one - q * q, zero);
        G attenuation;
        if constexpr (Kind == GroupKind::Point) {
            const G windowByD = window * invD;  // (window/d)², one multiply fewer
            attenuation = windowByD * windowByD;
        } else if constexpr (Kind == GroupKind::Windowed) {
            attenuation = window * window;
        } else {
            const G d = d2c * invD;
            const G denom = perLight<F, N>(lk, &P::kc) + perLight<F, N>(lk, &P::kl) * d +
                            perLight<F, N>(lk, &P::kq) * d2;
            attenuation = window * window * simd::reciprocal(simd::max(denom, G(kMinDenominator)));
        }
        G factor = simd::select(d2 < range2, attenuation, zero);  // exactly 0 beyond the range
        for (int j = 0; j < N; ++j) {
            if constexpr (Kind == GroupKind::General)
                if (lk[j].cone != P::Cone::None)
                    factor.v[j] = factor.v[j] * spotFactor(lk[j], lightPart(L, j), invD.v[j]);
            if constexpr (!std::is_same_v<Shadow, Unshadowed>)
                factor.v[j] = factor.v[j] * F(shadow(k + j));
        }

        // Ambient and diffuse.
        const G diffuse = factor * simd::max(nl, zero);
        for (int j = 0; j < N; ++j) {
            if (lk[j].hasAmbient) addScaled(sums.ambient, lk[j].ambient, factor.v[j]);
            addScaled(sums.diffuse, lk[j].diffuse, diffuse.v[j]);
        }

        // Specular: x = σ² (Blinn) or σ (Phong) in [0, 1], gated by n·l > 0.
        G x;
        if constexpr (M == SpecularModel::Blinn) {
            // σ² = (n·(l + v))² / |l + v|². |l + v|² is formed from l + v itself, not as
            // 1 + 2·v·l + v·v: that loses ~1e-7/|l + v|² relative where l ≈ −v (grazing back
            // light), which h = 256 would magnify past the tolerance.
            const Vec3T<G> hv = L * invD + forEachLight<N>(s.view);
            const G hh = simd::max(dot(hv, hv), G(1e-30f));  // v = −l: 0
            const G nh = simd::max(nl + G(s.nv), zero);      // n·(l + v) = |l + v|·σ
            x = simd::min(nh * nh * simd::reciprocal(hh), one);
        } else {
            const G vl = dot(forEachLight<N>(s.view), L) * invD;  // v·r = 2(n·l)(n·v) − v·l
            x = simd::clamp01((nl + nl) * G(s.nv) - vl);
        }
        const G spec = simd::select(nl > zero, factor * fastPow(x, G(s.exponent)), zero);
        for (int j = 0; j < N; ++j) addScaled(sums.specular, lk[j].specular, spec.v[j]);
    }
    out = sums;
}

// Lights [k, count) in runs of groups of N of one kind; returns where it stopped (the first
// index from which fewer than N lights are left).
template <int N, SpecularModel M, class F, class Shadow>
inline int accumulateRuns(const PreparedLight* lights, int k, int count, const PackTerms<F>& s,
                          const simd::Mask<F>& active, const Shadow& shadow, LightSums<F>& sums) {
    while (k + N <= count) {
        const GroupKind kind = groupKind<N>(lights + k);
        int end = k + N;
        while (end + N <= count && groupKind<N>(lights + end) == kind) end += N;
        if (kind == GroupKind::Point)
            accumulateLights<N, M, GroupKind::Point>(lights, k, end, s, active, shadow, sums);
        else if (kind == GroupKind::Windowed)
            accumulateLights<N, M, GroupKind::Windowed>(lights, k, end, s, active, shadow, sums);
        else
            accumulateLights<N, M, GroupKind::General>(lights, k, end, s, active, shadow, sums);
        k = end;
    }
    return k;
}

template <SpecularModel M, class F>
inline PackTerms<F> packTerms(const SurfaceT<F>& s) {
    return {s.position, s.normal, s.view, dot(s.normal, s.view),
            M == SpecularModel::Blinn ? s.shininess * F(0.5f) : s.shininess};
}

// Lights [begin, end) into `sums`: groups of four (Interleaved4), then one by one. begin is a
// multiple of 4, so splitting a list at such points forms the same groups as the whole list.
// Four is also the best group for the AVX2 register FloatH, although four lights' temporaries
// overflow its 16 ymm registers (measured, bench/shading_bench.cpp, Zen 3: four 1.1× faster
// than two, two 1.3× faster than one).
template <SpecularModel M, class F, class Shadow>
inline void accumulate(const PreparedLight* lights, int begin, int end, const PackTerms<F>& pack,
                       const simd::Mask<F>& active, LightLoop loop, const Shadow& shadow,
                       LightSums<F>& sums) {
    int k = begin;
    if (loop == LightLoop::Interleaved4)
        k = accumulateRuns<4, M>(lights, k, end, pack, active, shadow, sums);
    accumulateRuns<1, M>(lights, k, end, pack, active, shadow, sums);
}

// The material colours times the sums; inactive lanes come out as 0.
template <class F>
inline ShadeTerms<F> finish(const SurfaceT<F>& s, Color3f sceneAmbient, const LightSums<F>& sums,
                            const simd::Mask<F>& active) {
    const F zero(0.0f);
    ShadeTerms<F> out;
    out.ambient = s.ambient * (broadcast<F>(sceneAmbient) + sums.ambient);
    out.diffuse = s.diffuse * sums.diffuse;
    out.specular = s.specular * sums.specular;
    out.emission = s.emission;
    const auto mask = [&](Vec3T<F>& t) {
        t.x = simd::select(active, t.x, zero);
        t.y = simd::select(active, t.y, zero);
        t.z = simd::select(active, t.z, zero);
    };
    mask(out.ambient);
    mask(out.diffuse);
    mask(out.specular);
    mask(out.emission);
    return out;
}

template <SpecularModel M, class F, class Shadow>
LUCERNA_FLATTEN ShadeTerms<F> shadeImpl(const SurfaceT<F>& s, Color3f sceneAmbient,
                                        std::span<const PreparedLight> lights,
                                        const simd::Mask<F>& active, LightLoop loop,
                                        const Shadow& shadow) {
    LightSums<F> sums;
    accumulate<M>(lights.data(), 0, int(lights.size()), packTerms<M>(s), active, loop, shadow,
                  sums);
    return finish(s, sceneAmbient, sums, active);
}

// ---------------------------------------------------------------------------------------------
// The pack in native parts (simd::kSplitKernels, AVX2): a FloatL pack is simd::kParts FloatH
// registers, and the kernel runs on each part on its own, so every compare and select stays a
// vector mask in a register (GCC 12's fixed_size<16> keeps masks as bitsets on AVX2; see
// simd.h). The results are joined back into one FloatL pack; callers see no difference.
using simd::FloatH;

inline Vec3T<FloatH> vecPart(const Vec3T<simd::FloatL>& v, int i) {
    return {simd::part(v.x, i), simd::part(v.y, i), simd::part(v.z, i)};
}
inline SurfaceT<FloatH> surfacePart(const SurfaceT<simd::FloatL>& s, int i) {
    return {vecPart(s.position, i), vecPart(s.normal, i),      vecPart(s.view, i),
            vecPart(s.ambient, i),  vecPart(s.diffuse, i),     vecPart(s.specular, i),
            vecPart(s.emission, i), simd::part(s.shininess, i)};
}
inline void setPart(Vec3T<simd::FloatL>& v, int i, const Vec3T<FloatH>& p) {
    simd::setPart(v.x, i, p.x);
    simd::setPart(v.y, i, p.y);
    simd::setPart(v.z, i, p.z);
}
inline void setPart(ShadeTerms<simd::FloatL>& t, int i, const ShadeTerms<FloatH>& p) {
    setPart(t.ambient, i, p.ambient);
    setPart(t.diffuse, i, p.diffuse);
    setPart(t.specular, i, p.specular);
    setPart(t.emission, i, p.emission);
}

// The Shadow callback answers a whole FloatL pack per light; the parts read their lanes of one
// cached answer, so the provider is asked once per light and pack, and only for lights that
// some part's range test lets through (like the unsplit kernel). Lights go in chunks of
// kShadowChunk (4 KiB of cache on the stack).
inline constexpr int kShadowChunk = 64;  // a multiple of the group of four

template <class Shadow>
struct ShadowCache {
    ShadowCache(const Shadow* s, int first) : shadow(s), begin(first) {}  // value: not cleared
    const Shadow* shadow;
    int begin;           // first light of the chunk
    uint64_t known = 0;  // bit k − begin: light k asked
    alignas(64) float value[kShadowChunk][simd::kLanes];

    const float* get(int k) {
        const int i = k - begin;
        if (!((known >> i) & 1u)) {
            const simd::FloatL v = (*shadow)(k);
            simd::store(v, value[i]);
            known |= uint64_t(1) << i;
        }
        return value[i];
    }
};
template <class Shadow>
struct ShadowPart {
    ShadowCache<Shadow>* cache;
    int part;
    FloatH operator()(int k) const {
        return FloatH(cache->get(k) + part * int(FloatH::size()),
                      std::experimental::vector_aligned);
    }
};

template <SpecularModel M, class Shadow>
LUCERNA_FLATTEN ShadeTerms<simd::FloatL> shadeParts(const SurfaceT<simd::FloatL>& s,
                                                    Color3f sceneAmbient,
                                                    std::span<const PreparedLight> lights,
                                                    const simd::MaskL& active, LightLoop loop,
                                                    const Shadow& shadow) {
    constexpr int P = simd::kParts;
    const std::array<simd::MaskH, P> act = simd::parts(active);
    // A part with no active lane (half a pack at a triangle's edge) skips the lights: 0.
    const simd::FloatL zeroL(0.0f);
    ShadeTerms<simd::FloatL> out{
        {zeroL, zeroL, zeroL}, {zeroL, zeroL, zeroL}, {zeroL, zeroL, zeroL}, {zeroL, zeroL, zeroL}};
    if constexpr (std::is_same_v<Shadow, Unshadowed>) {
        for (int i = 0; i < P; ++i) {
            if (!simd::any(act[size_t(i)])) continue;
            const SurfaceT<FloatH> part = surfacePart(s, i);
            LightSums<FloatH> sums;
            accumulate<M>(lights.data(), 0, int(lights.size()), packTerms<M>(part), act[size_t(i)],
                          loop, shadow, sums);
            setPart(out, i, finish(part, sceneAmbient, sums, act[size_t(i)]));
        }
    } else {
        std::array<bool, P> live;
        std::array<PackTerms<FloatH>, P> pack;
        std::array<LightSums<FloatH>, P> sums;
        for (int i = 0; i < P; ++i) {
            live[size_t(i)] = simd::any(act[size_t(i)]);
            pack[size_t(i)] = packTerms<M>(surfacePart(s, i));
        }
        const int count = int(lights.size());
        for (int c = 0; c < count; c += kShadowChunk) {
            const int end = std::min(count, c + kShadowChunk);
            ShadowCache<Shadow> cache(&shadow, c);
            for (int i = 0; i < P; ++i)
                if (live[size_t(i)])
                    accumulate<M>(lights.data(), c, end, pack[size_t(i)], act[size_t(i)], loop,
                                  ShadowPart<Shadow>{&cache, i}, sums[size_t(i)]);
        }
        for (int i = 0; i < P; ++i)
            if (live[size_t(i)])
                setPart(out, i,
                        finish(surfacePart(s, i), sceneAmbient, sums[size_t(i)], act[size_t(i)]));
    }
    return out;
}

}  // namespace detail

// The equation for one point per lane against `lights`; lanes outside `active` return 0.
// F = float gives the scalar instance of the same code (Mask<float> = bool). With AVX2 a FloatL
// pack runs as native parts (detail::shadeParts) with the same results within the tolerances.
template <class F, class Shadow = Unshadowed>
ShadeTerms<F> shade(const SurfaceT<F>& s, Color3f sceneAmbient,
                    std::span<const PreparedLight> lights, SpecularModel model,
                    const simd::Mask<F>& active, LightLoop loop = LightLoop::Interleaved4,
                    const Shadow& shadow = {}) {
    if constexpr (std::is_same_v<F, simd::FloatL> && simd::kSplitKernels) {
        return model == SpecularModel::Phong ? detail::shadeParts<SpecularModel::Phong>(
                                                   s, sceneAmbient, lights, active, loop, shadow)
                                             : detail::shadeParts<SpecularModel::Blinn>(
                                                   s, sceneAmbient, lights, active, loop, shadow);
    } else {
        return model == SpecularModel::Phong ? detail::shadeImpl<SpecularModel::Phong>(
                                                   s, sceneAmbient, lights, active, loop, shadow)
                                             : detail::shadeImpl<SpecularModel::Blinn>(
                                                   s, sceneAmbient, lights, active, loop, shadow);
    }
}

// ---------------------------------------------------------------------------------------------
// The driver over SoA arrays (a G-buffer, a vertex batch): the only code that knows the lane
// count. Arrays need no particular alignment; any output channel may be null (not written).
struct InputChannels {
    const float* x = nullptr;
    const float* y = nullptr;
    const float* z = nullptr;
};
struct OutputChannels {
    float* r = nullptr;
    float* g = nullptr;
    float* b = nullptr;
};
struct SurfaceArrays {
    InputChannels position, normal, view, ambient, diffuse, specular, emission;
    const float* shininess = nullptr;
};
struct ShadeOutputs {
    OutputChannels total, ambient, diffuse, specular, emission;
};

// Shades points [begin, end) of `in` into the same indices of `out`. A thread may call it on
// any sub-range; results do not depend on how the range is split.
void shadePoints(const SurfaceArrays& in, int64_t begin, int64_t end, Color3f sceneAmbient,
                 std::span<const PreparedLight> lights, SpecularModel model, LightLoop loop,
                 const ShadeOutputs& out);

// The same loop with the scalar reference, one point at a time (benchmark baseline).
void shadePointsScalar(const SurfaceArrays& in, int64_t begin, int64_t end, Color3f sceneAmbient,
                       std::span<const PreparedLight> lights, SpecularModel model,
                       const ShadeOutputs& out);

}  // namespace lucerna::shading
