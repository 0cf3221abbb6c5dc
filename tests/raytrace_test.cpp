// Ray-traced shadows, the ground truth (src/raytrace): the Embree wrapper (closest hits, empty
// scenes, errors), hard shadows against closed forms (a box under the sun, a square under a
// point light), robustness (a finely tessellated sphere shadowing itself, a plane at 1e4, lights
// on surfaces), soft shadows against the analytic visible fraction of a rectangle and a disk
// behind a straight edge, determinism, and 16-lane packets against single rays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "raytrace/embree_scene.h"
#include "raytrace/primary_hits.h"
#include "raytrace/shadow_rays.h"
#include "scene/builtin_scenes.h"
#include "scene/primitives.h"
#include "shading/illumination.h"
#include "support/test_util.h"

using namespace lucerna;
using namespace lucerna::raytrace;
using shading::PreparedLight;

namespace {

// ---------------------------------------------------------------------------------------------
// Helpers.

// Receiver points in SoA, as a G-buffer holds them.
struct Points {
    std::vector<float> px, py, pz, nx, ny, nz;
    void add(Vec3f p, Vec3f n) {
        px.push_back(p.x), py.push_back(p.y), pz.push_back(p.z);
        nx.push_back(n.x), ny.push_back(n.y), nz.push_back(n.z);
    }
    size_t size() const { return px.size(); }
    Vec3f position(size_t i) const { return {px[i], py[i], pz[i]}; }
    Vec3f normal(size_t i) const { return {nx[i], ny[i], nz[i]}; }
    ShadowPoints view() const {
        return {{px.data(), py.data(), pz.data()},
                {nx.data(), ny.data(), nz.data()},
                int64_t(px.size())};
    }
};

int addMesh(Scene& scene, Mesh mesh, const Mat4f& worldFromObject) {
    if (scene.materials.empty()) scene.addMaterial(Material{});
    return scene.addObject(scene.addMesh(std::move(mesh)), 0, worldFromObject);
}

Light directional(Vec3f direction) {
    Light l;
    l.shape = DirectionalLight{direction};
    return l;
}
Light point(Vec3f position) {
    Light l;
    l.shape = PointLight{position};
    return l;
}
Light rectangle(Vec3f position, Vec3f normal, Vec3f uAxis, float halfWidth, float halfHeight,
                int samples = 16) {
    Light l;
    AreaLight a;
    a.position = position, a.normal = normal, a.uAxis = uAxis;
    a.halfWidth = halfWidth, a.halfHeight = halfHeight, a.samples = samples;
    l.shape = a;
    return l;
}
PreparedLight prepared(const Light& light) {
    return shading::prepareLights(std::span<const Light>(&light, 1)).at(0);
}

std::vector<float> hard(const EmbreeScene& s, const Points& pts, const Light& light,
                        const ThreadPool& pool, RayMode mode = RayMode::Packet16) {
    std::vector<float> out(pts.size());
    hardShadows(s, pts.view(), prepared(light), out, pool, mode);
    return out;
}
std::vector<float> soft(const EmbreeScene& s, const Points& pts, const Light& light,
                        const ThreadPool& pool, SoftShadowOptions options = {}) {
    std::vector<float> out(pts.size());
    softShadows(s, pts.view(), light, options, out, pool);
    return out;
}

// ---------------------------------------------------------------------------------------------
// Scenes.

// A box of half extents `half`, rotated by `yawDeg` about y and centred at `centre`, over a
// floor of side 60 at y = 0.
struct BoxOverFloor {
    Vec3f centre{0.5f, 3.0f, -0.5f}, half{1.0f, 0.5f, 1.5f};
    float yawDeg = 20.0f;
    Scene scene;
    BoxOverFloor() {
        addMesh(scene, makePlane(60.0f, 6), Mat4f::identity());
        addMesh(scene, makeBox(half * 2.0f), translate(centre) * rotate(yawDeg, {0, 1, 0}));
    }
    // Closed form: does the ray q + t·dir, t > 0, meet the box? Slabs in the box's frame, in
    // double. `grow` enlarges the box (negative: shrinks) to bracket the boundary.
    bool hits(Vec3f q, Vec3f dir, double grow) const {
        const double a = -double(yawDeg) * std::numbers::pi / 180.0, c = std::cos(a),
                     s = std::sin(a);
        const auto local = [&](double x, double y, double z) {
            return std::array<double, 3>{c * x + s * z, y, -s * x + c * z};
        };
        const auto o =
            local(double(q.x) - centre.x, double(q.y) - centre.y, double(q.z) - centre.z);
        const auto d = local(dir.x, dir.y, dir.z);
        double t0 = 0, t1 = 1e30;
        for (int k = 0; k < 3; ++k) {
            const double h = double(half[k]) + grow;
            if (std::abs(d[size_t(k)]) < 1e-300) {
                if (std::abs(o[size_t(k)]) > h) return false;
                continue;
            }
            double ta = (-h - o[size_t(k)]) / d[size_t(k)], tb = (h - o[size_t(k)]) / d[size_t(k)];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta), t1 = std::min(t1, tb);
        }
        return t0 <= t1;
    }
};

// The analytic soft-shadow set-up: a one-sided light at height H facing down, an opaque
// half-plane x ≤ 0 at height h (the "infinite" edge along z), receivers on the floor y = 0.
// A light point at x_l is seen from (x0, 0, z) iff x_l ≥ −x0·k with k = H/h − 1 = 1 here.
constexpr float kLightHeight = 4.0f, kEdgeHeight = 2.0f;
Scene edgeScene() {
    Scene scene;
    addMesh(scene, makePlane(100.0f, 4), Mat4f::identity());  // the floor
    // makePlane(1) spans [−½, ½]²: scaled to x ∈ [−50, 0], z ∈ [−50, 50] at y = h.
    addMesh(scene, makePlane(1.0f, 1),
            translate({-25.0f, kEdgeHeight, 0.0f}) * scale({50.0f, 1.0f, 100.0f}));
    return scene;
}
// Visible fraction of a rectangle of half width a along x (uniform in x_l ∈ [−a, a]).
double rectangleFraction(double x0, double a) {
    return std::clamp((a + x0) / (2 * a), 0.0, 1.0);
}
// Visible fraction of a disk of radius r: the part with x_l ≥ c = −x0, a circular segment.
double diskFraction(double x0, double r) {
    const double c = std::clamp(-x0, -r, r);
    return (r * r * std::acos(c / r) - c * std::sqrt(r * r - c * c)) / (std::numbers::pi * r * r);
}

