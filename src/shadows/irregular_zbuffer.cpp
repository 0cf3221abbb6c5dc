// The irregular z-buffer: light views, cell lists and the conservative occluder raster with an
// exact per-sample test (the technique is documented in irregular_zbuffer.h).
#include "shadows/irregular_zbuffer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "raytrace/shadow_rays.h"

namespace lucerna::shadows {

namespace {

// Double-precision vectors: the projections and the exact test run in double, so their
// rounding is far below the float rounding of the inputs.
struct D3 {
    double x = 0, y = 0, z = 0;
};
inline D3 d3(Vec3f a) {
    return {a.x, a.y, a.z};
}
inline D3 operator-(const D3& a, const D3& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline double dot(const D3& a, const D3& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline D3 cross(const D3& a, const D3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline D3 unit(const D3& a) {
    const double l = std::sqrt(dot(a, a));
    return {a.x / l, a.y / l, a.z / l};
}

// One shadow segment per covered pixel: origin + t·direction, 0 < t < tfar (shadowRay's).
struct Segment {
    Vec3f origin, direction;
    float tfar;
    uint32_t pixel;
};

// Does the segment cross triangle (x0, x0 + e1, x0 + e2)? Möller–Trumbore, "Fast, Minimum
// Storage Ray/Triangle Intersection", JGT 1997, in double. Edges and vertices count as inside.
inline bool crosses(const D3& o, const D3& dir, double tfar, const D3& x0, const D3& e1,
                    const D3& e2) {
    const D3 p = cross(dir, e2);
    const double det = dot(e1, p);
    if (det == 0.0) return false;  // the segment is parallel to the triangle's plane
    const double inv = 1.0 / det;
    const D3 t = o - x0;
    const double u = dot(t, p) * inv;
    if (u < 0.0 || u > 1.0) return false;
    const D3 q = cross(t, e1);
    const double v = dot(dir, q) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    const double hit = dot(e2, q) * inv;
    return hit > 0.0 && hit < tfar;
}

// A light view and its grid. A point x maps to (a, b) = (u·r, v·r) / (w·r), r = x − eye, in a
// perspective view, and to (u·x, v·x) in an orthographic one; cell (i, j) = floor((a − a0)·sa),
// floor((b − b0)·sb).
struct View {
    D3 eye, u, v, w;
    bool perspective = false;
    double zNear = 0.0;  // perspective: triangles are clipped to w·r ≥ zNear
    double a0 = 0, b0 = 0, sa = 1, sb = 1;
    int na = 0, nb = 0;
    double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
    std::vector<uint32_t> members;  // segment indices of this view
    std::vector<uint32_t> offsets;  // na·nb + 1: the cell lists' starts (counting sort)
    std::vector<uint32_t> list;     // segment indices, cell by cell
    // Per cell, the depth bound an occluder must pass: orthographic, the lowest sample height
    // w·o (an occluder lies higher); perspective, the farthest sample depth w·r (it lies nearer).
    std::vector<double> bound;

    // Projects r (perspective: x − eye) or x; false when not in front of the eye.
    bool project(const D3& x, double& a, double& b, double& depth) const {
        if (!perspective) {
            a = dot(x, u), b = dot(x, v), depth = dot(x, w);
            return true;
        }
        const D3 r = x - eye;
        depth = dot(r, w);
        if (!(depth > 0.0)) return false;
        a = dot(r, u) / depth, b = dot(r, v) / depth;
        return true;
    }
};

View perspectiveView(const D3& eye, const D3& w, const D3& up, double zNear) {
    View v;
    v.perspective = true;
    v.eye = eye;
    v.w = unit(w);
    v.u = unit(cross(v.w, up));
    v.v = cross(v.w, v.u);
    v.zNear = zNear;
    return v;
}

D3 anyUp(const D3& dir) {
    return std::abs(dir.y) < 0.99 ? D3{0, 1, 0} : D3{1, 0, 0};
}

// Grid size for `count` samples over an a × b extent: `cells` per longer side, or (cells = 0)
// about one sample per cell.
void sizeGrid(View& v, size_t count, int cells) {
    const double ea = std::max(v.amax - v.amin, 1e-12), eb = std::max(v.bmax - v.bmin, 1e-12);
    const double aspect = ea / eb;
    double na, nb;
    if (cells > 0) {
        na = aspect >= 1 ? cells : cells * aspect;
        nb = aspect >= 1 ? cells / aspect : cells;
    } else {
        na = std::sqrt(double(count) * aspect);
        nb = double(count) / std::max(na, 1.0);
    }
    constexpr double kMaxSide = 16384;
    v.na = int(std::clamp(std::ceil(na), 1.0, kMaxSide));
    v.nb = int(std::clamp(std::ceil(nb), 1.0, kMaxSide));
    // The grid spans [amin, amax] with a hair of room so the maximum falls in the last cell.
    v.a0 = v.amin;
    v.b0 = v.bmin;
    v.sa = double(v.na) / (ea * (1.0 + 1e-9));
    v.sb = double(v.nb) / (eb * (1.0 + 1e-9));
}

inline int cellOf(double g, int n) {
    return int(std::clamp(std::floor(g), 0.0, double(n - 1)));
}

// 1. One shadow segment per covered pixel, exactly as the ray-traced shadow builds it.
std::vector<Segment> shadowSegments(const CameraSamples& cs, const shading::PreparedLight& light,
                                    float triangleScale) {
    std::vector<Segment> segments;
    segments.reserve(cs.pixelCount() / 2);
    for (size_t i = 0; i < cs.pixelCount(); ++i) {
        if (!cs.covered[i]) continue;
        const shading::Vec3T<float> p = shading::broadcast<float>(cs.position[i]);
        const shading::Vec3T<float> n = shading::broadcast<float>(cs.normal[i]);
        if (!raytrace::isSurface(p, n)) continue;
        const raytrace::Ray ray = raytrace::shadowRay(p, n, light, triangleScale);
        if (!(ray.tfar > ray.tnear)) continue;
        segments.push_back({{ray.origin.x, ray.origin.y, ray.origin.z},
                            {ray.direction.x, ray.direction.y, ray.direction.z},
                            ray.tfar,
                            uint32_t(i)});
    }
    return segments;
}

// 2. The light's views, each with its segments: one orthographic view along a directional
// light; a spot light's perspective view when every sample lies within 75° of its axis; else
// the six faces of a cube around the light.
std::vector<View> lightViews(const Light& l, const shading::PreparedLight& light,
                             const std::vector<Segment>& segments, float triangleScale) {
    std::vector<View> views;
    if (light.kind == shading::PreparedLight::Kind::Directional) {
        View v;
        v.w = unit(d3(light.position));  // towards the light: the segments' direction
        v.u = unit(cross(v.w, anyUp(v.w)));
        v.v = cross(v.w, v.u);
        views.push_back(v);
        for (uint32_t s = 0; s < segments.size(); ++s) views[0].members.push_back(s);
    } else {
        const D3 eye = d3(light.position);
        // Segments end δ(eye) short of the light at the same angle to the view axis as the
        // sample (≥ 75° off it: cos ≥ 0.2588; cube faces: ≥ 1/√3), so every crossing lies at
        // depth ≥ 0.25·δ(eye): triangles are clipped there.
        const double zNear = 0.25 * double(raytrace::offsetDistance(light.position, triangleScale));
        bool single = false;
        if (const auto* spot = std::get_if<SpotLight>(&l.shape)) {
            const D3 axis = unit(d3(spot->direction));
            const double minCos = std::cos(75.0 * M_PI / 180.0);
            single = true;
            for (const Segment& s : segments) {
                const D3 r = d3(s.origin) - eye;
                if (dot(r, axis) < minCos * std::sqrt(dot(r, r))) {
                    single = false;
                    break;
                }
            }
            if (single) {
                views.push_back(perspectiveView(eye, axis, anyUp(axis), zNear));
                for (uint32_t s = 0; s < segments.size(); ++s) views[0].members.push_back(s);
            }
        }
        if (!single) {
            const D3 axes[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
            const D3 ups[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}, {0, 1, 0}, {0, 1, 0}};
            for (int f = 0; f < 6; ++f)
                views.push_back(perspectiveView(eye, axes[f], ups[f], zNear));
            for (uint32_t s = 0; s < segments.size(); ++s) {
                const D3 r = d3(segments[s].origin) - eye;
                const double ax = std::abs(r.x), ay = std::abs(r.y), az = std::abs(r.z);
                const int face = ax >= ay && ax >= az ? (r.x >= 0 ? 0 : 1)
                                 : ay >= az           ? (r.y >= 0 ? 2 : 3)
                                                      : (r.z >= 0 ? 4 : 5);
                views[size_t(face)].members.push_back(s);
            }
        }
    }
    return views;
}

// 3. Each view's grid over its samples' projections, and the cell lists by counting sort.
// Adds the non-empty cells to `nonEmptyCells`; returns the bytes the segments and grids hold.
size_t buildGrids(std::vector<View>& views, const std::vector<Segment>& segments, int gridCells,
                  int64_t& nonEmptyCells) {
    std::vector<double> sa(segments.size()), sb(segments.size()), sdepth(segments.size());
    size_t bytes = segments.size() * (sizeof(Segment) + 1 + 3 * sizeof(double));
    for (View& v : views) {
        if (v.members.empty()) continue;
        for (uint32_t s : v.members) {
            double a = 0, b = 0, depth = 0;
            v.project(d3(segments[s].origin), a, b, depth);  // in front: assigned to this view
            sa[s] = a, sb[s] = b, sdepth[s] = depth;
            v.amin = std::min(v.amin, a), v.amax = std::max(v.amax, a);
            v.bmin = std::min(v.bmin, b), v.bmax = std::max(v.bmax, b);
        }
        sizeGrid(v, v.members.size(), gridCells);
        const size_t cells = size_t(v.na) * size_t(v.nb);
        v.offsets.assign(cells + 1, 0);
        v.bound.assign(cells, v.perspective ? -INFINITY : INFINITY);
        std::vector<uint32_t> cellOfMember(v.members.size());
        for (size_t k = 0; k < v.members.size(); ++k) {
            const uint32_t s = v.members[k];
            const int i = cellOf((sa[s] - v.a0) * v.sa, v.na);
            const int j = cellOf((sb[s] - v.b0) * v.sb, v.nb);
            const uint32_t c = uint32_t(j) * uint32_t(v.na) + uint32_t(i);
            cellOfMember[k] = c;
            ++v.offsets[c + 1];
            double& bound = v.bound[c];
            bound = v.perspective ? std::max(bound, sdepth[s]) : std::min(bound, sdepth[s]);
        }
        for (size_t c = 0; c < cells; ++c) {
            nonEmptyCells += v.offsets[c + 1] != 0;
            v.offsets[c + 1] += v.offsets[c];
        }
        v.list.resize(v.members.size());
        std::vector<uint32_t> fill(v.offsets.begin(), v.offsets.end() - 1);
        for (size_t k = 0; k < v.members.size(); ++k)
            v.list[fill[cellOfMember[k]]++] = v.members[k];
        bytes += cells * (2 * sizeof(uint32_t) + sizeof(double)) + 2 * v.list.size() * 4;
        v.members = {};
    }
    return bytes;
}

// 4, for one triangle (x0, x0 + e1, x0 + e2) and one view: its conservative raster into the
// view's cells, and the exact test of the segments in the cells it may occlude.
void occludeInView(const View& v, const D3& x0, const D3& x1, const D3& x2, const D3& e1,
                   const D3& e2, const std::vector<Segment>& segments, double depthTolerance,
                   std::vector<uint8_t>& shadowed, int64_t& localCells, int64_t& localTests) {
    // The triangle's part in front of the light (Sutherland–Hodgman against one
    // plane: up to four vertices), projected to grid coordinates.
    double ga[4], gb[4];
    int k = 0;
    double dmin = INFINITY, dmax = -INFINITY;
    if (!v.perspective) {
        for (const D3& x : {x0, x1, x2}) {
            double a = 0, b = 0, depth = 0;
            v.project(x, a, b, depth);
            ga[k] = (a - v.a0) * v.sa, gb[k] = (b - v.b0) * v.sb, ++k;
            dmin = std::min(dmin, depth), dmax = std::max(dmax, depth);
        }
    } else {
        const D3 xs[3] = {x0, x1, x2};
        double z[3];
        for (int i = 0; i < 3; ++i) z[i] = dot(xs[i] - v.eye, v.w) - v.zNear;
        for (int i = 0; i < 3; ++i) {
            const int j = (i + 1) % 3;
            const auto emit = [&](const D3& x) {
                double a = 0, b = 0, depth = 0;
                if (!v.project(x, a, b, depth)) return;
                ga[k] = (a - v.a0) * v.sa, gb[k] = (b - v.b0) * v.sb, ++k;
                dmin = std::min(dmin, depth), dmax = std::max(dmax, depth);
            };
            if (z[i] >= 0) emit(xs[i]);
            if ((z[i] >= 0) != (z[j] >= 0)) {
                const double s = z[i] / (z[i] - z[j]);
                emit({xs[i].x + s * (xs[j].x - xs[i].x), xs[i].y + s * (xs[j].y - xs[i].y),
                      xs[i].z + s * (xs[j].z - xs[i].z)});
            }
        }
        if (k < 3) return;  // behind the light
    }
    // Bounding box in cells, padded, clipped to the grid.
    double loA = INFINITY, hiA = -INFINITY, loB = INFINITY, hiB = -INFINITY;
    for (int i = 0; i < k; ++i) {
        loA = std::min(loA, ga[i]), hiA = std::max(hiA, ga[i]);
        loB = std::min(loB, gb[i]), hiB = std::max(hiB, gb[i]);
    }
    constexpr double pad = IrregularZBuffer::kCellPad;
    if (hiA < -pad || hiB < -pad || loA > v.na + pad || loB > v.nb + pad) return;
    const int i0 = cellOf(loA - pad, v.na), i1 = cellOf(hiA + pad, v.na);
    const int j0 = cellOf(loB - pad, v.nb), j1 = cellOf(hiB + pad, v.nb);
    // Edge functions E(g) = A·ga + B·gb + C ≥ 0 inside (oriented by the area);
    // a degenerate (edge-on) polygon keeps its box.
    double area = 0;
    for (int i = 0; i < k; ++i) {
        const int j = (i + 1) % k;
        area += ga[i] * gb[j] - ga[j] * gb[i];
    }
    double A[4], B[4], C[4];
    int edges = 0;
    if (std::abs(area) > 1e-9 * std::max(1.0, (hiA - loA) * (hiB - loB))) {
        const double sign = area > 0 ? 1.0 : -1.0;
        for (int i = 0; i < k; ++i) {
            const int j = (i + 1) % k;
            A[edges] = -(gb[j] - gb[i]) * sign;
            B[edges] = (ga[j] - ga[i]) * sign;
            C[edges] = -(A[edges] * ga[i] + B[edges] * gb[i]);
            ++edges;
        }
    }
    for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
            bool outside = false;
            for (int e = 0; e < edges && !outside; ++e) {
                const double mx = C[e] + (A[e] > 0 ? A[e] * (i + 1 + pad) : A[e] * (i - pad)) +
                                  (B[e] > 0 ? B[e] * (j + 1 + pad) : B[e] * (j - pad));
                outside = mx < 0;
            }
            if (outside) continue;
            const size_t c = size_t(j) * size_t(v.na) + size_t(i);
            const uint32_t first = v.offsets[c], last = v.offsets[c + 1];
            if (first == last) continue;
            // Depth: an occluder lies above the cell's lowest sample (orthographic)
            // or nearer the light than its farthest one (perspective).
            if (v.perspective ? dmin > v.bound[c] + depthTolerance
                              : dmax < v.bound[c] - depthTolerance)
                continue;
            ++localCells;
            for (uint32_t m = first; m < last; ++m) {
                const uint32_t s = v.list[m];
                std::atomic_ref<uint8_t> flag(shadowed[s]);
                if (flag.load(std::memory_order_relaxed)) continue;
                ++localTests;
                const Segment& seg = segments[s];
                if (crosses(d3(seg.origin), d3(seg.direction), double(seg.tfar), x0, e1, e2))
                    flag.store(1, std::memory_order_relaxed);
            }
        }
}

// 4. Occluders: conservative raster of every triangle into each view, exact tests. Returns a
// flag per segment: 1 where a triangle crosses it.
std::vector<uint8_t> occludedSegments(const ThreadPool& pool, const std::vector<View>& views,
                                      const std::vector<Segment>& segments,
                                      const std::vector<Vec3f>& triangles, float triangleScale,
                                      IrregularZBuffer::Counters& counters) {
    std::vector<uint8_t> shadowed(segments.size(), 0);
    const double depthTolerance = 1e-6 * (1.0 + double(triangleScale));
    std::atomic<int64_t> triangleCells{0}, tests{0};
    const int64_t triangleCount = int64_t(triangles.size() / 3);
    pool.parallelFor(triangleCount, 512, [&](int64_t begin, int64_t end) {
        int64_t localCells = 0, localTests = 0;
        for (int64_t t = begin; t < end; ++t) {
            const D3 x0 = d3(triangles[size_t(3 * t)]), x1 = d3(triangles[size_t(3 * t + 1)]),
                     x2 = d3(triangles[size_t(3 * t + 2)]);
            const D3 e1 = x1 - x0, e2 = x2 - x0;
            for (const View& v : views) {
                if (v.list.empty()) continue;
                occludeInView(v, x0, x1, x2, e1, e2, segments, depthTolerance, shadowed, localCells,
                              localTests);
            }
        }
        triangleCells += localCells;
        tests += localTests;
    });
    counters.triangleCells = triangleCells;
    counters.tests = tests;
    return shadowed;
}

}  // namespace

const IrregularZBuffer::CellCounts* IrregularZBuffer::cellCounts(int source) const {
    auto it = cellCounts_.find(source);
    return it == cellCounts_.end() ? nullptr : &it->second;
}

void IrregularZBuffer::prepareTriangles(const Scene& scene) {
    // The world-space triangles of every object, transformed as the BVH does
    // (raytrace::EmbreeScene), and the same triangleScale.
    preparedFor_ = &scene;
    triangles_.clear();
    triangleScale_ = 0.0f;
    for (const Object& object : scene.objects) {
        if (object.mesh < 0 || size_t(object.mesh) >= scene.meshes.size()) continue;
        const Mesh& mesh = scene.meshes[size_t(object.mesh)];
        const size_t count = mesh.triangleCount();
        if (count == 0 || mesh.positions.empty()) continue;
        std::vector<Vec3f> world(mesh.positions.size());
        for (size_t i = 0; i < world.size(); ++i)
            world[i] = object.worldFromObject.point(mesh.positions[i]);
        for (size_t t = 0; t < count; ++t) {
            Bounds3f b;
            for (int k = 0; k < 3; ++k) {
                const uint32_t index = mesh.indices[3 * t + size_t(k)];
                if (index >= world.size())
                    fail(
                        "irregular z-buffer: mesh '{}' triangle {} has vertex index {} out of "
                        "range ({} vertices)",
                        mesh.name, t, index, world.size());
                triangles_.push_back(world[index]);
                b.expand(world[index]);
            }
            triangleScale_ = std::max(triangleScale_, maxComponent(b.extent()));
        }
    }
}

void IrregularZBuffer::computeMask(const ScreenInputs& frame, int source, std::span<float> out) {
    const CameraSamples& cs = frame.samples;
    counters_ = {};
    if (!beginMask("irregular z-buffer", frame, source, out)) return;
    if (preparedFor_ != &frame.scene) prepareTriangles(frame.scene);
    const shading::PreparedLight light = hardShadowLight(frame.scene.lights[size_t(source)]);

    const std::vector<Segment> segments = shadowSegments(cs, light, triangleScale_);
    counters_.samples = int64_t(segments.size());
    if (segments.empty() || triangles_.empty()) return;
    std::vector<View> views =
        lightViews(frame.scene.lights[size_t(source)], light, segments, triangleScale_);
    const size_t bytes = buildGrids(views, segments, options_.izbGrid, counters_.cells);
    peakBytes_ = std::max(peakBytes_, bytes);
    // The izb-samples view: counts of the first view with samples.
    for (const View& v : views) {
        if (v.list.empty()) continue;
        CellCounts& cc = cellCounts_[source];
        cc.width = v.na;
        cc.height = v.nb;
        cc.counts.resize(size_t(v.na) * size_t(v.nb));
        for (size_t c = 0; c < cc.counts.size(); ++c)
            cc.counts[c] = v.offsets[c + 1] - v.offsets[c];
        break;
    }
    const std::vector<uint8_t> shadowed =
        occludedSegments(frame.pool, views, segments, triangles_, triangleScale_, counters_);
    for (size_t s = 0; s < segments.size(); ++s)
        if (shadowed[s]) out[segments[s].pixel] = 0.0f;
}

}  // namespace lucerna::shadows
