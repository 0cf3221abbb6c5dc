#include "math/polygon_triangulation.h"

#include <cmath>

namespace lucerna {

namespace {

struct Point2 {
    double x, y;
};

Point2 operator-(Point2 a, Point2 b) {
    return {a.x - b.x, a.y - b.y};
}

bool operator==(Point2 a, Point2 b) {
    return a.x == b.x && a.y == b.y;
}

double cross(Point2 a, Point2 b) {
    return a.x * b.y - a.y * b.x;
}

// > 0: o → a → b turns counter-clockwise.
double turn(Point2 o, Point2 a, Point2 b) {
    return cross(a - o, b - o);
}

// The direction `d` lies strictly inside the convex wedge that turns counter-clockwise from
// direction `from` to direction `to`.
bool insideWedge(Point2 from, Point2 to, Point2 d) {
    return cross(from, d) > 0 && cross(d, to) > 0;
}

// `q` in the closed triangle a, b, c (counter-clockwise).
bool inTriangle(Point2 a, Point2 b, Point2 c, Point2 q) {
    return turn(a, b, q) >= 0 && turn(b, c, q) >= 0 && turn(c, a, q) >= 0;
}

// The polygon as a doubly linked ring of projected points, clipped ear by ear.
class EarClipper {
public:
    explicit EarClipper(std::vector<Point2> points)
        : p_(std::move(points)), prev_(p_.size()), next_(p_.size()), count_(p_.size()) {
        for (size_t i = 0; i < p_.size(); ++i) {
            prev_[i] = uint32_t(i == 0 ? p_.size() - 1 : i - 1);
            next_[i] = uint32_t(i + 1 == p_.size() ? 0 : i + 1);
        }
    }

    PolygonTriangulation run() {
        PolygonTriangulation out;
        uint32_t ear = 0, stop = 0;
        while (count_ > 3) {
            if (isEar(ear)) {
                const uint32_t after = next_[next_[ear]];
                out.triangles.push_back({prev_[ear], ear, next_[ear]});
                remove(ear);
                ear = stop = after;
                continue;
            }
            ear = next_[ear];
            if (ear != stop) continue;
            // A full turn without an ear: drop a vertex that spans no area, or give up.
            const uint32_t dropped = findFlat(ear);
            if (dropped == kNone) {
                out.complete = false;
                break;
            }
            ear = stop = next_[dropped];
            remove(dropped);
        }
        // The last triangle, or a fan of what could not be clipped (its folded parts skipped).
        for (uint32_t b = next_[ear]; next_[b] != ear && count_ >= 3; b = next_[b])
            if (turn(p_[ear], p_[b], p_[next_[b]]) > 0) out.triangles.push_back({ear, b, next_[b]});
        return out;
    }

private:
    static constexpr uint32_t kNone = ~0u;

    bool isEar(uint32_t b) const {
        const uint32_t a = prev_[b], c = next_[b];
        const Point2 pa = p_[a], pb = p_[b], pc = p_[c];
        if (turn(pa, pb, pc) <= 0) return false;  // reflex or straight: not a tip
        for (uint32_t q = next_[c]; q != a; q = next_[q]) {
            const Point2 pq = p_[q];
            // A vertex on a corner of the ear (the other end of a bridge) blocks it only if
            // one of its edges leaves that corner into the ear.
            Point2 from{}, to{};
            if (pq == pa) {
                from = pb - pa, to = pc - pa;
            } else if (pq == pb) {
                from = pc - pb, to = pa - pb;
            } else if (pq == pc) {
                from = pa - pc, to = pb - pc;
            } else {
                if (inTriangle(pa, pb, pc, pq)) return false;
                continue;
            }
            if (insideWedge(from, to, p_[prev_[q]] - pq) ||
                insideWedge(from, to, p_[next_[q]] - pq))
                return false;
        }
        return true;
    }

    // A vertex whose removal changes no area: on a zero-length edge, a spike or a straight run.
    uint32_t findFlat(uint32_t start) const {
        uint32_t v = start;
        do {
            if (turn(p_[prev_[v]], p_[v], p_[next_[v]]) == 0) return v;
            v = next_[v];
        } while (v != start);
        return kNone;
    }