Points floorRow(float x0, float x1, int n, float z = 0.0f) {
    Points pts;
    for (int i = 0; i < n; ++i)
        pts.add({x0 + (x1 - x0) * float(i) / float(n - 1), 0.0f, z}, {0, 1, 0});
    return pts;
}

}  // namespace

// =============================================================================================
// The Embree wrapper.

TEST(EmbreeScene, IntersectGivesTheClosestHitAndItsBarycentrics) {
    Scene scene;
    addMesh(scene, makeBox({2, 2, 2}), Mat4f::identity());      // object 0: |x|,|y|,|z| ≤ 1
    addMesh(scene, makeBox({2, 2, 2}), translate({0, 0, -5}));  // object 1, behind it
    addMesh(scene, makeBox({2, 2, 2}), translate({10, 0, 0}) * scale({-1, 1, 1}));  // mirrored
    ThreadPool pool(2);
    EmbreeScene rt(scene, pool);
    EXPECT_EQ(rt.triangleCount(), 36u);
    EXPECT_FLOAT_EQ(rt.triangleScale(), 2.0f);
    test::expectNear(rt.bounds().lo, {-1, -1, -6});
    test::expectNear(rt.bounds().hi, {11, 1, 1});

    Ray ray;
    ray.origin = {0.3f, 0.2f, 10.0f};
    ray.direction = {0, 0, -1};
    const Hit hit = rt.intersect(ray);
    ASSERT_TRUE(hit.valid());
    EXPECT_EQ(hit.object, 0);
    EXPECT_FLOAT_EQ(hit.t, 9.0f);
    test::expectNear(rt.hitPoint(hit), {0.3f, 0.2f, 1.0f}, 1e-6f);
    test::expectNear(rt.geometricNormal(hit), {0, 0, 1}, 1e-6f);
    ASSERT_GE(hit.triangle, 0);
    const auto tri = rt.triangle(hit.object, hit.triangle);
    for (const Vec3f& v : tri) EXPECT_FLOAT_EQ(v.z, 1.0f);  // a triangle of the +z face

    // Starting inside object 0 the closest hit is its −z face; tfar cuts the segment short.
    ray.origin = {0.3f, 0.2f, 0.0f};
    Hit inside = rt.intersect(ray);
    ASSERT_TRUE(inside.valid());
    EXPECT_EQ(inside.object, 0);
    EXPECT_FLOAT_EQ(inside.t, 1.0f);
    test::expectNear(rt.geometricNormal(inside), {0, 0, -1}, 1e-6f);
    ray.tnear = 2.0f;  // skips object 0: object 1's +z face at z = −4
    inside = rt.intersect(ray);
    EXPECT_EQ(inside.object, 1);
    EXPECT_FLOAT_EQ(inside.t, 4.0f);
    ray.tfar = 3.0f;
    EXPECT_FALSE(rt.intersect(ray).valid());
    EXPECT_FALSE(rt.occluded(ray));
    ray.tfar = 5.0f;
    EXPECT_TRUE(rt.occluded(ray));

    // The mirrored box still reports outward normals; a miss is invalid.
    Ray side;
    side.origin = {20, 0.1f, 0.2f};
    side.direction = {-1, 0, 0};
    const Hit mirrored = rt.intersect(side);
    ASSERT_TRUE(mirrored.valid());
    EXPECT_EQ(mirrored.object, 2);
    EXPECT_FLOAT_EQ(mirrored.t, 9.0f);
    test::expectNear(rt.geometricNormal(mirrored), {1, 0, 0}, 1e-6f);
    side.direction = {1, 0, 0};
    EXPECT_FALSE(rt.intersect(side).valid());
    EXPECT_THROW(rt.triangle(0, 12), Error);
    EXPECT_THROW(rt.triangle(3, 0), Error);
}

TEST(EmbreeScene, AnEmptySceneBuildsAndEverythingIsLit) {
    ThreadPool pool(2);
    Scene empty;
    Scene noTriangles;
    addMesh(noTriangles, Mesh{}, Mat4f::identity());
    for (const Scene* scene : {&empty, &noTriangles}) {
        EmbreeScene rt(*scene, pool);
        EXPECT_EQ(rt.triangleCount(), 0u);
        EXPECT_EQ(rt.triangleScale(), 0.0f);
        EXPECT_TRUE(rt.bounds().empty());
        Ray ray;
        ray.origin = {0, 0, 0};
        ray.direction = {0, 1, 0};
        EXPECT_FALSE(rt.occluded(ray));
        EXPECT_FALSE(rt.intersect(ray).valid());

        const Points pts = floorRow(-3, 3, 37);
        for (float v : hard(rt, pts, directional({0, -1, 0}), pool)) EXPECT_EQ(v, 1.0f);
        for (float v : hard(rt, pts, point({0, 2, 0}), pool)) EXPECT_EQ(v, 1.0f);
        for (float v : soft(rt, pts, rectangle({0, 4, 0}, {0, -1, 0}, {1, 0, 0}, 1, 1), pool))
            EXPECT_EQ(v, 1.0f);
        std::vector<float> none;
        hardShadows(rt, ShadowPoints{}, prepared(point({0, 1, 0})), none, pool);
    }
}

