// The renderer end to end: settings validation, views, determinism across thread counts, no
// NaN, statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "render/debug_views.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/primitives.h"
#include "scene/scene_builder.h"
#include "shading/illumination.h"

using namespace lucerna;

namespace {

RenderSettings small(DebugView view = DebugView::Shaded, int w = 160, int h = 90) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.view = view;
    return s;
}

}  // namespace

TEST(Renderer, RejectsBadSizesBeforeAllocating) {
    Renderer r(1);
    Scene scene = makeBuiltinScene("cube");
    for (auto [w, h] : {std::pair{0, 10}, {10, -1}, {100000, 100000}, {16385, 16}}) {
        RenderSettings s = small(DebugView::Shaded, w, h);
        EXPECT_THROW(r.render(scene, s), Error) << w << "x" << h;
    }
}

TEST(Renderer, RejectsAMissingCamera) {
    Renderer r(1);
    Scene scene = makeBuiltinScene("cube");
    RenderSettings s = small();
    s.camera = 5;
    try {
        r.render(scene, s);
        FAIL() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("camera 5"), std::string::npos) << e.what();
    }
}

TEST(Renderer, DemoRendersFiniteWithConsistentStats) {
    Renderer r(2);
    Scene scene = makeBuiltinScene("demo");
    Frame f = r.render(scene, small());
    ASSERT_EQ(f.image.width(), 160);
    ASSERT_EQ(f.image.height(), 90);
    EXPECT_TRUE(f.image.allFinite());
    EXPECT_EQ(f.stats.trianglesIn, scene.triangleCount());
    EXPECT_GT(f.stats.trianglesRasterized, 0u);
    EXPECT_LE(f.stats.trianglesRasterized, f.stats.trianglesIn * 2);
    EXPECT_EQ(f.stats.pixels, 160u * 90u);
    EXPECT_EQ(f.stats.threads, 2);
    EXPECT_GT(f.stats.fragments, 160u * 90u / 4);
    // Something is lit: the image is not uniform.
    float lo = 1e9f, hi = -1e9f;
    for (const Vec4f& p : f.image.pixels()) {
        lo = std::min(lo, p.x + p.y + p.z);
        hi = std::max(hi, p.x + p.y + p.z);
    }
    EXPECT_GT(hi - lo, 0.3f);
}

TEST(Renderer, ThreadCountNeverChangesAPixel) {
    for (const char* name : {"demo", "atrium"}) {
        Scene scene = makeBuiltinScene(name);
        std::vector<Image> images;
        for (int threads : {1, 2, 7}) {
            Renderer r(threads);
            images.push_back(r.render(scene, small(DebugView::Shaded, 250, 141)).image);
        }
        for (size_t i = 1; i < images.size(); ++i)
            EXPECT_TRUE(images[0].pixels() == images[i].pixels()) << name << " threads run " << i;
    }
}

TEST(Renderer, OverdrawOfAClosedMeshIsOneEverywhereCovered) {
    Renderer r(2);
    Scene scene = makeBuiltinScene("cube");
    Frame f = r.render(scene, small(DebugView::Overdraw, 128, 96));
    const Vec3f one = overdrawColor(1), none = overdrawColor(0);
    int covered = 0;
    for (const Vec4f& p : f.image.pixels()) {
        Vec3f c = p.xyz();
        ASSERT_TRUE(c == one || c == none) << c.x << " " << c.y << " " << c.z;
        covered += c == one;
    }
    EXPECT_GT(covered, 128 * 96 / 20);
}

