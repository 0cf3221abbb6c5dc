// The irregular z-buffer (src/shadows/irregular_zbuffer.h) and the screen-space shadow framework
// (src/shadows/screen_shadows.h): the camera pass stores the points the pipelines shade; the IZB
// mask equals the ray-traced hard mask at those points (≤ 0.05% of covered pixels differ, all
// within 1 px of a mask edge) for directional, spot and point lights on a box on a plane,
// spheres over a plane and a self-shadowing torus; full renders with `--shadows izb` equal
// `--shadows raytraced` (forward and deferred); a transparent receiver goes through the
// ray-traced fallback; a golden image of the box scene; the settings' checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "render/renderer.h"
#include "screen_shadow_fixture.h"
#include "shadows/irregular_zbuffer.h"
#include "support/golden.h"

using namespace lucerna;
using screen_fixture::CameraPass;

namespace {

constexpr int kWidth = 320, kHeight = 240;

Scene floorScene() {
    Scene s = screen_fixture::shadowFloor(0.05f);
    s.cameras.push_back(screen_fixture::perspectiveCamera({3.0f, 4.0f, 5.0f}, {0, 0.3f, 0}));
    return s;
}
Scene boxOnPlane() {
    return screen_fixture::withBox(floorScene());
}
Scene spheresOverPlane() {
    return screen_fixture::withSpheres(floorScene(), 48, 24);
}
// A torus tilted towards the light shadows its own inner side and the floor.
Scene torusOnPlane() {
    return screen_fixture::withTorus(floorScene(), 0.9f, 60.0f);
}

struct MaskCase {
    const char* name;
    Scene (*scene)();
    Light light;
};

std::vector<float> izbMask(const Scene& scene, CameraPass& pass, int source,
                           shadows::IrregularZBuffer& izb) {
    std::vector<float> mask(pass.samples.pixelCount());
    izb.computeMask(pass.frame(scene), source, mask);
    return mask;
}

}  // namespace

// The camera pass: a plane seen from straight above stores its points, its upward normal and
// its depth at every pixel, and nothing where the plane is not.
TEST(CameraSamples, StoresTheVisiblePoint) {
    Scene s;
    s.addMaterial(Material{});
    s.addObject(s.addMesh(makePlane(2.0f, 1)), 0, Mat4f{}, "floor");
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.eye = {0, 5, 0};
    c.target = {0, 0, 0};
    c.up = {0, 0, -1};
    c.orthoHeight = 4.0f;  // the 2×2 plane covers the middle half of each side
    c.zNear = 0.1f;
    c.zFar = 20.0f;
    CameraPass pass(s, c, 64, 64);
    const shadows::CameraSamples& cs = pass.samples;
    ASSERT_EQ(cs.width, 64);
    ASSERT_EQ(cs.height, 64);
    size_t covered = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const size_t i = size_t(y) * 64 + size_t(x);
            const float wx = (float(x) + 0.5f - 32.0f) * 4.0f / 64.0f;
            const float wz = (float(y) + 0.5f - 32.0f) * 4.0f / 64.0f;
            const bool inside = std::abs(wx) < 1.0f && std::abs(wz) < 1.0f;
            ASSERT_EQ(cs.covered[i] != 0, inside) << x << "," << y;
            if (!inside) {
                EXPECT_EQ(cs.depth[i], 1.0f);
                continue;
            }
            ++covered;
            EXPECT_NEAR(cs.position[i].x, wx, 1e-5f);
            EXPECT_NEAR(cs.position[i].y, 0.0f, 1e-5f);
            EXPECT_NEAR(cs.position[i].z, wz, 1e-5f);
            EXPECT_NEAR(cs.normal[i].y, 1.0f, 1e-6f);
            EXPECT_NEAR(cs.depth[i], pass.target.depthAt(x, y), 0.0f);
            EXPECT_LT(cs.depth[i], 1.0f);
        }
    EXPECT_EQ(covered, size_t(32 * 32));
    EXPECT_GE(cs.memoryBytes(), size_t(64 * 64) * 29);
}

