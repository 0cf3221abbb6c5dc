// The path tracer (`--method path`) against known answers: the white furnace, a Lambertian plane
// under a uniform sky, the BRDF's energy and sampling, direct light against the lecture's
// diffuse term (Whitted's image), an area light and an emissive quad against the analytic
// irradiance, and determinism across thread counts and sample splits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "global/path_tracer.h"
#include "global/sample_sequence.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/primitives.h"

using namespace lucerna;

namespace {

RenderSettings pathSettings(int w, int h, int spp, int maxDepth) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.method = RenderMethod::Path;
    s.trace.spp = spp;
    s.trace.maxDepth = maxDepth;
    return s;
}

Material diffuseMaterial(Color3f albedo, Color3f emission = Color3f{0.0f}) {
    Material m;
    m.ambient = Color3f{0.0f};
    m.diffuse = albedo;
    m.specular = Color3f{0.0f};
    m.emission = emission;
    return m;
}

// The mean radiance of the pixels in [x0, x1) × [y0, y1).
Color3f meanRadiance(const Image& img, int x0, int y0, int x1, int y1) {
    double r = 0, g = 0, b = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const Vec4f& p = img.at(x, y);
            r += p.x, g += p.y, b += p.z;
        }
    const double n = double(x1 - x0) * double(y1 - y0);
    return {float(r / n), float(g / n), float(b / n)};
}
Color3f meanRadiance(const Image& img) {
    return meanRadiance(img, 0, 0, img.width(), img.height());
}

void expectNear(Color3f got, Color3f want, float relative, const char* what) {
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k], want[k], relative * want[k]) << what << " channel " << k;
}

}  // namespace

// A closed, double-sided, emitting diffuse sphere seen from inside: L = E + ρL, L = E/(1 − ρ).
TEST(PathTracer, WhiteFurnaceConvergesToEmissionOverOneMinusAlbedo) {
    for (float rho : {0.5f, 0.8f}) {
        Scene scene;
        const Color3f E{0.25f, 0.5f, 1.0f};
        Material m = diffuseMaterial(Color3f{rho}, E);
        m.doubleSided = true;
        scene.addMaterial(m);
        scene.addObject(scene.addMesh(makeSphere(2.0f, 48, 24)), 0, Mat4f::identity());
        Camera c;
        c.eye = {0, 0.1f, 0.2f};
        c.target = {0.3f, 0.0f, 1.0f};
        c.fovYDeg = 90;
        c.zNear = 1e-3f;
        scene.cameras.push_back(c);
        Renderer r(2);
        const Frame f = r.render(scene, pathSettings(32, 32, 64, 64));
        expectNear(meanRadiance(f.radiance), E * (1.0f / (1.0f - rho)), 0.01f, "furnace");
    }
}

// A plane of albedo ρ under a uniform sky B (the background): every point reflects ρ·B.
TEST(PathTracer, LambertianPlaneUnderUniformSky) {
    Scene scene;
    const Color3f rho{0.5f, 0.3f, 0.7f};
    scene.addMaterial(diffuseMaterial(rho));
    scene.addObject(scene.addMesh(makePlane(100.0f)), 0, Mat4f::identity());
    scene.background = {0.8f, 1.0f, 0.6f};
    Camera c;
    c.eye = {0, 1, 0};
    c.target = {0, 0, 0};
    c.up = {0, 0, -1};
    c.fovYDeg = 60;
    scene.cameras.push_back(c);
    Renderer r(2);
    const Frame f = r.render(scene, pathSettings(32, 32, 64, 8));
    expectNear(meanRadiance(f.radiance), rho * scene.background, 0.01f, "plane");
}

