#include "raster/framebuffer.h"

#include <algorithm>
#include <array>

#include "core/error.h"
#include "scene/render_settings.h"

namespace lucerna::raster {

Framebuffer::Framebuffer(int width, int height) {
    resize(width, height);
}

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

void Framebuffer::clearDepth(float d) {
    std::fill(depth_.begin(), depth_.end(), d);
}

void Framebuffer::clearStencil(uint8_t s) {
    std::fill(stencil_.begin(), stencil_.end(), s);
}

Vec4f Framebuffer::pixel(int x, int y) const {
    size_t o = offset(x, y);
    size_t tile = o / kPixelsPerTile, in = o % kPixelsPerTile;
    const float* base = color_.data() + tile * 4 * kPixelsPerTile + in;
    return {base[0], base[kPixelsPerTile], base[2 * kPixelsPerTile], base[3 * kPixelsPerTile]};
}

float Framebuffer::depthAt(int x, int y) const {
    return depth_[offset(x, y)];
}

uint8_t Framebuffer::stencilAt(int x, int y) const {
    return stencil_[offset(x, y)];
}

void Framebuffer::clear(const ThreadPool& pool, Vec4f c, float d, uint8_t s) {
    // Colour (three quarters of the bytes) with streaming stores: a frame's passes overwrite
    // most of it before it is read, and the depth and stencil the first pass reads stay cached.
    pool.parallelFor(tileCount(), 8, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
            for (int ch = 0; ch < 4; ++ch)
                simd::streamFill(color(int(t), ch), kPixelsPerTile, c[ch]);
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
                    const int base =
                        ((by / kBlockSize) * kBlocksPerTileSide + bx / kBlockSize) * simd::kLanes;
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

namespace {

// One block's 16 pixels (lanes in block order, planes r, g, b, a) to the image's RGBA rows:
// `rows[y]` is the block's row y; w × h of its 4 × 4 pixels are inside the image. Full blocks:
// eight lanes at a time (two quads, two rows) transposed to RGBA (simd::interleave4) and
// stored 32 bytes at a time, non-temporal with `stream` (rows 32-byte aligned).
void writeBlock(const float* const plane[4], Vec4f* const rows[4], int w, int h, bool stream) {
    if (w == kBlockSize && h == kBlockSize) {
        for (int half = 0; half < 2; ++half) {
            // Lanes 0..7 of the half are pixels (0,0) (1,0) (0,1) (1,1) (2,0) (3,0) (2,1) (3,1):
            // pairs 0 and 2 of the interleaved pixels are the top row, 1 and 3 the bottom one.
            const std::array<simd::Float8, 4> pairs =
                simd::interleave4(simd::load<simd::Float8>(plane[0] + 8 * half),
                                  simd::load<simd::Float8>(plane[1] + 8 * half),
                                  simd::load<simd::Float8>(plane[2] + 8 * half),
                                  simd::load<simd::Float8>(plane[3] + 8 * half));
            float* top = &rows[2 * half]->x;
            float* bottom = &rows[2 * half + 1]->x;
            float* const to[4] = {top, bottom, top + 8, bottom + 8};
            for (int k = 0; k < 4; ++k) {
                if (stream)
                    simd::streamStore(pairs[size_t(k)], to[k]);
                else
                    simd::storeUnaligned(pairs[size_t(k)], to[k]);
            }
        }
        return;
    }
    for (int lane = 0; lane < simd::kLanes; ++lane) {
        const int x = laneX(lane), y = laneY(lane);
        if (x < w && y < h)
            rows[y][x] = {plane[0][lane], plane[1][lane], plane[2][lane], plane[3][lane]};
    }
}

}  // namespace

void Framebuffer::resolveColor(const ThreadPool& pool, Image& image,
                               const std::function<void(int, int, int)>& rows) const {
    resolveColor(pool, image, nullptr, rows);
}

void Framebuffer::resolveColor(const ThreadPool& pool, Image& image, const TileFilter& filter,
                               const std::function<void(int, int, int)>& rows) const {
    if (image.width() != width_ || image.height() != height_) image = Image(width_, height_);
    // Without a row callback nothing reads the image soon: its lines are written around the
    // caches (when every row starts 32-byte aligned).
    const bool stream = !rows && (size_t(width_) * sizeof(Vec4f)) % 32 == 0 &&
                        reinterpret_cast<uintptr_t>(image.pixels().data()) % 32 == 0;
    pool.parallelFor(tileCount(), 4, [&](int64_t begin, int64_t end) {
        alignas(64) static thread_local float filtered[4][kPixelsPerTile];
        for (int64_t t = begin; t < end; ++t) {
            const int tile = int(t);
            const int x0 = (tile % tilesX_) * kTileSize, y0 = (tile / tilesX_) * kTileSize;
            const int w = std::min(kTileSize, width_ - x0), h = std::min(kTileSize, height_ - y0);
            const float* src[4] = {color(tile, 0), color(tile, 1), color(tile, 2), color(tile, 3)};
            if (filter) {
                float* dst[4] = {filtered[0], filtered[1], filtered[2], filtered[3]};
                const int blockRows = (h + kBlockSize - 1) / kBlockSize;
                filter(src, dst, blockRows * kBlocksPerTileSide * simd::kLanes);
                for (int c = 0; c < 4; ++c) src[c] = filtered[c];
            }
            for (int by = 0; by < h; by += kBlockSize) {
                const int bh = std::min(kBlockSize, h - by);
                for (int bx = 0; bx < w; bx += kBlockSize) {
                    const int o = tileOffset(bx, by);
                    const float* plane[4] = {src[0] + o, src[1] + o, src[2] + o, src[3] + o};
                    Vec4f* dstRows[4];
                    for (int y = 0; y < kBlockSize; ++y)
                        dstRows[y] = &image.at(x0 + bx, y0 + by + std::min(y, bh - 1));
                    writeBlock(plane, dstRows, std::min(kBlockSize, w - bx), bh, stream);
                }
                if (rows)
                    for (int y = by; y < by + bh; ++y) rows(y0 + y, x0, w);
            }
        }
        if (stream) simd::storeFence();  // this thread's streaming stores before the join
    });
}

Image Framebuffer::resolveColor() const {
    return resolveColor(ThreadPool(1));
}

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
