// The one place that chooses the SIMD width and wraps the lane types (DESIGN §2). Kernels are
// written against FloatL / IntL / MaskL and read like scalar math; masks are explicit
// (`active &= d < depth`). The width is 16 lanes: one 4×4 pixel block, i.e. four 2×2 quads.
// With AVX-512 that is one register; with AVX2 two; the portable build lets GCC split it.
//
// FloatH is one native register (native_simd<float>: 8 lanes with AVX2, 16 with AVX-512, 4 with
// SSE). Where FloatL is not one register (AVX2), GCC 12's fixed_size<16> is two __m256 whose
// masks are kept as *bitsets*: every compare becomes vmovmskps and every select turns the bits
// back into a vector mask, and long kernels spill. The hottest kernel (the illumination model)
// therefore runs on kParts native parts of the pack (kSplitKernels); part() and setPart() are
// the free conversions, and the estimate and exponent tools below exist for FloatH too.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <experimental/simd>
#include <type_traits>

#include <immintrin.h>  // only for FloatH's max/min and the estimate wrappers below

// [[gnu::flatten]] for the SIMD hot paths (GCC 12's fixed_size simd is built of small lambdas
// its inliner gives up on in big functions; see src/shading/fast_math.h). Sanitizer builds go
// without it: flattened, illumination.cpp takes over 20 minutes to compile under ASan.
#if defined(__SANITIZE_ADDRESS__)
#define LUCERNA_FLATTEN
#else
#define LUCERNA_FLATTEN [[gnu::flatten]]
#endif

namespace lucerna::simd {

namespace stdx = std::experimental;

inline constexpr int kLanes = 16;
using FloatL = stdx::fixed_size_simd<float, kLanes>;
using IntL = stdx::fixed_size_simd<int32_t, kLanes>;
using UIntL = stdx::fixed_size_simd<uint32_t, kLanes>;
using MaskL = FloatL::mask_type;  // the mask of float lanes; IntL compares convert with toMask
using IntMaskL = IntL::mask_type;

// The simd type of T with the lanes of simd type V: fixed_size stays fixed_size (rebind_simd_t
// alone turns fixed_size<16> into the native ABI under AVX-512, a different type than IntL).
template <class T, class V>
struct RebindLanes {
    using type = stdx::rebind_simd_t<T, V>;
};
template <class T, class U, int N>
struct RebindLanes<T, stdx::simd<U, stdx::simd_abi::fixed_size<N>>> {
    using type = stdx::fixed_size_simd<T, N>;
};
template <class T, class V>
using Rebind = typename RebindLanes<T, V>::type;

// One native register of floats, its int and mask types (see the top of the file).
using FloatH = stdx::native_simd<float>;
using IntH = Rebind<int32_t, FloatH>;
using MaskH = FloatH::mask_type;
inline constexpr int kParts = kLanes / int(FloatH::size());  // FloatH per FloatL
// Whether the illumination kernel runs on FloatH parts (AVX2 without AVX-512: about 3× faster
// than on fixed_size<16>, 0.41e9 against 0.13e9 evaluations/s per Zen 3 core,
// bench/shading_bench.cpp). AVX-512 runs FloatL, which is one register there.
#if defined(__AVX2__) && !defined(__AVX512F__)
inline constexpr bool kSplitKernels = true;
#else
inline constexpr bool kSplitKernels = false;
#endif

// FloatL ↔ kParts FloatH: lanes [8i, 8i + 8) of the pack are part i (AVX2). GCC 12 stores a
// fixed_size_simd<float, 16> as its native registers in lane order (a tuple of them), so a part
// is one load from the pack's own bytes and setPart one store (tests/shading_test.cpp checks
// the lane order); another layout would go through a copy in lane order.
inline constexpr bool kPartsInPlace = sizeof(FloatL) == kParts * sizeof(FloatH);
inline FloatH part(const FloatL& x, int i) {
    if constexpr (kPartsInPlace) {
        FloatH r;
        std::memcpy(static_cast<void*>(&r), reinterpret_cast<const char*>(&x) + i * sizeof(FloatH),
                    sizeof(FloatH));
        return r;
    } else {
        alignas(64) float t[kLanes];
        x.copy_to(t, stdx::vector_aligned);
        return FloatH(t + i * int(FloatH::size()), stdx::vector_aligned);
    }
}
inline void setPart(FloatL& x, int i, const FloatH& v) {
    if constexpr (kPartsInPlace) {
        std::memcpy(reinterpret_cast<char*>(&x) + i * sizeof(FloatH), static_cast<const void*>(&v),
                    sizeof(FloatH));
    } else {
        alignas(64) float t[kLanes];
        x.copy_to(t, stdx::vector_aligned);
        v.copy_to(t + i * int(FloatH::size()), stdx::vector_aligned);
        x = FloatL(t, stdx::vector_aligned);
    }
}
// The active lanes of each part (a bitset under AVX2 becomes kParts vector masks).
inline std::array<MaskH, kParts> parts(const FloatL::mask_type& m) {
    bool t[kLanes];
    m.copy_to(t, stdx::element_aligned);
    std::array<MaskH, kParts> r;
    for (int i = 0; i < kParts; ++i)
        r[size_t(i)] = MaskH(t + i * int(MaskH::size()), stdx::element_aligned);
    return r;
}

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

// Bit i set where p[i] == v, for the kLanes values at p (64-byte aligned): one compare per
// register (the raster's packed shading groups a block's lanes by triangle with it).
inline uint32_t equalBits(const int32_t* p, int32_t v) {
#if defined(__AVX512F__)
    return _mm512_cmpeq_epi32_mask(_mm512_load_si512(p), _mm512_set1_epi32(v));
#elif defined(__AVX2__)
    const __m256i x = _mm256_set1_epi32(v);
    const auto half = [&](int k) {
        const __m256i e = _mm256_cmpeq_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(p) + k), x);
        return uint32_t(_mm256_movemask_ps(_mm256_castsi256_ps(e)));
    };
    return half(0) | half(1) << 8;