TEST(EmbreeScene, EmbreeErrorsBecomeLucernaErrors) {
    ThreadPool pool(2);
    Scene scene;
    addMesh(scene, makeSphere(1.0f, 64, 32), Mat4f::identity());

    // A device configuration Embree rejects.
    EmbreeSceneOptions badConfig;
    badConfig.deviceConfig = "threads=many";
    std::string message = test::errorOf([&] { EmbreeScene rt(scene, pool, badConfig); });
    EXPECT_NE(message.find("Embree"), std::string::npos) << message;
    EXPECT_NE(message.find("threads=many"), std::string::npos) << message;

    // An error Embree raises from inside its build (reported through the error callback).
    EmbreeSceneOptions tiny;
    tiny.memoryLimitBytes = 4096;
    message = test::errorOf([&] { EmbreeScene rt(scene, pool, tiny); });
    EXPECT_NE(message.find("Embree"), std::string::npos) << message;
    EXPECT_NE(message.find("out of memory"), std::string::npos) << message;

    // Bad indices never reach Embree.
    Scene badMesh = scene;
    badMesh.meshes[0].indices[7] = 1u << 30;
    message = test::errorOf([&] { EmbreeScene rt(badMesh, pool); });
    EXPECT_NE(message.find("out of range"), std::string::npos) << message;
    Scene badObject = scene;
    badObject.objects[0].mesh = 4;
    EXPECT_THROW(EmbreeScene(badObject, pool), Error);

    // With a generous limit the build succeeds and reports what Embree holds.
    EmbreeSceneOptions roomy;
    roomy.memoryLimitBytes = int64_t(1) << 30;
    EmbreeScene rt(scene, pool, roomy);
    EXPECT_GT(rt.memoryBytes(), 0);
}

TEST(EmbreeScene, PrimaryHitsSeeTheBoxAtItsDepth) {
    Scene scene;
    addMesh(scene, makeBox({2, 2, 2}), Mat4f::identity());
    ThreadPool pool(2);
    EmbreeScene rt(scene, pool);
    Camera camera;
    camera.eye = {0, 0, 5};
    camera.target = {0, 0, 0};
    const PrimaryHits hits = tracePrimaryHits(rt, camera, 64, 48, pool);
    ASSERT_EQ(hits.hits.size(), 64u * 48u);
    const size_t centre = 24 * 64 + 32;
    ASSERT_TRUE(hits.hits[centre].valid());
    EXPECT_NEAR(hits.hits[centre].t, 4.0f, 1e-5f);  // view depth of the +z face
    EXPECT_NEAR(hits.pz[centre], 1.0f, 1e-6f);
    EXPECT_EQ(hits.nz[centre], 1.0f);
    EXPECT_FALSE(hits.hits[0].valid());  // a corner pixel sees the background
    EXPECT_EQ(hits.nx[0], 0.0f);
    EXPECT_GT(hits.hitCount, 64 * 48 / 10);
    EXPECT_LT(hits.hitCount, 64 * 48 / 2);

    camera.projection = Camera::Projection::Orthographic;
    camera.orthoHeight = 4.0f;  // the box fills half the height
    const PrimaryHits ortho = tracePrimaryHits(rt, camera, 64, 48, pool);
    EXPECT_NEAR(ortho.hits[centre].t, 4.0f, 1e-5f);
    EXPECT_NEAR(double(ortho.hitCount), 24.0 * 24.0, 24.0 * 2 + 4);
    EXPECT_THROW(tracePrimaryHits(rt, camera, 0, 48, pool), Error);
}

// =============================================================================================
// Hard shadows against closed forms.

TEST(HardShadows, DirectionalShadowOfABoxIsItsProjectedFootprint) {
    const BoxOverFloor setup;
    ThreadPool pool(2);
    const EmbreeScene rt(setup.scene, pool);
    for (const Vec3f dir : {Vec3f{0.4f, -1.0f, 0.3f}, Vec3f{0, -1, 0}, Vec3f{-1.5f, -1, 0.2f}}) {
        const Vec3f toLight = -normalize(dir);
        Points pts;
        constexpr int kGrid = 301;
        for (int j = 0; j < kGrid; ++j)
            for (int i = 0; i < kGrid; ++i)
                pts.add({-12 + 24 * float(i) / (kGrid - 1), 0, -12 + 24 * float(j) / (kGrid - 1)},
                        {0, 1, 0});
        const std::vector<float> v = hard(rt, pts, directional(dir), pool);
        int shadowed = 0, checked = 0, wrong = 0;
        for (size_t i = 0; i < pts.size(); ++i) {
            const bool inside = setup.hits(pts.position(i), toLight, -1e-3);
            const bool outside = !setup.hits(pts.position(i), toLight, 1e-3);
            if (!inside && !outside) continue;  // within 1 mm of the footprint's edge
            ++checked;
            shadowed += inside;
            wrong += v[i] != (inside ? 0.0f : 1.0f);
        }
        EXPECT_EQ(wrong, 0) << "direction " << dir.x << "," << dir.y << "," << dir.z;
        EXPECT_GT(shadowed, 600);  // the footprint is 6 m² or more: ≥ 900 grid points
        EXPECT_GT(checked, int(pts.size()) - 200);
    }
}

