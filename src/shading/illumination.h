// The illumination model (DESIGN §4, issue 3 items 1–2): the lecture's empirical, local Phong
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
// Precision: shade<FloatL> and shade<float> use fastPow (relative error < 1e-5 measured, see
// fast_math.h); against shadeScalar (std::pow, the oracle) they agree within 2e-4 relative +
// 1e-6 absolute per channel (tests/shading_test.cpp). No NaN or inf for finite inputs, including
// zero-length normals, p at a light's position, h = 0, h = 1e6, lights behind the surface and
// v parallel to l.
//
// Cost (bench/shading_bench.cpp, Blinn, per-pixel h, range window, 64 point lights, 1280×720,
// 2-core Zen 5): about 0.47e9 pixel-light evaluations/s on one core, 0.9e9 on two (FTZ/DAZ on);
// ~95 vector operations, 2 sqrt and 1 division per 16 pixel-light pairs, most of it in fastPow.
#pragma once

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
    int source = 0;           // index of the lucerna::Light it came from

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

// Adds lights lk[0..N) (prepared indices first .. first+N) to `sums`. N = 1 or 4. With N = 4
// the range test of all four runs first (one early-out per group), then the four evaluations
// follow as straight-line code (Cone says whether any light of the group has a cone; without one
// the only branch left is the uniform ambient test), so their chains overlap.
//
// Per light: one sqrt for d, one more for |ĥ'| (Blinn), and a single division: with
// ĥ' = L + d·v = d·(l + v) (same direction as l + v), 1/(d·denom·|ĥ'|) yields 1/d, 1/denom and
// 1/|ĥ'| by multiplications. The unit l itself is never formed: n·l = (n·L)/d.
// Not inlined into shadeImpl: one flattened function per (N, model, cone) keeps compile time
// and register allocation sane; the call costs nothing next to four lights of work.
template <int N, SpecularModel M, bool Cone, class F, class Shadow>
[[gnu::noinline]] LUCERNA_FLATTEN void accumulateLights(const PreparedLight* lk, int first,
                                                        const SurfaceT<F>& s,
                                                        const lanes::Mask<F>& active,
                                                        const Shadow& shadow, LightSums<F>& sums) {
    using Mask = lanes::Mask<F>;
    const F zero(0.0f), one(1.0f);
    const auto toLight = [&](const PreparedLight& light) {  // L = position − p·w
        const F w(light.w);
        return Vec3T<F>{F(light.position.x) - s.position.x * w,
                        F(light.position.y) - s.position.y * w,
                        F(light.position.z) - s.position.z * w};
    };

    // Range test d² < range² (exactly 0 beyond the range); skip the group if no lane is lit.
    Mask valid[N];
    bool anyValid = false;
#pragma GCC unroll 4
    for (int j = 0; j < N; ++j) {
        const Vec3T<F> L = toLight(lk[j]);
        valid[j] = active;
        valid[j] &= dot(L, L) < F(lk[j].range2);
        anyValid = anyValid || lanes::any(valid[j]);
    }
    if (!anyValid) return;

#pragma GCC unroll 4
    for (int j = 0; j < N; ++j) {
        const PreparedLight& light = lk[j];
        const Vec3T<F> L = toLight(light);
        const F d2 = dot(L, L);
        const F d = lanes::sqrt(lanes::max(d2, F(kMinDenominator)));  // ≥ kMinDistance
        const F denom =
            lanes::max(F(light.kc) + F(light.kl) * d + F(light.kq) * d2, F(kMinDenominator));
        F invD, invDenom, sigmaRaw, invH;
        if constexpr (M == SpecularModel::Blinn) {
            const Vec3T<F> hp = L + s.view * d;
            const F hl = lanes::sqrt(lanes::max(dot(hp, hp), F(1e-30f)));
            const F dDenom = d * denom;
            const F r = one / (dDenom * hl);
            invD = r * (denom * hl);
            invDenom = r * (d * hl);
            invH = r * dDenom;
            sigmaRaw = dot(s.normal, hp);
        } else {
            const F r = one / (d * denom);
            invD = r * denom;
            invDenom = r * d;
            invH = invD;
            // v·r = 2(n·l)(n·v) − v·l, all ÷ d
            const F nL = dot(s.normal, L);
            sigmaRaw = (nL + nL) * dot(s.normal, s.view) - dot(s.view, L);
        }
        const F q = d2 * F(light.invRange2);  // (d/range)²
        const F window = lanes::max(one - q * q, zero);
        F factor = lanes::select(valid[j], window * window * invDenom, zero);

        // Spot cone (also the Lambert emission of area samples).
        if constexpr (Cone) {
            if (light.cone != PreparedLight::Cone::None) {
                F c = -dot(L, broadcast<F>(light.axis)) * invD;
                if (light.twoSided) c = lanes::max(c, -c);
                const F t = lanes::clamp01(c * F(light.coneScale) + F(light.coneOffset));
                F spot = light.coneExponent == 1.0f   ? t
                         : light.coneExponent == 2.0f ? t * t
                                                      : fastPow(t, F(light.coneExponent));
                spot = lanes::select(c >= F(light.cosCutoff), spot, zero);
                factor = factor * spot;
            }
        }
        if constexpr (!std::is_same_v<Shadow, Unshadowed>) factor = factor * F(shadow(first + j));

        // Ambient, diffuse, and the specular term gated by n·l > 0.
        const F nl = dot(s.normal, L) * invD;
        if (light.hasAmbient) addScaled(sums.ambient, light.ambient, factor);
        addScaled(sums.diffuse, light.diffuse, factor * lanes::max(nl, zero));
        const F spec = fastPow(lanes::clamp01(sigmaRaw * invH), s.shininess);
        addScaled(sums.specular, light.specular, lanes::select(nl > zero, factor * spec, zero));
    }
}

