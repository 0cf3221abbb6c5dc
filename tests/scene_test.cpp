// Procedural primitives, the light generator and the built-in scenes: counts, closedness
// (every edge, by welded position, shared by exactly two triangles running opposite ways),
// orientation (signed volume), unit normals, parameter errors, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <variant>

#include "core/error.h"
#include "scene/builtin_scenes.h"
#include "scene/light_generator.h"
#include "scene/primitives.h"
#include "scene/scene_builder.h"

namespace lucerna {
namespace {

constexpr double kPiD = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Mesh properties.

struct EdgeCensus {
    size_t edges = 0;     // undirected, by welded position
    size_t boundary = 0;  // used once
    size_t bad = 0;       // used more than twice, or twice the same way
    size_t manifold = 0;  // used exactly twice, opposite ways
};

// Welds vertices by exact position (as a rasterizer sees them) and counts edge uses.
EdgeCensus censusEdges(const Mesh& mesh) {
    std::map<std::array<float, 3>, uint32_t> weld;
    std::vector<uint32_t> id(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3f p = mesh.positions[i];
        id[i] =
            weld.emplace(std::array<float, 3>{p.x, p.y, p.z}, uint32_t(weld.size())).first->second;
    }
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = id[mesh.indices[t + e]], b = id[mesh.indices[t + (e + 1) % 3]];
            ++directed[{a, b}];
        }
    EdgeCensus c;
    std::set<std::pair<uint32_t, uint32_t>> seen;
    for (const auto& [edge, count] : directed) {
        const auto key = std::minmax(edge.first, edge.second);
        if (!seen.insert(key).second) continue;
        ++c.edges;
        const auto back = directed.find({edge.second, edge.first});
        const int forward = count, backward = back == directed.end() ? 0 : back->second;
        if (forward + backward == 1)
            ++c.boundary;
        else if (forward == 1 && backward == 1)
            ++c.manifold;
        else
            ++c.bad;
    }
    return c;
}

double signedVolume(const Mesh& mesh) {
    double v = 0;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const Vec3f a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
                    c = mesh.positions[mesh.indices[t + 2]];
        v += double(a.x) * (double(b.y) * c.z - double(b.z) * c.y) -
             double(a.y) * (double(b.x) * c.z - double(b.z) * c.x) +
             double(a.z) * (double(b.x) * c.y - double(b.y) * c.x);
    }
    return v / 6.0;
}

Vec3f faceNormal(const Mesh& mesh, size_t t) {
    const Vec3f a = mesh.positions[mesh.indices[3 * t]],
                b = mesh.positions[mesh.indices[3 * t + 1]],
                c = mesh.positions[mesh.indices[3 * t + 2]];
    return cross(b - a, c - a);
}

// Unit normals, uvs in [0, 1], no zero-area triangle, and vertex normals on the front side of
// their triangles (so the winding and the normals agree).
void expectWellFormed(const Mesh& mesh) {
    ASSERT_NO_THROW(mesh.validate("test"));
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
    size_t badNormals = 0, badUvs = 0, tiny = 0, backNormals = 0;
    for (const Vec3f& n : mesh.normals) badNormals += std::abs(length(n) - 1.0f) > 1e-5f;
    for (const Vec2f& uv : mesh.uvs) badUvs += !(uv.x >= 0 && uv.x <= 1 && uv.y >= 0 && uv.y <= 1);
    const Vec3f extent = mesh.bounds().extent();
    const float minArea2 = 1e-9f * dot(extent, extent);  // twice the area, squared scale
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
        const Vec3f fn = faceNormal(mesh, t);
        tiny += !(length(fn) > minArea2);
        for (int k = 0; k < 3; ++k)
            backNormals += !(dot(fn, mesh.normals[mesh.indices[3 * t + k]]) > 0);
    }
    EXPECT_EQ(badNormals, 0u) << mesh.name << ": normals that are not unit length";
    EXPECT_EQ(badUvs, 0u) << mesh.name << ": uvs outside [0, 1]";
    EXPECT_EQ(tiny, 0u) << mesh.name << ": zero-area triangles";
    EXPECT_EQ(backNormals, 0u) << mesh.name << ": vertex normals behind their triangle";
}

// Closed, outward, and of about the expected volume.
void expectClosedSolid(const Mesh& mesh, double expectedVolume, double relTolerance) {
    expectWellFormed(mesh);
    const EdgeCensus c = censusEdges(mesh);
    EXPECT_GT(c.edges, 0u);
    EXPECT_EQ(c.boundary, 0u) << mesh.name << ": open edges (cracks)";
    EXPECT_EQ(c.bad, 0u) << mesh.name << ": edges used the same way twice or more than twice";
    EXPECT_EQ(c.manifold, c.edges);
    const double v = signedVolume(mesh);
    EXPECT_GT(v, 0) << mesh.name << ": faces point inward";
    EXPECT_NEAR(v / expectedVolume, 1.0, relTolerance) << mesh.name << ": volume " << v;
}

// ---------------------------------------------------------------------------------------------
// Primitives.

