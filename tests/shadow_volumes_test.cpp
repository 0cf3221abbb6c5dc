// Shadow volumes (src/shadows/shadow_volumes.h) against the ray-traced hard shadow at the camera
// pass's samples: box on a plane (directional, spot, point), spheres over a plane, a torus that
// shadows itself, the camera inside a shadow volume, open meshes, a light inside a closed mesh,
// orthographic cameras; adjacency and closedness of the primitives.
#include <gtest/gtest.h>

#include "core/error.h"
#include "scene/builtin_scenes.h"
#include "screen_shadow_fixture.h"
#include "shadows/shadow_volumes.h"

using namespace lucerna;
using namespace screen_fixture;

namespace {

constexpr int kSize = 256;
// At most 0.05% of the covered pixels differ, each within one pixel of a mask edge.
constexpr double kMaxMismatch = 0.0005;

Scene floorScene() {
    return shadowFloor();
}
Scene boxOnPlane() {
    return withBox(shadowFloor());
}
Scene spheresOverPlane() {
    return withSpheres(shadowFloor());
}
Scene selfShadowing() {
    return withTorus(shadowFloor(), 1.2f, 55.0f);
}

struct Result {
    Comparison c;
    shadows::ShadowVolumeStats stats;
};

Result run(const Scene& scene, const Camera& camera, const std::string& name) {
    CameraPass pass(scene, camera, kSize, kSize);
    shadows::ShadowVolumes volumes;
    std::vector<float> mask(pass.samples.pixelCount());
    volumes.computeMask(pass.frame(scene), 0, mask);
    const std::vector<float> truth = rayTracedMask(scene, pass, 0);
    writeMask("volumes-" + name, pass.samples, mask, &truth);
    Result r{compare(pass.samples, mask, truth), volumes.stats()};
    EXPECT_GT(r.c.covered, size_t(kSize) * kSize / 4) << name;
    EXPECT_LE(r.c.fraction(), kMaxMismatch) << name << ": " << r.c.differ << " of " << r.c.covered;
    EXPECT_EQ(r.c.offEdge, 0u) << name;
    // The mask is hard.
    for (float v : mask) EXPECT_TRUE(v == 0.0f || v == 1.0f) << name;
    return r;
}

}  // namespace

TEST(ShadowVolumes, PrimitivesAreClosedThePlaneIsOpen) {
    EXPECT_TRUE(shadows::buildAdjacency(makeBox()).closed);
    EXPECT_TRUE(shadows::buildAdjacency(makeSphere(0.5f, 16, 8)).closed);
    EXPECT_TRUE(shadows::buildAdjacency(makeTorus()).closed);
    EXPECT_TRUE(shadows::buildAdjacency(makeCylinder()).closed);
    EXPECT_FALSE(shadows::buildAdjacency(makePlane(1.0f, 2)).closed);
    // Without welding the box (24 vertices, split normals) would not be closed: every edge of
    // one face pairs with its neighbour's only through equal positions.
    Mesh box = makeBox();
    const shadows::MeshAdjacency a = shadows::buildAdjacency(box);
    for (int32_t o : a.opposite) EXPECT_GE(o, 0);
    // An open box: no top.
    box.indices.resize(box.indices.size() - 6);
    EXPECT_FALSE(shadows::buildAdjacency(box).closed);
}

TEST(ShadowVolumes, BoxOnPlaneMatchesRayTraced) {
    const Light lights[] = {directional({-1, -2, -0.5f}), spot({2.0f, 5.0f, 1.0f}, {0, 0, 0}, 40),
                            point({1.5f, 4.0f, 1.0f})};
    const char* names[] = {"box-directional", "box-spot", "box-point"};
    for (int i = 0; i < 3; ++i) {
        Scene scene = boxOnPlane();
        scene.lights = {lights[i]};
        const Result r = run(scene, perspectiveCamera({3, 4, 5}, {0, 0.3f, 0}), names[i]);
        EXPECT_EQ(r.stats.closedMeshes, 1) << names[i];
        EXPECT_EQ(r.stats.openMeshes, 1) << names[i];  // the floor
        std::printf("%s: %zu of %zu differ, %.2f ms (depth %.2f, volumes %.2f)\n", names[i],
                    r.c.differ, r.c.covered, r.stats.totalMs, r.stats.depthMs, r.stats.volumeMs);
    }
}

TEST(ShadowVolumes, SpheresOverPlaneMatchRayTraced) {
    const Light lights[] = {directional({-1, -2, -0.5f}), point({1.5f, 4.0f, 1.0f})};
    for (int i = 0; i < 2; ++i) {
        Scene scene = spheresOverPlane();
        scene.lights = {lights[i]};
        const Result r = run(scene, perspectiveCamera({2, 5, 5}, {0, 0.5f, 0}),
                             i == 0 ? "spheres-directional" : "spheres-point");
        EXPECT_EQ(r.stats.closedMeshes, 2);
        std::printf("spheres %d: %zu of %zu differ\n", i, r.c.differ, r.c.covered);
    }
}

