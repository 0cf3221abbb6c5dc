// The illumination kernel (src/shading): the lecture's examples, closed-form checks of every
// term, attenuation, range window and spot cones, fast pow accuracy, SIMD against the scalar
// reference for every lane and tail length, and no NaN/inf on degenerate input.
//
// Tolerance of lanes vs reference: |lanes − ref| ≤ 2e-4·|ref| + 1e-6 per channel (every term is
// a sum of non-negative contributions, so a relative bound on the sum is meaningful).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "shading/fast_math.h"
#include "shading/illumination.h"

using namespace lucerna;
using namespace lucerna::shading;
using simd::FloatL;
using simd::kLanes;

namespace {

constexpr float kRelTol = 2e-4f, kAbsTol = 1e-6f;

bool close(float a, float ref, float rel = kRelTol, float abs = kAbsTol) {
    return std::abs(a - ref) <= rel * std::abs(ref) + abs;
}
double errorOverTolerance(float a, float ref) {
    return std::abs(double(a) - ref) / (kRelTol * std::abs(double(ref)) + kAbsTol);
}

::testing::AssertionResult vecNear(Vec3f a, Vec3f b, float rel) {
    for (int c = 0; c < 3; ++c)
        if (!close(a[c], b[c], rel, 1e-7f))
            return ::testing::AssertionFailure()
                   << "channel " << c << ": " << a[c] << " vs " << b[c];
    return ::testing::AssertionSuccess();
}

SurfaceT<float> toLane(const SurfacePoint& p) {
    const auto v = [](Vec3f a) { return Vec3T<float>{a.x, a.y, a.z}; };
    return {v(p.position), v(p.normal),   v(p.view),     v(p.ambient),
            v(p.diffuse),  v(p.specular), v(p.emission), p.shininess};
}
SurfaceT<FloatL> broadcastPoint(const SurfacePoint& p) {
    const auto v = [](Vec3f a) { return broadcast<FloatL>(a); };
    return {v(p.position), v(p.normal),   v(p.view),     v(p.ambient),
            v(p.diffuse),  v(p.specular), v(p.emission), FloatL(p.shininess)};
}
Vec3f lane(const Vec3T<FloatL>& v, int i) {
    return {v.x[i], v.y[i], v.z[i]};
}

// Shades one point with the reference, the scalar instance of the generic code and the lanes
// (broadcast to every lane, both light loops), checks they agree, returns the reference.
ScalarTerms shadeAll(const SurfacePoint& p, std::span<const PreparedLight> lights,
                     SpecularModel model, Color3f sceneAmbient = Color3f{0.0f}) {
    const ScalarTerms ref = shadeScalar(p, sceneAmbient, lights, model);
    const ShadeTerms<float> s = shade(toLane(p), sceneAmbient, lights, model, true);
    EXPECT_TRUE(vecNear(toVec3f(s.ambient), ref.ambient, kRelTol));
    EXPECT_TRUE(vecNear(toVec3f(s.diffuse), ref.diffuse, kRelTol));
    EXPECT_TRUE(vecNear(toVec3f(s.specular), ref.specular, kRelTol));
    EXPECT_TRUE(vecNear(toVec3f(s.emission), ref.emission, kRelTol));
    for (LightLoop loop : {LightLoop::OneByOne, LightLoop::Interleaved4}) {
        const ShadeTerms<FloatL> l =
            shade(broadcastPoint(p), sceneAmbient, lights, model, simd::MaskL(true), loop);
        for (int i = 0; i < kLanes; i += 5)
            EXPECT_TRUE(vecNear(lane(l.total(), i), ref.total(), kRelTol));
    }
    return ref;
}

Light pointLight(Vec3f position, Color3f color, Attenuation::Model model = Attenuation::Model::None,
                 float range = INFINITY) {
    Light l;
    l.shape = PointLight{position};
    l.setColor(color);
    l.attenuation.model = model;
    l.attenuation.range = range;
    return l;
}
Light directionalLight(Vec3f direction, Color3f color) {
    Light l;
    l.shape = DirectionalLight{direction};
    l.setColor(color);
    return l;
}

// A point on the plane y = 0 facing up, looking from straight above.
SurfacePoint planePoint(Color3f diffuse, Color3f specular = Color3f{0.0f}, float shininess = 1) {
    SurfacePoint p;
    p.position = {0, 0, 0};
    p.normal = {0, 1, 0};
    p.view = {0, 1, 0};
    p.ambient = Color3f{0.0f};
    p.diffuse = diffuse;
    p.specular = specular;
    p.emission = Color3f{0.0f};
    p.shininess = shininess;
    return p;
}

std::vector<PreparedLight> prepare(std::initializer_list<Light> lights, int areaSamples = 0) {
    std::vector<Light> v(lights);
    return prepareLights(v, areaSamples);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The lecture's examples (ambient off, pure diffuse, light straight above).
TEST(Illumination, YellowLightOnBlueObjectIsBlack) {
    const auto lights = prepare({directionalLight({0, -1, 0}, {1, 1, 0})});
    const ScalarTerms t = shadeAll(planePoint({0, 0, 1}), lights, SpecularModel::Phong);
    EXPECT_EQ(t.total(), (Color3f{0, 0, 0}));
}

TEST(Illumination, YellowLightOnPurpleObjectIsRed) {
    const auto lights = prepare({directionalLight({0, -1, 0}, {1, 1, 0})});
    const ScalarTerms t = shadeAll(planePoint({1, 0, 1}), lights, SpecularModel::Phong);
    EXPECT_EQ(t.total(), (Color3f{1, 0, 0}));
}

// ---------------------------------------------------------------------------------------------
// Closed-form terms on a plane.
TEST(Illumination, DiffuseOfPointLightIsCosineTimesAttenuation) {
    // Light at (1, 2, 0) above p = 0: d² = 5, cos θ = 2/√5, inverse square 1/5.
    const auto lights =
        prepare({pointLight({1, 2, 0}, {0.5f, 1, 2}, Attenuation::Model::InverseSquare)});
    const Color3f mD{0.8f, 0.4f, 0.2f};
    const ScalarTerms t = shadeAll(planePoint(mD), lights, SpecularModel::Blinn);
    const float expected = (2 / std::sqrt(5.0f)) / 5;
    EXPECT_TRUE(vecNear(t.diffuse, (mD * Color3f{0.5f, 1, 2}) * expected, 1e-5f));
    EXPECT_EQ(t.specular, Color3f{0.0f});
}

TEST(Illumination, PhongAndBlinnSpecularWithKnownGeometry) {
    // l at 45° in the xy plane, v = n: r = (−1,1,0)/√2, so Phong v·r = 1/√2;
    // Blinn ĥ is 22.5° from n. h = 8: Phong (1/√2)^8 = 1/16, Blinn cos(22.5°)^8.
    const auto lights = prepare({directionalLight({-1, -1, 0}, {1, 1, 1})});
    const SurfacePoint p = planePoint(Color3f{0.0f}, {1, 0.5f, 0.25f}, 8);
    const ScalarTerms phong = shadeAll(p, lights, SpecularModel::Phong);
    const ScalarTerms blinn = shadeAll(p, lights, SpecularModel::Blinn);
    EXPECT_TRUE(vecNear(phong.specular, (Color3f{1, 0.5f, 0.25f} * (1.0f / 16)), 1e-5f));
    const float cb = std::pow(std::cos(radians(22.5f)), 8.0f);
    EXPECT_TRUE(vecNear(blinn.specular, (Color3f{1, 0.5f, 0.25f} * cb), 1e-5f));
    EXPECT_GT(blinn.specular.x, 5 * phong.specular.x);  // they differ here

    // v on the mirror direction: Phong gives the full highlight.
    SurfacePoint mirror = p;
    mirror.view = normalize(Vec3f{-1, 1, 0});
    EXPECT_TRUE(vecNear(shadeAll(mirror, lights, SpecularModel::Phong).specular,
                        (Color3f{1, 0.5f, 0.25f}), 1e-5f));
}

TEST(Illumination, PhongEqualsBlinnWhenViewLightAndNormalCoincide) {
    const auto lights = prepare({directionalLight({0, -1, 0}, {1, 1, 1})});
    const SurfacePoint p = planePoint({0.3f, 0.3f, 0.3f}, {1, 1, 1}, 50);
    const ScalarTerms phong = shadeAll(p, lights, SpecularModel::Phong);
    const ScalarTerms blinn = shadeAll(p, lights, SpecularModel::Blinn);
    EXPECT_TRUE(vecNear(phong.specular, (Color3f{1, 1, 1}), 1e-6f));
    EXPECT_TRUE(vecNear(blinn.specular, phong.specular, 1e-6f));
}

TEST(Illumination, AmbientAndEmission) {
    Light l = pointLight({0, 3, 0}, {1, 1, 1}, Attenuation::Model::InverseSquare);
    l.ambient = {0.9f, 0.6f, 0.3f};
    const auto lights = prepare({l});
    SurfacePoint p = planePoint(Color3f{0.0f});
    p.ambient = {0.5f, 1, 0.25f};
    p.emission = {0.1f, 0.2f, 0.3f};
    const Color3f sA{0.2f, 0.2f, 0.4f};
    const ScalarTerms t = shadeAll(p, lights, SpecularModel::Phong, sA);
    // sA⊗mA + att·lA⊗mA with att = 1/9; the per-light ambient ignores n·l (OpenGL §2.14.1).
    EXPECT_TRUE(vecNear(t.ambient, sA * p.ambient + (l.ambient * p.ambient) * (1.0f / 9), 1e-5f));
    EXPECT_EQ(t.emission, p.emission);
    EXPECT_EQ(t.diffuse, Color3f{0.0f});
}

// ---------------------------------------------------------------------------------------------
// Attenuation and range window (light straight above at height d: diffuse = mD·lD·att).
namespace {
float diffuseAtHeight(Light light, float d) {
    std::get<PointLight>(light.shape).position = {0, d, 0};
    const auto lights = prepare({light});
    return shadeAll(planePoint({1, 1, 1}), lights, SpecularModel::Blinn).diffuse.x;
}
}  // namespace

TEST(Illumination, AttenuationModelsAtChosenDistances) {
    Light none = pointLight({}, {1, 1, 1}, Attenuation::Model::None);
    Light inv = pointLight({}, {1, 1, 1}, Attenuation::Model::InverseSquare);
    Light poly = pointLight({}, {1, 1, 1}, Attenuation::Model::Polynomial);
    poly.attenuation.constant = 1, poly.attenuation.linear = 0.5f,
    poly.attenuation.quadratic = 0.25f;
    EXPECT_NEAR(diffuseAtHeight(none, 3), 1.0f, 1e-6f);
    EXPECT_NEAR(diffuseAtHeight(inv, 2), 0.25f, 1e-6f);
    EXPECT_NEAR(diffuseAtHeight(inv, 0.5f), 4.0f, 1e-5f);
    EXPECT_NEAR(diffuseAtHeight(poly, 2), 1.0f / 3, 1e-6f);  // 1/(1 + 1 + 1)
    EXPECT_NEAR(diffuseAtHeight(poly, 4), 1.0f / 7, 1e-6f);  // 1/(1 + 2 + 4)
    // Directional lights ignore attenuation.
    Light sun = directionalLight({0, -1, 0}, {1, 1, 1});
    sun.attenuation.model = Attenuation::Model::InverseSquare;
    sun.attenuation.range = 1;
    EXPECT_NEAR(shadeAll(planePoint({1, 1, 1}), prepare({sun}), SpecularModel::Blinn).diffuse.x, 1,
                1e-6f);
}

TEST(Illumination, RangeWindowReachesExactlyZero) {
    for (auto model : {Attenuation::Model::None, Attenuation::Model::InverseSquare,
                       Attenuation::Model::Polynomial}) {
        const Light l = pointLight({}, {1, 1, 1}, model, 10.0f);
        EXPECT_EQ(diffuseAtHeight(l, 10.0f), 0.0f);  // at the range
        EXPECT_EQ(diffuseAtHeight(l, 10.5f), 0.0f);  // beyond
        EXPECT_EQ(diffuseAtHeight(l, 1000.0f), 0.0f);
        EXPECT_GT(diffuseAtHeight(l, 9.99f), 0.0f);  // just inside
    }
    // Window value at d = range/2: (1 − 1/16)².
    EXPECT_NEAR(diffuseAtHeight(pointLight({}, {1, 1, 1}, Attenuation::Model::None, 10.0f), 5),
                (15.0f / 16) * (15.0f / 16), 1e-6f);
}

// ---------------------------------------------------------------------------------------------
// Spot cones: light at height 5 pointing down; the point sits at angle θ off the axis.
namespace {
float spotAt(const SpotLight& spot, float thetaDeg) {
    Light l;
    SpotLight s = spot;
    s.position = {0, 5, 0};
    s.direction = {0, -1, 0};
    l.shape = s;
    l.setColor({1, 1, 1});
    SurfacePoint p = planePoint({1, 1, 1});
    p.position = {5 * std::tan(radians(thetaDeg)), 0, 0};
    const float cosTheta = std::cos(radians(thetaDeg));
    return shadeAll(p, prepare({l}), SpecularModel::Phong).diffuse.x / cosTheta;  // ÷ n·l
}
}  // namespace

TEST(Illumination, OpenGLSpotInsideEdgeOutside) {
    SpotLight s;
    s.cone = SpotLight::Cone::OpenGL;
    s.cutoffDeg = 30;
    s.exponent = 2;
    EXPECT_NEAR(spotAt(s, 0), 1, 1e-5f);
    EXPECT_NEAR(spotAt(s, 20), std::pow(std::cos(radians(20.0f)), 2.0f), 1e-5f);
    EXPECT_NEAR(spotAt(s, 29.9f), std::pow(std::cos(radians(29.9f)), 2.0f), 1e-5f);  // edge, in
    EXPECT_EQ(spotAt(s, 30.1f), 0.0f);                                               // edge, out
    EXPECT_EQ(spotAt(s, 60), 0.0f);
    s.exponent = 0;  // hard cone of full intensity
    EXPECT_NEAR(spotAt(s, 25), 1, 1e-5f);
}

TEST(Illumination, SmoothSpotInsideEdgeOutside) {
    SpotLight s;
    s.cone = SpotLight::Cone::Smooth;
    s.innerDeg = 20;
    s.outerDeg = 40;
    const float ci = std::cos(radians(20.0f)), co = std::cos(radians(40.0f));
    EXPECT_NEAR(spotAt(s, 0), 1, 1e-5f);
    EXPECT_NEAR(spotAt(s, 19.9f), 1, 1e-5f);
    const float t = (std::cos(radians(30.0f)) - co) / (ci - co);
    EXPECT_NEAR(spotAt(s, 30), t * t, 1e-5f);
    const float tEdge = (std::cos(radians(39.95f)) - co) / (ci - co);  // ≈ 3e-3 near the edge
    EXPECT_NEAR(spotAt(s, 39.95f), tEdge * tEdge, 1e-6f);
    EXPECT_GT(spotAt(s, 39.5f), 0.0f);
    EXPECT_EQ(spotAt(s, 40.1f), 0.0f);
    EXPECT_EQ(spotAt(s, 70), 0.0f);
}

// ---------------------------------------------------------------------------------------------
TEST(Illumination, NoHighlightOnTheUnlitSide) {
    // Light below the plane (n·l < 0) with v on its mirror direction (Phong v·r = 1).
    const auto below = prepare({directionalLight(normalize(Vec3f{-1, 1, 0}), {1, 1, 1})});
    SurfacePoint p = planePoint({1, 1, 1}, {1, 1, 1}, 4);
    p.view = normalize(Vec3f{-1, -1, 0});
    const ScalarTerms phong = shadeAll(p, below, SpecularModel::Phong);
    EXPECT_EQ(phong.specular, Color3f{0.0f});
    EXPECT_EQ(phong.diffuse, Color3f{0.0f});
    // Blinn: l slightly below the horizon, v up, so n·ĥ > 0 but n·l < 0.
    const auto grazing = prepare({directionalLight(-normalize(Vec3f{1, -0.1f, 0}), {1, 1, 1})});
    p.view = {0, 1, 0};
    EXPECT_EQ(shadeAll(p, grazing, SpecularModel::Blinn).specular, Color3f{0.0f});
}

// ---------------------------------------------------------------------------------------------
// Area lights.
TEST(Illumination, AreaSamplesCarryThePowerOfTheLight) {
    Light l;
    AreaLight a;
    a.samples = 12;
    l.shape = a;
    l.setColor({1, 0.5f, 0.25f});
    l.intensity = 3;
    const auto samples = prepare({l});
    ASSERT_EQ(samples.size(), 12u);
    Color3f sum{0.0f};
    for (const PreparedLight& s : samples) sum += s.diffuse;
    EXPECT_TRUE(vecNear(sum, (Color3f{3, 1.5f, 0.75f}), 1e-6f));
    EXPECT_EQ(prepare({l}, 5).size(), 5u);  // the render setting overrides the count
}

TEST(Illumination, AreaLightConvergesToPointLightFarAway) {
    for (auto shape : {AreaLight::Shape::Rectangle, AreaLight::Shape::Disk}) {
        for (float distance : {20.0f, 200.0f}) {
            Light area;
            AreaLight a;
            a.shape = shape;
            a.position = {0, distance, 0};
            a.normal = {0, -1, 0};
            a.halfWidth = 1, a.halfHeight = 0.5f, a.radius = 1;
            a.samples = 16;
            area.shape = a;
            area.setColor({1, 1, 1});
            area.intensity = 100;
            area.attenuation.model = Attenuation::Model::InverseSquare;
            Light point = area;
            point.shape = PointLight{{0, distance, 0}};
            const SurfacePoint p = planePoint({1, 1, 1}, {1, 1, 1}, 2);
            const float ia = shadeAll(p, prepare({area}), SpecularModel::Blinn).total().x;
            const float ip = shadeAll(p, prepare({point}), SpecularModel::Blinn).total().x;
            // Relative difference ~ (size/distance)²: 1e-2 at 20, 1e-4 at 200.
            EXPECT_NEAR(ia / ip, 1.0f, distance < 100 ? 1e-2f : 1e-4f) << distance;
        }
    }
}

TEST(Illumination, AreaLightIsOneSidedUnlessTwoSided) {
    Light l;
    AreaLight a;
    a.position = {0, 3, 0};
    a.normal = {0, 1, 0};  // faces away from the plane below it
    a.samples = 4;
    l.shape = a;
    l.setColor({1, 1, 1});
    const SurfacePoint p = planePoint({1, 1, 1});
    EXPECT_EQ(shadeAll(p, prepare({l}), SpecularModel::Phong).diffuse.x, 0.0f);
    a.twoSided = true;
    l.shape = a;
    EXPECT_GT(shadeAll(p, prepare({l}), SpecularModel::Phong).diffuse.x, 0.5f);
}

TEST(Illumination, PrepareRejectsBadLights) {
    Light bad = pointLight({}, {1, 1, 1}, Attenuation::Model::Polynomial);
    bad.attenuation.linear = -1;
    EXPECT_THROW(prepare({bad}), Error);
    Light zeroRange = pointLight({}, {1, 1, 1}, Attenuation::Model::None, 0.0f);
    EXPECT_THROW(prepare({zeroRange}), Error);
    EXPECT_THROW(prepare({directionalLight({0, 0, 0}, {1, 1, 1})}), Error);
    Light area;
    AreaLight a;
    a.samples = 0;
    area.shape = a;
    EXPECT_THROW(prepare({area}), Error);
}

TEST(Illumination, ShadowFactorScalesEachLight) {
    // Four point lights (a fast-path group), then a general one: each path calls shadow(k)
    // with the prepared index k.
    const auto lights =
        prepare({pointLight({0, 2, 0}, {1, 1, 1}, Attenuation::Model::InverseSquare),
                 pointLight({1, 2, 0}, {0.2f, 0.2f, 0.2f}, Attenuation::Model::InverseSquare),
                 pointLight({0, 3, 1}, {0.3f, 0.3f, 0.3f}, Attenuation::Model::InverseSquare),
                 pointLight({0, 1, 1}, {0.4f, 0.4f, 0.4f}, Attenuation::Model::InverseSquare),
                 directionalLight({0, -1, 0}, {0.5f, 0.5f, 0.5f})});
    const SurfacePoint p = planePoint({1, 1, 1}, {1, 1, 1}, 10);
    const std::vector<float> shadow = {0.25f, 0.0f, 0.5f, 0.75f, 1.0f};
    const ScalarTerms ref = shadeScalar(p, Color3f{0.0f}, lights, SpecularModel::Blinn, shadow);
    const auto fn = [&](int k) { return FloatL(shadow.at(size_t(k))); };
    for (LightLoop loop : {LightLoop::OneByOne, LightLoop::Interleaved4}) {
        const ShadeTerms<FloatL> t = shade(broadcastPoint(p), Color3f{0.0f}, lights,
                                           SpecularModel::Blinn, simd::MaskL(true), loop, fn);
        EXPECT_TRUE(vecNear(lane(t.total(), 3), ref.total(), kRelTol));
    }
    EXPECT_NEAR(ref.diffuse.x,
                0.25f / 4 + 0.5f * 0.3f * (3 / std::sqrt(10.0f)) / 10 +
                    0.75f * 0.4f * (1 / std::sqrt(2.0f)) / 2 + 0.5f,
                1e-6f);
}

// ---------------------------------------------------------------------------------------------
// fast pow.
TEST(FastPow, RelativeErrorBelow1e4) {
    const float exponents[] = {0, 0.5f, 1, 2, 7.3f, 32, 100, 256};
    const int samples = 200000;
    double worst = 0;
    for (float h : exponents) {
        double worstH = 0;
        for (int i = 0; i <= samples; ++i) {
            // log-spaced over [1e-6, 1], plus the float neighbours of 1.
            const float x =
                i == samples ? 1.0f : float(std::pow(10.0, -6.0 + 6.0 * double(i) / samples));
            const double ref = std::pow(double(x), double(h));
            const float got = fastPow(x, h);
            ASSERT_TRUE(std::isfinite(got));
            if (ref >= double(FLT_MIN)) {
                worstH = std::max(worstH, std::abs(double(got) - ref) / ref);
            } else {
                EXPECT_LE(got, 2 * FLT_MIN) << x << "^" << h;
            }
        }
        // The lane instance agrees with the scalar one (to an ulp or two: where the compiler
        // contracts a*b+c into an FMA differs between the two instances).
        const FloatL xs([](int i) { return 0.01f + 0.06f * float(i); });
        const FloatL ys = fastPow(xs, FloatL(h));
        for (int i = 0; i < kLanes; ++i) {
            const float scalar = fastPow(float(xs[i]), h);
            EXPECT_NEAR(float(ys[i]), scalar, 1e-6f * scalar);
        }
        EXPECT_LT(worstH, 1e-4) << "h = " << h;
        worst = std::max(worst, worstH);
    }
    std::printf("fastPow: max relative error %.3g over x in [1e-6, 1], h <= 256\n", worst);
}

TEST(FastPow, ExactSpecialCases) {
    for (float x : {0.0f, 1e-30f, 1e-6f, 0.5f, 1.0f, 3.0f, 1e30f})
        EXPECT_EQ(fastPow(x, 0.0f), 1.0f);
    for (float h : {1e-3f, 0.5f, 1.0f, 256.0f, 1e6f}) {
        EXPECT_EQ(fastPow(0.0f, h), 0.0f);
        EXPECT_EQ(fastPow(1.0f, h), 1.0f);
    }
    EXPECT_EQ(fastPow(FloatL(0.0f), FloatL(0.0f))[7], 1.0f);
    EXPECT_EQ(fastPow(FloatL(0.0f), FloatL(3.0f))[7], 0.0f);
    EXPECT_NEAR(fastPow(2.0f, 10.0f), 1024.0f, 1024 * 1e-5f);    // general x ≥ 0
    EXPECT_NEAR(fastPow(1e-40f, 0.5f), 1e-20f, 1e-20f * 1e-4f);  // subnormal x
    for (float x : {0.0f, 1e-45f, 1e-6f, 0.999f, 1.0f, 2.0f, FLT_MAX})
        for (float h : {0.0f, 1e-3f, 1.0f, 256.0f, 1e6f, 1e30f}) {
            EXPECT_TRUE(std::isfinite(fastPow(x, h))) << x << "^" << h;
            EXPECT_GE(fastPow(x, h), 0.0f);
        }
}

// simd.h's lane vocabulary behind fastPow and the kernel (estimate instructions with AVX-512,
// portable code otherwise) against <cmath>, lane by lane, the scalar overloads too.
TEST(FastMath, LaneHelpersMatchCmath) {
    const float xs[kLanes] = {1e-40f, FLT_MIN,    1e-6f, 0.3f,       0.75f, 0.74999994f,
                              1.0f,   1.4999999f, 1.5f,  2.0f,       3.0f,  1e10f,
                              7e-39f, 0.999f,     1.25f, FLT_MAX / 2};
    const FloatL x(xs, std::experimental::element_aligned);
    const FloatL e = simd::exponentOf(x), m = simd::mantissaNear1(x);
    const FloatL r = simd::reciprocal(x), q = simd::rsqrt(x);
    for (int i = 0; i < kLanes; ++i) {
        const float xi = xs[i];
        EXPECT_GE(float(m[i]), 0.75f) << xi;
        EXPECT_LT(float(m[i]), 1.5f) << xi;
        EXPECT_EQ(std::scalbn(float(m[i]), int(e[i]) - int(simd::exponentOf(float(m[i])))), xi);
        EXPECT_EQ(float(e[i]), simd::exponentOf(xi)) << xi;
        EXPECT_EQ(float(m[i]), simd::mantissaNear1(xi)) << xi;
        if (xi > 1e-37f && xi < 1e37f) {                       // 1/x a normal float
            EXPECT_NEAR(float(r[i]) * xi, 1.0f, 4e-7f) << xi;  // estimate + Newton: ~2 ulp
            EXPECT_NEAR(float(q[i]) * std::sqrt(xi), 1.0f, 4e-7f) << xi;
        }
    }
    const float ts[kLanes] = {-200.0f, -160.5f, -130.25f, -126.0f, -1.5f,  -0.25f, 0.0f,  0.25f,
                              0.999f,  1.0f,    7.75f,    100.0f,  126.5f, 127.0f, -3.0f, 2.5f};
    const FloatL t(ts, std::experimental::element_aligned);
    const FloatL frac = simd::fractionOf(t), scaled = simd::scaleByPow2(FloatL(1.5f), t);
    for (int i = 0; i < kLanes; ++i) {
        EXPECT_EQ(float(frac[i]), ts[i] - std::floor(ts[i])) << ts[i];
        EXPECT_EQ(float(scaled[i]), std::scalbn(1.5f, int(std::floor(ts[i])))) << ts[i];
        EXPECT_EQ(float(scaled[i]), simd::scaleByPow2(1.5f, ts[i])) << ts[i];
    }
}

// The same helpers on the native register FloatH (8 lanes with AVX2, where the kernel runs on
// it: bit-field exponent tools and 12-bit estimates; 16 with AVX-512, 4 with SSE), lane by lane
// against <cmath>, and exponentNear1 (the e of x = 2^e·m) for both lane types.
TEST(FastMath, NativeLaneHelpersMatchCmath) {
    using simd::FloatH;
    constexpr int W = int(FloatH::size());
    const float xs[16] = {1e-40f, FLT_MIN, 1e-6f, 0.3f,  0.75f,  0.74999994f, 1.0f,  1.4999999f,
                          1.5f,   2.0f,    3.0f,  1e10f, 7e-39f, 0.999f,      1.25f, FLT_MAX / 2};
    const float ts[16] = {-200.0f, -160.5f, -130.25f, -126.0f, -1.5f,  -0.25f, 0.0f,  0.25f,
                          0.999f,  1.0f,    7.75f,    100.0f,  126.5f, 127.0f, -3.0f, 2.5f};
    for (int base = 0; base < 16; base += W) {
        const FloatH x(xs + base, std::experimental::element_aligned);
        const FloatH e = simd::exponentOf(x), m = simd::mantissaNear1(x);
        const FloatH en = simd::exponentNear1(x);
        const FloatH t(ts + base, std::experimental::element_aligned);
        const FloatH frac = simd::fractionOf(t), scaled = simd::scaleByPow2(FloatH(1.5f), t);
        for (int i = 0; i < W; ++i) {
            const float xi = xs[base + i], ti = ts[base + i];
            EXPECT_EQ(float(e[i]), std::logb(xi)) << xi;
            EXPECT_EQ(float(m[i]), simd::mantissaNear1(xi)) << xi;
            EXPECT_EQ(float(en[i]), std::logb(xi) - std::logb(simd::mantissaNear1(xi))) << xi;
            EXPECT_EQ(std::scalbn(float(m[i]), int(en[i])), xi);
            EXPECT_EQ(float(frac[i]), ti - std::floor(ti)) << ti;
            EXPECT_EQ(float(scaled[i]), std::scalbn(1.5f, int(std::floor(ti)))) << ti;
        }
    }
    const FloatL xl(xs, std::experimental::element_aligned);
    const FloatL enl = simd::exponentNear1(xl), ml = simd::mantissaNear1(xl);
    for (int i = 0; i < kLanes; ++i) {
        EXPECT_EQ(float(enl[i]), simd::exponentNear1(xs[i])) << xs[i];
        EXPECT_EQ(std::scalbn(float(ml[i]), int(enl[i])), xs[i]);
    }
}

// The pack's native parts are its lanes in order: part i holds lanes [i·W, i·W + W), for
// floats and for masks, and setPart writes exactly those lanes.
TEST(FastMath, PackPartsAreLanesInOrder) {
    using simd::FloatH;
    constexpr int W = int(FloatH::size());
    const FloatL x([](int i) { return float(i) + 0.5f; });
    const simd::MaskL m = simd::maskFromBits(0b1010'0110'0011'1001u);
    const auto mp = simd::parts(m);
    FloatL y(-1.0f);
    for (int p = 0; p < simd::kParts; ++p) {
        const FloatH h = simd::part(x, p);
        for (int j = 0; j < W; ++j) {
            EXPECT_EQ(float(h[j]), float(p * W + j) + 0.5f);
            EXPECT_EQ(bool(mp[size_t(p)][j]), bool(m[p * W + j]));
        }
        simd::setPart(y, p, h * FloatH(2.0f));
        for (int i = 0; i < kLanes; ++i)
            EXPECT_EQ(float(y[i]), i < (p + 1) * W ? 2.0f * float(x[i]) : -1.0f) << p << " " << i;
    }
}

// 1/x and 1/√x (estimate + one Newton step) over 2^20 log-spaced x in [1e-30, 1e30], against
// double: below 4e-7 relative for FloatL and FloatH (measured with AVX2, Zen 3: FloatH with the
// 12-bit vrcpps/vrsqrtps 1.5e-7 and 1.8e-7, FloatL's exact division 6e-8 and 1.2e-7), so the
// kernel's σ^h, which multiplies the relative error of σ by h ≤ 256, stays inside its tolerance.
TEST(FastMath, NewtonRefinedEstimatesAreWithin4e7) {
    using simd::FloatH;
    constexpr int n = 1 << 20;
    std::vector<float> xs(n);
    for (int i = 0; i < n; ++i) xs[size_t(i)] = float(std::pow(10.0, -30.0 + 60.0 * i / (n - 1)));
    double worst[2][2] = {};  // [FloatL, FloatH][reciprocal, rsqrt]
    const auto check = [&](int type, int i, float r, float q) {
        const double x = xs[size_t(i)];
        worst[type][0] = std::max(worst[type][0], std::abs(double(r) * x - 1.0));
        worst[type][1] = std::max(worst[type][1], std::abs(double(q) * std::sqrt(x) - 1.0));
    };
    for (int i = 0; i < n; i += kLanes) {
        const FloatL x(xs.data() + i, std::experimental::element_aligned);
        const FloatL r = simd::reciprocal(x), q = simd::rsqrt(x);
        for (int j = 0; j < kLanes; ++j) check(0, i + j, r[j], q[j]);
    }
    for (int i = 0; i < n; i += int(FloatH::size())) {
        const FloatH x(xs.data() + i, std::experimental::element_aligned);
        const FloatH r = simd::reciprocal(x), q = simd::rsqrt(x);
        for (int j = 0; j < int(FloatH::size()); ++j) check(1, i + j, r[j], q[j]);
    }
    std::printf("1/x, 1/sqrt(x): FloatL %.3g, %.3g; FloatH %.3g, %.3g (%s)\n", worst[0][0],
                worst[0][1], worst[1][0], worst[1][1], simd::targetName());
    for (int type = 0; type < 2; ++type)
        for (int f = 0; f < 2; ++f) EXPECT_LT(worst[type][f], 4e-7) << type << " " << f;
}

// fastPow on FloatH: within 1e-4 of double pow (the contract) over log-spaced x, and equal to
// the scalar instance to an ulp or two, lane by lane.
TEST(FastPow, NativeLanesMatchScalarAndPow) {
    using simd::FloatH;
    constexpr int W = int(FloatH::size());
    const int samples = 1 << 16;
    double worst = 0;
    for (float h : {0.5f, 1.0f, 7.3f, 32.0f, 100.0f, 256.0f}) {
        for (int i = 0; i < samples; i += W) {
            const FloatH x(
                [&](int j) { return float(std::pow(10.0, -6.0 + 6.0 * double(i + j) / samples)); });
            const FloatH y = fastPow(x, FloatH(h));
            for (int j = 0; j < W; ++j) {
                const float scalar = fastPow(float(x[j]), h);
                EXPECT_NEAR(float(y[j]), scalar, 1e-6f * scalar + 1e-38f);
                const double ref = std::pow(double(x[j]), double(h));
                if (ref >= double(FLT_MIN))
                    worst = std::max(worst, std::abs(double(y[j]) - ref) / ref);
            }
        }
    }
    EXPECT_LT(worst, 1e-4);
    std::printf("fastPow<FloatH>: max relative error %.3g\n", worst);
}

// ---------------------------------------------------------------------------------------------
// SIMD against the scalar reference on random input.
namespace {

Vec3f randomUnit(Rng& rng) {
    for (;;) {
        const Vec3f v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        if (dot(v, v) > 0.01f && dot(v, v) <= 1) return normalize(v);
    }
}
Color3f randomColor(Rng& rng) {
    return {rng.uniform(), rng.uniform(), rng.uniform()};
}

std::vector<Light> randomLights(Rng& rng, int count) {
    std::vector<Light> lights;
    for (int i = 0; i < count; ++i) {
        Light l;
        l.diffuse = randomColor(rng);
        l.specular = randomColor(rng);
        l.ambient = i % 3 == 0 ? randomColor(rng) * 0.1f : Color3f{0.0f};
        l.intensity = rng.uniform(0.5f, 4);
        const Vec3f pos{rng.uniform(-6, 6), rng.uniform(0.5f, 6), rng.uniform(-6, 6)};
        switch (i % 6) {
            case 0:
                l.shape = DirectionalLight{-randomUnit(rng)};
                break;
            case 1:
            case 2:
                l.shape = PointLight{pos};
                break;
            case 3: {
                SpotLight s;
                s.position = pos;
                s.direction = randomUnit(rng);
                s.cone = SpotLight::Cone::OpenGL;
                s.cutoffDeg = rng.uniform(10, 80);
                s.exponent = rng.uniform(0, 20);
                l.shape = s;
                break;
            }
            case 4: {
                SpotLight s;
                s.position = pos;
                s.direction = randomUnit(rng);
                s.cone = SpotLight::Cone::Smooth;
                s.innerDeg = rng.uniform(0, 30);
                s.outerDeg = s.innerDeg + rng.uniform(1, 40);
                l.shape = s;
                break;
            }
            case 5: {
                AreaLight a;
                a.shape = i % 12 == 5 ? AreaLight::Shape::Rectangle : AreaLight::Shape::Disk;
                a.position = pos;
                a.normal = randomUnit(rng);
                a.uAxis = randomUnit(rng);
                a.samples = 3;
                a.twoSided = rng.uniform() < 0.5f;
                l.shape = a;
                break;
            }
        }
        l.attenuation.model = Attenuation::Model(i % 3);
        l.attenuation.constant = 1;
        l.attenuation.linear = rng.uniform(0, 0.5f);
        l.attenuation.quadratic = rng.uniform(0, 0.2f);
        if (rng.uniform() < 0.5f) l.attenuation.range = rng.uniform(2, 15);
        lights.push_back(l);
    }
    return lights;
}

struct Points {
    std::vector<float> c[22];  // position, normal, view, mA, mD, mS, mE (3 each), h
    explicit Points(int n, Rng& rng) {
        for (auto& v : c) v.resize(size_t(n));
        for (int i = 0; i < n; ++i) {
            const SurfacePoint p{
                {rng.uniform(-5, 5), rng.uniform(-1, 1), rng.uniform(-5, 5)},
                i % 29 == 7 ? Vec3f{0, 0, 0} : randomUnit(rng),  // a few degenerate normals
                randomUnit(rng),
                randomColor(rng),
                randomColor(rng),
                randomColor(rng),
                randomColor(rng) * 0.1f,
                i % 11 == 3 ? 0.0f : rng.uniform(0, 256)};
            set(i, p);
        }
    }
    void set(int i, const SurfacePoint& p) {
        const Vec3f v[7] = {p.position, p.normal,   p.view,    p.ambient,
                            p.diffuse,  p.specular, p.emission};
        for (int k = 0; k < 7; ++k)
            for (int a = 0; a < 3; ++a) c[3 * k + a][size_t(i)] = v[k][a];
        c[21][size_t(i)] = p.shininess;
    }
    SurfacePoint get(int i) const {
        Vec3f v[7];
        for (int k = 0; k < 7; ++k)
            for (int a = 0; a < 3; ++a) v[k][a] = c[3 * k + a][size_t(i)];
        return {v[0], v[1], v[2], v[3], v[4], v[5], v[6], c[21][size_t(i)]};
    }
    SurfaceArrays arrays() const {
        const auto ch = [&](int k) {
            return InputChannels{c[3 * k].data(), c[3 * k + 1].data(), c[3 * k + 2].data()};
        };
        return {ch(0), ch(1), ch(2), ch(3), ch(4), ch(5), ch(6), c[21].data()};
    }
};

struct Outputs {
    std::vector<float> c[15];
    explicit Outputs(int n) {
        for (auto& v : c) v.assign(size_t(n), -1.0f);  // -1: "not written"
    }
    ShadeOutputs outputs() {
        const auto ch = [&](int k) {
            return OutputChannels{c[3 * k].data(), c[3 * k + 1].data(), c[3 * k + 2].data()};
        };
        return {ch(0), ch(1), ch(2), ch(3), ch(4)};
    }
    Vec3f get(int term, int i) const {
        return {c[3 * term][size_t(i)], c[3 * term + 1][size_t(i)], c[3 * term + 2][size_t(i)]};
    }
};

}  // namespace

// The Shadow callback answers for all 16 lanes of a pack; with AVX2 the kernel runs on two
// 8-lane halves, which must each read their own lanes and ask the callback only once per light.
// Lane-dependent factors over more lights than one chunk of the callback cache (64), every lane
// against the reference with its own factors; and lights beyond every lane's range are never
// asked about.
TEST(Illumination, ShadowFactorsPerLaneAndOneCallPerLight) {
    Rng rng(99);
    std::vector<Light> scene = randomLights(rng, 75);
    const auto lights = prepareLights(scene);
    const int count = int(lights.size());
    ASSERT_GT(count, 64);
    const auto factor = [](int k, int lane) { return float((k * 7 + lane * 3) % 5) / 4.0f; };
    const SurfacePoint p = planePoint({0.8f, 0.7f, 0.6f}, {0.5f, 0.5f, 0.5f}, 24);
    for (SpecularModel model : {SpecularModel::Blinn, SpecularModel::Phong})
        for (LightLoop loop : {LightLoop::OneByOne, LightLoop::Interleaved4}) {
            std::vector<int> calls(size_t(count), 0);
            const auto fn = [&](int k) {
                ++calls.at(size_t(k));
                return FloatL([&](int lane) { return factor(k, lane); });
            };
            const ShadeTerms<FloatL> t =
                shade(broadcastPoint(p), Color3f{0.0f}, lights, model, simd::MaskL(true), loop, fn);
            for (int i = 0; i < kLanes; ++i) {
                std::vector<float> shadow(static_cast<size_t>(count));
                for (int k = 0; k < count; ++k) shadow[size_t(k)] = factor(k, i);
                const ScalarTerms ref = shadeScalar(p, Color3f{0.0f}, lights, model, shadow);
                EXPECT_TRUE(vecNear(lane(t.total(), i), ref.total(), kRelTol)) << "lane " << i;
            }
            for (int k = 0; k < count; ++k) EXPECT_LE(calls[size_t(k)], 1) << "light " << k;
        }
    // Four lights far out of range, then four in range: only the second group is asked.
    const auto far = [](float x) {
        return pointLight({x, 50, 0}, {1, 1, 1}, Attenuation::Model::InverseSquare, 5);
    };
    const auto near = [](float x) {
        return pointLight({x, 2, 0}, {1, 1, 1}, Attenuation::Model::InverseSquare, 5);
    };
    const auto eight =
        prepare({far(0), far(1), far(2), far(3), near(0), near(1), near(2), near(-1)});
    for (LightLoop loop : {LightLoop::OneByOne, LightLoop::Interleaved4}) {
        std::vector<int> calls(8, 0);
        const auto fn = [&](int k) {
            ++calls.at(size_t(k));
            return FloatL(1.0f);
        };
        shade(broadcastPoint(planePoint({1, 1, 1})), Color3f{0.0f}, eight, SpecularModel::Blinn,
              simd::MaskL(true), loop, fn);
        EXPECT_EQ(calls, (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1}));
    }
}

// Masks that leave one half of the pack (8 lanes: the AVX2 kernel's part) or a few lanes empty:
// inactive lanes are exactly 0, active ones match the reference, with and without shadows.
TEST(IlluminationSimd, InactiveLanesAndEmptyHalvesAreZero) {
    Rng rng(5);
    const std::vector<Light> scene = randomLights(rng, 13);
    const auto lights = prepareLights(scene);
    const SurfacePoint p = planePoint({0.8f, 0.7f, 0.6f}, {0.5f, 0.5f, 0.5f}, 24);
    const ScalarTerms ref = shadeScalar(p, Color3f{0.1f}, lights, SpecularModel::Blinn);
    const auto fn = [](int) { return FloatL(1.0f); };
    for (uint32_t bits : {0x00ffu, 0xff00u, 0x0100u, 0x8001u, 0x0000u})
        for (bool shadowed : {false, true}) {
            const simd::MaskL mask = simd::maskFromBits(bits);
            const ShadeTerms<FloatL> t =
                shadowed
                    ? shade(broadcastPoint(p), Color3f{0.1f}, lights, SpecularModel::Blinn, mask,
                            LightLoop::Interleaved4, fn)
                    : shade(broadcastPoint(p), Color3f{0.1f}, lights, SpecularModel::Blinn, mask);
            for (int i = 0; i < kLanes; ++i) {
                if ((bits >> i) & 1u)
                    EXPECT_TRUE(vecNear(lane(t.total(), i), ref.total(), kRelTol)) << i;
                else
                    EXPECT_EQ(lane(t.total(), i), Vec3f(0.0f)) << i;
            }
        }
}

TEST(IlluminationSimd, MatchesScalarForEveryLaneTailAndLightCount) {
    Rng rng(1234);
    const Color3f sA{0.05f, 0.04f, 0.03f};
    int compared = 0;
    double worst = 0;  // |lanes − ref| / tolerance
    for (int lightCount : {0, 1, 3, 4, 5, 17}) {
        const std::vector<Light> lights = randomLights(rng, lightCount);
        const std::vector<PreparedLight> prepared = prepareLights(lights);
        for (int tail = 0; tail < kLanes; ++tail) {
            const int n = 2 * kLanes + tail;
            const Points pts(n, rng);
            for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
                Outputs one(n + 1), four(n + 1);  // one extra: must stay unwritten
                shadePoints(pts.arrays(), 0, n, sA, prepared, model, LightLoop::OneByOne,
                            one.outputs());
                shadePoints(pts.arrays(), 0, n, sA, prepared, model, LightLoop::Interleaved4,
                            four.outputs());
                for (int term = 0; term < 5; ++term) EXPECT_EQ(one.get(term, n).x, -1.0f);
                for (int i = 0; i < n; ++i) {
                    const ScalarTerms ref = shadeScalar(pts.get(i), sA, prepared, model);
                    const Color3f refs[5] = {ref.total(), ref.ambient, ref.diffuse, ref.specular,
                                             ref.emission};
                    for (int term = 0; term < 5; ++term)
                        for (int c = 0; c < 3; ++c) {
                            worst = std::max(
                                worst, errorOverTolerance(one.get(term, i)[c], refs[term][c]));
                            ASSERT_TRUE(close(one.get(term, i)[c], refs[term][c]))
                                << "lights " << lightCount << " tail " << tail << " point " << i
                                << " term " << term << " channel " << c << ": "
                                << one.get(term, i)[c] << " vs " << refs[term][c];
                            ASSERT_TRUE(close(four.get(term, i)[c], one.get(term, i)[c]))
                                << "interleaved vs one-by-one, point " << i;
                        }
                    // The scalar instance of the generic code agrees too.
                    const ShadeTerms<float> s =
                        shade(toLane(pts.get(i)), sA, prepared, model, true);
                    for (int c = 0; c < 3; ++c)
                        ASSERT_TRUE(close(toVec3f(s.total())[c], refs[0][c]));
                    ++compared;
                }
            }
        }
    }
    EXPECT_GT(compared, 1000);
    std::printf("lanes vs reference: worst error %.2f of the tolerance\n", worst);
}

// The kernel's short paths (groups of four point lights with no cone and inverse-square or no
// attenuation; the random lights above never put four of them in a row): against the reference,
// and mixed with a general group and a remainder.
TEST(IlluminationSimd, PointLightFastPathsMatchScalar) {
    Rng rng(4321);
    std::vector<Light> lights;
    for (int i = 0; i < 15; ++i) {
        const Attenuation::Model model = i < 4 || i >= 12 ? Attenuation::Model::InverseSquare
                                         : i < 8          ? Attenuation::Model::None
                                                          : Attenuation::Model::Polynomial;
        Light l = pointLight({rng.uniform(-6, 6), rng.uniform(0.5f, 6), rng.uniform(-6, 6)},
                             randomColor(rng), model, i % 3 == 0 ? INFINITY : rng.uniform(2, 15));
        l.specular = randomColor(rng);
        if (i == 2 || i == 5) l.ambient = {0.05f, 0.1f, 0.02f};
        lights.push_back(l);
    }
    const std::vector<PreparedLight> prepared = prepareLights(lights);
    ASSERT_EQ(detail::groupKind<4>(prepared.data()), detail::GroupKind::Point);
    ASSERT_EQ(detail::groupKind<4>(prepared.data() + 4), detail::GroupKind::Windowed);
    ASSERT_EQ(detail::groupKind<4>(prepared.data() + 8), detail::GroupKind::General);
    ASSERT_EQ(detail::groupKind<2>(prepared.data() + 3), detail::GroupKind::General);  // mixed
    const Color3f sA{0.05f, 0.04f, 0.03f};
    const int n = 5 * kLanes + 3;
    const Points pts(n, rng);
    for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
        for (LightLoop loop : {LightLoop::OneByOne, LightLoop::Interleaved4}) {
            Outputs out(n);
            shadePoints(pts.arrays(), 0, n, sA, prepared, model, loop, out.outputs());
            for (int i = 0; i < n; ++i) {
                const ScalarTerms ref = shadeScalar(pts.get(i), sA, prepared, model);
                const Color3f refs[5] = {ref.total(), ref.ambient, ref.diffuse, ref.specular,
                                         ref.emission};
                for (int term = 0; term < 5; ++term)
                    for (int c = 0; c < 3; ++c)
                        ASSERT_TRUE(close(out.get(term, i)[c], refs[term][c]))
                            << "point " << i << " term " << term << ": " << out.get(term, i)[c]
                            << " vs " << refs[term][c];
            }
        }
    }
}