TEST(Primitives, PlaneIsAnOpenUpwardGrid) {
    const Mesh m = makePlane(4.0f, 5);
    EXPECT_EQ(m.vertexCount(), 36u);
    EXPECT_EQ(m.triangleCount(), 50u);
    expectWellFormed(m);
    for (size_t t = 0; t < m.triangleCount(); ++t) {
        const Vec3f n = normalize(faceNormal(m, t));
        EXPECT_NEAR(n.y, 1.0f, 1e-6f) << "triangle " << t << " does not face +y";
    }
    const EdgeCensus c = censusEdges(m);
    EXPECT_EQ(c.boundary, 20u);  // the rim: 4 sides of 5 edges
    EXPECT_EQ(c.bad, 0u);
    EXPECT_EQ(c.manifold, c.edges - c.boundary);
    const Bounds3f b = m.bounds();
    EXPECT_EQ(b.lo, (Vec3f{-2, 0, -2}));
    EXPECT_EQ(b.hi, (Vec3f{2, 0, 2}));
}

TEST(Primitives, GridIsRectangular) {
    const Mesh m = makeGrid(6.0f, 2.0f, 3, 4);
    EXPECT_EQ(m.vertexCount(), 20u);
    EXPECT_EQ(m.triangleCount(), 24u);
    expectWellFormed(m);
    EXPECT_EQ(m.bounds().lo, (Vec3f{-3, 0, -1}));
    EXPECT_EQ(m.bounds().hi, (Vec3f{3, 0, 1}));
}

TEST(Primitives, BoxIsClosedWithFlatNormals) {
    const Mesh m = makeBox({2, 3, 4});
    EXPECT_EQ(m.vertexCount(), 24u);
    EXPECT_EQ(m.triangleCount(), 12u);
    expectClosedSolid(m, 24.0, 1e-6);
    for (size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 0; k < 3; ++k)
            EXPECT_EQ(m.normals[m.indices[3 * t + k]], normalize(faceNormal(m, t)));
}

TEST(Primitives, SphereIsClosed) {
    const Mesh m = makeSphere(0.5f, 32, 16);
    EXPECT_EQ(m.vertexCount(), 15u * 33u + 64u);
    EXPECT_EQ(m.triangleCount(), 2u * 32u * 15u);
    expectClosedSolid(m, 4.0 / 3.0 * kPiD * 0.125, 0.03);
    // Finer tessellation converges on the sphere.
    const Mesh fine = makeSphere(2.0f, 128, 64);
    expectClosedSolid(fine, 4.0 / 3.0 * kPiD * 8.0, 0.002);
    // Every vertex on the sphere.
    for (const Vec3f& p : fine.positions) EXPECT_NEAR(length(p), 2.0f, 1e-5f);
}

TEST(Primitives, CoarsestSphereIsClosed) {
    const Mesh m = makeSphere(1.0f, 3, 2);  // two triangle fans: a triangular bipyramid
    EXPECT_EQ(m.triangleCount(), 6u);
    const double equator = 3.0 * std::sqrt(3.0) / 4.0;  // area of the unit-circle triangle
    expectClosedSolid(m, 2.0 * equator / 3.0, 1e-5);
}

TEST(Primitives, CylinderIsClosed) {
    const Mesh m = makeCylinder(0.5f, 2.0f, 32);
    EXPECT_EQ(m.vertexCount(), 4u * 32u + 4u);
    EXPECT_EQ(m.triangleCount(), 4u * 32u);
    expectClosedSolid(m, kPiD * 0.25 * 2.0, 0.01);
    const Mesh odd = makeCylinder(1.0f, 0.1f, 3);
    expectClosedSolid(odd, 3.0 * std::sqrt(3.0) / 4.0 * 0.1, 1e-5);
}

TEST(Primitives, ConeIsClosed) {
    const Mesh m = makeCone(0.5f, 1.5f, 32);
    EXPECT_EQ(m.vertexCount(), 3u * 32u + 2u);
    EXPECT_EQ(m.triangleCount(), 2u * 32u);
    expectClosedSolid(m, kPiD * 0.25 * 1.5 / 3.0, 0.01);
    const Bounds3f b = m.bounds();
    EXPECT_FLOAT_EQ(b.hi.y, 0.75f);
    EXPECT_FLOAT_EQ(b.lo.y, -0.75f);
}

TEST(Primitives, TorusIsClosed) {
    const Mesh m = makeTorus(1.0f, 0.25f, 48, 24);
    EXPECT_EQ(m.vertexCount(), 49u * 25u);
    EXPECT_EQ(m.triangleCount(), 2u * 48u * 24u);
    expectClosedSolid(m, 2.0 * kPiD * kPiD * 1.0 * 0.0625, 0.02);
    const Mesh coarse = makeTorus(0.5f, 0.2f, 3, 3);
    expectWellFormed(coarse);
    EXPECT_EQ(censusEdges(coarse).boundary, 0u);
    EXPECT_GT(signedVolume(coarse), 0);
}

TEST(Primitives, DefaultsAreClosed) {
    expectClosedSolid(makeSphere(), 4.0 / 3.0 * kPiD * 0.125, 0.03);
    expectClosedSolid(makeCylinder(), kPiD * 0.25, 0.01);
    expectClosedSolid(makeCone(), kPiD * 0.25 / 3.0, 0.01);
    expectClosedSolid(makeTorus(), 2.0 * kPiD * kPiD * 0.5 * 0.04, 0.04);
}

// Expects `make` to throw an Error whose message names the primitive and the parameter.
void expectRejected(const std::function<void()>& make, const std::string& primitive,
                    const std::string& parameter) {
    try {
        make();
        ADD_FAILURE() << primitive << " accepted a bad " << parameter;
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(primitive), std::string::npos) << what;
        EXPECT_NE(what.find(parameter), std::string::npos) << what;
    }
}

