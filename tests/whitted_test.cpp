// Whitted and distributed ray tracing (src/global): the same equation as the raster path, the
// reflected and refracted rays against closed-form geometry, Fresnel, soft shadows against the
// analytic penumbra, the thin lens, determinism and bad parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "global/camera_rays.h"
#include "global/distributed.h"
#include "global/sample_sequence.h"
#include "global/whitted.h"
#include "render/renderer.h"
#include "scene/primitives.h"
#include "scene/scene_builder.h"

using namespace lucerna;

namespace {

RenderSettings traced(RenderMethod method, int w, int h) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.method = method;
    s.encoding = Encoding::Linear;
    return s;
}

Camera lookAt(Vec3f eye, Vec3f target, float fov = 45.0f) {
    Camera c;
    c.eye = eye;
    c.target = target;
    c.fovYDeg = fov;
    c.zNear = 0.05f;
    c.zFar = 100.0f;
    return c;
}

Light withAttenuation(Light l) {
    l.attenuation.model = Attenuation::Model::InverseSquare;
    return l;
}

// A floor, a sphere, a box and a torus under one light of `type`, textured floor.
Scene lightScene(LightType type) {
    Scene s;
    s.ambient = Color3f{0.08f};
    s.background = {0.1f, 0.12f, 0.2f};
    const int floor =
        s.addMaterial(makePhongMaterial("floor", {0.7f, 0.7f, 0.65f}, Color3f{0.2f}, 16.0f));
    const int red =
        s.addMaterial(makePhongMaterial("red", {0.8f, 0.1f, 0.1f}, Color3f{0.6f}, 64.0f));
    const int blue =
        s.addMaterial(makePhongMaterial("blue", {0.1f, 0.2f, 0.8f}, Color3f{0.3f}, 8.0f));
    s.addObject(s.addMesh(makePlane(8.0f, 8)), floor, Mat4f::identity(), "floor");
    s.addObject(s.addMesh(makeSphere(0.6f, 48, 24)), red, translate({-0.7f, 0.6f, 0}), "sphere");
    s.addObject(s.addMesh(makeBox({0.8f, 0.8f, 0.8f})), blue,
                translate({0.9f, 0.4f, 0.3f}) * rotate(25.0f, {0, 1, 0}), "box");
    Light l;
    switch (type) {
        case LightType::Directional:
            l.shape = DirectionalLight{normalize(Vec3f{-0.4f, -1.0f, -0.3f})};
            break;
        case LightType::Point:
            l = withAttenuation(l);
            l.shape = PointLight{{1.5f, 3.0f, 2.0f}};
            l.intensity = 12.0f;
            break;
        case LightType::Spot: {
            l = withAttenuation(l);
            SpotLight sp;
            sp.position = {0.5f, 3.5f, 1.5f};
            sp.direction = normalize(Vec3f{-0.3f, -3.5f, -1.3f});
            sp.cone = SpotLight::Cone::Smooth;
            sp.innerDeg = 20, sp.outerDeg = 30;
            l.shape = sp;
            l.intensity = 14.0f;
            break;
        }
        case LightType::Area: {
            l = withAttenuation(l);
            AreaLight a;
            a.position = {0.0f, 3.0f, 1.0f};
            a.normal = {0, -1, 0};
            a.halfWidth = 0.6f, a.halfHeight = 0.4f;
            a.samples = 16;
            l.shape = a;
            l.intensity = 12.0f;
            break;
        }
    }
    s.lights.push_back(l);
    s.cameras.push_back(lookAt({1.5f, 2.2f, 4.5f}, {0, 0.4f, 0}));
    return s;
}

struct Difference {
    float max = 0;
    int over = 0;  // pixels with a channel more than the tolerance apart
};
Difference compare(const Image& a, const Image& b, float tolerance) {
    Difference d;
    for (size_t i = 0; i < a.pixels().size(); ++i) {
        float m = 0;
        for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(a.pixels()[i][c] - b.pixels()[i][c]));
        d.max = std::max(d.max, m);
        d.over += m > tolerance;
    }
    return d;
}

Color3f pixel(const Image& img, int x, int y) {
    const Vec4f& p = img.at(x, y);
    return {p.x, p.y, p.z};
}

