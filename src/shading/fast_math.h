// Fast pow for the specular term and the spot cone: pow(x, h) = exp2(h·log2 x) with polynomial
// log2 and exp2, written once for `float`, the simd types (`simd::FloatL`, and `simd::FloatH`,
// one native register, which the illumination kernel runs on with AVX2) and PerLight<F, N>
// (STYLE principle 5), plus the lane helpers it and the illumination kernel are built from.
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
//     and 2^−126 are denormals unless FTZ is on (the kernels run with it, see below).
//   - Subnormal x are handled exactly (vgetexpps reads them; without AVX-512 they are rescaled
//     first); with DAZ they read as 0 like every other FP operation would see them.
// Cost: about 20 FP operations per call (12 FMA-class), no division, no table.
// The kernels are LUCERNA_FLATTEN ([[gnu::flatten]], src/simd/simd.h): GCC 12's fixed_size simd implementation
// is built of small lambdas that its inliner gives up on in big functions (a call per multiply,
// 10× slower); flatten inlines the whole call tree. Under AddressSanitizer flatten makes
// illumination.cpp take over 20 minutes to compile, so sanitizer builds go without it (same
// results, slower code).
//
// The float ↔ int bit casts use std::bit_cast (scalar) and std::experimental::__proposed::
// simd_bit_cast (lanes), the same `__proposed` namespace src/simd/simd.h uses for mask casts;
// no intrinsics are written here (the estimate instructions are wrapped in src/simd/simd.h).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <experimental/simd>

#include "simd/simd.h"


