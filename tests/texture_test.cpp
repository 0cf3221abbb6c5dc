// Texture sampling and mapping functions (src/shading/texture_sampler.h, texture_mapping.h):
// mip chains with known averages, known answers of nearest/bilinear/trilinear filtering, wrap
// modes, the v flip, LOD selection, aliasing under minification, mapping functions at known
// points, seams and poles, and SIMD lanes against the scalar instance and the references.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <random>

#include "shading/texture_mapping.h"
#include "shading/texture_sampler.h"

namespace lucerna::shading {
namespace {

using simd::FloatL;
using simd::kLanes;

Image makeImage(int w, int h, const std::function<Vec4f(int, int)>& texel) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.at(x, y) = texel(x, y);
    return img;
}

Image randomImage(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    return makeImage(w, h, [&](int, int) { return Vec4f(d(rng), d(rng), d(rng), d(rng)); });
}

Vec4f gray(float r) {
    return {r, r, r, 1};
}

Vec4f toVec(const RgbaT<float>& c) {
    return {c.r, c.g, c.b, c.a};
}
Vec4f laneOf(const RgbaT<FloatL>& c, int i) {
    return {c.r[i], c.g[i], c.b[i], c.a[i]};
}

float maxDiff(Vec4f a, Vec4f b) {
    float m = 0;
    for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(a[c] - b[c]));
    return m;
}

double levelMean(const MipTexture& t, int level, int channel) {
    double sum = 0;
    for (int y = 0; y < t.height(level); ++y)
        for (int x = 0; x < t.width(level); ++x) sum += t.texel(level, x, y)[channel];
    return sum / (double(t.width(level)) * t.height(level));
}

// ---------------------------------------------------------------------------------------------
// Mip chain

TEST(MipChain, PowerOfTwoLevelsAreExactAverages) {
    // Image row 0 is the top; texel row 0 of the chain is the bottom.
    const MipTexture tex(makeImage(4, 4, [](int x, int y) { return gray(float(x + 4 * y)); }));
    ASSERT_EQ(tex.levels(), 3);
    EXPECT_EQ(tex.width(1), 2);
    EXPECT_EQ(tex.height(2), 1);
    EXPECT_EQ(tex.texel(0, 0, 0).x, 12.0f);  // bottom-left texel = image (0, 3)
    EXPECT_EQ(tex.texel(0, 3, 3).x, 3.0f);   // top-right texel = image (3, 0)
    EXPECT_EQ(tex.texel(1, 0, 0).x, 10.5f);  // image rows 2–3, columns 0–1: 8, 9, 12, 13
    EXPECT_EQ(tex.texel(1, 1, 0).x, 12.5f);  // 10, 11, 14, 15
    EXPECT_EQ(tex.texel(1, 0, 1).x, 2.5f);   // 0, 1, 4, 5
    EXPECT_EQ(tex.texel(1, 1, 1).x, 4.5f);   // 2, 3, 6, 7
    EXPECT_EQ(tex.texel(2, 0, 0).x, 7.5f);   // the mean of 0 … 15
    EXPECT_EQ(tex.texel(2, 0, 0).w, 1.0f);
    EXPECT_EQ(tex.bytes(), (16u + 4u + 1u) * sizeof(Vec4f));
}

TEST(MipChain, OddSizesUseTheExactBoxFilter) {
    // 5 → 2: weights (2/5, 2/5, 1/5) and (1/5, 2/5, 2/5); a clamped 2-tap filter would give
    // 0.5 and 2.5, dropping texel 4.
    const MipTexture row(makeImage(5, 1, [](int x, int) { return gray(float(x)); }));
    ASSERT_EQ(row.levels(), 3);
    ASSERT_EQ(row.width(1), 2);
    EXPECT_NEAR(row.texel(1, 0, 0).x, 0.8f, 1e-6f);
    EXPECT_NEAR(row.texel(1, 1, 0).x, 3.2f, 1e-6f);
    EXPECT_NEAR(row.texel(2, 0, 0).x, 2.0f, 1e-6f);

    // 3×3 → 1×1 is the plain mean of nine texels.
    const MipTexture square(
        makeImage(3, 3, [](int x, int y) { return gray(float(x * x + 3 * y)); }));
    ASSERT_EQ(square.levels(), 2);
    EXPECT_NEAR(square.texel(1, 0, 0).x, (0 + 1 + 4 + 3 + 4 + 7 + 6 + 7 + 10) / 9.0f, 1e-6f);

    // 37×13: sizes ⌊w/2⌋ × ⌊h/2⌋ down to 1×1, and every level keeps the mean of level 0.
    const MipTexture tex(randomImage(37, 13, 7));
    const int widths[] = {37, 18, 9, 4, 2, 1}, heights[] = {13, 6, 3, 1, 1, 1};
    ASSERT_EQ(tex.levels(), 6);
    for (int k = 0; k < 6; ++k) {
        EXPECT_EQ(tex.width(k), widths[k]);
        EXPECT_EQ(tex.height(k), heights[k]);
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(levelMean(tex, k, c), levelMean(tex, 0, c), 2e-6) << "level " << k;
    }
}

