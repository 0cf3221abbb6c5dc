// Shadow maps (src/shadows/shadow_map.h) against the ray-traced ground truth and closed forms,
// through the renderer's shadow-mask view and the shaded image: mismatch falls with the map's
// resolution, no acne, no peter-panning, PCF fractional only at edges, PCSS penumbra growing
// with the blocker's height and close to the ray-traced soft shadow, `--shadows raytraced`
// where the closed form says, thread-count independence, no NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "render/renderer.h"
#include "scene/primitives.h"
#include "screen_shadow_fixture.h"
#include "shadows/shadow_map.h"

using namespace lucerna;
using screen_fixture::directional;
using screen_fixture::point;
using screen_fixture::shadowFloor;
using screen_fixture::spot;
using screen_fixture::withBox;
using screen_fixture::withSpheres;
using simd::FloatL;
using simd::MaskL;

namespace {

constexpr int kSize = 320;  // test images are kSize × kSize

// Top-down orthographic camera over the origin, `height` world units tall: pixel (px, py) sees
// ground point x = (px + 0.5 − kSize/2)·height/kSize, z = (py + 0.5 − kSize/2)·height/kSize.
Camera topDown(float height) {
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.eye = {0, 10, 0};
    c.target = {0, 0, 0};
    c.up = {0, 0, -1};
    c.orthoHeight = height;
    c.zNear = 0.1f;
    c.zFar = 50.0f;
    return c;
}

Scene baseScene(float planeSize = 10.0f) {
    Scene s = shadowFloor(0.0f, 1, planeSize);
    s.cameras.push_back(topDown(4.0f));
    return s;
}
Scene boxOnPlane() {
    return withBox(baseScene());
}
Scene spheresOverPlane() {
    return withSpheres(baseScene());
}
Light area(Vec3f pos, float half, int samples) {
    Light l;
    AreaLight a;
    a.position = pos;
    a.normal = {0, -1, 0};
    a.uAxis = {1, 0, 0};
    a.halfWidth = a.halfHeight = half;
    a.samples = samples;
    l.shape = a;
    return l;
}

RenderSettings settings(DebugView view, ShadowTechnique t, int mapSize = 2048, int pcf = 1) {
    RenderSettings s;
    s.width = s.height = kSize;
    s.view = view;
    s.shadows = t;
    s.shadowOptions.mapSize = mapSize;
    s.shadowOptions.pcf = pcf;
    s.legend = false;  // the views' values alone, no colour key over them
    return s;
}

// The shadow-mask view as a kSize² array of visibilities.
std::vector<float> mask(Renderer& r, const Scene& scene, const RenderSettings& s) {
    Frame f = r.render(scene, s);
    EXPECT_EQ(f.stats.nonFiniteValues, 0u);
    std::vector<float> m(size_t(kSize) * kSize);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) m[size_t(y) * kSize + size_t(x)] = f.image.at(x, y).x;
    return m;
}

// Fraction of pixels whose hard visibilities differ.
double mismatch(const std::vector<float>& a, const std::vector<float>& b) {
    size_t differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ += (a[i] > 0.5f) != (b[i] > 0.5f);
    return double(differ) / double(a.size());
}

struct Case {
    const char* name;
    Scene scene;
};

}  // namespace

TEST(ShadowMap, MismatchAgainstRayTracedFallsWithResolution) {
    Renderer r(2);
    const Light lights[] = {directional({-1, -2, -0.5f}), spot({2.0f, 5.0f, 1.0f}, {0, 0, 0}, 40),
                            point({1.5f, 4.0f, 1.0f})};
    const char* lightNames[] = {"directional", "spot", "point"};
    Case cases[] = {{"box on plane", boxOnPlane()}, {"spheres over plane", spheresOverPlane()}};
    for (Case& c : cases)
        for (int li = 0; li < 3; ++li) {
            Scene scene = c.scene;
            scene.lights = {lights[li]};
            const std::vector<float> truth =
                mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::RayTraced));
            double previous = 1.0;
            std::vector<double> m;
            for (int size : {256, 512, 1024, 2048}) {
                m.push_back(mismatch(
                    mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::Map, size)),
                    truth));
                // Halving the texel halves the aliased band; allow a little noise.
                EXPECT_LE(m.back(), previous * 1.05 + 1e-4)
                    << c.name << ", " << lightNames[li] << ", " << size;
                previous = m.back();
            }
            std::printf("mismatch %s, %s: 256 %.4f%%  512 %.4f%%  1024 %.4f%%  2048 %.4f%%\n",
                        c.name, lightNames[li], 100 * m[0], 100 * m[1], 100 * m[2], 100 * m[3]);
            EXPECT_LT(m[3], m[0]) << c.name << ", " << lightNames[li];
            EXPECT_LT(m[3], 0.005) << c.name << ", " << lightNames[li];  // under 0.5% at 2048²
        }
}

