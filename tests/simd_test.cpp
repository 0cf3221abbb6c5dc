// src/simd: every helper against a scalar statement of what it does, on every lane (FloatL,
// the native register FloatH, Float8), and the flush-to-zero guard (float_mode.h).
#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>

#include "core/aligned.h"
#include "core/rng.h"
#include "simd/float_mode.h"
#include "simd/per_light.h"
#include "simd/simd.h"

using namespace lucerna;
using simd::FloatH;
using simd::FloatL;
using simd::IntH;
using simd::IntL;
using simd::kLanes;

namespace {

constexpr int kH = int(FloatH::size());

// kLanes values that cover signs, zeros, tiny, huge and ordinary magnitudes.
void fillValues(float* v, uint64_t seed) {
    Rng rng(seed);
    const float special[] = {0.0f, -0.0f, 1e-40f, -FLT_MIN, 0.5f, -1.5f, 2.5f, 1e30f};
    for (int i = 0; i < kLanes; ++i) v[i] = i < 8 ? special[i] : rng.uniform(-100.0f, 100.0f);
}

// Volatile, so the compiler cannot fold the product at compile time (under its own mode).
float multiplyAtRunTime(float a, float b) {
    volatile float x = a, y = b;
    return x * y;
}

// Out of line, as the shadow maps' lookups call them.
[[gnu::noinline]] FloatL maxOf(const FloatL& a, const FloatL& b) {
    return simd::max(a, b);
}
[[gnu::noinline]] FloatL minOf(const FloatL& a, const FloatL& b) {
    return simd::min(a, b);
}

}  // namespace

TEST(Simd, ReductionsAbsFmaMatchScalar) {
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        alignas(64) float a[kLanes], b[kLanes], c[kLanes], out[kLanes];
        fillValues(a, seed);
        fillValues(b, seed + 100);
        fillValues(c, seed + 200);
        const FloatL x = simd::loadUnaligned(a), y = simd::loadUnaligned(b);
        const FloatL z = simd::loadUnaligned(c);
        float lo = a[0], hi = a[0];
        for (int i = 1; i < kLanes; ++i) lo = std::min(lo, a[i]), hi = std::max(hi, a[i]);
        EXPECT_EQ(simd::hmin(x), lo);
        EXPECT_EQ(simd::hmax(x), hi);
        simd::storeUnaligned(simd::abs(x), out);
        for (int i = 0; i < kLanes; ++i)
            EXPECT_EQ(std::bit_cast<uint32_t>(out[i]), std::bit_cast<uint32_t>(std::fabs(a[i])));
        simd::storeUnaligned(simd::fma(x, y, z), out);
        for (int i = 0; i < kLanes; ++i) EXPECT_EQ(out[i], std::fma(a[i], b[i], c[i])) << i;
    }
}

// max and min of packs and of native registers are a > b ? a : b and a < b ? a : b on every
// lane, infinities and signed zeros included.
TEST(Simd, MaxMinMatchScalar) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        alignas(64) float a[kLanes], b[kLanes], out[kLanes];
        fillValues(a, seed);
        fillValues(b, seed + 100);
        a[1] = kInf, b[2] = -kInf, a[3] = -kInf, b[4] = kInf, b[5] = -0.0f;
        const FloatL x = simd::loadUnaligned(a), y = simd::loadUnaligned(b);
        simd::storeUnaligned(maxOf(x, y), out);
        for (int i = 0; i < kLanes; ++i)
            EXPECT_EQ(std::bit_cast<uint32_t>(out[i]),
                      std::bit_cast<uint32_t>(a[i] > b[i] ? a[i] : b[i]))
                << "max, lane " << i;
        simd::storeUnaligned(minOf(x, y), out);
        for (int i = 0; i < kLanes; ++i)
            EXPECT_EQ(std::bit_cast<uint32_t>(out[i]),
                      std::bit_cast<uint32_t>(a[i] < b[i] ? a[i] : b[i]))
                << "min, lane " << i;
        alignas(64) float h[kH];
        simd::store(simd::max(simd::load<FloatH>(a), simd::load<FloatH>(b)), h);
        for (int i = 0; i < kH; ++i) EXPECT_EQ(h[i], a[i] > b[i] ? a[i] : b[i]) << i;
        simd::store(simd::min(simd::load<FloatH>(a), simd::load<FloatH>(b)), h);
        for (int i = 0; i < kH; ++i) EXPECT_EQ(h[i], a[i] < b[i] ? a[i] : b[i]) << i;
    }
}

TEST(Simd, UnalignedLoadAndStoreKeepEveryLane) {
    alignas(64) float buffer[kLanes + 1];
    for (int i = 0; i <= kLanes; ++i) buffer[i] = float(i) * 1.25f;
    const FloatL x = simd::loadUnaligned(buffer + 1);  // 4 bytes off a 64-byte boundary
    for (int i = 0; i < kLanes; ++i) EXPECT_EQ(float(x[i]), buffer[i + 1]);
    alignas(64) float out[kLanes + 1] = {};
    simd::storeUnaligned(x * 2.0f, out + 1);
    EXPECT_EQ(out[0], 0.0f);
    for (int i = 0; i < kLanes; ++i) EXPECT_EQ(out[i + 1], 2.0f * buffer[i + 1]);
}