#else
    uint32_t bits = 0;
    for (int i = 0; i < kLanes; ++i) bits |= uint32_t(p[i] == v) << i;
    return bits;
#endif
}

// p[0, n) = v with non-temporal stores where the target has them (p 32-byte aligned, n a
// multiple of 8): for large buffers that are overwritten before they are read again, so the
// fill neither reads the lines first nor evicts what the caches hold. Ends with a store fence.
inline void streamFill(float* p, size_t n, float v) {
#if defined(__AVX__)
    const __m256 x = _mm256_set1_ps(v);
    for (size_t i = 0; i < n; i += 8) _mm256_stream_ps(p + i, x);
    _mm_sfence();
#else
    std::fill_n(p, n, v);
#endif
}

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

[[gnu::always_inline]] inline FloatL select(const MaskL& m, const FloatL& a, const FloatL& b) {
    FloatL r = b;
    stdx::where(m, r) = a;
    return r;
}
[[gnu::always_inline]] inline IntL select(const IntMaskL& m, const IntL& a, const IntL& b) {
    IntL r = b;
    stdx::where(m, r) = a;
    return r;
}

inline FloatH select(const MaskH& m, const FloatH& a, const FloatH& b) {
    FloatH r = b;
    stdx::where(m, r) = a;
    return r;
}
inline bool any(const MaskH& m) { return stdx::any_of(m); }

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
// max/min of one native register: vmaxps/vminps (a > b ? a : b, like stdx::max, also for NaN).
// GCC 12's stdx::max for native_simd carries [[gnu::optimize("finite-math-only")]], which
// blocks inlining into the [[gnu::flatten]] kernels: each max would be a call.
inline FloatH max(const FloatH& a, const FloatH& b) {
#if defined(__AVX512F__)
    return FloatH(_mm512_max_ps(static_cast<__m512>(a), static_cast<__m512>(b)));
#elif defined(__AVX__)
    return FloatH(_mm256_max_ps(static_cast<__m256>(a), static_cast<__m256>(b)));
#else
    return FloatH(_mm_max_ps(static_cast<__m128>(a), static_cast<__m128>(b)));
#endif
}
inline FloatH min(const FloatH& a, const FloatH& b) {
#if defined(__AVX512F__)
    return FloatH(_mm512_min_ps(static_cast<__m512>(a), static_cast<__m512>(b)));
#elif defined(__AVX__)
    return FloatH(_mm256_min_ps(static_cast<__m256>(a), static_cast<__m256>(b)));
#else
    return FloatH(_mm_min_ps(static_cast<__m128>(a), static_cast<__m128>(b)));
#endif
}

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
// Estimates and exponent tools for hot kernels (the illumination kernel's pow, 1/x, 1/√x), for
// FloatL and FloatH alike (LaneFloat). With AVX-512 each is one instruction. AVX2 has 12-bit
// estimates of 1/x and 1/√x for one register (vrcpps, vrsqrtps: FloatH only) and computes the
// exponent tools through the float's bit fields (a handful of integer operations), as do
// portable builds, whose "estimates" are exact. std::experimental has no names for these;
// fixed_size_simd<float, 16> is one native register under AVX-512, so to_native /
// to_fixed_size are free conversions to and from __m512.
template <class V>
concept LaneFloat = std::is_same_v<V, FloatL> || std::is_same_v<V, FloatH>;

