// Clustered shading (Olsson, Billeter, Assarsson 2012): lights assigned to clusters = 32×32
// screen tiles × exponential slices of view depth; each fragment shades with its cluster's list
// (clustered.cpp has the technique's doc block).
#pragma once

#include <limits>
#include <span>
#include <vector>

#include "pipelines/light_culling.h"
#include "pipelines/pipeline_context.h"

namespace lucerna::pipelines {

class ClusteredPipeline {
public:
    // Cluster columns nest in the raster's 64×64 tiles, so the raster's tile ownership (one
    // thread per tile at a time, raster/rasterizer.h) makes the per-raster-tile light cache
    // below race-free.
    static constexpr int kTileSize = 32;
    static constexpr int kSlices = 32;  // one bit each in a tile's occupancy mask
    static_assert(raster::kTileSize % kTileSize == 0);

    struct Options {
        // A depth pre-pass first, then shading with depth EQUAL: every visible pixel is shaded
        // once, and only the clusters that hold geometry get lights. On by default: see
        // clustered.cpp for the measurements.
        bool depthPrepass = true;
    } options;

    void render(PipelineContext& frame);

    // Slice boundaries and light assignment for the view; the lists of the last frame are
    // replaced. With `depth` (the frame buffer after the depth pre-pass) only the clusters that
    // can hold a fragment get lights: those with an opaque depth in them, and with
    // `transparentLists` also every cluster in front of the tile's farthest opaque depth (all of
    // a tile that shows background). Without it, every cluster. Public for the tests.
    void cull(const ThreadPool& pool, std::span<const shading::PreparedLight> lights,
              const CullingView& view, const raster::Framebuffer* depth = nullptr,
              bool transparentLists = true);

    int tilesX() const { return tilesX_; }
    int tilesY() const { return tilesY_; }
    // The slice of a stored window depth: the number of inner slice boundaries ≤ depth.
    int sliceOf(float windowDepth) const;
    size_t clusterOf(int px, int py, float windowDepth) const {
        return (size_t(py / kTileSize) * size_t(tilesX_) + size_t(px / kTileSize)) * kSlices +
               size_t(sliceOf(windowDepth));
    }
    // Window depth where slice s begins (s = 0: −inf; s = kSlices: +inf).
    float sliceBound(int s) const { return bounds_[size_t(s)]; }
    std::span<const uint32_t> clusterIndices(size_t cluster) const { return grid_.cell(cluster); }
    const FrustumCell& clusterCell(size_t cluster) const { return cells_[cluster]; }

    // The cluster's lights as one contiguous array (copied on first use in a frame into the
    // arena of its raster tile). Only the thread that owns that raster tile may call it.
    std::span<const shading::PreparedLight> gathered(size_t cluster);

    size_t listBytes() const;
    size_t scratchBytes() const;

private:
    struct CacheEntry {
        uint32_t stamp = 0, offset = 0, count = 0;
    };

    LightAssigner assigner_;
    // Per tile, bit s set when slice s may hold a fragment (the pre-pass's depths).
    void markOccupied(const ThreadPool& pool, const raster::Framebuffer& fb, bool transparent);

    std::vector<float> bounds_;       // kSlices + 1 window depths
    std::vector<uint32_t> occupied_;  // per tile
    std::vector<FrustumCell> cells_;
    LightGrid grid_;
    std::span<const shading::PreparedLight> lights_;
    std::vector<CacheEntry> cache_;                            // per cluster
    std::vector<std::vector<shading::PreparedLight>> arenas_;  // per raster tile
    uint32_t stamp_ = 0;
    int tilesX_ = 0, tilesY_ = 0, rasterTilesX_ = 0;
};

// A fragment pack's lights: per lane the cluster of its tile and depth slice. Lanes are grouped
// by slice (a 4×4 pack is in one tile) and fn is called once per slice present.
struct ClusterLightLists {
    ClusteredPipeline* clusters = nullptr;

    template <class Fn>
    void forEach(const raster::Fragments& f, Fn&& fn) const {
        using simd::FloatL;
        constexpr float kInf = std::numeric_limits<float>::infinity();
        const size_t tile =
            size_t(f.y / ClusteredPipeline::kTileSize) * size_t(clusters->tilesX()) +
            size_t(f.x / ClusteredPipeline::kTileSize);
        const size_t first = tile * ClusteredPipeline::kSlices;
        const float lo = simd::hmin(simd::select(f.active, f.depth, FloatL(kInf)));
        const float hi = simd::hmax(simd::select(f.active, f.depth, FloatL(-kInf)));
        const int s0 = clusters->sliceOf(lo), s1 = clusters->sliceOf(hi);
        if (s0 == s1) {
            fn(clusters->gathered(first + size_t(s0)), f.active);
            return;
        }
        for (int s = s0; s <= s1; ++s) {
            const simd::MaskL m = f.active && f.depth >= clusters->sliceBound(s) &&
                                  f.depth < clusters->sliceBound(s + 1);
            if (simd::any(m)) fn(clusters->gathered(first + size_t(s)), m);
        }
    }
};

}  // namespace lucerna::pipelines