TEST(HardShadows, PointLightShadowEdgeFollowsSimilarTriangles) {
    // A square of half size s = 1 at height h = 2 under a light at height H = 5 above its
    // centre: its shadow on the floor is the square of half size s·H/(H − h) = 5/3.
    constexpr float kS = 1.0f, kH = 2.0f, kL = 5.0f, kEdge = kS * kL / (kL - kH);
    Scene scene;
    addMesh(scene, makePlane(40.0f, 4), Mat4f::identity());
    addMesh(scene, makePlane(2 * kS, 1), translate({0, kH, 0}));
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);

    Light spot;
    SpotLight cone;
    cone.position = {0, kL, 0};
    cone.direction = {0, -1, 0};
    spot.shape = cone;
    for (const Light& light : {point({0, kL, 0}), spot}) {
        // Just inside and just outside the predicted edge, along both axes and the diagonal.
        Points pts;
        for (float f : {1 - 1e-3f, 1 + 1e-3f})
            for (Vec3f dir : {Vec3f{1, 0, 0}, Vec3f{-1, 0, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, -1},
                              Vec3f{1, 0, 1}, Vec3f{-1, 0, 0.5f}})
                pts.add(dir * (kEdge * f), {0, 1, 0});
        const std::vector<float> v = hard(rt, pts, light, pool);
        for (size_t i = 0; i < pts.size(); ++i) {
            const Vec3f p = pts.position(i);
            const bool inside = std::max(std::abs(p.x), std::abs(p.z)) < kEdge;
            EXPECT_EQ(v[i], inside ? 0.0f : 1.0f) << p.x << "," << p.z;
        }
        // A grid against the rule "the line to the light crosses y = h inside the square".
        Points grid;
        for (int j = 0; j < 161; ++j)
            for (int i = 0; i < 161; ++i)
                grid.add({-4 + 8 * float(i) / 160, 0, -4 + 8 * float(j) / 160}, {0, 1, 0});
        const std::vector<float> g = hard(rt, grid, light, pool);
        int wrong = 0;
        for (size_t i = 0; i < grid.size(); ++i) {
            const Vec3f p = grid.position(i);
            const double m = std::max(std::abs(p.x), std::abs(p.z)) * (kL - kH) / kL;  // at y = h
            if (std::abs(m - kS) < 1e-4) continue;
            wrong += g[i] != (m < kS ? 0.0f : 1.0f);
        }
        EXPECT_EQ(wrong, 0);
    }
}

// =============================================================================================
// Robustness: self-intersection and lights on surfaces.

TEST(HardShadows, AFinelyTessellatedSphereShadowsItselfWithoutAcne) {
    // On a convex mesh the exact answer is local: a point sees the light iff its own face
    // turns towards it (ng·l ≥ 0). Checked at every triangle's centroid, near its corners, at
    // its edge midpoints and at its vertices, for a sun and a near point light. Facets
    // straddle the terminator, so any self-intersection or leak shows.
    Scene scene;
    const Vec3f centre{3.0f, 2.0f, -1.0f};
    addMesh(scene, makeSphere(1.0f, 256, 128), translate(centre));
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    const int triangles = int(rt.triangleCount());
    ASSERT_GT(triangles, 60000);

    const float bary[][3] = {{1 / 3.f, 1 / 3.f, 1 / 3.f},
                             {0.98f, 0.01f, 0.01f},
                             {0.01f, 0.98f, 0.01f},
                             {0.01f, 0.01f, 0.98f},
                             {0.5f, 0.5f, 0},
                             {0, 0.5f, 0.5f},
                             {0.5f, 0, 0.5f},
                             {1, 0, 0}};
    const Light lights[] = {directional({-0.3f, -1.0f, -0.45f}), directional({1, 0.2f, 0}),
                            point(centre + Vec3f{0.9f, 1.1f, 0.4f})};
    for (const Light& light : lights) {
        Points pts;
        std::vector<char> expectLit;
        const PreparedLight pl = prepared(light);
        for (int t = 0; t < triangles; ++t) {
            const auto [a, b, c] = rt.triangle(0, t);
            const Vec3f n = cross(b - a, c - a);
            if (!(length(n) > 1e-12f)) continue;  // degenerate pole triangles
            for (const auto& w : bary) {
                const Vec3f p = a * w[0] + b * w[1] + c * w[2];
                const Vec3f l =
                    pl.kind == PreparedLight::Kind::Directional ? pl.position : pl.position - p;
                pts.add(p, normalize(n));
                expectLit.push_back(dot(n, l) >= 0);
            }
        }
        const std::vector<float> v = hard(rt, pts, light, pool);
        int acne = 0, leaks = 0, lit = 0;
        for (size_t i = 0; i < v.size(); ++i) {
            lit += expectLit[i];
            acne += expectLit[i] && v[i] != 1.0f;
            leaks += !expectLit[i] && v[i] != 0.0f;
        }
        EXPECT_EQ(acne, 0);
        EXPECT_EQ(leaks, 0);
        EXPECT_GT(lit, int(v.size()) / 5);
        EXPECT_LT(lit, int(v.size()) * 4 / 5);
    }
}

TEST(HardShadows, OffsetsScaleWithTheCoordinatesFarFromTheOrigin) {
    // A tilted 200-unit plane around (1e4, 5e3, −1e4), where one ULP is ~1e-3, and a box
    // hovering 5 units over its centre. A fixed epsilon of 1e-4 is below the ULP: that ray
    // starts on the plane and hits it (acne); the scaled offset does not.
    const Vec3f centre{1.0e4f, 5.0e3f, -1.0e4f};
    const Mat4f frame = translate(centre) * rotate(37.0f, normalize(Vec3f{1, 0, 1}));
    Scene scene;
    addMesh(scene, makePlane(200.0f, 8), frame);
    addMesh(scene, makeBox({10, 1, 10}), frame * translate({0, 5, 0}));
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    const Vec3f n = normalize(frame.vector({0, 1, 0}));

    // Points on the plane's triangles (barycentrics in float, as a rasterizer would make them).
    Points pts;
    std::vector<Vec2f> local;  // plane coordinates of each point
    Rng rng(11);
    for (int i = 0; i < 20000; ++i) {
        const float x = rng.uniform(-99, 99), z = rng.uniform(-99, 99);
        pts.add(frame.point({x, 0, z}), n);
        local.push_back({x, z});
    }
    for (const Vec3f toLight : {n, -n, normalize(n + frame.vector({1, 0, 0}))}) {
        const std::vector<float> v = hard(rt, pts, directional(-toLight), pool);
        int wrong = 0;
        for (size_t i = 0; i < v.size(); ++i) {
            if (dot(toLight, n) < 0) {  // lit from behind: an open plane, nothing in the way
                wrong += v[i] != 1.0f;
                continue;
            }
            if (toLight == n) {  // straight down: the box's footprint |x|, |z| ≤ 5 is dark
                const float m = std::max(std::abs(local[i].x), std::abs(local[i].y));
                if (std::abs(m - 5) < 0.05f) continue;
                wrong += v[i] != (m < 5 ? 0.0f : 1.0f);
            } else {
                wrong += v[i] == 0.0f && std::max(std::abs(local[i].x), std::abs(local[i].y)) > 20;
            }
        }
        EXPECT_EQ(wrong, 0) << toLight.x << "," << toLight.y << "," << toLight.z;
    }
    // A point light 50 units over the plane; the box hides its centre.
    const std::vector<float> v = hard(rt, pts, point(centre + n * 50.0f), pool);
    for (size_t i = 0; i < v.size(); ++i) {
        const float m = std::max(std::abs(local[i].x), std::abs(local[i].y));
        if (m < 4.5f) {
            EXPECT_EQ(v[i], 0.0f);
        }
        if (m > 6.0f) {
            EXPECT_EQ(v[i], 1.0f);
        }
    }
    // The naive fixed epsilon self-intersects here (the test would catch a non-scaling offset).
    int naiveAcne = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
        Ray ray;
        const Vec3f o = pts.position(i) + n * 1e-4f;
        ray.origin = {o.x, o.y, o.z};
        ray.direction = {n.x, n.y, n.z};
        const float m = std::max(std::abs(local[i].x), std::abs(local[i].y));
        naiveAcne += m > 6 && rt.occluded(ray);
    }
    EXPECT_GT(naiveAcne, 100);
}