TEST(Renderer, DebugViewsShowTheirQuantity) {
    Renderer r(2);
    Scene scene = makeBuiltinScene("cube");
    // Normal view: unit normals encoded as n·0.5 + 0.5; a box face shows an axis normal.
    Frame n = r.render(scene, small(DebugView::Normal, 128, 96));
    EXPECT_EQ(n.encoding, Encoding::Linear);
    Vec4f centre = n.image.at(64, 48);
    Vec3f dec = centre.xyz() * 2.0f - Vec3f(1.0f);
    EXPECT_NEAR(length(dec), 1.0f, 1e-3f);
    // Depth view: covered pixels are grey in (0, 1], background black.
    Frame d = r.render(scene, small(DebugView::Depth, 128, 96));
    EXPECT_GT(d.image.at(64, 48).x, 0.1f);
    EXPECT_EQ(d.image.at(0, 0).x, 0.0f);
    // Primitive id: two different triangles get different colours.
    Frame p = r.render(scene, small(DebugView::PrimitiveId, 128, 96));
    std::vector<Vec3f> seen;
    for (const Vec4f& px : p.image.pixels())
        if (px.xyz() != Vec3f(0) && std::find(seen.begin(), seen.end(), px.xyz()) == seen.end())
            seen.push_back(px.xyz());
    EXPECT_GE(seen.size(), 2u);
}

TEST(Renderer, TransparentSurfacesBlendBackToFrontOverTheOpaqueScene) {
    // Emissive-only materials give exact colours: an opaque blue wall, then two half-
    // transparent planes, red nearer than green, listed near first so that only sorting by
    // depth gives the right "over" result: c = 0.5·red + 0.5·(0.5·green + 0.5·blue).
    Scene scene;
    scene.ambient = Color3f(0.0f);
    auto emissive = [&](Color3f c, float opacity) {
        Material m;
        m.ambient = m.diffuse = m.specular = Color3f(0.0f);
        m.emission = c;
        m.opacity = opacity;
        m.doubleSided = true;
        return scene.addMaterial(m);
    };
    int quad = scene.addMesh(makePlane(4.0f, 1));
    const Mat4f facing = rotate(90, {1, 0, 0});  // the plane faces +z, towards the camera
    scene.addObject(quad, emissive({1, 0, 0}, 0.5f), translate({0, 0, 1}) * facing, "red");
    scene.addObject(quad, emissive({0, 1, 0}, 0.5f), translate({0, 0, 0}) * facing, "green");
    scene.addObject(quad, emissive({0, 0, 1}, 1.0f), translate({0, 0, -1}) * facing, "blue");
    Camera cam;
    cam.eye = {0, 0, 5};
    scene.cameras.push_back(cam);
    Renderer r(2);
    RenderSettings s = small(DebugView::Shaded, 64, 48);
    s.encoding = Encoding::Linear;
    Frame f = r.render(scene, s);
    Vec4f c = f.image.at(32, 24);
    EXPECT_NEAR(c.x, 0.5f, 1e-5f);
    EXPECT_NEAR(c.y, 0.25f, 1e-5f);
    EXPECT_NEAR(c.z, 0.25f, 1e-5f);
}

namespace {

// A 4×4 floor at y = 0 under one light, seen from above at an angle, emission and specular off.
Scene litFloor(const Light& light, Color3f diffuse, Color3f ambient) {
    Scene scene;
    scene.ambient = Color3f(0.25f);
    Material m;
    m.ambient = ambient;
    m.diffuse = diffuse;
    m.specular = Color3f(0.0f);
    scene.addObject(scene.addMesh(makePlane(4.0f, 8)), scene.addMaterial(m), Mat4f::identity());
    scene.lights.push_back(light);
    Camera cam;
    cam.eye = {0.3f, 3.0f, 2.0f};
    cam.target = {0, 0, 0};
    scene.cameras.push_back(cam);
    return scene;
}

// Every covered pixel of `scene` (96×64, linear) equals `expected` within 1e-4 in all three
// shading modes, and the surface covers at least a third of the image.
void expectUniformInEveryMode(const Scene& scene, Color3f expected) {
    Renderer r(2);
    for (ShadingMode mode : {ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong}) {
        RenderSettings s = small(DebugView::Shaded, 96, 64);
        s.encoding = Encoding::Linear;
        s.shading = mode;
        Frame f = r.render(scene, s);
        int covered = 0;
        for (const Vec4f& p : f.image.pixels()) {
            if (p.xyz() == scene.background) continue;
            ++covered;
            ASSERT_NEAR(p.x, expected.x, 1e-4f) << toString(mode);
            ASSERT_NEAR(p.y, expected.y, 1e-4f) << toString(mode);
            ASSERT_NEAR(p.z, expected.z, 1e-4f) << toString(mode);
        }
        EXPECT_GT(covered, 96 * 64 / 3) << toString(mode);
    }
}

}  // namespace