TEST(MipChain, OneByNHalvesOnlyTheLongAxis) {
    const MipTexture tex(makeImage(1, 8, [](int, int y) { return gray(float(7 - y)); }));
    ASSERT_EQ(tex.levels(), 4);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(tex.width(k), 1);
    EXPECT_EQ(tex.height(3), 1);
    // Texel rows count from the bottom: row t holds value t.
    EXPECT_EQ(tex.texel(1, 0, 0).x, 0.5f);
    EXPECT_EQ(tex.texel(1, 0, 3).x, 6.5f);
    EXPECT_EQ(tex.texel(2, 0, 1).x, 5.5f);
    EXPECT_EQ(tex.texel(3, 0, 0).x, 3.5f);

    const MipTexture odd(randomImage(1, 7, 3));  // 7 → 3 → 1
    ASSERT_EQ(odd.levels(), 3);
    EXPECT_EQ(odd.height(1), 3);
    EXPECT_NEAR(levelMean(odd, 2, 0), levelMean(odd, 0, 0), 1e-6);
}

TEST(MipChain, EmptyImageIsOneWhiteTexel) {
    const MipTexture tex{Image()};
    ASSERT_EQ(tex.levels(), 1);
    EXPECT_EQ(tex.texel(0, 0, 0), Vec4f(1, 1, 1, 1));
    EXPECT_LT(
        maxDiff(toVec(tex.sampleTrilinear(0.3f, 0.7f, 1.0f, 0.0f, 0.0f, 1.0f, TextureWrap::Repeat)),
                Vec4f(1, 1, 1, 1)),
        1e-6f);
}

// ---------------------------------------------------------------------------------------------
// Nearest and bilinear

TEST(Sampling, KnownAnswersAtAndBetweenTexelCentres) {
    // 4×2 texture, texel (s, t) = 10·t + s (t from the bottom).
    const MipTexture tex(
        makeImage(4, 2, [](int x, int y) { return gray(float(10 * (1 - y) + x)); }));
    for (TextureWrap wrap : {TextureWrap::Repeat, TextureWrap::Clamp})
        for (int t = 0; t < 2; ++t)
            for (int s = 0; s < 4; ++s) {
                const float u = (s + 0.5f) / 4, v = (t + 0.5f) / 2;
                EXPECT_EQ(tex.sampleBilinear(0, u, v, wrap).r, float(10 * t + s));
                EXPECT_EQ(tex.sampleNearest(0, u, v, wrap).r, float(10 * t + s));
                EXPECT_EQ(tex.sampleNearest(0, u + 0.12f, v - 0.24f, wrap).r, float(10 * t + s));
            }
    // Halfway between texels 1 and 2 of the bottom row; a quarter of the way to the top row.
    EXPECT_FLOAT_EQ(tex.sampleBilinear(0, 0.5f, 0.25f, TextureWrap::Clamp).r, 1.5f);
    EXPECT_FLOAT_EQ(tex.sampleBilinear(0, 0.5f, 0.5f, TextureWrap::Clamp).r, 6.5f);
    EXPECT_FLOAT_EQ(tex.sampleBilinear(0, 0.375f + 0.0625f, 0.25f + 0.125f, TextureWrap::Clamp).r,
                    0.75f * 1.0f + 0.25f * 2.0f + 2.5f);
}

TEST(Sampling, RepeatAndClampAtAndBeyondTheEdges) {
    const MipTexture tex(makeImage(4, 1, [](int x, int) { return gray(float(x)); }));
    const auto bil = [&](float u, TextureWrap w) { return tex.sampleBilinear(0, u, 0.5f, w).r; };
    const auto nea = [&](float u, TextureWrap w) { return tex.sampleNearest(0, u, 0.5f, w).r; };
    constexpr TextureWrap R = TextureWrap::Repeat, C = TextureWrap::Clamp;
    // At the edge u = 0: Repeat blends the last and the first texel, Clamp holds the first.
    EXPECT_FLOAT_EQ(bil(0.0f, R), 1.5f);
    EXPECT_FLOAT_EQ(bil(0.0f, C), 0.0f);
    EXPECT_FLOAT_EQ(bil(1.0f, R), 1.5f);
    EXPECT_FLOAT_EQ(bil(1.0f, C), 3.0f);
    // Beyond the edges, including negative uv.
    EXPECT_FLOAT_EQ(bil(-0.125f, R), 3.0f);  // the centre of texel −1 = texel 3
    EXPECT_FLOAT_EQ(bil(-0.125f, C), 0.0f);
    EXPECT_FLOAT_EQ(bil(1.125f, R), 0.0f);
    EXPECT_FLOAT_EQ(bil(1.125f, C), 3.0f);
    EXPECT_FLOAT_EQ(bil(-2.375f, R), 2.0f);  // −2.375 ≡ 0.625, the centre of texel 2
    EXPECT_FLOAT_EQ(bil(-7.0f, C), 0.0f);
    EXPECT_FLOAT_EQ(bil(5.0f, C), 3.0f);
    EXPECT_FLOAT_EQ(nea(-0.1f, R), 3.0f);
    EXPECT_FLOAT_EQ(nea(-0.1f, C), 0.0f);
    EXPECT_FLOAT_EQ(nea(1.0f, R), 0.0f);
    EXPECT_FLOAT_EQ(nea(1.0f, C), 3.0f);
    EXPECT_FLOAT_EQ(nea(-3.6f, R), 1.0f);  // −3.6 ≡ 0.4 → texel 1
    EXPECT_FLOAT_EQ(nea(1e20f, R), 0.0f);  // huge uv are integers: texel 0
}