TEST(ShadowVolumes, SelfShadowingTorusMatchesRayTraced) {
    for (int i = 0; i < 2; ++i) {
        Scene scene = selfShadowing();
        scene.lights = {i == 0 ? directional({0.4f, -2, -0.7f}) : point({-1.0f, 4.0f, 1.5f})};
        const Result r = run(scene, perspectiveCamera({0.5f, 3.5f, 3.5f}, {0, 0.9f, 0}, 45),
                             i == 0 ? "torus-directional" : "torus-point");
        EXPECT_EQ(r.stats.closedMeshes, 1);
        std::printf("torus %d: %zu of %zu differ\n", i, r.c.differ, r.c.covered);
    }
}

// z-fail: the count starts at infinity, so a camera inside a shadow volume needs no special
// case. The camera sits in the air in the box's shadow (below the sweep of its top edge, left
// of the box) looking at the shadowed floor; a z-pass count would be off by one there. The
// same floor region seen from above the volume gives the ray-traced mask too.
TEST(ShadowVolumes, CameraInsideAVolumeMatchesRayTraced) {
    Scene scene = boxOnPlane();
    scene.lights = {directional({-1, -2, -0.5f})};
    // Inside: x < −0.5 and y < 1 + 2·(x + 0.5) (below the top-left edge's sweep), y > 0.
    const Vec3f inside{-0.6f, 0.3f, 0.0f};
    const Vec3f target{-1.6f, 0.0f, 0.3f};
    {
        // The eye is in the box's shadow, and much of what it sees is too.
        ThreadPool pool(1);
        raytrace::EmbreeScene embree(scene, pool);
        const auto prepared = shading::prepareLights(scene.lights);
        EXPECT_EQ(raytrace::visibility(embree, inside, {0, 1, 0}, prepared[0]), 0.0f);
    }
    const Result in = run(scene, perspectiveCamera(inside, target, 70), "camera-inside");
    const Result out =
        run(scene, perspectiveCamera({-0.6f, 1.4f, 0.0f}, target, 70), "camera-outside");
    std::printf("inside: %zu of %zu differ; outside: %zu of %zu\n", in.c.differ, in.c.covered,
                out.c.differ, out.c.covered);
}

TEST(ShadowVolumes, OpenMeshesCastTheirShadow) {
    // A single quad seen by the light from either side, and an open box (no top).
    for (int flip = 0; flip < 2; ++flip) {
        Scene scene = floorScene();
        scene.addObject(scene.addMesh(makePlane(1.2f, 1)), 0,
                        translate({0, 1.2f, 0}) * rotate(flip ? 160.0f : 20.0f, {1, 0, 0}), "quad");
        scene.lights = {point({0.5f, 4.0f, 0.5f})};
        const Result r = run(scene, perspectiveCamera({3, 4, 5}, {0, 0.3f, 0}),
                             flip ? "quad-back" : "quad-front");
        EXPECT_EQ(r.stats.openMeshes, 2);
    }
    Scene scene = floorScene();
    Mesh box = makeBox();
    box.indices.resize(box.indices.size() - 6);  // makeBox's last face is +z... any face
    scene.addObject(scene.addMesh(box), 0, translate({0, 0.7f, 0}) * rotate(30.0f, {0, 1, 0}),
                    "open box");
    scene.lights = {directional({-0.6f, -2, -0.9f})};
    const Result r = run(scene, perspectiveCamera({3, 4, 5}, {0, 0.3f, 0}), "open-box");
    EXPECT_EQ(r.stats.openMeshes, 2);
}

TEST(ShadowVolumes, OneObjectServesScenesWhoseMeshesChange) {
    // The renderer keeps one ShadowVolumes from frame to frame; its adjacency cache is keyed by
    // the mesh's fingerprint, so mesh 1 turning from a closed box into an open box (a different
    // edge structure at the same index, with the same vertex and index counts: one face moved
    // off the box) is rebuilt, and the mask stays exact.
    shadows::ShadowVolumes volumes;
    const Camera camera = perspectiveCamera({3, 4, 5}, {0, 0.3f, 0});
    Mesh open = makeBox();
    std::vector<bool> moved(open.positions.size(), false);  // split normals: the face's own
    for (size_t k = open.indices.size() - 6; k < open.indices.size(); ++k)
        if (!moved[open.indices[k]])
            open.positions[open.indices[k]].y += 0.25f, moved[open.indices[k]] = true;
    for (int step = 0; step < 3; ++step) {
        Scene scene = floorScene();
        scene.addObject(scene.addMesh(step == 1 ? open : makeBox()), 0,
                        translate({0, 0.7f, 0}) * rotate(30.0f, {0, 1, 0}), "box");
        scene.lights = {directional({-0.6f, -2, -0.9f})};
        CameraPass pass(scene, camera, kSize, kSize);
        std::vector<float> mask(pass.samples.pixelCount());
        volumes.computeMask(pass.frame(scene), 0, mask);
        const Comparison c = compare(pass.samples, mask, rayTracedMask(scene, pass, 0));
        EXPECT_LE(c.fraction(), kMaxMismatch) << "step " << step;
        EXPECT_EQ(c.offEdge, 0u) << "step " << step;
        EXPECT_EQ(volumes.stats().openMeshes, step == 1 ? 2 : 1) << "step " << step;
    }
}