    void remove(uint32_t v) {
        next_[prev_[v]] = next_[v];
        prev_[next_[v]] = prev_[v];
        --count_;
    }

    std::vector<Point2> p_;
    std::vector<uint32_t> prev_, next_;
    size_t count_;
};

}  // namespace

std::array<double, 3> newellNormal(std::span<const Vec3f> points) {
    double centre[3] = {0, 0, 0};
    for (const Vec3f& v : points)
        for (int k = 0; k < 3; ++k) centre[k] += double(v[k]);
    for (double& c : centre) c /= double(points.size());
    std::array<double, 3> n{0, 0, 0};
    for (size_t i = 0; i < points.size(); ++i) {
        const Vec3f& a = points[i];
        const Vec3f& b = points[(i + 1) % points.size()];
        const double ax = a.x - centre[0], ay = a.y - centre[1], az = a.z - centre[2];
        const double bx = b.x - centre[0], by = b.y - centre[1], bz = b.z - centre[2];
        n[0] += (ay - by) * (az + bz);
        n[1] += (az - bz) * (ax + bx);
        n[2] += (ax - bx) * (ay + by);
    }
    return n;
}

PolygonTriangulation triangulatePolygon(std::span<const Vec3f> points) {
    PolygonTriangulation out;
    const size_t n = points.size();
    if (n < 3) {
        out.complete = false;
        return out;
    }
    if (n == 3) {
        out.triangles.push_back({0, 1, 2});
        return out;
    }

    // The plane's basis: u, v with u × v along the normal, so the winding maps to
    // counter-clockwise.
    std::array<double, 3> normal = newellNormal(points);
    const double length =
        std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(length > 0) || !std::isfinite(length)) {
        out.complete = false;
        return out;
    }
    for (double& c : normal) c /= length;
    int axis = 0;  // the axis least aligned with the normal
    for (int k = 1; k < 3; ++k)
        if (std::abs(normal[k]) < std::abs(normal[axis])) axis = k;
    double e[3] = {0, 0, 0};
    e[axis] = 1;
    double u[3] = {normal[1] * e[2] - normal[2] * e[1], normal[2] * e[0] - normal[0] * e[2],
                   normal[0] * e[1] - normal[1] * e[0]};
    const double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& c : u) c /= ul;
    const double v[3] = {normal[1] * u[2] - normal[2] * u[1], normal[2] * u[0] - normal[0] * u[2],
                         normal[0] * u[1] - normal[1] * u[0]};
    double centre[3] = {0, 0, 0};
    for (const Vec3f& p : points)
        for (int k = 0; k < 3; ++k) centre[k] += double(p[k]) / double(n);
    std::vector<Point2> projected(n);
    for (size_t i = 0; i < n; ++i) {
        const double x = points[i].x - centre[0], y = points[i].y - centre[1],
                     z = points[i].z - centre[2];
        projected[i] = {x * u[0] + y * u[1] + z * u[2], x * v[0] + y * v[1] + z * v[2]};
    }

    // A convex quad: the shorter diagonal (tinyobjloader's choice, in its float arithmetic).
    if (n == 4) {
        bool convex = true;
        for (size_t i = 0; i < 4; ++i)
            convex &= turn(projected[(i + 3) % 4], projected[i], projected[(i + 1) % 4]) > 0;
        if (convex) {
            const Vec3f d02 = points[2] - points[0], d13 = points[3] - points[1];
            const float sqr02 = d02.x * d02.x + d02.y * d02.y + d02.z * d02.z;
            const float sqr13 = d13.x * d13.x + d13.y * d13.y + d13.z * d13.z;
            if (sqr02 < sqr13)
                out.triangles = {{0, 1, 2}, {0, 2, 3}};
            else
                out.triangles = {{0, 1, 3}, {1, 2, 3}};
            return out;
        }
    }
    return EarClipper(std::move(projected)).run();
}

}  // namespace lucerna
