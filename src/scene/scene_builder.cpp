#include "scene/scene_builder.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"

namespace lucerna {

uint32_t addVertex(Mesh& mesh, Vec3f position, Vec3f normal, Vec2f uv) {
    mesh.positions.push_back(position);
    mesh.normals.push_back(normal);
    mesh.uvs.push_back(uv);
    return uint32_t(mesh.positions.size() - 1);
}

void addTriangle(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c) {
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

void addQuad(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
}

void requireCount(std::string_view what, std::string_view parameter, int value, int lo, int hi) {
    if (value < lo || value > hi)
        fail("{}: {} must be in [{}, {}], got {}", what, parameter, lo, hi, value);
}

void requirePositive(std::string_view what, std::string_view parameter, float value) {
    if (!(value > 0) || !std::isfinite(value))
        fail("{}: {} must be finite and > 0, got {}", what, parameter, value);
}

Mesh makeGrid(float width, float depth, int nx, int nz) {
    requirePositive("makeGrid", "width", width);
    requirePositive("makeGrid", "depth", depth);
    requireCount("makeGrid", "nx", nx, 1, kMaxSubdivisions);
    requireCount("makeGrid", "nz", nz, 1, kMaxSubdivisions);
    Mesh mesh;
    mesh.name = "grid";
    const size_t vertices = size_t(nx + 1) * size_t(nz + 1);
    mesh.positions.reserve(vertices);
    mesh.normals.reserve(vertices);
    mesh.uvs.reserve(vertices);
    mesh.indices.reserve(size_t(nx) * size_t(nz) * 6);
    // Row r runs from z = +depth/2 (r = 0) to −depth/2; (u − 0.5)·size is exact at both ends,
    // so the rim lies exactly on ±size/2.
    for (int r = 0; r <= nz; ++r) {
        const float v = float(r) / float(nz);
        for (int c = 0; c <= nx; ++c) {
            const float u = float(c) / float(nx);
            addVertex(mesh, {(u - 0.5f) * width, 0.0f, (0.5f - v) * depth}, {0, 1, 0}, {u, v});
        }
    }
    auto at = [nx](int r, int c) { return uint32_t(r * (nx + 1) + c); };
    for (int r = 0; r < nz; ++r)
        for (int c = 0; c < nx; ++c)
            addQuad(mesh, at(r, c), at(r, c + 1), at(r + 1, c + 1), at(r + 1, c));
    return mesh;
}

void appendMesh(Mesh& dst, const Mesh& src, const Mat4f& worldFromObject) {
    // The determinant of the linear part decides the winding: negative mirrors the mesh.
    const auto& m = worldFromObject.m;
    const float det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                      m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                      m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (!(det > 0))
        fail(
            "appendMesh: transform of mesh '{}' has determinant {}, expected > 0 (a mirror "
            "would turn its faces inside out)",
            src.name, det);
    const bool first = dst.positions.empty();
    auto sameLayout = [&](size_t dstCount, size_t srcCount, const char* what) {
        if (!first && (dstCount != 0) != (srcCount != 0))
            fail("appendMesh: mesh '{}' {} {} but '{}' {}", src.name, srcCount ? "has" : "lacks",
                 what, dst.name, dstCount ? "has them" : "does not");
    };
    sameLayout(dst.normals.size(), src.normals.size(), "normals");
    sameLayout(dst.uvs.size(), src.uvs.size(), "texture coordinates");
    sameLayout(dst.tangents.size(), src.tangents.size(), "tangents");
    if (dst.positions.size() + src.positions.size() > std::numeric_limits<uint32_t>::max())
        fail("appendMesh: merging '{}' into '{}' exceeds 2^32 vertices", src.name, dst.name);

    const auto offset = uint32_t(dst.positions.size());
    for (const Vec3f& p : src.positions) dst.positions.push_back(worldFromObject.point(p));
    const Mat4f normalFromObject = normalMatrix(worldFromObject);
    for (const Vec3f& n : src.normals) dst.normals.push_back(normalize(normalFromObject.vector(n)));
    dst.uvs.insert(dst.uvs.end(), src.uvs.begin(), src.uvs.end());
    for (const Vec4f& t : src.tangents)
        dst.tangents.push_back({normalize(worldFromObject.vector(t.xyz())), t.w});
    for (uint32_t i : src.indices) dst.indices.push_back(i + offset);
}

Mesh makeArcade(int bays, float span, float radius, float thickness, int segments) {
    requireCount("makeArcade", "bays", bays, 1, kMaxSubdivisions);
    requirePositive("makeArcade", "span", span);
    requirePositive("makeArcade", "radius", radius);
    requirePositive("makeArcade", "thickness", thickness);
    requireCount("makeArcade", "segments", segments, 4, kMaxSubdivisions);
    if (segments % 4 != 0) fail("makeArcade: segments must be a multiple of 4, got {}", segments);
    const float half = 0.5f * span;  // R: half a bay, also the wall height above the springing
    if (!(radius < half))
        fail("makeArcade: radius must be less than span / 2 ({}), got {}", half, radius);

    // One bay's profile in the xy-plane, by angle step k = 0..n from the right springing point
    // (angle 0) over the crown (n/2) to the left one (n): `inner` on the arch circle, `outer`
    // where the same ray leaves the bay's square. The left half mirrors the right half exactly,
    // so neighbouring bays meet in bit-identical vertices.
    const int n = segments;
    std::vector<Vec2f> inner(size_t(n) + 1), outer(size_t(n) + 1);
    for (int k = 0; k <= n / 2; ++k) {
        const double a = std::numbers::pi * double(k) / double(n);
        Vec2f in{float(radius * std::cos(a)), float(radius * std::sin(a))};
        Vec2f out;
        if (k == 0) {
            in = {radius, 0.0f};
            out = {half, 0.0f};
        } else if (4 * k < n) {
            out = {half, float(half * std::tan(a))};
        } else if (4 * k == n) {
            out = {half, half};
        } else if (2 * k < n) {
            out = {float(half / std::tan(a)), half};
        } else {
            in = {0.0f, radius};
            out = {0.0f, half};
        }
        inner[size_t(k)] = in;
        outer[size_t(k)] = out;
        inner[size_t(n - k)] = {-in.x, in.y};
        outer[size_t(n - k)] = {-out.x, out.y};
    }

    Mesh mesh;
    mesh.name = "arcade";
    const float zF = 0.5f * thickness, zB = -0.5f * thickness;
    // Bay boundaries are computed once and shared by both neighbours.
    std::vector<float> boundary(size_t(bays) + 1);
    for (int b = 0; b <= bays; ++b) boundary[size_t(b)] = (float(b) - 0.5f * float(bays)) * span;

    for (int b = 0; b < bays; ++b) {
        const float left = boundary[size_t(b)], right = boundary[size_t(b) + 1];
        const float centre = 0.5f * (left + right);
        // Points on the bay's sides take the shared boundary, so neighbours weld exactly.
        auto outerX = [&](int k) {
            return 4 * k <= n ? right : (4 * k >= 3 * n ? left : centre + outer[size_t(k)].x);
        };
        auto in3 = [&](int k, float z) {
            return Vec3f{centre + inner[size_t(k)].x, inner[size_t(k)].y, z};
        };
        auto out3 = [&](int k, float z) { return Vec3f{outerX(k), outer[size_t(k)].y, z}; };
        // uv over one bay: u across it, v from the springing line to the wall top.
        auto uvOf = [&](Vec3f p) { return Vec2f{(p.x - left) / span, p.y / half}; };

        // Front (+z) and back (−z) faces: quads between the arch and the bay's square.
        for (int side = 0; side < 2; ++side) {
            const float z = side == 0 ? zF : zB;
            const Vec3f normal{0, 0, side == 0 ? 1.0f : -1.0f};
            const auto base = uint32_t(mesh.positions.size());
            for (int k = 0; k <= n; ++k) {
                addVertex(mesh, in3(k, z), normal, uvOf(in3(k, z)));
                addVertex(mesh, out3(k, z), normal, uvOf(out3(k, z)));
            }
            for (int k = 0; k < n; ++k) {
                const uint32_t i0 = base + 2 * k, o0 = i0 + 1, i1 = i0 + 2, o1 = i0 + 3;
                if (side == 0)
                    addQuad(mesh, i0, o0, o1, i1);
                else
                    addQuad(mesh, i0, i1, o1, o0);
            }
        }
        // Intrados: the arch's underside, normals toward the arch's centre.
        {
            const auto base = uint32_t(mesh.positions.size());
            for (int k = 0; k <= n; ++k) {
                const Vec3f normal = normalize(Vec3f{-inner[size_t(k)].x, -inner[size_t(k)].y, 0});
                const float u = float(k) / float(n);
                addVertex(mesh, in3(k, zF), normal, {u, 1});
                addVertex(mesh, in3(k, zB), normal, {u, 0});
            }
            for (int k = 0; k < n; ++k) {
                const uint32_t f0 = base + 2 * k, b0 = f0 + 1, f1 = f0 + 2, b1 = f0 + 3;
                addQuad(mesh, b0, f0, f1, b1);
            }
        }
        // Top (+y), from the right upper corner (k = n/4) to the left one (k = 3n/4).
        {
            const auto base = uint32_t(mesh.positions.size());
            for (int k = n / 4; k <= 3 * n / 4; ++k) {
                const Vec3f f = out3(k, zF), bk = out3(k, zB);
                addVertex(mesh, f, {0, 1, 0}, {uvOf(f).x, 1});
                addVertex(mesh, bk, {0, 1, 0}, {uvOf(bk).x, 0});
            }
            for (int k = 0; k < n / 2; ++k) {
                const uint32_t f0 = base + 2 * k, b0 = f0 + 1, f1 = f0 + 2, b1 = f0 + 3;
                addQuad(mesh, f0, b0, b1, f1);
            }
        }
        // Feet (−y): the strips from the springing points to the bay's sides.
        for (int k : {0, n}) {
            const Vec3f normal{0, -1, 0};
            const uint32_t iF = addVertex(mesh, in3(k, zF), normal, {0, 1});
            const uint32_t iB = addVertex(mesh, in3(k, zB), normal, {0, 0});
            const uint32_t oF = addVertex(mesh, out3(k, zF), normal, {1, 1});
            const uint32_t oB = addVertex(mesh, out3(k, zB), normal, {1, 0});
            if (k == 0)
                addQuad(mesh, iB, oB, oF, iF);
            else
                addQuad(mesh, oB, iB, iF, oF);
        }
        // End faces (±x) close the row: the left side of the first bay, the right of the last.
        auto endFace = [&](int kFrom, int kTo, float nx) {
            const auto base = uint32_t(mesh.positions.size());
            for (int k = kFrom; k <= kTo; ++k) {
                const Vec3f f = out3(k, zF), bk = out3(k, zB);
                addVertex(mesh, f, {nx, 0, 0}, {1, f.y / half});
                addVertex(mesh, bk, {nx, 0, 0}, {0, bk.y / half});
            }
            for (int k = 0; k < kTo - kFrom; ++k) {
                const uint32_t f0 = base + 2 * k, b0 = f0 + 1, f1 = f0 + 2, b1 = f0 + 3;
                addQuad(mesh, b0, b1, f1, f0);
            }
        };
        if (b == 0) endFace(3 * n / 4, n, -1.0f);
        if (b == bays - 1) endFace(0, n / 4, 1.0f);
    }
    return mesh;
}

Material makePhongMaterial(std::string name, Color3f diffuse, Color3f specular, float shininess,
                           Color3f emission, bool doubleSided) {
    Material m;
    m.name = std::move(name);
    m.ambient = diffuse;
    m.diffuse = diffuse;
    m.specular = specular;
    m.shininess = shininess;
    m.emission = emission;
    m.doubleSided = doubleSided;
    return m;
}

}  // namespace lucerna