Material black(std::string name) {
    Material m = makePhongMaterial(std::move(name), Color3f{0.0f}, Color3f{0.0f}, 1.0f);
    m.ambient = Color3f{0.0f};
    return m;
}
Material glowing(std::string name, Color3f emission) {
    Material m = black(std::move(name));
    m.emission = emission;
    return m;
}

Camera orthographic(Vec3f eye, Vec3f target, float height) {
    Camera c = lookAt(eye, target);
    c.projection = Camera::Projection::Orthographic;
    c.orthoHeight = height;
    c.zNear = 0.0f;
    return c;
}

// The centroid (pixels, x right, y down) of the pixels whose red channel exceeds `threshold`.
Vec2f redCentroid(const Image& img, float threshold, int& count) {
    double sx = 0, sy = 0;
    count = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if (img.at(x, y).x > threshold) sx += x + 0.5, sy += y + 0.5, ++count;
    return count ? Vec2f{float(sx / count), float(sy / count)} : Vec2f{-1, -1};
}

// A mirror at 45° (normal (1, 0, 1)/√2 through (0, 0, −5)) before an orthographic camera
// looking down −z, and a glowing red ball at (3, 0.5, −5.5), beside the view: its mirror image
// is the point (0.5, 0.5, −8), seen at world (x, y) = (0.5, 0.5).
Scene mirrorScene(float reflectivity) {
    Scene s;
    s.ambient = Color3f{0.0f};
    Material mirror = black("mirror");
    mirror.reflectivity = reflectivity;
    const int m = s.addMaterial(mirror);
    const int ball = s.addMaterial(glowing("ball", {1.0f, 0.2f, 0.1f}));
    s.addObject(s.addMesh(makePlane(12.0f)), m,
                translate({0, 0, -5}) * rotate(45.0f, {0, 1, 0}) * rotate(90.0f, {1, 0, 0}),
                "mirror");
    s.addObject(s.addMesh(makeSphere(0.3f, 48, 24)), ball, translate({3.0f, 0.5f, -5.5f}), "ball");
    s.cameras.push_back(orthographic({0, 0, 0}, {0, 0, -1}, 4.0f));
    return s;
}

}  // namespace

// The same equation, one implementation: without mirrors or glass, Whitted's image is the
// raster image with ray-traced shadows, for every light type and shading frequency.
TEST(Whitted, WithoutMirrorsOrGlassIsTheRasterImageWithRayTracedShadows) {
    Renderer r(2);
    for (LightType type :
         {LightType::Directional, LightType::Point, LightType::Spot, LightType::Area})
        for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat}) {
            const Scene scene = lightScene(type);
            RenderSettings raster = traced(RenderMethod::Raster, 320, 180);
            raster.shading = mode;
            raster.shadows = ShadowTechnique::RayTraced;
            RenderSettings whitted = raster;
            whitted.method = RenderMethod::Whitted;
            const Image a = r.render(scene, raster).image;
            const Image b = r.render(scene, whitted).image;
            const Difference d = compare(a, b, 1.0f / 255.0f);
            // A pixel centre on an edge can fall on either side of it in the two (the
            // rasterizer's fill rule, Embree's watertight test), on a silhouette or, with flat
            // shading, between two facets: at most 0.05 % of the pixels.
            EXPECT_LE(d.over, 320 * 180 / 2000)
                << toString(type) << " " << toString(mode) << ": max " << d.max;
        }
}

TEST(Whitted, FogAndTexturesMatchTheRasterPath) {
    Renderer r(2);
    Scene scene = lightScene(LightType::Point);
    scene.fog.mode = Fog::Mode::Exponential2;
    scene.fog.density = 0.15f;
    scene.fog.color = {0.5f, 0.5f, 0.55f};
    scene.textures.push_back({});
    Image checker(64, 64);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            checker.at(x, y) =
                ((x / 8 + y / 8) % 2) ? Vec4f{0.9f, 0.9f, 0.9f, 1} : Vec4f{0.2f, 0.2f, 0.2f, 1};
    scene.textures.back().image = TexelImage(std::move(checker));
    scene.materials[0].diffuseMap.texture = 0;
    scene.materials[0].diffuseMap.scale = {4, 4};
    RenderSettings raster = traced(RenderMethod::Raster, 320, 180);
    raster.shadows = ShadowTechnique::RayTraced;
    RenderSettings whitted = raster;
    whitted.method = RenderMethod::Whitted;
    const Difference d =
        compare(r.render(scene, raster).image, r.render(scene, whitted).image, 1.0f / 255.0f);
    // Ray differentials and the 2×2 quads' differences pick nearly the same mip level.
    EXPECT_LE(d.over, 320 * 180 / 200) << "max " << d.max;
}

