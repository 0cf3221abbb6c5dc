#include "raster/geometry.h"

#include <algorithm>
#include <cmath>

namespace lucerna::raster {

namespace {

// A vertex during clipping: clip-space position and its barycentrics over the input triangle.
struct ClipVertex {
    Vec4f p;
    Vec3f bary;
};

// Signed distances to the six clip planes, ≥ 0 inside: near, far, then left, right, bottom,
// top scaled by (gx, gy) — 1 for the view frustum, larger for the guard band.
inline float planeDistance(int plane, const Vec4f& p, float gx, float gy) {
    switch (plane) {
        case 0: return p.z + p.w;
        case 1: return p.w - p.z;
        case 2: return gx * p.w + p.x;
        case 3: return gx * p.w - p.x;
        case 4: return gy * p.w + p.y;
        default: return gy * p.w - p.y;
    }
}

// Puts a clipped vertex exactly on its plane: for far-away inputs (1e30) the interpolated
// coordinate suffers catastrophic cancellation, while the plane itself gives it exactly.
inline void snapToPlane(int plane, Vec4f& p, float gx, float gy) {
    switch (plane) {
        case 0: p.z = -p.w; break;
        case 1: p.z = p.w; break;
        case 2: p.x = -gx * p.w; break;
        case 3: p.x = gx * p.w; break;
        case 4: p.y = -gy * p.w; break;
        default: p.y = gy * p.w; break;
    }
}

inline uint32_t outcode(const Vec4f& p, float gx, float gy) {
    uint32_t code = 0;
    for (int plane = 0; plane < 6; ++plane)
        if (!(planeDistance(plane, p, gx, gy) >= 0)) code |= 1u << plane;
    return code;
}

class BatchBuilder {
public:
    BatchBuilder(Batch& batch, int width, int height, int tilesX)
        : batch_(batch), width_(width), height_(height), tilesX_(tilesX),
          halfW_(0.5f * float(width)), halfH_(0.5f * float(height)),
          guardX_(1.0f + 2.0f * float(kGuardBand) / float(width)),
          guardY_(1.0f + 2.0f * float(kGuardBand) / float(height)) {}

    void addTriangle(const Vec4f v[3], CullMode cull, uint32_t drawId, uint32_t primitiveId) {
        ++batch_.trianglesIn;
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(v[k].x) || !std::isfinite(v[k].y) || !std::isfinite(v[k].z) ||
                !std::isfinite(v[k].w))
                return;
        // Trivial reject against the view frustum: all three outside one plane.
        if (outcode(v[0], 1, 1) & outcode(v[1], 1, 1) & outcode(v[2], 1, 1)) return;
        // Near, far and the guard band decide whether clipping is needed.
        uint32_t guard = outcode(v[0], guardX_, guardY_) | outcode(v[1], guardX_, guardY_) |
                         outcode(v[2], guardX_, guardY_);
        if (guard == 0) {
            setup(v, cull, drawId, primitiveId, kNotClipped);
            return;
        }
        clipAndSetup(v, guard, cull, drawId, primitiveId);
    }

private:
    // Sutherland–Hodgman against the planes in `planes`, then a fan of the polygon.
    void clipAndSetup(const Vec4f v[3], uint32_t planes, CullMode cull, uint32_t drawId,
                      uint32_t primitiveId) {
        ClipVertex polygon[2][12];
        int count = 3;
        for (int k = 0; k < 3; ++k)
            polygon[0][k] = {v[k], {k == 0 ? 1.0f : 0.0f, k == 1 ? 1.0f : 0.0f,
                                    k == 2 ? 1.0f : 0.0f}};
        int src = 0;
        for (int plane = 0; plane < 6 && count >= 3; ++plane) {
            if (!(planes & (1u << plane))) continue;
            const ClipVertex* in = polygon[src];
            ClipVertex* out = polygon[src ^ 1];
            int n = 0;
            for (int i = 0; i < count; ++i) {
                const ClipVertex& a = in[i];
                const ClipVertex& b = in[(i + 1) % count];
                float da = planeDistance(plane, a.p, guardX_, guardY_);
                float db = planeDistance(plane, b.p, guardX_, guardY_);
                if (da >= 0) out[n++] = a;
                if ((da >= 0) != (db >= 0)) {
                    // Interpolate from the inside vertex so the result is independent of the
                    // edge's direction (shared edges of neighbours clip to the same point).
                    const ClipVertex& inside = da >= 0 ? a : b;
                    const ClipVertex& outside = da >= 0 ? b : a;
                    float di = da >= 0 ? da : db, dout = da >= 0 ? db : da;
                    float t = di / (di - dout);
                    ClipVertex& c = out[n++];
                    c = {inside.p + (outside.p - inside.p) * t,
                         lerp(inside.bary, outside.bary, t)};
                    snapToPlane(plane, c.p, guardX_, guardY_);
                }
            }
            count = n;
            src ^= 1;
        }
        if (count < 3) return;
        const ClipVertex* poly = polygon[src];
        for (int i = 1; i + 1 < count; ++i) {
            Vec4f tri[3] = {poly[0].p, poly[i].p, poly[i + 1].p};
            auto clipIndex = uint32_t(batch_.clipBarycentrics.size());
            if (setup(tri, cull, drawId, primitiveId, clipIndex))
                batch_.clipBarycentrics.push_back({{poly[0].bary, poly[i].bary, poly[i + 1].bary}});
        }
    }

