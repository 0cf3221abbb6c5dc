// Fog factors and tone mapping (src/shading/fog.h, src/shading/tonemap.h): every fog mode against
// its closed form and OpenGL 2.1 §3.10, clamping, the degenerate parameters the header
// documents, plane vs radial distance, the colour blend, the lane exp's accuracy, lanes against
// the scalar reference in every lane, the tone-map curves, exposure, names, and no NaN.
//
// Tolerances: the lane exp has relative error ≤ 1e-6 against double exp (ExpPolynomialAccuracy);
// lane fog factors agree with the std::exp reference within 2e-6·f + 1e-7 (both exps' errors);
// lane tone maps agree with the scalar instance within 1e-6·v + 1e-7 (same arithmetic, only FMA
// contraction may differ).
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "core/aligned.h"
#include "core/rng.h"
#include "shading/fog.h"
#include "shading/tonemap.h"
#include "support/test_util.h"

using namespace lucerna;
using namespace lucerna::shading;
using simd::FloatL;
using simd::kLanes;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Fog makeFog(Fog::Mode mode, float start = 0.0f, float end = 100.0f, float density = 0.02f) {
    Fog fog;
    fog.mode = mode;
    fog.start = start;
    fog.end = end;
    fog.density = density;
    return fog;
}

// OpenGL 2.1 §3.10, eqs. 3.24–3.26, in double, clamped: the oracle for the closed forms.
double openglFog(const Fog& fog, double c) {
    double f = 1.0;
    switch (fog.mode) {
        case Fog::Mode::None:
            return 1.0;
        case Fog::Mode::Linear:
            f = (fog.end - c) / (double(fog.end) - fog.start);
            break;
        case Fog::Mode::Exponential:
            f = std::exp(-double(fog.density) * c);
            break;
        case Fog::Mode::Exponential2: {
            const double dc = double(fog.density) * c;
            f = std::exp(-dc * dc);
            break;
        }
    }
    return std::clamp(f, 0.0, 1.0);
}

FloatL lanesOf(const std::vector<float>& v, size_t first) {
    return FloatL([&](auto i) { return v[first + size_t(i)]; });
}

bool inUnit(float f) {
    return std::isfinite(f) && f >= 0.0f && f <= 1.0f;
}

const std::vector<Fog::Mode> kModes = {Fog::Mode::None, Fog::Mode::Linear, Fog::Mode::Exponential,
                                       Fog::Mode::Exponential2};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Fog factors

TEST(Fog, NoneIsOne) {
    const Fog fog = makeFog(Fog::Mode::None);
    for (float z : {0.0f, 1.0f, 50.0f, 1e30f, kInf, -5.0f}) EXPECT_EQ(fogFactor(fog, z), 1.0f) << z;
}

TEST(Fog, LinearMatchesClosedFormAndOpenGL) {
    const Fog fog = makeFog(Fog::Mode::Linear, 10.0f, 50.0f);
    for (float z : {10.0f, 12.5f, 20.0f, 30.0f, 42.0f, 50.0f}) {
        const double closed = (50.0 - z) / (50.0 - 10.0);
        EXPECT_NEAR(fogFactorReference(fog, z), closed, 1e-7) << z;
        EXPECT_NEAR(fogFactor(fog, z), openglFog(fog, z), 1e-7) << z;
    }
    EXPECT_EQ(fogFactor(fog, 30.0f), 0.5f);
    EXPECT_EQ(fogFactor(fog, 10.0f), 1.0f);
    EXPECT_EQ(fogFactor(fog, 50.0f), 0.0f);
}

TEST(Fog, LinearClampsBelowStartAndBeyondEnd) {
    const Fog fog = makeFog(Fog::Mode::Linear, 10.0f, 50.0f);
    for (float z : {0.0f, 5.0f, 9.999f}) EXPECT_EQ(fogFactor(fog, z), 1.0f) << z;
    for (float z : {50.001f, 80.0f, 1e30f, kInf}) EXPECT_EQ(fogFactor(fog, z), 0.0f) << z;
    // A negative start: at the eye f = end / (end − start) < 1, as OpenGL computes.
    const Fog early = makeFog(Fog::Mode::Linear, -10.0f, 10.0f);
    EXPECT_FLOAT_EQ(fogFactor(early, 0.0f), 0.5f);
}