TEST(Whitted, APlaneMirrorShowsTheMarkerAtItsMirroredPixel) {
    Renderer r(2);
    const int w = 200, h = 200;  // 4 × 4 world units: 50 pixels per unit
    const Image full = r.render(mirrorScene(1.0f), traced(RenderMethod::Whitted, w, h)).image;
    int count = 0;
    const Vec2f c = redCentroid(full, 0.5f, count);
    // World (0.5, 0.5) is pixel (100 + 25, 100 − 25).
    EXPECT_NEAR(c.x, 125.0f, 0.5f);
    EXPECT_NEAR(c.y, 75.0f, 0.5f);
    // The ball's disk, radius 0.3 → 15 pixels: π·15² ≈ 707 pixels.
    EXPECT_NEAR(float(count), kPi * 15.0f * 15.0f, 40.0f);
    const Color3f centre = pixel(full, 125, 75);
    EXPECT_NEAR(centre.x, 1.0f, 1e-4f);
    EXPECT_NEAR(centre.y, 0.2f, 1e-4f);
    // The raster path shows the mirror's local terms only: black.
    EXPECT_LT(
        pixel(r.render(mirrorScene(1.0f), traced(RenderMethod::Raster, w, h)).image, 125, 75).x,
        1e-6f);
    // Reflectivity 0.5: half the reflected light, pixel for pixel.
    const Image half = r.render(mirrorScene(0.5f), traced(RenderMethod::Whitted, w, h)).image;
    for (int y = 0; y < h; y += 7)
        for (int x = 0; x < w; x += 7)
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(half.at(x, y)[k], 0.5f * full.at(x, y)[k], 1e-5f) << x << "," << y;
}

TEST(Whitted, MaxDepthZeroTracesNoReflection) {
    Renderer r(1);
    RenderSettings s = traced(RenderMethod::Whitted, 100, 100);
    s.trace.maxDepth = 0;
    int count = 0;
    redCentroid(r.render(mirrorScene(1.0f), s).image, 0.5f, count);
    EXPECT_EQ(count, 0);
}

TEST(Whitted, SnellAndSchlick) {
    // Fresnel at normal incidence is ((n − 1)/(n + 1))², from either side.
    for (float n : {1.33f, 1.5f, 2.4f}) {
        const float f0 = (n - 1) * (n - 1) / ((n + 1) * (n + 1));
        EXPECT_NEAR(global::schlickReflectance(1.0f, 1.0f, n), f0, 1e-6f);
        EXPECT_NEAR(global::schlickReflectance(1.0f, n, 1.0f), f0, 1e-6f);
        EXPECT_NEAR(global::schlickReflectance(0.0f, 1.0f, n), 1.0f, 1e-6f);
    }
    // Total internal reflection above the critical angle asin(1/1.5) = 41.81°, from glass.
    const Vec3f n{0, 0, 1};
    for (float deg : {10.0f, 30.0f, 41.5f, 42.0f, 60.0f, 89.0f}) {
        const float a = radians(deg);
        const Vec3f d{std::sin(a), 0, -std::cos(a)};
        Vec3f t;
        const bool refracted = global::refractDirection(d, n, 1.5f, t);
        EXPECT_EQ(refracted, deg < 41.81f) << deg;
        EXPECT_EQ(global::schlickReflectance(std::cos(a), 1.5f, 1.0f) == 1.0f, deg > 41.82f) << deg;
        if (refracted) {  // Snell: n₁ sin θ₁ = n₂ sin θ₂
            EXPECT_NEAR(1.5f * std::sin(a), std::hypot(t.x, t.y), 1e-5f) << deg;
            EXPECT_NEAR(length(t), 1.0f, 1e-6f);
        }
    }
}