// interleave4: out[k][4j + c] = plane c's lane 2k + j; then the three stores of Float8.
TEST(Simd, Interleave4IsA4x8TransposeAndFloat8StoresKeepLanes) {
    alignas(64) float planes[4][8];
    for (int c = 0; c < 4; ++c)
        for (int i = 0; i < 8; ++i) planes[c][i] = float(100 * c + i);
    const std::array<simd::Float8, 4> out =
        simd::interleave4(simd::load<simd::Float8>(planes[0]), simd::load<simd::Float8>(planes[1]),
                          simd::load<simd::Float8>(planes[2]), simd::load<simd::Float8>(planes[3]));
    for (int k = 0; k < 4; ++k)
        for (int i = 0; i < 8; ++i)
            EXPECT_EQ(float(out[size_t(k)][i]), planes[i % 4][2 * k + i / 4]) << k << " " << i;
    alignas(64) float a[8], b[9], s[8];
    simd::store(out[1], a);
    simd::storeUnaligned(out[2], b + 1);
    simd::streamStore(out[3], s);
    simd::storeFence();
    for (int i = 0; i < 8; ++i) {
        EXPECT_EQ(a[i], float(out[1][i]));
        EXPECT_EQ(b[i + 1], float(out[2][i]));
        EXPECT_EQ(s[i], float(out[3][i]));
    }
    AlignedVector<float> big(1000);
    simd::streamFill(big.data(), 1000 - 1000 % 8, 3.5f);
    for (size_t i = 0; i < 1000 - 1000 % 8; ++i) ASSERT_EQ(big[i], 3.5f) << i;
}

// The native-register tools the raster's depth-only block is written with.
TEST(Simd, NativePartsMasksAndSelectsMatchTheirLanes) {
    const IntL v([](int i) { return int32_t(i * 7 - 40); });
    for (int p = 0; p < simd::kParts; ++p) {
        const IntH h = simd::part(v, p);
        for (int j = 0; j < kH; ++j) EXPECT_EQ(int32_t(h[j]), int32_t(v[p * kH + j]));
    }
    alignas(64) int32_t ints[16];
    alignas(64) float floats[16];
    for (int i = 0; i < 16; ++i) ints[i] = (i * 37) % 11 - 5, floats[i] = float(i) - 7.5f;
    for (int base = 0; base + kH <= 16; base += kH) {
        const IntH n = simd::load<IntH>(ints + base);
        const FloatH f = simd::load<FloatH>(floats + base);
        const simd::MaskH positive = simd::toMask(n > IntH(-1));
        const simd::IntMaskH below = simd::toIntMask(f < FloatH(0.0f));
        uint32_t expectBits = 0;
        for (int j = 0; j < kH; ++j) {
            EXPECT_EQ(bool(positive[j]), ints[base + j] >= 0);
            EXPECT_EQ(bool(below[j]), floats[base + j] < 0.0f);
            expectBits |= uint32_t(ints[base + j] >= 0) << j;
        }
        EXPECT_EQ(simd::bitsFromMask(positive), expectBits);
        alignas(64) int32_t sel[16];
        alignas(64) float selF[16], root[16];
        simd::store(simd::select(below, n, IntH(99)), sel);
        simd::store(simd::select(positive, f, FloatH(-1.0f)), selF);
        simd::store(simd::sqrt(simd::abs(f) + FloatH(0.0f)), root);
        for (int j = 0; j < kH; ++j) {
            EXPECT_EQ(sel[j], floats[base + j] < 0.0f ? ints[base + j] : 99);
            EXPECT_EQ(selF[j], ints[base + j] >= 0 ? floats[base + j] : -1.0f);
            EXPECT_EQ(root[j], std::sqrt(std::fabs(floats[base + j])));
        }
    }
}