TEST(HardShadows, LightsOnAndNearSurfacesAreNotSelfOccluded) {
    ThreadPool pool(2);
    // A tilted floor; a point light exactly on it (a point of one of its triangles), 1e-3 above
    // and 1e-3 below it: every point of the floor sees it (from below: the floor is open).
    {
        Scene scene;
        const Mat4f frame = translate({2, 1, -3}) * rotate(25.0f, {0, 0, 1});
        addMesh(scene, makePlane(30.0f, 6), frame);
        const EmbreeScene rt(scene, pool);
        const Vec3f n = normalize(frame.vector({0, 1, 0}));
        Points pts;
        Rng rng(5);
        for (int i = 0; i < 4000; ++i)
            pts.add(frame.point({rng.uniform(-14, 14), 0, rng.uniform(-14, 14)}), n);
        const auto [a, b, c] = rt.triangle(0, 17);
        const Vec3f onFloor = a * 0.2f + b * 0.3f + c * 0.5f;
        for (float height : {0.0f, 1e-3f, -1e-3f}) {
            const std::vector<float> v = hard(rt, pts, point(onFloor + n * height), pool);
            EXPECT_EQ(std::count(v.begin(), v.end(), 1.0f), int64_t(v.size())) << height;
        }
    }
    // An area light flush with a ceiling (an emissive quad modelled at the same place): the floor
    // below sees all of it, and so does the ceiling around it.
    {
        Scene scene;
        addMesh(scene, makePlane(20.0f, 2), Mat4f::identity());
        addMesh(scene, makePlane(20.0f, 2), translate({0, 4, 0}) * rotate(180.0f, {1, 0, 0}));
        addMesh(scene, makePlane(1.0f, 1),
                translate({0.5f, 4.0f, 0}) * scale({2, 1, 1}) *
                    rotate(180.0f, {1, 0, 0}));  // the emitter quad
        const EmbreeScene rt(scene, pool);
        const Light light = rectangle({0.5f, 4.0f, 0}, {0, -1, 0}, {1, 0, 0}, 1.0f, 0.5f, 16);
        Points pts = floorRow(-8, 8, 97, 0.3f);
        for (int i = 0; i < 40; ++i) pts.add({-8 + 0.37f * float(i), 4.0f, 1.5f}, {0, -1, 0});
        for (float v : soft(rt, pts, light, pool, {.samples = 64})) EXPECT_EQ(v, 1.0f);
        const std::vector<PreparedLight> samples =
            shading::prepareLights(std::span<const Light>(&light, 1));
        std::vector<float> table(samples.size() * pts.size());
        sampleShadows(rt, pts.view(), samples, table, pool);
        EXPECT_EQ(std::count(table.begin(), table.end(), 1.0f), int64_t(table.size()));
    }
    // A point light on the top face of a box lights the half-space above that face: the face
    // itself (grazing) and points above see it, the floor under and beside the box does not
    // (every segment from below enters the box).
    {
        Scene scene;
        addMesh(scene, makePlane(40.0f, 2), Mat4f::identity());
        addMesh(scene, makeBox({2, 2, 2}), translate({0, 1.5f, 0}));  // top face at y = 2.5
        const EmbreeScene rt(scene, pool);
        Points pts;
        pts.add({0, 0, 0}, {0, 1, 0});
        pts.add({0.5f, 0, -0.3f}, {0, 1, 0});
        pts.add({6, 0, 0}, {0, 1, 0});
        pts.add({-3, 0, 5}, {0, 1, 0});
        pts.add({0.9f, 2.5f, 0.9f}, {0, 1, 0});  // the same top face
        pts.add({3, 4, 0}, {-1, 0, 0});          // above it, facing it
        const std::vector<float> v = hard(rt, pts, point({0, 2.5f, 0}), pool);
        EXPECT_EQ(v, (std::vector<float>{0, 0, 0, 0, 1, 1}));
    }
}

// =============================================================================================
// Soft shadows against the analytic fraction.

