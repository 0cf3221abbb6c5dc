// The one place that chooses the SIMD width and wraps the lane types (DESIGN §2). Kernels are
// written against FloatL / IntL / MaskL and read like scalar math; masks are explicit
// (`active &= d < depth`). The width is 16 lanes: one 4×4 pixel block, i.e. four 2×2 quads.
// With AVX-512 that is one register; with AVX2 two; the portable build lets GCC split it.
#pragma once

#include <cstdint>
#include <experimental/simd>

#if defined(__AVX512F__)
#include <immintrin.h>  // only for the estimate wrappers below
#endif

namespace lucerna::simd {

namespace stdx = std::experimental;

inline constexpr int kLanes = 16;
using FloatL = stdx::fixed_size_simd<float, kLanes>;
using IntL = stdx::fixed_size_simd<int32_t, kLanes>;
using UIntL = stdx::fixed_size_simd<uint32_t, kLanes>;
using MaskL = FloatL::mask_type;  // the mask of float lanes; IntL compares convert with toMask
using IntMaskL = IntL::mask_type;

inline MaskL toMask(const IntMaskL& m) { return stdx::__proposed::static_simd_cast<MaskL>(m); }
inline IntMaskL toIntMask(const MaskL& m) {
    return stdx::__proposed::static_simd_cast<IntMaskL>(m);
}
inline FloatL toFloat(const IntL& v) { return stdx::static_simd_cast<FloatL>(v); }
inline IntL toInt(const FloatL& v) { return stdx::static_simd_cast<IntL>(v); }  // truncates

inline bool any(const MaskL& m) { return stdx::any_of(m); }
inline bool none(const MaskL& m) { return stdx::none_of(m); }
inline bool all(const MaskL& m) { return stdx::all_of(m); }
inline int popcount(const MaskL& m) { return stdx::popcount(m); }

// Lane i set in the result where bit i of `bits` is set.
inline MaskL maskFromBits(uint32_t bits) {
    const UIntL lane([](auto i) { return uint32_t(1) << int(i); });
    return toMask(stdx::__proposed::static_simd_cast<IntMaskL>((UIntL(bits) & lane) != 0u));
}
inline uint32_t bitsFromMask(const MaskL& m) {
    const UIntL lane([](auto i) { return uint32_t(1) << int(i); });
    UIntL v = 0u;
    stdx::where(stdx::__proposed::static_simd_cast<UIntL::mask_type>(m), v) = lane;
    return stdx::reduce(v, std::bit_or<>());
}

inline FloatL select(const MaskL& m, const FloatL& a, const FloatL& b) {
    FloatL r = b;
    stdx::where(m, r) = a;
    return r;
}
inline IntL select(const IntMaskL& m, const IntL& a, const IntL& b) {
    IntL r = b;
    stdx::where(m, r) = a;
    return r;
}

inline FloatL load(const float* p) { return FloatL(p, stdx::vector_aligned); }
inline void store(const FloatL& v, float* p) { v.copy_to(p, stdx::vector_aligned); }
// Any alignment (one vmovups; as fast as the aligned load on data that happens to be aligned).
inline FloatL loadUnaligned(const float* p) { return FloatL(p, stdx::element_aligned); }
inline void storeUnaligned(const FloatL& v, float* p) { v.copy_to(p, stdx::element_aligned); }
inline IntL loadInt(const int32_t* p) { return IntL(p, stdx::vector_aligned); }
// Hint: bring the cache line at p towards L1 (no fault on any address).
inline void prefetch(const void* p) { __builtin_prefetch(p); }
inline void storeInt(const IntL& v, int32_t* p) { v.copy_to(p, stdx::vector_aligned); }

using stdx::max;
using stdx::min;

// GCC 12's AVX-512 sqrt intrinsic reads _mm512_undefined_ps() and trips -Wuninitialized
// (a false positive in the compiler's own header); silence it here, once.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
inline FloatL sqrt(const FloatL& x) { return stdx::sqrt(x); }
// Round to nearest, ties to even (the current rounding mode, like std::lrint).
inline FloatL nearbyint(const FloatL& x) { return stdx::nearbyint(x); }
#pragma GCC diagnostic pop

// ---------------------------------------------------------------------------------------------
// Estimates and exponent tools for hot kernels (the illumination kernel's pow, 1/x, 1/√x).
// With AVX-512 each is one instruction; other builds compute the same quantity with portable
// lane code (exactly, or through the float's bit fields), so kernels can be written once.
// std::experimental has no names for these; fixed_size_simd<float, 16> is one native register
// under AVX-512, so to_native / to_fixed_size are free conversions to and from __m512.
#if defined(__AVX512F__)
namespace detail {
inline __m512 raw(const FloatL& x) { return static_cast<__m512>(stdx::to_native(x)); }
inline FloatL wrap(__m512 v) { return stdx::to_fixed_size(stdx::native_simd<float>(v)); }
}  // namespace detail
#endif

// The AVX-512 intrinsics read _mm512_undefined_ps() (the same false positive as sqrt above).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// 1/x with relative error ≤ 2^−14 (AVX-512 vrcp14ps, ~4× the throughput of a divide); other
// builds return 1/x. One Newton step r' = r + r·(1 − x·r) brings it to about 1 ulp.
inline FloatL reciprocalEstimate(const FloatL& x) {
#if defined(__AVX512F__)
    return detail::wrap(_mm512_rcp14_ps(detail::raw(x)));
#else
    return FloatL(1.0f) / x;
#endif
}

// 1/√x with relative error ≤ 2^−14 (AVX-512 vrsqrt14ps); other builds return 1/√x.
// One Newton step r' = r·(1.5 − ½x·r²) brings it to about 1 ulp.
inline FloatL rsqrtEstimate(const FloatL& x) {
#if defined(__AVX512F__)
    return detail::wrap(_mm512_rsqrt14_ps(detail::raw(x)));
#else
    return FloatL(1.0f) / stdx::sqrt(x);
#endif
}

// For finite x > 0 (subnormals included): x = 2^e · m with m ∈ [0.75, 1.5). exponentOf returns
// ⌊log2 x⌋ (as a float, vgetexpps), mantissaNear1 returns m (vgetmantps, interval [0.75, 1.5)),
// so log2 x = exponentOf(x) − exponentOf(m) + log2 m exactly. Undefined for x ≤ 0, inf, NaN.
inline FloatL exponentOf(const FloatL& x) {
#if defined(__AVX512F__)
    return detail::wrap(_mm512_getexp_ps(detail::raw(x)));
#else
    // Subnormals: scale by 2^23 so the exponent field is meaningful.
    const MaskL tiny = x < FloatL(1.17549435e-38f);
    const FloatL scaled = select(tiny, x * FloatL(8388608.0f), x);
    const IntL bits = stdx::__proposed::simd_bit_cast<IntL>(scaled);
    const FloatL e = toFloat(((bits >> 23) & IntL(0xff)) - IntL(127));
    return select(tiny, e - FloatL(23.0f), e);
#endif
}
inline FloatL mantissaNear1(const FloatL& x) {
#if defined(__AVX512F__)
    return detail::wrap(
        _mm512_getmant_ps(detail::raw(x), _MM_MANT_NORM_p75_1p5, _MM_MANT_SIGN_zero));
#else
    const MaskL tiny = x < FloatL(1.17549435e-38f);
    const FloatL scaled = select(tiny, x * FloatL(8388608.0f), x);
    const IntL bits = stdx::__proposed::simd_bit_cast<IntL>(scaled);
    const FloatL m = stdx::__proposed::simd_bit_cast<FloatL>((bits & IntL(0x007fffff)) |
                                                             IntL(0x3f800000));  // [1, 2)
    return select(m >= FloatL(1.5f), m * FloatL(0.5f), m);
#endif
}

// x − ⌊x⌋ ∈ [0, 1) for finite x, exactly (AVX-512DQ vreduceps; other builds subtract floor).
inline FloatL fractionOf(const FloatL& x) {
#if defined(__AVX512DQ__)
    return detail::wrap(
        _mm512_reduce_ps(detail::raw(x), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
#else
    return x - stdx::floor(x);
#endif
}

// p · 2^⌊e⌋ for finite p and e, rounded once (vscalefps): underflows gradually to 0 and
// overflows to inf like an exact multiply would. Other builds split e ∈ [−252, 254] (clamped)
// into two factors that are normal floats.
inline FloatL scaleByPow2(const FloatL& p, const FloatL& e) {
#if defined(__AVX512F__)
    return detail::wrap(_mm512_scalef_ps(detail::raw(p), detail::raw(e)));
#else
    const FloatL fe = stdx::floor(min(max(e, FloatL(-252.0f)), FloatL(254.0f)));
    const FloatL e1 = stdx::floor(fe * FloatL(0.5f)), e2 = fe - e1;  // both in [−126, 127]
    const auto pow2 = [](const FloatL& k) {
        return stdx::__proposed::simd_bit_cast<FloatL>((toInt(k) + IntL(127)) << 23);
    };
    return p * pow2(e1) * pow2(e2);
#endif
}
#pragma GCC diagnostic pop

// Name of the instruction set this binary was built for (`lucerna info`).
constexpr const char* targetName() {
#if defined(__AVX512F__)
    return "AVX-512";
#elif defined(__AVX2__)
    return "AVX2";
#elif defined(__SSE4_2__)
    return "SSE4.2";
#else
    return "scalar";
#endif
}
// Native register width in float lanes of this build.
constexpr int nativeLanes() { return int(stdx::native_simd<float>::size()); }

}  // namespace lucerna::simd