// The IZB mask against the ray-traced hard mask at the same camera samples.
class IzbMask : public ::testing::TestWithParam<int> {};

const MaskCase kCases[] = {
    // Lights behind the objects as the camera sees them: the shadows fall towards it.
    {"box_directional", boxOnPlane, screen_fixture::directional({0.5f, -1.0f, 0.3f})},
    {"box_spot", boxOnPlane, screen_fixture::spot({-1.5f, 3.0f, -1.0f}, {0.5f, 0, 0.5f}, 40.0f)},
    {"box_point", boxOnPlane, screen_fixture::point({-1.2f, 2.5f, -0.8f})},
    {"spheres_directional", spheresOverPlane, screen_fixture::directional({0.3f, -1.0f, 0.2f})},
    {"spheres_point", spheresOverPlane, screen_fixture::point({0.0f, 3.5f, 0.0f})},
    {"torus_directional", torusOnPlane, screen_fixture::directional({0.6f, -1.0f, 0.2f})},
    {"torus_point", torusOnPlane, screen_fixture::point({-0.5f, 2.6f, -0.4f})},
};

TEST_P(IzbMask, MatchesRayTracedHardShadow) {
    const MaskCase& c = kCases[GetParam()];
    Scene scene = c.scene();
    scene.lights = {c.light};
    CameraPass pass(scene, scene.cameras[0], kWidth, kHeight);
    shadows::IrregularZBuffer izb(ShadowOptions{});
    const std::vector<float> mask = izbMask(scene, pass, 0, izb);
    const std::vector<float> truth = screen_fixture::rayTracedMask(scene, pass, 0);
    screen_fixture::writeMask(std::string("izb_") + c.name, pass.samples, mask, &truth);
    const screen_fixture::Comparison cmp = screen_fixture::compare(pass.samples, mask, truth);
    size_t shadowed = 0;
    for (size_t i = 0; i < truth.size(); ++i)
        shadowed += pass.samples.covered[i] && truth[i] < 0.5f;
    // The scene has a shadow to get right, and the IZB did work on it.
    EXPECT_GT(shadowed, cmp.covered / 50) << c.name;
    EXPECT_GT(izb.counters().tests, 0);
    std::printf(
        "%s: %zu of %zu covered pixels differ (%zu off an edge), %zu shadowed; %lld "
        "tests, %lld triangle-cells\n",
        c.name, cmp.differ, cmp.covered, cmp.offEdge, shadowed, (long long)izb.counters().tests,
        (long long)izb.counters().triangleCells);
    EXPECT_LE(cmp.fraction(), 0.0005) << c.name << ": " << cmp.differ << " of " << cmp.covered;
    EXPECT_EQ(cmp.offEdge, 0u) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Scenes, IzbMask, ::testing::Range(0, int(std::size(kCases))),
                         [](const auto& p) { return std::string(kCases[p.param].name); });

// A fixed grid (izbGrid) gives the same answer as the matched one: resolution changes the work,
// never the result.
TEST(IzbGrid, ResolutionDoesNotChangeTheMask) {
    Scene scene = spheresOverPlane();
    scene.lights = {screen_fixture::point({0.0f, 3.5f, 0.0f})};
    CameraPass pass(scene, scene.cameras[0], kWidth, kHeight);
    shadows::IrregularZBuffer matched(ShadowOptions{});
    ShadowOptions coarse;
    coarse.izbGrid = 16;
    shadows::IrregularZBuffer fixed(coarse);
    EXPECT_EQ(izbMask(scene, pass, 0, matched), izbMask(scene, pass, 0, fixed));
    EXPECT_GT(fixed.counters().tests, matched.counters().tests);  // bigger lists, more tests
}