TEST(Fog, LinearStartEqualsEndIsAStepAtStart) {
    const Fog fog = makeFog(Fog::Mode::Linear, 20.0f, 20.0f);
    EXPECT_EQ(fogFactor(fog, 0.0f), 1.0f);
    EXPECT_EQ(fogFactor(fog, 19.99f), 1.0f);
    EXPECT_EQ(fogFactor(fog, 20.0f), 0.0f);
    EXPECT_EQ(fogFactor(fog, 100.0f), 0.0f);
    // A reversed range is the same step at start (documented choice).
    const Fog reversed = makeFog(Fog::Mode::Linear, 30.0f, 10.0f);
    EXPECT_EQ(fogFactor(reversed, 20.0f), 1.0f);
    EXPECT_EQ(fogFactor(reversed, 30.0f), 0.0f);
    // The lanes take the same step.
    const FloatL z([](auto i) { return float(int(i)) * 3.0f; });  // 0, 3, ..., 45
    const FloatL f = fogFactor(fog, z);
    for (int i = 0; i < kLanes; ++i) EXPECT_EQ(f[i], z[i] < 20.0f ? 1.0f : 0.0f) << i;
}

TEST(Fog, ExponentialKnownValues) {
    const Fog fog = makeFog(Fog::Mode::Exponential, 0, 0, 0.5f);
    EXPECT_EQ(fogFactor(fog, 0.0f), 1.0f);
    EXPECT_NEAR(fogFactor(fog, 2.0f), 0.36787944, 1e-7);  // e^−1
    EXPECT_NEAR(fogFactor(fog, 4.0f), 0.13533528, 1e-7);  // e^−2
    EXPECT_NEAR(fogFactor(fog, 1.3862944f), 0.5, 1e-7);   // ln 4 · 0.5 = ln 2
    for (float z : {0.1f, 1.0f, 7.5f, 30.0f})
        EXPECT_NEAR(fogFactor(fog, z), openglFog(fog, z), 1e-7) << z;
    EXPECT_EQ(fogFactor(fog, 1e30f), 0.0f);
}

TEST(Fog, ExponentialSquaredKnownValues) {
    const Fog fog = makeFog(Fog::Mode::Exponential2, 0, 0, 0.5f);
    EXPECT_EQ(fogFactor(fog, 0.0f), 1.0f);
    EXPECT_NEAR(fogFactor(fog, 2.0f), 0.36787944, 1e-7);   // e^−1
    EXPECT_NEAR(fogFactor(fog, 4.0f), 0.018315639, 1e-8);  // e^−4
    EXPECT_NEAR(fogFactor(fog, 1.6651092f), 0.5, 1e-7);    // (0.5z)² = ln 2
    for (float z : {0.1f, 1.0f, 3.3f, 6.0f})
        EXPECT_NEAR(fogFactor(fog, z), openglFog(fog, z), 1e-7) << z;
    EXPECT_EQ(fogFactor(fog, 1e20f), 0.0f);  // (d·z)² overflows to ∞: f = 0, not NaN
}

TEST(Fog, DensityZeroIsOneEverywhere) {
    for (Fog::Mode mode : {Fog::Mode::Exponential, Fog::Mode::Exponential2}) {
        const Fog fog = makeFog(mode, 0, 0, 0.0f);
        for (float z : {0.0f, 10.0f, 1e30f, kInf}) {
            EXPECT_EQ(fogFactor(fog, z), 1.0f) << z;
            EXPECT_EQ(fogFactor(fog, FloatL(z))[0], 1.0f) << z;
            EXPECT_EQ(fogFactorReference(fog, z), 1.0f) << z;
        }
        const Fog negative = makeFog(mode, 0, 0, -0.3f);
        EXPECT_EQ(fogFactor(negative, 10.0f), 1.0f);
    }
}

