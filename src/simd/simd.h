// The one place that chooses the SIMD width and wraps the lane types (DESIGN §2). Kernels are
// written against FloatL / IntL / MaskL and read like scalar math; masks are explicit
// (`active &= d < depth`). The width is 16 lanes: one 4×4 pixel block, i.e. four 2×2 quads.
// With AVX-512 that is one register; with AVX2 two; the portable build lets GCC split it.
#pragma once

#include <cstdint>
#include <experimental/simd>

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
inline IntL loadInt(const int32_t* p) { return IntL(p, stdx::vector_aligned); }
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