namespace detail {
#if defined(__AVX512F__)
inline __m512 raw(const FloatL& x) { return static_cast<__m512>(stdx::to_native(x)); }
inline __m512 raw(const FloatH& x) { return static_cast<__m512>(x); }  // 16 lanes here
template <class V>
inline V wrap(__m512 v) {
    if constexpr (std::is_same_v<V, FloatH>) return FloatH(v);
    else return stdx::to_fixed_size(FloatH(v));
}
#endif

template <class V>
using IntOf = Rebind<int32_t, V>;
template <class V>
inline IntOf<V> bitsOf(const V& x) { return stdx::__proposed::simd_bit_cast<IntOf<V>>(x); }
template <class V>
inline V fromBits(const IntOf<V>& b) { return stdx::__proposed::simd_bit_cast<V>(b); }
template <class V>
inline V pick(const typename V::mask_type& m, const V& a, const V& b) {
    V r = b;
    stdx::where(m, r) = a;
    return r;
}

// The bit-field versions, for any float simd type V. Subnormal x are first scaled by 2^23 so
// the exponent field is meaningful (with DAZ on they read as 0 and give 2^−150·m).
constexpr float kMinNormal = 1.17549435e-38f;
template <class V>
inline V exponentOfBits(const V& x) {  // ⌊log2 x⌋
    using I = IntOf<V>;
    const auto tiny = x < V(kMinNormal);
    const I bits = bitsOf(pick(tiny, x * V(8388608.0f), x));
    const V e = stdx::static_simd_cast<V>(((bits >> 23) & I(0xff)) - I(127));
    return pick(tiny, e - V(23.0f), e);
}
// x = 2^e · m, m ∈ [0.75, 1.5): subtracting the bits of 0.75 (0x3f400000) from those of x moves
// the exponent's step from m = 1 to m = 0.75 (a borrow from the exponent field where m < 1.5),
// so the arithmetic shift of the difference by 23 is e and its low 23 bits, with the exponent
// field of 0.75 put back, are m. Four integer operations for both.
template <class V>
inline IntOf<V> offsetBits(const V& x, typename V::mask_type& tiny) {
    tiny = x < V(kMinNormal);
    return bitsOf(pick(tiny, x * V(8388608.0f), x)) - IntOf<V>(0x3f400000);
}
template <class V>
inline V exponentNear1Bits(const V& x) {
    typename V::mask_type tiny;
    const V e = stdx::static_simd_cast<V>(offsetBits(x, tiny) >> 23);
    return pick(tiny, e - V(23.0f), e);
}
template <class V>
inline V mantissaNear1Bits(const V& x) {
    typename V::mask_type tiny;
    return fromBits<V>((offsetBits(x, tiny) & IntOf<V>(0x007fffff)) + IntOf<V>(0x3f400000));
}
// p · 2^⌊e⌋ with e clamped to [−252, 254], as two factors 2^k1 · 2^k2 that are normal floats
// (k1 = ⌊k/2⌋, k2 = k − k1, both in [−126, 127]), each built in the exponent field.
template <class V>
inline V scaleByPow2Bits(const V& p, const V& e) {
    using I = IntOf<V>;
    const I k = stdx::static_simd_cast<I>(stdx::floor(min(max(e, V(-252.0f)), V(254.0f))));
    const I k1 = k >> 1, k2 = k - k1;
    return p * fromBits<V>((k1 + I(127)) << 23) * fromBits<V>((k2 + I(127)) << 23);
}
}  // namespace detail