TEST(ShadowMap, DirectionalMapFitsTheVisiblePartOfTheScene) {
    // A box on a 100-unit floor seen over 4 units: fitted to the whole floor a 512² map has a
    // texel of 0.2 units, fitted to what the camera sees about 0.01, so its mismatch against
    // the ray-traced mask drops by far more than half.
    Renderer r(2);
    Scene scene = baseScene(100.0f);
    scene.addObject(scene.addMesh(makeBox({1, 1, 1})), 0, translate({0, 0.5f, 0}), "box");
    scene.lights = {directional({-1, -2, -0.5f})};
    const std::vector<float> truth =
        mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::RayTraced));
    RenderSettings s = settings(DebugView::ShadowMask, ShadowTechnique::Map, 512);
    const double fitted = mismatch(mask(r, scene, s), truth);
    s.shadowOptions.fitToView = false;
    const double whole = mismatch(mask(r, scene, s), truth);
    std::printf("512² directional map: mismatch %.4f%% fitted to the view, %.4f%% to the scene\n",
                100 * fitted, 100 * whole);
    EXPECT_LT(fitted, 0.25 * whole);
    EXPECT_LT(fitted, 0.002);
    // A perspective camera inside the scene's bounds looking across it (its view volume cuts
    // the bounds): the fitted map still matches.
    scene.cameras[0] = Camera{};
    scene.cameras[0].eye = {2, 1.5f, 3};
    scene.cameras[0].target = {0, 0.3f, 0};
    scene.cameras[0].zFar = 500;
    s.shadowOptions.fitToView = true;
    s.shadowOptions.mapSize = 2048;
    const std::vector<float> truth2 =
        mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::RayTraced));
    const double inside = mismatch(mask(r, scene, s), truth2);
    std::printf("2048² map, perspective camera: mismatch %.4f%%\n", 100 * inside);
    EXPECT_LT(inside, 0.005);
}

TEST(ShadowMap, LitPlaneHasNoAcne) {
    Renderer r(2);
    Scene scene = baseScene(100.0f);
    scene.cameras[0] = topDown(6.0f);
    // Light at 0° to 84° from the plane's normal, directional, spot and point; hard and PCF.
    std::vector<Light> lights;
    for (float deg : {0.0f, 45.0f, 60.0f, 75.0f, 84.0f}) {
        const float a = deg * float(M_PI) / 180.0f;
        lights.push_back(directional({std::sin(a), -std::cos(a), 0.3f * std::sin(a)}));
    }
    lights.push_back(spot({-6, 1.5f, 0}, {0, 0, 0}, 30));  // about 76° at the centre
    lights.push_back(point({0.5f, 0.6f, 0.2f}));           // up to 79° at the corners
    for (const Light& l : lights)
        for (int pcf : {1, 3}) {
            scene.lights = {l};
            const std::vector<float> m =
                mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::Map, 2048, pcf));
            size_t shadowed = 0;
            for (float v : m) shadowed += v < 1.0f;
            EXPECT_EQ(shadowed, 0u) << "light " << (&l - lights.data()) << ", pcf " << pcf;
        }
}

TEST(ShadowMap, BoxShadowTouchesItsBase) {
    // Sun at 45° travelling along +x: the unit box's shadow covers x ∈ [0.5, 1.5], z ∈ [−0.5, 0.5].
    // Along rows through the box, the first shadowed pixel past the box's +x face must lie within 2
    // pixels (0.025 world units at 80 px per unit) of the ray-traced one.
    Renderer r(2);
    Scene scene = boxOnPlane();
    scene.lights = {directional({1, -1, 0})};
    const std::vector<float> truth =
        mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::RayTraced));
    for (int size : {1024, 2048}) {
        const std::vector<float> m =
            mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::Map, size));
        int worst = 0;
        for (int y = kSize / 2 - 30; y <= kSize / 2 + 30; ++y) {
            // The box's top face is lit in both; the floor starts at x > 0.5 (pixel 200).
            int firstTruth = -1, firstMap = -1;
            for (int x = kSize / 2 + 40; x < kSize && (firstTruth < 0 || firstMap < 0); ++x) {
                if (firstTruth < 0 && truth[size_t(y) * kSize + size_t(x)] < 0.5f) firstTruth = x;
                if (firstMap < 0 && m[size_t(y) * kSize + size_t(x)] < 0.5f) firstMap = x;
            }
            ASSERT_GE(firstTruth, 0);
            ASSERT_GE(firstMap, 0);
            worst = std::max(worst, firstMap - firstTruth);
        }
        std::printf("peter-panning gap at %d²: %d px (80 px per world unit)\n", size, worst);
        EXPECT_LE(worst, 2) << size;
    }
}

