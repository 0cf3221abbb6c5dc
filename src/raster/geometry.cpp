#include "raster/geometry.h"

#include <algorithm>
#include <cmath>

namespace lucerna::raster {

namespace {

using simd::FloatL;
using simd::IntL;
using simd::MaskL;

// Viewport constants shared by the vertex projection and the set-up.
struct Viewport {
    int width, height;
    float halfW, halfH;
    float guardX, guardY;  // guard-band planes in NDC units: |x| ≤ guardX·w
    Viewport(int w, int h)
        : width(w),
          height(h),
          halfW(0.5f * float(w)),
          halfH(0.5f * float(h)),
          guardX(1.0f + 2.0f * float(kGuardBand) / float(w)),
          guardY(1.0f + 2.0f * float(kGuardBand) / float(h)) {}
};

// A vertex after projection: snapped screen position, window depth, 1/w.
struct ScreenVertex {
    int32_t x, y;
    float z, invW;
};

// Signed distances to the six clip planes, ≥ 0 inside: near, far, then left, right, bottom,
// top scaled by (gx, gy) — 1 for the view frustum, larger for the guard band. Written once
// for scalars and lanes.
template <class F>
inline F planeDistance(int plane, const F& x, const F& y, const F& z, const F& w, float gx,
                       float gy) {
    switch (plane) {
        case 0:
            return z + w;
        case 1:
            return w - z;
        case 2:
            return gx * w + x;
        case 3:
            return gx * w - x;
        case 4:
            return gy * w + y;
        default:
            return gy * w - y;
    }
}

inline float planeDistance(int plane, const Vec4f& p, float gx, float gy) {
    return planeDistance(plane, p.x, p.y, p.z, p.w, gx, gy);
}

// Puts a clipped vertex exactly on its plane: for far-away inputs (1e30) the interpolated
// coordinate suffers catastrophic cancellation, while the plane itself gives it exactly.
inline void snapToPlane(int plane, Vec4f& p, float gx, float gy) {
    switch (plane) {
        case 0:
            p.z = -p.w;
            break;
        case 1:
            p.z = p.w;
            break;
        case 2:
            p.x = -gx * p.w;
            break;
        case 3:
            p.x = gx * p.w;
            break;
        case 4:
            p.y = -gy * p.w;
            break;
        default:
            p.y = gy * p.w;
            break;
    }
}

// Projection of a vertex made by clipping (scalar; original vertices use the SIMD path).
inline ScreenVertex project(const Vec4f& p, const Viewport& vp) {
    ScreenVertex s;
    s.invW = 1.0f / p.w;
    s.x = int32_t(std::lrint(std::fma(p.x, s.invW, 1.0f) * vp.halfW * float(kSubpixelScale)));
    s.y = int32_t(std::lrint(std::fma(-p.y, s.invW, 1.0f) * vp.halfH * float(kSubpixelScale)));
    s.z = std::fma(0.5f * p.z, s.invW, 0.5f);
    return s;
}

// A vertex during clipping: clip-space position and which input vertex it is (-1 for a vertex
// made on a plane). Attributes need nothing more: they use the original triangle's planes.
struct ClipVertex {
    Vec4f p;
    int source;
};

class BatchBuilder {
public:
    BatchBuilder(Batch& batch, const Viewport& vp, int tilesX)
        : batch_(batch), vp_(vp), tilesX_(tilesX) {}