// A glass slab of thickness t tilted by θ displaces the rays crossing it sideways by
// t·sin(θ − θt)/cos θt (θt from Snell's law): an orthographic camera sees a glowing stripe behind
// it shifted by that much.
TEST(Whitted, AGlassSlabDisplacesTheRayByTheClosedFormOffset) {
    const float t = 1.0f, ior = 1.5f, theta = radians(35.0f);
    Scene s;
    s.ambient = Color3f{0.0f};
    Material glass = black("glass");
    glass.opacity = 0.0f;
    glass.ior = ior;
    const int g = s.addMaterial(glass);
    const int stripe = s.addMaterial(glowing("stripe", {1.0f, 0.0f, 0.0f}));
    s.addObject(s.addMesh(makeBox({6.0f, 6.0f, t})), g,
                translate({0, 0, -4}) * rotate(35.0f, {0, 1, 0}), "slab");
    s.addObject(s.addMesh(makeBox({0.1f, 8.0f, 0.1f})), stripe, translate({0, 0, -9}), "stripe");
    s.cameras.push_back(orthographic({0, 0, 0}, {0, 0, -1}, 4.0f));
    Renderer r(2);
    const int w = 400, h = 400;  // 100 pixels per unit
    int count = 0;
    const Vec2f direct = redCentroid(r.render(
                                          [&] {
                                              Scene bare = s;
                                              bare.objects.erase(bare.objects.begin());
                                              return bare;
                                          }(),
                                          traced(RenderMethod::Whitted, w, h))
                                         .image,
                                     0.5f, count);
    ASSERT_GT(count, 0);
    const Vec2f seen =
        redCentroid(r.render(s, traced(RenderMethod::Whitted, w, h)).image, 0.5f, count);
    ASSERT_GT(count, 0);
    const float thetaT = std::asin(std::sin(theta) / ior);
    const float offset = t * std::sin(theta - thetaT) / std::cos(thetaT);  // 0.2216 units
    EXPECT_NEAR(std::abs(seen.x - direct.x), offset * 100.0f, 0.6f);
    EXPECT_NEAR(seen.y, direct.y, 0.5f);
}

// A sphere of ior 1, opacity 0 and black local terms changes no ray's course or colour (and,
// letting shadow rays through, casts no shadow): the image is the one without it.
TEST(Whitted, AnInvisibleSphereLeavesTheImageUnchanged) {
    Scene with = lightScene(LightType::Point);
    Scene without = with;
    Material ghost = black("ghost");
    ghost.opacity = 0.0f;
    ghost.ior = 1.0f;
    with.objects[1].material = with.addMaterial(ghost);  // the red sphere becomes a ghost
    without.objects.erase(without.objects.begin() + 1);
    Renderer r(2);
    RenderSettings s = traced(RenderMethod::Whitted, 320, 180);
    const Difference d =
        compare(r.render(with, s).image, r.render(without, s).image, 1.0f / 255.0f);
    EXPECT_EQ(d.over, 0) << "max " << d.max;
}

TEST(Whitted, TheSameImageForAnyThreadCount) {
    for (RenderMethod m : {RenderMethod::Whitted, RenderMethod::Distributed}) {
        Scene scene = mirrorScene(0.7f);
        scene.lights = lightScene(LightType::Area).lights;
        RenderSettings s = traced(m, 96, 64);
        s.trace.spp = 4;
        s.trace.filter = PixelFilter::Gaussian;
        Renderer one(1), two(2);
        const Image a = one.render(scene, s).image, b = two.render(scene, s).image;
        EXPECT_EQ(compare(a, b, 0.0f).over, 0) << toString(m);
    }
}

