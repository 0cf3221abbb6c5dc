// What a scene and its settings need in memory, estimated from their sizes before the frame
// allocates anything, and the check of that estimate against the memory budget
// (core/memory_budget.h). Renderer::render calls checkMemoryBudget after validate().
//
// Counted, in bytes (padded tiles of 64×64 pixels where a buffer is tiled):
//  - the frame: the frame buffer (RGBA float + depth float + stencil byte, 21 per pixel), the
//    resolved image (16), its 8-bit encoding and PNG stream (12) and, for the deferred pipeline,
//    the G-buffer (4 per plane, up to 19 planes); the Forward+ and clustered pipelines' depth
//    pre-pass visibility (8 per pixel);
//  - shadow maps: per shadowed light 1 view (directional, spot up to 85°) or 6 cube faces
//    (point, wide spot, area; area lights under multimap: 6 faces per light sample at
//    multi_map_size), 4 bytes a texel, plus the 21-byte-per-texel raster target of one view;
//  - textures: their texels (4 bytes at 8 bits, 16 as float) and their mip chains
//    (MipTexture::chainBytes) when the view samples textures;
//  - meshes: the scene's attributes and indices, plus the vertex stage's clip-space (16) and
//    world-space position and normal (24) per vertex, its triangle lists (12 per triangle) and
//    the rasterizer's set-up wave (112 bytes per triangle, 65,536 triangles at most);
//  - light lists: one 4-byte index per light per 16×16 screen tile (Forward+) or per cluster
//    (clustered), an upper bound of the culled lists.
// Left out: the fixed process baseline (code, libraries, thread pool, allocator: 15 MiB for a
// 1×1 frame of builtin:cube) and Embree's BVH for ray-traced shadows (~64 bytes a triangle).
// Against peak RSS (/usr/bin/time -v) of `lucerna render builtin:NAME` at the scenes' own
// settings, estimate + 15 MiB is within 2 % for the five built-in scenes; the deferred
// pipeline's G-buffer is counted with all 19 planes (demo: 16 % over).
#pragma once

#include <string>
#include <vector>

#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna {

struct MemoryItem {
    std::string what;     // the field and its value: "render.width × render.height = 1280×720"
    std::string purpose;  // "the frame and its buffers"
    size_t bytes = 0;
};

struct MemoryEstimate {
    std::vector<MemoryItem> items;
    size_t total() const;
    const MemoryItem* largest() const;
};

MemoryEstimate estimateMemory(const Scene& scene, const RenderSettings& settings);

// Throws Error naming the largest item's field, its estimate, the total and the budget when
// the total exceeds memory::budget().
void checkMemoryBudget(const Scene& scene, const RenderSettings& settings);

}  // namespace lucerna