TEST(SoftShadows, RectangleBehindAnEdgeHasTheAnalyticUmbraAndPenumbra) {
    // Rectangle of half width a = 1 along x: umbra for x0 < −1, fully lit for x0 > 1, visible
    // fraction (1 + x0)/2 between. With N = 16 × 16 strata aligned with the edge, only one column
    // of 16 strata straddles it, so the estimate is within 1/16 of the truth at every point.
    Scene scene = edgeScene();
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    const Light light = rectangle({0, kLightHeight, 0}, {0, -1, 0}, {1, 0, 0}, 1.0f, 0.5f);
    Points pts;
    for (float z : {0.0f, 0.7f, -2.0f}) {
        const Points row = floorRow(-2.5f, 2.5f, 501, z);
        for (size_t i = 0; i < row.size(); ++i) pts.add(row.position(i), row.normal(i));
    }
    const std::vector<float> v = soft(rt, pts, light, pool, {.samples = 256, .seed = 3});
    double sumError = 0;
    int penumbra = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
        const double x0 = pts.position(i).x, f = rectangleFraction(x0, 1.0);
        if (x0 < -1.001) {
            EXPECT_EQ(v[i], 0.0f) << x0;
        }  // umbra
        if (x0 > 1.001) {
            EXPECT_EQ(v[i], 1.0f) << x0;
        }  // fully lit
        EXPECT_LE(std::abs(v[i] - f), 1.0 / 16 + 1e-6) << x0;
        if (f > 0 && f < 1) sumError += std::abs(v[i] - f), ++penumbra;
    }
    EXPECT_LT(sumError / penumbra, 0.01);  // unbiased: the per-point errors average out

    // Monotone across the transition for points whose true fractions differ by more than the
    // error bound twice over.
    const Points coarse = floorRow(-1.0f, 1.0f, 9);  // steps of 0.125 in the fraction
    const std::vector<float> c = soft(rt, coarse, light, pool, {.samples = 256});
    for (size_t i = 1; i < c.size(); ++i) EXPECT_GT(c[i], c[i - 1]) << i;

    // The rasterizer's fixed samples (Hammersley, u = (k + ½)/N): the same set for every point,
    // so the fraction is monotone at any spacing and within 1/N of the truth.
    const Light fixed = rectangle({0, kLightHeight, 0}, {0, -1, 0}, {1, 0, 0}, 1.0f, 0.5f, 64);
    const std::vector<PreparedLight> samples =
        shading::prepareLights(std::span<const Light>(&fixed, 1));
    ASSERT_EQ(samples.size(), 64u);
    const Points fine = floorRow(-1.5f, 1.5f, 601);
    std::vector<float> table(samples.size() * fine.size());
    sampleShadows(rt, fine.view(), samples, table, pool);
    float previous = -1;
    for (size_t i = 0; i < fine.size(); ++i) {
        float sum = 0;
        for (size_t k = 0; k < samples.size(); ++k) sum += table[k * fine.size() + i];
        const float fraction = sum / 64;
        EXPECT_GE(fraction, previous);
        EXPECT_LE(std::abs(fraction - rectangleFraction(fine.position(i).x, 1.0)), 1.0 / 64 + 1e-6);
        previous = fraction;
    }
}

TEST(SoftShadows, DiskBehindAnEdgeMatchesTheCircularSegment) {
    // A disk of radius r = 1: the visible part is a circular segment. The strata are not aligned
    // with the edge; the tolerance is 4 standard errors of plain random sampling, 4·0.5/√N.
    Scene scene = edgeScene();
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    Light light;
    AreaLight disk;
    disk.shape = AreaLight::Shape::Disk;
    disk.position = {0, kLightHeight, 0};
    disk.normal = {0, -1, 0};
    disk.radius = 1.0f;
    light.shape = disk;
    for (int n : {64, 100, 37}) {  // a square grid, 10 × 10, and a prime (random strata subset)
        const Points pts = floorRow(-1.6f, 1.6f, 321);
        const std::vector<float> v = soft(rt, pts, light, pool, {.samples = n, .seed = 9});
        double sumError = 0;
        for (size_t i = 0; i < pts.size(); ++i) {
            const double x0 = pts.position(i).x, f = diskFraction(x0, 1.0);
            if (x0 < -1.001) {
                EXPECT_EQ(v[i], 0.0f) << x0;
            }
            if (x0 > 1.001) {
                EXPECT_EQ(v[i], 1.0f) << x0;
            }
            EXPECT_LE(std::abs(v[i] - f), 2.0 / std::sqrt(double(n))) << x0 << " N " << n;
            sumError += v[i] - f;
        }
        EXPECT_LT(std::abs(sumError) / double(pts.size()), 0.01) << n;  // no bias
    }
}

TEST(SoftShadows, DeterministicForEveryThreadCountSeedAndRayMode) {
    Scene scene = edgeScene();
    const Light light = rectangle({0, kLightHeight, 0}, {0, -1, 0}, {1, 0, 0}, 1.0f, 0.5f);
    Points pts;
    Rng rng(2);
    for (int i = 0; i < 3000; ++i) pts.add({rng.uniform(-2, 2), 0, rng.uniform(-2, 2)}, {0, 1, 0});
    std::vector<std::vector<float>> runs;
    for (int threads : {1, 2, 7}) {
        ThreadPool pool(threads);
        const EmbreeScene rt(scene, pool);
        runs.push_back(soft(rt, pts, light, pool, {.samples = 24, .seed = 42}));
        runs.push_back(
            soft(rt, pts, light, pool, {.samples = 24, .seed = 42, .mode = RayMode::Single}));
    }
    for (size_t r = 1; r < runs.size(); ++r) EXPECT_EQ(runs[r], runs[0]) << "run " << r;
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    const std::vector<float> other = soft(rt, pts, light, pool, {.samples = 24, .seed = 43});
    EXPECT_NE(other, runs[0]);
    EXPECT_EQ(std::count(other.begin(), other.end(), 0.0f),
              std::count(runs[0].begin(), runs[0].end(), 0.0f));  // the umbra does not move
}

