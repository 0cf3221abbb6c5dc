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
//
// The lane vocabulary (select, any, max, min, clamp01, sqrt, reciprocal, rsqrt, the bit casts
// and the exponent tools) has one name for `float` and every float simd type, so kernels written
// once over F (STYLE principle 5) read the same for the scalar reference and for lanes; Mask<F>
// is bool for float and F::mask_type for lanes. PerLight<F, N> (src/simd/per_light.h) adds N
// values side by side; src/simd/float_mode.h holds the flush-to-zero guard.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <experimental/simd>
#include <type_traits>

#include <immintrin.h>  // only for the wrappers below that name an instruction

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
// Part i of a float or int pack (FloatH or IntH).
template <class T>
inline Rebind<T, FloatH> part(const stdx::fixed_size_simd<T, kLanes>& x, int i) {
    using Part = Rebind<T, FloatH>;
    if constexpr (sizeof(x) == kParts * sizeof(Part)) {
        Part r;
        std::memcpy(static_cast<void*>(&r), reinterpret_cast<const char*>(&x) + i * sizeof(Part),
                    sizeof(Part));
        return r;
    } else {
        alignas(64) T t[kLanes];
        x.copy_to(t, stdx::vector_aligned);
        return Part(t + i * int(Part::size()), stdx::vector_aligned);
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

// The float mask of int lanes' mask and back, for packs (MaskL ↔ IntMaskL) and native registers
// (MaskH ↔ IntMaskH) alike.
template <class Abi>
inline auto toMask(const stdx::simd_mask<int32_t, Abi>& m) {
    using Mask = typename Rebind<float, stdx::simd<int32_t, Abi>>::mask_type;
    return stdx::__proposed::static_simd_cast<Mask>(m);
}
template <class Abi>
inline auto toIntMask(const stdx::simd_mask<float, Abi>& m) {
    using Mask = typename Rebind<int32_t, stdx::simd<float, Abi>>::mask_type;
    return stdx::__proposed::static_simd_cast<Mask>(m);
}

// Reductions of a mask (any is with the lane vocabulary below, for bool too).
template <class T, class Abi>
inline bool none(const stdx::simd_mask<T, Abi>& m) {
    return stdx::none_of(m);
}
template <class T, class Abi>
inline bool all(const stdx::simd_mask<T, Abi>& m) {
    return stdx::all_of(m);
}
template <class T, class Abi>
inline int popcount(const stdx::simd_mask<T, Abi>& m) {
    return stdx::popcount(m);
}

using IntMaskH = IntH::mask_type;
// Bit i set where lane i of m is: GCC's own conversion to bits (vmovmskps for AVX's vector
// masks, the mask register itself with AVX-512). GCC 12's conversion of an AVX2 mask to __m256
// does not compile (it returns the int vector it stores), hence its __to_bitset.
inline uint32_t bitsFromMask(const MaskH& m) {
    return uint32_t(m.__to_bitset().to_ulong());
}

// Bit i set where p[i] == v, for the kLanes values at p (64-byte aligned): one compare per
// register (the raster's packed shading groups a block's lanes by triangle with it).
inline uint32_t equalBits(const int32_t* p, int32_t v) {
#if defined(__AVX512F__)
    return _mm512_cmpeq_epi32_mask(_mm512_load_si512(p), _mm512_set1_epi32(v));
#elif defined(__AVX2__)
    const __m256i x = _mm256_set1_epi32(v);
    const auto half = [&](int k) {
        const __m256i e =
            _mm256_cmpeq_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(p) + k), x);
        return uint32_t(_mm256_movemask_ps(_mm256_castsi256_ps(e)));
    };
    return half(0) | half(1) << 8;
#else
    uint32_t bits = 0;
    for (int i = 0; i < kLanes; ++i) bits |= uint32_t(p[i] == v) << i;
    return bits;
#endif
}

// Orders this thread's earlier non-temporal stores (streamStore, streamFill) before its later
// stores (sfence): a thread that streamed calls it before others may read what it wrote.
inline void storeFence() {
#if defined(__AVX__)
    _mm_sfence();
#endif
}

// p[0, n) = v with non-temporal stores where the target has them (p 32-byte aligned, n a
// multiple of 8): for large buffers that are overwritten before they are read again, so the
// fill neither reads the lines first nor evicts what the caches hold. Ends with a store fence.
inline void streamFill(float* p, size_t n, float v) {
#if defined(__AVX__)
    const __m256 x = _mm256_set1_ps(v);
    for (size_t i = 0; i < n; i += 8) _mm256_stream_ps(p + i, x);
    storeFence();
#else
    std::fill_n(p, n, v);
#endif
}

