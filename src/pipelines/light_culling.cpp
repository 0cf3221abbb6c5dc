// Light culling against screen tiles and clusters: the geometric tests of the tiled and
// clustered pipelines (Harada, McKee, Yang, "Forward+: Bringing Deferred Lighting to the Next
// Level", Eurographics 2012 short paper, §2: per-tile frusta from the depth pre-pass's min/max;
// Olsson, Billeter, Assarsson, "Clustered Deferred and Forward Shading", HPG 2012, §4: lights
// against cluster bounds). Used by forward_plus.cpp and clustered.cpp.
//
// What "reaches" means: a PreparedLight contributes exactly 0 where d² ≥ range² (the range
// window, illumination.h) and, for cones, where c = cos(angle to the axis) is below the cone's
// limit: c < cosCutoff for every cone, and for cones whose factor is clamp(c·scale + offset)^e
// with e > 0 also where c ≤ −offset/scale (the smooth cone's cosOuter; 0 for one-sided Lambert
// area samples). Two-sided emitters have no cone limit. Directional and infinite-range lights
// reach everything. A cell's list must hold every light that reaches any point of the cell.
//
// What is tested, per (light, cell), in this order (classify()):
//   1. the view-depth intervals of the sphere and the cell overlap;
//   2. contained: the sphere holds all eight corners of the cell's box (farthest corner inside)
//      and there is no cone — accepted without further tests;
//   3. the sphere against each of the cell's four side planes (signed distance > −r);
//   4. the sphere against the cell's box (squared distance to the box < r²): the corner test that
//      the planes alone miss (a sphere beside a frustum corner passes all four planes);
//   5. cones: the cone against the box's bounding sphere (Wronski, "Cull that cone!", 2016: the
//      sphere is outside when |V|·sin(θ − α) > R, written cos α·|V⊥| − V·axis·sin α > R; with
//      α ≤ 90° also when the sphere is wholly behind the apex).
// Each test is a necessary condition for the light to reach a point of the cell's frustum, so
// rejecting on any of them never misses a light. Coarse to fine (LightAssigner): the light's
// screen rectangle, then 64×64-pixel groups of tiles, then tiles.
//
// Float margins (why "exact" holds in float, not only on paper):
//   - Side planes pass through the tile's pixel edges; the pixels' sample points are their
//     centres, half a pixel inside, and a fragment's interpolated world point projects within
//     1/512 pixel of its centre (8-bit sub-pixel snapping), so the side planes need no margin.
//   - Depth: a tile's bounds come from stored window depths, which the raster interpolates in
//     float; the fragment's world point (interpolated with perspective-correct barycentrics of
//     the same snapped triangle) has a window depth that differs from the stored one only by
//     float error, a few ulp for well-shaped triangles and up to a few hundred for slivers whose
//     plane terms cancel. The window-depth bounds are widened by kWindowDepthMargin = 1e-5
//     (~170 ulp at 1), then the view depths by kRelativeMargin.
//   - Radii: range·(1 + 1e-5) + 1e-5·(the magnitude of the positions), which covers the float
//     error of d² = |position − p|² in the kernel and of the view transform.
//   - Cone half-angles: acos(cos limit − 1e-5) + 1e-4 radians.
#include "pipelines/light_culling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace lucerna::pipelines {