TEST(Shading, DirectionalLightOnAPlaneIsTheClosedFormInEveryMode) {
    // I = sA⊗mA + lD⊗mD·cosθ everywhere on the plane, whatever the shading frequency.
    Light sun;
    sun.shape = DirectionalLight{normalize(Vec3f{1, -2, -0.5f})};
    sun.setColor({1.0f, 0.9f, 0.6f});
    const Color3f mD{0.6f, 0.5f, 0.4f}, mA{0.2f, 0.3f, 0.4f};
    Scene scene = litFloor(sun, mD, mA);
    const float cosTheta = dot(Vec3f{0, 1, 0}, -std::get<DirectionalLight>(sun.shape).direction);
    const Color3f expected = scene.ambient * mA + Color3f{1.0f, 0.9f, 0.6f} * mD * cosTheta;
    expectUniformInEveryMode(scene, expected);
}

TEST(Shading, PhongShadingMatchesTheScalarReferenceAtEveryPixel) {
    // A point light with finite range close over the floor: per-pixel Phong shading must equal
    // the textbook formula evaluated at the pixel's point of the plane (found by ray casting).
    Light lamp;
    lamp.shape = PointLight{{0.4f, 0.7f, -0.2f}};
    lamp.setColor({1.0f, 0.8f, 0.5f});
    lamp.intensity = 1.5f;
    lamp.attenuation.model = Attenuation::Model::InverseSquare;
    lamp.attenuation.range = 2.5f;
    Scene scene = litFloor(lamp, {0.7f, 0.6f, 0.5f}, {0.1f, 0.1f, 0.1f});
    scene.materials[0].specular = Color3f(0.5f);
    scene.materials[0].shininess = 40.0f;
    Renderer r(2);
    RenderSettings s = small(DebugView::Shaded, 120, 80);
    s.encoding = Encoding::Linear;
    Frame f = r.render(scene, s);

    const Camera& cam = scene.cameras[0];
    const Mat4f clipFromWorld = cam.clipFromWorld(120.0f / 80.0f);
    bool ok = false;
    const Mat4f worldFromClip = inverse(clipFromWorld, &ok);
    ASSERT_TRUE(ok);
    const auto lights = shading::prepareLights(scene.lights);
    double worst = 0;
    int checked = 0;
    for (int y = 0; y < 80; ++y)
        for (int x = 0; x < 120; ++x) {
            const Vec4f c = f.image.at(x, y);
            if (c.xyz() == scene.background) continue;
            Vec4f far =
                worldFromClip * Vec4f(2 * (x + 0.5f) / 120 - 1, 1 - 2 * (y + 0.5f) / 80, 1, 1);
            Vec3f dir = far.xyz() / far.w - cam.eye;
            Vec3f p = cam.eye + dir * (-cam.eye.y / dir.y);
            if (std::fabs(p.x) > 1.95f || std::fabs(p.z) > 1.95f) continue;  // skip the border
            const Material& m = scene.materials[0];
            shading::SurfacePoint sp{p,          {0, 1, 0},  normalize(cam.eye - p),
                                     m.ambient,  m.diffuse,  m.specular,
                                     m.emission, m.shininess};
            // The default tone map (clamp) saturates the formula's value.
            Color3f ref =
                min(shading::shadeScalar(sp, scene.ambient, lights, shading::SpecularModel::Blinn)
                        .total(),
                    Color3f(1.0f));
            worst = std::max({worst, double(std::fabs(c.x - ref.x)), double(std::fabs(c.y - ref.y)),
                              double(std::fabs(c.z - ref.z))});
            ++checked;
        }
    EXPECT_GT(checked, 2000);
    // Interpolated positions and the fast pow against std::pow: well under 1/255.
    EXPECT_LT(worst, 1e-3);
}