TEST(Primitives, RejectBadParameters) {
    const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
    expectRejected([] { makePlane(0.0f); }, "makePlane", "size");
    expectRejected([&] { makePlane(nan); }, "makePlane", "size");
    expectRejected([] { makePlane(1.0f, 0); }, "makePlane", "divisions");
    expectRejected([] { makePlane(1.0f, 100000); }, "makePlane", "divisions");
    expectRejected([] { makeBox({1, -1, 1}); }, "makeBox", "extents.y");
    expectRejected([&] { makeBox({inf, 1, 1}); }, "makeBox", "extents.x");
    expectRejected([] { makeSphere(-1.0f); }, "makeSphere", "radius");
    expectRejected([] { makeSphere(1.0f, 2, 8); }, "makeSphere", "segments");
    expectRejected([] { makeSphere(1.0f, 8, 1); }, "makeSphere", "rings");
    expectRejected([] { makeCylinder(0.0f); }, "makeCylinder", "radius");
    expectRejected([&] { makeCylinder(1.0f, nan); }, "makeCylinder", "height");
    expectRejected([] { makeCylinder(1.0f, 1.0f, 2); }, "makeCylinder", "segments");
    expectRejected([] { makeCone(1.0f, -2.0f); }, "makeCone", "height");
    expectRejected([] { makeCone(1.0f, 1.0f, -5); }, "makeCone", "segments");
    expectRejected([] { makeTorus(0.0f, 0.1f); }, "makeTorus", "major");
    expectRejected([] { makeTorus(1.0f, 1.5f); }, "makeTorus", "minor");
    expectRejected([] { makeTorus(1.0f, 0.2f, 2, 8); }, "makeTorus", "segments");
    expectRejected([] { makeTorus(1.0f, 0.2f, 8, 2); }, "makeTorus", "sides");
}

// ---------------------------------------------------------------------------------------------
// Builder helpers.

TEST(SceneBuilder, ArcadeIsClosed) {
    const int bays = 5, n = 32;
    const Mesh m = makeArcade(bays, 4.0f, 1.6f, 1.0f, n);
    EXPECT_EQ(m.triangleCount(), size_t(bays * (7 * n + 4) + n));
    // Per bay: a 4 × 2 rectangle less a half disk of radius 1.6 (polygonal: n triangles of the
    // semicircle's inscribed fan), times the thickness.
    const double halfDisk = 0.5 * n * 1.6 * 1.6 * std::sin(kPiD / n);
    expectClosedSolid(m, bays * (8.0 - halfDisk) * 1.0, 1e-4);
    const Bounds3f b = m.bounds();
    EXPECT_EQ(b.lo, (Vec3f{-10, 0, -0.5f}));
    EXPECT_EQ(b.hi, (Vec3f{10, 2, 0.5f}));
    const Mesh single = makeArcade(1, 3.0f, 0.5f, 0.2f, 4);
    expectClosedSolid(single, (4.5 - 0.5 * 4 * 0.25 * std::sin(kPiD / 4)) * 0.2, 1e-4);
}

TEST(SceneBuilder, ArcadeRejectsBadParameters) {
    expectRejected([] { makeArcade(3, 4.0f, 2.0f, 1.0f, 16); }, "makeArcade", "radius");
    expectRejected([] { makeArcade(3, 4.0f, 1.0f, 1.0f, 18); }, "makeArcade", "segments");
    expectRejected([] { makeArcade(0, 4.0f, 1.0f, 1.0f, 16); }, "makeArcade", "bays");
    expectRejected([] { makeArcade(2, 4.0f, 1.0f, 0.0f, 16); }, "makeArcade", "thickness");
}

TEST(SceneBuilder, AppendMeshTransformsAndKeepsClosedness) {
    Mesh merged;
    appendMesh(merged, makeBox({1, 1, 1}), Mat4f::identity());
    appendMesh(merged, makeSphere(0.5f, 16, 8),
               translate({3, 0, 0}) * rotate(30, {1, 1, 0}) * scale({2, 2, 2}));
    EXPECT_EQ(merged.triangleCount(), 12u + 2u * 16u * 7u);
    EXPECT_EQ(*std::max_element(merged.indices.begin(), merged.indices.end()),
              uint32_t(merged.vertexCount() - 1));
    EXPECT_EQ(*std::min_element(merged.indices.begin() + 36, merged.indices.end()), 24u);
    EXPECT_NEAR(merged.bounds().hi.x, 4.0f, 0.1f);  // the sphere's radius 1 at x = 3
    const Mesh sphere = makeSphere(0.5f, 16, 8);
    expectClosedSolid(merged, 1.0 + 8.0 * signedVolume(sphere), 1e-4);
    EXPECT_THROW(appendMesh(merged, makeBox(), scale({-1, 1, 1})), Error);
}

// ---------------------------------------------------------------------------------------------
// Light generator.

bool sameLights(const std::vector<Light>& a, const std::vector<Light>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
        const auto &pa = std::get<PointLight>(a[i].shape), pb = std::get<PointLight>(b[i].shape);
        if (!(pa.position == pb.position) || !(a[i].diffuse == b[i].diffuse) ||
            a[i].attenuation.range != b[i].attenuation.range || a[i].name != b[i].name)
            return false;
    }
    return true;
}

