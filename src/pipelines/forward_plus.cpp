// Forward+ (tiled forward shading). `--pipeline forward-plus`.
//
// Source: T. Harada, J. McKee, J. C. Yang, "Forward+: Bringing Deferred Lighting to the Next
// Level", Eurographics 2012 short paper (§2: depth pre-pass, light culling per 16×16 tile
// against a frustum bounded by the tile's min/max depth, shading that reads the tile's list);
// the 2.5D and transparent-list refinements follow the AMD "Forward+" demo's layout (one list
// for opaque geometry, one with no near bound for transparent geometry).
//
// Passes (the names in FrameStats::passes):
//   depth prepass  the opaque objects, depth only (the raster's DepthOnlyProgram);
//   culling        per 16×16 tile the minimum and maximum window depth of the covered pixels
//                  (parallel over 64×64 raster tiles), then light culling (LightAssigner,
//                  light_culling.h: the light's screen rectangle, 64×64 groups, tiles; spheres
//                  against the four side planes, the depth range and the corners' box, cones
//                  against the box's sphere), then each list copied out as a contiguous array
//                  of PreparedLight in the order of ShadingContext::lights (the kernel reads a
//                  span; the order makes the sums those of forward);
//   lighting       each pixel's visible fragment shading with its tile's list
//                  (TileLightLists): every visible pixel is shaded once, in packed calls
//                  (PassState::packFragments: the lanes of several small triangles in one
//                  16-lane pack). The pre-pass kept which triangle each pixel shows, so the
//                  triangles are not walked again (pipeline_context.h, shadeVisible); with
//                  --rasterize-twice the opaque objects are rasterized again with depth test
//                  EQUAL and no depth writes, as a GPU runs it, for the same image;
//   transparent    the transparent objects, far to near, blended, with the transparent lists.
// A tile with no covered pixel gets an empty opaque list. Directional and infinite-range lights
// are in every list. The opaque list of a tile spans [min, max] of its depths; the transparent
// list spans [near plane, max] (or up to the far plane where the tile shows background), since
// transparent surfaces lie anywhere in front of the opaque ones.
//
// Debug view `light-heatmap`: the opaque list's length per tile, heatmapColor() (log ramp black
// → blue → green → yellow → red → white, white at kHeatmapMax = 256 lights or more).
//
// Cost: one raster pass (two with --rasterize-twice) over one set-up of the geometry; culling
// about (lights × tiles each covers) cheap tests; the shading is (visible pixels) × (lights of
// the tile), the lights beyond reach of a 4×4 pack skipped per group of four by the kernel's
// range test. Memory: 4 bytes per (tile, light) pair
// for the indices plus sizeof(PreparedLight) (128 bytes) per pair for the copies, 3,600 tiles at
// 1280×720 (FrameStats::memory "light lists").
//
// Artifacts: none in the image (the lists are conservative and the kernel is exactly 0 beyond
// a light's reach, so the image equals forward's within float rounding). Cost artifact: a tile
// with a depth discontinuity (an edge in front of a far wall) has a long depth range, so it
// collects the lights of everything in between (clustered shading, clustered.cpp, avoids it).
#include "pipelines/forward_plus.h"

#include "core/timer.h"