TEST(HardShadows, AtriumIsTheSameForEveryThreadCountAndRayMode) {
    const Scene atrium = makeBuiltinScene("atrium");
    const Light sun = directional({-0.4f, -1.0f, -0.3f});
    const Light lamp = point({3.0f, 5.0f, 2.0f});
    std::vector<std::vector<float>> runs;
    for (int threads : {1, 2, 7}) {
        ThreadPool pool(threads);
        const EmbreeScene rt(atrium, pool);
        const PrimaryHits hits =
            tracePrimaryHits(rt, atrium.cameras[size_t(atrium.activeCamera)], 160, 90, pool);
        ASSERT_GT(hits.hitCount, 160 * 90 / 2);
        Points pts;
        pts.px.assign(hits.px.begin(), hits.px.end());
        pts.py.assign(hits.py.begin(), hits.py.end());
        pts.pz.assign(hits.pz.begin(), hits.pz.end());
        pts.nx.assign(hits.nx.begin(), hits.nx.end());
        pts.ny.assign(hits.ny.begin(), hits.ny.end());
        pts.nz.assign(hits.nz.begin(), hits.nz.end());
        for (const Light* light : {&sun, &lamp}) {
            runs.push_back(hard(rt, pts, *light, pool));
            runs.push_back(hard(rt, pts, *light, pool, RayMode::Single));
        }
    }
    for (size_t r = 2; r < runs.size(); ++r) EXPECT_EQ(runs[r], runs[r % 4]) << "run " << r;
    EXPECT_EQ(runs[1], runs[0]);
    EXPECT_EQ(runs[3], runs[2]);
    const auto dark = std::count(runs[0].begin(), runs[0].end(), 0.0f);
    EXPECT_GT(dark, 160 * 90 / 20);  // the sun's shadows are there
}

// =============================================================================================
// Packets against single rays.

TEST(Packets, SixteenLaneQueriesEqualSingleRayQueries) {
    Scene scene;
    addMesh(scene, makePlane(20.0f, 4), Mat4f::identity());
    addMesh(scene, makeSphere(1.0f, 48, 24), translate({0, 1.5f, 0}));
    addMesh(scene, makeBox({1, 2, 1}), translate({2.5f, 1, -1}) * rotate(30, {0, 1, 0}));
    addMesh(scene, makeTorus(1.0f, 0.3f, 32, 16), translate({-2.5f, 1, 1}));
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    Rng rng(77);
    using simd::FloatL;
    using simd::MaskL;

    // Raw rays: random segments through the scene, random active lanes.
    int blockedLanes = 0;
    for (int pack = 0; pack < 2000; ++pack) {
        alignas(64) float ox[16], oy[16], oz[16], dx[16], dy[16], dz[16], tf[16];
        Ray single[16];
        for (int i = 0; i < 16; ++i) {
            Ray& r = single[i];
            r.origin = {rng.uniform(-5, 5), rng.uniform(0.01f, 4), rng.uniform(-5, 5)};
            r.direction = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
            r.tfar = rng.uniform(0, 8);
            ox[i] = r.origin.x, oy[i] = r.origin.y, oz[i] = r.origin.z;
            dx[i] = r.direction.x, dy[i] = r.direction.y, dz[i] = r.direction.z;
            tf[i] = r.tfar;
        }
        RayL rays;
        rays.origin = {simd::loadUnaligned(ox), simd::loadUnaligned(oy), simd::loadUnaligned(oz)};
        rays.direction = {simd::loadUnaligned(dx), simd::loadUnaligned(dy),
                          simd::loadUnaligned(dz)};
        rays.tnear = FloatL(0.0f);
        rays.tfar = simd::loadUnaligned(tf);
        const uint32_t bits = pack % 3 == 0 ? 0xFFFFu : rng.next() & 0xFFFFu;
        const MaskL active = simd::maskFromBits(bits);
        const uint32_t got = simd::bitsFromMask(rt.occluded(rays, active, pack % 2 == 0));
        for (int i = 0; i < 16; ++i) {
            const bool expected = ((bits >> i) & 1u) && rt.occluded(single[i]);
            EXPECT_EQ(((got >> i) & 1u) != 0, expected) << "pack " << pack << " lane " << i;
            blockedLanes += expected;
        }
    }
    EXPECT_GT(blockedLanes, 2000);

    // Shadow rays from surface points: the lane instance of shadowRay is bit-identical to the
    // scalar one, and so are the visibilities, for every light kind.
    Camera camera;
    camera.eye = {6, 5, 7};
    camera.target = {0, 1, 0};
    const PrimaryHits hits = tracePrimaryHits(rt, camera, 96, 64, pool);
    const ShadowPoints view = hits.points();
    const Light lights[] = {directional({0.3f, -1, 0.2f}), point({0.5f, 4, 0.5f}),
                            rectangle({0, 4, 0}, {0, -1, 0}, {1, 0, 0}, 1.5f, 1.0f, 16)};
    for (const Light& light : lights)
        for (const PreparedLight& pl : shading::prepareLights(std::span<const Light>(&light, 1))) {
            for (int64_t i = 0; i + 16 <= view.count; i += 16) {
                const auto pack = [&](const shading::InputChannels& c) {
                    return Vec3T<FloatL>{simd::loadUnaligned(c.x + i), simd::loadUnaligned(c.y + i),
                                         simd::loadUnaligned(c.z + i)};
                };
                const Vec3T<FloatL> p = pack(view.position), n = pack(view.normal);
                const RayL lanes = shadowRay(p, n, pl, rt.triangleScale());
                const FloatL v = visibility(rt, p, n, pl, MaskL(true));
                for (int k = 0; k < 16; ++k) {
                    const size_t j = size_t(i + k);
                    const Vec3f pk{hits.px[j], hits.py[j], hits.pz[j]};
                    const Vec3f nk{hits.nx[j], hits.ny[j], hits.nz[j]};
                    const Ray one =
                        shadowRay(shading::broadcast<float>(pk), shading::broadcast<float>(nk), pl,
                                  rt.triangleScale());
                    if (hits.hits[j].valid()) {
                        ASSERT_EQ(lanes.origin.x[k], one.origin.x);
                        ASSERT_EQ(lanes.origin.y[k], one.origin.y);
                        ASSERT_EQ(lanes.origin.z[k], one.origin.z);
                        ASSERT_EQ(lanes.direction.x[k], one.direction.x);
                        ASSERT_EQ(lanes.tfar[k], one.tfar);
                    }
                    ASSERT_EQ(v[k], visibility(rt, pk, nk, pl)) << "point " << j;
                }
            }
        }
}

