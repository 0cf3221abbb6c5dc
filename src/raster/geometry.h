// Geometry stage of the sort-middle rasterizer (DESIGN §3, llvmpipe's lp_setup): clip in
// homogeneous space, cull, set up fixed-point edge equations and interpolation planes, and bin
// every triangle into the 64×64 screen tiles its bounding box touches.
//
// The triangle sequence (draw by draw, triangle by triangle) is cut into batches of
// kBatchSize triangles. Batches run in parallel; each keeps its setups and its bins in
// submission order, and the raster stage visits a tile's batches in order, so every pixel sees
// its triangles in submission order whatever the thread count.
//
// Fixed point: vertices snap to 1/256 pixel (8 sub-pixel bits). Edge functions are exact
// integers; coverage uses the top-left fill rule (D3D/OpenGL) at pixel centres (x+0.5, y+0.5).
// The guard band (kGuardBand pixels beyond each side) keeps every coordinate difference below
// 2^23 sub-pixel units, so a tile's edge values fit in 32 bits; triangles reaching beyond it
// are clipped, as are those crossing the near or far plane.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/parallel.h"
#include "raster/block.h"
#include "raster/vertex_transform.h"

namespace lucerna::raster {

enum class CullMode { None, Back, Front };

struct DrawCall {
    const ClipVertices* vertices = nullptr;  // clip-space positions of the mesh's vertices
    std::span<const uint32_t> indices;       // three per triangle, counter-clockwise = front
    CullMode cull = CullMode::Back;
    uint32_t drawId = 0;  // handed back to the fragment program (e.g. the object index)
};

inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;
inline constexpr int kGuardBand = 8000;  // pixels beyond each viewport side before clipping
inline constexpr int kBatchSize = 4096;  // triangles per geometry batch
inline constexpr uint32_t kNotClipped = 0xffffffffu;

// One triangle ready for the raster stage (136 bytes). What the shading reads comes first, in
// 76 bytes (at most two cache lines, the two that packed shading prefetches: shadingEnd), then
// what only the walk reads.
struct TriangleSetup {
    // Left uninitialised: the set-up writes every field in place in its batch's array
    // (value-initialising first cost a rep stos per triangle, building a local and copying it a
    // memcpy call).
    TriangleSetup() {}
    // Interpolation in float, relative to vertex 0 at (x0, y0) pixels: screen-space
    // barycentrics λ1 = l1dx·dx + l1dy·dy, λ2 likewise; window depth z = z0 + zdx·dx + zdy·dy.
    float x0, y0;
    float l1dx, l1dy, l2dx, l2dy;
    float z0, zdx, zdy;
    float invW[3];         // 1/w of the (possibly clipped) vertices
    uint32_t drawId;       // DrawCall::drawId
    uint32_t primitiveId;  // triangle index within the draw call
    uint32_t vertices[3];  // its vertex indices (DrawCall::indices[3·primitiveId + k]): the
                           // shading reads the attributes without the index buffer
    uint32_t clipIndex;    // kNotClipped, or an index into Batch::clipBarycentrics
    uint32_t frontFacing;  // 1 when counter-clockwise on screen (the front side is seen)
    // Inclusive pixel bounding box, clamped to the viewport.
    int16_t minX, minY, maxX, maxY;
    // Coverage: E_e(i, j) = edgeA[e]·i + edgeB[e]·j + edgeC[e] ≥ 0 at pixel (i, j) for the
    // three edges, with the fill rule's bias folded into edgeC. Edge e is opposite vertex e.
    int32_t edgeA[3], edgeB[3];
    int64_t edgeC[3];

