// Light culling for the tiled and clustered pipelines: which lights can
// reach the points of a screen tile (Forward+) or of a cluster (clustered), conservatively (a
// light that reaches a pixel is never missing from its list) and tightly. light_culling.cpp has
// the doc block of the tests; forward_plus.cpp and clustered.cpp use them.
//
// The objects, in the order a frame uses them:
//   CullingView   the camera's projection and viewport: window depth ↔ view depth, the view-
//                 space point on a pixel's ray, the plane through a column or row of pixel edges
//   CullLight     a PreparedLight in view space: its range sphere (radius widened by the float
//                 margin) and, for spots, its cone (half-angle widened likewise)
//   FrustumCell   a region of view space: a pixel rectangle's frustum between two view depths,
//                 with its four side planes, its corners' bounding box and that box's sphere
//   TileDepth     the window-depth bounds of the covered pixels of a screen tile (Forward+)
//   LightAssigner bins lights to the cells of a grid of tiles, coarse to fine (the light's
//                 screen rectangle, then 64×64 groups of tiles, then tiles): a LightGrid of
//                 light indices per cell, in the order of the light array
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/parallel.h"
#include "math/bounds.h"
#include "math/transform.h"
#include "raster/framebuffer.h"
#include "shading/illumination.h"

namespace lucerna::pipelines {

// Float margins of the culling (see light_culling.cpp for their derivation). Window depth: the
// raster interpolates depth in float (plane equations over up to the guard band), so a stored
// depth may differ from the window depth of the fragment's interpolated world point by a few
// hundred ulp near 1 for badly conditioned triangles; 1e-5 covers ~170 ulp at 1.
inline constexpr double kWindowDepthMargin = 1e-5;
inline constexpr float kRelativeMargin = 1e-5f;  // view depths, radii: relative widening

// The camera's projection (OpenGL conventions, the matrices Camera::clipFromView builds:
// perspective or orthographic, possibly off-centre) and the viewport. Throws Error for a matrix
// that mixes x and y or whose w depends on x or y (not a camera projection).
class CullingView {
public:
    CullingView(const Mat4f& clipFromView, const Mat4f& viewFromWorld, int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    bool orthographic() const { return orthographic_; }
    // A perspective projection through the eye (w = −z, no translation of x or y): the kind
    // Camera builds, for which tileRect uses the sphere's tangent planes.
    bool centralProjection() const { return central_; }
    const Mat4f& viewFromWorld() const { return viewFromWorld_; }
    // View depth = −z_view (positive in front of a perspective camera) of the near and far planes.
    double nearDepth() const { return near_; }
    double farDepth() const { return far_; }
    // The projection's depth mapping and its exact inverse (window depth in [0, 1] on screen).
    double viewDepth(double windowDepth) const;
    double windowDepth(double viewDepth) const;
    // The view-depth interval [lo, hi] that holds every point whose stored window depth is in
    // [dmin, dmax]: widened by kWindowDepthMargin in window depth, clamped at the far plane, then
    // by kRelativeMargin.
    void viewDepthRange(double dmin, double dmax, float& lo, float& hi) const;
    // The view-space point at view depth `depth` on the ray through pixel position (px, py)
    // (pixels, y down; (0, 0) is the top-left corner of the image).
    Vec3f viewPoint(double px, double py, double depth) const;
    // Planes (n, d), |n| = 1, n·p + d ≥ 0 on the inside: the side of pixel column edge px where
    // x ≥ px (greater = true) or x ≤ px; of pixel row edge py where y ≥ py (below) or y ≤ py.
    Vec4f columnPlane(double px, bool greater) const;
    Vec4f rowPlane(double py, bool below) const;
    // Pixel x (y) of the projection of view-space point p, which must lie in front of the eye.
    double pixelX(Vec3f p) const;
    double pixelY(Vec3f p) const;

private:
    Mat4f clipFromView_, viewFromWorld_;
    int width_ = 1, height_ = 1;
    bool orthographic_ = false, central_ = false;
    double near_ = 0, far_ = 1;
};

// A light as the culling tests see it: in view space, widened by the float margins.
struct CullLight {
    bool everywhere = false;           // directional or infinite range: in every non-empty cell
    Vec3f center{0, 0, 0};             // view space
    float radius = 0;                  // range, widened
    float depthMin = 0, depthMax = 0;  // view-depth interval of the sphere
    // A cone outside which the light is exactly 0 (spot cones; one-sided Lambert emitters are
    // the half-space cone of 90°): apex at the centre, unit axis, half-angle α (widened).
    bool cone = false;
    Vec3f axis{0, 0, -1};
    float cosAngle = -1, sinAngle = 0;
};
CullLight cullLight(const shading::PreparedLight& light, const CullingView& view);

// The frustum of the pixel rectangle [px0, px1) × [py0, py1) between view depths depthMin and
// depthMax. Empty (nothing is assigned to it) when depthMin > depthMax.
struct FrustumCell {
    Vec4f planes[4];  // left, right, top, bottom: n·p + d ≥ 0 inside
    float depthMin = 1, depthMax = 0;
    Bounds3f box;  // of the eight corners
    Vec3f sphereCenter{0, 0, 0};
    float sphereRadius = 0;  // of the box
    bool empty() const { return !(depthMin <= depthMax); }
};
FrustumCell frustumCell(const CullingView& view, int px0, int py0, int px1, int py1, float depthMin,
                        float depthMax);

// Conservative: false only if no point of the cell is inside the light's (widened) sphere and
// cone. What it tests: the view-depth intervals, the four side planes against the sphere, the
// sphere against the cell's box (kills most false positives at frustum corners), and for cones
// the cone against the box's sphere.
bool intersects(const CullLight& light, const FrustumCell& cell);
// Sufficient, not necessary: true if the light's sphere holds the cell's whole box and the
// light has no cone (then the light certainly reaches into a non-empty cell, so the fine tests
// can be skipped; an error here only ever adds a light).
bool contains(const CullLight& light, const FrustumCell& cell);

// The screen tiles (tileSize pixels) that the light's sphere can cover, inclusive, clamped to
// the grid; empty (x0 > x1) when the sphere lies wholly in front of the near plane or beyond
// the far plane. Perspective spheres wholly in front of the eye: the tangent planes' bounds
// (one pixel of margin); spheres that reach the eye plane: the bounding box of their part
// beyond the near plane, projected; orthographic: the box.
struct TileRect {
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
    bool empty() const { return x0 > x1 || y0 > y1; }
};
TileRect tileRect(const CullLight& light, const CullingView& view, int tileSize, int tilesX,
                  int tilesY);

// Window-depth bounds of the covered pixels (depth < 1) of one screen tile.
struct TileDepth {
    float min = 1, max = 0;   // min > max: no pixel covered
    bool background = false;  // some pixel of the tile is not covered (depth 1)
    bool covered() const { return min <= max; }
};
// Bounds of every tileSize × tileSize tile (16, 32 or 64), row-major, ceil(width/tileSize) ×
// ceil(height/tileSize), from the frame buffer's depth; parallel over 64×64 raster tiles.
void tileDepths(const ThreadPool& pool, const raster::Framebuffer& fb, int tileSize,
                std::vector<TileDepth>& out);

// Lights per cell of a frame's lists ("tile" for Forward+'s opaque lists, "cluster").
struct LightListStats {
    const char* cell = "";
    size_t cells = 0;
    double mean = 0;
    uint32_t max = 0;
};

// Light indices per cell, compressed rows: cell c holds indices[offsets[c] .. offsets[c + 1]).
struct LightGrid {
    std::vector<uint32_t> offsets{0};
    std::vector<uint32_t> indices;
    size_t cells() const { return offsets.size() - 1; }
    std::span<const uint32_t> cell(size_t c) const {
        return {indices.data() + offsets[c], offsets[c + 1] - offsets[c]};
    }
    size_t bytes() const { return (offsets.capacity() + indices.capacity()) * sizeof(uint32_t); }
    // Lights per cell over cells first, first + stride, ... (PassLog::lightLists).
    LightListStats stats(const char* cellName, size_t first = 0, size_t stride = 1) const {
        LightListStats s;
        s.cell = cellName;
        uint64_t total = 0;
        for (size_t c = first; c < cells(); c += stride) {
            const uint32_t n = offsets[c + 1] - offsets[c];
            total += n;
            s.max = std::max(s.max, n);
            ++s.cells;
        }
        s.mean = s.cells ? double(total) / double(s.cells) : 0.0;
        return s;
    }
};

// A grid of screen tiles with `cellsPerTile` cells each: cell k of tile t (row-major tiles) is
// cells[t·cellsPerTile + k]. tileSize divides 64.
struct CellLayout {
    int tileSize = 16;
    int tilesX = 0, tilesY = 0;
    int cellsPerTile = 1;
};

// Assigns lights to cells. Coarse to fine: (1) per light (parallel) its CullLight and tile
// rectangle; (2) lights binned to rows of 64×64-pixel groups of tiles, in light order; (3) per
// group row (parallel), per light, per group in its rectangle and per cell index k: the group's
// cell (the group's frustum over the depth range of its tiles' cells k) is tested first —
// rejected: skip its tiles; contained: every non-empty tile cell gets the light untested; else
// each non-empty tile cell is tested with intersects(). Each cell's list keeps the order of
// `lights`, so shading with it sums the lights in the order forward does. Buffers are kept from
// call to call.
class LightAssigner {
public:
    void assign(const ThreadPool& pool, std::span<const shading::PreparedLight> lights,
                const CullingView& view, const CellLayout& layout,
                std::span<const FrustumCell> cells, LightGrid& out);
    // The last call's lights in view space (tests).
    std::span<const CullLight> cullLights() const { return cull_; }
    size_t scratchBytes() const;

private:
    std::vector<CullLight> cull_;
    std::vector<TileRect> rects_;                   // in groups of 64×64 pixels
    std::vector<std::vector<uint32_t>> rowLights_;  // per group row: lights whose rect covers it
    std::vector<FrustumCell> groupCells_;
    std::vector<std::vector<uint32_t>> cellLists_;  // per cell, before compaction
};

// The light heat map (DebugView::LightHeatmap): a colour ramp black → blue → green → yellow →
// red → white over log2(1 + n)/log2(1 + kHeatmapMax), n lights; 0 is black, kHeatmapMax or
// more white.
inline constexpr int kHeatmapMax = 256;
Vec3f heatmapColor(int lights);

// Writes heatmapColor(count(x, y, depth)) to every pixel of the frame buffer's colour (alpha 1);
// count gets the pixel and its stored window depth and returns a light count. Parallel over
// raster tiles.
template <class Count>
void writeHeatmap(const ThreadPool& pool, raster::Framebuffer& fb, const Count& count) {
    pool.parallelFor(fb.tileCount(), 1, [&](int64_t begin, int64_t end) {
        for (int64_t tile = begin; tile < end; ++tile) {
            const int ox = int(tile % fb.tilesX()) * raster::kTileSize;
            const int oy = int(tile / fb.tilesX()) * raster::kTileSize;
            const float* depth = fb.depth(int(tile));
            float* planes[4] = {fb.color(int(tile), 0), fb.color(int(tile), 1),
                                fb.color(int(tile), 2), fb.color(int(tile), 3)};
            for (int y = 0; y < raster::kTileSize && oy + y < fb.height(); ++y)
                for (int x = 0; x < raster::kTileSize && ox + x < fb.width(); ++x) {
                    const int i = raster::tileOffset(x, y);
                    const Vec3f c = heatmapColor(count(ox + x, oy + y, depth[i]));
                    planes[0][i] = c.x, planes[1][i] = c.y, planes[2][i] = c.z, planes[3][i] = 1;
                }
        }
    });
}

}  // namespace lucerna::pipelines
