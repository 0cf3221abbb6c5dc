// Forward+ and clustered shading end to end: the same image as forward
// shading (within 1/255 per channel of the linear float image) on the demo, the atrium with 64
// small and 64 large seeded lights plus one of infinite range, spot and area lights of every
// kind, lights that straddle the near plane or hold the eye, an orthographic camera, the term
// and albedo views, and transparent objects (Forward+'s separate lists, with no near bound);
// the light heat map as a known answer; thread-count independence; the passes and memory they
// report. The lists' exactness against brute force is tests/light_culling_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "core/error.h"
#include "pipelines/light_culling.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/light_generator.h"
#include "scene/primitives.h"

using namespace lucerna;

namespace {

constexpr float kTolerance = 1.0f / 255.0f;
constexpr PipelineKind kTiled[] = {PipelineKind::ForwardPlus, PipelineKind::Clustered};

RenderSettings settingsFor(PipelineKind pipeline, int w = 320, int h = 180,
                           DebugView view = DebugView::Shaded) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.view = view;
    s.pipeline = pipeline;
    s.encoding = Encoding::Linear;
    s.legend = false;  // the heat map's counts alone, no colour key over them
    return s;
}

struct Difference {
    float max = 0.0f;
    int x = 0, y = 0, channel = 0;
};

Difference compare(const Image& a, const Image& b) {
    Difference d;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 4; ++c) {
                const float e = std::abs(a.at(x, y)[c] - b.at(x, y)[c]);
                if (!(e <= d.max)) d = {e, x, y, c};
            }
    return d;
}

// Fraction of pixels with a channel in (0.02, 0.98): neither black nor saturated there.
float unsaturated(const Image& image) {
    size_t n = 0;
    for (const Vec4f& p : image.pixels())
        if ((p.x > 0.02f && p.x < 0.98f) || (p.y > 0.02f && p.y < 0.98f) ||
            (p.z > 0.02f && p.z < 0.98f))
            ++n;
    return float(n) / float(image.pixels().size());
}

bool hasPass(const FrameStats& s, const std::string& name) {
    return std::any_of(s.passes.begin(), s.passes.end(),
                       [&](const auto& p) { return p.first == name; });
}

size_t memoryOf(const FrameStats& s, const std::string& name) {
    for (const auto& [n, bytes] : s.memory)
        if (n == name) return bytes;
    return 0;
}

// Renders `scene` with forward and with each tiled pipeline; expects the images within 1/255.
// Returns the Forward+ frame.
Frame expectTiledMatchForward(const Scene& scene, const std::string& what,
                              RenderSettings s = settingsFor(PipelineKind::Forward)) {
    Renderer r(2);
    s.pipeline = PipelineKind::Forward;
    const Frame forward = r.render(scene, s);
    Frame first;
    for (PipelineKind kind : kTiled) {
        s.pipeline = kind;
        Frame f = r.render(scene, s);
        EXPECT_EQ(f.stats.nonFiniteValues, 0u) << what;
        const Difference d = compare(forward.image, f.image);
        EXPECT_LE(d.max, kTolerance)
            << what << ", " << toString(kind) << ": at (" << d.x << ", " << d.y << ") channel "
            << d.channel << " forward " << forward.image.at(d.x, d.y)[d.channel] << " "
            << toString(kind) << " " << f.image.at(d.x, d.y)[d.channel];
        if (kind == PipelineKind::ForwardPlus) first = std::move(f);
    }
    return first;
}

Light pointLight(Vec3f position, Color3f color, float intensity, float range,
                 Attenuation::Model model = Attenuation::Model::InverseSquare) {
    Light l;
    l.shape = PointLight{position};
    l.setColor(color);
    l.intensity = intensity;
    l.attenuation.model = model;
    l.attenuation.range = range;
    return l;
}

Material phong(Color3f diffuse, Color3f specular, float shininess) {
    Material m;
    m.diffuse = m.ambient = diffuse;
    m.specular = specular;
    m.shininess = shininess;
    return m;
}