// Blinn with the light behind the surface's horizon opposite the viewer (l ≈ −v, both grazing):
// ĥ ≈ n and σ ≈ 1, a rim highlight that h = 256 magnifies. |l + v| is small there; the kernel
// forms |l + v|² from l + v itself (the cheaper 1 + 2·v·l + v·v misses the tolerance here).
TEST(Illumination, BlinnRimHighlightWithLightOppositeTheViewer) {
    const Vec3f l = normalize(Vec3f{1, 0.05f, 0.01f});
    std::vector<Light> lights;
    for (int i = 0; i < 4; ++i)  // four point lights: the fast path; one directional: general
        lights.push_back(
            pointLight(l * (10.0f + float(i)), {1, 1, 1}, Attenuation::Model::InverseSquare));
    lights.push_back(directionalLight(-l, {1, 1, 1}));
    const auto prepared = prepareLights(lights);
    for (float vy : {0.03f, 0.06f, 0.1f, 0.3f})
        for (float h : {16.0f, 128.0f, 256.0f}) {
            SurfacePoint p = planePoint({0, 0, 0}, {1, 1, 1}, h);
            p.view = normalize(Vec3f{-1, vy, -0.01f});
            const ScalarTerms ref = shadeAll(p, prepared, SpecularModel::Blinn);
            EXPECT_GT(ref.specular.x, 0.0f) << vy << " " << h;
        }
}

