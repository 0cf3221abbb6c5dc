// Deferred shading: the same image as forward shading (within 1/255 per
// channel of the linear float image) for opaque scenes with lights of small, large and infinite
// range and every light type, lights that straddle the near plane or hold the eye, ambient
// colours that differ from the diffuse ones, and transparent objects on top; the term and albedo
// views; thread-count independence; the G-buffer views as known answers; the light volumes
// against brute force; the memory and passes it reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/rng.h"
#include "pipelines/deferred.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/light_generator.h"
#include "scene/primitives.h"
#include "shading/illumination.h"

using namespace lucerna;

namespace {

constexpr float kTolerance = 1.0f / 255.0f;

RenderSettings settingsFor(PipelineKind pipeline, int w = 320, int h = 180,
                           DebugView view = DebugView::Shaded) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.view = view;
    s.pipeline = pipeline;
    s.encoding = Encoding::Linear;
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

// Fraction of pixels with some channel in (0.02, 0.98): the image is neither black nor
// saturated there, so the comparison means something.
float unsaturated(const Image& image) {
    size_t n = 0;
    for (const Vec4f& p : image.pixels())
        if ((p.x > 0.02f && p.x < 0.98f) || (p.y > 0.02f && p.y < 0.98f) ||
            (p.z > 0.02f && p.z < 0.98f))
            ++n;
    return float(n) / float(image.pixels().size());
}

// Renders `scene` with forward and with deferred and expects the images within 1/255.
Frame expectDeferredMatchesForward(const Scene& scene, const std::string& what,
                                   RenderSettings s = settingsFor(PipelineKind::Forward)) {
    Renderer r(2);
    s.pipeline = PipelineKind::Forward;
    const Frame forward = r.render(scene, s);
    s.pipeline = PipelineKind::Deferred;
    Frame deferred = r.render(scene, s);
    EXPECT_EQ(deferred.stats.nonFiniteValues, 0u) << what;
    const Difference d = compare(forward.image, deferred.image);
    EXPECT_LE(d.max, kTolerance) << what << ": at (" << d.x << ", " << d.y << ") channel "
                                 << d.channel << " forward "
                                 << forward.image.at(d.x, d.y)[d.channel] << " deferred "
                                 << deferred.image.at(d.x, d.y)[d.channel];
    return deferred;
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

Material phong(Color3f diffuse, Color3f specular, float shininess, Color3f ambient) {
    Material m;
    m.diffuse = diffuse;
    m.ambient = ambient;
    m.specular = specular;
    m.shininess = shininess;
    return m;
}

// The golden stage (tests/golden_test.cpp): a floor, a sphere and a box.
Scene stage(Color3f floorAmbient = {0.6f, 0.6f, 0.6f}) {
    Scene s;
    s.ambient = Color3f{0.03f};
    s.background = {0.02f, 0.02f, 0.03f};
    const int floor = s.addMaterial(phong({0.6f, 0.6f, 0.6f}, Color3f{0.1f}, 16.0f, floorAmbient));
    const int red =
        s.addMaterial(phong({0.7f, 0.1f, 0.08f}, Color3f{0.7f}, 64.0f, {0.7f, 0.1f, 0.08f}));
    const int blue =
        s.addMaterial(phong({0.1f, 0.2f, 0.7f}, Color3f{0.3f}, 16.0f, {0.1f, 0.2f, 0.7f}));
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

// The atrium with only the generated lights and one infinite-range light.
Scene atriumWith(float rangeMin, float rangeMax, int count, float intensity, uint64_t seed) {
    Scene s = makeBuiltinScene("atrium");
    LightGeneratorSpec spec;
    spec.count = count;
    spec.seed = seed;
    spec.bounds = atriumLightBounds();
    spec.rangeMin = rangeMin;
    spec.rangeMax = rangeMax;
    spec.intensity = intensity;
    s.lights = generateLights(spec);
    return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Equivalence with forward shading.

TEST(DeferredEqualsForward, DemoSceneWithTexturesFogAndEveryPunctualLight) {
    // Directional, point lights of finite range, a smooth spot, checker and tile maps, exp² fog.
    const Scene scene = makeBuiltinScene("demo");
    const Frame f = expectDeferredMatchesForward(scene, "demo");
    EXPECT_GT(unsaturated(f.image), 0.5f);
}

TEST(DeferredEqualsForward, AtriumWithSmallLargeAndInfiniteRangeLights) {
    struct Case {
        const char* name;
        float lo, hi, intensity;
    };
    for (const Case c : {Case{"64 small (1-2)", 1.0f, 2.0f, 1.0f},
                         Case{"64 large (35-40)", 35.0f, 40.0f, 0.04f}}) {
        Scene scene = atriumWith(c.lo, c.hi, 64, c.intensity, 17);
        // One light of infinite range: every pixel, every tile.
        scene.lights.push_back(pointLight({0.0f, 9.0f, 2.0f}, {0.9f, 0.8f, 1.0f}, 40.0f,
                                          std::numeric_limits<float>::infinity()));
        const Frame f = expectDeferredMatchesForward(scene, c.name);
        EXPECT_GT(unsaturated(f.image), 0.3f) << c.name;
    }
}

TEST(DeferredEqualsForward, SpotAndAreaLightsAndEveryAttenuation) {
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
    Light wide = smooth;  // a cone wider than 90°: bounded by its whole sphere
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
    disk.attenuation.range = std::numeric_limits<float>::infinity();
    s.lights.push_back(disk);
    s.lights.push_back(
        pointLight({1.5f, 0.4f, 1.2f}, {1.0f, 0.5f, 0.2f}, 1.0f, 1.5f, Attenuation::Model::None));
    for (SpecularModel model : {SpecularModel::Blinn, SpecularModel::Phong}) {
        RenderSettings rs = settingsFor(PipelineKind::Forward);
        rs.specular = model;
        expectDeferredMatchesForward(s, toString(model), rs);
    }
}

TEST(DeferredEqualsForward, LightsThatStraddleTheNearPlaneOrHoldTheEye) {
    // A camera 1 above the floor looking 45° down; lights at the floor just behind it.
    Scene base = stage();
    Camera& c = base.cameras[0];
    c.eye = {0.0f, 1.0f, 3.0f};
    c.target = {0.0f, 0.0f, 2.0f};
    c.zNear = 0.1f;
    const Scene dark = base;
    const Light straddling = pointLight({0.0f, 0.1f, 3.3f}, {1.0f, 0.8f, 0.6f}, 4.0f, 0.9f,
                                        Attenuation::Model::None);  // eye 0.95 away: outside
    const Light holdsEye =
        pointLight({0.3f, 0.2f, 3.4f}, {0.6f, 0.8f, 1.0f}, 1.0f, 2.5f, Attenuation::Model::None);
    Renderer r(2);
    const Image without = r.render(dark, settingsFor(PipelineKind::Forward)).image;
    for (const auto& [light, name] : {std::pair{straddling, "straddles the near plane"},
                                      std::pair{holdsEye, "holds the eye"}}) {
        Scene s = base;
        s.lights.push_back(light);
        const Frame f = expectDeferredMatchesForward(s, name);
        EXPECT_GT(compare(f.image, without).max, 0.1f) << name << ": the light shows";
    }
}

TEST(DeferredEqualsForward, AmbientColoursThatDifferFromDiffuse) {
    // mA ≠ mD on every object, with a scene ambient; once with lights that have an ambient
    // colour (the G-buffer then stores mA) and once without (only sA⊗mA, in the geometry pass).
    Scene s = stage({0.1f, 0.5f, 0.9f});
    s.ambient = Color3f{0.3f, 0.2f, 0.25f};
    for (Material& m : s.materials)
        m.ambient = Color3f{0.9f, 0.3f, 0.1f} * m.diffuse.y + Color3f{0.05f};
    s.lights.push_back(pointLight({1.0f, 2.0f, 1.5f}, {1.0f, 0.9f, 0.8f}, 4.0f, 6.0f));
    expectDeferredMatchesForward(s, "no light ambient");
    Light a = pointLight({-1.5f, 1.5f, 0.5f}, {0.5f, 0.7f, 1.0f}, 3.0f, 5.0f);
    a.ambient = {0.2f, 0.1f, 0.05f};
    s.lights.push_back(a);
    Light sun;
    sun.shape = DirectionalLight{normalize(Vec3f{-0.5f, -1.0f, -0.4f})};
    sun.setColor({0.3f, 0.3f, 0.3f});
    sun.ambient = {0.05f, 0.1f, 0.1f};
    s.lights.push_back(sun);
    const Frame f = expectDeferredMatchesForward(s, "light ambient colours");
    bool hasAmbientGBuffer = false;
    for (const auto& [name, bytes] : f.stats.memory)
        if (name == "gbuffer")
            hasAmbientGBuffer = bytes == size_t(5 * 3) * 4096 * 64;  // 5×3 tiles at 320×180
    EXPECT_TRUE(hasAmbientGBuffer);
}

TEST(DeferredEqualsForward, TransparentObjectsRenderTheSame) {
    Scene s = stage();
    s.lights.push_back(pointLight({1.0f, 2.0f, 1.5f}, {1.0f, 0.9f, 0.8f}, 4.0f, 6.0f));
    s.lights.push_back(pointLight({-1.0f, 1.0f, 2.0f}, {0.3f, 0.6f, 1.0f}, 2.0f, 3.0f));
    Material glass = phong({0.2f, 0.6f, 0.3f}, Color3f{0.8f}, 96.0f, {0.2f, 0.6f, 0.3f});
    glass.opacity = 0.4f;
    glass.doubleSided = true;
    Material veil = phong({0.9f, 0.7f, 0.2f}, Color3f{0.2f}, 8.0f, {0.9f, 0.7f, 0.2f});
    veil.opacity = 0.6f;
    veil.emission = {0.05f, 0.02f, 0.0f};
    veil.doubleSided = true;
    const int g = s.addMaterial(glass), v = s.addMaterial(veil);
    s.addObject(s.addMesh(makeSphere(0.5f, 32, 16)), g, translate({-0.2f, 0.6f, 1.4f}), "glass");
    s.addObject(s.addMesh(makePlane(1.5f, 1)), v,
                translate({0.8f, 0.8f, 1.8f}) * rotate(80, {1, 0, 0}), "veil");
    const Frame f = expectDeferredMatchesForward(s, "transparent");
    const auto has = [&](const char* pass) {
        return std::any_of(f.stats.passes.begin(), f.stats.passes.end(),
                           [&](const auto& p) { return p.first == pass; });
    };
    for (const char* pass : {"gbuffer", "culling", "lighting", "transparent"})
        EXPECT_TRUE(has(pass)) << pass;
}

TEST(DeferredEqualsForward, ShadowMapsAndRayTracedShadows) {
    // The G-buffer then keeps the geometric normal the shadow techniques' biases need.
    Scene s = stage();
    s.lights.push_back(pointLight({1.5f, 2.5f, 1.5f}, {1.0f, 0.9f, 0.8f}, 6.0f, 8.0f));
    Light sun;
    sun.shape = DirectionalLight{normalize(Vec3f{-0.5f, -1.0f, -0.4f})};
    sun.setColor({0.4f, 0.4f, 0.45f});
    s.lights.push_back(sun);
    Light rect;
    rect.shape = AreaLight{.shape = AreaLight::Shape::Rectangle,
                           .position = {-0.5f, 2.5f, 0.5f},
                           .normal = {0, -1, 0},
                           .uAxis = {1, 0, 0},
                           .halfWidth = 0.6f,
                           .halfHeight = 0.3f,
                           .samples = 8};
    rect.setColor({0.8f, 0.9f, 1.0f});
    rect.intensity = 3.0f;
    rect.attenuation.model = Attenuation::Model::InverseSquare;
    rect.attenuation.range = 6.0f;
    s.lights.push_back(rect);
    const Image unshadowed = Renderer(2).render(s, settingsFor(PipelineKind::Deferred)).image;
    for (ShadowTechnique technique : {ShadowTechnique::Map, ShadowTechnique::RayTraced}) {
        RenderSettings rs = settingsFor(PipelineKind::Forward);
        rs.shadows = technique;
        rs.shadowOptions.mapSize = 512;
        rs.shadowOptions.pcf = 3;
        const Frame f = expectDeferredMatchesForward(s, toString(technique), rs);
        size_t gbuffer = 0;
        for (const auto& [name, bytes] : f.stats.memory)
            if (name == "gbuffer") gbuffer = bytes;
        EXPECT_EQ(gbuffer, size_t(5 * 3) * 4096 * 64) << "with the geometric normal";
        EXPECT_GT(compare(f.image, unshadowed).max, 0.1f) << "the shadows show";
    }
}

TEST(DeferredEqualsForward, TermViewsAndAlbedo) {
    const Scene scene = makeBuiltinScene("demo");
    for (DebugView view : {DebugView::Ambient, DebugView::Diffuse, DebugView::Specular,
                           DebugView::Emission, DebugView::Albedo})
        expectDeferredMatchesForward(scene, toString(view),
                                     settingsFor(PipelineKind::Forward, 320, 180, view));
}

TEST(DeferredEqualsForward, OrthographicCamera) {
    Scene s = stage();
    s.cameras[0].projection = Camera::Projection::Orthographic;
    s.cameras[0].orthoHeight = 5.0f;
    s.lights.push_back(pointLight({1.0f, 1.2f, 1.0f}, {1.0f, 0.9f, 0.8f}, 3.0f, 2.5f));
    s.lights.push_back(pointLight({-1.4f, 1.5f, 0.4f}, {0.4f, 0.6f, 1.0f}, 3.0f, 1.8f));
    expectDeferredMatchesForward(s, "orthographic");
}

// ---------------------------------------------------------------------------------------------

TEST(Deferred, ThreadCountNeverChangesAPixel) {
    const Scene small = atriumWith(1.0f, 2.0f, 256, 1.0f, 5);
    const Scene large = atriumWith(35.0f, 40.0f, 32, 0.05f, 6);
    const Scene demo = makeBuiltinScene("demo");
    for (const Scene* scene : {&small, &large, &demo}) {
        std::vector<Image> images;
        for (int threads : {1, 2, 7}) {
            Renderer r(threads);
            images.push_back(r.render(*scene, settingsFor(PipelineKind::Deferred, 250, 141)).image);
        }
        for (size_t i = 1; i < images.size(); ++i)
            EXPECT_TRUE(images[0].pixels() == images[i].pixels()) << scene->name << " run " << i;
    }
}

TEST(Deferred, BackgroundKeepsTheClearColour) {
    Scene s = stage();
    s.lights.push_back(pointLight({0.0f, 3.0f, 0.0f}, Color3f{1.0f}, 50.0f,
                                  std::numeric_limits<float>::infinity()));
    s.cameras[0].target = {0.0f, 3.0f, -5.0f};  // the upper half of the view is empty
    const Frame f = Renderer(2).render(s, settingsFor(PipelineKind::Deferred));
    EXPECT_EQ(f.image.at(160, 2).xyz(), s.background);
}

TEST(Deferred, ReportsItsMemory) {
    Scene s = stage();
    s.lights.push_back(pointLight({0.0f, 3.0f, 0.0f}, Color3f{1.0f}, 5.0f, 8.0f));
    const Frame f = Renderer(1).render(s, settingsFor(PipelineKind::Deferred, 1280, 720));
    size_t gbuffer = 0, lists = 0;
    for (const auto& [name, bytes] : f.stats.memory) {
        if (name == "gbuffer") gbuffer = bytes;
        if (name == "light lists") lists = bytes;
    }
    // 20 × 12 tiles of 64×64, 52 bytes per pixel: 51.1 MB.
    EXPECT_EQ(gbuffer, size_t(20 * 12) * 4096 * 52);
    EXPECT_GT(lists, 0u);
}

// ---------------------------------------------------------------------------------------------
// The G-buffer views: known answers on a plane seen from above.

namespace {

// A 2 × 2 plane at y = 0 filling an orthographic view from y = 5 (tests/texture_render_test.cpp).
Scene planeFromAbove(const Material& m) {
    Scene s;
    s.ambient = Color3f{0.1f};
    s.background = {0.3f, 0.3f, 0.3f};
    const int id = s.addMaterial(m);
    s.addObject(s.addMesh(makePlane(2.0f, 4)), id, Mat4f::identity(), "plane");
    Light sun;
    sun.shape = DirectionalLight{{0, -1, 0}};
    s.lights.push_back(sun);
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.eye = {0, 5, 0};
    c.target = {0, 0, 0};
    c.up = {0, 0, -1};
    c.orthoHeight = 2.0f;
    c.zNear = 1.0f;
    c.zFar = 10.0f;
    s.cameras.push_back(c);
    return s;
}

void expectUniform(const Image& image, Vec3f expected, const char* what, float tolerance = 1e-6f) {
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const Vec4f p = image.at(x, y);
            ASSERT_NEAR(p.x, expected.x, tolerance) << what << " at " << x << "," << y;
            ASSERT_NEAR(p.y, expected.y, tolerance) << what << " at " << x << "," << y;
            ASSERT_NEAR(p.z, expected.z, tolerance) << what << " at " << x << "," << y;
        }
}

}  // namespace

TEST(DeferredViews, EachGBufferChannelShowsItsValue) {
    Material m = phong({0.5f, 0.25f, 1.0f}, {0.3f, 0.6f, 0.9f}, 31.0f, {0.2f, 0.2f, 0.2f});
    m.emission = {0.1f, 0.2f, 0.3f};
    const Scene s = planeFromAbove(m);
    Renderer r(2);
    const auto view = [&](DebugView v) {
        const Frame f = r.render(s, settingsFor(PipelineKind::Deferred, 64, 64, v));
        EXPECT_EQ(f.encoding, Encoding::Linear);
        return f.image;
    };
    expectUniform(view(DebugView::GBufferNormal), {0.5f, 1.0f, 0.5f}, "normal");
    expectUniform(view(DebugView::GBufferDiffuse), m.diffuse, "diffuse");
    expectUniform(view(DebugView::GBufferSpecular), m.specular, "specular");
    expectUniform(view(DebugView::GBufferEmission), m.emission, "emission");
    const float h = std::log2(32.0f) / std::log2(1025.0f);
    expectUniform(view(DebugView::GBufferShininess), Vec3f{h}, "shininess");
    // A plane at one depth: the nearest (and farthest) value, 1.
    expectUniform(view(DebugView::GBufferDepth), Vec3f{1.0f}, "depth");
}

TEST(DeferredViews, DiffuseChannelHoldsTheTexturedColour) {
    Material m = phong(Color3f{1.0f}, Color3f{0.0f}, 8.0f, Color3f{1.0f});
    m.diffuse = {0.5f, 1.0f, 0.25f};
    m.diffuseMap.texture = 0;
    Scene s = planeFromAbove(m);
    Texture t;
    t.srgb = false;
    t.image = Image(4, 4);  // float texels, edited in place below
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            t.image.floats().at(x, y) = {0.1f + 0.2f * float(x), 0.1f + 0.2f * float(y),
                                         0.8f - 0.1f * float(x + y), 1.0f};
    s.textures.push_back(t);
    RenderSettings rs = settingsFor(PipelineKind::Deferred, 64, 64, DebugView::GBufferDiffuse);
    rs.textureFilter = TextureFilter::Nearest;
    const Frame f = Renderer(2).render(s, rs);
    for (int y = 0; y < 64; y += 3)
        for (int x = 0; x < 64; x += 3) {
            const Vec3f expected = t.image.floats().at(x / 16, y / 16).xyz() * m.diffuse;
            ASSERT_NEAR(f.image.at(x, y).x, expected.x, 1e-6f) << x << "," << y;
            ASSERT_NEAR(f.image.at(x, y).y, expected.y, 1e-6f) << x << "," << y;
            ASSERT_NEAR(f.image.at(x, y).z, expected.z, 1e-6f) << x << "," << y;
        }
}

TEST(DeferredViews, DepthAndNormalMatchTheGeometricViews) {
    // The G-buffer's depth and normal under perspective against the renderer's own depth and
    // normal views (which read the z-buffer and the interpolated normals); background black.
    const Scene s = makeBuiltinScene("demo");
    Renderer r(2);
    const auto render = [&](PipelineKind k, DebugView v) {
        return r.render(s, settingsFor(k, 160, 90, v)).image;
    };
    const Image depth = render(PipelineKind::Forward, DebugView::Depth);
    const Image gdepth = render(PipelineKind::Deferred, DebugView::GBufferDepth);
    EXPECT_LE(compare(depth, gdepth).max, 2e-3f);
    const Image normal = render(PipelineKind::Forward, DebugView::Normal);
    const Image gnormal = render(PipelineKind::Deferred, DebugView::GBufferNormal);
    EXPECT_LE(compare(normal, gnormal).max, 1e-5f);
}

// ---------------------------------------------------------------------------------------------
// Light volumes against brute force: every point a light reaches projects into its rectangle
// and has its view depth inside its bounds.

TEST(DeferredLightVolumes, HoldEveryPointTheLightReaches) {
    Rng rng(12345);
    const auto uniform = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
    const auto unitVector = [&]() {
        Vec3f v;
        do v = {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
        while (dot(v, v) > 1.0f || dot(v, v) < 1e-4f);
        return normalize(v);
    };
    int tested = 0, inside = 0;
    for (int trial = 0; trial < 400; ++trial) {
        Camera cam;
        cam.projection =
            trial % 4 == 3 ? Camera::Projection::Orthographic : Camera::Projection::Perspective;
        cam.eye = {uniform(-5, 5), uniform(-5, 5), uniform(-5, 5)};
        cam.target = cam.eye + unitVector();
        cam.fovYDeg = uniform(20, 100);
        cam.orthoHeight = uniform(2, 10);
        cam.zNear = uniform(0.05f, 0.5f);
        const int w = 160, h = 90;
        const pipelines::VolumeView view{cam.viewFromWorld(),
                                         cam.clipFromView(float(w) / float(h)),
                                         cam.projection == Camera::Projection::Orthographic,
                                         cam.zNear,
                                         w,
                                         h};
        Light l;
        const float range = trial % 5 == 0 ? uniform(0.05f, 0.5f) : uniform(0.5f, 8.0f);
        const Vec3f position = cam.eye + unitVector() * uniform(0.0f, 10.0f);
        if (trial % 3 == 0) {
            l.shape = PointLight{position};
        } else {
            SpotLight spot{.position = position, .direction = unitVector()};
            spot.cone = trial % 3 == 1 ? SpotLight::Cone::OpenGL : SpotLight::Cone::Smooth;
            spot.cutoffDeg = uniform(2, 90);
            spot.outerDeg = uniform(2, 120);
            spot.innerDeg = spot.outerDeg * 0.5f;
            l.shape = spot;
        }
        l.attenuation.range = range;
        const shading::PreparedLight p = shading::prepareLights(std::span(&l, 1))[0];
        const pipelines::LightVolume v = pipelines::lightVolume(p, view);
        const Mat4f clipFromWorld = view.clipFromView * view.viewFromWorld;
        for (int k = 0; k < 200; ++k) {
            const Vec3f q = position + unitVector() * (range * std::cbrt(rng.uniform()));
            // Reached: inside the range and the cone.
            const Vec3f toQ = q - position;
            const float d = length(toQ);
            if (!(d < range)) continue;
            if (p.cone != shading::PreparedLight::Cone::None &&
                shading::referenceSpot(p, toQ * (-1.0f / std::max(d, 1e-6f))) <= 0.0f)
                continue;
            // Visible: inside the view volume.
            const Vec4f c = clipFromWorld * Vec4f{q.x, q.y, q.z, 1.0f};
            if (!(c.w > 0) || std::abs(c.x) > c.w || std::abs(c.y) > c.w || std::abs(c.z) > c.w)
                continue;
            ++tested;
            const float px = (c.x / c.w + 1.0f) * 0.5f * float(w) - 0.5f;
            const float py = (1.0f - c.y / c.w) * 0.5f * float(h) - 0.5f;
            const float depth = -view.viewFromWorld.point(q).z;
            const bool in = float(v.x0) <= px + 0.5f && px - 0.5f <= float(v.x1) &&
                            float(v.y0) <= py + 0.5f && py - 0.5f <= float(v.y1) &&
                            v.zMin <= depth && depth <= v.zMax;
            inside += in;
            ASSERT_TRUE(in) << "trial " << trial << " point " << k << ": pixel (" << px << ", "
                            << py << ") depth " << depth << " outside [" << v.x0 << ", " << v.x1
                            << "] × [" << v.y0 << ", " << v.y1 << "] × [" << v.zMin << ", "
                            << v.zMax << "]";
        }
    }
    EXPECT_GT(tested, 3000);
}

TEST(DeferredLightVolumes, SmallLightsInFrontGetSmallRectangles) {
    Camera cam;
    cam.eye = {0, 0, 5};
    cam.target = {0, 0, 0};
    cam.fovYDeg = 60.0f;
    const pipelines::VolumeView view{
        cam.viewFromWorld(), cam.clipFromView(1280.0f / 720.0f), false, cam.zNear, 1280, 720};
    Light l;
    l.shape = PointLight{{0, 0, 0}};
    l.attenuation.range = 0.5f;
    const pipelines::LightVolume v =
        pipelines::lightVolume(shading::prepareLights(std::span(&l, 1))[0], view);
    // Radius 0.5 at distance 5: tan⁻¹(0.5/√(25 − 0.25)) of a 30° half-height: ~ 72 pixels.
    EXPECT_NEAR(float(v.y1 - v.y0), 2.0f * 360.0f * (0.5f / std::sqrt(24.75f)) / std::tan(0.5236f),
                4.0f);
    EXPECT_NEAR(float(v.x0 + v.x1) * 0.5f, 639.5f, 1.0f);
    EXPECT_NEAR(v.zMin, 4.5f, 1e-3f);
    EXPECT_NEAR(v.zMax, 5.5f, 1e-3f);
    // A light beside the eye: the whole screen.
    l.shape = PointLight{{0.2f, 0, 5}};
    const pipelines::LightVolume e =
        pipelines::lightVolume(shading::prepareLights(std::span(&l, 1))[0], view);
    EXPECT_EQ(e.x0, 0);
    EXPECT_EQ(e.x1, 1279);
    EXPECT_EQ(e.y0, 0);
    EXPECT_EQ(e.y1, 719);
}