// Eight floats (one __m256 with AVX; GCC's own split elsewhere): two RGBA pixels, or half a
// block's lanes. For the resolve's transpose from the tile's colour planes to RGBA rows.
using Float8 = stdx::simd<float, stdx::simd_abi::deduce_t<float, 8>>;

// Stores v to p (32-byte aligned) without bringing the line into the caches where the target
// has non-temporal stores (vmovntps; call storeFence before others read it); a store elsewhere.
inline void streamStore(const Float8& v, float* p) {
#if defined(__AVX__)
    _mm256_stream_ps(p, static_cast<__m256>(v));
#else
    v.copy_to(p, stdx::vector_aligned);
#endif
}

// Four planes of 8 lanes to 8 interleaved RGBA pixels: out[k] holds pixels 2k and 2k + 1, i.e.
// out[k][4j + c] = plane c's lane 2k + j. With AVX two unpacks, two shuffles and a 128-bit
// permute per output (a 4×8 transpose in registers); elsewhere lane by lane.
inline std::array<Float8, 4> interleave4(const Float8& r, const Float8& g, const Float8& b,
                                         const Float8& a) {
#if defined(__AVX__)
    {
        const __m256 vr = static_cast<__m256>(r), vg = static_cast<__m256>(g);
        const __m256 vb = static_cast<__m256>(b), va = static_cast<__m256>(a);
        const __m256 rg0 = _mm256_unpacklo_ps(vr, vg), rg1 = _mm256_unpackhi_ps(vr, vg);
        const __m256 ba0 = _mm256_unpacklo_ps(vb, va), ba1 = _mm256_unpackhi_ps(vb, va);
        // pKL: pixel K in the low 128 bits, pixel L in the high ones.
        const __m256 p04 = _mm256_shuffle_ps(rg0, ba0, 0x44);
        const __m256 p15 = _mm256_shuffle_ps(rg0, ba0, 0xEE);
        const __m256 p26 = _mm256_shuffle_ps(rg1, ba1, 0x44);
        const __m256 p37 = _mm256_shuffle_ps(rg1, ba1, 0xEE);
        return {Float8(_mm256_permute2f128_ps(p04, p15, 0x20)),
                Float8(_mm256_permute2f128_ps(p26, p37, 0x20)),
                Float8(_mm256_permute2f128_ps(p04, p15, 0x31)),
                Float8(_mm256_permute2f128_ps(p26, p37, 0x31))};
    }
#else
    const Float8* planes[4] = {&r, &g, &b, &a};
    std::array<Float8, 4> out;
    for (int k = 0; k < 4; ++k)
        out[size_t(k)] = Float8([&](auto i) { return (*planes[int(i) % 4])[2 * k + int(i) / 4]; });
    return out;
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

// The smallest and largest lane (horizontal reductions).
inline float hmin(const FloatL& x) {
    return stdx::hmin(x);
}
inline float hmax(const FloatL& x) {
    return stdx::hmax(x);
}

// Loads and stores of a pack: FloatL unless named (load<IntL>, load<FloatH>, load<IntH>,
// load<Float8>); p aligned to the pack's size, or any alignment for the Unaligned pair (one
// vmovups: as fast as the aligned load on data that happens to be aligned).
template <class V = FloatL>
inline V load(const typename V::value_type* p) {
    return V(p, stdx::vector_aligned);
}
template <class T, class Abi>
inline void store(const stdx::simd<T, Abi>& v, T* p) {
    v.copy_to(p, stdx::vector_aligned);
}
template <class V = FloatL>
inline V loadUnaligned(const typename V::value_type* p) {
    return V(p, stdx::element_aligned);
}
template <class T, class Abi>
inline void storeUnaligned(const stdx::simd<T, Abi>& v, T* p) {
    v.copy_to(p, stdx::element_aligned);
}
// Hint: bring the cache line at p towards L1 (no fault on any address).
inline void prefetch(const void* p) {
    __builtin_prefetch(p);
}

// max/min of a pack: a > b ? a : b and a < b ? a : b (vmaxps/vminps; the second operand where
// either is NaN). GCC 12's stdx::max and stdx::min of a fixed_size pack made of 128-bit
// registers (x86-64-v2 builds) return wrong lanes (its out-of-line helper for each register
// part: the portable build's shadow-map lookups came out wrong), so there they are a compare
// and a select;
// with 256- and 512-bit registers stdx's, which compile to vmaxps and vminps.
using stdx::max;  // integers
using stdx::min;
namespace detail {
// m ? a : b per lane, for any pack (select below is the public name).
template <class V>
[[gnu::always_inline]] inline V pick(const typename V::mask_type& m, const V& a, const V& b) {
    V r = b;
    stdx::where(m, r) = a;
    return r;
}
constexpr bool kStdxMinMax = FloatH::size() >= 8;
}  // namespace detail
template <class Abi>
inline stdx::simd<float, Abi> max(const stdx::simd<float, Abi>& a,
                                  const stdx::simd<float, Abi>& b) {
    if constexpr (detail::kStdxMinMax) return stdx::max(a, b);
    return detail::pick(a > b, a, b);
}
template <class Abi>
inline stdx::simd<float, Abi> min(const stdx::simd<float, Abi>& a,
                                  const stdx::simd<float, Abi>& b) {
    if constexpr (detail::kStdxMinMax) return stdx::min(a, b);
    return detail::pick(a < b, a, b);
}
// max/min of one native register: vmaxps/vminps (a > b ? a : b, like stdx::max, also for NaN).
// GCC 12's stdx::max for native_simd carries [[gnu::optimize("finite-math-only")]], which
// blocks inlining into the [[gnu::flatten]] kernels: each max would be a call. GCC 12's
// AVX-512 intrinsics read _mm512_undefined_ps() and trip -Wuninitialized (a false positive in
// the compiler's own header), silenced around them here and below.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace detail {
template <bool kMax>
inline FloatH maxOrMin(const FloatH& a, const FloatH& b) {
#if defined(__AVX512F__)
    const __m512 x = static_cast<__m512>(a), y = static_cast<__m512>(b);
    return FloatH(kMax ? _mm512_max_ps(x, y) : _mm512_min_ps(x, y));
#elif defined(__AVX__)
    const __m256 x = static_cast<__m256>(a), y = static_cast<__m256>(b);
    return FloatH(kMax ? _mm256_max_ps(x, y) : _mm256_min_ps(x, y));
#else
    const __m128 x = static_cast<__m128>(a), y = static_cast<__m128>(b);
    return FloatH(kMax ? _mm_max_ps(x, y) : _mm_min_ps(x, y));
#endif
}
}  // namespace detail
inline FloatH max(const FloatH& a, const FloatH& b) {
    return detail::maxOrMin<true>(a, b);
}
inline FloatH min(const FloatH& a, const FloatH& b) {
    return detail::maxOrMin<false>(a, b);
}
#pragma GCC diagnostic pop

