// Fast pow for the specular term and the spot cone: pow(x, h) = exp2(h·log2 x) with polynomial
// log2 and exp2, written once for `float` and for `simd::FloatL` (STYLE principle 5).
//
// Source: the polynomials are Cephes' logf (S. Moshier, minimax on m ∈ [√½, √2), relative error
// ~1e-7) and exp2f (minimax on [−½, ½], ~1.7e-7). DESIGN §8: `powf` per pixel-light is ~15×
// slower than this (about 29% of lit pairs underflow and take glibc's slow path).
//
// Contract of fastPow(x, h):
//   - x ≥ 0 finite (negative x is treated as 0), h ≥ 0 finite.
//   - Relative error below 1e-4 for h ≤ 256, x ∈ [1e-6, 1]: measured max 7.7e-6 by
//     tests/shading_test.cpp (PowError) over 200k log-spaced x per exponent, against double pow,
//     counted where the true value is a normal float (smaller results may come out as 0).
//   - Exact special cases: x⁰ = 1 for every x (including 0⁰ = 1), 0^h = 0 for h > 0, 1^h = 1.
//   - Never NaN or inf for finite inputs: the exponent is clamped to [−127, 127], so results
//     below 2^−127 are 0 (never denormal) and results above ~2.4e38 saturate there.
//   - Subnormal x are rescaled before the exponent is read (exact without DAZ; with DAZ they
//     read as 0 like every other FP operation would see them).
// Cost: about 30 FP/integer operations per call, no division, no table.
// The kernels are LUCERNA_FLATTEN ([[gnu::flatten]]): GCC 12's fixed_size simd implementation
// is built of small lambdas that its inliner gives up on in big functions (a call per multiply,
// 10× slower); flatten inlines the whole call tree. Under AddressSanitizer flatten makes
// illumination.cpp take over 20 minutes to compile, so sanitizer builds go without it (same
// results, slower code).
//
// The float ↔ int bit casts use std::bit_cast (scalar) and std::experimental::__proposed::
// simd_bit_cast (lanes), the same `__proposed` namespace src/simd/simd.h uses for mask casts;
// no intrinsics are written here.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <experimental/simd>

#include "simd/simd.h"

#if defined(__SANITIZE_ADDRESS__)
#define LUCERNA_FLATTEN
#else
#define LUCERNA_FLATTEN [[gnu::flatten]]
#endif

