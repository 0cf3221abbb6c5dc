// The scenes that teach: the default demo shows what the lecture names (long hard shadows, an
// area light's umbra and penumbra, fog you can see), builtin:lowpoly shows Gouraud's and
// Phong's difference plainly, and the overdraw view shows what a depth pre-pass removes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>

#include "io/scene_loader.h"
#include "render/debug_views.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"

using namespace lucerna;

namespace {

constexpr int kWidth = 320, kHeight = 180;

int lightIndex(const Scene& scene, const std::string& name) {
    for (size_t i = 0; i < scene.lights.size(); ++i)
        if (scene.lights[i].name == name) return int(i);
    ADD_FAILURE() << "no light named " << name;
    return 0;
}

// The pixel a world point projects to with the scene's camera at kWidth × kHeight.
Vec4f pixelAt(const Image& image, const Scene& scene, Vec3f world) {
    const Mat4f clipFromWorld =
        scene.cameras[size_t(scene.activeCamera)].clipFromWorld(float(kWidth) / float(kHeight));
    const Vec4f clip = clipFromWorld * Vec4f(world, 1.0f);
    const int x = int((clip.x / clip.w * 0.5f + 0.5f) * float(kWidth));
    const int y = int((0.5f - clip.y / clip.w * 0.5f) * float(kHeight));
    EXPECT_TRUE(x >= 0 && x < kWidth && y >= 0 && y < kHeight) << x << ", " << y;
    return image.at(std::clamp(x, 0, kWidth - 1), std::clamp(y, 0, kHeight - 1));
}

// Root mean square difference over every colour channel of two images of one size, as they are
// seen: sRGB-encoded values in [0, 1].
double rmse(const Image& a, const Image& b) {
    const auto srgb = [](float linear) {
        const double v = std::clamp(double(linear), 0.0, 1.0);
        return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    };
    double sum = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double d = srgb(a.pixels()[i][c]) - srgb(b.pixels()[i][c]);
            sum += d * d;
        }
    return std::sqrt(sum / double(a.pixels().size() * 3));
}

LoadedScene demo() {
    LoadedScene d = loadScene("builtin:demo");
    d.settings.width = kWidth;
    d.settings.height = kHeight;
    d.settings.threads = 2;
    d.settings.legend = false;  // the views' values alone
    return d;
}

}  // namespace

TEST(TeachingDemo, StartsWithShadowMapsOn) {
    EXPECT_EQ(demo().settings.shadows, ShadowTechnique::Map);
    EXPECT_EQ(builtinSceneSettings("spheres").shadows, ShadowTechnique::None);
}

// The sun's shadows are long (it is 21° above the horizon): the sphere's reaches the floor
// 1.9 m from the sphere's centre, and the floor beside it is lit. The area light's shadow of the
// sphere has an umbra (no point of the light seen) and around it a penumbra (part of it seen),
// with the default technique (shadow maps, PCSS) and the ray-traced reference alike.
TEST(TeachingDemo, ShowsLongShadowsAnUmbraAndAPenumbra) {
    const LoadedScene d = demo();
    Renderer renderer(2);
    const Vec3f sunShadow{-1.67f, 0.0f, 0.94f}, sunLit{1.5f, 0.0f, 2.5f};
    const Vec3f umbra{0.0f, 0.0f, 1.2f}, penumbra{0.0f, 0.0f, 3.0f};
    for (ShadowTechnique technique : {ShadowTechnique::Map, ShadowTechnique::RayTraced}) {
        SCOPED_TRACE(toString(technique));
        RenderSettings s = d.settings;
        s.shadows = technique;
        s.view = DebugView::ShadowMask;
        s.shadowOptions.debugLight = lightIndex(d.scene, "sun");
        const Image sun = renderer.render(d.scene, s).image;
        EXPECT_LT(pixelAt(sun, d.scene, sunShadow).x, 0.05f);
        EXPECT_GT(pixelAt(sun, d.scene, sunLit).x, 0.95f);
        s.shadowOptions.debugLight = lightIndex(d.scene, "panel");
        const Image panel = renderer.render(d.scene, s).image;
        EXPECT_LT(pixelAt(panel, d.scene, umbra).x, 0.05f);
        const float partly = pixelAt(panel, d.scene, penumbra).x;
        EXPECT_GT(partly, 0.15f);
        EXPECT_LT(partly, 0.85f);
    }
}