namespace {

constexpr int kGroupSize = 64;  // pixels per side of the coarse level of LightAssigner
constexpr float kInf = std::numeric_limits<float>::infinity();

float maxAbs(Vec3f v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

// Squared distance from p to the box (0 inside).
float distance2(const Bounds3f& b, Vec3f p) {
    float d2 = 0;
    for (int i = 0; i < 3; ++i) {
        const float v = std::max({b.lo[i] - p[i], 0.0f, p[i] - b.hi[i]});
        d2 += v * v;
    }
    return d2;
}

// Squared distance from p to the box's farthest corner.
float farthest2(const Bounds3f& b, Vec3f p) {
    float d2 = 0;
    for (int i = 0; i < 3; ++i) {
        const float v = std::max(std::abs(p[i] - b.lo[i]), std::abs(b.hi[i] - p[i]));
        d2 += v * v;
    }
    return d2;
}

Vec4f normalizedPlane(double a, double b, double c, double d) {
    const double len = std::sqrt(a * a + b * b + c * c);
    return {float(a / len), float(b / len), float(c / len), float(d / len)};
}

enum class Overlap { Outside, Contained, Partial };

Overlap classify(const CullLight& l, const FrustumCell& cell) {
    if (cell.empty()) return Overlap::Outside;
    if (l.everywhere) return Overlap::Contained;
    if (l.depthMax < cell.depthMin || l.depthMin > cell.depthMax) return Overlap::Outside;
    const float r = l.radius, r2 = r * r;
    if (!l.cone && farthest2(cell.box, l.center) < r2) return Overlap::Contained;
    for (const Vec4f& p : cell.planes)
        if (p.x * l.center.x + p.y * l.center.y + p.z * l.center.z + p.w < -r)
            return Overlap::Outside;
    if (distance2(cell.box, l.center) > r2) return Overlap::Outside;
    if (l.cone) {
        const Vec3f v = cell.sphereCenter - l.center;
        const float along = dot(v, l.axis);
        const float across = std::sqrt(std::max(dot(v, v) - along * along, 0.0f));
        if (l.cosAngle * across - along * l.sinAngle > cell.sphereRadius) return Overlap::Outside;
        if (l.cosAngle >= 0 && along < -cell.sphereRadius) return Overlap::Outside;
    }
    return Overlap::Partial;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
CullingView::CullingView(const Mat4f& clipFromView, const Mat4f& viewFromWorld, int width,
                         int height)
    : clipFromView_(clipFromView), viewFromWorld_(viewFromWorld), width_(width), height_(height) {
    const Mat4f& m = clipFromView;
    const bool separable = m(0, 1) == 0 && m(1, 0) == 0 && m(2, 0) == 0 && m(2, 1) == 0 &&
                           m(3, 0) == 0 && m(3, 1) == 0 && m(0, 0) > 0 && m(1, 1) > 0 &&
                           m(3, 2) <= 0;
    if (!separable || width <= 0 || height <= 0)
        fail(
            "light culling: clipFromView is not a perspective or orthographic camera "
            "projection, or the viewport {}x{} is empty",
            width, height);
    orthographic_ = m(3, 2) == 0;
    central_ = !orthographic_ && m(0, 3) == 0 && m(1, 3) == 0 && m(3, 3) == 0;
    near_ = viewDepth(0.0);
    far_ = viewDepth(1.0);
}

double CullingView::viewDepth(double windowDepth) const {
    const Mat4f& m = clipFromView_;
    const double ndc = 2.0 * windowDepth - 1.0;
    const double z = (double(m(2, 3)) - ndc * m(3, 3)) / (ndc * m(3, 2) - double(m(2, 2)));
    return -z;
}

double CullingView::windowDepth(double viewDepth) const {
    const Mat4f& m = clipFromView_;
    const double z = -viewDepth;
    const double clipZ = double(m(2, 2)) * z + m(2, 3), clipW = double(m(3, 2)) * z + m(3, 3);
    return 0.5 * clipZ / clipW + 0.5;
}

void CullingView::viewDepthRange(double dmin, double dmax, float& lo, float& hi) const {
    const double a = viewDepth(dmin - kWindowDepthMargin);
    const double b = viewDepth(std::min(dmax + kWindowDepthMargin, 1.0));
    lo = float(a - double(kRelativeMargin) * std::abs(a));
    hi = float(b + double(kRelativeMargin) * std::abs(b));
}

Vec3f CullingView::viewPoint(double px, double py, double depth) const {
    const Mat4f& m = clipFromView_;
    const double X = 2.0 * px / width_ - 1.0, Y = 1.0 - 2.0 * py / height_;
    const double z = -depth, w = double(m(3, 2)) * z + m(3, 3);
    return {float((X * w - double(m(0, 2)) * z - m(0, 3)) / m(0, 0)),
            float((Y * w - double(m(1, 2)) * z - m(1, 3)) / m(1, 1)), float(z)};
}

Vec4f CullingView::columnPlane(double px, bool greater) const {
    // Inside x ≥ px: clip.x − X·clip.w ≥ 0 (clip.w > 0 in front of the camera).
    const Mat4f& m = clipFromView_;
    const double X = 2.0 * px / width_ - 1.0, s = greater ? 1.0 : -1.0;
    return normalizedPlane(s * m(0, 0), 0.0, s * (m(0, 2) - X * m(3, 2)),
                           s * (m(0, 3) - X * m(3, 3)));
}

Vec4f CullingView::rowPlane(double py, bool below) const {
    // Pixel y grows downwards: y ≥ py ⟺ ndc y ≤ Y ⟺ Y·clip.w − clip.y ≥ 0.
    const Mat4f& m = clipFromView_;
    const double Y = 1.0 - 2.0 * py / height_, s = below ? 1.0 : -1.0;
    return normalizedPlane(0.0, -s * m(1, 1), s * (Y * m(3, 2) - m(1, 2)),
                           s * (Y * m(3, 3) - m(1, 3)));
}

double CullingView::pixelX(Vec3f p) const {
    const Mat4f& m = clipFromView_;
    const double w = double(m(3, 2)) * p.z + m(3, 3);
    const double ndc = (double(m(0, 0)) * p.x + double(m(0, 2)) * p.z + m(0, 3)) / w;
    return (ndc + 1.0) * 0.5 * width_;
}

double CullingView::pixelY(Vec3f p) const {
    const Mat4f& m = clipFromView_;
    const double w = double(m(3, 2)) * p.z + m(3, 3);
    const double ndc = (double(m(1, 1)) * p.y + double(m(1, 2)) * p.z + m(1, 3)) / w;
    return (1.0 - ndc) * 0.5 * height_;
}

// ---------------------------------------------------------------------------------------------
CullLight cullLight(const shading::PreparedLight& light, const CullingView& view) {
    CullLight c;
    if (light.kind == shading::PreparedLight::Kind::Directional || !light.rangeLimited()) {
        c.everywhere = true;
        return c;
    }
    c.center = view.viewFromWorld().point(light.position);
    const float scale = std::max(maxAbs(light.position), maxAbs(c.center)) + 1.0f;
    c.radius = light.range * (1.0f + kRelativeMargin) + kRelativeMargin * scale;
    c.depthMin = -c.center.z - c.radius;
    c.depthMax = -c.center.z + c.radius;
    if (light.cone != shading::PreparedLight::Cone::None && !light.twoSided) {
        double cosLimit = light.cosCutoff;
        if (light.coneExponent > 0 && light.coneScale > 0)
            cosLimit = std::max(cosLimit, -double(light.coneOffset) / light.coneScale);
        if (cosLimit > -1.0) {
            const double angle = std::acos(std::clamp(cosLimit - 1e-5, -1.0, 1.0)) + 1e-4;
            const Vec3f axis = view.viewFromWorld().vector(light.axis);
            if (angle < std::numbers::pi && dot(axis, axis) > 0) {
                c.cone = true;
                c.axis = normalize(axis);
                c.cosAngle = float(std::cos(angle));
                c.sinAngle = float(std::sin(angle));
            }
        }
    }
    return c;
}

FrustumCell frustumCell(const CullingView& view, int px0, int py0, int px1, int py1, float depthMin,
                        float depthMax) {
    FrustumCell cell;
    cell.depthMin = depthMin;
    cell.depthMax = depthMax;
    if (cell.empty()) return cell;
    cell.planes[0] = view.columnPlane(px0, true);
    cell.planes[1] = view.columnPlane(px1, false);
    cell.planes[2] = view.rowPlane(py0, true);
    cell.planes[3] = view.rowPlane(py1, false);
    for (int i = 0; i < 8; ++i)
        cell.box.expand(view.viewPoint((i & 1) ? px1 : px0, (i & 2) ? py1 : py0,
                                       (i & 4) ? depthMax : depthMin));
    cell.sphereCenter = cell.box.center();
    cell.sphereRadius = length(cell.box.extent()) * 0.5f * (1.0f + kRelativeMargin);
    return cell;
}

bool intersects(const CullLight& light, const FrustumCell& cell) {
    return classify(light, cell) != Overlap::Outside;
}

bool contains(const CullLight& light, const FrustumCell& cell) {
    return classify(light, cell) == Overlap::Contained;
}

TileRect tileRect(const CullLight& l, const CullingView& view, int tileSize, int tilesX,
                  int tilesY) {
    TileRect all{0, 0, tilesX - 1, tilesY - 1};
    if (l.everywhere) return all;
    // Nothing the raster produces lies outside the widest depth interval of a cell.
    float lo, hi;
    view.viewDepthRange(0.0, 1.0, lo, hi);
    if (l.depthMax < lo || l.depthMin > hi) return {};

    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    const double cx = l.center.x, cy = l.center.y, D = -double(l.center.z), r = l.radius;
    if (view.centralProjection() && D - r > 1e-3 * r) {
        // Wholly in front of the eye: the planes through the eye tangent to the sphere, per axis
        // (x = u·depth touches the circle where u = (c·D ± r·√(c² + D² − r²)) / (D² − r²)).
        const auto bounds = [&](double c, double& a, double& b) {
            const double s = std::sqrt(c * c + D * D - r * r), den = D * D - r * r;
            a = (c * D - r * s) / den;
            b = (c * D + r * s) / den;
        };
        double ua, ub, va, vb;
        bounds(cx, ua, ub);
        bounds(cy, va, vb);
        // A central projection's pixel coordinates depend only on x/depth (y/depth): take the
        // tangent directions at depth 1.
        const double pa = view.pixelX({float(ua), 0.0f, -1.0f});
        const double pb = view.pixelX({float(ub), 0.0f, -1.0f});
        const double qa = view.pixelY({0.0f, float(va), -1.0f});
        const double qb = view.pixelY({0.0f, float(vb), -1.0f});
        x0 = std::min(pa, pb), x1 = std::max(pa, pb);
        y0 = std::min(qa, qb), y1 = std::max(qa, qb);
    } else {
        // The box of the sphere's part beyond the near plane, projected (all its corners are in
        // front of the eye, so its projection is the hull of theirs).
        const double dLo = std::max<double>(l.depthMin, lo), dHi = std::min<double>(l.depthMax, hi);
        for (int i = 0; i < 8; ++i) {
            const Vec3f p{float((i & 1) ? cx + r : cx - r), float((i & 2) ? cy + r : cy - r),
                          float(-((i & 4) ? dHi : dLo))};
            const double px = view.pixelX(p), py = view.pixelY(p);
            x0 = std::min(x0, px), x1 = std::max(x1, px);
            y0 = std::min(y0, py), y1 = std::max(y1, py);
        }
    }
    if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1))
        return all;
    // One pixel of margin for the float error of the bounds.
    const auto tile = [&](double p, int count) {
        return int(std::clamp(std::floor(p / tileSize), -1.0, double(count)));
    };
    TileRect rect{std::max(tile(x0 - 1, tilesX), 0), std::max(tile(y0 - 1, tilesY), 0),
                  std::min(tile(x1 + 1, tilesX), tilesX - 1),
                  std::min(tile(y1 + 1, tilesY), tilesY - 1)};
    return rect;
}

// ---------------------------------------------------------------------------------------------
void tileDepths(const ThreadPool& pool, const raster::Framebuffer& fb, int tileSize,
                std::vector<TileDepth>& out) {
    using simd::FloatL;
    using simd::MaskL;
    const int width = fb.width(), height = fb.height();
    const int tilesX = (width + tileSize - 1) / tileSize;
    const int tilesY = (height + tileSize - 1) / tileSize;
    out.assign(size_t(tilesX) * size_t(tilesY), TileDepth{});
    raster::forEachDepthSquare(pool, fb, tileSize, [&](int x0, int y0, const auto& blocks) {
        FloatL lo(kInf), hi(-kInf);
        bool background = false;
        blocks([&](const FloatL& d, const MaskL& valid) {
            const MaskL covered = valid && d < 1.0f;
            lo = simd::min(lo, simd::select(covered, d, FloatL(kInf)));
            hi = simd::max(hi, simd::select(covered, d, FloatL(-kInf)));
            background = background || simd::any(valid && !covered);
        });
        TileDepth& t = out[size_t(y0 / tileSize) * size_t(tilesX) + size_t(x0 / tileSize)];
        const float tileLo = simd::hmin(lo), tileHi = simd::hmax(hi);
        if (tileLo <= tileHi) t.min = tileLo, t.max = tileHi;
        t.background = background;
    });
}

// ---------------------------------------------------------------------------------------------
void LightAssigner::assign(const ThreadPool& pool, std::span<const shading::PreparedLight> lights,
                           const CullingView& view, const CellLayout& layout,
                           std::span<const FrustumCell> cells, LightGrid& out) {
    const int T = layout.tileSize, G = kGroupSize / T, C = layout.cellsPerTile;
    const int tilesX = layout.tilesX, tilesY = layout.tilesY;
    const int groupsX = (tilesX + G - 1) / G, groupsY = (tilesY + G - 1) / G;
    const int width = view.width(), height = view.height();

    // (1) Lights in view space and the groups their spheres can cover.
    const size_t n = lights.size();
    cull_.resize(n);
    rects_.resize(n);
    pool.parallelFor(int64_t(n), 256, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
            cull_[size_t(i)] = cullLight(lights[size_t(i)], view);
            rects_[size_t(i)] = tileRect(cull_[size_t(i)], view, kGroupSize, groupsX, groupsY);
        }
    });

    // (2) Lights binned to group rows, in light order.
    rowLights_.resize(size_t(groupsY));
    for (auto& row : rowLights_) row.clear();
    for (size_t i = 0; i < n; ++i)
        for (int gy = rects_[i].y0; gy <= rects_[i].y1; ++gy)
            rowLights_[size_t(gy)].push_back(uint32_t(i));

    // Group cells: the group's frustum over the depth range of its tiles' non-empty cells k.
    groupCells_.resize(size_t(groupsX) * size_t(groupsY) * size_t(C));
    if (G > 1)
        pool.parallelFor(int64_t(groupsX) * groupsY, 8, [&](int64_t begin, int64_t end) {
            for (int64_t g = begin; g < end; ++g) {
                const int gx = int(g % groupsX), gy = int(g / groupsX);
                for (int k = 0; k < C; ++k) {
                    float lo = kInf, hi = -kInf;
                    for (int ty = gy * G; ty < std::min(gy * G + G, tilesY); ++ty)
                        for (int tx = gx * G; tx < std::min(gx * G + G, tilesX); ++tx) {
                            const FrustumCell& c = cells[(size_t(ty) * tilesX + tx) * C + k];
                            if (c.empty()) continue;
                            lo = std::min(lo, c.depthMin), hi = std::max(hi, c.depthMax);
                        }
                    groupCells_[size_t(g) * C + k] =
                        frustumCell(view, gx * kGroupSize, gy * kGroupSize,
                                    std::min((gx + 1) * kGroupSize, width),
                                    std::min((gy + 1) * kGroupSize, height), lo, hi);
                }
            }
        });

    // (3) Per group row: groups, then tiles. A cell belongs to one group row, so one task writes
    // it, and its lights arrive in increasing index order.
    cellLists_.resize(cells.size());
    const auto cellRange = [&](int gy) {
        const size_t first = size_t(gy * G) * size_t(tilesX) * size_t(C);
        const size_t last = size_t(std::min(gy * G + G, tilesY)) * size_t(tilesX) * size_t(C);
        return std::pair{first, last};
    };
    pool.parallelFor(groupsY, 1, [&](int64_t begin, int64_t end) {
        for (int gy = int(begin); gy < int(end); ++gy) {
            const auto [first, last] = cellRange(gy);
            for (size_t c = first; c < last; ++c) cellLists_[c].clear();
            const int ty0 = gy * G, ty1 = std::min(ty0 + G, tilesY);
            for (const uint32_t i : rowLights_[size_t(gy)]) {
                const CullLight& l = cull_[i];
                const TileRect& rect = rects_[i];
                for (int gx = rect.x0; gx <= rect.x1; ++gx) {
                    const int tx0 = gx * G, tx1 = std::min(tx0 + G, tilesX);
                    for (int k = 0; k < C; ++k) {
                        Overlap group = Overlap::Partial;
                        if (G > 1) {
                            group = classify(l, groupCells_[(size_t(gy) * groupsX + gx) * C + k]);
                            if (group == Overlap::Outside) continue;
                        }
                        for (int ty = ty0; ty < ty1; ++ty)
                            for (int tx = tx0; tx < tx1; ++tx) {
                                const size_t c = (size_t(ty) * tilesX + tx) * C + k;
                                const FrustumCell& cell = cells[c];
                                if (cell.empty()) continue;
                                if (group == Overlap::Contained ||
                                    classify(l, cell) != Overlap::Outside)
                                    cellLists_[c].push_back(i);
                            }
                    }
                }
            }
        }
    });

    // (4) Compressed rows.
    out.offsets.resize(cells.size() + 1);
    out.offsets[0] = 0;
    for (size_t c = 0; c < cells.size(); ++c)
        out.offsets[c + 1] = out.offsets[c] + uint32_t(cellLists_[c].size());
    out.indices.resize(out.offsets.back());
    pool.parallelFor(groupsY, 1, [&](int64_t begin, int64_t end) {
        for (int gy = int(begin); gy < int(end); ++gy) {
            const auto [first, last] = cellRange(gy);
            for (size_t c = first; c < last; ++c)
                std::copy(cellLists_[c].begin(), cellLists_[c].end(),
                          out.indices.begin() + out.offsets[c]);
        }
    });
}

size_t LightAssigner::scratchBytes() const {
    size_t bytes = cull_.capacity() * sizeof(CullLight) + rects_.capacity() * sizeof(TileRect) +
                   groupCells_.capacity() * sizeof(FrustumCell);
    for (const auto& r : rowLights_) bytes += r.capacity() * sizeof(uint32_t);
    for (const auto& c : cellLists_) bytes += c.capacity() * sizeof(uint32_t);
    return bytes;
}

// ---------------------------------------------------------------------------------------------
Vec3f heatmapColor(int lights) {
    static constexpr Vec3f kStops[] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0},
                                       {1, 1, 0}, {1, 0, 0}, {1, 1, 1}};
    constexpr int kSegments = int(std::size(kStops)) - 1;
    if (lights <= 0) return kStops[0];
    const float t = std::min(std::log2(1.0f + float(lights)) / std::log2(1.0f + kHeatmapMax), 1.0f);
    const float s = t * kSegments;
    const int i = std::min(int(s), kSegments - 1);
    const float f = s - float(i);
    return kStops[i] * (1.0f - f) + kStops[i + 1] * f;
}

}  // namespace lucerna::pipelines