TEST(Sampling, VIsUpFromTheLowerLeft) {
    // Image row 0 (the top) red, row 1 (the bottom) green.
    const MipTexture tex(
        makeImage(1, 2, [](int, int y) { return y == 0 ? Vec4f(1, 0, 0, 1) : Vec4f(0, 1, 0, 1); }));
    for (TextureWrap wrap : {TextureWrap::Repeat, TextureWrap::Clamp}) {
        EXPECT_EQ(toVec(tex.sampleNearest(0, 0.5f, 0.25f, wrap)), Vec4f(0, 1, 0, 1));
        EXPECT_EQ(toVec(tex.sampleNearest(0, 0.5f, 0.75f, wrap)), Vec4f(1, 0, 0, 1));
        EXPECT_EQ(toVec(tex.sampleBilinear(0, 0.5f, 0.25f, wrap)), Vec4f(0, 1, 0, 1));
        EXPECT_EQ(toVec(tex.sampleBilinear(0, 0.5f, 0.75f, wrap)), Vec4f(1, 0, 0, 1));
    }
    EXPECT_EQ(toVec(tex.sampleBilinear(0, 0.5f, 0.0f, TextureWrap::Clamp)), Vec4f(0, 1, 0, 1));
    EXPECT_EQ(toVec(tex.sampleBilinear(0, 0.5f, 1.0f, TextureWrap::Clamp)), Vec4f(1, 0, 0, 1));
}

// ---------------------------------------------------------------------------------------------
// Trilinear

class Trilinear : public ::testing::Test {
protected:
    const MipTexture tex{randomImage(64, 64, 11)};  // 7 levels: 64 … 1
    static constexpr float kTexel = 1.0f / 64;
    RgbaT<float> tri(float u, float v, float dudx, float dvdx, float dudy, float dvdy) const {
        return tex.sampleTrilinear(u, v, dudx, dvdx, dudy, dvdy, TextureWrap::Repeat);
    }
    Vec4f bil(int level, float u, float v) const {
        return toVec(tex.sampleBilinear(level, u, v, TextureWrap::Repeat));
    }
};

TEST_F(Trilinear, OneTexelPerPixelIsLevelZero) {
    EXPECT_EQ(tex.lod(kTexel, 0.0f, 0.0f, kTexel), 0.0f);
    EXPECT_EQ(tex.lod(0.25f * kTexel, 0.0f, 0.0f, 0.1f * kTexel), 0.0f);  // magnification
    EXPECT_EQ(toVec(tri(0.3f, 0.6f, kTexel, 0, 0, kTexel)), bil(0, 0.3f, 0.6f));
}

TEST_F(Trilinear, TwoToTheKTexelsPerPixelIsLevelK) {
    for (int k = 0; k < tex.levels(); ++k) {
        const float d = std::ldexp(kTexel, k);
        EXPECT_EQ(tex.lod(d, 0.0f, 0.0f, d), float(k));
        EXPECT_EQ(tex.lod(0.0f, d, 0.0f, 0.0f), float(k));      // from ∂v/∂x alone
        EXPECT_EQ(tex.lod(0.5f * d, 0.0f, 0.0f, d), float(k));  // the larger of the two axes
        EXPECT_LT(maxDiff(toVec(tri(0.37f, 0.81f, d, 0, 0, d)), bil(k, 0.37f, 0.81f)), 1e-6f)
            << "k = " << k;
    }
    // Diagonal footprint: |(1, 1)|·2² texels → λ = 2 + ½.
    EXPECT_NEAR(tex.lod(4 * kTexel, 4 * kTexel, 0.0f, 0.0f), 2.5f, 1e-6f);
}

TEST_F(Trilinear, BlendsBetweenTheTwoNearestLevels) {
    for (float lambda : {0.5f, 2.25f, 4.75f}) {
        const float d = kTexel * std::exp2(lambda);
        EXPECT_NEAR(tex.lod(d, 0.0f, 0.0f, d), lambda, 1e-5f);
        const int k = int(lambda);
        const float t = lambda - float(k);
        const Vec4f expected = bil(k, 0.7f, 0.2f) * (1 - t) + bil(k + 1, 0.7f, 0.2f) * t;
        EXPECT_LT(maxDiff(toVec(tri(0.7f, 0.2f, d, 0, 0, d)), expected), 1e-5f) << lambda;
        // Not simply one of the levels.
        EXPECT_GT(maxDiff(toVec(tri(0.7f, 0.2f, d, 0, 0, d)), bil(k, 0.7f, 0.2f)), 1e-3f);
    }
}

TEST_F(Trilinear, LodBeyondTheChainIsClamped) {
    const float last = float(tex.levels() - 1);
    EXPECT_EQ(tex.lod(1000.0f, 0.0f, 0.0f, 1000.0f), last);
    EXPECT_EQ(tex.lod(INFINITY, 0.0f, 0.0f, 0.0f), last);
    EXPECT_EQ(tex.lod(NAN, NAN, NAN, NAN), last);
    const Vec4f mean = tex.texel(tex.levels() - 1, 0, 0);
    EXPECT_LT(maxDiff(toVec(tri(0.1f, 0.9f, 50.0f, 0, 0, 50.0f)), mean), 1e-6f);
    EXPECT_LT(maxDiff(toVec(tri(-3.7f, 12.2f, 1e9f, 1e9f, 1e9f, 1e9f)), mean), 1e-6f);
}

