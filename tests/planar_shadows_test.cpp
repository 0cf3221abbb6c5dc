// Planar projected shadows (src/shadows/planar_shadows.h): the projection matrix in closed
// form, plane detection, the floor's mask against the ray-traced hard shadow (box on a plane:
// directional, spot, point light), casters below the plane or above the light casting nothing,
// overlapping casters darkening once, non-planar receivers named.
#include <gtest/gtest.h>

#include "core/error.h"
#include "screen_shadow_fixture.h"
#include "shadows/planar_shadows.h"

using namespace lucerna;
using namespace screen_fixture;

namespace {

constexpr int kSize = 256;
constexpr double kMaxMismatch = 0.0005;

Scene floorScene() {
    return shadowFloor(0.0f, 4);
}

// Samples restricted to the floor (y = 0, normal up): the only receiver.
shadows::CameraSamples floorOnly(const shadows::CameraSamples& s) {
    shadows::CameraSamples f = s;
    for (size_t i = 0; i < f.covered.size(); ++i)
        if (f.covered[i] && !(std::abs(f.position[i].y) < 1e-4f && f.normal[i].y > 0.99f))
            f.covered[i] = 0;
    return f;
}

struct Result {
    Comparison c;
    std::vector<float> mask;
    shadows::PlanarShadowStats stats;
    size_t shadowed = 0;  // floor pixels with mask 0
};

Result run(const Scene& scene, const std::string& name,
           const Camera& camera = perspectiveCamera({3, 4, 5}, {0, 0.3f, 0})) {
    CameraPass pass(scene, camera, kSize, kSize);
    shadows::PlanarShadows planar;
    Result r;
    r.mask.resize(pass.samples.pixelCount());
    planar.computeMask(pass.frame(scene), 0, r.mask);
    r.stats = planar.stats();
    // The stencil holds 0 (not the receiver), 1 (receiver) or 2 (darkened once), nothing more.
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) EXPECT_LE(pass.target.stencilAt(x, y), 2) << name;
    const std::vector<float> truth = rayTracedMask(scene, pass, 0);
    const shadows::CameraSamples floor = floorOnly(pass.samples);
    writeMask("planar-" + name, pass.samples, r.mask, nullptr);
    writeMask("planar-" + name + "-floor", floor, r.mask, &truth);
    r.c = compare(floor, r.mask, truth);
    for (size_t i = 0; i < r.mask.size(); ++i) {
        EXPECT_TRUE(r.mask[i] == 0.0f || r.mask[i] == 1.0f) << name;
        if (floor.covered[i] && r.mask[i] == 0.0f) ++r.shadowed;
    }
    EXPECT_GT(r.c.covered, size_t(kSize) * kSize / 4) << name;
    EXPECT_LE(r.c.fraction(), kMaxMismatch) << name << ": " << r.c.differ << " of " << r.c.covered;
    EXPECT_EQ(r.c.offEdge, 0u) << name;
    return r;
}

}  // namespace

TEST(PlanarShadows, ProjectionMatrixInClosedForm) {
    const Vec4f floor{0, 1, 0, 0};  // y = 0
    // Point light at (0, 4, 0): (1, 2, 0) projects to (2, 0, 0), (1, 3, -1) to (4, 0, -4).
    const Mat4f m = shadows::planarProjection(floor, {0, 4, 0, 1});
    for (auto [in, want] :
         {std::pair{Vec3f{1, 2, 0}, Vec3f{2, 0, 0}}, std::pair{Vec3f{1, 3, -1}, Vec3f{4, 0, -4}}}) {
        const Vec4f p = m * Vec4f{in.x, in.y, in.z, 1};
        EXPECT_NEAR(p.x / p.w, want.x, 1e-5f);
        EXPECT_NEAR(p.y / p.w, want.y, 1e-5f);
        EXPECT_NEAR(p.z / p.w, want.z, 1e-5f);
    }
    // Directional light travelling along (1, -1, 0): towards it (-1, 1, 0)/√2, at infinity.
    const Mat4f d = shadows::planarProjection(floor, {-0.70710678f, 0.70710678f, 0, 0});
    const Vec4f p = d * Vec4f{0, 2, 1, 1};
    EXPECT_NEAR(p.x / p.w, 2.0f, 1e-5f);
    EXPECT_NEAR(p.y / p.w, 0.0f, 1e-5f);
    EXPECT_NEAR(p.z / p.w, 1.0f, 1e-5f);
    // A tilted plane x + y + z − 1 = 0: every projected point lies on it.
    const Vec4f tilted{0.57735027f, 0.57735027f, 0.57735027f, -0.57735027f};
    const Mat4f t = shadows::planarProjection(tilted, {3, 4, 5, 1});
    const Vec4f q = t * Vec4f{1, 1.5f, 0.2f, 1};
    EXPECT_NEAR((q.x + q.y + q.z) / q.w, 1.0f, 1e-4f);
}

