// Forward+ (tiled forward shading): a depth pre-pass, lights culled per 16×16 tile against the
// tile's frustum and depth range, then one shading pass that reads the tile's list
// (forward_plus.cpp has the technique's doc block).
#pragma once

#include <span>
#include <vector>

#include "pipelines/light_culling.h"
#include "pipelines/pipeline_context.h"

namespace lucerna::pipelines {

// A fragment pack's lights: the list of its 16×16 tile (a 4×4 pack never straddles one).
// Lists are contiguous copies of the lights, `cellsPerTile` per tile; `cell` picks the opaque
// (0) or the transparent (1) list.
struct TileLightLists {
    const shading::PreparedLight* lights = nullptr;
    const uint32_t* offsets = nullptr;
    int tilesX = 0;
    int cellsPerTile = 1;
    int cell = 0;

    template <class Fn>
    void forEach(const raster::Fragments& f, Fn&& fn) const {
        const size_t c =
            (size_t(f.y / 16) * size_t(tilesX) + size_t(f.x / 16)) * size_t(cellsPerTile) +
            size_t(cell);
        fn(std::span<const shading::PreparedLight>(lights + offsets[c],
                                                   offsets[c + 1] - offsets[c]),
           f.active);
    }
};

class ForwardPlusPipeline {
public:
    static constexpr int kTileSize = 16;  // pixels per tile side (Harada et al.)

    void render(PipelineContext& frame);

    // The culling pass: tile depth bounds from fb's depth (after the pre-pass), the tiles' cells,
    // the light lists and their copies. With `transparentLists`, also the lists for transparent
    // geometry (from the near plane to the tile's farthest opaque depth, or the far plane where
    // the tile shows background). Public for the tests.
    void cull(const ThreadPool& pool, std::span<const shading::PreparedLight> lights,
              const CullingView& view, const raster::Framebuffer& fb, bool transparentLists);

    int tilesX() const { return tilesX_; }
    int tilesY() const { return tilesY_; }
    // Indices into the light array of the last cull (its order is the list's order).
    std::span<const uint32_t> opaqueIndices(int tx, int ty) const;
    std::span<const uint32_t> transparentIndices(int tx, int ty) const;  // empty if not built
    std::span<const shading::PreparedLight> opaqueLights(int tx, int ty) const;
    const TileDepth& tileDepth(int tx, int ty) const;
    // Bytes of the lists (indices, offsets and the light copies) and of the culling's scratch.
    size_t listBytes() const;
    size_t scratchBytes() const;
    TileLightLists selector(int cell) const;

private:
    size_t cellIndex(int tx, int ty, int k) const {
        return (size_t(ty) * size_t(tilesX_) + size_t(tx)) * size_t(cellsPerTile_) + size_t(k);
    }

    LightAssigner assigner_;
    std::vector<TileDepth> depths_;
    std::vector<FrustumCell> cells_;
    LightGrid grid_;
    std::vector<shading::PreparedLight> copies_;  // grid_.indices resolved, list by list
    int tilesX_ = 0, tilesY_ = 0, cellsPerTile_ = 1;
};

}  // namespace lucerna::pipelines