TEST(LightGenerator, SameSeedSameLights) {
    LightGeneratorSpec spec;
    spec.count = 500;
    spec.seed = 42;
    EXPECT_TRUE(sameLights(generateLights(spec), generateLights(spec)));
    LightGeneratorSpec other = spec;
    other.seed = 43;
    EXPECT_FALSE(sameLights(generateLights(spec), generateLights(other)));
    // A prefix property: more lights extend the list without changing the first ones.
    LightGeneratorSpec more = spec;
    more.count = 600;
    std::vector<Light> longer = generateLights(more);
    longer.resize(500);
    EXPECT_TRUE(sameLights(generateLights(spec), longer));
}

TEST(LightGenerator, RespectsTheSpec) {
    LightGeneratorSpec spec;
    spec.count = 2000;
    spec.seed = 7;
    spec.bounds = {{-30, 0.5f, -12}, {30, 15.5f, 12}};
    spec.rangeMin = 35.0f;
    spec.rangeMax = 40.0f;
    spec.colorMin = {0.1f, 0.2f, 0.3f};
    spec.colorMax = {0.4f, 0.5f, 0.6f};
    spec.intensity = 2.5f;
    spec.attenuation = Attenuation::Model::InverseSquare;
    const std::vector<Light> lights = generateLights(spec);
    ASSERT_EQ(lights.size(), 2000u);
    Bounds3f seen;
    float rangeLo = 1e30f, rangeHi = -1e30f;
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        ASSERT_TRUE(std::holds_alternative<PointLight>(l.shape));
        const Vec3f p = std::get<PointLight>(l.shape).position;
        seen.expand(p);
        EXPECT_EQ(l.name, "gen" + std::to_string(i));
        EXPECT_TRUE(p.x >= -30 && p.x <= 30 && p.y >= 0.5f && p.y <= 15.5f && p.z >= -12 &&
                    p.z <= 12)
            << l.name;
        const float r = l.attenuation.range;
        EXPECT_TRUE(r >= 35.0f && r <= 40.0f) << l.name << " range " << r;
        rangeLo = std::min(rangeLo, r);
        rangeHi = std::max(rangeHi, r);
        for (int c = 0; c < 3; ++c)
            EXPECT_TRUE(l.diffuse[c] >= spec.colorMin[c] && l.diffuse[c] <= spec.colorMax[c]);
        EXPECT_EQ(l.specular, l.diffuse);
        EXPECT_EQ(l.ambient, Color3f{0.0f});
        EXPECT_EQ(l.intensity, 2.5f);
        EXPECT_EQ(l.attenuation.model, Attenuation::Model::InverseSquare);
        EXPECT_TRUE(l.attenuation.finiteRange());
    }
    // Spread over the whole box and interval (uniform: 2000 draws reach within 2% of the ends).
    EXPECT_LT(seen.lo.x, -28.8f);
    EXPECT_GT(seen.hi.x, 28.8f);
    EXPECT_LT(seen.lo.y, 0.8f);
    EXPECT_GT(seen.hi.y, 15.2f);
    EXPECT_LT(rangeLo, 35.1f);
    EXPECT_GT(rangeHi, 39.9f);
    // The mean of a uniform draw is the interval's middle.
    double meanX = 0;
    for (const Light& l : lights) meanX += std::get<PointLight>(l.shape).position.x;
    EXPECT_NEAR(meanX / 2000.0, 0.0, 1.5);
}

TEST(LightGenerator, DegenerateButValidSpecs) {
    LightGeneratorSpec spec;
    spec.count = 0;
    EXPECT_TRUE(generateLights(spec).empty());
    spec.count = 10;
    spec.bounds = {{1, 2, 3}, {1, 2, 3}};  // a point
    spec.rangeMin = spec.rangeMax = 1.5f;
    for (const Light& l : generateLights(spec)) {
        EXPECT_EQ(std::get<PointLight>(l.shape).position, (Vec3f{1, 2, 3}));
        EXPECT_EQ(l.attenuation.range, 1.5f);
    }
    // Polynomial: 1 / (1 + d²), windowed.
    spec.attenuation = Attenuation::Model::Polynomial;
    for (const Light& l : generateLights(spec)) {
        EXPECT_EQ(l.attenuation.model, Attenuation::Model::Polynomial);
        EXPECT_EQ(l.attenuation.constant, 1.0f);
        EXPECT_EQ(l.attenuation.linear, 0.0f);
        EXPECT_EQ(l.attenuation.quadratic, 1.0f);
    }
}

TEST(LightGenerator, RejectsBadSpecs) {
    const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
    auto rejects = [](const std::function<void(LightGeneratorSpec&)>& edit) {
        LightGeneratorSpec spec;
        edit(spec);
        EXPECT_THROW(generateLights(spec), Error);
    };
    rejects([](auto& s) { s.count = -1; });
    rejects([](auto& s) { s.count = 1'000'001; });
    rejects([](auto& s) { s.bounds = Bounds3f{}; });  // empty
    rejects([](auto& s) { s.bounds = {{0, 0, 0}, {-1, 1, 1}}; });
    rejects([&](auto& s) { s.bounds.hi.y = nan; });
    rejects([&](auto& s) { s.bounds.hi.z = inf; });
    rejects([](auto& s) { s.rangeMin = 0.0f; });
    rejects([](auto& s) { s.rangeMin = -1.0f; });
    rejects([](auto& s) {
        s.rangeMin = 3.0f;
        s.rangeMax = 2.0f;
    });
    rejects([&](auto& s) { s.rangeMax = inf; });
    rejects([](auto& s) {
        s.colorMin = Color3f{0.9f};
        s.colorMax = Color3f{0.1f};
    });
    rejects([](auto& s) { s.intensity = -1.0f; });
    LightGeneratorSpec ok;
    ok.count = 1'000'000;
    EXPECT_EQ(generateLights(ok).size(), 1'000'000u);
}