// The AVX-512 intrinsics read _mm512_undefined_ps() (the same false positive as sqrt above).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// 1/x with relative error ≤ 2^−14 (AVX-512 vrcp14ps, ~4× the throughput of a divide), ≤ 1.5·2^−12
// for FloatH with AVX2 (vrcpps); other builds return 1/x. One Newton step r' = r + r·(1 − x·r)
// turns the error ε into ε² (about 1 ulp after 14 bits, ~2e-7 after 12).
template <LaneFloat V>
inline V reciprocalEstimate(const V& x) {
#if defined(__AVX512F__)
    return detail::wrap<V>(_mm512_rcp14_ps(detail::raw(x)));
#elif defined(__AVX__)
    if constexpr (std::is_same_v<V, FloatH>) return FloatH(_mm256_rcp_ps(static_cast<__m256>(x)));
    else return V(1.0f) / x;
#else
    return V(1.0f) / x;
#endif
}

// The estimate and one Newton step on V as it is (for FloatL with AVX2 that is a division and
// the step).
template <LaneFloat V>
inline V refinedReciprocal(const V& x) {
    const V r = reciprocalEstimate(x);
    return r + r * (V(1.0f) - x * r);  // Newton: the error ε becomes ε²
}

// 1/x for a whole pack in any build: the estimate and one Newton step (~2e-7 relative, within
// a few ulp), with AVX2 on the pack's two native halves (reciprocalEstimate of a FloatL there is
// a division). For the raster's per-block 1/x, where a division costs ~5 cycles per 8 lanes.
inline FloatL reciprocalNewton(const FloatL& x) {
    if constexpr (kSplitKernels) {
        FloatL out;
        for (int i = 0; i < kParts; ++i) setPart(out, i, refinedReciprocal(part(x, i)));
        return out;
    } else {
        return refinedReciprocal(x);
    }
}

// 1/√x with relative error ≤ 2^−14 (AVX-512 vrsqrt14ps), ≤ 1.5·2^−12 for FloatH with AVX2
// (vrsqrtps); other builds return 1/√x. One Newton step r' = r·(1.5 − ½x·r²) turns ε into
// about 1.5ε².
template <LaneFloat V>
inline V rsqrtEstimate(const V& x) {
#if defined(__AVX512F__)
    return detail::wrap<V>(_mm512_rsqrt14_ps(detail::raw(x)));
#elif defined(__AVX__)
    if constexpr (std::is_same_v<V, FloatH>) return FloatH(_mm256_rsqrt_ps(static_cast<__m256>(x)));
    else return V(1.0f) / stdx::sqrt(x);
#else
    return V(1.0f) / stdx::sqrt(x);
#endif
}

// For finite x > 0 (subnormals included): x = 2^e · m with m ∈ [0.75, 1.5). exponentOf returns
// ⌊log2 x⌋ (as a float, vgetexpps), mantissaNear1 returns m (vgetmantps, interval [0.75, 1.5)),
// exponentNear1 returns e = exponentOf(x) − exponentOf(m), so log2 x = e + log2 m exactly.
// Undefined for x ≤ 0, inf, NaN.
template <LaneFloat V>
inline V exponentOf(const V& x) {
#if defined(__AVX512F__)
    return detail::wrap<V>(_mm512_getexp_ps(detail::raw(x)));
#else
    return detail::exponentOfBits(x);
#endif
}
template <LaneFloat V>
inline V mantissaNear1(const V& x) {
#if defined(__AVX512F__)
    return detail::wrap<V>(
        _mm512_getmant_ps(detail::raw(x), _MM_MANT_NORM_p75_1p5, _MM_MANT_SIGN_zero));
#else
    return detail::mantissaNear1Bits(x);
#endif
}
template <LaneFloat V>
inline V exponentNear1(const V& x) {
#if defined(__AVX512F__)
    return exponentOf(x) - exponentOf(mantissaNear1(x));  // three instructions
#else
    return detail::exponentNear1Bits(x);
#endif
}

// x − ⌊x⌋ ∈ [0, 1) for finite x, exactly (AVX-512DQ vreduceps; other builds subtract floor).
template <LaneFloat V>
inline V fractionOf(const V& x) {
#if defined(__AVX512DQ__)
    return detail::wrap<V>(
        _mm512_reduce_ps(detail::raw(x), _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
#else
    return x - stdx::floor(x);
#endif
}

// p · 2^⌊e⌋ for finite p and e, rounded once (vscalefps): underflows gradually to 0 and
// overflows to inf like an exact multiply would. Other builds split e ∈ [−252, 254] (clamped)
// into two factors that are normal floats.
template <LaneFloat V>
inline V scaleByPow2(const V& p, const V& e) {
#if defined(__AVX512F__)
    return detail::wrap<V>(_mm512_scalef_ps(detail::raw(p), detail::raw(e)));
#else
    return detail::scaleByPow2Bits(p, e);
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