TEST(Fog, NegativeDistanceCountsAsTheEye) {
    for (Fog::Mode mode : kModes) {
        const Fog fog = makeFog(mode, 5.0f, 40.0f, 0.1f);
        for (float z : {-0.5f, -100.0f, -kInf, kNaN}) {
            EXPECT_EQ(fogFactor(fog, z), fogFactor(fog, 0.0f)) << int(mode) << " " << z;
            EXPECT_EQ(fogFactor(fog, FloatL(z))[3], fogFactor(fog, 0.0f)) << int(mode);
        }
    }
}

TEST(Fog, PlaneVersusRadialDistance) {
    Fog fog = makeFog(Fog::Mode::Linear, 0.0f, 20.0f);
    // On the axis both are the depth.
    fog.distance = Fog::Distance::Plane;
    EXPECT_EQ(fogDistance(fog, 0.0f, 0.0f, -8.0f), 8.0f);
    fog.distance = Fog::Distance::Radial;
    EXPECT_EQ(fogDistance(fog, 0.0f, 0.0f, -8.0f), 8.0f);
    // Off axis (3, 4, −12): plane 12, radial 13, so radial fog is denser.
    fog.distance = Fog::Distance::Plane;
    const float plane = fogDistance(fog, 3.0f, 4.0f, -12.0f);
    fog.distance = Fog::Distance::Radial;
    const float radial = fogDistance(fog, 3.0f, 4.0f, -12.0f);
    EXPECT_EQ(plane, 12.0f);
    EXPECT_FLOAT_EQ(radial, 13.0f);
    EXPECT_GT(radial, plane);
    EXPECT_LT(fogFactor(fog, radial), fogFactor(fog, plane));
    // Lanes: the same values per lane.
    const FloatL x([](auto i) { return float(int(i)) - 7.5f; });
    const FloatL y([](auto i) { return 0.25f * float(int(i)); });
    const FloatL z([](auto i) { return -1.0f - 2.0f * float(int(i)); });
    for (Fog::Distance d : {Fog::Distance::Plane, Fog::Distance::Radial}) {
        fog.distance = d;
        const FloatL dl = fogDistance(fog, x, y, z);
        for (int i = 0; i < kLanes; ++i) {
            EXPECT_FLOAT_EQ(dl[i], fogDistance(fog, x[i], y[i], z[i])) << i;
            if (d == Fog::Distance::Radial) {
                EXPECT_GE(dl[i], -z[i]) << i;
            }
        }
    }
}

TEST(Fog, ApplyFogBlend) {
    const Color3f surface{1.0f, 0.5f, 0.25f}, fogColour{0.2f, 0.4f, 0.8f};
    const Color3f at1 = applyFog(1.0f, surface, fogColour);
    const Color3f at0 = applyFog(0.0f, surface, fogColour);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(at1[c], surface[c]) << c;
        EXPECT_EQ(at0[c], fogColour[c]) << c;
    }
    test::expectNear(applyFog(0.5f, surface, fogColour), {0.6f, 0.45f, 0.525f}, 1e-7f);
    // Per channel in lanes.
    const FloatL f([](auto i) { return float(int(i)) / float(kLanes - 1); });
    const FloatL blended = applyFog(f, FloatL(1.0f), FloatL(0.2f));
    for (int i = 0; i < kLanes; ++i)
        EXPECT_NEAR(blended[i], f[i] * 1.0f + (1.0f - f[i]) * 0.2f, 1e-7f) << i;
    EXPECT_EQ(blended[0], 0.2f);
    EXPECT_EQ(blended[kLanes - 1], 1.0f);
}