// A floor, a sphere and a box (the golden stage).
Scene stage() {
    Scene s;
    s.ambient = Color3f{0.03f};
    s.background = {0.02f, 0.02f, 0.03f};
    const int floor = s.addMaterial(phong({0.6f, 0.6f, 0.6f}, Color3f{0.1f}, 16.0f));
    const int red = s.addMaterial(phong({0.7f, 0.1f, 0.08f}, Color3f{0.7f}, 64.0f));
    const int blue = s.addMaterial(phong({0.1f, 0.2f, 0.7f}, Color3f{0.3f}, 16.0f));
    s.addObject(s.addMesh(makePlane(12.0f, 24)), floor, Mat4f::identity(), "floor");
    s.addObject(s.addMesh(makeSphere(0.7f, 48, 24)), red, translate({0.6f, 0.7f, 0}), "sphere");
    s.addObject(s.addMesh(makeBox({0.9f, 0.9f, 0.9f})), blue,
                translate({-1.4f, 0.45f, 0.4f}) * rotate(25.0f, {0, 1, 0}), "box");
    Camera c;
    c.eye = {0.4f, 2.3f, 4.2f};
    c.target = {-0.3f, 0.45f, 0};
    c.zNear = 0.1f;
    c.zFar = 40.0f;
    s.cameras.push_back(c);
    return s;
}

// The atrium with `count` generated lights in its interior.
Scene atriumWith(float rangeMin, float rangeMax, int count, float intensity, uint64_t seed) {
    Scene s = makeBuiltinScene("atrium");
    LightGeneratorSpec spec;
    spec.count = count;
    spec.seed = seed;
    spec.bounds = atriumLightBounds();
    spec.rangeMin = rangeMin;
    spec.rangeMax = rangeMax;
    spec.intensity = intensity;
    spec.attenuation = Attenuation::Model::InverseSquare;
    s.lights = generateLights(spec);
    return s;
}