// The lane vocabulary: the float overload is the reference for every lane of FloatL and FloatH.
template <class V>
void checkVocabulary(uint64_t seed) {
    constexpr int n = int(V::size());
    alignas(64) float a[kLanes], b[kLanes];
    fillValues(a, seed);
    fillValues(b, seed + 50);
    const V x(a, std::experimental::element_aligned), y(b, std::experimental::element_aligned);
    const auto m = x < y;
    const V sel = simd::select(m, x, y), mx = simd::max(x, y), mn = simd::min(x, y);
    const V c01 = simd::clamp01(x * V(0.01f)), r = simd::nearbyint(x);
    const V root = simd::sqrt(x * x);
    const auto bits = simd::bitsOf(x);
    const V back = simd::floatFromBits(bits);
    const auto truncated = simd::toInt(x);
    const V asFloat = simd::toFloat(truncated);
    bool anyLess = false;
    for (int i = 0; i < n; ++i) {
        anyLess = anyLess || a[i] < b[i];
        EXPECT_EQ(bool(m[i]), a[i] < b[i]);
        EXPECT_EQ(float(sel[i]), simd::select(a[i] < b[i], a[i], b[i])) << i;
        EXPECT_EQ(float(mx[i]), simd::max(a[i], b[i])) << i;
        EXPECT_EQ(float(mn[i]), simd::min(a[i], b[i])) << i;
        EXPECT_EQ(float(c01[i]), simd::clamp01(a[i] * 0.01f)) << i;
        EXPECT_EQ(float(r[i]), simd::nearbyint(a[i])) << i;
        EXPECT_EQ(float(root[i]), simd::sqrt(a[i] * a[i])) << i;
        EXPECT_EQ(int32_t(bits[i]), simd::bitsOf(a[i])) << i;
        EXPECT_EQ(simd::bitsOf(float(back[i])), simd::bitsOf(a[i])) << i;
        if (std::fabs(a[i]) < 2e9f) {
            EXPECT_EQ(int32_t(truncated[i]), simd::toInt(a[i])) << i;
            EXPECT_EQ(float(asFloat[i]), simd::toFloat(simd::toInt(a[i]))) << i;
        }
    }
    EXPECT_EQ(simd::any(m), anyLess);
    EXPECT_EQ(simd::any(m), simd::any(anyLess));
    EXPECT_FALSE(simd::any(x != x));
}

TEST(Simd, LaneVocabularyMatchesTheFloatOverloadsOnEveryLane) {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        checkVocabulary<FloatL>(seed);
        checkVocabulary<FloatH>(seed);
    }
}

// PerLight applies each helper to each of its values, as the helper on that value alone.
TEST(Simd, PerLightAppliesEachHelperToEachValue) {
    using P = simd::PerLight<FloatL, 3>;
    P a, b;
    for (int j = 0; j < 3; ++j) {
        a.v[j] = FloatL([&](int i) { return float(i - 8) * 0.3f + float(j); });
        b.v[j] = FloatL([&](int i) { return float(7 - i) * 0.2f - float(j); });
    }
    const P sum = a + b, prod = a * b, mx = simd::max(a, b), sel = simd::select(a < b, a, b);
    const P r = simd::reciprocal(simd::max(a, P(FloatL(0.5f))));
    const P clamped = simd::clamp01(a);
    for (int j = 0; j < 3; ++j) {
        const FloatL rj = simd::reciprocal(simd::max(a.v[j], FloatL(0.5f)));
        const FloatL cj = simd::clamp01(a.v[j]);
        for (int i = 0; i < kLanes; ++i) {
            EXPECT_EQ(float(sum.v[j][i]), float(a.v[j][i]) + float(b.v[j][i]));
            EXPECT_EQ(float(prod.v[j][i]), float(a.v[j][i]) * float(b.v[j][i]));
            EXPECT_EQ(float(mx.v[j][i]), simd::max(float(a.v[j][i]), float(b.v[j][i])));
            EXPECT_EQ(float(sel.v[j][i]), std::min(float(a.v[j][i]), float(b.v[j][i])));
            EXPECT_EQ(float(r.v[j][i]), float(rj[i]));
            EXPECT_EQ(float(clamped.v[j][i]), float(cj[i]));
        }
    }
    EXPECT_TRUE(simd::any(a < b));
    EXPECT_FALSE(simd::any(a < a));
}

// FlushDenormals: on while it lives, the earlier mode back after it, per thread; a product
// below 2^−126 is 0 under it and a denormal without it.
TEST(Simd, FlushDenormalsSetsAndRestoresTheModeOfItsThread) {
#if defined(__SSE__)
    const float tiny = 1e-20f;
    ASSERT_FALSE(simd::FlushDenormals::active());
    EXPECT_GT(multiplyAtRunTime(tiny, tiny), 0.0f);  // 1e-40, a denormal
    {
        const simd::FlushDenormals ftz;
        EXPECT_TRUE(simd::FlushDenormals::active());
        EXPECT_EQ(multiplyAtRunTime(tiny, tiny), 0.0f);
        EXPECT_EQ(multiplyAtRunTime(1e-40f, 1.0f), 0.0f);  // DAZ: the input reads as 0
        {
            const simd::FlushDenormals nested;
            EXPECT_TRUE(simd::FlushDenormals::active());
        }
        EXPECT_TRUE(simd::FlushDenormals::active());  // the outer guard's mode is back
        const simd::FlushDenormals off(false);
        EXPECT_TRUE(simd::FlushDenormals::active());
    }
    EXPECT_FALSE(simd::FlushDenormals::active());
    EXPECT_GT(multiplyAtRunTime(tiny, tiny), 0.0f);
    // Another thread's guard is that thread's alone (a new thread starts with its creator's
    // mode, which is why pool workers take the guard themselves).
    bool otherThread = false;
    std::thread([&] {
        const simd::FlushDenormals ftz;
        otherThread = simd::FlushDenormals::active();
    }).join();
    EXPECT_TRUE(otherThread);
    EXPECT_FALSE(simd::FlushDenormals::active());
    {
        const simd::FlushDenormals off(false);
        EXPECT_FALSE(simd::FlushDenormals::active());
    }
#else
    GTEST_SKIP() << "no SSE: the guard does nothing";
#endif
}
