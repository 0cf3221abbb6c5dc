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

Image Framebuffer::resolveColor() const {
    Image image(width_, height_);
    for (int ty = 0; ty < tilesY_; ++ty)
        for (int tx = 0; tx < tilesX_; ++tx) {
            int tile = ty * tilesX_ + tx;
            const float* r = color(tile, 0);
            const float* g = color(tile, 1);
            const float* b = color(tile, 2);
            const float* a = color(tile, 3);
            int x1 = std::min(kTileSize, width_ - tx * kTileSize);
            int y1 = std::min(kTileSize, height_ - ty * kTileSize);
            for (int y = 0; y < y1; ++y)
                for (int x = 0; x < x1; ++x) {
                    int o = tileOffset(x, y);
                    image.at(tx * kTileSize + x, ty * kTileSize + y) = {r[o], g[o], b[o], a[o]};
                }
        }
    return image;
}

size_t Framebuffer::memoryBytes() const {
    return color_.size() * sizeof(float) + depth_.size() * sizeof(float) + stencil_.size();
}

}  // namespace lucerna::raster