// The haze is plain to see: against the same frame without fog, the RMSE (sRGB, every channel)
// is above 0.04 (it is 0.053; the faint fog of earlier demos gave 0.017), and the floor's far
// part is more than a third fog.
TEST(TeachingDemo, FogIsVisible) {
    LoadedScene d = demo();
    Renderer renderer(2);
    const Frame fogged = renderer.render(d.scene, d.settings);
    Scene clear = d.scene;
    clear.fog.mode = Fog::Mode::None;
    const Frame plain = renderer.render(clear, d.settings);
    const double difference = rmse(fogged.image, plain.image);
    std::printf("demo: RMSE fog against none %.4f\n", difference);
    EXPECT_GT(difference, 0.04);
    // 12 m from the camera along the floor the fog colour is more than a third of the pixel.
    const Vec3f far{-4.0f, 0.0f, -5.5f};
    const Vec3f fogColor = d.scene.fog.color;
    const Vec3f seen = pixelAt(fogged.image, d.scene, far).xyz();
    const Vec3f without = pixelAt(plain.image, d.scene, far).xyz();
    // seen = f·without + (1 − f)·fog: solve for 1 − f on the channel that differs most.
    const float haze = (seen.z - without.z) / (fogColor.z - without.z);
    EXPECT_GT(haze, 0.33f) << seen.z << " " << without.z;
}

// Gouraud's polygonal highlights and its missing pool of spot light on the coarse floor, against
// Phong's: an RMSE above 0.03 over the image, and the pool's centre more than twice as bright
// with Phong (the floor's vertices all lie outside the spot's cone).
TEST(TeachingLowpoly, GouraudAndPhongDifferPlainly) {
    const LoadedScene d = loadScene("builtin:lowpoly");
    RenderSettings s = d.settings;
    s.width = kWidth;
    s.height = kHeight;
    Renderer renderer(2);
    s.shading = ShadingMode::Gouraud;
    const Image gouraud = renderer.render(d.scene, s).image;
    s.shading = ShadingMode::Phong;
    const Image phong = renderer.render(d.scene, s).image;
    const double difference = rmse(gouraud, phong);
    std::printf("lowpoly: RMSE Gouraud against Phong %.4f\n", difference);
    EXPECT_GT(difference, 0.03);
    const Vec3f pool{0.0f, 0.0f, 1.4f};
    EXPECT_GT(pixelAt(phong, d.scene, pool).x, 2.0f * pixelAt(gouraud, d.scene, pool).x);
}