TEST(Shading, FlatShadingIsConstantPerTriangleAndPhongIsNot) {
    Scene scene = makeBuiltinScene("spheres");
    Renderer r(2);
    auto distinct = [&](ShadingMode mode) {
        RenderSettings s = small(DebugView::Shaded, 160, 90);
        s.shading = mode;
        Frame f = r.render(scene, s);
        std::vector<Vec4f> colors(f.image.pixels().begin(), f.image.pixels().end());
        std::sort(colors.begin(), colors.end(), [](const Vec4f& a, const Vec4f& b) {
            return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
        });
        return size_t(std::unique(colors.begin(), colors.end()) - colors.begin());
    };
    const size_t flat = distinct(ShadingMode::Flat), phong = distinct(ShadingMode::Phong);
    // Flat: one colour per visible triangle (a few thousand at most); Phong: nearly one per pixel.
    EXPECT_LT(flat, 160u * 90u / 4);
    EXPECT_GT(phong, 3 * flat);
}

namespace {

// One emissive-only plane facing a camera at the origin from eye-plane distance 6, so pixel
// colours are exactly the emission (or the fog and tone curves applied to it).
Scene emissiveWall(Color3f emission, int divisions, float fovYDeg = 45.0f) {
    Scene scene;
    scene.ambient = Color3f(0.0f);
    Material m;
    m.ambient = m.diffuse = m.specular = Color3f(0.0f);
    m.emission = emission;
    scene.addObject(scene.addMesh(makePlane(20.0f, divisions)), scene.addMaterial(m),
                    translate({0, 0, -6}) * rotate(90, {1, 0, 0}));
    Camera cam;
    cam.eye = {0, 0, 0};
    cam.target = {0, 0, -1};
    cam.fovYDeg = fovYDeg;
    scene.cameras.push_back(cam);
    return scene;
}

}  // namespace

TEST(Fog, APlaneInConstantFogMatchesTheFormulaPerPixelAndPerVertex) {
    // With plane distance the fog factor is the same at every pixel, c = f·cs + (1 − f)·cf;
    // with radial distance it grows towards the corners.
    Scene scene = emissiveWall({0.9f, 0.3f, 0.1f}, 16, 60.0f);
    const Material& m = scene.materials[0];
    scene.fog.color = {0.2f, 0.4f, 0.8f};
    Renderer r(2);
    RenderSettings s = small(DebugView::Shaded, 80, 60);
    s.encoding = Encoding::Linear;
    struct Case {
        Fog::Mode mode;
        float expected;  // f at distance 6
    };
    for (const Case& c :
         {Case{Fog::Mode::Linear, (10.0f - 6.0f) / (10.0f - 2.0f)},
          Case{Fog::Mode::Exponential, std::exp(-0.15f * 6.0f)},
          Case{Fog::Mode::Exponential2, std::exp(-(0.15f * 6.0f) * (0.15f * 6.0f))}}) {
        scene.fog.mode = c.mode;
        scene.fog.distance = Fog::Distance::Plane;
        scene.fog.start = 2.0f;
        scene.fog.end = 10.0f;
        scene.fog.density = 0.15f;
        const Color3f expected = m.emission * c.expected + scene.fog.color * (1.0f - c.expected);
        for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat}) {
            s.shading = mode;
            Frame f = r.render(scene, s);
            for (const Vec4f& p : f.image.pixels()) {
                ASSERT_NEAR(p.x, expected.x, 2e-5f) << toString(mode);
                ASSERT_NEAR(p.y, expected.y, 2e-5f) << toString(mode);
                ASSERT_NEAR(p.z, expected.z, 2e-5f) << toString(mode);
            }
        }
        // Radial distance: the centre pixel sees ~6, the corner much more.
        s.shading = ShadingMode::Phong;
        scene.fog.distance = Fog::Distance::Radial;
        Frame f = r.render(scene, s);
        EXPECT_NEAR(f.image.at(40, 30).x, expected.x, 5e-3f);
        EXPECT_LT(f.image.at(0, 0).x, f.image.at(40, 30).x - 0.02f);
    }
}

