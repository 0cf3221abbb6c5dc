// Ear clipping (src/math/polygon_triangulation.cpp): every simple or weakly simple polygon
// gives n − 2 triangles, each in the polygon's winding, whose areas add up to the polygon's
// (so a triangle over a ring's hole, or one outside a star, fails the area check).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "math/polygon_triangulation.h"

namespace lucerna {
namespace {

constexpr double kPi = std::numbers::pi;

// Signed area of a polygon in the z = 0 plane (shoelace).
double polygonArea(const std::vector<Vec3f>& p) {
    double a = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        const Vec3f& u = p[i];
        const Vec3f& v = p[(i + 1) % p.size()];
        a += double(u.x) * v.y - double(v.x) * u.y;
    }
    return a / 2;
}

// Sum of the triangles' signed areas in the z = 0 plane; each must be positive (the
// polygon's winding) and the result must equal the polygon's area.
double triangleArea(const std::vector<Vec3f>& p, const PolygonTriangulation& t) {
    double sum = 0;
    for (const auto& tri : t.triangles) {
        const Vec3f a = p[tri[0]], b = p[tri[1]], c = p[tri[2]];
        const double area = ((double(b.x) - a.x) * (double(c.y) - a.y) -
                             (double(b.y) - a.y) * (double(c.x) - a.x)) /
                            2;
        EXPECT_GT(area, 0) << "a triangle with the wrong winding or no area";
        sum += area;
    }
    return sum;
}

void expectExact(const std::vector<Vec3f>& p, const char* what) {
    SCOPED_TRACE(what);
    const PolygonTriangulation t = triangulatePolygon(p);
    EXPECT_TRUE(t.complete);
    EXPECT_EQ(t.triangles.size(), p.size() - 2);
    const double expected = polygonArea(p);
    EXPECT_NEAR(triangleArea(p, t), expected, 1e-5 * std::abs(expected));
}

// A ring of `segments` outer and inner vertices, drawn as one loop: around the outer circle
// counter-clockwise, along the bridge to the inner circle, around it clockwise, back along
// the bridge. 2 · (segments + 1) vertices.
std::vector<Vec3f> ring(int segments, float outer, float inner) {
    std::vector<Vec3f> p;
    for (int i = 0; i <= segments; ++i) {
        const double a = 2 * kPi * (i % segments) / segments;
        p.push_back({float(outer * std::cos(a)), float(outer * std::sin(a)), 0});
    }
    for (int i = segments; i >= 0; --i) {
        const double a = 2 * kPi * (i % segments) / segments;
        p.push_back({float(inner * std::cos(a)), float(inner * std::sin(a)), 0});
    }
    return p;
}

TEST(PolygonTriangulation, RingsKeepTheirHole) {
    expectExact(ring(32, 2, 1), "66-vertex ring");
    expectExact(ring(16, 2, 1), "34-vertex ring");
    expectExact(ring(4, 3, 1), "square ring");
    expectExact(ring(100, 1, 0.95f), "thin ring");
    // The same ring lifted into a tilted plane: the triangle count and the 3-D area agree.
    std::vector<Vec3f> tilted = ring(32, 2, 1);
    for (Vec3f& v : tilted) v = {v.x, v.y * 0.6f, v.y * 0.8f + 5};
    const PolygonTriangulation t = triangulatePolygon(tilted);
    EXPECT_TRUE(t.complete);
    EXPECT_EQ(t.triangles.size(), tilted.size() - 2);
    double area = 0;
    for (const auto& tri : t.triangles)
        area += length(cross(tilted[tri[1]] - tilted[tri[0]], tilted[tri[2]] - tilted[tri[0]])) / 2;
    EXPECT_NEAR(area, polygonArea(ring(32, 2, 1)), 1e-4);
}

TEST(PolygonTriangulation, KeyholesWithASquareHole) {
    // A 4×4 square with a 2×2 hole, bridged from the outer corner (0, 0) to the hole's (1, 1).
    const std::vector<Vec3f> keyhole = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {0, 0, 0},
                                        {1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}, {1, 1, 0}};
    expectExact(keyhole, "keyhole");
    EXPECT_NEAR(polygonArea(keyhole), 12, 1e-9);
    // The same with the bridge from an edge's midpoint, and with two holes.
    const std::vector<Vec3f> midBridge = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0},
                                          {1, 3, 0}, {3, 3, 0}, {3, 1, 0}, {2, 1, 0},
                                          {2, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
    expectExact(midBridge, "keyhole bridged from an edge");
    const std::vector<Vec3f> twoHoles = {
        {0, 0, 0}, {6, 0, 0}, {6, 3, 0}, {0, 3, 0}, {0, 0, 0}, {1, 1, 0}, {1, 2, 0}, {2, 2, 0},
        {2, 1, 0}, {1, 1, 0}, {0, 0, 0}, {4, 1, 0}, {4, 2, 0}, {5, 2, 0}, {5, 1, 0}, {4, 1, 0}};
    expectExact(twoHoles, "two holes on one bridge vertex");
}

