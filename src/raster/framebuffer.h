// The render target of the raster core: colour (linear float RGBA), depth (window depth in
// [0, 1], OpenGL range; smaller is nearer) and an 8-bit stencil, stored tile by tile in the
// block layout of block.h. Tiles at the right and bottom edges are padded to full size; the
// padding is never resolved. Memory: 21 bytes per pixel (16 colour + 4 depth + 1 stencil),
// about 20 MB at 1280×720.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/aligned.h"
#include "core/image.h"
#include "core/parallel.h"
#include "raster/block.h"

namespace lucerna::raster {

class Framebuffer {
public:
    Framebuffer() = default;
    // Throws Error for a non-positive or absurd size (RenderSettings::kMaxDimension).
    Framebuffer(int width, int height);
    void resize(int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }
    int tilesX() const { return tilesX_; }
    int tilesY() const { return tilesY_; }
    int tileCount() const { return tilesX_ * tilesY_; }

    // Per-tile planes: pointers to kPixelsPerTile values in block layout.
    float* color(int tile, int channel) {
        return color_.data() + (size_t(tile) * 4 + size_t(channel)) * kPixelsPerTile;
    }
    const float* color(int tile, int channel) const {
        return color_.data() + (size_t(tile) * 4 + size_t(channel)) * kPixelsPerTile;
    }
    float* depth(int tile) { return depth_.data() + size_t(tile) * kPixelsPerTile; }
    const float* depth(int tile) const { return depth_.data() + size_t(tile) * kPixelsPerTile; }
    uint8_t* stencil(int tile) { return stencil_.data() + size_t(tile) * kPixelsPerTile; }
    const uint8_t* stencil(int tile) const {
        return stencil_.data() + size_t(tile) * kPixelsPerTile;
    }

    void clearColor(Vec4f c);
    void clearDepth(float d = 1.0f);
    void clearStencil(uint8_t s = 0);
    // All three at once, parallel over tiles.
    void clear(const ThreadPool& pool, Vec4f color, float depth = 1.0f, uint8_t stencil = 0);

    // Random access for tests and resolve; (x, y) in pixels, row 0 at the top.
    Vec4f pixel(int x, int y) const;
    float depthAt(int x, int y) const;
    uint8_t stencilAt(int x, int y) const;

    // Colour as a linear RGBA image; depth as a row-major array of window depths. Parallel
    // over tiles.
    Image resolveColor(const ThreadPool& pool) const;
    void resolveColor(const ThreadPool& pool, Image& out) const;  // reuses out's storage
    // The same, then rows(y, x0, count) for each row segment of each tile just written (in
    // parallel over tiles, while the tile is in cache): the renderer tone maps and encodes
    // there instead of in passes of its own.
    void resolveColor(const ThreadPool& pool, Image& out,
                      const std::function<void(int y, int x0, int count)>& rows) const;
    // The same with a filter on the colour values: filter(src, dst, count) maps the first
    // `count` values of a tile's four planes (block layout: the block rows that hold image
    // pixels) to the values resolved, into four planes of the same layout (the renderer's tone
    // map, in SIMD packs). Null: the values as they are.
    using TileFilter =
        std::function<void(const float* const src[4], float* const dst[4], int count)>;
    void resolveColor(const ThreadPool& pool, Image& out, const TileFilter& filter,
                      const std::function<void(int y, int x0, int count)>& rows) const;
    std::vector<float> resolveDepth(const ThreadPool& pool) const;
    Image resolveColor() const;

    size_t memoryBytes() const;

private:
    size_t offset(int x, int y) const {
        int tile = (y / kTileSize) * tilesX_ + x / kTileSize;
        return size_t(tile) * kPixelsPerTile + size_t(tileOffset(x % kTileSize, y % kTileSize));
    }
    int width_ = 0, height_ = 0, tilesX_ = 0, tilesY_ = 0;
    AlignedVector<float> color_;  // tile-major, then channel-major
    AlignedVector<float> depth_;
    AlignedVector<uint8_t> stencil_;
};

// The depths of each size×size square of the image (size a multiple of kBlockSize that divides
// kTileSize), in parallel over the raster tiles: visit(x0, y0, blocks) for each square whose
// corner (x0, y0) lies in the image, where blocks(f) calls f(depth, valid) for each of the
// square's blocks in the image: the block's window depths and the lanes that are image pixels.
// The light culling of Forward+ and clustered shading reads the depth pre-pass this way.
template <class Visit>
void forEachDepthSquare(const ThreadPool& pool, const Framebuffer& fb, int size,
                        const Visit& visit) {
    const int width = fb.width(), height = fb.height();
    const int perSide = kTileSize / size, blocks = size / kBlockSize;
    pool.parallelFor(fb.tileCount(), 1, [&](int64_t begin, int64_t end) {
        for (int64_t tile = begin; tile < end; ++tile) {
            const int ox = int(tile % fb.tilesX()) * kTileSize;
            const int oy = int(tile / fb.tilesX()) * kTileSize;
            const float* depth = fb.depth(int(tile));
            for (int sy = 0; sy < perSide; ++sy)
                for (int sx = 0; sx < perSide; ++sx) {
                    const int x0 = ox + sx * size, y0 = oy + sy * size;
                    if (x0 >= width || y0 >= height) continue;
                    visit(x0, y0, [&](const auto& f) {
                        for (int by = sy * blocks; by < (sy + 1) * blocks; ++by)
                            for (int bx = sx * blocks; bx < (sx + 1) * blocks; ++bx) {
                                const int px = ox + bx * kBlockSize, py = oy + by * kBlockSize;
                                if (px >= width || py >= height) continue;
                                const simd::FloatL d = simd::load(
                                    depth + (by * kBlocksPerTileSide + bx) * simd::kLanes);
                                simd::MaskL valid(true);
                                if (px + kBlockSize > width || py + kBlockSize > height)
                                    valid = simd::toMask(laneXs() + px < width &&
                                                         laneYs() + py < height);
                                f(d, valid);
                            }
                    });
                }
        }
    });
}

}  // namespace lucerna::raster
