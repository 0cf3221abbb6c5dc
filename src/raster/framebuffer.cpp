#include "raster/framebuffer.h"

#include <algorithm>

#include "core/error.h"
#include "scene/render_settings.h"

namespace lucerna::raster {

Framebuffer::Framebuffer(int width, int height) { resize(width, height); }

void Framebuffer::resize(int width, int height) {
    if (width <= 0 || height <= 0 || width > RenderSettings::kMaxDimension ||
        height > RenderSettings::kMaxDimension)
        fail("framebuffer size {}x{}: each side must be in 1..{}", width, height,
             RenderSettings::kMaxDimension);
    width_ = width;
    height_ = height;
    tilesX_ = (width + kTileSize - 1) / kTileSize;
    tilesY_ = (height + kTileSize - 1) / kTileSize;
    size_t pixels = size_t(tileCount()) * kPixelsPerTile;
    color_.resize(pixels * 4);
    depth_.resize(pixels);
    stencil_.resize(pixels);
}

void Framebuffer::clearColor(Vec4f c) {
    for (int t = 0; t < tileCount(); ++t)
        for (int ch = 0; ch < 4; ++ch) std::fill_n(color(t, ch), kPixelsPerTile, c[ch]);
}

void Framebuffer::clearDepth(float d) { std::fill(depth_.begin(), depth_.end(), d); }

void Framebuffer::clearStencil(uint8_t s) { std::fill(stencil_.begin(), stencil_.end(), s); }

Vec4f Framebuffer::pixel(int x, int y) const {
    size_t o = offset(x, y);
    size_t tile = o / kPixelsPerTile, in = o % kPixelsPerTile;
    const float* base = color_.data() + tile * 4 * kPixelsPerTile + in;
    return {base[0], base[kPixelsPerTile], base[2 * kPixelsPerTile], base[3 * kPixelsPerTile]};
}

float Framebuffer::depthAt(int x, int y) const { return depth_[offset(x, y)]; }

uint8_t Framebuffer::stencilAt(int x, int y) const { return stencil_[offset(x, y)]; }

void Framebuffer::clear(const ThreadPool& pool, Vec4f c, float d, uint8_t s) {
    // Colour (three quarters of the bytes) with streaming stores: a frame's passes overwrite
    // most of it before it is read, and the depth and stencil the first pass reads stay cached.
    pool.parallelFor(tileCount(), 8, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
            for (int ch = 0; ch < 4; ++ch) simd::streamFill(color(int(t), ch), kPixelsPerTile, c[ch]);
            std::fill_n(depth(int(t)), kPixelsPerTile, d);
            std::fill_n(stencil(int(t)), kPixelsPerTile, s);
        }
    });
}

namespace {

// Calls fn(tile, x0, y0, x, y, offset) for every pixel of the viewport, tile by tile in
// parallel, walking each tile block by block.
template <class Fn>
void forEachPixel(const ThreadPool& pool, int width, int height, int tilesX, int tilesY,
                  const Fn& fn) {
    pool.parallelFor(int64_t(tilesX) * tilesY, 4, [&](int64_t begin, int64_t end) {
        for (int64_t tile = begin; tile < end; ++tile) {
            const int x0 = int(tile % tilesX) * kTileSize, y0 = int(tile / tilesX) * kTileSize;
            const int w = std::min(kTileSize, width - x0), h = std::min(kTileSize, height - y0);
            for (int by = 0; by < h; by += kBlockSize)
                for (int bx = 0; bx < w; bx += kBlockSize) {
                    const int base = ((by / kBlockSize) * kBlocksPerTileSide + bx / kBlockSize) *
                                     simd::kLanes;
                    for (int lane = 0; lane < simd::kLanes; ++lane) {
                        int x = bx + laneX(lane), y = by + laneY(lane);
                        if (x < w && y < h) fn(int(tile), x0 + x, y0 + y, base + lane);
                    }
                }
        }
    });
}

}  // namespace

Image Framebuffer::resolveColor(const ThreadPool& pool) const {
    Image image;
    resolveColor(pool, image);
    return image;
}

void Framebuffer::resolveColor(const ThreadPool& pool, Image& image) const {
    resolveColor(pool, image, nullptr);
}

void Framebuffer::resolveColor(const ThreadPool& pool, Image& image,
                               const std::function<void(int, int, int)>& rows) const {
    if (image.width() != width_ || image.height() != height_) image = Image(width_, height_);
    pool.parallelFor(tileCount(), 4, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
            const int tile = int(t);
            const int x0 = (tile % tilesX_) * kTileSize, y0 = (tile / tilesX_) * kTileSize;
            const int w = std::min(kTileSize, width_ - x0), h = std::min(kTileSize, height_ - y0);
            const float *r = color(tile, 0), *g = color(tile, 1), *b = color(tile, 2),
                        *a = color(tile, 3);
            for (int y = 0; y < h; ++y) {
                Vec4f* row = &image.at(x0, y0 + y);
                for (int x = 0; x < w; ++x) {
                    const int o = tileOffset(x, y);  // 4×4 blocks of 2×2 quads (block.h)
                    row[x] = {r[o], g[o], b[o], a[o]};
                }
                if (rows) rows(y0 + y, x0, w);
            }
        }
    });
}

Image Framebuffer::resolveColor() const { return resolveColor(ThreadPool(1)); }

std::vector<float> Framebuffer::resolveDepth(const ThreadPool& pool) const {
    std::vector<float> out(size_t(width_) * size_t(height_));
    forEachPixel(pool, width_, height_, tilesX_, tilesY_, [&](int tile, int x, int y, int o) {
        out[size_t(y) * size_t(width_) + size_t(x)] = depth(tile)[o];
    });
    return out;
}

size_t Framebuffer::memoryBytes() const {
    return color_.size() * sizeof(float) + depth_.size() * sizeof(float) + stencil_.size();
}

}  // namespace lucerna::raster