    // Projects, snaps, culls and sets up one triangle inside the guard band; bins it.
    // Returns false when it covers no pixel centre or is culled.
    bool setup(const Vec4f v[3], CullMode cull, uint32_t drawId, uint32_t primitiveId,
               uint32_t clipIndex) {
        int32_t X[3], Y[3];
        float invW[3], z[3];
        for (int k = 0; k < 3; ++k) {
            invW[k] = 1.0f / v[k].w;
            float px = (v[k].x * invW[k] + 1.0f) * halfW_;
            float py = (1.0f - v[k].y * invW[k]) * halfH_;
            z[k] = 0.5f * v[k].z * invW[k] + 0.5f;
            X[k] = int32_t(std::lrint(px * float(kSubpixelScale)));
            Y[k] = int32_t(std::lrint(py * float(kSubpixelScale)));
        }
        const int64_t area2 = int64_t(X[1] - X[0]) * (Y[2] - Y[0]) -
                              int64_t(Y[1] - Y[0]) * (X[2] - X[0]);
        if (area2 == 0) return false;
        // Screen y points down, so a counter-clockwise (front) triangle has negative area here.
        const bool front = area2 < 0;
        if ((cull == CullMode::Back && !front) || (cull == CullMode::Front && front))
            return false;

        // Pixel centres inside the snapped bounding box: i·256 + 128 ∈ [min, max].
        constexpr int kHalf = kSubpixelScale / 2;
        int minX = (std::min({X[0], X[1], X[2]}) - kHalf + kSubpixelScale - 1) >> kSubpixelBits;
        int minY = (std::min({Y[0], Y[1], Y[2]}) - kHalf + kSubpixelScale - 1) >> kSubpixelBits;
        int maxX = (std::max({X[0], X[1], X[2]}) - kHalf) >> kSubpixelBits;
        int maxY = (std::max({Y[0], Y[1], Y[2]}) - kHalf) >> kSubpixelBits;
        minX = std::max(minX, 0);
        minY = std::max(minY, 0);
        maxX = std::min(maxX, width_ - 1);
        maxY = std::min(maxY, height_ - 1);
        if (minX > maxX || minY > maxY) return false;

        TriangleSetup& t = batch_.setups.emplace_back();
        const int64_t sign = front ? -1 : 1;
        for (int e = 0; e < 3; ++e) {
            // Edge e runs from vertex e+1 to e+2: E(p) = cross(b − a, p − a), positive inside
            // once the sign makes the area positive.
            int a = (e + 1) % 3, b = (e + 2) % 3;
            int64_t A = sign * (int64_t(Y[a]) - Y[b]);
            int64_t B = sign * (int64_t(X[b]) - X[a]);
            int64_t C = sign * (int64_t(X[a]) * Y[b] - int64_t(Y[a]) * X[b]);
            // Top-left rule: pixels exactly on a right or bottom edge belong to the neighbour.
            bool topLeft = A > 0 || (A == 0 && B > 0);
            // At pixel centre (i, j): E = 256·(A·i + B·j) + K, so E ≥ 0 ⟺ A·i + B·j + ⌊K/256⌋ ≥ 0.
            int64_t K = kHalf * (A + B) + C - (topLeft ? 0 : 1);
            t.edgeA[e] = int32_t(A);
            t.edgeB[e] = int32_t(B);
            t.edgeC[e] = K >> kSubpixelBits;
        }
        t.minX = int16_t(minX);
        t.minY = int16_t(minY);
        t.maxX = int16_t(maxX);
        t.maxY = int16_t(maxY);
        // λ_e = E_e / |area2|, with E_1 and E_2 zero at vertex 0; per pixel of offset.
        const double scale = double(kSubpixelScale) / double(area2 < 0 ? -area2 : area2);
        t.x0 = float(X[0]) / float(kSubpixelScale);
        t.y0 = float(Y[0]) / float(kSubpixelScale);
        t.l1dx = float(t.edgeA[1] * scale);
        t.l1dy = float(t.edgeB[1] * scale);
        t.l2dx = float(t.edgeA[2] * scale);
        t.l2dy = float(t.edgeB[2] * scale);
        t.z0 = z[0];
        t.zdx = (z[1] - z[0]) * t.l1dx + (z[2] - z[0]) * t.l2dx;
        t.zdy = (z[1] - z[0]) * t.l1dy + (z[2] - z[0]) * t.l2dy;
        for (int k = 0; k < 3; ++k) t.invW[k] = invW[k];
        t.drawId = drawId;
        t.primitiveId = primitiveId;
        t.clipIndex = clipIndex;
        t.frontFacing = front ? 1 : 0;
        ++batch_.trianglesSetUp;

        auto index = uint32_t(batch_.setups.size() - 1);
        for (int ty = minY / kTileSize; ty <= maxY / kTileSize; ++ty)
            for (int tx = minX / kTileSize; tx <= maxX / kTileSize; ++tx) {
                batch_.pairTile.push_back(uint32_t(ty * tilesX_ + tx));
                batch_.pairTriangle.push_back(index);
            }
        return true;
    }