namespace lucerna::shading {

// Sets flush-to-zero and denormals-are-zero in the calling thread's MXCSR and returns the
// previous MXCSR value (pass it to restoreFloatControl). DESIGN §8: without FTZ/DAZ the lighting
// kernel runs 1.4–2.9× slower because tiny specular products become denormals. Every worker
// thread that runs the kernel calls this once.
unsigned enableFlushToZero();
void restoreFloatControl(unsigned previousMxcsr);

// Lane-generic helpers: the same name for float and FloatL, so the kernels read like scalar
// math. Mask<F> is bool for float and simd::MaskL for lanes.
namespace lanes {

template <class F>
using Mask = decltype(F() < F());

inline float select(bool m, float a, float b) {
    return m ? a : b;
}
inline simd::FloatL select(const simd::MaskL& m, const simd::FloatL& a, const simd::FloatL& b) {
    return simd::select(m, a, b);
}
inline float max(float a, float b) {
    return a > b ? a : b;
}
inline float min(float a, float b) {
    return a < b ? a : b;
}
inline simd::FloatL max(const simd::FloatL& a, const simd::FloatL& b) {
    return simd::max(a, b);
}
inline simd::FloatL min(const simd::FloatL& a, const simd::FloatL& b) {
    return simd::min(a, b);
}
inline float clamp01(float x) {
    return min(max(x, 0.0f), 1.0f);
}
inline simd::FloatL clamp01(const simd::FloatL& x) {
    return min(max(x, simd::FloatL(0.0f)), simd::FloatL(1.0f));
}
inline float sqrt(float x) {
    return std::sqrt(x);
}
inline simd::FloatL sqrt(const simd::FloatL& x) {
    return simd::sqrt(x);
}
inline float nearbyint(float x) {
    return std::nearbyint(x);
}
inline simd::FloatL nearbyint(const simd::FloatL& x) {
    return simd::nearbyint(x);
}
inline bool any(bool m) {
    return m;
}
inline bool any(const simd::MaskL& m) {
    return simd::any(m);
}

// IEEE-754 bits of a float (lane-wise) and back.
inline int32_t bitsOf(float x) {
    return std::bit_cast<int32_t>(x);
}
inline simd::IntL bitsOf(const simd::FloatL& x) {
    return std::experimental::__proposed::simd_bit_cast<simd::IntL>(x);
}
inline float floatFromBits(int32_t b) {
    return std::bit_cast<float>(b);
}
inline simd::FloatL floatFromBits(const simd::IntL& b) {
    return std::experimental::__proposed::simd_bit_cast<simd::FloatL>(b);
}
inline int32_t toInt(float x) {
    return int32_t(x);
}  // truncates
inline simd::IntL toInt(const simd::FloatL& x) {
    return simd::toInt(x);
}
inline float toFloat(int32_t i) {
    return float(i);
}
inline simd::FloatL toFloat(const simd::IntL& i) {
    return simd::toFloat(i);
}

template <class F>
using Int = decltype(bitsOf(F()));

}  // namespace lanes

// log2 x for x > 0 finite (x = 0 gives about −150, never −inf). Absolute error ≤ 3e-7 for
// x near 1, relative error ≤ 2e-7 elsewhere.
template <class F>
LUCERNA_FLATTEN inline F fastLog2(F x) {
    using I = lanes::Int<F>;
    // Subnormals: scale by 2^23 so the exponent field is meaningful.
    const auto tiny = x < F(1.17549435e-38f);
    const F scaled = lanes::select(tiny, x * F(8388608.0f), x);
    const I bits = lanes::bitsOf(scaled);
    // x = 2^e · m with m ∈ [1, 2), then folded to m ∈ [√½, √2) so log(m) is small.
    F e = lanes::toFloat(I((bits >> 23) & I(0xff)) - I(127));
    F m = lanes::floatFromBits(I((bits & I(0x007fffff)) | I(0x3f800000)));
    e = lanes::select(tiny, e - F(23.0f), e);
    const auto big = m > F(1.41421356f);
    m = lanes::select(big, m * F(0.5f), m);
    e = lanes::select(big, e + F(1.0f), e);
    // ln(1 + f) = f − f²/2 + f³·P(f), Cephes logf.
    const F f = m - F(1.0f);
    const F z = f * f;
    F p = F(7.0376836292e-2f);
    p = p * f + F(-1.1514610310e-1f);
    p = p * f + F(1.1676998740e-1f);
    p = p * f + F(-1.2420140846e-1f);
    p = p * f + F(1.4249322787e-1f);
    p = p * f + F(-1.6668057665e-1f);
    p = p * f + F(2.0000714765e-1f);
    p = p * f + F(-2.4999993993e-1f);
    p = p * f + F(3.3333331174e-1f);
    const F lnm = f + (p * f * z - F(0.5f) * z);
    return e + lnm * F(1.44269504089f);
}

// 2^t for finite t; t is clamped to [−127, 127], so the result is 0 below 2^−127 (never a
// denormal) and at most ~2.4e38. Relative error ≤ 2e-7; exp2(0) = 1 exactly.
template <class F>
LUCERNA_FLATTEN inline F fastExp2(F t) {
    using I = lanes::Int<F>;
    t = lanes::min(lanes::max(t, F(-127.0f)), F(127.0f));
    const F i = lanes::nearbyint(t);
    const F f = t - i;  // [−½, ½]
    F p = F(1.535336188319500e-4f);
    p = p * f + F(1.339887440266574e-3f);
    p = p * f + F(9.618437357674640e-3f);
    p = p * f + F(5.550332471162809e-2f);
    p = p * f + F(2.402264791363012e-1f);
    p = p * f + F(6.931472028550421e-1f);
    p = p * f + F(1.0f);
    // 2^i built from its exponent field; i = −127 gives the bit pattern of +0.
    const F scale = lanes::floatFromBits(I((lanes::toInt(i) + I(127)) << 23));
    return p * scale;
}

// pow(x, h) for x ≥ 0, h ≥ 0; see the contract at the top of the file.
template <class F>
LUCERNA_FLATTEN inline F fastPow(F x, F h) {
    // fastLog2 is finite for every x ≥ 0, so h = 0 gives exp2(0) = 1 exactly (also for x = 0).
    // x ≤ 0 reads as log2 = −1e30: h > 0 then clamps to 2^−127 → exactly 0, h = 0 still gives 1.
    const F lg = lanes::select(x > F(0.0f), fastLog2(x), F(-1e30f));
    return fastExp2(h * lg);
}

}  // namespace lucerna::shading