TEST(TrilinearAliasing, MinifiedCheckerAveragesToGrey) {
    // A 256² checker of one-texel cells: every level ≥ 1 is exactly 0.5.
    const MipTexture tex(
        makeImage(256, 256, [](int x, int y) { return gray(float((x + y) & 1)); }));
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> uv(-2.0f, 2.0f);
    for (float texelsPerPixel : {3.0f, 6.5f, 32.0f, 1000.0f}) {
        const float d = texelsPerPixel / 256;
        for (int i = 0; i < 64; ++i) {
            const FloatL u([&](auto) { return uv(rng); }), v([&](auto) { return uv(rng); });
            const RgbaT<FloatL> c = tex.sampleTrilinear(u, v, FloatL(d), FloatL(0.0f), FloatL(0.0f),
                                                        FloatL(d), TextureWrap::Repeat);
            for (int l = 0; l < kLanes; ++l) ASSERT_NEAR(c.r[l], 0.5f, 1e-6f) << texelsPerPixel;
        }
    }
    // Level 0 of the same texture aliases: nearest sampling at texel centres is black or white.
    float lo = 1, hi = 0;
    for (int i = 0; i < 64; ++i) {
        const float r =
            tex.sampleNearest(0, (float(i * 37 % 256) + 0.5f) / 256, 0.3f, TextureWrap::Repeat).r;
        lo = std::min(lo, r);
        hi = std::max(hi, r);
    }
    EXPECT_EQ(lo, 0.0f);
    EXPECT_EQ(hi, 1.0f);
}

TEST(Sampling, SlotScaleAndOffset) {
    TextureSlot slot;
    slot.scale = {2.0f, 3.0f};
    slot.offset = {0.25f, -0.5f};
    const UvT<float> uv = applySlot(slot, 0.5f, 0.5f);
    EXPECT_FLOAT_EQ(uv.u, 1.25f);
    EXPECT_FLOAT_EQ(uv.v, 1.0f);
    // The derivatives scale with the slot: scale 2 on a one-texel-per-pixel footprint is λ = 1.
    const MipTexture tex(randomImage(16, 16, 2));
    slot.scale = {2.0f, 2.0f};
    slot.offset = {0.0f, 0.0f};
    const float d = 1.0f / 16;
    const Vec4f viaSlot =
        toVec(sampleSlot(tex, slot, TextureFilter::Trilinear, 0.1f, 0.2f, d, 0.0f, 0.0f, d));
    const Vec4f direct = toVec(tex.sampleBilinear(1, 0.2f, 0.4f, TextureWrap::Repeat));
    EXPECT_LT(maxDiff(viaSlot, direct), 1e-6f);
    slot.wrap = TextureWrap::Clamp;
    EXPECT_EQ(toVec(sampleSlot(tex, slot, TextureFilter::Nearest, 0.9f, 0.9f, d, 0.0f, 0.0f, d)),
              tex.texel(0, 15, 15));
}

// ---------------------------------------------------------------------------------------------
// SIMD lanes against the scalar instance (1e-5: the same operations, but the compiler may
// contract u·w − ½ into an FMA in one instance and not the other, moving the bilinear weight
// by an ulp of u·w) and the double-precision references (2e-5 absolute, colours in [0, 1],
// |uv| ≤ 3). The largest differences seen are printed.