// The overdraw view counts the fragments the pipeline shades, as it draws them: its total is
// the shaded frame's fragment count in every pipeline and option; a depth pre-pass leaves one
// per covered pixel, fewer than without, and front-to-back order fewer than scene order.
TEST(TeachingOverdraw, CountsWhatThePipelineShades) {
    const Scene scene = makeBuiltinScene("demo");
    Renderer renderer(2);
    auto withOptions = [](PipelineKind p, bool prepass, bool frontToBack) {
        RenderSettings s;
        s.width = kWidth;
        s.height = kHeight;
        s.pipeline = p;
        s.forward.depthPrepass = prepass;
        s.forward.sortFrontToBack = frontToBack;
        s.rasterizeTwice = true;  // the pre-pass's second pass as a GPU draws it (depth Equal)
        s.legend = false;
        return s;
    };
    auto fragments = [&](RenderSettings s, DebugView view) {
        s.view = view;
        return renderer.render(scene, s).stats.fragments;
    };
    size_t plain = 0, prepassed = 0, sorted = 0;
    for (auto [pipeline, prepass, frontToBack, out] :
         {std::tuple{PipelineKind::Forward, false, false, &plain},
          {PipelineKind::Forward, true, false, &prepassed},
          {PipelineKind::Forward, false, true, &sorted},
          {PipelineKind::Deferred, false, false, nullptr},
          {PipelineKind::ForwardPlus, false, false, nullptr},
          {PipelineKind::Clustered, false, false, nullptr}}) {
        SCOPED_TRACE(std::string(toString(pipeline)) + (prepass ? " prepass" : "") +
                     (frontToBack ? " front-to-back" : ""));
        const RenderSettings s = withOptions(pipeline, prepass, frontToBack);
        const size_t counted = fragments(s, DebugView::Overdraw);
        EXPECT_EQ(counted, fragments(s, DebugView::Shaded));
        if (out) *out = counted;
    }
    std::printf("demo overdraw: %zu fragments shaded, %zu front to back, %zu after a pre-pass\n",
                plain, sorted, prepassed);
    EXPECT_LT(prepassed, plain);
    EXPECT_LT(sorted, plain);

    // After a pre-pass every covered pixel is shaded once; without, some are shaded twice.
    RenderSettings s = withOptions(PipelineKind::Forward, true, false);
    s.view = DebugView::Overdraw;
    const Image once = renderer.render(scene, s).image;
    s.forward.depthPrepass = false;
    const Image twice = renderer.render(scene, s).image;
    int covered = 0, shadedAgain = 0;
    for (size_t i = 0; i < once.pixels().size(); ++i) {
        const Vec3f c = once.pixels()[i].xyz();
        ASSERT_TRUE(c == overdrawColor(0) || c == overdrawColor(1)) << "pixel " << i;
        covered += c == overdrawColor(1);
        shadedAgain += twice.pixels()[i].xyz() == overdrawColor(2);
    }
    EXPECT_GT(covered, kWidth * kHeight / 2);
    EXPECT_GT(shadedAgain, kWidth * kHeight / 20);
}

// Depth complexity counts every fragment rasterized, hidden or not: at least the overdraw of
// any draw order (the demo's floor comes first, so scene order hides nothing behind it and
// the two are equal), more than front to back.
TEST(TeachingOverdraw, DepthComplexityCountsHiddenFragmentsToo) {
    const Scene scene = makeBuiltinScene("demo");
    Renderer renderer(2);
    RenderSettings s;
    s.width = kWidth;
    s.height = kHeight;
    s.view = DebugView::DepthComplexity;
    const size_t all = renderer.render(scene, s).stats.fragments;
    s.view = DebugView::Overdraw;
    EXPECT_GE(all, renderer.render(scene, s).stats.fragments);
    s.forward.sortFrontToBack = true;
    EXPECT_GT(all, renderer.render(scene, s).stats.fragments);
}

// The shadow-error view judges a technique only where the light reaches: the demo's spot light
// has a shadow map over its cone alone, and outside the cone (the sphere, the cylinder, the
// torus) rays find occluders that do not matter. Almost no false light is left (the box's
// edges, a few pixels at 256 texels).
TEST(TeachingShadowError, IgnoresWhereTheLightDoesNotReach) {
    LoadedScene d = demo();
    RenderSettings s = d.settings;
    s.view = DebugView::ShadowError;
    s.shadowOptions.debugLight = lightIndex(d.scene, "spot");
    s.shadowOptions.mapSize = 256;
    Renderer renderer(2);
    const Image error = renderer.render(d.scene, s).image;
    int falseLight = 0;
    for (const Vec4f& p : error.pixels()) falseLight += p.xyz() == kFalseLightColor;
    EXPECT_LT(falseLight, kWidth * kHeight / 200) << falseLight << " pixels of false light";
}
