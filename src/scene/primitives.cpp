// Procedural primitives (primitives.h). Every closed shape is watertight by construction:
// a position shared by several vertices (a seam column, a pole, a cap rim) is computed once,
// from the same angle index, and copied, so welded positions are bit-identical and a
// rasterizer with a consistent fill rule covers each pixel of the silhouette exactly once.
// Winding: counter-clockwise seen from outside, i.e. cross(b − a, c − a) points outward.
// UVs: OpenGL's lower-left origin (v grows with y on the sides); u grows counter-clockwise
// seen from +y, starting at +x.
//
// Counts (s = segments, r = rings, t = sides, d = divisions):
//   plane      (d+1)² vertices        2d² triangles       (open)
//   box        24                     12
//   sphere     (r−1)(s+1) + 2s        2s(r−1)             poles are triangle fans
//   cylinder   4s + 4                 4s
//   cone       3s + 2                 2s
//   torus      (s+1)(t+1)             2st
#include "scene/primitives.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/memory_budget.h"
#include "scene/scene_builder.h"

namespace lucerna {

namespace {

// Unit direction in the xz-plane at angle index j of `segments`, counter-clockwise seen from
// +y starting at +x: (cos φ, 0, −sin φ). j == segments wraps to 0, so the seam column is a
// bit-exact copy of the first one.
Vec3f ringDirection(int j, int segments) {
    const double phi = 2.0 * std::numbers::pi * double(j % segments) / double(segments);
    return {float(std::cos(phi)), 0.0f, float(-std::sin(phi))};
}

void reserve(Mesh& mesh, size_t vertices, size_t triangles) {
    mesh.positions.reserve(vertices);
    mesh.normals.reserve(vertices);
    mesh.uvs.reserve(vertices);
    mesh.indices.reserve(3 * triangles);
}

}  // namespace

Mesh makePlane(float size, int divisions) {
    requirePositive("makePlane", "size", size);
    requireCount("makePlane", "divisions", divisions, 1, kMaxSubdivisions);
    Mesh mesh = makeGrid(size, size, divisions, divisions);
    mesh.name = "plane";
    return mesh;
}

Mesh makeBox(Vec3f extents) {
    requirePositive("makeBox", "extents.x", extents.x);
    requirePositive("makeBox", "extents.y", extents.y);
    requirePositive("makeBox", "extents.z", extents.z);
    const Vec3f h = extents * 0.5f;
    // Each face: outward normal n and in-face axes u, v with cross(u, v) = n; v points up on
    // the side faces. Corners are (n ± u ± v)·h, whose components are exactly ±h, so faces
    // meeting at an edge share bit-identical corners.
    struct Face {
        Vec3f n, u, v;
    };
    constexpr Face kFaces[6] = {
        {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
        {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
    };
    Mesh mesh;
    mesh.name = "box";
    reserve(mesh, 24, 12);
    for (const Face& f : kFaces) {
        const auto base = uint32_t(mesh.positions.size());
        constexpr float kSu[4] = {-1, 1, 1, -1}, kSv[4] = {-1, -1, 1, 1};
        for (int c = 0; c < 4; ++c) {
            const Vec3f corner = (f.n + f.u * kSu[c] + f.v * kSv[c]) * h;
            addVertex(mesh, corner, f.n, {0.5f * (kSu[c] + 1), 0.5f * (kSv[c] + 1)});
        }
        addQuad(mesh, base, base + 1, base + 2, base + 3);
    }
    return mesh;
}

Mesh makeSphere(float radius, int segments, int rings) {
    requirePositive("makeSphere", "radius", radius);
    requireCount("makeSphere", "segments", segments, 3, kMaxSubdivisions);
    requireCount("makeSphere", "rings", rings, 2, kMaxSubdivisions);
    const int s = segments;
    Mesh mesh;
    mesh.name = "sphere";
    reserve(mesh, size_t(rings - 1) * size_t(s + 1) + 2 * size_t(s),
            2 * size_t(s) * size_t(rings - 1));

    // Vertex order: s top-pole vertices (one per segment, so each fan triangle gets its own u),
    // rings − 1 latitude rows of s + 1 (the last a copy of the first), s bottom-pole vertices.
    // The pole positions are exactly (0, ±radius, 0).
    for (int j = 0; j < s; ++j)
        addVertex(mesh, {0, radius, 0}, {0, 1, 0}, {(float(j) + 0.5f) / float(s), 1});
    for (int i = 1; i < rings; ++i) {
        const double theta = std::numbers::pi * double(i) / double(rings);
        const auto y = float(std::cos(theta)), rho = float(std::sin(theta));
        const auto first = uint32_t(mesh.positions.size());
        for (int j = 0; j < s; ++j) {
            const Vec3f d = ringDirection(j, s);
            const Vec3f n = normalize(Vec3f{rho * d.x, y, rho * d.z});
            addVertex(mesh, n * radius, n, {float(j) / float(s), 1 - float(i) / float(rings)});
        }
        // The seam vertex copies the row's first position exactly.
        addVertex(mesh, mesh.positions[first], mesh.normals[first],
                  {1, 1 - float(i) / float(rings)});
    }
    const auto bottom = uint32_t(mesh.positions.size());
    for (int j = 0; j < s; ++j)
        addVertex(mesh, {0, -radius, 0}, {0, -1, 0}, {(float(j) + 0.5f) / float(s), 0});

    auto at = [s](int i, int j) { return uint32_t(s + (i - 1) * (s + 1) + j); };
    for (int j = 0; j < s; ++j) addTriangle(mesh, uint32_t(j), at(1, j), at(1, j + 1));
    for (int i = 1; i < rings - 1; ++i)
        for (int j = 0; j < s; ++j)
            addQuad(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
    for (int j = 0; j < s; ++j)
        addTriangle(mesh, at(rings - 1, j), bottom + uint32_t(j), at(rings - 1, j + 1));
    return mesh;
}

namespace {

// The s + 1 unit directions of a ring about y (the last equal to the first) and the rim
// positions at `radius`, each computed once so that every user copies identical floats.
std::pair<std::vector<Vec3f>, std::vector<Vec3f>> makeRim(int s, float radius) {
    std::vector<Vec3f> rim(size_t(s) + 1), rimPos(size_t(s) + 1);
    for (int j = 0; j <= s; ++j) {
        rim[size_t(j)] = ringDirection(j, s);
        rimPos[size_t(j)] = rim[size_t(j)] * radius;
    }
    return {std::move(rim), std::move(rimPos)};
}

// The arguments of makeCylinder and makeCone.
void requireRound(const char* function, float radius, float height, int segments) {
    requirePositive(function, "radius", radius);
    requirePositive(function, "height", height);
    requireCount(function, "segments", segments, 3, kMaxSubdivisions);
}

// A flat cap at height y facing ny = ±1 (y up or down): a centre and the s rim vertices (the
// rim's own positions, so it welds to the side), planar uvs seen from outside (u along +x).
void addCap(Mesh& mesh, const std::vector<Vec3f>& rim, const std::vector<Vec3f>& rimPos, float y,
            float ny) {
    const int s = int(rim.size()) - 1;
    const uint32_t centre = addVertex(mesh, {0, y, 0}, {0, ny, 0}, {0.5f, 0.5f});
    for (int j = 0; j < s; ++j) {
        const Vec3f d = rim[size_t(j)], p = rimPos[size_t(j)];
        addVertex(mesh, {p.x, y, p.z}, {0, ny, 0}, {0.5f + 0.5f * d.x, 0.5f - 0.5f * ny * d.z});
    }
    for (int j = 0; j < s; ++j) {
        const uint32_t a = centre + 1 + uint32_t(j), b = centre + 1 + uint32_t((j + 1) % s);
        if (ny > 0)
            addTriangle(mesh, centre, a, b);
        else
            addTriangle(mesh, centre, b, a);
    }
}

}  // namespace

Mesh makeCylinder(float radius, float height, int segments) {
    requireRound("makeCylinder", radius, height, segments);
    const int s = segments;
    const float yTop = 0.5f * height, yBottom = -0.5f * height;
    // The rim (directions and x, z positions) is computed once; side and caps copy it, so the
    // cap rims weld to the side rims and the seam column to the first.
    const auto [rim, rimPos] = makeRim(s, radius);

    Mesh mesh;
    mesh.name = "cylinder";
    reserve(mesh, 4 * size_t(s) + 4, 4 * size_t(s));
    // Side: a top and a bottom row of s + 1 vertices, radial normals.
    for (int j = 0; j <= s; ++j) {
        const Vec3f d = rim[size_t(j)];
        const float u = float(j) / float(s);
        const Vec3f p = rimPos[size_t(j)];
        addVertex(mesh, {p.x, yTop, p.z}, d, {u, 1});
        addVertex(mesh, {p.x, yBottom, p.z}, d, {u, 0});
    }
    for (int j = 0; j < s; ++j) {
        const auto top0 = uint32_t(2 * j), bottom0 = top0 + 1, top1 = top0 + 2, bottom1 = top0 + 3;
        addQuad(mesh, top0, bottom0, bottom1, top1);
    }
    addCap(mesh, rim, rimPos, yTop, 1.0f);
    addCap(mesh, rim, rimPos, yBottom, -1.0f);
    return mesh;
}

Mesh makeCone(float radius, float height, int segments) {
    requireRound("makeCone", radius, height, segments);
    const int s = segments;
    const float yApex = 0.5f * height, yBase = -0.5f * height;
    const auto [rim, rimPos] = makeRim(s, radius);
    // The side's normal at angle φ is (h·cos φ, r, −h·sin φ) / √(h² + r²).
    auto sideNormal = [&](Vec3f d) { return normalize(Vec3f{height * d.x, radius, height * d.z}); };

    Mesh mesh;
    mesh.name = "cone";
    reserve(mesh, 3 * size_t(s) + 2, 2 * size_t(s));
    // Side: s apex vertices (each with the normal of its triangle's middle angle, the usual
    // smooth-cone compromise), s + 1 base-rim vertices.
    for (int j = 0; j < s; ++j) {
        const double phi = 2.0 * std::numbers::pi * (double(j) + 0.5) / double(s);
        const Vec3f mid{float(std::cos(phi)), 0.0f, float(-std::sin(phi))};
        addVertex(mesh, {0, yApex, 0}, sideNormal(mid), {(float(j) + 0.5f) / float(s), 1});
    }
    const auto base = uint32_t(mesh.positions.size());
    for (int j = 0; j <= s; ++j) {
        const Vec3f d = rim[size_t(j)], p = rimPos[size_t(j)];
        addVertex(mesh, {p.x, yBase, p.z}, sideNormal(d), {float(j) / float(s), 0});
    }
    for (int j = 0; j < s; ++j)
        addTriangle(mesh, uint32_t(j), base + uint32_t(j), base + uint32_t(j) + 1);
    addCap(mesh, rim, rimPos, yBase, -1.0f);
    return mesh;
}

Mesh makeTorus(float major, float minor, int segments, int sides) {
    requirePositive("makeTorus", "major", major);
    requirePositive("makeTorus", "minor", minor);
    if (!(minor < major))
        fail("makeTorus: minor ({}) must be less than major ({}), or the tube self-intersects",
             minor, major);
    requireCount("makeTorus", "segments", segments, 3, kMaxSubdivisions);
    requireCount("makeTorus", "sides", sides, 3, kMaxSubdivisions);
    Mesh mesh;
    mesh.name = "torus";
    reserve(mesh, size_t(segments + 1) * size_t(sides + 1), 2 * size_t(segments) * size_t(sides));
    // Vertex (i, j): angle i around y, angle j around the tube (0 at the outer equator, then
    // up). The seam row i = segments and column j = sides are copies of row and column 0
    // (not recomputed: a fused multiply-add could round the recomputation differently).
    std::vector<Vec2f> tube(static_cast<size_t>(sides));  // (cos ψ, sin ψ)
    for (int j = 0; j < sides; ++j) {
        const double psi = 2.0 * std::numbers::pi * double(j) / double(sides);
        tube[size_t(j)] = {float(std::cos(psi)), float(std::sin(psi))};
    }
    const auto row = size_t(sides + 1);
    for (int i = 0; i <= segments; ++i) {
        const Vec3f d = ringDirection(i, segments);
        for (int j = 0; j <= sides; ++j) {
            const Vec2f uv{float(i) / float(segments), float(j) / float(sides)};
            if (i == segments || j == sides) {
                const size_t source = size_t(i % segments) * row + size_t(j % sides);
                addVertex(mesh, mesh.positions[source], mesh.normals[source], uv);
                continue;
            }
            const Vec2f t = tube[size_t(j)];
            const Vec3f n = normalize(Vec3f{t.x * d.x, t.y, t.x * d.z});
            addVertex(mesh, d * major + n * minor, n, uv);
        }
    }
    auto at = [sides](int i, int j) { return uint32_t(i * (sides + 1) + j); };
    for (int i = 0; i < segments; ++i)
        for (int j = 0; j < sides; ++j)
            addQuad(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
    return mesh;
}

size_t MeshSize::bytes() const {
    return memory::add(memory::mul(vertices, 2 * sizeof(Vec3f) + sizeof(Vec2f)),
                       memory::mul(triangles, 3 * sizeof(uint32_t)));
}

MeshSize planeSize(int divisions) {
    const size_t d = size_t(std::max(divisions, 1));
    return {(d + 1) * (d + 1), 2 * d * d};
}
MeshSize sphereSize(int segments, int rings) {
    const size_t s = size_t(std::max(segments, 3)), r = size_t(std::max(rings, 2));
    return {(r - 1) * (s + 1) + 2 * s, 2 * s * (r - 1)};
}
MeshSize cylinderSize(int segments) {
    const size_t s = size_t(std::max(segments, 3));
    return {4 * s + 4, 4 * s};
}
MeshSize coneSize(int segments) {
    const size_t s = size_t(std::max(segments, 3));
    return {3 * s + 2, 2 * s};
}
MeshSize torusSize(int segments, int sides) {
    const size_t s = size_t(std::max(segments, 3)), t = size_t(std::max(sides, 3));
    return {(s + 1) * (t + 1), 2 * s * t};
}

}  // namespace lucerna