// ---------------------------------------------------------------------------------------------
// Built-in scenes.

// View-space depth (distance in front of the camera) of a world point.
float viewDepth(const Camera& camera, Vec3f p) {
    return -camera.viewFromWorld().point(p).z;
}

TEST(BuiltinScenes, NamesAndUnknownName) {
    const std::vector<std::string> names = builtinSceneNames();
    const std::set<std::string> expected{"demo",    "atrium",  "triangles-1m", "cube",
                                         "spheres", "lowpoly", "cornell",      "glass"};
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), expected);
    try {
        makeBuiltinScene("cornell-box");
        ADD_FAILURE() << "an unknown name was accepted";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("cornell-box"), std::string::npos) << what;
        for (const std::string& n : names) EXPECT_NE(what.find(n), std::string::npos) << what;
    }
}

TEST(BuiltinScenes, EachValidatesAndFitsItsCamera) {
    for (const std::string& name : builtinSceneNames()) {
        SCOPED_TRACE(name);
        const Scene s = makeBuiltinScene(name);
        EXPECT_NO_THROW(s.validate());
        EXPECT_EQ(s.name, name);
        ASSERT_FALSE(s.cameras.empty());
        EXPECT_FALSE(s.lights.empty());
        // Fog only in the demo (its showcase); the benchmark and test scenes have none.
        EXPECT_EQ(s.fog.mode, name == "demo" ? Fog::Mode::Exponential2 : Fog::Mode::None);
        const Camera& cam = s.cameras[size_t(s.activeCamera)];
        // Far encloses the scene; near is not needlessly small (depth precision).
        const Bounds3f b = s.bounds();
        float farthest = 0;
        for (int i = 0; i < 8; ++i) farthest = std::max(farthest, viewDepth(cam, b.corner(i)));
        EXPECT_LT(farthest, cam.zFar);
        EXPECT_GT(farthest, 0.25f * cam.zFar) << "far plane much farther than the scene";
        EXPECT_LE(cam.zFar / cam.zNear, 1000.0f);
        // Open geometry only is double-sided: every mesh drawn with a single-sided material
        // is closed, except the floors and walls seen from inside only (grids, and the
        // Cornell box's published wall quads).
        for (const Object& o : s.objects) {
            const Mesh& m = s.meshes[size_t(o.mesh)];
            const bool open =
                m.name == "grid" || m.name == "plane" || m.name == "sheets" || m.name == "wall";
            if (s.materials[size_t(o.material)].doubleSided) {
                EXPECT_TRUE(open) << o.name << " is closed but double-sided";
            } else if (!open) {
                const EdgeCensus c = censusEdges(m);
                EXPECT_EQ(c.boundary + c.bad, 0u) << o.name << " (" << m.name << ") is not closed";
            }
        }
    }
}

TEST(BuiltinScenes, TriangleCounts) {
    const Scene demo = makeBuiltinScene("demo");
    const Scene atrium = makeBuiltinScene("atrium");
    const Scene tri = makeBuiltinScene("triangles-1m");
    std::cout << "demo " << demo.triangleCount() << ", atrium " << atrium.triangleCount()
              << ", triangles-1m " << tri.triangleCount() << " triangles\n";
    EXPECT_GE(demo.triangleCount(), 5000u);
    EXPECT_LE(demo.triangleCount(), 60000u);
    EXPECT_GE(atrium.triangleCount(), 190000u);
    EXPECT_LE(atrium.triangleCount(), 220000u);
    EXPECT_EQ(tri.triangleCount(), 1000000u);
    EXPECT_EQ(tri.objects.size(), 1u);
    EXPECT_EQ(makeBuiltinScene("cube").triangleCount(), 12u);
    EXPECT_EQ(makeBuiltinScene("spheres").triangleCount(), 200u + 3u * 2208u);
}