TEST(PlanarShadows, DetectsPlanarMeshes) {
    EXPECT_TRUE(shadows::detectPlane(makePlane(3.0f, 4)).planar);
    EXPECT_FALSE(shadows::detectPlane(makeBox()).planar);
    EXPECT_FALSE(shadows::detectPlane(makeSphere()).planar);
    Mesh bumpy = makePlane(1.0f, 2);
    bumpy.positions[4].y += 0.01f;
    EXPECT_FALSE(shadows::detectPlane(bumpy).planar);
    const shadows::MeshPlane p = shadows::detectPlane(makePlane(2.0f, 1));
    EXPECT_NEAR(std::abs(p.normal.y), 1.0f, 1e-6f);
    EXPECT_NEAR(p.d, 0.0f, 1e-6f);
}

TEST(PlanarShadows, BoxOnPlaneMatchesRayTracedOnThePlane) {
    const Light lights[] = {directional({-1, -2, -0.5f}), spot({2.0f, 5.0f, 1.0f}, {0, 0, 0}, 40),
                            point({1.5f, 4.0f, 1.0f})};
    const char* names[] = {"box-directional", "box-spot", "box-point"};
    for (int i = 0; i < 3; ++i) {
        Scene scene = floorScene();
        scene.addObject(scene.addMesh(makeBox({1, 1, 1})), 0,
                        translate({0, 0.5f, 0}) * rotate(20.0f, {0, 1, 0}), "box");
        scene.lights = {lights[i]};
        const Result r = run(scene, names[i]);
        EXPECT_EQ(r.stats.receivers, 1);
        EXPECT_EQ(r.stats.nonPlanar, 1);  // the box receives nothing: the method's limit
        EXPECT_GT(r.shadowed, 100u) << names[i];
        std::printf("%s: %zu of %zu floor pixels differ, %.2f ms\n", names[i], r.c.differ,
                    r.c.covered, r.stats.totalMs);
    }
}

TEST(PlanarShadows, CastersBelowThePlaneOrAboveTheLightCastNothing) {
    Scene scene = floorScene();
    const int box = scene.addMesh(makeBox({1, 1, 1}));
    scene.addObject(box, 0, translate({0.3f, -1.5f, 0}), "below");    // under the floor
    scene.addObject(box, 0, translate({0.8f, 4.0f, 0.5f}), "above");  // above the light
    scene.lights = {point({0.5f, 2.5f, 0.3f})};
    const Result r = run(scene, "nothing-cast", perspectiveCamera({2, 6, 4}, {0, 0, 0}));
    EXPECT_EQ(r.shadowed, 0u);
    EXPECT_EQ(r.stats.projectedTriangles, 0u);  // everything clipped away
}

TEST(PlanarShadows, OverlappingCastersDarkenOnce) {
    Scene scene = floorScene();
    const int box = scene.addMesh(makeBox({1, 1, 1}));
    scene.addObject(box, 0, translate({0, 0.5f, 0}), "low");
    scene.addObject(box, 0, translate({0.3f, 2.0f, 0.2f}) * scale({1.2f, 0.3f, 1.2f}), "high");
    scene.lights = {directional({1.0f, -1.5f, 0.4f})};
    const Result r = run(scene, "overlap");
    EXPECT_GT(r.shadowed, 100u);
}

TEST(PlanarShadows, BadInputIsAnError) {
    Scene scene = floorScene();
    scene.lights = {point({1, 3, 1})};
    CameraPass pass(scene, perspectiveCamera({3, 4, 5}, {0, 0, 0}), 64, 64);
    shadows::PlanarShadows planar;
    std::vector<float> small(10);
    EXPECT_THROW(planar.computeMask(pass.frame(scene), 0, small), lucerna::Error);
    std::vector<float> mask(pass.samples.pixelCount());
    EXPECT_THROW(planar.computeMask(pass.frame(scene), 1, mask), lucerna::Error);
}