namespace {

// The three light types at once, for the full renders.
Scene litBox() {
    Scene s = boxOnPlane();
    s.addObject(s.addMesh(makeSphere(0.4f, 32, 16)), 0, translate({1.3f, 0.4f, 0.9f}), "ball");
    Light d = screen_fixture::directional({0.5f, -1.0f, 0.3f});
    d.diffuse = Color3f(0.5f);
    Light p = screen_fixture::point({-1.2f, 2.5f, 0.8f});
    p.diffuse = Color3f(0.4f);
    Light sp = screen_fixture::spot({-1.5f, 3.0f, -1.0f}, {0.5f, 0, 0.5f}, 40.0f);
    sp.diffuse = Color3f(0.4f);
    s.lights = {d, p, sp};
    return s;
}

RenderSettings renderSettings(ShadowTechnique t, PipelineKind pipeline) {
    RenderSettings rs;
    rs.width = kWidth;
    rs.height = kHeight;
    rs.shadows = t;
    rs.pipeline = pipeline;
    rs.legend = false;  // the views' values alone, no colour key over them
    return rs;
}

// Pixels whose channels differ by more than 1/255.
size_t pixelsBeyond(const Image& a, const Image& b) {
    size_t n = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i) {
        const Vec4f d = a.pixels()[i] - b.pixels()[i];
        n += std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) > 1.0f / 255.0f;
    }
    return n;
}

}  // namespace

class IzbRender : public ::testing::TestWithParam<PipelineKind> {};

