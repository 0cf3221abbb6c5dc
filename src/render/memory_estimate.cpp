#include "render/memory_estimate.h"

#include <algorithm>
#include <variant>

#include "core/error.h"
#include "core/memory_budget.h"
#include "raster/block.h"
#include "scene/debug_view.h"
#include "shading/texture_sampler.h"

namespace lucerna {

namespace {

using memory::add;
using memory::mul;

// Pixels of a width × height buffer in whole 64×64 tiles.
size_t tiledPixels(int width, int height) {
    const size_t tx = size_t(width + raster::kTileSize - 1) / raster::kTileSize;
    const size_t ty = size_t(height + raster::kTileSize - 1) / raster::kTileSize;
    return mul(mul(tx, ty), raster::kPixelsPerTile);
}

constexpr size_t kFramebufferBytesPerPixel = 4 * sizeof(float) + sizeof(float) + 1;
// The 8-bit encoding of the image and, for a PNG, stb's filtered rows and its deflate output.
constexpr size_t kEncodingBytesPerPixel = 12;
// The vertex stage: clip-space (16 bytes) and world-space position and normal (24) per vertex;
// the rasterizer's set-up triangles of one wave (raster::Rasterizer, 65,536 triangles at most,
// ~112 bytes each with their bins).
constexpr size_t kStageBytesPerVertex = 16 + 24;
constexpr size_t kWaveTriangles = 65536, kSetupBytesPerTriangle = 112;

size_t meshBytes(const Mesh& m) {
    size_t b = mul(m.positions.size(), sizeof(Vec3f));
    b = add(b, mul(m.normals.size(), sizeof(Vec3f)));
    b = add(b, mul(m.uvs.size(), sizeof(Vec2f)));
    b = add(b, mul(m.tangents.size(), sizeof(Vec4f)));
    return add(b, mul(m.indices.size(), sizeof(uint32_t)));
}

// Views (cube faces count 6) and their side of one shadowed light's maps.
struct LightMaps {
    size_t views = 0;
    int size = 0;
};

LightMaps lightMaps(const Light& light, const ShadowOptions& o) {
    if (const auto* a = std::get_if<AreaLight>(&light.shape)) {
        if (o.softShadows == SoftShadows::MultiMap)
            return {mul(6, size_t(o.areaSamples > 0 ? o.areaSamples : std::max(a->samples, 1))),
                    o.multiMapSize};
        return {6, o.mapSize};
    }
    if (std::holds_alternative<PointLight>(light.shape)) return {6, o.mapSize};
    if (const auto* s = std::get_if<SpotLight>(&light.shape)) {
        const float angle = s->cone == SpotLight::Cone::OpenGL ? s->cutoffDeg : s->outerDeg;
        return {angle > 85.0f ? size_t(6) : size_t(1), o.mapSize};
    }
    return {1, o.mapSize};
}

}  // namespace

size_t MemoryEstimate::total() const {
    size_t t = 0;
    for (const MemoryItem& i : items) t = add(t, i.bytes);
    return t;
}

const MemoryItem* MemoryEstimate::largest() const {
    const MemoryItem* best = nullptr;
    for (const MemoryItem& i : items)
        if (!best || i.bytes > best->bytes) best = &i;
    return best;
}

MemoryEstimate estimateMemory(const Scene& scene, const RenderSettings& settings) {
    MemoryEstimate e;
    const DebugViewInfo& view = debugViewInfo(settings.view);

    // The frame.
    {
        const size_t tiled = tiledPixels(settings.width, settings.height);
        const size_t pixels = mul(size_t(settings.width), size_t(settings.height));
        size_t b = mul(tiled, kFramebufferBytesPerPixel);
        b = add(b, mul(pixels, sizeof(Vec4f) + kEncodingBytesPerPixel));
        std::string purpose = "the frame buffer and the image";
        if (settings.pipeline == PipelineKind::Deferred) {
            b = add(b, mul(tiled, 19 * sizeof(float)));
            purpose = "the frame buffer, the G-buffer and the image";
        } else if (settings.pipeline == PipelineKind::ForwardPlus ||
                   settings.pipeline == PipelineKind::Clustered) {
            b = add(b, mul(tiled, 8));
        }
        e.items.push_back(
            {fmt::format("render.width × render.height = {}×{}", settings.width, settings.height),
             std::move(purpose), b});
    }

    // Shadow maps (the map techniques; screen-space masks are per pixel, 4 bytes).
    if (settings.shadows == ShadowTechnique::Map && (view.lighting || view.shadows)) {
        const ShadowOptions& o = settings.shadowOptions;
        size_t views = 0, texels = 0, largestView = 0;
        int shadowed = 0, cubes = 0;
        for (const Light& light : scene.lights) {
            if (!light.castsShadows || shadowed >= o.maxLights) continue;
            ++shadowed;
            const LightMaps m = lightMaps(light, o);
            const size_t side = mul(size_t(m.size), size_t(m.size));
            views = add(views, m.views);
            cubes += m.views >= 6;
            texels = add(texels, mul(m.views, side));
            largestView = std::max(largestView, tiledPixels(m.size, m.size));
        }
        if (shadowed > 0) {
            const size_t b =
                add(mul(texels, sizeof(float)), mul(largestView, kFramebufferBytesPerPixel));
            e.items.push_back(
                {fmt::format("render.shadow_options.map_size = {} (--shadow-map-size) with {} "
                             "shadowed light(s), {} of them cube maps of 6 faces",
                             o.mapSize, shadowed, cubes),
                 fmt::format("{} shadow map view(s)", views), b});
        }
    } else if (isScreenShadow(settings.shadows) && (view.lighting || view.shadows)) {
        e.items.push_back({fmt::format("render.width × render.height = {}×{} with shadows = {}",
                                       settings.width, settings.height, toString(settings.shadows)),
                           "the shadow masks",
                           mul(tiledPixels(settings.width, settings.height), 8)});
    }

    // Textures and their mip chains.
    if (view.textures && !scene.textures.empty()) {
        size_t b = 0, largest = 0;
        const Texture* biggest = nullptr;
        for (const Texture& t : scene.textures) {
            const size_t one = add(t.image.memoryBytes(),
                                   shading::MipTexture::chainBytes(
                                       t.image.width(), t.image.height(), t.image.is8Bit()));
            b = add(b, one);
            if (one >= largest) largest = one, biggest = &t;
        }
        e.items.push_back(
            {fmt::format("{} texture(s), the largest {} of {}×{}", scene.textures.size(),
                         biggest->path, biggest->image.width(), biggest->image.height()),
             "the texels and their mip chains", b});
    }

    // Meshes and the vertex stage.
    {
        size_t b = 0, vertices = 0, triangles = 0;
        for (const Mesh& m : scene.meshes) b = add(b, meshBytes(m));
        for (const Object& o : scene.objects)
            if (o.mesh >= 0 && size_t(o.mesh) < scene.meshes.size()) {
                vertices = add(vertices, scene.meshes[size_t(o.mesh)].vertexCount());
                triangles = add(triangles, scene.meshes[size_t(o.mesh)].triangleCount());
            }
        b = add(b, mul(vertices, kStageBytesPerVertex));
        b = add(b, mul(triangles, 12));
        b = add(b, mul(std::min(triangles, kWaveTriangles), kSetupBytesPerTriangle));
        e.items.push_back({fmt::format("the scene's meshes ({} vertices, {} triangles drawn)",
                                       vertices, triangles),
                           "the meshes and the vertex stage", b});
    }

    // Light lists.
    if (!scene.lights.empty() && (settings.pipeline == PipelineKind::ForwardPlus ||
                                  settings.pipeline == PipelineKind::Clustered)) {
        const size_t tiles =
            mul(size_t(settings.width + 15) / 16, size_t(settings.height + 15) / 16);
        const size_t cells = settings.pipeline == PipelineKind::Clustered ? mul(tiles, 16) : tiles;
        e.items.push_back(
            {fmt::format("{} light(s) over {} {}", scene.lights.size(), cells,
                         settings.pipeline == PipelineKind::Clustered ? "clusters" : "tiles"),
             "the light lists", mul(mul(cells, scene.lights.size()), 4)});
    }
    return e;
}

void checkMemoryBudget(const Scene& scene, const RenderSettings& settings) {
    const size_t limit = memory::budget();
    if (limit == memory::kUnlimited) return;
    const MemoryEstimate e = estimateMemory(scene, settings);
    const size_t total = e.total();
    if (total <= limit) return;
    const MemoryItem& big = *e.largest();
    fail(
        "{} needs {} for {} ({} in all with the rest of the scene and frame); the budget is {} "
        "({})",
        big.what, memory::formatBytes(big.bytes), big.purpose, memory::formatBytes(total),
        memory::formatBytes(limit), memory::budgetSource());
}

}  // namespace lucerna