TEST(Fog, OpenGLClampsTheLitColourBeforeFogAndHdrFogDoesNot) {
    // A white wall lit head-on by a light of colour (1.5, 0.75, 0.25), fog factor 0.5 towards
    // black: OpenGL clamps the lit colour, then fogs: (0.5, 0.375, 0.125), 8-bit (128, 96, 32).
    // The HDR default fogs (1.5, 0.75, 0.25) and the clamp tone curve gives (0.75, 0.375, 0.125).
    Scene scene = emissiveWall(Color3f(0.0f), 8);
    scene.materials[0].diffuse = Color3f(1.0f);
    Light light;
    light.shape = DirectionalLight{{0, 0, -1}};
    light.setColor({1.5f, 0.75f, 0.25f});
    scene.lights.push_back(light);
    scene.fog = {.mode = Fog::Mode::Linear,
                 .distance = Fog::Distance::Plane,
                 .color = Color3f(0.0f),
                 .start = 2.0f,
                 .end = 10.0f};
    Renderer r(2);
    const auto expectEverywhere = [&](const RenderSettings& s, Color3f expected,
                                      const std::string& what) {
        const Frame f = r.render(scene, s);
        for (const Vec4f& p : f.image.pixels()) {
            ASSERT_NEAR(p.x, expected.x, 1e-5f) << what;
            ASSERT_NEAR(p.y, expected.y, 1e-5f) << what;
            ASSERT_NEAR(p.z, expected.z, 1e-5f) << what;
        }
    };
    for (const PipelineKind pipeline : {PipelineKind::Forward, PipelineKind::Deferred,
                                        PipelineKind::ForwardPlus, PipelineKind::Clustered})
        for (const ShadingMode mode :
             {ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat}) {
            if (pipeline != PipelineKind::Forward && mode != ShadingMode::Phong) continue;
            RenderSettings s = small(DebugView::Shaded, 48, 32);
            s.encoding = Encoding::Linear;
            s.pipeline = pipeline;
            s.shading = mode;
            const std::string what = std::string(toString(pipeline)) + " " + toString(mode);
            expectEverywhere(s, {0.75f, 0.375f, 0.125f}, what + ", HDR fog");
            s.clampBeforeFog = true;
            expectEverywhere(s, {0.5f, 0.375f, 0.125f}, what + ", clamped before fog");
        }
    RenderSettings gl = small(DebugView::Shaded, 48, 32);
    applyPreset(Preset::OpenGL, gl);
    expectEverywhere(gl, {0.5f, 0.375f, 0.125f}, "--preset opengl");
    // Rounded to 8 bits as OpenGL's framebuffer stores it.
    const std::vector<uint8_t> bytes = encode8(r.render(scene, gl).image, Encoding::Linear);
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ(bytes[0], 128);
    EXPECT_EQ(bytes[1], 96);
    EXPECT_EQ(bytes[2], 32);
}

