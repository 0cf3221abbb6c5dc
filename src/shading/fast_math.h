// Fast pow for the specular term and the spot cone: pow(x, h) = exp2(h·log2 x) with polynomial
// log2 and exp2, written once for `float`, the simd types (`simd::FloatL`, and `simd::FloatH`,
// one native register, which the illumination kernel runs on with AVX2) and PerLight<F, N>
// (STYLE principle 5), in the lane vocabulary of src/simd/simd.h (select, max, the exponent
// tools) that the illumination kernel is written in too.
//
// Source: the classic exponent/mantissa split of Cephes' logf and exp2f (S. Moshier), with
// shorter polynomials fitted for what pow needs (minimax for relative error by Lawson's
// algorithm, coefficients rounded to float): log2 m = f·P7(f) on m = 1 + f ∈ [0.75, 1.5)
// (1.7e-7) and 2^f = 1 + f·Q3(f) on [0, 1) (2.9e-6). With AVX-512 the split, the fraction and
// the final scaling are single instructions (vgetexpps, vgetmantps, vreduceps, vscalefps;
// src/simd/simd.h), AVX2 and portable builds do the same through the float's bit fields
// (about 15 more integer and blend operations per pow). DESIGN §8:
// `powf` per pixel-light is ~15× slower than this (about 29% of lit pairs underflow and take
// glibc's slow path).
//
// Contract of fastPow(x, h):
//   - x ≥ 0 finite (negative x is treated as 0), h ≥ 0 finite.
//   - Relative error below 1e-4 for h ≤ 256, x ∈ [1e-6, 1]: measured max 2.9e-5 over every
//     float x in [1e-6, 1] for h ∈ {0.5, 1, 2, 7.3, 32, 100, 128, 200, 256} (and 2.7e-5 by
//     tests/shading_test.cpp, FastPow.RelativeErrorBelow1e4, 200k log-spaced x per exponent),
//     against double pow, counted where the true value is a normal float. The budget: an error
//     δ of log2 x becomes ln2·|h·log2 x|·δ, and only |h·log2 x| ≤ 126 has a normal result.
//   - Exact special cases: x⁰ = 1 for every x (including 0⁰ = 1), 0^h = 0 for h > 0, 1^h = 1.
//   - Never NaN or inf for finite inputs: h·log2 x is clamped to [−200, 127], so results below
//     ~2^−150 are exactly 0 and results above ~3.4e38 saturate there. Results between 2^−150
//     and 2^−126 are denormals unless FTZ is on (the kernels run under simd::FlushDenormals,
//     src/simd/float_mode.h).
//   - Subnormal x are handled exactly (vgetexpps reads them; without AVX-512 they are rescaled
//     first); with DAZ they read as 0 like every other FP operation would see them.
// Cost: about 20 FP operations per call (12 FMA-class), no division, no table.
// The kernels are LUCERNA_FLATTEN ([[gnu::flatten]], src/simd/simd.h): GCC 12's fixed_size simd
// implementation is built of small lambdas that its inliner gives up on in big functions (a call
// per multiply, 10× slower); flatten inlines the whole call tree. Under AddressSanitizer flatten
// makes illumination.cpp take over 20 minutes to compile, so sanitizer builds go without it (same
// results, slower code).
#pragma once

#include "simd/per_light.h"
#include "simd/simd.h"