    void addTriangle(const ClipVertices& cv, const ScreenVertices& sv, const uint32_t idx[3],
                     CullMode cull, uint32_t drawId, uint32_t primitiveId) {
        ++batch_.trianglesIn;
        const uint16_t o0 = sv.outcode[idx[0]], o1 = sv.outcode[idx[1]], o2 = sv.outcode[idx[2]];
        if ((o0 | o1 | o2) & kNotFinite) return;
        // Trivial reject against the view frustum: all three outside one plane.
        if (o0 & o1 & o2 & 0x3f) return;
        if (((o0 | o1 | o2) & kOutsideGuard) == 0) {
            ScreenVertex v[3];
            for (int k = 0; k < 3; ++k)
                v[k] = {sv.x[idx[k]], sv.y[idx[k]], sv.z[idx[k]], sv.invW[idx[k]]};
            setup(v, cull, drawId, primitiveId, idx, kNotClipped);
            return;
        }
        // Near, far or the guard band cut the triangle: clip it in homogeneous space.
        Vec4f p[3];
        ScreenVertex s[3];
        for (int k = 0; k < 3; ++k) {
            p[k] = cv[idx[k]];
            s[k] = {sv.x[idx[k]], sv.y[idx[k]], sv.z[idx[k]], sv.invW[idx[k]]};
        }
        clipAndSetup(p, s, uint32_t((o0 | o1 | o2) & kOutsideGuard) >> 8, cull, drawId, primitiveId,
                     idx);
    }

private:
    // Sutherland–Hodgman against the planes in `planes`, then a fan of the polygon. Input
    // vertices that survive keep their projected screen data, so the edges they share with
    // unclipped neighbours are bit-identical (no cracks).
    void clipAndSetup(const Vec4f v[3], const ScreenVertex screen[3], uint32_t planes,
                      CullMode cull, uint32_t drawId, uint32_t primitiveId, const uint32_t idx[3]) {
        ClipVertex polygon[2][12];
        int count = 3;
        for (int k = 0; k < 3; ++k) polygon[0][k] = {v[k], k};
        int src = 0;
        for (int plane = 0; plane < 6 && count >= 3; ++plane) {
            if (!(planes & (1u << plane))) continue;
            const ClipVertex* in = polygon[src];
            ClipVertex* out = polygon[src ^ 1];
            int n = 0;
            for (int i = 0; i < count; ++i) {
                const ClipVertex& a = in[i];
                const ClipVertex& b = in[(i + 1) % count];
                float da = planeDistance(plane, a.p, vp_.guardX, vp_.guardY);
                float db = planeDistance(plane, b.p, vp_.guardX, vp_.guardY);
                if (da >= 0) out[n++] = a;
                if ((da >= 0) != (db >= 0)) {
                    // Interpolate from the inside vertex so the result is independent of the
                    // edge's direction (shared edges of neighbours clip to the same point).
                    const ClipVertex& inside = da >= 0 ? a : b;
                    const ClipVertex& outside = da >= 0 ? b : a;
                    float di = da >= 0 ? da : db, dout = da >= 0 ? db : da;
                    float t = di / (di - dout);
                    ClipVertex& c = out[n++];
                    c = {inside.p + (outside.p - inside.p) * t, -1};
                    snapToPlane(plane, c.p, vp_.guardX, vp_.guardY);
                }
            }
            count = n;
            src ^= 1;
        }
        if (count < 3) return;
        const ClipVertex* poly = polygon[src];
        // The original triangle's homogeneous barycentric planes, shared by the fan.
        ClipBarycentrics homogeneous;
        {
            double h[3][3];
            for (int k = 0; k < 3; ++k) {
                const double X = v[k].x, Y = v[k].y, W = v[k].w;
                h[k][0] = (X + W) * double(vp_.halfW);
                h[k][1] = (W - Y) * double(vp_.halfH);
                h[k][2] = W;
            }
            double largest = 0;
            for (int k = 0; k < 3; ++k) {
                const double* p1 = h[(k + 1) % 3];
                const double* p2 = h[(k + 2) % 3];
                homogeneous.a[k] = p1[1] * p2[2] - p1[2] * p2[1];
                homogeneous.b[k] = p1[2] * p2[0] - p1[0] * p2[2];
                homogeneous.c[k] = p1[0] * p2[1] - p1[1] * p2[0];
                largest = std::max({largest, std::abs(homogeneous.a[k]), std::abs(homogeneous.b[k]),
                                    std::abs(homogeneous.c[k])});
            }
            if (!(largest > 0) || !std::isfinite(largest)) return;  // the plane holds the eye
            for (int k = 0; k < 3; ++k) {  // the scale cancels in u_k / Σu; keep it near 1
                homogeneous.a[k] /= largest;
                homogeneous.b[k] /= largest;
                homogeneous.c[k] /= largest;
            }
        }
        ScreenVertex projected[12];
        for (int i = 0; i < count; ++i)
            projected[i] = poly[i].source >= 0 ? screen[poly[i].source] : project(poly[i].p, vp_);
        for (int i = 1; i + 1 < count; ++i) {
            ScreenVertex tri[3] = {projected[0], projected[i], projected[i + 1]};
            auto clipIndex = uint32_t(batch_.clipBarycentrics.size());
            if (setup(tri, cull, drawId, primitiveId, idx, clipIndex))
                batch_.clipBarycentrics.push_back(homogeneous);
        }
    }