namespace lucerna::shading {

// Sets flush-to-zero and denormals-are-zero in the calling thread's MXCSR and returns the
// previous MXCSR value (pass it to restoreFloatControl). DESIGN §8: without FTZ/DAZ the lighting
// kernel runs 1.4–2.9× slower because tiny specular products become denormals. Every worker
// thread that runs the kernel calls this once.
unsigned enableFlushToZero();
void restoreFloatControl(unsigned previousMxcsr);

// Lane-generic helpers: the same name for float and every float simd type (FloatL, and the
// native register FloatH the illumination kernel runs on with AVX2), so the kernels read like
// scalar math. The simd versions are templates over the simd ABI. Mask<F> is bool for float and
// F::mask_type for lanes.
namespace lanes {

namespace stdx = std::experimental;
template <class Abi>
using FloatOf = stdx::simd<float, Abi>;
template <class Abi>
using IntOf = simd::Rebind<int32_t, FloatOf<Abi>>;

template <class F>
using Mask = decltype(F() < F());

inline float select(bool m, float a, float b) {
    return m ? a : b;
}
template <class Abi>
inline FloatOf<Abi> select(const typename FloatOf<Abi>::mask_type& m, const FloatOf<Abi>& a,
                           const FloatOf<Abi>& b) {
    FloatOf<Abi> r = b;
    stdx::where(m, r) = a;
    return r;
}
inline float max(float a, float b) {
    return a > b ? a : b;
}
inline float min(float a, float b) {
    return a < b ? a : b;
}
template <class Abi>
inline FloatOf<Abi> max(const FloatOf<Abi>& a, const FloatOf<Abi>& b) {
    return simd::max(a, b);
}
template <class Abi>
inline FloatOf<Abi> min(const FloatOf<Abi>& a, const FloatOf<Abi>& b) {
    return simd::min(a, b);
}
inline float clamp01(float x) {
    return min(max(x, 0.0f), 1.0f);
}
template <class Abi>
inline FloatOf<Abi> clamp01(const FloatOf<Abi>& x) {
    return min(max(x, FloatOf<Abi>(0.0f)), FloatOf<Abi>(1.0f));
}
inline float sqrt(float x) {
    return std::sqrt(x);
}
inline float nearbyint(float x) {
    return std::nearbyint(x);
}
// GCC 12's AVX-512 sqrt reads _mm512_undefined_ps() (a false positive, see simd.h).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
template <class Abi>
inline FloatOf<Abi> sqrt(const FloatOf<Abi>& x) {
    return stdx::sqrt(x);
}
template <class Abi>
inline FloatOf<Abi> nearbyint(const FloatOf<Abi>& x) {  // ties to even, like std::nearbyint
    return stdx::nearbyint(x);
}
#pragma GCC diagnostic pop
inline bool any(bool m) {
    return m;
}
template <class T, class Abi>
inline bool any(const stdx::simd_mask<T, Abi>& m) {
    return stdx::any_of(m);
}

// IEEE-754 bits of a float (lane-wise) and back.
inline int32_t bitsOf(float x) {
    return std::bit_cast<int32_t>(x);
}
template <class Abi>
inline IntOf<Abi> bitsOf(const FloatOf<Abi>& x) {
    return stdx::__proposed::simd_bit_cast<IntOf<Abi>>(x);
}
inline float floatFromBits(int32_t b) {
    return std::bit_cast<float>(b);
}
template <class Abi>
inline auto floatFromBits(const stdx::simd<int32_t, Abi>& b) {
    using F = simd::Rebind<float, stdx::simd<int32_t, Abi>>;
    return stdx::__proposed::simd_bit_cast<F>(b);
}
inline int32_t toInt(float x) {
    return int32_t(x);
}  // truncates
template <class Abi>
inline IntOf<Abi> toInt(const FloatOf<Abi>& x) {  // truncates
    return stdx::static_simd_cast<IntOf<Abi>>(x);
}
inline float toFloat(int32_t i) {
    return float(i);
}
template <class Abi>
inline auto toFloat(const stdx::simd<int32_t, Abi>& i) {
    using F = simd::Rebind<float, stdx::simd<int32_t, Abi>>;
    return stdx::static_simd_cast<F>(i);
}

// 1/x and 1/√x: exact for float; for lanes an estimate (simd.h: 14 bits with AVX-512, 12 bits
// for FloatH with AVX2) refined by one Newton step, 2 and 4 FMA-class operations instead of a
// divide or a square root (each ~5 cycles of a single unit per 16 lanes on Zen 5). Relative
// error about 2 ulp after 14 bits, below 3e-7 after 12 (tests/shading_test.cpp,
// FastMath.NativeLaneEstimates); x > 0 finite.
inline float reciprocal(float x) {
    return 1.0f / x;
}
template <class Abi>
inline FloatOf<Abi> reciprocal(const FloatOf<Abi>& x) {
    return simd::refinedReciprocal(x);
}
inline float rsqrt(float x) {
    return 1.0f / std::sqrt(x);
}
template <class Abi>
inline FloatOf<Abi> rsqrt(const FloatOf<Abi>& x) {
    using F = FloatOf<Abi>;
    const F r = simd::rsqrtEstimate(x);
    return r * (F(1.5f) - (F(0.5f) * x) * (r * r));  // Newton: ε → 1.5ε²
}

// x = 2^e · m with m ∈ [0.75, 1.5), for finite x > 0 (see simd.h): e = exponentNear1(x) =
// exponentOf(x) − exponentOf(m). Scalar versions via <cmath> (logb, scalbn), exact like the
// instructions.
inline float exponentOf(float x) {
    return std::logb(x);
}
template <class Abi>
inline FloatOf<Abi> exponentOf(const FloatOf<Abi>& x) {
    return simd::exponentOf(x);
}
inline float mantissaNear1(float x) {
    // Outside the contract (0, negative, inf, NaN) ilogb has no usable exponent
    // (INT_MIN for 0, whose negation overflows): return 1; callers select their own answer there.
    if (!(x > 0.0f) || !std::isfinite(x)) return 1.0f;
    const float m = std::scalbn(x, -std::ilogb(x));  // [1, 2)
    return m >= 1.5f ? 0.5f * m : m;
}
template <class Abi>
inline FloatOf<Abi> mantissaNear1(const FloatOf<Abi>& x) {
    return simd::mantissaNear1(x);
}
inline float exponentNear1(float x) {
    return std::logb(x) - std::logb(mantissaNear1(x));
}
template <class Abi>
inline FloatOf<Abi> exponentNear1(const FloatOf<Abi>& x) {
    return simd::exponentNear1(x);
}
// x − ⌊x⌋ ∈ [0, 1), exact; x finite.
inline float fractionOf(float x) {
    return x - std::floor(x);
}
template <class Abi>
inline FloatOf<Abi> fractionOf(const FloatOf<Abi>& x) {
    return simd::fractionOf(x);
}
// p · 2^⌊e⌋, rounded once; e finite.
inline float scaleByPow2(float p, float e) {
    return std::scalbn(p, int(std::floor(min(max(e, -300.0f), 300.0f))));
}
template <class Abi>
inline FloatOf<Abi> scaleByPow2(const FloatOf<Abi>& p, const FloatOf<Abi>& e) {
    return simd::scaleByPow2(p, e);
}

template <class F>
using Int = decltype(bitsOf(F()));

}  // namespace lanes

// ---------------------------------------------------------------------------------------------
// PerLight<F, N>: one F for each of N lights (each F holding one pixel per lane). Every
// operation applies to all N and compiles to N adjacent, independent instructions. That is the
// point: the illumination kernel's chain per light is long (~140 cycles from L to the sums, most
// of it pow), and the out-of-order window fills only with work that is independent *and* close
// in program order; N lights side by side give it N chains to overlap (DESIGN §8: four lights
// interleaved). Written once, the math of fastPow and of the kernel serves F and PerLight<F, N>.
template <class F, int N>
struct PerLight {
    F v[N];
    PerLight() = default;
    explicit PerLight(const F& x) {  // the same value for every light (pixel data, constants)
        for (int j = 0; j < N; ++j) v[j] = x;
    }
};

namespace lanes {
template <class F, int N, class Op>
inline auto each(const Op& op, const PerLight<F, N>& a) {
    PerLight<decltype(op(a.v[0])), N> r;
    for (int j = 0; j < N; ++j) r.v[j] = op(a.v[j]);
    return r;
}
template <class F, class G, int N, class Op>
inline auto each(const Op& op, const PerLight<F, N>& a, const PerLight<G, N>& b) {
    PerLight<decltype(op(a.v[0], b.v[0])), N> r;
    for (int j = 0; j < N; ++j) r.v[j] = op(a.v[j], b.v[j]);
    return r;
}

// The lane helpers above, component by component.
template <class M, class F, int N>
inline PerLight<F, N> select(const PerLight<M, N>& m, const PerLight<F, N>& a,
                             const PerLight<F, N>& b) {
    PerLight<F, N> r;
    for (int j = 0; j < N; ++j) r.v[j] = select(m.v[j], a.v[j], b.v[j]);
    return r;
}
template <class F, int N>
inline PerLight<F, N> max(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return max(x, y); }, a, b);
}
template <class F, int N>
inline PerLight<F, N> min(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return min(x, y); }, a, b);
}
template <class F, int N>
inline PerLight<F, N> clamp01(const PerLight<F, N>& a) {
    return each([](const F& x) { return clamp01(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> scaleByPow2(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return each([](const F& x, const F& y) { return scaleByPow2(x, y); }, a, b);
}
template <class F, int N>
inline PerLight<F, N> fractionOf(const PerLight<F, N>& a) {
    return each([](const F& x) { return fractionOf(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> nearbyint(const PerLight<F, N>& a) {
    return each([](const F& x) { return nearbyint(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> exponentOf(const PerLight<F, N>& a) {
    return each([](const F& x) { return exponentOf(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> mantissaNear1(const PerLight<F, N>& a) {
    return each([](const F& x) { return mantissaNear1(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> exponentNear1(const PerLight<F, N>& a) {
    return each([](const F& x) { return exponentNear1(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> reciprocal(const PerLight<F, N>& a) {
    return each([](const F& x) { return reciprocal(x); }, a);
}
template <class F, int N>
inline PerLight<F, N> rsqrt(const PerLight<F, N>& a) {
    return each([](const F& x) { return rsqrt(x); }, a);
}
template <class M, int N>
inline bool any(const PerLight<M, N>& m) {
    bool r = false;
    for (int j = 0; j < N; ++j) r = r || any(m.v[j]);
    return r;
}
}  // namespace lanes

// The operators the kernel and fastPow use, component by component.
template <class F, int N>
inline auto operator+(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x + y; }, a, b);
}
template <class F, int N>
inline auto operator-(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x - y; }, a, b);
}
template <class F, int N>
inline auto operator*(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x * y; }, a, b);
}
template <class F, int N>
inline auto operator<(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x < y; }, a, b);
}
template <class F, int N>
inline auto operator>(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x > y; }, a, b);
}
template <class F, int N>
inline auto operator>=(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x >= y; }, a, b);
}
template <class F, int N>
inline auto operator&&(const PerLight<F, N>& a, const PerLight<F, N>& b) {
    return lanes::each([](const F& x, const F& y) { return x && y; }, a, b);
}

// log2 x for x > 0 finite (x = 0 gives about −150, never −inf). Absolute error ≤ 3e-7 for
// x near 1, relative error ≤ 2e-7 elsewhere. The general-purpose log2 (texture LOD); fastPow
// uses the shorter log2ForPow below.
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

// 2^t for finite t: t = i + f with i = ⌊t⌋, f ∈ [0, 1); 2^f by a degree-4 polynomial with
// constant term 1 (minimax for relative error by Lawson's algorithm, 2.9e-6), 2^i applied by
// scaleByPow2, which reads ⌊t⌋ itself (one instruction each for f and the scaling with
// AVX-512). t is clamped to [−200, 127]: the result is exactly 0 below ~2^−150, at most
// ~3.4e38, never inf or NaN; between 2^−150 and 2^−126 it is a denormal unless FTZ is on (it is
// in the kernels). exp2(0) = 1 exactly.
template <class F>
LUCERNA_FLATTEN inline F fastExp2(F t) {
    t = lanes::min(lanes::max(t, F(-200.0f)), F(127.0f));
    const F f = lanes::fractionOf(t);
    F q = F(1.34266862e-2f);
    q = q * f + F(5.22424698e-2f);
    q = q * f + F(2.41280208e-1f);
    q = q * f + F(6.93044844e-1f);
    return lanes::scaleByPow2(q * f + F(1.0f), t);
}

// log2 x for pow: x = 2^e · m, m ∈ [0.75, 1.5) (one instruction each with AVX-512), then
// log2 m = f·P(f), f = m − 1 ∈ [−¼, ½), P of degree 7 (minimax for relative error by Lawson's
// algorithm: 1.7e-7 on the interval; Cephes' logf needs degree 10 for 1e-7, more than pow needs).
// For finite x > 0; log2 1 = 0 exactly. Relative error about 3e-7 with rounding.
template <class F>
LUCERNA_FLATTEN inline F log2ForPow(F x) {
    const F m = lanes::mantissaNear1(x);
    const F e = lanes::exponentNear1(x);  // exponentOf(x) − exponentOf(m)
    const F f = m - F(1.0f);
    F p = F(-9.58811295e-2f);
    p = p * f + F(2.03878627e-1f);
    p = p * f + F(-2.50628081e-1f);
    p = p * f + F(2.90097709e-1f);
    p = p * f + F(-3.60338940e-1f);
    p = p * f + F(4.80846858e-1f);
    p = p * f + F(-7.21350626e-1f);
    p = p * f + F(1.44269525f);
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
    const F lg = lanes::select(x > F(0.0f), log2ForPow(x), F(-1e30f));
    return fastExp2(h * lg);
}

}  // namespace lucerna::shading