inline FloatL fma(const FloatL& x, const FloatL& y, const FloatL& z) {
    return stdx::fma(x, y, z);
}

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
inline __m512 raw(const FloatL& x) {
    return static_cast<__m512>(stdx::to_native(x));
}
inline __m512 raw(const FloatH& x) {
    return static_cast<__m512>(x);
}  // 16 lanes here
template <class V>
inline V wrap(__m512 v) {
    if constexpr (std::is_same_v<V, FloatH>)
        return FloatH(v);
    else
        return stdx::to_fixed_size(FloatH(v));
}
#endif

template <class V>
using IntOf = Rebind<int32_t, V>;
template <class V>
inline IntOf<V> bitsOf(const V& x) {
    return stdx::__proposed::simd_bit_cast<IntOf<V>>(x);
}
template <class V>
inline V fromBits(const IntOf<V>& b) {
    return stdx::__proposed::simd_bit_cast<V>(b);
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

// The AVX-512 intrinsics read _mm512_undefined_ps() (the false positive of max above).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace detail {
// The instruction's estimate of 1/x (kRoot false) or 1/√x (kRoot true) where there is one,
// else the exact value.
template <bool kRoot, class V>
inline V estimate(const V& x) {
#if defined(__AVX512F__)
    const __m512 r = raw(x);
    return wrap<V>(kRoot ? _mm512_rsqrt14_ps(r) : _mm512_rcp14_ps(r));
#else
#if defined(__AVX__)
    if constexpr (std::is_same_v<V, FloatH>) {
        const __m256 r = static_cast<__m256>(x);
        return FloatH(kRoot ? _mm256_rsqrt_ps(r) : _mm256_rcp_ps(r));
    }
#endif
    return V(1.0f) / (kRoot ? stdx::sqrt(x) : x);
#endif
}
}  // namespace detail