TEST_P(IzbRender, EqualsRayTracedShadows) {
    Renderer r(2);
    for (Scene (*make)() : {litBox, torusOnPlane}) {
        Scene scene = make();
        if (scene.lights.empty()) scene.lights = {screen_fixture::directional({0.6f, -1.0f, 0.2f})};
        const Frame izb = r.render(scene, renderSettings(ShadowTechnique::Izb, GetParam()));
        const Frame rt = r.render(scene, renderSettings(ShadowTechnique::RayTraced, GetParam()));
        EXPECT_EQ(izb.stats.nonFiniteValues, 0u);
        const size_t beyond = pixelsBeyond(izb.image, rt.image);
        EXPECT_LE(double(beyond), 0.0005 * double(kWidth * kHeight)) << beyond << " pixels";
        if (GetParam() == PipelineKind::Deferred) {
            EXPECT_EQ(izb.stats.shadowFallbackLanes, 0u);  // the G-buffer holds the samples
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Pipelines, IzbRender,
                         ::testing::Values(PipelineKind::Forward, PipelineKind::Deferred),
                         [](const auto& p) { return std::string(toString(p.param)); });

// A transparent pane between the box and the floor receives the box's shadow through the
// fallback (its points are not camera samples) and still matches the ray-traced image.
TEST(IzbFallback, TransparentReceiverUsesShadowRays) {
    Scene scene = litBox();
    Material glass;
    glass.opacity = 0.5f;
    glass.diffuse = {0.2f, 0.4f, 0.9f};
    glass.doubleSided = true;
    const int m = scene.addMaterial(glass);
    scene.addObject(scene.addMesh(makePlane(3.0f, 1)), m, translate({0.3f, 0.15f, 0.3f}), "pane");
    Renderer r(2);
    for (PipelineKind pipeline : {PipelineKind::Forward, PipelineKind::Deferred}) {
        RenderSettings s = renderSettings(ShadowTechnique::Izb, pipeline);
        const Frame izb = r.render(scene, s);
        EXPECT_GT(izb.stats.shadowFallbackLanes, size_t(kWidth * kHeight) / 10)
            << toString(pipeline);
        s.shadows = ShadowTechnique::RayTraced;
        const Frame rt = r.render(scene, s);
        const size_t beyond = pixelsBeyond(izb.image, rt.image);
        EXPECT_LE(double(beyond), 0.0005 * double(kWidth * kHeight)) << beyond << " pixels";
    }
}

// The shadow-error view: grey where izb and rays agree; the izb-samples view has samples.
TEST(IzbViews, ShadowErrorAndSamples) {
    Scene scene = litBox();
    Renderer r(2);
    RenderSettings s = renderSettings(ShadowTechnique::Izb, PipelineKind::Forward);
    s.view = DebugView::ShadowError;
    const Frame err = r.render(scene, s);
    size_t wrong = 0, covered = 0;
    for (const Vec4f& p : err.image.pixels()) {
        covered += p.x > 0 || p.y > 0;
        wrong += p.x != p.y;  // red or green
    }
    EXPECT_GT(covered, size_t(kWidth * kHeight) / 2);
    EXPECT_LE(double(wrong), 0.0005 * double(covered));
    // Shadow maps, by contrast, show errors along the shadow edges.
    s.shadows = ShadowTechnique::Map;
    s.shadowOptions.mapSize = 256;
    const Frame mapErr = r.render(scene, s);
    size_t mapWrong = 0;
    for (const Vec4f& p : mapErr.image.pixels()) mapWrong += p.x != p.y;
    EXPECT_GT(mapWrong, wrong);
    s.view = DebugView::IzbSamples;
    const Frame cells = r.render(scene, s);
    size_t lit = 0;
    for (const Vec4f& p : cells.image.pixels()) lit += p.x + p.y + p.z > 0;
    EXPECT_GT(lit, size_t(kWidth * kHeight) / 10);
    writePng(test::testOutputPath("izb_view_shadow_error.png"), err.image, Encoding::Linear);
    writePng(test::testOutputPath("izb_view_map_error.png"), mapErr.image, Encoding::Linear);
    writePng(test::testOutputPath("izb_view_samples.png"), cells.image, Encoding::Linear);
}

TEST(IzbSettings, Checks) {
    RenderSettings s = renderSettings(ShadowTechnique::Izb, PipelineKind::Forward);
    s.shading = ShadingMode::Gouraud;
    EXPECT_THROW(s.validate(), lucerna::Error);
    s.shading = ShadingMode::Phong;
    s.shadowOptions.izbGrid = 8;
    EXPECT_THROW(s.validate(), lucerna::Error);
    s.shadowOptions.izbGrid = 0;
    EXPECT_NO_THROW(s.validate());
    EXPECT_EQ(parseEnum<ShadowTechnique>("izb"), ShadowTechnique::Izb);
    EXPECT_STREQ(toString(DebugView::IzbSamples), "izb-samples");
    EXPECT_EQ(parseEnum<DebugView>("shadow-error"), DebugView::ShadowError);
}

// One golden per technique on the same scene (izb_box above): the shadow map (2048², one
// tap), shadow volumes, planar projection (the floor receives; the box and ball do not, the
// method's limit) and the ray-traced ground truth.
TEST(Golden, ShadowTechniquesBox) {
    Renderer r(2);
    const std::pair<ShadowTechnique, const char*> cases[] = {
        {ShadowTechnique::Map, "shadows_map_box"},
        {ShadowTechnique::Volume, "shadows_volume_box"},
        {ShadowTechnique::Planar, "shadows_planar_box"},
        {ShadowTechnique::RayTraced, "shadows_raytraced_box"}};
    for (const auto& [technique, name] : cases) {
        const Frame f = r.render(litBox(), renderSettings(technique, PipelineKind::Forward));
        const test::GoldenResult g = test::compareWithGolden(f.image, name, {2, 0.001}, f.encoding);
        EXPECT_TRUE(g.passed) << name << ": " << g.message;
    }
}

TEST(Golden, IzbBox) {
    Renderer r(2);
    const Frame f = r.render(litBox(), renderSettings(ShadowTechnique::Izb, PipelineKind::Forward));
    const test::GoldenResult g =
        test::compareWithGolden(f.image, "izb_box", {2, 0.001}, f.encoding);
    EXPECT_TRUE(g.passed) << g.message;
}
