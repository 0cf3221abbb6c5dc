// Fog (DESIGN §4): the fog factor f from the distance of a point to the eye, and the blend
// c = f·cs + (1 − f)·cf of the surface colour cs with the fog colour cf. f = 1 is no fog,
// f = 0 is pure fog colour.
//
// Source: the lecture's fog section ("Mlha", ../shared/000_e8a1beb47fc5c1f1.txt) and OpenGL 2.1
// §3.10 (equations 3.24–3.26):
//   linear          f = (end − z) / (end − start)
//   exponential     f = e^(−density·z)
//   exponential²    f = e^(−(density·z)²)
// each clamped to [0, 1]; Fog::Mode::None gives f = 1.
//
// Parameters (scene/fog.h): start, end and z in view-space units (the scene's length unit);
// density in 1/length unit. The distance z is either
//   Fog::Distance::Plane   the eye-plane depth −z_view (OpenGL's usual approximation |z_eye|),
//   Fog::Distance::Radial  the Euclidean distance |p_view| from the eye (≥ plane depth; no fog
//                          change when the camera turns in place).
// CLI: `--fog none|linear|exp|exp2`, `--fog-distance plane|radial` (names: scene/fog.h).
//
// Degenerate parameters (chosen, documented, tested; never NaN, always f ∈ [0, 1]):
//   - start ≥ end (linear): a step at start, f = 1 for z < start, else 0. OpenGL leaves
//     start = end implementation-defined and evaluates a reversed range literally (fog that
//     thins with distance); the step keeps f non-increasing in z.
//   - density ≤ 0 or NaN (exp, exp²): f = 1, also at z = ∞. OpenGL rejects a negative density
//     (INVALID_VALUE); here it means no fog rather than exp²'s |density|.
//   - negative distances (behind the eye) and NaN distances count as z = 0, so f(0) applies:
//     1 for exp, exp², and linear with start ≥ 0. This differs from OpenGL's |z_eye| only for
//     points behind the eye, which the near plane clips anyway.
//   - z = ∞: f = 0 for linear and for exp/exp² with density > 0.
//
// Per pixel: call fogFactor per lane at the shaded point. Per vertex (Gouraud): call it at the
// vertices and interpolate f (OpenGL's per-vertex fog), then applyFog per pixel.
//
// Precision: fogFactor<float> uses std::exp; fogFactor<FloatL> uses fogExp below, max relative
// error ≤ 1e-6 over [−87.3, 88] (tests/fog_tonemap_test.cpp, ExpPolynomialAccuracy, measures
// it against double std::exp). Linear fog is the same arithmetic in both (one division).
// Cost per lane: linear ~4 ops and a division; exp/exp² ~20 ops, no division, no table.
//
// GCC 12's std::experimental::exp exists for simd but is the per-element fallback (16 calls of
// scalar expf per FloatL, simd_builtin.h _GLIBCXX_SIMD_MATH_FALLBACK), hence the polynomial.
#pragma once

#include <cmath>
#include <string>
#include <utility>

#include "core/error.h"
#include "scene/fog.h"
#include "shading/fast_math.h"
#include "simd/simd.h"