// 1/x with relative error ≤ 2^−14 (AVX-512 vrcp14ps, ~4× the throughput of a divide), ≤ 1.5·2^−12
// for FloatH with AVX2 (vrcpps); other builds return 1/x. One Newton step r' = r + r·(1 − x·r)
// turns the error ε into ε² (about 1 ulp after 14 bits, ~2e-7 after 12).
template <LaneFloat V>
inline V reciprocalEstimate(const V& x) {
    return detail::estimate<false>(x);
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
    return detail::estimate<true>(x);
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

// ---------------------------------------------------------------------------------------------
// The lane vocabulary: the same name for `float` and every float simd type (FloatL, FloatH), so
// a kernel written once over F reads like scalar math (STYLE principle 5). The simd versions are
// templates over the simd ABI, one for every pack type (max and min of one native register
// above are the exception: their instruction). Mask<F> is bool for float and F::mask_type for
// lanes; Int<F> is int32_t or the int lanes of F.
template <class Abi>
using FloatOf = stdx::simd<float, Abi>;
template <class Abi>
using IntLanesOf = Rebind<int32_t, FloatOf<Abi>>;

template <class F>
using Mask = decltype(F() < F());

inline float select(bool m, float a, float b) {
    return m ? a : b;
}
template <class T, class Abi>
[[gnu::always_inline]] inline stdx::simd<T, Abi> select(
    const typename stdx::simd<T, Abi>::mask_type& m, const stdx::simd<T, Abi>& a,
    const stdx::simd<T, Abi>& b) {
    return detail::pick(m, a, b);
}
// max/min of floats as the simd ones: a > b ? a : b (so the second operand where either is NaN).
inline float max(float a, float b) {
    return a > b ? a : b;
}
inline float min(float a, float b) {
    return a < b ? a : b;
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
}  // ties to even
// stdx::sqrt of AVX-512 registers: the same false positive.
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
// |x|.
template <class Abi>
inline FloatOf<Abi> abs(const FloatOf<Abi>& x) {
    return stdx::abs(x);
}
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
inline IntLanesOf<Abi> bitsOf(const FloatOf<Abi>& x) {
    return stdx::__proposed::simd_bit_cast<IntLanesOf<Abi>>(x);
}
inline float floatFromBits(int32_t b) {
    return std::bit_cast<float>(b);
}
template <class Abi>
inline auto floatFromBits(const stdx::simd<int32_t, Abi>& b) {
    using F = Rebind<float, stdx::simd<int32_t, Abi>>;
    return stdx::__proposed::simd_bit_cast<F>(b);
}
inline int32_t toInt(float x) {
    return int32_t(x);
}  // truncates
template <class Abi>
inline IntLanesOf<Abi> toInt(const FloatOf<Abi>& x) {  // truncates
    return stdx::static_simd_cast<IntLanesOf<Abi>>(x);
}
inline float toFloat(int32_t i) {
    return float(i);
}
template <class Abi>
inline auto toFloat(const stdx::simd<int32_t, Abi>& i) {
    using F = Rebind<float, stdx::simd<int32_t, Abi>>;
    return stdx::static_simd_cast<F>(i);
}

template <class F>
using Int = decltype(bitsOf(F()));

// 1/x and 1/√x: exact for float; for lanes the estimate above refined by one Newton step, 2 and
// 4 FMA-class operations instead of a divide or a square root (each ~5 cycles of a single unit
// per 16 lanes on Zen 5). Relative error about 2 ulp after 14 bits, below 3e-7 after 12
// (tests/shading_test.cpp, FastMath.NativeLaneEstimates); x > 0 finite.
inline float reciprocal(float x) {
    return 1.0f / x;
}
template <class Abi>
inline FloatOf<Abi> reciprocal(const FloatOf<Abi>& x) {
    return refinedReciprocal(x);
}
inline float rsqrt(float x) {
    return 1.0f / std::sqrt(x);
}
template <class Abi>
inline FloatOf<Abi> rsqrt(const FloatOf<Abi>& x) {
    using F = FloatOf<Abi>;
    const F r = rsqrtEstimate(x);
    return r * (F(1.5f) - (F(0.5f) * x) * (r * r));  // Newton: ε → 1.5ε²
}

// The exponent tools for float, through <cmath> (logb, scalbn), exact like the instructions.
inline float exponentOf(float x) {
    return std::logb(x);
}
inline float mantissaNear1(float x) {
    // Outside the contract (0, negative, inf, NaN) ilogb has no usable exponent
    // (INT_MIN for 0, whose negation overflows): return 1; callers select their own answer there.
    if (!(x > 0.0f) || !std::isfinite(x)) return 1.0f;
    const float m = std::scalbn(x, -std::ilogb(x));  // [1, 2)
    return m >= 1.5f ? 0.5f * m : m;
}
inline float exponentNear1(float x) {
    return std::logb(x) - std::logb(mantissaNear1(x));
}
// x − ⌊x⌋ ∈ [0, 1), exact; x finite.
inline float fractionOf(float x) {
    return x - std::floor(x);
}
// p · 2^⌊e⌋, rounded once; e finite.
inline float scaleByPow2(float p, float e) {
    return std::scalbn(p, int(std::floor(min(max(e, -300.0f), 300.0f))));
}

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
constexpr int nativeLanes() {
    return int(stdx::native_simd<float>::size());
}

}  // namespace lucerna::simd