TEST(Fog, ExpPolynomialAccuracy) {
    // Dense sweep of [−87.3, 88] against double exp, in lanes and as scalar instance.
    double maxRel = 0.0;
    float worstX = 0.0f;
    const int count = 400000;
    std::vector<float> xs(count);
    for (int i = 0; i < count; ++i) xs[i] = -87.3f + (88.0f + 87.3f) * float(i) / float(count - 1);
    for (int i = 0; i + kLanes <= count; i += kLanes) {
        const FloatL e = expPolynomial(lanesOf(xs, size_t(i)));
        for (int k = 0; k < kLanes; ++k) {
            const double ref = std::exp(double(xs[i + k]));
            const double rel = std::abs(double(e[k]) - ref) / ref;
            if (rel > maxRel) maxRel = rel, worstX = xs[i + k];
        }
    }
    for (float x : xs) {  // the scalar instance is the same arithmetic
        const double ref = std::exp(double(x));
        EXPECT_LE(std::abs(double(expPolynomial(x)) - ref) / ref, 1e-6) << x;
    }
    std::printf("expPolynomial: max relative error %.3g at x = %g\n", maxRel, worstX);
    EXPECT_LE(maxRel, 1e-6) << "at x = " << worstX;
    // Exact and edge values.
    EXPECT_EQ(expPolynomial(FloatL(0.0f))[0], 1.0f);
    EXPECT_EQ(expPolynomial(FloatL(-88.0f))[0], 0.0f);
    EXPECT_EQ(expPolynomial(FloatL(-kInf))[0], 0.0f);
    const float big = expPolynomial(FloatL(kInf))[0];
    EXPECT_TRUE(std::isfinite(big));
    EXPECT_NEAR(big / std::exp(88.0), 1.0, 1e-6);
    EXPECT_GE(expPolynomial(FloatL(kExpMin))[0], FLT_MIN * 0.999f);
}

TEST(Fog, LanesMatchScalarReference) {
    Rng rng(7);
    const int packs = 2000;
    for (Fog::Mode mode : kModes) {
        for (int trial = 0; trial < 8; ++trial) {
            Fog fog = makeFog(mode);
            fog.start = rng.uniform(-5.0f, 30.0f);
            fog.end = fog.start + rng.uniform(0.5f, 200.0f);
            fog.density = rng.uniform(0.0f, 0.3f);
            std::vector<float> z(size_t(packs) * kLanes);
            for (float& v : z) v = rng.uniform(-10.0f, 300.0f);
            for (int p = 0; p < packs; ++p) {
                const FloatL fl = fogFactor(fog, lanesOf(z, size_t(p) * kLanes));
                for (int i = 0; i < kLanes; ++i) {
                    const float zi = z[size_t(p) * kLanes + i];
                    const float ref = fogFactorReference(fog, zi);
                    ASSERT_FLOAT_EQ(fogFactor(fog, zi), ref) << int(mode) << " z " << zi;
                    ASSERT_NEAR(fl[i], ref, 2e-6f * ref + 1e-7f)
                        << "mode " << int(mode) << " lane " << i << " z " << zi;
                }
            }
        }
    }
}

TEST(Fog, NeverNaNOnDegenerateInput) {
    const std::vector<float> distances = {0.0f,  -0.0f, 1e-40f, 1.0f,  1e20f,
                                          3e38f, kInf,  -1.0f,  -kInf, kNaN};
    struct Params {
        float start, end, density;
    };
    const std::vector<Params> params = {
        {0, 100, 0.02f},   {20, 20, 0},        {30, 10, 1},      {-3e38f, 3e38f, 1e30f},
        {0, 1e-40f, kInf}, {kNaN, kNaN, kNaN}, {0, kInf, -kInf}, {-kInf, kInf, 1e-40f},
    };
    for (Fog::Mode mode : kModes) {
        for (const Params& p : params) {
            const Fog fog = makeFog(mode, p.start, p.end, p.density);
            for (float z : distances) {
                const float s = fogFactor(fog, z);
                const float r = fogFactorReference(fog, z);
                const float l = fogFactor(fog, FloatL(z))[kLanes - 1];
                EXPECT_TRUE(inUnit(s) && inUnit(r) && inUnit(l))
                    << "mode " << int(mode) << " start " << p.start << " end " << p.end
                    << " density " << p.density << " z " << z << ": " << s << " " << r << " " << l;
            }
        }
    }
    Fog radial;
    radial.distance = Fog::Distance::Radial;
    EXPECT_FALSE(std::isnan(fogDistance(radial, 3e38f, 3e38f, 3e38f)));  // ∞, then f = 0
}