    Batch& batch_;
    int width_, height_, tilesX_;
    float halfW_, halfH_, guardX_, guardY_;
};

// Counting sort of the batch's (tile, triangle) pairs into per-tile bins; stable, so each bin
// keeps submission order.
void sortBins(Batch& batch, int tileCount) {
    batch.binStart.assign(size_t(tileCount) + 1, 0);
    for (uint32_t tile : batch.pairTile) ++batch.binStart[tile + 1];
    for (int t = 0; t < tileCount; ++t) batch.binStart[t + 1] += batch.binStart[t];
    batch.binTriangles.resize(batch.pairTile.size());
    // Fill using a running cursor per tile (reuses pairTile's storage as the cursor array is
    // small: tileCount entries).
    std::vector<uint32_t> cursor(batch.binStart.begin(), batch.binStart.end() - 1);
    for (size_t i = 0; i < batch.pairTile.size(); ++i)
        batch.binTriangles[cursor[batch.pairTile[i]]++] = batch.pairTriangle[i];
}

}  // namespace

GeometryStats BinnedGeometry::stats() const {
    GeometryStats s;
    for (size_t b = 0; b < batchCount; ++b) {
        s.trianglesIn += batches[b].trianglesIn;
        s.trianglesSetUp += batches[b].trianglesSetUp;
    }
    return s;
}

size_t totalTriangles(std::span<const DrawCall> draws) {
    size_t n = 0;
    for (const DrawCall& d : draws) n += d.indices.size() / 3;
    return n;
}

void setupAndBin(const ThreadPool& pool, std::span<const DrawCall> draws, int width, int height,
                 BinnedGeometry& out) {
    setupAndBin(pool, draws, width, height, 0, totalTriangles(draws), out);
}

void setupAndBin(const ThreadPool& pool, std::span<const DrawCall> draws, int width, int height,
                 size_t firstTriangle, size_t endTriangle, BinnedGeometry& out) {
    out.width = width;
    out.height = height;
    out.tilesX = (width + kTileSize - 1) / kTileSize;
    out.tilesY = (height + kTileSize - 1) / kTileSize;
    const int tileCount = out.tilesX * out.tilesY;

    // Global triangle numbering: draw d owns [drawStart[d], drawStart[d + 1]).
    std::vector<size_t> drawStart(draws.size() + 1, 0);
    for (size_t d = 0; d < draws.size(); ++d)
        drawStart[d + 1] = drawStart[d] + draws[d].indices.size() / 3;
    const size_t total = std::min(drawStart.back(), endTriangle);
    out.batchCount = total > firstTriangle ? (total - firstTriangle + kBatchSize - 1) / kBatchSize : 0;
    if (out.batches.size() < out.batchCount) out.batches.resize(out.batchCount);

    pool.parallelFor(int64_t(out.batchCount), 1, [&](int64_t begin, int64_t end) {
        for (int64_t b = begin; b < end; ++b) {
            Batch& batch = out.batches[size_t(b)];
            batch.setups.clear();
            batch.clipBarycentrics.clear();
            batch.pairTile.clear();
            batch.pairTriangle.clear();
            batch.trianglesIn = batch.trianglesSetUp = 0;
            BatchBuilder builder(batch, width, height, out.tilesX);

            size_t first = firstTriangle + size_t(b) * kBatchSize;
            size_t last = std::min(total, first + kBatchSize);
            size_t d = size_t(std::upper_bound(drawStart.begin(), drawStart.end(), first) -
                              drawStart.begin()) - 1;
            for (size_t g = first; g < last; ++d) {
                const DrawCall& draw = draws[d];
                const ClipVertices& cv = *draw.vertices;
                size_t localEnd = std::min(last, drawStart[d + 1]) - drawStart[d];
                for (size_t t = g - drawStart[d]; t < localEnd; ++t, ++g) {
                    const uint32_t* idx = draw.indices.data() + 3 * t;
                    Vec4f v[3] = {cv[idx[0]], cv[idx[1]], cv[idx[2]]};
                    builder.addTriangle(v, draw.cull, draw.drawId, uint32_t(t));
                }
            }
            sortBins(batch, tileCount);
        }
    });
}

}  // namespace lucerna::raster