TEST(Whitted, BadParametersAreCleanErrors) {
    Renderer r(1);
    const Scene scene = mirrorScene(1.0f);
    const auto message = [&](RenderSettings s, const Scene& sc) {
        try {
            r.render(sc, s);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    RenderSettings s = traced(RenderMethod::Whitted, 16, 16);
    s.trace.spp = 0;
    EXPECT_NE(message(s, scene).find("trace.spp (--spp)"), std::string::npos) << message(s, scene);
    s = traced(RenderMethod::Distributed, 16, 16);
    s.trace.maxDepth = -1;
    EXPECT_NE(message(s, scene).find("trace.max_depth (--max-depth)"), std::string::npos);
    s = traced(RenderMethod::Whitted, 16, 16);
    s.view = DebugView::Depth;
    EXPECT_NE(message(s, scene).find("--method raster"), std::string::npos);
    Scene lens = scene;
    lens.cameras[0].projection = Camera::Projection::Perspective;
    lens.cameras[0].zNear = 0.1f;
    lens.cameras[0].aperture = -0.1f;
    EXPECT_NE(message(traced(RenderMethod::Distributed, 16, 16), lens).find("aperture"),
              std::string::npos);
}

namespace {

// Distributed ray tracing's soft shadow: a square light (side 1, facing down, 4 units up) over
// a floor, an opaque plate at height 2 covering x < 0. An orthographic camera at (3, 1, 0)
// looks under the plate at the floor's penumbra, x ∈ [−0.5, 0.5].
Scene penumbraScene(bool plate) {
    Scene s;
    s.ambient = Color3f{0.0f};
    const int floor = s.addMaterial(makePhongMaterial("floor", Color3f{1.0f}, Color3f{0.0f}, 1.0f));
    s.materials[size_t(floor)].ambient = Color3f{0.0f};
    s.addObject(s.addMesh(makePlane(8.0f)), floor, Mat4f::identity(), "floor");
    if (plate)
        s.addObject(s.addMesh(makeBox({4.0f, 0.02f, 6.0f})), s.addMaterial(black("plate")),
                    translate({-2.0f, 2.0f, 0}), "plate");
    Light l;
    AreaLight a;
    a.position = {0, 4, 0};
    a.normal = {0, -1, 0};
    a.uAxis = {1, 0, 0};
    a.halfWidth = a.halfHeight = 0.5f;
    a.samples = 16;
    l.shape = a;
    l.attenuation.model = Attenuation::Model::InverseSquare;
    l.intensity = 8.0f;
    l.specular = Color3f{0.0f};
    s.lights.push_back(l);
    s.cameras.push_back(orthographic({3, 1, 0}, {0, 0, 0}, 1.2f));
    return s;
}

// The exact fraction of the light's direct illumination that reaches floor point (x, 0, z) past
// the plate's edge: ∫ V·cosθl·cosθr/d² dA over the light, against the same without V (a
// 400 × 400 midpoint rule).
float penumbraFraction(float x, float z) {
    double lit = 0, all = 0;
    constexpr int N = 400;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            const double u = -0.5 + (i + 0.5) / N, w = -0.5 + (j + 0.5) / N;
            const double dx = u - x, dy = 4.0, dz = w - z;
            const double d2 = dx * dx + dy * dy + dz * dz;
            const double g = (dy * dy) / (d2 * d2);  // cosθl·cosθr/d², both cos = dy/d
            all += g;
            // The segment crosses y = 2 at x + dx/2: blocked where that is < 0.
            if (x + 0.5 * dx >= 0) lit += g;
        }
    return float(lit / all);
}

// The floor point pixel (px, py) of penumbraScene's camera sees.
Vec3f floorPoint(int px, int py, int w, int h) {
    Camera c = penumbraScene(false).cameras[0];
    const global::CameraRays rays(c, w, h);
    Vec3f o, d;
    rays.ray(float(px) + 0.5f, float(py) + 0.5f, {0.5f, 0.5f}, o, d);
    return o + d * (-o.y / d.y);
}

// RMS error of the shadowed fraction against penumbraFraction over the middle columns' pixels
// (the image's rows run across the penumbra, its columns along the plate's edge).
float penumbraError(int spp, float& maxError) {
    const int w = 20, h = 120;
    Renderer r(2);
    RenderSettings s = traced(RenderMethod::Distributed, w, h);
    s.trace.spp = spp;
    s.trace.seed = 7;
    const Image shadowed = r.render(penumbraScene(true), s).image;
    const Image open = r.render(penumbraScene(false), s).image;
    double sum = 0;
    int n = 0;
    maxError = 0;
    for (int y = 0; y < h; ++y)
        for (int x = w / 2 - 2; x <= w / 2 + 2; ++x) {
            const Vec3f p = floorPoint(x, y, w, h);
            if (std::abs(p.x) > 0.6f) continue;
            const float measured = shadowed.at(x, y).x / open.at(x, y).x;
            const float e = measured - penumbraFraction(p.x, p.z);
            sum += double(e) * e;
            maxError = std::max(maxError, std::abs(e));
            ++n;
        }
    EXPECT_GT(n, 150);
    return float(std::sqrt(sum / n));
}

}  // namespace

TEST(Distributed, TheSoftShadowMatchesTheAnalyticPenumbra) {
    float maxError = 0;
    const float rms = penumbraError(256, maxError);
    EXPECT_LT(maxError, 0.02f);
    EXPECT_LT(rms, 0.01f);
}

TEST(Distributed, ThePenumbraErrorFallsAtLeastAsOneOverRootSpp) {
    float e[4], m;
    const int spp[4] = {4, 16, 64, 256};
    for (int i = 0; i < 4; ++i) e[i] = penumbraError(spp[i], m);
    std::printf("penumbra RMS error: %g (4 spp), %g (16), %g (64), %g (256)\n", e[0], e[1], e[2],
                e[3]);
    for (int i = 1; i < 4; ++i) {
        // Each 4× the samples at least halves the error, within 20 % (stratified samples of a
        // smooth integrand do better than 1/√N).
        EXPECT_LT(e[i], e[i - 1] * 0.5f * 1.2f)
            << spp[i] << " spp: " << e[i] << " after " << e[i - 1];
    }
}

namespace {

// A small glowing ball (radius 0.02) at depth z before a thin-lens camera (aperture 0.4, focus
// at 8) in the dark: its image's spread, as the radius of a uniform disk with the same second
// moment, in units of the focus plane.
float blurRadius(float z) {
    Scene s;
    s.ambient = Color3f{0.0f};
    s.addObject(s.addMesh(makeSphere(0.02f, 24, 12)), s.addMaterial(glowing("ball", Color3f{1.0f})),
                translate({0, 0, -z}), "ball");
    Camera c = lookAt({0, 0, 0}, {0, 0, -1}, 2.0f * degrees(std::atan(0.125f)));
    c.aperture = 0.4f;
    c.focusDistance = 8.0f;
    s.cameras.push_back(c);
    const int size = 200;  // the focus plane's 2 × 2 units: 100 pixels per unit
    Renderer r(2);
    RenderSettings settings = traced(RenderMethod::Distributed, size, size);
    settings.trace.spp = 64;
    const Image img = r.render(s, settings).image;
    double sum = 0, sx = 0, sy = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const double v = img.at(x, y).x;
            sum += v, sx += v * (x + 0.5), sy += v * (y + 0.5);
        }
    const double cx = sx / sum, cy = sy / sum;
    double m2 = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
            m2 += img.at(x, y).x * (dx * dx + dy * dy);
        }
    // Pixels → focus-plane units; a disk of radius R has E[r²] = R²/2.
    return float(std::sqrt(2.0 * m2 / sum)) / 100.0f;
}

}  // namespace