TEST(SamplingLanes, EveryLaneMatchesScalarAndReference) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> uvDist(-3.0f, 3.0f), logDist(-4.0f, 4.0f);
    float laneErr = 0, refErr = 0;
    for (const auto& [w, h] : {std::pair{37, 20}, std::pair{64, 32}, std::pair{1, 9}}) {
        const MipTexture tex(randomImage(w, h, uint32_t(w * 100 + h)));
        for (TextureWrap wrap : {TextureWrap::Repeat, TextureWrap::Clamp})
            for (int iter = 0; iter < 200; ++iter) {
                float u[kLanes], v[kLanes], dd[4][kLanes];
                for (int l = 0; l < kLanes; ++l) {
                    u[l] = uvDist(rng);
                    v[l] = uvDist(rng);
                    for (auto& d : dd) d[l] = std::exp2(logDist(rng)) / float(w);
                }
                const FloatL uL([&](auto i) { return u[i]; }), vL([&](auto i) { return v[i]; });
                FloatL dL[4];
                for (int k = 0; k < 4; ++k) dL[k] = FloatL([&](auto i) { return dd[k][i]; });
                const int level = iter % tex.levels();
                const RgbaT<FloatL> n = tex.sampleNearest(level, uL, vL, wrap);
                const RgbaT<FloatL> b = tex.sampleBilinear(level, uL, vL, wrap);
                const RgbaT<FloatL> t =
                    tex.sampleTrilinear(uL, vL, dL[0], dL[1], dL[2], dL[3], wrap);
                const FloatL lodL = tex.lod(dL[0], dL[1], dL[2], dL[3]);
                for (int l = 0; l < kLanes; ++l) {
                    const Vec4f ns = toVec(tex.sampleNearest(level, u[l], v[l], wrap));
                    const Vec4f bs = toVec(tex.sampleBilinear(level, u[l], v[l], wrap));
                    const Vec4f ts = toVec(tex.sampleTrilinear(u[l], v[l], dd[0][l], dd[1][l],
                                                               dd[2][l], dd[3][l], wrap));
                    ASSERT_EQ(laneOf(n, l), ns) << "lane " << l;
                    ASSERT_LT(maxDiff(laneOf(b, l), bs), 1e-5f) << "lane " << l;
                    ASSERT_LT(maxDiff(laneOf(t, l), ts), 1e-5f) << "lane " << l;
                    laneErr =
                        std::max({laneErr, maxDiff(laneOf(b, l), bs), maxDiff(laneOf(t, l), ts)});
                    refErr = std::max(
                        {refErr, maxDiff(bs, referenceBilinear(tex, level, u[l], v[l], wrap)),
                         maxDiff(ts, referenceTrilinear(tex, u[l], v[l], dd[0][l], dd[1][l],
                                                        dd[2][l], dd[3][l], wrap))});
                    ASSERT_NEAR(lodL[l], referenceLod(tex, dd[0][l], dd[1][l], dd[2][l], dd[3][l]),
                                1e-5);
                    ASSERT_LT(maxDiff(bs, referenceBilinear(tex, level, u[l], v[l], wrap)), 2e-5f)
                        << "u " << u[l] << " v " << v[l];
                    ASSERT_LT(maxDiff(ts, referenceTrilinear(tex, u[l], v[l], dd[0][l], dd[1][l],
                                                             dd[2][l], dd[3][l], wrap)),
                              2e-5f);
                    // Nearest is discontinuous: compare away from texel borders only.
                    const double fs = double(u[l]) * tex.width(level),
                                 ft = double(v[l]) * tex.height(level);
                    if (std::abs(fs - std::round(fs)) > 1e-3 &&
                        std::abs(ft - std::round(ft)) > 1e-3) {
                        ASSERT_EQ(ns, referenceNearest(tex, level, u[l], v[l], wrap));
                    }
                }
            }
    }
    std::printf("max |lanes - scalar| = %.3g, max |scalar - reference| = %.3g\n", laneErr, refErr);
}

TEST(SamplingLanes, NonFiniteInputsGiveFiniteColours) {
    const MipTexture tex(randomImage(8, 8, 9));
    const float bad[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 0.0f, -0.0f, 1e-40f};
    for (float a : bad)
        for (float b : bad)
            for (TextureWrap wrap : {TextureWrap::Repeat, TextureWrap::Clamp}) {
                const Vec4f c[] = {toVec(tex.sampleNearest(0, a, b, wrap)),
                                   toVec(tex.sampleBilinear(2, a, b, wrap)),
                                   toVec(tex.sampleTrilinear(a, b, a, b, b, a, wrap))};
                for (const Vec4f& x : c)
                    for (int ch = 0; ch < 4; ++ch)
                        ASSERT_TRUE(std::isfinite(x[ch])) << a << " " << b;
            }
}

// ---------------------------------------------------------------------------------------------
// Mapping functions

const Bounds3f kCube{Vec3f(-1.0f), Vec3f(1.0f)};

template <class Map>
UvT<float> at(Map map, Vec3f p, Vec3f n = {0, 1, 0}, const Bounds3f& b = kCube) {
    return map(Vec3T<float>{p.x, p.y, p.z}, Vec3T<float>{n.x, n.y, n.z}, b);
}
const auto planar = [](const auto& p, const auto& n, const Bounds3f& b) {
    return planarMapping(p, n, b);
};
const auto cylindrical = [](const auto& p, const auto& n, const Bounds3f& b) {
    return cylindricalMapping(p, n, b);
};
const auto spherical = [](const auto& p, const auto& n, const Bounds3f& b) {
    return sphericalMapping(p, n, b);
};
const auto box = [](const auto& p, const auto& n, const Bounds3f& b) {
    return boxMapping(p, n, b);
};

::testing::AssertionResult uvNear(const UvT<float>& uv, float u, float v) {
    if (std::abs(uv.u - u) <= 2e-6f && std::abs(uv.v - v) <= 2e-6f)
        return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "(" << uv.u << ", " << uv.v << ") instead of (" << u << ", " << v << ")";
}

TEST(Mapping, PlanarProjectsOntoXzSeenFromAbove) {
    EXPECT_TRUE(uvNear(at(planar, {-1, 0, 1}), 0.0f, 0.0f));  // near left corner: uv origin
    EXPECT_TRUE(uvNear(at(planar, {1, 0, -1}), 1.0f, 1.0f));
    EXPECT_TRUE(uvNear(at(planar, {0, 0.7f, 0}), 0.5f, 0.5f));  // y does not matter
    EXPECT_TRUE(uvNear(at(planar, {0.5f, -1, 0}), 0.75f, 0.5f));
    const Bounds3f wide{{0, 0, 0}, {4, 1, 2}};
    EXPECT_TRUE(uvNear(at(planar, {1, 0, 0.5f}, {0, 1, 0}, wide), 0.25f, 0.75f));
}