TEST(IlluminationSimd, SubRangesGiveTheSameResult) {
    Rng rng(99);
    const auto prepared = prepareLights(randomLights(rng, 6));
    const int n = 100;
    const Points pts(n, rng);
    Outputs whole(n), parts(n);
    shadePoints(pts.arrays(), 0, n, Color3f{0.0f}, prepared, SpecularModel::Blinn,
                LightLoop::Interleaved4, whole.outputs());
    for (int b = 0; b < n; b += 7)  // ranges that do not start on a pack boundary
        shadePoints(pts.arrays(), b, std::min(n, b + 7), Color3f{0.0f}, prepared,
                    SpecularModel::Blinn, LightLoop::Interleaved4, parts.outputs());
    for (int i = 0; i < n; ++i) EXPECT_EQ(whole.get(0, i), parts.get(0, i)) << i;
}

// ---------------------------------------------------------------------------------------------
TEST(Illumination, NoNanOrInfOnDegenerateInput) {
    const Vec3f lightPos{1, 2, 3};
    std::vector<Light> lights;
    for (auto model : {Attenuation::Model::None, Attenuation::Model::InverseSquare,
                       Attenuation::Model::Polynomial}) {
        Light pt = pointLight(lightPos, {1, 1, 1}, model);
        pt.attenuation.constant = 0;  // polynomial 1/(kl·d + kq·d²) at d = 0
        pt.attenuation.linear = 1;
        pt.ambient = {0.1f, 0.1f, 0.1f};
        lights.push_back(pt);
        Light windowed = pt;
        windowed.attenuation.range = 5;
        lights.push_back(windowed);
        Light spot = pt;
        SpotLight s;
        s.position = lightPos;
        s.cone = SpotLight::Cone::OpenGL;
        s.exponent = 3;
        spot.shape = s;
        lights.push_back(spot);
        s.cone = SpotLight::Cone::Smooth;
        s.innerDeg = s.outerDeg = 30;  // zero-width smooth cone
        spot.shape = s;
        lights.push_back(spot);
        Light area = pt;
        AreaLight a;
        a.position = lightPos;
        a.samples = 1;  // its one sample sits at the centre, i.e. at p
        area.shape = a;
        lights.push_back(area);
    }
    lights.push_back(directionalLight({0, 1, 0}, {1, 1, 1}));  // behind the surface
    lights.push_back(directionalLight(normalize(Vec3f{1, -1, 0}), {1, 1, 1}));
    const auto prepared = prepareLights(lights);

    const Vec3f toLight = normalize(Vec3f{1, 1, 0});
    std::vector<SurfacePoint> cases;
    for (Vec3f position : {lightPos, Vec3f{0, 0, 0}, lightPos + Vec3f{1e-20f, 0, 0}})
        for (Vec3f normal : {Vec3f{0, 0, 0}, Vec3f{0, 1, 0}, Vec3f{0, -1, 0}})
            for (Vec3f view : {toLight, -toLight, Vec3f{0, 1, 0}, Vec3f{0, 0, 0}})
                for (float h : {0.0f, 1.0f, 1e6f})
                    cases.push_back(
                        {position, normal, view, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, h});
    const auto finite = [](Vec3f v) { return isFinite(v) && v.x >= 0 && v.y >= 0 && v.z >= 0; };
    for (const SurfacePoint& p : cases)
        for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
            EXPECT_TRUE(finite(shadeScalar(p, {0.1f, 0.1f, 0.1f}, prepared, model).total()));
            EXPECT_TRUE(finite(
                toVec3f(shade(toLane(p), {0.1f, 0.1f, 0.1f}, prepared, model, true).total())));
            for (LightLoop loop : {LightLoop::OneByOne, LightLoop::Interleaved4}) {
                const ShadeTerms<FloatL> t = shade(broadcastPoint(p), {0.1f, 0.1f, 0.1f}, prepared,
                                                   model, simd::MaskL(true), loop);
                for (const Vec3T<FloatL>* term : {&t.ambient, &t.diffuse, &t.specular, &t.emission})
                    for (int i = 0; i < kLanes; ++i) EXPECT_TRUE(finite(lane(*term, i)));
            }
        }
}