namespace lucerna::shading {

// ---------------------------------------------------------------------------------------------
// e^x in the lane type. Cephes expf (S. Moshier): x = n·ln2 + r with a two-constant Cody–Waite
// split of ln2 (r ∈ [−ln2/2, ln2/2]), e^r by a degree-7 minimax polynomial, then 2^n from its
// exponent bits. Contract: x is clamped to [kExpMin, kExpMax]; below kExpMin the result is 0
// (never a denormal), e^kExpMax ≈ 1.65e38 is the largest result; e^0 = 1 exactly. Max relative
// error ≤ 1e-6 (measured 8.1e-8 over a 400k-point sweep of [−87.3, 88], see the test). NaN
// input gives an unspecified finite value. Cost: ~15 FP/integer operations.
inline constexpr float kExpMin = -87.3365447f;  // ln(FLT_MIN): e^kExpMin is the smallest normal
inline constexpr float kExpMax = 88.0f;         // keeps n ≤ 127 so 2^n is a normal float

template <class F>
F expPolynomial(F x) {
    using I = simd::Int<F>;
    const auto underflow = x < F(kExpMin);
    x = simd::min(simd::max(x, F(kExpMin)), F(kExpMax));
    // Range reduction: n = round(x / ln2), r = x − n·ln2, ln2 = C1 + C2 (C1 exact in 9 bits).
    const F n = simd::nearbyint(x * F(1.44269504088896341f));
    const F r = (x - n * F(0.693359375f)) - n * F(-2.12194440e-4f);
    // e^r = 1 + r + r²·P(r).
    F p = F(1.9875691500e-4f);
    p = p * r + F(1.3981999507e-3f);
    p = p * r + F(8.3334519073e-3f);
    p = p * r + F(4.1665795894e-2f);
    p = p * r + F(1.6666665459e-1f);
    p = p * r + F(5.0000001201e-1f);
    const F er = p * (r * r) + r + F(1.0f);
    // 2^n from its exponent field; n ∈ [−126, 127] after the clamp.
    const F scale = simd::floatFromBits(I((simd::toInt(n) + I(127)) << 23));
    return simd::select(underflow, F(0.0f), er * scale);
}

// The exp that fogFactor uses: std::exp for float (the readable reference), the polynomial for
// lanes.
inline float fogExp(float x) {
    return std::exp(x);
}
inline simd::FloatL fogExp(const simd::FloatL& x) {
    return expPolynomial(x);
}

// ---------------------------------------------------------------------------------------------
// Scalar reference: the textbook formulas, one branch per case. The test oracle.
inline float fogFactorReference(const Fog& fog, float distance) {
    const float z = distance > 0.0f ? distance : 0.0f;  // behind the eye (or NaN): z = 0
    float f = 1.0f;
    switch (fog.mode) {
        case Fog::Mode::None:
            return 1.0f;
        case Fog::Mode::Linear:
            if (!(fog.start < fog.end)) return z < fog.start ? 1.0f : 0.0f;  // step at start
            f = (fog.end - z) / (fog.end - fog.start);
            break;
        case Fog::Mode::Exponential: {
            if (!(fog.density > 0.0f)) return 1.0f;  // no fog, even at z = ∞
            const float a = -fog.density * z;
            f = a < 0.0f ? std::exp(a) : 1.0f;  // a = NaN only for ∞·0: f = 1
            break;
        }
        case Fog::Mode::Exponential2: {
            if (!(fog.density > 0.0f)) return 1.0f;
            const float dz = fog.density * z;
            const float a = -(dz * dz);
            f = a < 0.0f ? std::exp(a) : 1.0f;
            break;
        }
    }
    return f > 0.0f ? (f < 1.0f ? f : 1.0f) : 0.0f;
}

// ---------------------------------------------------------------------------------------------
// Generic core: fog factor f ∈ [0, 1] per lane for the distance z (from fogDistance). The mode
// is uniform across lanes (one switch per call); everything per lane is masks.
template <class F>
F clampFogFactor(const F& f) {  // to [0, 1]; NaN → 0
    return simd::select(f > F(0.0f), simd::select(f < F(1.0f), f, F(1.0f)), F(0.0f));
}

template <class F>
F fogFactor(const Fog& fog, const F& distance) {
    const F z = simd::select(distance > F(0.0f), distance, F(0.0f));
    switch (fog.mode) {
        case Fog::Mode::None:
            return F(1.0f);
        case Fog::Mode::Linear:
            if (!(fog.start < fog.end)) return simd::select(z < F(fog.start), F(1.0f), F(0.0f));
            return clampFogFactor((F(fog.end) - z) / F(fog.end - fog.start));
        case Fog::Mode::Exponential: {
            if (!(fog.density > 0.0f)) return F(1.0f);
            const F a = F(-fog.density) * z;
            // a = NaN (∞·0) → 0 → f = 1; a < kExpMin → 0 inside fogExp's clamp.
            return clampFogFactor(fogExp(simd::select(a < F(0.0f), a, F(0.0f))));
        }
        case Fog::Mode::Exponential2: {
            if (!(fog.density > 0.0f)) return F(1.0f);
            const F dz = F(fog.density) * z;
            const F a = -(dz * dz);
            return clampFogFactor(fogExp(simd::select(a < F(0.0f), a, F(0.0f))));
        }
    }
    return F(1.0f);
}

// The distance fogFactor expects, from the view-space position (camera looks down −z):
// −viewZ for Plane (negative behind the eye; fogFactor clamps it), |p_view| for Radial.
template <class F>
F fogDistance(const Fog& fog, const F& viewX, const F& viewY, const F& viewZ) {
    if (fog.distance == Fog::Distance::Plane) return -viewZ;
    return simd::sqrt(viewX * viewX + viewY * viewY + viewZ * viewZ);
}

// c = f·cs + (1 − f)·cf, per channel. C is float, FloatL, Color3f (with F = float) or
// Vec3T<FloatL> (with F = FloatL): anything with C·F and C + C. Exact at f = 1 (cs) and f = 0
// (cf) for finite colours.
template <class F, class C>
C applyFog(const F& f, const C& colour, const C& fogColour) {
    return colour * f + fogColour * (F(1.0f) - f);
}

}  // namespace lucerna::shading