namespace lucerna::shading {

using simd::PerLight;

// c[0]·x^(N−1) + … + c[N−1] by Horner's rule: one multiply-add per coefficient.
template <class F, size_t N>
LUCERNA_FLATTEN inline F horner(F x, const float (&c)[N]) {
    F p = F(c[0]);
    for (size_t i = 1; i < N; ++i) p = p * x + F(c[i]);
    return p;
}

// log2 x for x > 0 finite (x = 0 gives about −150, never −inf). Absolute error ≤ 3e-7 for
// x near 1, relative error ≤ 2e-7 elsewhere. The general-purpose log2 (texture LOD); fastPow
// uses the shorter log2ForPow below.
template <class F>
LUCERNA_FLATTEN inline F fastLog2(F x) {
    using I = simd::Int<F>;
    // Subnormals: scale by 2^23 so the exponent field is meaningful.
    const auto tiny = x < F(1.17549435e-38f);
    const F scaled = simd::select(tiny, x * F(8388608.0f), x);
    const I bits = simd::bitsOf(scaled);
    // x = 2^e · m with m ∈ [1, 2), then folded to m ∈ [√½, √2) so log(m) is small.
    F e = simd::toFloat(I((bits >> 23) & I(0xff)) - I(127));
    F m = simd::floatFromBits(I((bits & I(0x007fffff)) | I(0x3f800000)));
    e = simd::select(tiny, e - F(23.0f), e);
    const auto big = m > F(1.41421356f);
    m = simd::select(big, m * F(0.5f), m);
    e = simd::select(big, e + F(1.0f), e);
    // ln(1 + f) = f − f²/2 + f³·P(f), Cephes logf.
    const F f = m - F(1.0f);
    const F z = f * f;
    const F p = horner(f, {7.0376836292e-2f, -1.1514610310e-1f, 1.1676998740e-1f, -1.2420140846e-1f,
                           1.4249322787e-1f, -1.6668057665e-1f, 2.0000714765e-1f, -2.4999993993e-1f,
                           3.3333331174e-1f});
    const F lnm = f + (p * f * z - F(0.5f) * z);
    return e + lnm * F(1.44269504089f);
}

// 2^t for finite t: t = i + f with i = ⌊t⌋, f ∈ [0, 1); 2^f by a degree-4 polynomial with
// constant term 1 (minimax for relative error by Lawson's algorithm, 2.9e-6), 2^i applied by
// scaleByPow2, which reads ⌊t⌋ itself (one instruction each for f and the scaling with
// AVX-512). t is clamped to [−200, 127]: the result is exactly 0 below ~2^−150, at most
// ~3.4e38, never inf or NaN; between 2^−150 and 2^−126 it is a denormal unless FTZ is on (it is
// in the kernels). exp2(0) = 1 exactly.
template <class F>
LUCERNA_FLATTEN inline F fastExp2(F t) {
    t = simd::min(simd::max(t, F(-200.0f)), F(127.0f));
    const F f = simd::fractionOf(t);
    const F q = horner(f, {1.34266862e-2f, 5.22424698e-2f, 2.41280208e-1f, 6.93044844e-1f, 1.0f});
    return simd::scaleByPow2(q, t);
}

// log2 x for pow: x = 2^e · m, m ∈ [0.75, 1.5) (one instruction each with AVX-512), then
// log2 m = f·P(f), f = m − 1 ∈ [−¼, ½), P of degree 7 (minimax for relative error by Lawson's
// algorithm: 1.7e-7 on the interval; Cephes' logf needs degree 10 for 1e-7, more than pow needs).
// For finite x > 0; log2 1 = 0 exactly. Relative error about 3e-7 with rounding.
template <class F>
LUCERNA_FLATTEN inline F log2ForPow(F x) {
    const F m = simd::mantissaNear1(x);
    const F e = simd::exponentNear1(x);  // exponentOf(x) − exponentOf(m)
    const F f = m - F(1.0f);
    const F p = horner(f, {-9.58811295e-2f, 2.03878627e-1f, -2.50628081e-1f, 2.90097709e-1f,
                           -3.60338940e-1f, 4.80846858e-1f, -7.21350626e-1f, 1.44269525f});
    return f * p + e;
}

// pow(x, h) for x ≥ 0, h ≥ 0; see the contract at the top of the file.
// Error budget: the result is 2^(h·log2 x), so a relative error δ of log2 x becomes
// ln2·|h·log2 x|·δ; only |h·log2 x| ≤ 126 matters (below that the true result is not a normal
// float), so δ ≈ 3e-7 costs at most 2.6e-5, exp2 adds 2.9e-6 and the float rounding of h·log2 x
// ~2.6e-6: < 4e-5 in all (2.9e-5 measured), under the 1e-4 the contract promises.
template <class F>
LUCERNA_FLATTEN inline F fastPow(F x, F h) {
    // x ≤ 0 reads as log2 = −1e30 (log2ForPow is only defined for x > 0): h > 0 then clamps to
    // 2^−200 → exactly 0, and h = 0 gives exp2(0) = 1 exactly (0⁰ = 1 like std::pow).
    const F lg = simd::select(x > F(0.0f), log2ForPow(x), F(-1e30f));
    return fastExp2(h * lg);
}

}  // namespace lucerna::shading