TEST(Mapping, CylindricalAboutY) {
    EXPECT_TRUE(uvNear(at(cylindrical, {0, -1, 1}), 0.5f, 0.0f));   // front, bottom
    EXPECT_TRUE(uvNear(at(cylindrical, {1, 1, 0}), 0.75f, 1.0f));   // +x side, top
    EXPECT_TRUE(uvNear(at(cylindrical, {-1, 0, 0}), 0.25f, 0.5f));  // −x side
    EXPECT_TRUE(uvNear(at(cylindrical, {0.7f, 0, 0.7f}), 0.625f, 0.5f));
    // The seam behind: just to the −x side u → 0, just to the +x side u → 1.
    EXPECT_NEAR(at(cylindrical, {-1e-3f, 0, -1}).u, 0.0f, 1e-3f);
    EXPECT_NEAR(at(cylindrical, {1e-3f, 0, -1}).u, 1.0f, 1e-3f);
    EXPECT_NEAR(seamDerivative(0.9995f - 0.0003f), -0.0008f, 1e-6f);
    EXPECT_NEAR(seamDerivative(0.01f), 0.01f, 1e-7f);
}

TEST(Mapping, SphericalAzimuthAndPolarAngle) {
    EXPECT_TRUE(uvNear(at(spherical, {0, 0, 1}), 0.5f, 0.5f));  // equator, front
    EXPECT_TRUE(uvNear(at(spherical, {1, 0, 0}), 0.75f, 0.5f));
    EXPECT_TRUE(uvNear(at(spherical, {0, 1, 0}), 0.5f, 1.0f));         // north pole
    EXPECT_TRUE(uvNear(at(spherical, {0, -1, 0}), 0.5f, 0.0f));        // south pole
    EXPECT_TRUE(uvNear(at(spherical, {0, 0.5f, 0.5f}), 0.5f, 0.75f));  // 45° above the equator
    // An ellipsoid's bounds normalise it to the sphere.
    const Bounds3f tall{{-1, -4, -1}, {1, 4, 1}};
    EXPECT_TRUE(uvNear(at(spherical, {0, 2, 0.5f}, {0, 1, 0}, tall), 0.5f, 0.75f));
}

TEST(Mapping, BoxPicksTheDominantNormalAxis) {
    EXPECT_TRUE(
        uvNear(at(box, {1, -1, 1}, {1, 0, 0}), 0.0f, 0.0f));  // +x seen from +x: −z is right
    EXPECT_TRUE(uvNear(at(box, {1, 1, -1}, {1, 0, 0}), 1.0f, 1.0f));
    EXPECT_TRUE(uvNear(at(box, {-1, -1, -1}, {-1, 0, 0}), 0.0f, 0.0f));
    EXPECT_TRUE(uvNear(at(box, {-1, -1, 1}, {0, 0, 1}), 0.0f, 0.0f));   // +z: x right, y up
    EXPECT_TRUE(uvNear(at(box, {1, -1, -1}, {0, 0, -1}), 0.0f, 0.0f));  // −z: −x right
    EXPECT_TRUE(uvNear(at(box, {-1, 1, 1}, {0, 1, 0}), 0.0f, 0.0f));    // +y = planar
    EXPECT_TRUE(uvNear(at(box, {-1, -1, -1}, {0, -1, 0}), 0.0f, 0.0f));
    EXPECT_TRUE(uvNear(at(box, {0.5f, 0.2f, 0}, {0.3f, -0.2f, 0.9f}), 0.75f, 0.6f));  // z dominates
    // Ties go to x, then y; a zero normal picks +x.
    EXPECT_TRUE(uvNear(at(box, {0, 0.5f, 0.5f}, {1, 1, 1}), 0.25f, 0.75f));
    EXPECT_TRUE(uvNear(at(box, {0, 0.5f, 0.5f}, {0, 1, 1}), 0.5f, 0.25f));
    EXPECT_TRUE(uvNear(at(box, {0, 0.5f, 0.5f}, {0, 0, 0}), 0.25f, 0.75f));
}

TEST(Mapping, SeamsPolesAndDegenerateBoundsAreFinite) {
    const Bounds3f flat{{-1, 0, -1}, {1, 0, 1}}, empty{}, point{Vec3f(2.0f), Vec3f(2.0f)};
    const Vec3f points[] = {{0, 0, 0},       {0, 1, 0},     {0, -1, 0},           {0, 0.3f, -1},
                            {-0.0f, 0, -1},  {0, 0, -0.0f}, {1e-30f, 0, -1e-30f}, {2, 2, 2},
                            {1e6f, -1e6f, 3}};
    const Vec3f normals[] = {{0, 0, 0}, {0, 1, 0}, {1e-40f, 0, 0}, {-1, -1, -1}};
    for (const Bounds3f& b : {kCube, flat, empty, point})
        for (Vec3f p : points)
            for (Vec3f n : normals)
                for (TextureMapping m : {TextureMapping::Planar, TextureMapping::Cylindrical,
                                         TextureMapping::Spherical, TextureMapping::Box}) {
                    const UvT<float> uv =
                        mapUv(m, Vec3T<float>{p.x, p.y, p.z}, Vec3T<float>{n.x, n.y, n.z}, b);
                    ASSERT_TRUE(std::isfinite(uv.u) && std::isfinite(uv.v))
                        << int(m) << " p " << p.x << "," << p.y << "," << p.z;
                }
    // On the axis and at the poles u is defined as ½.
    EXPECT_TRUE(uvNear(at(cylindrical, {0, 0.4f, 0}), 0.5f, 0.7f));
    EXPECT_TRUE(uvNear(at(spherical, {0, 0, 0}), 0.5f, 1.0f));
    EXPECT_TRUE(uvNear(at(cylindrical, {0.3f, 0, 0.3f}, {0, 1, 0}, flat), 0.625f, 0.0f));
}