namespace lucerna::pipelines {

void ForwardPlusPipeline::cull(const ThreadPool& pool,
                               std::span<const shading::PreparedLight> lights,
                               const CullingView& view, const raster::Framebuffer& fb,
                               bool transparentLists) {
    // Tile depth bounds.
    tileDepths(pool, fb, kTileSize, depths_);
    tilesX_ = (fb.width() + kTileSize - 1) / kTileSize;
    tilesY_ = (fb.height() + kTileSize - 1) / kTileSize;
    cellsPerTile_ = transparentLists ? 2 : 1;

    // The tiles' cells: opaque [min, max]; transparent [near plane, max or far plane].
    float nearLo, farHi;
    view.viewDepthRange(0.0, 1.0, nearLo, farHi);
    cells_.resize(size_t(tilesX_) * size_t(tilesY_) * size_t(cellsPerTile_));
    pool.parallelFor(int64_t(tilesX_) * tilesY_, 64, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
            const int tx = int(t % tilesX_), ty = int(t / tilesX_);
            const int px0 = tx * kTileSize, py0 = ty * kTileSize;
            const int px1 = std::min(px0 + kTileSize, fb.width());
            const int py1 = std::min(py0 + kTileSize, fb.height());
            const TileDepth& d = depths_[size_t(t)];
            float lo = 1, hi = 0;  // empty
            if (d.covered()) view.viewDepthRange(d.min, d.max, lo, hi);
            cells_[cellIndex(tx, ty, 0)] = frustumCell(view, px0, py0, px1, py1, lo, hi);
            if (transparentLists) {
                const float far = d.covered() && !d.background ? hi : farHi;
                cells_[cellIndex(tx, ty, 1)] = frustumCell(view, px0, py0, px1, py1, nearLo, far);
            }
        }
    });

    // Light lists, then their copies.
    const CellLayout layout{kTileSize, tilesX_, tilesY_, cellsPerTile_};
    assigner_.assign(pool, lights, view, layout, cells_, grid_);
    copies_.resize(grid_.indices.size());
    pool.parallelFor(int64_t(copies_.size()), 4096, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) copies_[size_t(i)] = lights[grid_.indices[size_t(i)]];
    });
}

void ForwardPlusPipeline::render(PipelineContext& frame) {
    raster::Framebuffer& fb = frame.framebuffer;
    const bool heatmap = frame.settings.view == DebugView::LightHeatmap;
    const raster::RetainedPass prepass =
        depthPrepass(frame, "depth prepass", frame.opaque, heatmap);

    Timer cullTimer;
    const CullingView view(frame.clipFromView, frame.viewFromWorld, fb.width(), fb.height());
    cull(frame.pool, frame.shading.lights, view, fb, !frame.transparent.empty() && !heatmap);
    frame.log.add("culling", cullTimer.elapsedMs());
    frame.log.lightLists(grid_.stats("tile", 0, size_t(cellsPerTile_)));
    frame.log.memory.emplace_back("light lists", listBytes());
    frame.log.memory.emplace_back("light culling scratch", scratchBytes());

    if (heatmap) {
        Timer heatTimer;
        writeHeatmap(frame.pool, fb, [&](int x, int y, float) {
            return int(opaqueIndices(x / kTileSize, y / kTileSize).size());
        });
        frame.log.add("heatmap", heatTimer.elapsedMs());
        return;
    }

    const TileLightLists opaque = selector(0);
    withLitProgram(frame, opaque, [&](const auto& program) {
        shadeVisible(frame, prepass, "lighting", frame.opaque, program);
    });
    if (!frame.transparent.empty()) {
        const TileLightLists transparent = selector(1);
        withLitProgram(frame, transparent, [&](const auto& program) {
            frame.pass("transparent", frame.transparent, blendedState(), program);
        });
    }
}

std::span<const uint32_t> ForwardPlusPipeline::opaqueIndices(int tx, int ty) const {
    return grid_.cell(cellIndex(tx, ty, 0));
}

std::span<const uint32_t> ForwardPlusPipeline::transparentIndices(int tx, int ty) const {
    if (cellsPerTile_ < 2) return {};
    return grid_.cell(cellIndex(tx, ty, 1));
}

std::span<const shading::PreparedLight> ForwardPlusPipeline::opaqueLights(int tx, int ty) const {
    const size_t c = cellIndex(tx, ty, 0);
    return {copies_.data() + grid_.offsets[c], grid_.offsets[c + 1] - grid_.offsets[c]};
}

const TileDepth& ForwardPlusPipeline::tileDepth(int tx, int ty) const {
    return depths_[size_t(ty) * size_t(tilesX_) + size_t(tx)];
}

size_t ForwardPlusPipeline::listBytes() const {
    return grid_.bytes() + copies_.capacity() * sizeof(shading::PreparedLight);
}

size_t ForwardPlusPipeline::scratchBytes() const {
    return assigner_.scratchBytes() + cells_.capacity() * sizeof(FrustumCell) +
           depths_.capacity() * sizeof(TileDepth);
}

TileLightLists ForwardPlusPipeline::selector(int cell) const {
    return {copies_.data(), grid_.offsets.data(), tilesX_, cellsPerTile_, cell};
}

}  // namespace lucerna::pipelines