// Dispatch on the group's uniform cone flag.
template <int N, SpecularModel M, class F, class Shadow>
inline void accumulateGroup(const PreparedLight* lk, int first, const SurfaceT<F>& s,
                            const lanes::Mask<F>& active, const Shadow& shadow,
                            LightSums<F>& sums) {
    bool cone = false;
    for (int j = 0; j < N; ++j) cone = cone || lk[j].cone != PreparedLight::Cone::None;
    if (cone)
        accumulateLights<N, M, true>(lk, first, s, active, shadow, sums);
    else
        accumulateLights<N, M, false>(lk, first, s, active, shadow, sums);
}

template <SpecularModel M, class F, class Shadow>
LUCERNA_FLATTEN ShadeTerms<F> shadeImpl(const SurfaceT<F>& s, Color3f sceneAmbient,
                                        std::span<const PreparedLight> lights,
                                        const lanes::Mask<F>& active, LightLoop loop,
                                        const Shadow& shadow) {
    LightSums<F> sums;
    const int count = int(lights.size());
    int k = 0;
    if (loop == LightLoop::Interleaved4)
        for (; k + 4 <= count; k += 4)
            accumulateGroup<4, M>(lights.data() + k, k, s, active, shadow, sums);
    for (; k < count; ++k) accumulateGroup<1, M>(lights.data() + k, k, s, active, shadow, sums);

    const F zero(0.0f);
    ShadeTerms<F> out;
    out.ambient = s.ambient * (broadcast<F>(sceneAmbient) + sums.ambient);
    out.diffuse = s.diffuse * sums.diffuse;
    out.specular = s.specular * sums.specular;
    out.emission = s.emission;
    // Inactive lanes come out as 0.
    const auto mask = [&](Vec3T<F>& t) {
        t.x = lanes::select(active, t.x, zero);
        t.y = lanes::select(active, t.y, zero);
        t.z = lanes::select(active, t.z, zero);
    };
    mask(out.ambient);
    mask(out.diffuse);
    mask(out.specular);
    mask(out.emission);
    return out;
}

}  // namespace detail

// The equation for one point per lane against `lights`; lanes outside `active` return 0.
// F = float gives the scalar instance of the same code (Mask<float> = bool).
template <class F, class Shadow = Unshadowed>
ShadeTerms<F> shade(const SurfaceT<F>& s, Color3f sceneAmbient,
                    std::span<const PreparedLight> lights, SpecularModel model,
                    const lanes::Mask<F>& active, LightLoop loop = LightLoop::Interleaved4,
                    const Shadow& shadow = {}) {
    return model == SpecularModel::Phong ? detail::shadeImpl<SpecularModel::Phong>(
                                               s, sceneAmbient, lights, active, loop, shadow)
                                         : detail::shadeImpl<SpecularModel::Blinn>(
                                               s, sceneAmbient, lights, active, loop, shadow);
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