TEST(Mapping, FastAtan2Accuracy) {
    double maxErr = 0;
    for (int i = 0; i < 4096; ++i)
        for (float r : {1e-6f, 1.0f, 3e5f}) {
            const double a = 2.0 * 3.14159265358979323846 * (i + 0.5) / 4096;
            const float y = float(r * std::sin(a)), x = float(r * std::cos(a));
            double d = std::abs(double(fastAtan2(y, x)) - std::atan2(double(y), double(x)));
            d = std::min(d, 2.0 * 3.14159265358979323846 - d);
            maxErr = std::max(maxErr, d);
        }
    EXPECT_LT(maxErr, 1e-5);
    EXPECT_EQ(fastAtan2(0.0f, 0.0f), 0.0f);
    EXPECT_EQ(fastAtan2(-0.0f, -0.0f), 0.0f);
    EXPECT_NEAR(fastAtan2(0.0f, -1.0f), 3.14159265f, 1e-6f);
    EXPECT_NEAR(fastAtan2(-1.0f, 0.0f), -1.5707963f, 1e-6f);
}

// Every lane against the scalar instance (identical operations: 1e-6) and the std::atan2
// reference (3e-6, u compared modulo 1 across the seam).
TEST(MappingLanes, EveryLaneMatchesScalarAndReference) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    const Bounds3f b{{-2, -1, -3}, {1, 2, 0.5f}};
    for (TextureMapping m : {TextureMapping::Planar, TextureMapping::Cylindrical,
                             TextureMapping::Spherical, TextureMapping::Box})
        for (int iter = 0; iter < 500; ++iter) {
            float p[3][kLanes], n[3][kLanes];
            for (int l = 0; l < kLanes; ++l)
                for (int k = 0; k < 3; ++k) {
                    p[k][l] = b.lo[k] + (d(rng) * 0.5f + 0.5f) * (b.hi[k] - b.lo[k]);
                    n[k][l] = d(rng);
                }
            const auto lanesOf = [](const float(&a)[3][kLanes]) {
                return Vec3T<FloatL>{FloatL([&](auto i) { return a[0][i]; }),
                                     FloatL([&](auto i) { return a[1][i]; }),
                                     FloatL([&](auto i) { return a[2][i]; })};
            };
            const UvT<FloatL> uvL = mapUv(m, lanesOf(p), lanesOf(n), b);
            for (int l = 0; l < kLanes; ++l) {
                const UvT<float> s = mapUv(m, Vec3T<float>{p[0][l], p[1][l], p[2][l]},
                                           Vec3T<float>{n[0][l], n[1][l], n[2][l]}, b);
                ASSERT_NEAR(uvL.u[l], s.u, 1e-6f);
                ASSERT_NEAR(uvL.v[l], s.v, 1e-6f);
                if (m == TextureMapping::Cylindrical || m == TextureMapping::Spherical) {
                    const UvT<float> r = referenceAngularMapping(m, {p[0][l], p[1][l], p[2][l]}, b);
                    const float du = std::abs(s.u - r.u);
                    ASSERT_LT(std::min(du, 1.0f - du), 3e-6f);
                    ASSERT_NEAR(s.v, r.v, 3e-6f);
                }
            }
        }
}

// ---------------------------------------------------------------------------------------------
// 8-bit textures: level 0 kept as bytes and decoded through a table at sampling must give the
// floats a decoder that decoded on load would have stored, bit for bit, on every level and for
// every filter, wrap and lane. The oracle decodes with the formula itself (b / 255, then
// srgbToLinear), not with the table.

