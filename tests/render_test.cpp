// The renderer end to end: settings validation, views, determinism across thread counts, no
// NaN, statistics.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/primitives.h"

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