TEST(ShadowMap, PcfIsFractionalOnlyNearEdges) {
    Renderer r(2);
    Scene scene = spheresOverPlane();
    scene.lights = {directional({-1, -2, -0.5f})};
    const std::vector<float> truth =
        mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::RayTraced));
    const std::vector<float> m =
        mask(r, scene, settings(DebugView::ShadowMask, ShadowTechnique::Map, 1024, 5));
    // An edge pixel of the truth: a neighbour within `radius` pixels differs.
    const int radius = 5;  // the 5×5 kernel spans ±2 texels of ~1.1 px, plus the bias
    size_t fractional = 0, far = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const float v = m[size_t(y) * kSize + size_t(x)];
            if (v <= 0.0f || v >= 1.0f) continue;
            ++fractional;
            const float t = truth[size_t(y) * kSize + size_t(x)];
            bool edge = false;
            for (int dy = -radius; dy <= radius && !edge; ++dy)
                for (int dx = -radius; dx <= radius && !edge; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= kSize || yy >= kSize) continue;
                    edge = truth[size_t(yy) * kSize + size_t(xx)] != t;
                }
            far += !edge;
        }
    std::printf("PCF 5x5 at 1024²: %zu fractional pixels, %zu away from edges\n", fractional, far);
    EXPECT_GT(fractional, 100u);
    EXPECT_EQ(far, 0u);
}

TEST(ShadowMap, PcssPenumbraWidensWithBlockerHeightAndTracksRayTraced) {
    // A 1×1 light at height 4 over a 0.6-wide plate at height h: the penumbra at the floor is
    // w·h/(4 − h) wide (similar triangles), 0.14 at h = 0.5 and 1.0 at h = 2.
    Renderer r(2);
    double width[2] = {0, 0};
    const float heights[2] = {0.5f, 2.0f};
    for (int i = 0; i < 2; ++i) {
        Scene scene = baseScene();
        Material both;
        both.doubleSided = true;
        const int mat = scene.addMaterial(both);
        scene.addObject(scene.addMesh(makePlane(0.6f, 1)), mat, translate({0, heights[i], 0}),
                        "plate");
        scene.lights = {area({0, 4, 0}, 0.5f, 64)};
        RenderSettings s = settings(DebugView::ShadowMask, ShadowTechnique::Map, 1024);
        const std::vector<float> pcss = mask(r, scene, s);
        s.shadows = ShadowTechnique::RayTraced;
        const std::vector<float> truth = mask(r, scene, s);
        // Penumbra: pixels strictly between umbra and light along the centre row's floor; the
        // plate covers the centre, so count fractional pixels over the whole image instead.
        size_t penumbra = 0, truthPenumbra = 0;
        double err = 0;
        for (size_t k = 0; k < pcss.size(); ++k) {
            penumbra += pcss[k] > 0.02f && pcss[k] < 0.98f;
            truthPenumbra += truth[k] > 0.02f && truth[k] < 0.98f;
            err += std::abs(pcss[k] - truth[k]);
        }
        err /= double(pcss.size());
        width[i] = double(penumbra);
        std::printf(
            "PCSS plate at h = %.1f: penumbra %zu px (ray traced %zu px), mean |error| "
            "%.4f\n",
            heights[i], penumbra, truthPenumbra, err);
        EXPECT_LT(err, 0.03) << heights[i];
    }
    EXPECT_GT(width[1], 2.0 * width[0]);
}