TEST(ToneMapping, ExposureAndCurvesApplyToTheShadedView) {
    Scene scene = emissiveWall({0.2f, 1.0f, 3.0f}, 1);
    Renderer r(1);
    RenderSettings s = small(DebugView::Shaded, 16, 16);
    s.encoding = Encoding::Linear;
    Vec4f clamp = r.render(scene, s).image.at(8, 8);
    EXPECT_NEAR(clamp.x, 0.2f, 1e-6f);
    EXPECT_NEAR(clamp.z, 1.0f, 1e-6f);  // saturated
    s.exposure = 1.0f;                  // one stop: twice the light
    EXPECT_NEAR(r.render(scene, s).image.at(8, 8).x, 0.4f, 1e-6f);
    s.exposure = 0.0f;
    s.toneMap = ToneMap::Reinhard;
    Vec4f rh = r.render(scene, s).image.at(8, 8);
    EXPECT_NEAR(rh.y, 0.5f, 1e-6f);         // 1 / (1 + 1)
    EXPECT_NEAR(rh.z, 3.0f / 4.0f, 1e-6f);  // 3 / (1 + 3)
}

TEST(Robustness, DegenerateInputNeverProducesNaNOrInfinity) {
    // Everything the issue names at once: zero-length normals, zero-area triangles, a light
    // inside a closed mesh and one exactly on a surface, h = 0 and h = 1e6, a spot with a zero
    // cone, a one-sample area light, fog. The resolve would hide a NaN by writing 0, so the test
    // reads the count of values it had to fix (FrameStats::nonFiniteValues) and also checks the
    // colours are non-negative.
    Scene s;
    s.ambient = Color3f{0.1f};
    Mesh bad;
    bad.positions = {{-1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {0, 1, 0}};
    bad.normals = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0},     {0, 0, 1},
                   {0, 0, 1}, {0, 0, 1}, {1e-30f, 0, 0}};
    bad.indices = {0, 1, 2,   // normals of zero length
                   3, 4, 5,   // collinear: zero area
                   2, 2, 6,   // repeated vertex
                   0, 1, 6};  // a denormal normal
    Material zeroH = makePhongMaterial("h0", {0.5f, 0.5f, 0.5f}, Color3f{1.0f}, 0.0f);
    zeroH.doubleSided = true;
    Material hugeH = makePhongMaterial("h1e6", {0.5f, 0.2f, 0.2f}, Color3f{1.0f}, 1e6f);
    s.addObject(s.addMesh(bad), s.addMaterial(zeroH), Mat4f::identity(), "degenerate");
    s.addObject(s.addMesh(makeSphere(0.5f, 24, 12)), s.addMaterial(hugeH), translate({0, 0.5f, -1}),
                "sphere");
    s.addObject(s.addMesh(makePlane(6.0f, 6)), s.addMaterial(zeroH), Mat4f::identity(), "floor");
    Light inside;
    inside.shape = PointLight{{0, 0.5f, -1}};  // the sphere's centre
    inside.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(inside);
    Light onSurface;
    onSurface.shape = PointLight{{0, 0, 0}};  // on the floor, at a vertex
    onSurface.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(onSurface);
    Light needle;
    needle.shape = SpotLight{.position = {0, 2, 0},
                             .direction = {0, -1, 0},
                             .cone = SpotLight::Cone::Smooth,
                             .innerDeg = 0.0f,
                             .outerDeg = 0.0f};
    s.lights.push_back(needle);
    Light tiny;
    tiny.shape =
        AreaLight{.position = {1, 1, 1}, .halfWidth = 0.0f, .halfHeight = 0.0f, .samples = 1};
    s.lights.push_back(tiny);
    s.fog.mode = Fog::Mode::Exponential2;
    s.fog.density = 0.3f;
    Camera c;
    c.eye = {0.5f, 1.5f, 3.0f};
    c.target = {0, 0.3f, 0};
    s.cameras.push_back(c);

    Renderer r(2);
    for (ShadingMode mode : {ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong})
        for (DebugView view :
             {DebugView::Shaded, DebugView::Ambient, DebugView::Diffuse, DebugView::Specular,
              DebugView::Emission, DebugView::Albedo, DebugView::Normal, DebugView::Depth}) {
            RenderSettings rs = small(view, 96, 64);
            rs.shading = mode;
            rs.toneMap = ToneMap::Reinhard;  // passes large values through instead of clamping
            Frame f = r.render(s, rs);
            EXPECT_EQ(f.stats.nonFiniteValues, 0u) << toString(mode) << " " << toString(view);
            for (const Vec4f& p : f.image.pixels())
                ASSERT_TRUE(p.x >= 0 && p.y >= 0 && p.z >= 0)
                    << toString(mode) << " " << toString(view);
        }
}