void addTransparentObjects(Scene& s) {
    Material glass = phong({0.2f, 0.6f, 0.3f}, Color3f{0.8f}, 96.0f);
    glass.opacity = 0.4f;
    glass.doubleSided = true;
    Material veil = phong({0.9f, 0.7f, 0.2f}, Color3f{0.2f}, 8.0f);
    veil.opacity = 0.6f;
    veil.emission = {0.05f, 0.02f, 0.0f};
    veil.doubleSided = true;
    const int g = s.addMaterial(glass), v = s.addMaterial(veil);
    s.addObject(s.addMesh(makeSphere(0.5f, 32, 16)), g, translate({-0.2f, 0.6f, 1.4f}), "glass");
    // Close to the camera, in front of most of the scene: its lights come from the
    // transparent lists' range in front of the opaque depths.
    s.addObject(s.addMesh(makePlane(1.5f, 1)), v,
                translate({0.6f, 1.4f, 2.9f}) * rotate(60, {1, 0, 0}), "veil");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Equivalence with forward shading.

TEST(TiledEqualsForward, DemoSceneWithTexturesFogAndEveryPunctualLight) {
    const Scene scene = makeBuiltinScene("demo");
    const Frame f = expectTiledMatchForward(scene, "demo");
    EXPECT_GT(unsaturated(f.image), 0.5f);
}

// Coplanar triangles tie exactly in depth (the built-in atrium at 640×360 has such a pixel):
// every pipeline shows the triangle drawn first there, as one pass with depth test Less does,
// whether the shading pass reads the pre-pass's triangles or rasterizes again with Equal, and
// with ray-traced shadows (which sample the surface the pixel shows).
TEST(TiledEqualsForward, ExactDepthTiesShowTheTriangleDrawnFirst) {
    const Scene scene = makeBuiltinScene("atrium");
    for (const bool twice : {false, true})
        for (const ShadowTechnique shadows : {ShadowTechnique::None, ShadowTechnique::RayTraced}) {
            RenderSettings s = settingsFor(PipelineKind::Forward, 640, 360);
            s.rasterizeTwice = twice;
            s.shadows = shadows;
            const std::string what = std::string("atrium 640x360, ") +
                                     (twice ? "rasterized twice, " : "pre-pass triangles, ") +
                                     toString(shadows) + " shadows";
            expectTiledMatchForward(scene, what, s);
            // Forward's own depth pre-pass likewise.
            Renderer r(2);
            const Frame single = r.render(scene, s);
            s.forward.depthPrepass = true;
            const Difference d = compare(single.image, r.render(scene, s).image);
            EXPECT_LE(d.max, kTolerance)
                << what << ", forward --depth-prepass: at (" << d.x << ", " << d.y << ")";
        }
}

TEST(TiledEqualsForward, AtriumWithSmallLargeAndInfiniteRangeLights) {
    struct Case {
        const char* name;
        float lo, hi, intensity;
    };
    for (const Case c : {Case{"64 small (1-2)", 1.0f, 2.0f, 1.0f},
                         Case{"64 large (35-40)", 35.0f, 40.0f, 0.04f}}) {
        Scene scene = atriumWith(c.lo, c.hi, 64, c.intensity, 17);
        scene.lights.push_back(pointLight({0.0f, 9.0f, 2.0f}, {0.9f, 0.8f, 1.0f}, 40.0f,
                                          std::numeric_limits<float>::infinity()));
        const Frame f = expectTiledMatchForward(scene, c.name);
        EXPECT_GT(unsaturated(f.image), 0.3f) << c.name;
    }
}

TEST(TiledEqualsForward, SpotAndAreaLightsOfEveryKind) {
    Scene s = stage();
    Light glSpot;
    glSpot.shape = SpotLight{.position = {0.5f, 4.0f, 1.0f},
                             .direction = normalize(Vec3f{-0.2f, -1.0f, -0.3f}),
                             .cone = SpotLight::Cone::OpenGL,
                             .cutoffDeg = 25.0f,
                             .exponent = 8.0f};
    glSpot.setColor({1.0f, 1.0f, 0.9f});
    glSpot.attenuation.model = Attenuation::Model::Polynomial;
    glSpot.attenuation.constant = 0.5f;
    glSpot.attenuation.linear = 0.1f;
    glSpot.attenuation.quadratic = 0.02f;
    glSpot.attenuation.range = 6.0f;
    s.lights.push_back(glSpot);
    Light smooth;
    smooth.shape = SpotLight{.position = {-0.5f, 4.0f, 1.5f},
                             .direction = normalize(Vec3f{0.1f, -1.0f, -0.4f}),
                             .cone = SpotLight::Cone::Smooth,
                             .innerDeg = 10.0f,
                             .outerDeg = 28.0f};
    smooth.setColor({0.9f, 0.95f, 1.0f});
    smooth.intensity = 14.0f;
    smooth.attenuation.model = Attenuation::Model::InverseSquare;
    smooth.attenuation.range = 7.0f;
    s.lights.push_back(smooth);
    Light narrow = smooth;  // a 4° cone onto the sphere
    narrow.shape = SpotLight{.position = {0.6f, 3.5f, 0.0f},
                             .direction = {0, -1, 0},
                             .cone = SpotLight::Cone::Smooth,
                             .innerDeg = 1.0f,
                             .outerDeg = 4.0f};
    s.lights.push_back(narrow);
    Light wide = smooth;  // wider than 90°
    wide.shape = SpotLight{.position = {2.0f, 1.5f, 1.0f},
                           .direction = {0, 0, -1},
                           .cone = SpotLight::Cone::Smooth,
                           .innerDeg = 60.0f,
                           .outerDeg = 100.0f};
    wide.intensity = 2.0f;
    wide.attenuation.range = 3.0f;
    s.lights.push_back(wide);
    Light rect;
    rect.shape = AreaLight{.shape = AreaLight::Shape::Rectangle,
                           .position = {0.0f, 2.5f, 0.5f},
                           .normal = {0, -1, 0},
                           .uAxis = {1, 0, 0},
                           .halfWidth = 1.5f,
                           .halfHeight = 0.4f,
                           .samples = 16};
    rect.setColor({1.0f, 0.9f, 0.75f});
    rect.intensity = 4.0f;
    rect.attenuation.model = Attenuation::Model::InverseSquare;
    rect.attenuation.range = 5.0f;
    s.lights.push_back(rect);
    Light disk = rect;
    disk.shape = AreaLight{.shape = AreaLight::Shape::Disk,
                           .position = {-0.8f, 2.0f, 1.5f},
                           .normal = normalize(Vec3f{0.3f, -1.0f, -0.4f}),
                           .uAxis = {1, 0, 0},
                           .radius = 0.8f,
                           .samples = 16,
                           .twoSided = true};
    disk.attenuation.range = 4.0f;
    s.lights.push_back(disk);
    Light sun;
    sun.shape = DirectionalLight{normalize(Vec3f{0.4f, -1.0f, -0.3f})};
    sun.setColor(Color3f{0.2f});
    s.lights.push_back(sun);
    s.lights.push_back(
        pointLight({1.5f, 0.4f, 1.2f}, {1.0f, 0.5f, 0.2f}, 1.0f, 1.5f, Attenuation::Model::None));
    for (SpecularModel model : {SpecularModel::Blinn, SpecularModel::Phong}) {
        RenderSettings rs = settingsFor(PipelineKind::Forward);
        rs.specular = model;
        expectTiledMatchForward(s, toString(model), rs);
    }
}

TEST(TiledEqualsForward, LightsThatStraddleTheNearPlaneOrHoldTheEye) {
    Scene base = stage();
    Camera& c = base.cameras[0];
    c.eye = {0.0f, 1.0f, 3.0f};
    c.target = {0.0f, 0.0f, 2.0f};
    const Light straddling =
        pointLight({0.0f, 0.1f, 3.3f}, {1.0f, 0.8f, 0.6f}, 6.0f, 0.9f, Attenuation::Model::None);
    const Light holdsEye =
        pointLight({0.3f, 0.2f, 3.4f}, {0.6f, 0.8f, 1.0f}, 1.0f, 2.5f, Attenuation::Model::None);
    Renderer r(2);
    const Image without = r.render(base, settingsFor(PipelineKind::Forward)).image;
    for (const auto& [light, name] : {std::pair{straddling, "straddles the near plane"},
                                      std::pair{holdsEye, "holds the eye"}}) {
        Scene s = base;
        s.lights.push_back(light);
        const Frame f = expectTiledMatchForward(s, name);
        EXPECT_GT(compare(f.image, without).max, 0.1f) << name << ": the light shows";
    }
}

TEST(TiledEqualsForward, OrthographicCamera) {
    Scene s = stage();
    Camera& c = s.cameras[0];
    c.projection = Camera::Projection::Orthographic;
    c.orthoHeight = 5.0f;
    for (int i = 0; i < 12; ++i)
        s.lights.push_back(pointLight(
            {-2.5f + 0.45f * float(i), 0.3f + 0.1f * float(i % 3), -1.0f + 0.2f * float(i % 5)},
            {1.0f, 0.7f + 0.02f * float(i), 0.5f}, 1.5f, 1.2f));
    expectTiledMatchForward(s, "orthographic");
}

TEST(TiledEqualsForward, ShadowedByEveryTechnique) {
    // Shadows come through the same provider in every pipeline (LitProgram's PackShadow), the
    // screen-space techniques by pixel: Forward+ and clustered equal forward with each.
    Scene s = stage();
    s.lights.push_back(pointLight({1.5f, 3.0f, 1.5f}, {1.0f, 0.9f, 0.8f}, 6.0f, 9.0f));
    Light sun;
    sun.shape = DirectionalLight{normalize(Vec3f{-0.5f, -1.0f, -0.4f})};
    sun.setColor({0.4f, 0.4f, 0.45f});
    s.lights.push_back(sun);
    const Image unshadowed = Renderer(2).render(s, settingsFor(PipelineKind::Forward)).image;
    for (ShadowTechnique technique :
         {ShadowTechnique::Map, ShadowTechnique::RayTraced, ShadowTechnique::Izb,
          ShadowTechnique::Volume, ShadowTechnique::Planar}) {
        RenderSettings rs = settingsFor(PipelineKind::Forward);
        rs.shadows = technique;
        rs.shadowOptions.mapSize = 1024;
        const Frame f = expectTiledMatchForward(s, toString(technique), rs);
        EXPECT_GT(compare(f.image, unshadowed).max, 0.1f) << toString(technique) << " shows";
    }
}

TEST(TiledEqualsForward, TransparentObjectsRenderTheSame) {
    Scene s = stage();
    s.lights.push_back(pointLight({1.0f, 2.0f, 1.5f}, {1.0f, 0.9f, 0.8f}, 4.0f, 6.0f));
    s.lights.push_back(pointLight({-1.0f, 1.0f, 2.0f}, {0.3f, 0.6f, 1.0f}, 2.0f, 3.0f));
    // Lights only the near veil reaches: in front of every opaque depth of its tiles.
    s.lights.push_back(pointLight({0.6f, 1.7f, 3.2f}, {1.0f, 0.3f, 0.3f}, 0.6f, 0.6f));
    s.lights.push_back(pointLight({0.2f, 1.2f, 3.0f}, {0.3f, 1.0f, 0.3f}, 0.6f, 0.5f));
    addTransparentObjects(s);
    Renderer r(2);
    const Frame f = expectTiledMatchForward(s, "transparent");
    for (const char* pass : {"depth prepass", "culling", "lighting", "transparent"})
        EXPECT_TRUE(hasPass(f.stats, pass)) << pass;
    // The near lights show on the veil: the image differs from one without them.
    Scene without = s;
    without.lights.resize(2);
    const Image other = r.render(without, settingsFor(PipelineKind::ForwardPlus)).image;
    EXPECT_GT(compare(f.image, other).max, 0.05f);
}

TEST(TiledEqualsForward, TermViewsAndAlbedo) {
    const Scene scene = makeBuiltinScene("demo");
    for (DebugView view : {DebugView::Ambient, DebugView::Diffuse, DebugView::Specular,
                           DebugView::Emission, DebugView::Albedo})
        expectTiledMatchForward(scene, toString(view),
                                settingsFor(PipelineKind::Forward, 320, 180, view));
}

TEST(Tiled, PixelsNoLightReachesGetTheKernelsBitsWithoutIt) {
    // Where a tile's or cluster's list is empty, the lighting pass writes mE + sA⊗mA without
    // the surface point or the kernel (LitProgram::reached). Those pixels must hold the bits the
    // kernel gives when every light adds an exact 0: forward evaluating every light. One small
    // light lights a corner of the stage; the box glows (emission); with and without fog.
    Scene scene = stage();
    scene.materials[2].emission = {0.05f, 0.02f, 0.0f};
    scene.lights.push_back(pointLight({2.5f, 0.3f, 1.5f}, {1.0f, 0.9f, 0.8f}, 3.0f, 1.2f));
    for (const bool fogged : {false, true}) {
        scene.fog.mode = fogged ? Fog::Mode::Linear : Fog::Mode::None;
        scene.fog.start = 1.0f;
        scene.fog.end = 12.0f;
        Renderer r(2);
        RenderSettings s = settingsFor(PipelineKind::Forward);
        s.forward.cullLightsPerObject = false;
        const Image all = r.render(scene, s).image;
        for (PipelineKind kind : kTiled) {
            s.pipeline = kind;
            const Image tiled = r.render(scene, s).image;
            size_t same = 0, lit = 0;
            for (int y = 0; y < tiled.height(); ++y)
                for (int x = 0; x < tiled.width(); ++x) {
                    const Vec4f a = all.at(x, y), b = tiled.at(x, y);
                    if (std::memcmp(&a, &b, sizeof(Vec4f)) == 0) ++same;
                    for (int c = 0; c < 3; ++c) ASSERT_LE(std::abs(a[c] - b[c]), kTolerance);
                    if (b.x > 0.1f) ++lit;
                }
            const size_t pixels = size_t(tiled.width()) * size_t(tiled.height());
            EXPECT_GT(same, pixels * 9 / 10) << toString(kind) << (fogged ? " fog" : "");
            EXPECT_GT(lit, 100u) << "the light reaches some pixels";
        }
        // A known answer far from the light: the floor's ambient, sA⊗mA = 0.03 × 0.6.
        const Vec4f floor = all.at(40, 170);
        if (!fogged) {
            EXPECT_NEAR(floor.x, 0.03f * 0.6f, 1e-6f);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The heat map.

TEST(LightHeatmap, CountsTheLightsOfEachTileAndCluster) {
    // A floor under a camera that sees it up to the horizon, with the sky above it. Three
    // directional lights and one of infinite range reach every tile; a small light above the
    // floor near the camera reaches a few tiles; one far below the floor none.
    Scene s;
    Material m = phong(Color3f{0.5f}, Color3f{0.0f}, 1.0f);
    s.addObject(s.addMesh(makePlane(400.0f, 4)), s.addMaterial(m), Mat4f::identity(), "floor");
    Camera c;
    c.eye = {0, 2, 0};
    c.target = {0, 2, -10};
    c.zNear = 0.1f;
    c.zFar = 500.0f;
    s.cameras.push_back(c);
    for (int i = 0; i < 3; ++i) {
        Light sun;
        sun.shape = DirectionalLight{normalize(Vec3f{0.1f * float(i), -1.0f, -0.2f})};
        s.lights.push_back(sun);
    }
    s.lights.push_back(
        pointLight({0, 30, 0}, Color3f{1.0f}, 1.0f, std::numeric_limits<float>::infinity()));
    s.lights.push_back(pointLight({0.0f, 0.5f, -8.0f}, Color3f{1.0f}, 1.0f, 1.0f));
    s.lights.push_back(pointLight({0.0f, -50.0f, -40.0f}, Color3f{1.0f}, 1.0f, 2.0f));
    Renderer r(2);
    for (PipelineKind kind : kTiled) {
        const Frame f = r.render(s, settingsFor(kind, 320, 180, DebugView::LightHeatmap));
        EXPECT_EQ(f.encoding, Encoding::Linear);
        const Vec3f four = pipelines::heatmapColor(4), five = pipelines::heatmapColor(5);
        int sky = 0, floor4 = 0, floor5 = 0;
        for (int y = 0; y < 180; ++y)
            for (int x = 0; x < 320; ++x) {
                const Vec3f p = f.image.at(x, y).xyz();
                if (p == Vec3f(0.0f))
                    ++sky;
                else if (p == four)
                    ++floor4;
                else if (p == five)
                    ++floor5;
                else
                    ADD_FAILURE() << toString(kind) << " pixel " << x << "," << y << ": " << p.x
                                  << " " << p.y << " " << p.z;
            }
        // The top half is sky (Forward+: tiles straddling the horizon are coloured whole).
        EXPECT_GE(sky, 320 * 80) << toString(kind);
        EXPECT_GT(floor4, 320 * 60) << toString(kind);
        EXPECT_GT(floor5, 0) << toString(kind) << ": the small light's tiles";
        EXPECT_LT(floor5, 320 * 40) << toString(kind);
        EXPECT_EQ(f.image.at(160, 10).xyz(), Vec3f(0.0f)) << toString(kind);
        EXPECT_EQ(f.image.at(5, 175).xyz(), four) << toString(kind);
    }
}

// The heat map's only pass is its depth pre-pass: its triangle counts are the frame's, the
// same as the lit view's (an opaque scene), and its fragments those that passed the depth test.
TEST(LightHeatmap, CountsTheTrianglesOfTheLitView) {
    Renderer r(2);
    const Scene s = makeBuiltinScene("demo");
    for (PipelineKind kind : kTiled) {
        const Frame lit = r.render(s, settingsFor(kind, 320, 180));
        const Frame heat = r.render(s, settingsFor(kind, 320, 180, DebugView::LightHeatmap));
        EXPECT_GT(heat.stats.trianglesIn, 0u) << toString(kind);
        EXPECT_GT(heat.stats.trianglesRasterized, 0u) << toString(kind);
        EXPECT_GT(heat.stats.fragments, 0u) << toString(kind);
        EXPECT_EQ(heat.stats.trianglesIn, lit.stats.trianglesIn) << toString(kind);
        EXPECT_EQ(heat.stats.trianglesRasterized, lit.stats.trianglesRasterized) << toString(kind);
    }
}

TEST(LightHeatmap, NeedsATiledPipeline) {
    Renderer r(1);
    const Scene s = makeBuiltinScene("cube");
    EXPECT_THROW(r.render(s, settingsFor(PipelineKind::Forward, 64, 64, DebugView::LightHeatmap)),
                 Error);
}

// ---------------------------------------------------------------------------------------------
// Determinism, passes, memory.

TEST(Tiled, ThreadCountNeverChangesAPixel) {
    Scene scene = atriumWith(1.0f, 2.0f, 64, 1.0f, 5);
    addTransparentObjects(scene);
    for (PipelineKind kind : kTiled) {
        std::vector<Image> images;
        for (int threads : {1, 2, 7}) {
            Renderer r(threads);
            images.push_back(r.render(scene, settingsFor(kind, 250, 141)).image);
        }
        for (size_t i = 1; i < images.size(); ++i)
            EXPECT_TRUE(images[0].pixels() == images[i].pixels())
                << toString(kind) << " threads run " << i;
    }
}

TEST(Tiled, RasterizingTwiceGivesTheSameImage) {
    // The lighting pass shades the fragments the pre-pass kept, or (rasterizeTwice) rasterizes
    // the objects again with depth EQUAL: the same image, bit for bit, in both tiled pipelines
    // and in forward with its pre-pass, textured and transparent objects included.
    Scene scene = atriumWith(1.0f, 2.0f, 64, 1.0f, 5);
    addTransparentObjects(scene);
    const Scene demo = makeBuiltinScene("demo");
    for (const Scene* sc : {static_cast<const Scene*>(&scene), &demo})
        for (PipelineKind kind :
             {PipelineKind::ForwardPlus, PipelineKind::Clustered, PipelineKind::Forward}) {
            RenderSettings s = settingsFor(kind, 250, 141);
            s.forward.depthPrepass = true;
            Renderer r(2);
            const Image kept = r.render(*sc, s).image;
            s.rasterizeTwice = true;
            const Image twice = r.render(*sc, s).image;
            EXPECT_TRUE(kept.pixels() == twice.pixels()) << toString(kind);
            EXPECT_GT(unsaturated(kept), 0.3f) << toString(kind);
        }
}

TEST(Tiled, SecondFrameEqualsTheFirst) {
    // Buffers kept from frame to frame (lists, the clustered light cache) change nothing.
    const Scene a = atriumWith(1.0f, 2.0f, 64, 1.0f, 5);
    const Scene b = atriumWith(35.0f, 40.0f, 16, 0.1f, 6);
    for (PipelineKind kind : kTiled) {
        Renderer r(2);
        const Image first = r.render(a, settingsFor(kind)).image;
        r.render(b, settingsFor(kind, 200, 100));
        const Image again = r.render(a, settingsFor(kind)).image;
        EXPECT_TRUE(first.pixels() == again.pixels()) << toString(kind);
    }
}

TEST(Tiled, ReportPassesAndListMemory) {
    const Scene scene = atriumWith(1.0f, 2.0f, 256, 1.0f, 9);
    Renderer r(2);
    const Frame fp = r.render(scene, settingsFor(PipelineKind::ForwardPlus, 1280, 720));
    for (const char* pass : {"depth prepass", "culling", "lighting"})
        EXPECT_TRUE(hasPass(fp.stats, pass)) << pass;
    // At least one index (4 bytes) and one copy (sizeof(PreparedLight)) per listed light.
    EXPECT_GT(memoryOf(fp.stats, "light lists"), 3600u * 4u);
    EXPECT_GT(memoryOf(fp.stats, "light culling scratch"), 0u);
    const Frame cl = r.render(scene, settingsFor(PipelineKind::Clustered, 1280, 720));
    for (const char* pass : {"depth prepass", "culling", "lighting"})
        EXPECT_TRUE(hasPass(cl.stats, pass)) << pass;
    // An offset per cluster (40 × 23 × 32 at 1280×720) and the lists.
    EXPECT_GT(memoryOf(cl.stats, "light lists"), 29440u * 4u);
}