TEST(BuiltinScenes, DemoHasTheShowcaseIngredients) {
    const Scene s = makeBuiltinScene("demo");
    EXPECT_NEAR(s.ambient.x, 0.06f, 1e-6f);
    // One light of each type: a raking sun (under 30° above the horizon: long shadows), a
    // smooth spot light, an area light (a penumbra) and a point light of finite range.
    int directional = 0, smoothSpots = 0, areas = 0, points = 0;
    for (const Light& l : s.lights) {
        if (const auto* d = std::get_if<DirectionalLight>(&l.shape)) {
            ++directional;
            const float elevation =
                std::asin(-normalize(d->direction).y) * 180.0f / std::numbers::pi_v<float>;
            EXPECT_LT(elevation, 30.0f) << l.name;
            EXPECT_GT(elevation, 10.0f) << l.name;
        }
        if (const auto* spot = std::get_if<SpotLight>(&l.shape))
            smoothSpots += spot->cone == SpotLight::Cone::Smooth;
        areas += std::holds_alternative<AreaLight>(l.shape);
        if (std::holds_alternative<PointLight>(l.shape)) {
            EXPECT_TRUE(l.attenuation.finiteRange()) << l.name;
            ++points;
        }
        EXPECT_TRUE(l.castsShadows) << l.name;
    }
    EXPECT_EQ(directional, 1);
    EXPECT_EQ(smoothSpots, 1);
    EXPECT_EQ(areas, 1);
    EXPECT_EQ(points, 1);
    // Its render defaults: shadow maps (builtinSceneSettings); the area-lit cornell and glass:
    // ray-traced shadows; the other scenes: none.
    EXPECT_EQ(builtinSceneSettings("demo").shadows, ShadowTechnique::Map);
    for (const std::string& name : builtinSceneNames()) {
        const bool rayTraced = name == "cornell" || name == "glass";
        if (name == "demo") continue;
        EXPECT_EQ(builtinSceneSettings(name).shadows,
                  rayTraced ? ShadowTechnique::RayTraced : ShadowTechnique::None)
            << name;
    }
    // Seven objects (the six of the lecture and a mirror sphere), each its own material, of
    // distinct shininess; exactly one emissive, at least one that the ray-traced methods
    // reflect or refract through.
    ASSERT_EQ(s.objects.size(), 7u);
    std::set<int> materials;
    std::set<float> shininess;
    int emissive = 0;
    for (const Object& o : s.objects) materials.insert(o.material);
    for (const Material& m : s.materials) {
        shininess.insert(m.shininess);
        emissive += maxComponent(m.emission) > 0;
    }
    EXPECT_EQ(materials.size(), 7u);
    EXPECT_EQ(shininess.size(), s.materials.size());
    EXPECT_TRUE(std::any_of(s.materials.begin(), s.materials.end(), [](const Material& m) {
        return m.reflectivity > 0 || m.opacity < 1;
    })) << "the demo has nothing for ray tracing to reflect or refract";
    EXPECT_EQ(emissive, 1);
    // The camera shows every object but the floor whole at 16:9, in front of the near plane.
    const Camera& cam = s.cameras[0];
    const Mat4f clipFromWorld = cam.clipFromWorld(1280.0f / 720.0f);
    for (const Object& o : s.objects) {
        const Bounds3f b = transformBounds(o.worldFromObject, s.meshes[size_t(o.mesh)].bounds());
        for (int i = 0; i < 8; ++i) {
            const Vec4f clip = clipFromWorld * Vec4f(b.corner(i), 1.0f);
            if (o.name == "floor") continue;  // the floor runs out of the frame and under us
            EXPECT_GT(viewDepth(cam, b.corner(i)), cam.zNear) << o.name;
            EXPECT_LE(std::abs(clip.x / clip.w), 1.0f) << o.name << " leaves the frame";
            EXPECT_LE(std::abs(clip.y / clip.w), 1.0f) << o.name << " leaves the frame";
        }
    }
}

// The Cornell box's published numbers (Cornell Program of Computer Graphics, "Cornell Box
// Data"), in metres: the room 556 × 548.8 × 559.2 mm, the light 130 × 105 mm under the
// ceiling opening (x 213..343, z 227..332), the camera at (278, 273, −800) mm looking along +z
// with a vertical fov of 2·atan(12.5 / 35).
TEST(BuiltinScenes, CornellBoxHasItsPublishedDimensions) {
    const Scene s = makeBuiltinScene("cornell");
    const Bounds3f b = s.bounds();
    EXPECT_NEAR(b.lo.x, 0.0f, 1e-6f);
    EXPECT_NEAR(b.hi.x, 0.556f, 1e-6f);
    EXPECT_NEAR(b.lo.y, 0.0f, 1e-6f);
    EXPECT_NEAR(b.hi.y, 0.5488f, 1e-6f);
    EXPECT_NEAR(b.lo.z, 0.0f, 1e-6f);
    EXPECT_NEAR(b.hi.z, 0.5592f, 1e-6f);
    // The measured irregular corners: the floor's far corner on the red side at x = 549.6 mm,
    // the red wall's foot at the front at x = 552.8 mm.
    auto hasVertex = [&](Vec3f p) {
        for (const Mesh& m : s.meshes)
            for (const Vec3f& q : m.positions)
                if (length(q - p) < 1e-6f) return true;
        return false;
    };
    EXPECT_TRUE(hasVertex({0.5496f, 0.0f, 0.5592f}));
    EXPECT_TRUE(hasVertex({0.5528f, 0.0f, 0.0f}));
    EXPECT_TRUE(hasVertex({0.423f, 0.33f, 0.247f}));  // the tall block's top
    EXPECT_TRUE(hasVertex({0.13f, 0.165f, 0.065f}));  // the short block's top
    ASSERT_EQ(s.lights.size(), 1u);
    const Light& l = s.lights[0];
    const auto* area = std::get_if<AreaLight>(&l.shape);
    ASSERT_NE(area, nullptr);
    EXPECT_EQ(area->shape, AreaLight::Shape::Rectangle);
    EXPECT_NEAR(2 * area->halfWidth, 0.130f, 1e-6f);
    EXPECT_NEAR(2 * area->halfHeight, 0.105f, 1e-6f);
    EXPECT_NEAR(length(normalize(area->uAxis) - Vec3f{1, 0, 0}), 0.0f, 1e-6f);  // 130 along x
    EXPECT_NEAR(area->position.x, 0.278f, 1e-6f);
    EXPECT_NEAR(area->position.z, 0.2795f, 1e-6f);
    // Inside the room, within 2 mm under the ceiling, facing down.
    EXPECT_LT(area->position.y, 0.5488f);
    EXPECT_GT(area->position.y, 0.5468f);
    EXPECT_NEAR(dot(normalize(area->normal), Vec3f{0, -1, 0}), 1.0f, 1e-6f);
    EXPECT_GE(area->samples, 32);
    EXPECT_EQ(l.attenuation.model, Attenuation::Model::InverseSquare);
    EXPECT_GT(l.intensity, 0.0f);
    // Diffuse only, with the published colours' usual RGB reduction.
    for (const Material& m : s.materials) EXPECT_EQ(maxComponent(m.specular), 0.0f) << m.name;
    const Camera& cam = s.cameras[0];
    EXPECT_NEAR(length(cam.eye - Vec3f{0.278f, 0.273f, -0.8f}), 0.0f, 1e-6f);
    EXPECT_NEAR(dot(normalize(cam.target - cam.eye), Vec3f{0, 0, 1}), 1.0f, 1e-6f);
    EXPECT_NEAR(cam.fovYDeg, 2 * std::atan(12.5 / 35.0) * 180 / kPiD, 1e-3);
    const RenderSettings r = builtinSceneSettings("cornell");
    EXPECT_EQ(r.width, 512);
    EXPECT_EQ(r.height, 512);
}