TEST(Shading, DoubleSidedSurfacesAreLitOnTheSideSeenInEveryMode) {
    // A double-sided floor seen from below, lit from below: its back faces must be lit with the
    // flipped normal in every mode (Gouraud and flat light both sides at the vertex stage).
    Light up;
    up.shape = DirectionalLight{normalize(Vec3f{0.3f, 1.0f, 0.2f})};  // travelling upwards
    up.setColor({1.0f, 1.0f, 1.0f});
    const Color3f mD{0.6f, 0.5f, 0.4f}, mA{0.1f, 0.1f, 0.1f};
    Scene scene = litFloor(up, mD, mA);
    scene.materials[0].doubleSided = true;
    scene.cameras[0].eye = {0.3f, -3.0f, 2.0f};
    const float cosTheta = dot(Vec3f{0, -1, 0}, -std::get<DirectionalLight>(up.shape).direction);
    const Color3f expected = scene.ambient * mA + mD * cosTheta;
    expectUniformInEveryMode(scene, expected);
}

// The 8-bit bytes the resolve encodes for the viewer are the image's encode8 (what its PNG
// holds), for colour views in sRGB and linear and for a debug view.
TEST(Renderer, FusedEightBitOutputEqualsTheImagesEncoding) {
    Renderer r(2);
    const Scene scene = makeBuiltinScene("demo");
    for (auto [view, encoding] : {std::pair{DebugView::Shaded, Encoding::Srgb},
                                  {DebugView::Shaded, Encoding::Linear},
                                  {DebugView::Depth, Encoding::Srgb}}) {
        RenderSettings s = small(view, 150, 70);  // partial tiles on both axes
        s.encoding = encoding;
        Frame f;
        f.wantRgba8 = true;
        r.render(scene, s, f);
        EXPECT_EQ(f.rgba8, encode8(f.image, f.encoding)) << toString(view);
    }
}

// An object wholly outside the view volume is skipped before the vertex stage, and the image
// is the same as without it.
TEST(Renderer, ObjectsOutsideTheViewAreCulledWithoutChangingTheImage) {
    Renderer r(2);
    Scene scene = makeBuiltinScene("demo");
    const Frame before = r.render(scene, small());
    EXPECT_EQ(before.stats.objectsCulled, 0u);
    const Camera& cam = scene.cameras[size_t(scene.activeCamera)];
    const Vec3f behind = cam.eye + normalize(cam.eye - cam.target) * 3.0f;
    const int mesh = scene.addMesh(makeSphere(0.5f, 16, 8));
    scene.addObject(mesh, 0, translate(behind), "behind the camera");
    const Frame after = r.render(scene, small());
    EXPECT_EQ(after.stats.objectsCulled, 1u);
    EXPECT_EQ(after.stats.trianglesCulled, scene.meshes[size_t(mesh)].triangleCount());
    EXPECT_EQ(after.stats.trianglesIn, before.stats.trianglesIn);
    size_t differ = 0;
    for (size_t i = 0; i < before.image.pixels().size(); ++i)
        differ += !(before.image.pixels()[i] == after.image.pixels()[i]);
    EXPECT_EQ(differ, 0u);
}