// ∫ f cos θ dω ≤ 1 for the normalised Phong BRDF, estimated two ways: by its own sampling
// (f cos/pdf) and by uniform hemisphere sampling (which checks sample() against pdf()); the
// diffuse lobe alone reflects mD.
TEST(PathTracer, PhongBrdfConservesEnergyAndSamplesItsPdf) {
    const Vec3f n{0, 0, 1};
    constexpr uint32_t kN = 1 << 15;
    const auto albedo = [&](const global::PhongBrdf& f, Vec3f wo, bool own, double& sd) {
        const global::PixelSequence seq(7, own ? 1u : 2u);
        double sum = 0, sum2 = 0;
        for (uint32_t i = 0; i < kN; ++i) {
            const Vec2f u = seq.point2(i, 0);
            double v = 0;
            if (own) {
                Vec3f wi;
                if (f.sample(n, wo, u, seq.point1(i, 1), wi)) {
                    const float p = f.pdf(n, wo, wi);
                    if (p > 0) v = double(f.eval(n, wo, wi).x) * wi.z / p;
                }
            } else {
                const float z = u.x, r = std::sqrt(std::max(0.0f, 1 - z * z));
                const Vec3f wi{r * std::cos(2 * kPi * u.y), r * std::sin(2 * kPi * u.y), z};
                v = double(f.eval(n, wo, wi).x) * z * 2.0 * kPi;
            }
            sum += v, sum2 += v * v;
        }
        const double mean = sum / kN;
        sd = std::sqrt(std::max(0.0, sum2 / kN - mean * mean) / kN);
        return mean;
    };
    for (float h : {0.0f, 1.0f, 10.0f, 100.0f, 1000.0f})
        for (float deg = 0; deg <= 85; deg += 17) {
            const float a = radians(deg);
            const Vec3f wo{std::sin(a), 0, std::cos(a)};
            for (Color3f mD : {Color3f{0.0f}, Color3f{0.3f}, Color3f{0.9f}}) {
                const global::PhongBrdf f = global::PhongBrdf::make(mD, Color3f{0.7f}, h);
                double sdOwn = 0, sdUniform = 0;
                const double own = albedo(f, wo, true, sdOwn);
                EXPECT_LE(own, 1.0 + 4 * sdOwn + 1e-3) << "h " << h << " at " << deg << "°";
                if (h <= 10) {  // uniform sampling resolves wide lobes only
                    const double uni = albedo(f, wo, false, sdUniform);
                    EXPECT_NEAR(own, uni, 4 * (sdOwn + sdUniform) + 2e-3)
                        << "h " << h << " at " << deg << "°";
                }
            }
        }
    // The diffuse lobe alone: mD at normal incidence.
    const global::PhongBrdf d = global::PhongBrdf::make(Color3f{0.6f}, Color3f{0.0f}, 32);
    double sd = 0;
    EXPECT_NEAR(albedo(d, n, true, sd), 0.6, 1e-3);
    // mD + mS above 1 is scaled down to 1.
    const global::PhongBrdf over = global::PhongBrdf::make(Color3f{0.9f}, Color3f{0.9f}, 1);
    EXPECT_NEAR(maxComponent(over.diffuse + over.specular), 1.0f, 1e-6f);
}

TEST(PathTracer, FresnelDielectricKnownValues) {
    EXPECT_NEAR(global::fresnelDielectric(1.0f, 1.0f, 1.5f), 0.04f, 1e-6f);
    EXPECT_FLOAT_EQ(global::fresnelDielectric(0.1f, 1.5f, 1.0f), 1.0f);  // total internal
    EXPECT_NEAR(global::fresnelDielectric(0.0f, 1.0f, 1.5f), 1.0f, 1e-6f);
}

// Direct light of a point light (inverse square) on a Lambertian plane: the path tracer's
// f·π·I·cos/d² is the lecture's mD·I·cos/d², Whitted's image without ambient and highlight.
TEST(PathTracer, PointLightMatchesTheLecturesDiffuseTerm) {
    Scene scene;
    const Color3f mD{0.6f, 0.5f, 0.4f};
    scene.addMaterial(diffuseMaterial(mD));
    scene.addObject(scene.addMesh(makePlane(8.0f)), 0, Mat4f::identity());
    scene.ambient = Color3f{0.0f};
    Light light;
    light.shape = PointLight{{0.4f, 1.5f, -0.3f}};
    light.intensity = 3.0f;
    light.attenuation.model = Attenuation::Model::InverseSquare;
    scene.lights.push_back(light);
    Camera c;
    c.eye = {0, 3, 0.01f};
    c.target = {0, 0, 0};
    c.fovYDeg = 50;
    scene.cameras.push_back(c);
    Renderer r(2);
    RenderSettings s = pathSettings(48, 48, 16, 1);
    const Frame path = r.render(scene, s);
    s.method = RenderMethod::Whitted;
    s.trace.spp = 1;
    const Frame whitted = r.render(scene, s);
    int compared = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            const Vec4f a = path.radiance.at(x, y), b = whitted.radiance.at(x, y);
            ASSERT_GT(b.x, 0.01f) << x << "," << y;
            EXPECT_NEAR(a.x, b.x, 0.01f * b.x) << x << "," << y;
            EXPECT_NEAR(a.z, b.z, 0.01f * b.z) << x << "," << y;
            ++compared;
        }
    EXPECT_EQ(compared, 48 * 48);
    // And the analytic value below the light.
    const float d = 1.5f;
    EXPECT_NEAR(mD.y * 3.0f / (d * d), mD.y * light.intensity / (d * d), 1e-6f);
}