// builtin:glass has what reflection and refraction need: glass (ior 1.5, mostly transparent),
// a mirror, a textured floor for refraction to displace, an area light over the glass sphere.
TEST(BuiltinScenes, GlassHasAMirrorGlassAndATexturedFloor) {
    const Scene s = makeBuiltinScene("glass");
    int glass = 0, mirrors = 0;
    for (const Material& m : s.materials) {
        glass += m.ior == 1.5f && m.opacity < 1;
        mirrors += m.reflectivity >= 0.8f;
    }
    EXPECT_GE(glass, 1);
    EXPECT_GE(mirrors, 1);
    const Object* floor = nullptr;
    const Object* glassSphere = nullptr;
    for (const Object& o : s.objects) {
        if (o.name == "floor") floor = &o;
        if (o.name == "glass sphere") glassSphere = &o;
    }
    ASSERT_NE(floor, nullptr);
    EXPECT_TRUE(s.materials[size_t(floor->material)].diffuseMap.present());
    ASSERT_NE(glassSphere, nullptr);
    const Material& g = s.materials[size_t(glassSphere->material)];
    EXPECT_EQ(g.ior, 1.5f);
    EXPECT_LT(g.opacity, 1.0f);
    // The caustic: the glass sphere right under the area light, which faces down.
    const Bounds3f sb =
        transformBounds(glassSphere->worldFromObject, s.meshes[size_t(glassSphere->mesh)].bounds());
    const AreaLight* area = nullptr;
    for (const Light& l : s.lights)
        if (const auto* a = std::get_if<AreaLight>(&l.shape)) area = a;
    ASSERT_NE(area, nullptr);
    const Vec3f c = (sb.lo + sb.hi) * 0.5f;
    EXPECT_NEAR(area->position.x, c.x, 0.05f);
    EXPECT_NEAR(area->position.z, c.z, 0.05f);
    EXPECT_GT(area->position.y, sb.hi.y);
    EXPECT_LT(area->normal.y, 0.0f);
    EXPECT_LT(sb.lo.y, 0.01f);  // resting on the floor
    EXPECT_EQ(builtinSceneSettings("glass").shadows, ShadowTechnique::RayTraced);
}

TEST(BuiltinScenes, AtriumIsAHall) {
    const Scene s = makeBuiltinScene("atrium");
    const Bounds3f b = s.bounds();
    EXPECT_NEAR(b.lo.x, -30, 0.01f);
    EXPECT_NEAR(b.hi.x, 30, 0.01f);
    EXPECT_NEAR(b.lo.y, 0, 0.01f);
    EXPECT_NEAR(b.hi.y, 16, 0.01f);
    EXPECT_NEAR(b.lo.z, -12, 0.01f);
    EXPECT_NEAR(b.hi.z, 12, 0.01f);
    // The light box lies inside the hall.
    const Bounds3f lb = atriumLightBounds();
    EXPECT_FALSE(lb.empty());
    for (int i = 0; i < 8; ++i) {
        const Vec3f c = lb.corner(i);
        EXPECT_TRUE(c.x > b.lo.x && c.x < b.hi.x && c.y > b.lo.y && c.y < b.hi.y && c.z > b.lo.z &&
                    c.z < b.hi.z);
    }
    EXPECT_GT(lb.extent().x, 55.0f);
    // Eight point lights with a finite range, inside the light box.
    int points = 0;
    for (const Light& l : s.lights)
        if (const auto* p = std::get_if<PointLight>(&l.shape)) {
            ++points;
            EXPECT_TRUE(l.attenuation.finiteRange());
            EXPECT_TRUE(p->position.x > lb.lo.x && p->position.x < lb.hi.x);
        }
    EXPECT_EQ(points, 8);
    // The shell (floor and walls) faces into the hall.
    const Vec3f inside{0, 8, 0};
    int shell = 0;
    for (const Object& o : s.objects) {
        if (o.name != "floor" && o.name.rfind("wall", 0) != 0) continue;
        ++shell;
        const Mesh& m = s.meshes[size_t(o.mesh)];
        size_t outward = 0;
        for (size_t t = 0; t < m.triangleCount(); ++t) {
            const Vec3f a = o.worldFromObject.point(m.positions[m.indices[3 * t]]);
            const Vec3f bb = o.worldFromObject.point(m.positions[m.indices[3 * t + 1]]);
            const Vec3f c = o.worldFromObject.point(m.positions[m.indices[3 * t + 2]]);
            outward += dot(cross(bb - a, c - a), inside - a) <= 0;
        }
        EXPECT_EQ(outward, 0u) << o.name << " faces out of the hall";
    }
    EXPECT_EQ(shell, 5);
    // The camera stands inside, at one end, and looks down the hall (+x).
    const Camera& cam = s.cameras[0];
    EXPECT_LT(cam.eye.x, -25.0f);
    EXPECT_GT(normalize(cam.target - cam.eye).x, 0.9f);
    EXPECT_NEAR(cam.fovYDeg, 60.0f, 5.0f);
    // Generated benchmark lights fit the box.
    LightGeneratorSpec spec;
    spec.count = 256;
    spec.bounds = lb;
    EXPECT_NO_THROW(generateLights(spec));
}