TEST(Fog, Names) {
    for (const auto& [mode, name] : kFogModeNames) {
        EXPECT_EQ(parseEnum<Fog::Mode>(name), mode);
        EXPECT_STREQ(toString(mode), name);
    }
    for (const auto& [distance, name] : kFogDistanceNames) {
        EXPECT_EQ(parseEnum<Fog::Distance>(name), distance);
        EXPECT_STREQ(toString(distance), name);
    }
    EXPECT_EQ(test::errorOf([] { parseEnum<Fog::Mode>("fast"); }),
              "unknown fog mode 'fast', expected one of: none, linear, exp, exp2");
    EXPECT_EQ(test::errorOf([] { parseEnum<Fog::Distance>("eye"); }),
              "unknown fog distance 'eye', expected one of: plane, radial");
}

// ---------------------------------------------------------------------------------------------
// Tone mapping

TEST(ToneMap, ClampSaturates) {
    EXPECT_EQ(saturate(0.0f), 0.0f);
    EXPECT_EQ(saturate(0.25f), 0.25f);
    EXPECT_EQ(saturate(1.0f), 1.0f);
    EXPECT_EQ(saturate(7.0f), 1.0f);
    EXPECT_EQ(saturate(-2.0f), 0.0f);
    EXPECT_EQ(toneMap(ToneMap::Clamp, 3.0f, 1.0f), 1.0f);
}

TEST(ToneMap, ReinhardHalfAtOneAndMonotonic) {
    EXPECT_EQ(reinhard(0.0f), 0.0f);
    EXPECT_EQ(reinhard(1.0f), 0.5f);
    EXPECT_FLOAT_EQ(reinhard(3.0f), 0.75f);
    EXPECT_LT(reinhard(1e6f), 1.0f);
    float previous = -1.0f;
    for (int i = 0; i <= 100000; ++i) {
        const float x = 1e-4f * std::pow(1e8f, float(i) / 100000.0f);  // 1e-4 … 1e4
        const float v = reinhard(x);
        ASSERT_GE(v, previous) << x;
        ASSERT_LE(v, 1.0f) << x;
        previous = v;
    }
}

TEST(ToneMap, AcesKnownValuesAndMonotonic) {
    EXPECT_EQ(aces(0.0f), 0.0f);
    EXPECT_NEAR(aces(1.0f), 2.54 / 3.16, 1e-6);  // ≈ 0.8038
    EXPECT_NEAR(aces(0.18f), 0.18 * (2.51 * 0.18 + 0.03) / (0.18 * (2.43 * 0.18 + 0.59) + 0.14),
                1e-6);
    EXPECT_EQ(aces(10.0f), 1.0f);
    EXPECT_EQ(aces(1e6f), 1.0f);
    float previous = -1.0f;
    for (int i = 0; i <= 100000; ++i) {
        const float x = 1e-4f * std::pow(1e8f, float(i) / 100000.0f);
        const float v = aces(x);
        ASSERT_GE(v, previous) << x;
        ASSERT_LE(v, 1.0f) << x;
        previous = v;
    }
}

TEST(ToneMap, ExposureInStops) {
    EXPECT_EQ(exposureScale(0.0f), 1.0f);
    EXPECT_EQ(exposureScale(1.0f), 2.0f);
    EXPECT_EQ(exposureScale(-2.0f), 0.25f);
    EXPECT_EQ(exposureScale(kNaN), 1.0f);
    EXPECT_EQ(exposureScale(1000.0f), std::exp2(kMaxExposureStops));
    EXPECT_GT(exposureScale(-1000.0f), 0.0f);
    EXPECT_EQ(toneMap(ToneMap::Clamp, 0.25f, exposureScale(1.0f)), 0.5f);
    EXPECT_EQ(toneMap(ToneMap::Reinhard, 0.5f, exposureScale(1.0f)), 0.5f);
    EXPECT_EQ(toneMap(ToneMap::Aces, 2.0f, exposureScale(-1.0f)), aces(1.0f));
    const Color3f c = toneMap(ToneMap::Reinhard, Color3f{1.0f, 3.0f, 0.0f}, 1.0f);
    test::expectNear(c, {0.5f, 0.75f, 0.0f}, 1e-7f);
}