    // The last byte of the shading's fields.
    const void* shadingEnd() const { return reinterpret_cast<const char*>(&frontFacing) + 3; }
};
static_assert(offsetof(TriangleSetup, frontFacing) + 4 == 76);

// For a triangle made by clipping: perspective-correct barycentrics over the ORIGINAL triangle,
// by homogeneous rasterization (M. Olano, T. Greer, "Triangle Scan Conversion using 2D
// Homogeneous Coordinates", Graphics Hardware 1997). With h_k = ((X_k + W_k)·W/2, (W_k − Y_k)·H/2,
// W_k) the original vertex k in 2D homogeneous pixel coordinates, the point of the triangle seen
// through pixel position (x, y) has barycentrics b_k = u_k / (u_0 + u_1 + u_2) with
// u_k = (h_{k+1} × h_{k+2})·(x, y, 1), linear in (x, y). The planes are computed in double from
// the unclipped, unsnapped vertices and evaluated in double at each block, so the barycentrics are
// exact to float rounding however long the triangle and however far its vertices lie beyond the
// near plane or the guard band (interpolating over the clipped, snapped sub-triangle and mapping
// back instead amplified the sub-pixel snap by the triangle's 1/w range: the shaded point strayed
// pixels from its pixel on long floor triangles cut by the near plane).
struct ClipBarycentrics {
    double a[3], b[3], c[3];  // u_k(x, y) = a_k·x + b_k·y + c_k, (x, y) in pixels
};

// Per-vertex screen data of one draw for one viewport, computed in SIMD before set-up so that
// a triangle's set-up does no division: snapped position (1/256 pixel), window depth, 1/w,
// and the outcode (bits 0–5: outside a view-frustum plane — near, far, left, right, bottom,
// top; bits 8–13: outside the same planes pushed out by the guard band; bit 15: not finite).
// Arrays are padded to a multiple of the lane count.
struct ScreenVertices {
    AlignedVector<int32_t> x, y;
    AlignedVector<float> z, invW;
    AlignedVector<uint16_t> outcode;
};

inline constexpr uint16_t kOutsideGuard = 0x3f00;
inline constexpr uint16_t kNotFinite = 0x8000;

// Aligned to two cache lines: threads fill neighbouring batches at once (no false sharing).
struct alignas(128) Batch {
    std::vector<TriangleSetup> setups;
    std::vector<ClipBarycentrics> clipBarycentrics;
    // Bins: for tile t, setups[binTriangles[binStart[t] .. binStart[t + 1])] in order.
    std::vector<uint32_t> binStart;
    std::vector<uint32_t> binTriangles;
    size_t trianglesIn = 0;
    size_t trianglesSetUp = 0;

    // Scratch for binning (tile of each (tile, triangle) pair), kept to reuse its capacity.
    std::vector<uint32_t> pairTile, pairTriangle;
};

struct GeometryStats {
    size_t trianglesIn = 0;
    size_t trianglesSetUp = 0;  // after culling, clipping and zero-coverage rejection
};

// The binned triangles of one pass. Reused from pass to pass to keep its allocations.
class BinnedGeometry {
public:
    int width = 0, height = 0, tilesX = 0, tilesY = 0;
    std::vector<ScreenVertices> screen;  // one per draw call, from projectVertices
    std::vector<Batch> batches;
    size_t batchCount = 0;  // batches in use (the vector may hold more, for reuse)

    GeometryStats stats() const;
};

// Projects every draw's vertices for a width × height viewport into out.screen.
void projectVertices(const ThreadPool& pool, std::span<const DrawCall> draws, int width, int height,
                     BinnedGeometry& out);
// Clips, culls, sets up and bins the triangles [firstTriangle, endTriangle) of the draws'
// sequence, whose vertices projectVertices has projected into out.screen. firstTriangle must
// be a multiple of kBatchSize, so batches never depend on how a pass is cut into waves.
void setupAndBinRange(const ThreadPool& pool, std::span<const DrawCall> draws, size_t firstTriangle,
                      size_t endTriangle, BinnedGeometry& out);
// Both, for all triangles.
void setupAndBin(const ThreadPool& pool, std::span<const DrawCall> draws, int width, int height,
                 BinnedGeometry& out);
size_t totalTriangles(std::span<const DrawCall> draws);

}  // namespace lucerna::raster