    // Culls and sets up one projected triangle inside the guard band; bins it. Returns false
    // when it covers no pixel centre or is culled.
    bool setup(const ScreenVertex v[3], CullMode cull, uint32_t drawId, uint32_t primitiveId,
               const uint32_t idx[3], uint32_t clipIndex) {
        const int32_t X[3] = {v[0].x, v[1].x, v[2].x}, Y[3] = {v[0].y, v[1].y, v[2].y};
        const int64_t area2 =
            int64_t(X[1] - X[0]) * (Y[2] - Y[0]) - int64_t(Y[1] - Y[0]) * (X[2] - X[0]);
        if (area2 == 0) return false;
        // Screen y points down, so a counter-clockwise (front) triangle has negative area here.
        const bool front = area2 < 0;
        if ((cull == CullMode::Back && !front) || (cull == CullMode::Front && front)) return false;

        // Pixel centres inside the snapped bounding box: i·256 + 128 ∈ [min, max].
        constexpr int kHalf = kSubpixelScale / 2;
        int minX = (std::min({X[0], X[1], X[2]}) - kHalf + kSubpixelScale - 1) >> kSubpixelBits;
        int minY = (std::min({Y[0], Y[1], Y[2]}) - kHalf + kSubpixelScale - 1) >> kSubpixelBits;
        int maxX = (std::max({X[0], X[1], X[2]}) - kHalf) >> kSubpixelBits;
        int maxY = (std::max({Y[0], Y[1], Y[2]}) - kHalf) >> kSubpixelBits;
        minX = std::max(minX, 0);
        minY = std::max(minY, 0);
        maxX = std::min(maxX, vp_.width - 1);
        maxY = std::min(maxY, vp_.height - 1);
        if (minX > maxX || minY > maxY) return false;

        // Written in place (TriangleSetup's constructor leaves it uninitialised): every field
        // is set below.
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
        // In float: |area2| < 2^47 converts with a relative error of 2^-24, far below what
        // the interpolated attributes can resolve.
        const float scale = float(kSubpixelScale) / float(area2 < 0 ? -area2 : area2);
        t.x0 = float(X[0]) * (1.0f / float(kSubpixelScale));
        t.y0 = float(Y[0]) * (1.0f / float(kSubpixelScale));
        t.l1dx = float(t.edgeA[1]) * scale;
        t.l1dy = float(t.edgeB[1]) * scale;
        t.l2dx = float(t.edgeA[2]) * scale;
        t.l2dy = float(t.edgeB[2]) * scale;
        t.z0 = v[0].z;
        t.zdx = (v[1].z - v[0].z) * t.l1dx + (v[2].z - v[0].z) * t.l2dx;
        t.zdy = (v[1].z - v[0].z) * t.l1dy + (v[2].z - v[0].z) * t.l2dy;
        for (int k = 0; k < 3; ++k) t.invW[k] = v[k].invW;
        t.drawId = drawId;
        t.primitiveId = primitiveId;
        for (int k = 0; k < 3; ++k) t.vertices[k] = idx[k];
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
    const Viewport& vp_;
    int tilesX_;
};

// Projects 16 vertices [base, base + 16) of cv into sv (arrays padded to whole packs).
void projectPack(const ClipVertices& cv, size_t base, const Viewport& vp, ScreenVertices& sv) {
    const size_t n = cv.size();
    auto lane = [&](const AlignedVector<float>& a) {
        if (base + simd::kLanes <= n) return simd::load(a.data() + base);  // whole pack
        return FloatL([&](auto i) { return a[std::min(base + size_t(i), n - 1)]; });
    };
    const FloatL x = lane(cv.x), y = lane(cv.y), z = lane(cv.z), w = lane(cv.w);
    // Outcodes: view frustum in bits 0–5, guard band in bits 8–13, not finite in bit 15.
    IntL code(0);
    for (int plane = 0; plane < 6; ++plane) {
        const MaskL outside = !(planeDistance(plane, x, y, z, w, 1.0f, 1.0f) >= 0.0f);
        code = simd::select(simd::toIntMask(outside), code | (1 << plane), code);
        const MaskL outsideGuard =
            !(planeDistance(plane, x, y, z, w, vp.guardX, vp.guardY) >= 0.0f);
        code = simd::select(simd::toIntMask(outsideGuard), code | (1 << (plane + 8)), code);
    }
    const MaskL finite = simd::abs(x) <= 3.0e38f && simd::abs(y) <= 3.0e38f &&
                         simd::abs(z) <= 3.0e38f && simd::abs(w) <= 3.0e38f;
    code = simd::select(simd::toIntMask(!finite), code | int(kNotFinite), code);
    // Screen position, only meaningful inside the guard band; the same operations as project().
    const MaskL inside = simd::toMask((code & int(kOutsideGuard | kNotFinite)) == 0);
    const FloatL safeW = simd::select(inside, w, FloatL(1.0f));
    const FloatL invW = 1.0f / safeW;
    const FloatL px = simd::fma(x, invW, FloatL(1.0f)) * vp.halfW * float(kSubpixelScale);
    const FloatL py = simd::fma(-y, invW, FloatL(1.0f)) * vp.halfH * float(kSubpixelScale);
    const FloatL wz = simd::fma(0.5f * z, invW, FloatL(0.5f));
    const IntL sx = simd::toInt(simd::select(inside, simd::nearbyint(px), FloatL(0.0f)));
    const IntL sy = simd::toInt(simd::select(inside, simd::nearbyint(py), FloatL(0.0f)));
    simd::store(sx, sv.x.data() + base);
    simd::store(sy, sv.y.data() + base);
    simd::store(wz, sv.z.data() + base);
    simd::store(invW, sv.invW.data() + base);
    for (int i = 0; i < simd::kLanes; ++i) sv.outcode[base + size_t(i)] = uint16_t(code[i]);
}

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

void projectVertices(const ThreadPool& pool, std::span<const DrawCall> draws, int width, int height,
                     BinnedGeometry& out) {
    out.width = width;
    out.height = height;
    out.tilesX = (width + kTileSize - 1) / kTileSize;
    out.tilesY = (height + kTileSize - 1) / kTileSize;
    if (out.screen.size() < draws.size()) out.screen.resize(draws.size());
    const Viewport vp(width, height);
    // The draws' packs end to end (packEnd[d]: the end of draw d's), projected in one parallel
    // loop: per draw, a scene of many small objects would run serially.
    std::vector<size_t> packEnd(draws.size());
    size_t total = 0;
    for (size_t d = 0; d < draws.size(); ++d) {
        const size_t packs = (draws[d].vertices->size() + simd::kLanes - 1) / simd::kLanes;
        const size_t padded = packs * simd::kLanes;
        ScreenVertices& sv = out.screen[d];
        sv.x.resize(padded);
        sv.y.resize(padded);
        sv.z.resize(padded);
        sv.invW.resize(padded);
        sv.outcode.resize(padded);
        packEnd[d] = total += packs;
    }
    pool.parallelFor(int64_t(total), 256, [&](int64_t begin, int64_t end) {
        size_t d = size_t(std::upper_bound(packEnd.begin(), packEnd.end(), size_t(begin)) -
                          packEnd.begin());
        for (size_t p = size_t(begin); p < size_t(end); ++p) {
            while (p >= packEnd[d]) ++d;
            const size_t first = d == 0 ? 0 : packEnd[d - 1];
            projectPack(*draws[d].vertices, (p - first) * simd::kLanes, vp, out.screen[d]);
        }
    });
}

void setupAndBin(const ThreadPool& pool, std::span<const DrawCall> draws, int width, int height,
                 BinnedGeometry& out) {
    projectVertices(pool, draws, width, height, out);
    setupAndBinRange(pool, draws, 0, totalTriangles(draws), out);
}

void setupAndBinRange(const ThreadPool& pool, std::span<const DrawCall> draws, size_t firstTriangle,
                      size_t endTriangle, BinnedGeometry& out) {
    const int tileCount = out.tilesX * out.tilesY;
    const Viewport vp(out.width, out.height);

    // Global triangle numbering: draw d owns [drawStart[d], drawStart[d + 1]).
    std::vector<size_t> drawStart(draws.size() + 1, 0);
    for (size_t d = 0; d < draws.size(); ++d)
        drawStart[d + 1] = drawStart[d] + draws[d].indices.size() / 3;
    const size_t total = std::min(drawStart.back(), endTriangle);
    out.batchCount =
        total > firstTriangle ? (total - firstTriangle + kBatchSize - 1) / kBatchSize : 0;
    if (out.batches.size() < out.batchCount) out.batches.resize(out.batchCount);

    pool.parallelFor(int64_t(out.batchCount), 1, [&](int64_t begin, int64_t end) {
        for (int64_t b = begin; b < end; ++b) {
            Batch& batch = out.batches[size_t(b)];
            batch.setups.clear();
            batch.clipBarycentrics.clear();
            batch.pairTile.clear();
            batch.pairTriangle.clear();
            batch.trianglesIn = batch.trianglesSetUp = 0;
            BatchBuilder builder(batch, vp, out.tilesX);

            size_t first = firstTriangle + size_t(b) * kBatchSize;
            size_t last = std::min(total, first + kBatchSize);
            size_t d = size_t(std::upper_bound(drawStart.begin(), drawStart.end(), first) -
                              drawStart.begin()) -
                       1;
            for (size_t g = first; g < last; ++d) {
                const DrawCall& draw = draws[d];
                const ClipVertices& cv = *draw.vertices;
                const ScreenVertices& sv = out.screen[d];
                size_t localEnd = std::min(last, drawStart[d + 1]) - drawStart[d];
                for (size_t t = g - drawStart[d]; t < localEnd; ++t, ++g)
                    builder.addTriangle(cv, sv, draw.indices.data() + 3 * t, draw.cull, draw.drawId,
                                        uint32_t(t));
            }
            sortBins(batch, tileCount);
        }
    });
}

}  // namespace lucerna::raster