TEST(Distributed, ThinLensKeepsTheFocusPlaneSharpAndBlursToTheCircleOfConfusion) {
    // In focus: the ball's own image, radius 0.02 (and the pixels' own spread).
    EXPECT_LT(blurRadius(8.0f), 0.03f);
    // At depth 4: a circle of confusion of diameter 0.4·|4 − 8|/4 = 0.4 on the focus plane,
    // convolved with the ball's image (radius 0.02·8/4 = 0.04): R² = 0.2² + 0.04².
    EXPECT_NEAR(blurRadius(4.0f), std::sqrt(0.2f * 0.2f + 0.04f * 0.04f), 0.01f);
}

// The per-pixel sequence keeps Sobol's (0, 2) property through the scrambles: the first 2^k
// points of every dimension pair put exactly one point in each elementary interval of area
// 2^−k; different pixels and pairs get different points.
TEST(SampleSequence, EveryPowerOfTwoPrefixIsStratifiedInEachPair) {
    for (uint32_t pixel : {0u, 1u, 12345u})
        for (uint32_t pair : {0u, 1u, 5u}) {
            const global::PixelSequence seq(pixel, 3);
            for (int k : {2, 4, 6}) {
                const int n = 1 << k;
                for (int a = 0; a <= k; ++a) {  // intervals of 2^−a × 2^−(k−a)
                    std::vector<int> cells(size_t(n), 0);
                    for (int i = 0; i < n; ++i) {
                        const Vec2f p = seq.point2(uint32_t(i), pair);
                        const int cx = int(p.x * float(1 << a)),
                                  cy = int(p.y * float(1 << (k - a)));
                        ++cells[size_t(cy * (1 << a) + cx)];
                    }
                    for (int c : cells)
                        ASSERT_EQ(c, 1) << pixel << " " << pair << " " << k << " " << a;
                }
            }
        }
    const Vec2f a = global::PixelSequence(1, 0).point2(0, 0),
                b = global::PixelSequence(2, 0).point2(0, 0),
                c = global::PixelSequence(1, 0).point2(0, 1);
    EXPECT_NE(a.x, b.x);
    EXPECT_NE(a.x, c.x);
}