TEST(ToneMap, LanesMatchScalar) {
    Rng rng(11);
    for (ToneMap op : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces}) {
        for (int p = 0; p < 5000; ++p) {
            std::vector<float> x(kLanes);
            for (float& v : x) v = std::pow(10.0f, rng.uniform(-5.0f, 5.0f));
            const float exposure = exposureScale(rng.uniform(-4.0f, 4.0f));
            const FloatL l = toneMap(op, lanesOf(x, 0), FloatL(exposure));
            for (int i = 0; i < kLanes; ++i) {
                const float s = toneMap(op, x[size_t(i)], exposure);
                ASSERT_NEAR(l[i], s, 1e-6f * s + 1e-7f)
                    << toString(op) << " lane " << i << " x " << x[size_t(i)];
            }
        }
    }
}

TEST(ToneMap, NeverNaN) {
    for (ToneMap op : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces}) {
        for (float x : {0.0f, -0.0f, 1e-40f, 1e20f, FLT_MAX, kInf, -1.0f, -kInf, kNaN}) {
            for (float exposure : {1.0f, exposureScale(64.0f), exposureScale(-64.0f)}) {
                const float s = toneMap(op, x, exposure);
                const float l = toneMap(op, FloatL(x), FloatL(exposure))[5];
                EXPECT_TRUE(inUnit(s) && inUnit(l)) << toString(op) << " x " << x << " exposure "
                                                    << exposure << ": " << s << " " << l;
            }
        }
        EXPECT_EQ(toneMap(op, kInf, 1.0f), 1.0f) << toString(op);
        EXPECT_EQ(toneMap(op, -3.0f, 1.0f), 0.0f) << toString(op);
    }
}

TEST(ToneMap, PlanesAreTheCurvesAndNonFiniteValuesBecomeZeroAndAreCounted) {
    // A tile's four planes (toneMapPlanes, the resolve's filter): colours through the curve,
    // alpha unchanged; a NaN or inf anywhere in alpha becomes 0 and is counted, in the first
    // pack, the last, or none at all; colour planes never hold one (the curves sanitise).
    constexpr int kCount = 4 * kLanes;
    Rng rng(5);
    for (ToneMap op : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces})
        for (int bad : {-1, 0, 7, kCount - 1}) {
            // simd::load and store want aligned lanes.
            AlignedVector<float> in[4] = {
                AlignedVector<float>(kCount), AlignedVector<float>(kCount),
                AlignedVector<float>(kCount), AlignedVector<float>(kCount)};
            AlignedVector<float> out[4] = {in[0], in[1], in[2], in[3]};
            for (int c = 0; c < 4; ++c) {
                for (float& v : in[c]) v = rng.uniform(0.0f, 3.0f);
                std::fill(out[c].begin(), out[c].end(), -1.0f);
            }
            in[0][5] = kNaN;  // sanitised by the curve: 0, not counted
            in[1][6] = kInf;
            if (bad >= 0) {
                in[3][size_t(bad)] = bad % 2 ? kNaN : kInf;
                in[3][0] = -kInf;
            }
            const float* src[4] = {in[0].data(), in[1].data(), in[2].data(), in[3].data()};
            float* dst[4] = {out[0].data(), out[1].data(), out[2].data(), out[3].data()};
            const float exposure = exposureScale(0.5f);
            const size_t counted = toneMapPlanes(op, src, dst, kCount, exposure);
            EXPECT_EQ(counted, bad < 0 ? 0u : bad == 0 ? 1u : 2u) << toString(op) << " " << bad;
            for (int i = 0; i < kCount; ++i) {
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(out[c][size_t(i)], toneMap(op, in[c][size_t(i)], exposure))
                        << toString(op) << " plane " << c << " value " << i;
                const float a = in[3][size_t(i)];
                ASSERT_EQ(out[3][size_t(i)], std::isfinite(a) ? a : 0.0f) << "alpha " << i;
            }
        }
}

TEST(ToneMap, Names) {
    for (const auto& [op, name] :
         {std::pair{ToneMap::Clamp, "clamp"}, std::pair{ToneMap::Reinhard, "reinhard"},
          std::pair{ToneMap::Aces, "aces"}}) {
        EXPECT_EQ(parseEnum<ToneMap>(name), op);
        EXPECT_STREQ(toString(op), name);
    }
    EXPECT_EQ(test::errorOf([] { parseEnum<ToneMap>("filmic"); }),
              "unknown tone map 'filmic', expected one of: clamp, reinhard, aces");
}