// A point light inside a closed, double-sided sphere with a box beside it: everything outside
// the sphere is in its shadow, the inside wall is lit but for the box's shadow.
TEST(ShadowVolumes, LightInsideAClosedMesh) {
    Scene scene;
    scene.ambient = Color3f(0.0f);
    Material m;
    m.doubleSided = true;
    scene.addMaterial(m);
    scene.addObject(scene.addMesh(makeSphere(3.0f, 64, 32)), 0, Mat4f{}, "room");
    scene.addObject(scene.addMesh(makeBox({0.6f, 0.6f, 0.6f})), 0, translate({0.8f, 0, 0}), "box");
    scene.lights = {point({-0.5f, 0.5f, 0.2f})};
    const Result r = run(scene, perspectiveCamera({-1.0f, 1.2f, 1.8f}, {2.5f, -0.3f, -0.8f}, 80),
                         "light-inside");
    EXPECT_EQ(r.stats.lightInside, 1);
}

// Orthographic cameras: no infinite far plane exists, the volumes end beyond the scene.
TEST(ShadowVolumes, OrthographicCameraMatchesRayTraced) {
    Camera top;
    top.projection = Camera::Projection::Orthographic;
    top.eye = {0, 10, 0};
    top.target = {0, 0, 0};
    top.up = {0, 0, -1};
    top.orthoHeight = 4.0f;
    top.zNear = 0.1f;
    top.zFar = 50.0f;
    const Light lights[] = {directional({-1, -2, -0.5f}), point({1.5f, 4.0f, 1.0f})};
    for (int i = 0; i < 2; ++i) {
        Scene scene = boxOnPlane();
        scene.lights = {lights[i]};
        run(scene, top, i == 0 ? "ortho-directional" : "ortho-point");
    }
}

TEST(ShadowVolumes, BadInputIsAnError) {
    Scene scene = boxOnPlane();
    scene.lights = {point({1, 3, 1})};
    CameraPass pass(scene, perspectiveCamera({3, 4, 5}, {0, 0, 0}), 64, 64);
    shadows::ShadowVolumes volumes;
    std::vector<float> small(10);
    EXPECT_THROW(volumes.computeMask(pass.frame(scene), 0, small), lucerna::Error);
    std::vector<float> mask(pass.samples.pixelCount());
    EXPECT_THROW(volumes.computeMask(pass.frame(scene), 3, mask), lucerna::Error);
    scene.lights = {directional({0, 0, 0})};
    EXPECT_THROW(volumes.computeMask(pass.frame(scene), 0, mask), lucerna::Error);
}

// Not a test: the atrium's figures for docs/techniques/shadow-volumes.md (run with
// --gtest_also_run_disabled_tests --gtest_filter=*Atrium*).
TEST(ShadowVolumes, DISABLED_AtriumTiming) {
    Scene scene = makeBuiltinScene("atrium");
    scene.lights = {point({0.0f, 6.0f, 0.0f})};
    const Camera& camera = scene.cameras[size_t(scene.activeCamera)];
    CameraPass pass(scene, camera, 1280, 720);
    shadows::ShadowVolumes volumes;
    std::vector<float> mask(pass.samples.pixelCount());
    for (int i = 0; i < 3; ++i) volumes.computeMask(pass.frame(scene), 0, mask);
    const shadows::ShadowVolumeStats s = volumes.stats();
    const std::vector<float> truth = rayTracedMask(scene, pass, 0);
    const Comparison c = compare(pass.samples, mask, truth);
    writeMask("volumes-atrium", pass.samples, mask, &truth);
    std::printf(
        "atrium: closed %d open %d, caps %zu, sides %zu, %zu volume triangles; "
        "%.1f ms (depth %.1f, volumes %.1f); %zu of %zu differ (%zu off edges)\n",
        s.closedMeshes, s.openMeshes, s.capTriangles, s.silhouetteEdges, s.volumeTriangles,
        s.totalMs, s.depthMs, s.volumeMs, c.differ, c.covered, c.offEdge);
}