// A small square emitter of radiance L over a Lambertian plane: the radiance below its centre
// is ρ/π·L·∫cos θ cos θ'/r² dA, whether the emitter is an area light (L = π·I/A) or an emissive
// quad (L = mE) — next-event estimation and BSDF sampling combined by MIS.
TEST(PathTracer, SquareEmitterMatchesAnalyticIrradiance) {
    const float side = 0.5f, height = 1.0f;
    // ∫cos cos / r² over the square at `height` above the point below its centre (midpoint rule).
    double integral = 0;
    constexpr int kGrid = 400;
    const double cell = double(side) / kGrid;
    for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i) {
            const double x = -side / 2 + (i + 0.5) * cell, z = -side / 2 + (j + 0.5) * cell;
            const double r2 = x * x + z * z + double(height) * height;
            integral += double(height) * height / (r2 * r2) * cell * cell;
        }
    const float rho = 0.7f;
    for (bool quad : {false, true}) {
        Scene scene;
        scene.addMaterial(diffuseMaterial(Color3f{rho}));
        scene.addObject(scene.addMesh(makePlane(10.0f)), 0, Mat4f::identity());
        Color3f L{0.0f};
        if (quad) {
            L = {2.0f, 4.0f, 3.0f};
            scene.addMaterial(diffuseMaterial(Color3f{0.0f}, L));
            // makePlane faces +y: rotated by 180° about x it faces the plane below.
            scene.addObject(scene.addMesh(makePlane(side)), 1,
                            translate({0, height, 0}) * rotate(180.0f, {1, 0, 0}));
        } else {
            Light light;
            AreaLight area;
            area.position = {0, height, 0};
            area.normal = {0, -1, 0};
            area.halfWidth = area.halfHeight = side / 2;
            light.shape = area;
            light.intensity = 2.0f;
            light.setColor({1.0f, 0.5f, 0.25f});
            scene.lights.push_back(light);
            L = light.diffuse * (kPi * light.intensity / (side * side));
        }
        Camera c;  // between the emitter and the plane, onto a tiny patch below its centre
        c.eye = {0, 0.5f * height, 0.001f};
        c.target = {0, 0, 0};
        c.fovYDeg = 0.5f;
        scene.cameras.push_back(c);
        Renderer r(2);
        const Frame f = r.render(scene, pathSettings(16, 16, 512, 4));
        const Color3f want = L * float(rho / kPi * integral);
        expectNear(meanRadiance(f.radiance), want, 0.02f, quad ? "emissive quad" : "area light");
    }
}

// The image is a function of (pixel, sample): the same for 1 and 2 threads, and 4 calls of 2
// samples add exactly what one call of 8 adds.
TEST(PathTracer, DeterministicAcrossThreadsAndSampleSplits) {
    for (const char* name : {"spheres", "demo"}) {  // without and with texture maps
        SCOPED_TRACE(name);
        const Scene scene = makeBuiltinScene(name);
        const RenderSettings s = pathSettings(40, 24, 8, 6);
        Renderer one(1), two(2);
        const Frame a = one.render(scene, s);
        const Frame b = two.render(scene, s);
        ASSERT_TRUE(a.radiance.allFinite());
        EXPECT_EQ(std::memcmp(a.radiance.pixels().data(), b.radiance.pixels().data(),
                              a.radiance.pixels().size() * sizeof(Vec4f)),
                  0);
        Frame split;
        RenderSettings quarter = s;
        quarter.trace.spp = 2;
        for (int k = 0; k < 4; ++k) {
            split.accumulate = k > 0;
            two.render(scene, quarter, split);
        }
        EXPECT_EQ(split.stats.samplesPerPixel, 8);
        EXPECT_EQ(std::memcmp(a.radiance.pixels().data(), split.radiance.pixels().data(),
                              a.radiance.pixels().size() * sizeof(Vec4f)),
                  0);
        EXPECT_GT(a.stats.pathVertices, 0);
        EXPECT_EQ(a.stats.primaryRays, 40 * 24 * 8);
        // Something is lit.
        EXPECT_GT(maxComponent(meanRadiance(a.radiance)), 0.01f);
    }
}

// The path tracer's table-driven sample points are PixelSequence's, bit for bit.
// The sequence's shortcuts (byte tables, folded reversals) against the definitions: Sobol's
// dimension 1 by its direction numbers bit by bit, Owen scrambling of each dimension.
TEST(PathTracer, SamplePointsAreTheScrambledSobolPoints) {
    const auto sobol1Loop = [](uint32_t index) {
        uint32_t r = 0;
        for (uint32_t v = 1u << 31u; index; index >>= 1u, v ^= v >> 1u)
            if (index & 1u) r ^= v;
        return r;
    };
    for (uint32_t i : {0u, 1u, 2u, 3u, 0xFFFFFFFFu, 0x12345678u, 0x80000001u, 0xDEADBEEFu})
        EXPECT_EQ(global::sobol1(i), sobol1Loop(i)) << i;
    for (uint32_t pixel : {0u, 1u, 77u, 921599u})
        for (uint32_t seed : {0u, 5u}) {
            const global::PixelSequence seq(pixel, seed);
            for (uint32_t sample = 0; sample < 300; sample += 7)
                for (uint32_t pair = 0; pair < 30; ++pair) {
                    const uint32_t s = global::hashCombine(seq.seed, pair);
                    const uint32_t i = global::owenScramble(sample, global::hash32(s));
                    const Vec2f a = seq.point2(sample, pair);
                    ASSERT_EQ(a.x, global::toUnit(global::owenScramble(
                                       global::sobol0(i), global::hash32(s ^ 0xa511e9b3u))));
                    ASSERT_EQ(a.y, global::toUnit(global::owenScramble(
                                       sobol1Loop(i), global::hash32(s ^ 0x63d83595u))));
                }
        }
}