TEST(SampleShadows, ShadowLookupFeedsTheShadingKernel) {
    // The table of sampleShadows as the illumination kernel's Shadow callback: the lanes equal
    // the scalar reference given the same factors.
    Scene scene = edgeScene();
    ThreadPool pool(2);
    const EmbreeScene rt(scene, pool);
    const Light lights[] = {rectangle({0, kLightHeight, 0}, {0, -1, 0}, {1, 0, 0}, 1, 0.5f, 16),
                            point({-1.0f, 3.0f, 0.5f})};
    const std::vector<PreparedLight> prepared = shading::prepareLights(lights);
    const Points pts = floorRow(-2, 2, 37);  // 37: two full packs and a tail of 5
    std::vector<float> table(prepared.size() * pts.size());
    sampleShadows(rt, pts.view(), prepared, table, pool);
    EXPECT_GT(std::count(table.begin(), table.end(), 0.0f), 0);
    EXPECT_GT(std::count(table.begin(), table.end(), 1.0f), 0);

    using simd::FloatL;
    for (size_t first = 0; first < pts.size(); first += 16) {
        const int n = int(std::min<size_t>(16, pts.size() - first));
        shading::SurfaceT<FloatL> s;
        const auto lane = [&](auto get) {
            return FloatL([&](auto k) { return int(k) < n ? get(first + size_t(k)) : 0.0f; });
        };
        s.position = {lane([&](size_t i) { return pts.px[i]; }), FloatL(0.0f),
                      lane([&](size_t i) { return pts.pz[i]; })};
        s.normal = {FloatL(0.0f), FloatL(1.0f), FloatL(0.0f)};
        s.view = {FloatL(0.0f), FloatL(1.0f), FloatL(0.0f)};
        s.ambient = s.diffuse = {FloatL(0.5f), FloatL(0.5f), FloatL(0.5f)};
        s.specular = {FloatL(0.2f), FloatL(0.2f), FloatL(0.2f)};
        s.emission = {FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
        s.shininess = FloatL(8.0f);
        const ShadowLookup<FloatL> lookup{table.data(), int64_t(pts.size()), int64_t(first)};
        const auto terms =
            shading::shade(s, Color3f{0.0f}, prepared, SpecularModel::Blinn, simd::MaskL(true),
                           shading::LightLoop::Interleaved4, lookup);
        for (int k = 0; k < 16; ++k) {
            if (k >= n) {
                EXPECT_EQ(lookup(0)[k], 1.0f);  // past the end: unshadowed
                continue;
            }
            const size_t i = first + size_t(k);
            std::vector<float> factors(prepared.size());
            for (size_t l = 0; l < prepared.size(); ++l) factors[l] = table[l * pts.size() + i];
            const ShadowLookup<float> one{table.data(), int64_t(pts.size()), int64_t(i)};
            EXPECT_EQ(one(1), factors[1]);
            shading::SurfacePoint sp;
            sp.position = pts.position(i);
            sp.normal = sp.view = {0, 1, 0};
            sp.ambient = sp.diffuse = Color3f{0.5f};
            sp.specular = Color3f{0.2f};
            sp.shininess = 8.0f;
            const Color3f ref =
                shading::shadeScalar(sp, Color3f{0.0f}, prepared, SpecularModel::Blinn, factors)
                    .total();
            const auto t = terms.total();
            EXPECT_NEAR(t.x[k], ref.x, 2e-4f * ref.x + 1e-6f) << i;
            EXPECT_NEAR(t.y[k], ref.y, 2e-4f * ref.y + 1e-6f) << i;
        }
    }
}

TEST(ShadowRays, RejectsBadArguments) {
    Scene scene = edgeScene();
    ThreadPool pool(1);
    const EmbreeScene rt(scene, pool);
    const Points pts = floorRow(-1, 1, 10);
    std::vector<float> out(pts.size());
    const Light area = rectangle({0, 4, 0}, {0, -1, 0}, {1, 0, 0}, 1, 1);
    EXPECT_THROW(softShadows(rt, pts.view(), point({0, 4, 0}), {}, out, pool), Error);
    EXPECT_THROW(softShadows(rt, pts.view(), area, {.samples = 0}, out, pool), Error);
    EXPECT_THROW(softShadows(rt, pts.view(), area, {.samples = kMaxSoftSamples + 1}, out, pool),
                 Error);
    Light flat = area;
    std::get<AreaLight>(flat.shape).normal = {0, 0, 0};
    EXPECT_THROW(softShadows(rt, pts.view(), flat, {}, out, pool), Error);
    std::vector<float> shortOut(3);
    EXPECT_THROW(hardShadows(rt, pts.view(), prepared(area), shortOut, pool), Error);
    EXPECT_THROW(softShadows(rt, pts.view(), area, {}, shortOut, pool), Error);
    const std::vector<PreparedLight> two = {prepared(area), prepared(point({0, 3, 0}))};
    EXPECT_THROW(sampleShadows(rt, pts.view(), two, out, pool), Error);

    // Non-surface points (a cleared G-buffer: zero normal; NaN) are lit, with no ray.
    Points odd;
    odd.add({0, 0, 0}, {0, 0, 0});
    odd.add({std::nanf(""), 0, 0}, {0, 1, 0});
    odd.add({-1, 0, 0}, {0, 1, 0});  // a real point in the umbra
    EXPECT_EQ(hard(rt, odd, point({-1, 3, 0}), pool), (std::vector<float>{1, 1, 0}));
    EXPECT_EQ(soft(rt, odd, rectangle({-3, 4, 0}, {0, -1, 0}, {1, 0, 0}, 0.5f, 0.5f), pool),
              (std::vector<float>{1, 1, 0}));
}