TEST(ShadowMap, MultiMapSoftShadowsWidenWithBlockerHeightAndTrackRayTraced) {
    // The PCSS scene with one hard map per light sample (16 samples): the average of the maps
    // is the ray-traced soft shadow of the same samples up to each map's aliasing, so it tracks
    // the truth closer than PCSS's estimate does; the penumbra grows with the plate's height.
    Renderer r(2);
    double width[2] = {0, 0};
    const float heights[2] = {0.5f, 2.0f};
    for (int i = 0; i < 2; ++i) {
        Scene scene = baseScene();
        Material both;
        both.doubleSided = true;
        const int mat = scene.addMaterial(both);
        scene.addObject(scene.addMesh(makePlane(0.6f, 1)), mat, translate({0, heights[i], 0}),
                        "plate");
        scene.lights = {area({0, 4, 0}, 0.5f, 16)};
        RenderSettings s = settings(DebugView::ShadowMask, ShadowTechnique::Map);
        s.shadowOptions.softShadows = SoftShadows::MultiMap;
        s.shadowOptions.multiMapSize = 1024;
        const std::vector<float> maps = mask(r, scene, s);
        s.shadows = ShadowTechnique::RayTraced;
        const std::vector<float> truth = mask(r, scene, s);
        size_t penumbra = 0, differ = 0;
        double err = 0;
        for (size_t k = 0; k < maps.size(); ++k) {
            penumbra += maps[k] > 0.02f && maps[k] < 0.98f;
            // Visibilities come in steps of 1/16: more than one sample apart is a real error.
            differ += std::abs(maps[k] - truth[k]) > 1.5f / 16.0f;
            err += std::abs(maps[k] - truth[k]);
        }
        err /= double(maps.size());
        width[i] = double(penumbra);
        std::printf(
            "multi-map plate at h = %.1f: penumbra %zu px, mean |error| %.4f, %.3f%% of "
            "pixels more than one sample off\n",
            heights[i], penumbra, err, 100.0 * double(differ) / double(maps.size()));
        EXPECT_LT(err, 0.01) << heights[i];
        EXPECT_LT(double(differ) / double(maps.size()), 0.002) << heights[i];
    }
    EXPECT_GT(width[1], 2.0 * width[0]);
}

TEST(ShadowMap, PenumbraViewColoursUmbraAndPenumbra) {
    // The plate at h = 1 lit by the 1×1 light at (2, 4, 0): its shadow falls beside it (offset
    // 0.67), a blue umbra 0.27 wide in a red → yellow penumbra 0.33 wide; hard shadows (one map
    // from the centre) have an umbra and no penumbra.
    Scene scene = baseScene();
    Material both;
    both.doubleSided = true;
    const int mat = scene.addMaterial(both);
    scene.addObject(scene.addMesh(makePlane(0.6f, 1)), mat, translate({0, 1.0f, 0}), "plate");
    scene.lights = {area({2, 4, 0}, 0.5f, 16)};
    Renderer r(2);
    const auto count = [&](const RenderSettings& s, size_t& umbra, size_t& penumbra) {
        const Frame f = r.render(scene, s);
        umbra = penumbra = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const Vec4f p = f.image.at(x, y);
                umbra += p.x == 0.1f && p.z == 0.35f;
                penumbra += p.x == 1.0f && p.z == 0.0f && p.y > 0.0f && p.y < 1.0f;
            }
    };
    RenderSettings s = settings(DebugView::Penumbra, ShadowTechnique::RayTraced);
    size_t umbra = 0, penumbra = 0;
    count(s, umbra, penumbra);
    EXPECT_GT(penumbra, 1000u);
    EXPECT_GT(umbra, 200u);
    s.shadows = ShadowTechnique::Map;
    s.shadowOptions.softShadows = SoftShadows::Hard;
    count(s, umbra, penumbra);
    EXPECT_EQ(penumbra, 0u);
    EXPECT_GT(umbra, 1500u);
}