// Möller–Trumbore: whether the ray o + t·d (t > 0) hits the triangle.
bool rayHits(Vec3f o, Vec3f d, Vec3f a, Vec3f b, Vec3f c) {
    const Vec3f e1 = b - a, e2 = c - a, p = cross(d, e2);
    const float det = dot(e1, p);
    if (std::abs(det) < 1e-12f) return false;
    const float inv = 1.0f / det;
    const Vec3f s = o - a;
    const float u = dot(s, p) * inv;
    if (u < 0 || u > 1) return false;
    const Vec3f q = cross(s, e1);
    const float v = dot(d, q) * inv;
    if (v < 0 || u + v > 1) return false;
    return dot(e2, q) * inv > 0;
}

TEST(BuiltinScenes, TrianglesMillionFillsTheViewWithSmallTriangles) {
    const Scene s = makeBuiltinScene("triangles-1m");
    const Mesh& m = s.meshes[size_t(s.objects[0].mesh)];
    const Camera& cam = s.cameras[0];
    const float width = 1280, height = 720;
    const Mat4f clipFromWorld = cam.clipFromWorld(width / height);
    auto toPixel = [&](Vec3f p, bool& inside) {
        const Vec4f c = clipFromWorld * Vec4f(p, 1.0f);
        const float x = c.x / c.w, y = c.y / c.w;
        inside = inside && std::abs(x) <= 1 && std::abs(y) <= 1 && c.w > cam.zNear;
        return Vec3f{(x + 1) * 0.5f * width, (1 - y) * 0.5f * height, 0};
    };
    double areaSum = 0;
    size_t inView = 0, backFacing = 0;
    for (size_t t = 0; t < m.triangleCount(); ++t) {
        bool inside = true;
        const Vec3f a = toPixel(m.positions[m.indices[3 * t]], inside);
        const Vec3f b = toPixel(m.positions[m.indices[3 * t + 1]], inside);
        const Vec3f c = toPixel(m.positions[m.indices[3 * t + 2]], inside);
        // Screen y points down, so a counter-clockwise (front) triangle has negative z here.
        const float z2 = cross(b - a, c - a).z;
        backFacing += z2 >= 0;
        if (!inside) continue;
        ++inView;
        areaSum += 0.5 * std::abs(z2);
    }
    const double meanArea = areaSum / double(inView);
    std::cout << "triangles-1m: " << inView << " of " << m.triangleCount()
              << " triangles wholly in view, mean area " << meanArea << " pixels\n";
    EXPECT_EQ(backFacing, 0u);
    EXPECT_GT(double(inView), 0.95 * double(m.triangleCount()));
    EXPECT_GT(meanArea, 10.0);
    EXPECT_LT(meanArea, 50.0);
    // Rays through the corner and centre pixels hit all 16 sheets.
    const Mat4f worldFromView = inverse(cam.viewFromWorld());
    const float tanHalf = std::tan(radians(0.5f * cam.fovYDeg));
    for (Vec2f pixel : {Vec2f{0.5f, 0.5f}, Vec2f{1279.5f, 0.5f}, Vec2f{0.5f, 719.5f},
                        Vec2f{1279.5f, 719.5f}, Vec2f{640.25f, 360.25f}}) {
        const float x = (2 * pixel.x / width - 1) * tanHalf * width / height;
        const float y = (1 - 2 * pixel.y / height) * tanHalf;
        const Vec3f dir = worldFromView.vector({x, y, -1});
        int hits = 0;
        for (size_t t = 0; t < m.triangleCount(); ++t)
            hits += rayHits(cam.eye, dir, m.positions[m.indices[3 * t]],
                            m.positions[m.indices[3 * t + 1]], m.positions[m.indices[3 * t + 2]]);
        EXPECT_EQ(hits, 16) << "pixel " << pixel.x << ", " << pixel.y;
    }
}

TEST(BuiltinScenes, Deterministic) {
    const Scene a = makeBuiltinScene("atrium"), b = makeBuiltinScene("atrium");
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (size_t i = 0; i < a.objects.size(); ++i) {
        EXPECT_EQ(a.objects[i].name, b.objects[i].name);
        EXPECT_TRUE(a.objects[i].worldFromObject == b.objects[i].worldFromObject);
    }
}

}  // namespace
}  // namespace lucerna