namespace bytes8 {

struct Bytes {
    int w, h;
    std::vector<uint8_t> topDown;  // RGBA, row 0 at the top, as a file holds them
};

Bytes randomBytes(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    Bytes b{w, h, std::vector<uint8_t>(size_t(w) * size_t(h) * 4)};
    for (uint8_t& v : b.topDown) v = uint8_t(rng() & 0xff);
    return b;
}

// The float image of the bytes, decoded on load (colour from sRGB when `srgb`; alpha linear).
Image decodedOnLoad(const Bytes& b, bool srgb) {
    Image img(b.w, b.h);
    for (int y = 0; y < b.h; ++y)
        for (int x = 0; x < b.w; ++x) {
            const uint8_t* p = b.topDown.data() + 4 * (size_t(y) * size_t(b.w) + size_t(x));
            Vec4f v;
            for (int c = 0; c < 4; ++c) {
                const float f = float(p[c]) / 255.0f;
                v[c] = srgb && c < 3 ? srgbToLinear(f) : f;
            }
            img.at(x, y) = v;
        }
    return img;
}

// The 8-bit texels, bottom row first, as the decoder keeps them.
TexelImage kept8(const Bytes& b, bool srgb) {
    auto* bottomUp = new uint8_t[b.topDown.size()];
    const size_t row = size_t(b.w) * 4;
    for (int y = 0; y < b.h; ++y)
        std::copy_n(b.topDown.data() + size_t(y) * row, row, bottomUp + size_t(b.h - 1 - y) * row);
    return TexelImage::fromRgba8(
        b.w, b.h, std::shared_ptr<const uint8_t>(bottomUp, [](const uint8_t* p) { delete[] p; }),
        srgb ? Encoding::Srgb : Encoding::Linear);
}

bool same(const Vec4f& a, const Vec4f& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace bytes8

TEST(EightBitTexture, SamplesEqualTheFloatChainBitForBit) {
    using namespace bytes8;
    const int sizes[][2] = {{1, 1}, {2, 2}, {5, 3}, {64, 64}, {37, 91}, {128, 1}, {1, 33}};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uv(-3.0f, 3.0f), deriv(-0.5f, 0.5f);
    std::uniform_real_distribution<float> expo(-12.0f, 2.0f);
    int64_t samples = 0;
    for (const auto& size : sizes)
        for (bool srgb : {true, false}) {
            const Bytes b = randomBytes(size[0], size[1], uint32_t(size[0] * 131 + size[1]));
            const MipTexture before(decodedOnLoad(b, srgb));
            const TexelImage texels = kept8(b, srgb);
            const MipTexture after(texels);
            ASSERT_EQ(before.levels(), after.levels());
            // Every texel of every level, and the image's own decoded view.
            for (int level = 0; level < before.levels(); ++level)
                for (int t = 0; t < before.height(level); ++t)
                    for (int s = 0; s < before.width(level); ++s)
                        ASSERT_TRUE(same(before.texel(level, s, t), after.texel(level, s, t)))
                            << size[0] << "x" << size[1] << " level " << level;
            const Image reference = decodedOnLoad(b, srgb);
            for (int y = 0; y < b.h; ++y)
                for (int x = 0; x < b.w; ++x)
                    ASSERT_TRUE(same(texels.texel(x, y), reference.at(x, y)));
            // Random coordinates, levels and derivatives, scalar and lanes, both wraps.
            for (TextureWrap wrap : {TextureWrap::Repeat, TextureWrap::Clamp})
                for (int i = 0; i < 400; ++i) {
                    alignas(64) float u[kLanes], v[kLanes], du[kLanes], dv[kLanes];
                    for (int l = 0; l < kLanes; ++l) {
                        u[l] = uv(rng);
                        v[l] = uv(rng);
                        const float scale = std::exp2(expo(rng));
                        du[l] = deriv(rng) * scale;
                        dv[l] = deriv(rng) * scale;
                    }
                    const int level = i % before.levels();
                    for (int l = 0; l < kLanes; ++l) {
                        ASSERT_TRUE(same(toVec(before.sampleNearest(level, u[l], v[l], wrap)),
                                         toVec(after.sampleNearest(level, u[l], v[l], wrap))));
                        ASSERT_TRUE(same(toVec(before.sampleBilinear(level, u[l], v[l], wrap)),
                                         toVec(after.sampleBilinear(level, u[l], v[l], wrap))));
                        ASSERT_TRUE(same(toVec(before.sampleTrilinear(u[l], v[l], du[l], dv[l],
                                                                      dv[l], du[l], wrap)),
                                         toVec(after.sampleTrilinear(u[l], v[l], du[l], dv[l],
                                                                     dv[l], du[l], wrap))));
                    }
                    const FloatL U = simd::load(u), V = simd::load(v);
                    const FloatL DU = simd::load(du), DV = simd::load(dv);
                    const RgbaT<FloatL> x = before.sampleTrilinear(U, V, DU, DV, DV, DU, wrap);
                    const RgbaT<FloatL> y = after.sampleTrilinear(U, V, DU, DV, DV, DU, wrap);
                    const RgbaT<FloatL> bx = before.sampleBilinear(level, U, V, wrap);
                    const RgbaT<FloatL> by = after.sampleBilinear(level, U, V, wrap);
                    for (int l = 0; l < kLanes; ++l) {
                        ASSERT_TRUE(same(laneOf(x, l), laneOf(y, l)));
                        ASSERT_TRUE(same(laneOf(bx, l), laneOf(by, l)));
                    }
                    samples += 4 * kLanes;
                }
        }
    EXPECT_GT(samples, 100000);
}

TEST(EightBitTexture, TakesAQuarterOfTheFloatImageAndChain) {
    // 1024²: a float image (16 MiB) and an all-float chain (21.3 MiB) against the 8-bit texels
    // (4 MiB, level 0 of the chain as well) and the float levels 1 … (5.3 MiB).
    const bytes8::Bytes b = bytes8::randomBytes(1024, 1024, 3);
    const Image floats = bytes8::decodedOnLoad(b, true);
    const MipTexture before(floats);
    const TexelImage texels = bytes8::kept8(b, true);
    const MipTexture after(texels);
    const double old = double(floats.pixels().size() * sizeof(Vec4f) + before.bytes());
    const double now = double(texels.memoryBytes() + after.bytes());
    EXPECT_NEAR(now / old, 0.25, 1e-3) << now << " / " << old;
    EXPECT_EQ(after.bytes(), MipTexture::chainBytes(1024, 1024, true));
    EXPECT_EQ(before.bytes(), MipTexture::chainBytes(1024, 1024, false));
    std::printf("8-bit texture 1024²: %.0f bytes against %.0f (ratio %.4f)\n", now, old, now / old);
}

}  // namespace
}  // namespace lucerna::shading