TEST(ShadowMap, RayTracedImageHasTheClosedFormShadow) {
    Renderer r(2);
    Scene scene = boxOnPlane();
    scene.lights = {directional({1, -1, 0})};
    RenderSettings s = settings(DebugView::Shaded, ShadowTechnique::RayTraced);
    s.encoding = Encoding::Linear;
    for (ShadowTechnique t : {ShadowTechnique::RayTraced, ShadowTechnique::Map}) {
        s.shadows = t;
        Frame f = r.render(scene, s);
        EXPECT_EQ(f.stats.nonFiniteValues, 0u);
        const float ppu = float(kSize) / 4.0f;  // pixels per world unit
        size_t wrong = 0, checked = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const float wx = (float(x) + 0.5f - kSize / 2) / ppu;
                const float wz = (float(y) + 0.5f - kSize / 2) / ppu;
                if (std::abs(wx) < 0.5f + 2 / ppu && std::abs(wz) < 0.5f + 2 / ppu) continue;
                // Shadow of the unit box under a 45° sun travelling along +x: x ∈ [0.5, 1.5], |z| ≤
                // 0.5.
                const float inside = std::min({wx - 0.5f, 1.5f - wx, 0.5f - std::abs(wz)});
                if (std::abs(inside) < 2 / ppu) continue;  // within 2 px of the edge
                ++checked;
                const float lum = f.image.at(x, y).x;
                wrong += (inside > 0) != (lum < 0.01f);
            }
        EXPECT_GT(checked, size_t(kSize) * kSize / 2);
        EXPECT_EQ(wrong, 0u) << toString(t);
    }
}

TEST(ShadowMap, ImagesDoNotDependOnTheThreadCount) {
    Scene scene = spheresOverPlane();
    scene.lights = {point({1.5f, 4.0f, 1.0f}), area({-1, 3, 0}, 0.4f, 16),
                    directional({-1, -2, -0.5f})};
    for (ShadowTechnique t : {ShadowTechnique::Map, ShadowTechnique::RayTraced})
        for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud}) {
            RenderSettings s = settings(DebugView::Shaded, t, 512, 3);
            s.shading = mode;
            Renderer one(1), two(2), three(3);
            const Frame a = one.render(scene, s), b = two.render(scene, s),
                        c = three.render(scene, s);
            EXPECT_EQ(a.stats.nonFiniteValues, 0u);
            EXPECT_TRUE(a.image.pixels() == b.image.pixels()) << toString(t);
            EXPECT_TRUE(a.image.pixels() == c.image.pixels()) << toString(t);
        }
}

TEST(ShadowMap, DebugViewsAreFiniteAndShowTheMap) {
    Renderer r(2);
    Scene scene = boxOnPlane();
    scene.lights = {spot({2.0f, 5.0f, 1.0f}, {0, 0, 0}, 40)};
    Frame f = r.render(scene, settings(DebugView::ShadowMap, ShadowTechnique::None, 512));
    EXPECT_EQ(f.stats.nonFiniteValues, 0u);
    float lo = 1, hi = 0;
    for (const Vec4f& p : f.image.pixels()) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
    EXPECT_LT(lo, hi);  // depths vary over the map
    bool hasPass = false, hasMemory = false;
    for (const auto& [name, ms] : f.stats.passes) hasPass |= name == "shadows";
    for (const auto& [name, bytes] : f.stats.memory)
        hasMemory |= name == "shadow maps" && bytes >= 512u * 512u * 4u;
    EXPECT_TRUE(hasPass);
    EXPECT_TRUE(hasMemory);
}

TEST(ShadowMap, ScalarAndLaneLookupsAgree) {
    // The lookup is generic in the lane type: 16 lanes give the scalar answers.
    Scene scene = spheresOverPlane();
    scene.lights = {point({1.5f, 4.0f, 1.0f}), area({-1, 3, 0}, 0.4f, 16)};
    ThreadPool pool(2);
    shadows::ShadowMaps maps;
    ShadowOptions o;
    o.mapSize = 512;
    o.pcf = 3;
    maps.build(scene, o, pool);
    for (const shadows::ShadowMap& m : maps.maps()) {
        for (int pack = 0; pack < 64; ++pack) {
            float px[16], pz[16];
            for (int i = 0; i < 16; ++i) {
                px[i] = -2.0f + 4.0f * float((pack * 16 + i) % 37) / 36.0f;
                pz[i] = -2.0f + 4.0f * float((pack * 16 + i) / 37) / 28.0f;
            }
            const shading::Vec3T<FloatL> p{simd::loadUnaligned(px), FloatL(0.0f),
                                           simd::loadUnaligned(pz)};
            const shading::Vec3T<FloatL> n{FloatL(0.0f), FloatL(1.0f), FloatL(0.0f)};
            const FloatL v = shadows::shadowMapVisibility<FloatL>(m, o, p, n, MaskL(true));
            for (int i = 0; i < 16; ++i) {
                const float s = shadows::shadowMapVisibility<float>(m, o, {px[i], 0.0f, pz[i]},
                                                                    {0.0f, 1.0f, 0.0f}, true);
                EXPECT_NEAR(v[i], s, 1e-5f) << pack << " " << i;
            }
        }
    }
}