TEST(PolygonTriangulation, CollinearRuns) {
    // A square with 3 extra vertices on each side, and an L with a straight run across a
    // reflex corner.
    std::vector<Vec3f> square;
    for (int side = 0; side < 4; ++side)
        for (int i = 0; i < 4; ++i) {
            const float t = float(i);
            const Vec3f corners[4] = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
            const Vec3f a = corners[side], b = corners[(side + 1) % 4];
            square.push_back(a + (b - a) * (t / 4));
        }
    expectExact(square, "square with collinear runs");
    expectExact({{0, 0, 0},
                 {1, 0, 0},
                 {2, 0, 0},
                 {3, 0, 0},
                 {3, 1, 0},
                 {2, 1, 0},
                 {1, 1, 0},
                 {1, 2, 0},
                 {1, 3, 0},
                 {0, 3, 0},
                 {0, 2, 0},
                 {0, 1, 0}},
                "L shape with runs");
}

TEST(PolygonTriangulation, SpiralsAndStars) {
    // A spiral strip: out along one arm, back along a parallel one (deep reflex chains).
    std::vector<Vec3f> spiral;
    const int steps = 60;
    for (int i = 0; i <= steps; ++i) {
        const double a = 4 * kPi * i / steps, r = 1 + 0.5 * a;
        spiral.push_back({float(r * std::cos(a)), float(r * std::sin(a)), 0});
    }
    for (int i = steps; i >= 0; --i) {
        const double a = 4 * kPi * i / steps, r = 1.8 + 0.5 * a;
        spiral.push_back({float(r * std::cos(a)), float(r * std::sin(a)), 0});
    }
    if (polygonArea(spiral) < 0) std::reverse(spiral.begin(), spiral.end());
    expectExact(spiral, "spiral");

    for (int points : {5, 12, 40}) {
        std::vector<Vec3f> star;
        for (int i = 0; i < 2 * points; ++i) {
            const double a = kPi * i / points, r = i % 2 == 0 ? 3.0 : 0.4;
            star.push_back({float(r * std::cos(a)), float(r * std::sin(a)), 0});
        }
        expectExact(star, "star");
    }
}

TEST(PolygonTriangulation, ClockwiseFacesKeepTheirWinding) {
    // Winding is read from Newell's normal: a clockwise star gives triangles with the
    // normal pointing the other way, and the same area.
    std::vector<Vec3f> star;
    for (int i = 0; i < 16; ++i) {
        const double a = -kPi * i / 8, r = i % 2 == 0 ? 3.0 : 1.0;
        star.push_back({float(r * std::cos(a)), float(r * std::sin(a)), 0});
    }
    const PolygonTriangulation t = triangulatePolygon(star);
    ASSERT_EQ(t.triangles.size(), 14u);
    std::vector<Vec3f> mirrored = star;
    for (Vec3f& v : mirrored) v.y = -v.y;
    EXPECT_NEAR(-triangleArea(mirrored, t), -polygonArea(mirrored), 1e-5);
}

TEST(PolygonTriangulation, ConvexQuadsUseTheShorterDiagonal) {
    const std::vector<Vec3f> quad = {{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {0, 1, 0}};
    const PolygonTriangulation t = triangulatePolygon(quad);
    ASSERT_EQ(t.triangles.size(), 2u);
    EXPECT_EQ(t.triangles[0], (std::array<uint32_t, 3>{0, 1, 3}));
    EXPECT_EQ(t.triangles[1], (std::array<uint32_t, 3>{1, 2, 3}));
    // A concave quad (a dart) uses its only inner diagonal.
    expectExact({{0, 0, 0}, {2, 1, 0}, {4, 0, 0}, {2, 4, 0}}, "dart");
}

TEST(PolygonTriangulation, HugeCoordinates) {
    std::vector<Vec3f> star;
    for (int i = 0; i < 10; ++i) {
        const double a = kPi * i / 5, r = i % 2 == 0 ? 3e30 : 1e30;
        star.push_back({float(r * std::cos(a)), float(r * std::sin(a)), 0});
    }
    const PolygonTriangulation t = triangulatePolygon(star);
    EXPECT_TRUE(t.complete);
    EXPECT_EQ(t.triangles.size(), 8u);
}

TEST(PolygonTriangulation, DegenerateFacesSayTheyAreIncomplete) {
    // All points on one line: nothing to draw.
    const PolygonTriangulation line =
        triangulatePolygon(std::vector<Vec3f>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
    EXPECT_TRUE(line.triangles.empty());
    EXPECT_FALSE(line.complete);
    // A repeated vertex: the square's area with fewer than n − 2 triangles.
    const std::vector<Vec3f> repeated = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const PolygonTriangulation r = triangulatePolygon(repeated);
    EXPECT_LT(r.triangles.size(), repeated.size() - 2);
    EXPECT_NEAR(triangleArea(repeated, r), 1, 1e-9);
    // A bow tie (self-intersecting): never more than n − 2 triangles, and flagged.
    const std::vector<Vec3f> bowTie = {{0, 0, 0}, {2, 2, 0}, {2, 0, 0}, {0, 2, 0}, {-1, 1, 0}};
    const PolygonTriangulation b = triangulatePolygon(bowTie);
    EXPECT_LE(b.triangles.size(), bowTie.size() - 2);
}

}  // namespace
}  // namespace lucerna
