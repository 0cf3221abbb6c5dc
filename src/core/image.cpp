#include "core/image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace lucerna {

Image::Image(int width, int height, Vec4f fill)
    : width_(width), height_(height), pixels_(size_t(width) * size_t(height), fill) {}

bool Image::allFinite() const {
    for (const Vec4f& p : pixels_)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
            !std::isfinite(p.w))
            return false;
    return true;
}

float linearToSrgb(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgbToLinear(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

const std::array<float, 256>& decodeTable8(Encoding encoding) {
    static const auto tables = [] {
        std::array<std::array<float, 256>, 2> t{};
        for (int b = 0; b < 256; ++b) {
            t[1][size_t(b)] = float(b) / 255.0f;
            t[0][size_t(b)] = srgbToLinear(t[1][size_t(b)]);
        }
        return t;
    }();
    return tables[encoding == Encoding::Srgb ? 0 : 1];
}

TexelImage TexelImage::fromRgba8(int width, int height, std::shared_ptr<const uint8_t> rgba,
                                 Encoding colour) {
    TexelImage t;
    t.width8_ = width;
    t.height8_ = height;
    t.rgba8_ = std::move(rgba);
    t.encoding8_ = colour;
    return t;
}

Vec4f TexelImage::texel(int x, int y) const {
    if (!rgba8_) return floats_.at(x, y);
    const std::array<float, 256>& colour = decodeTable8(encoding8_);
    const std::array<float, 256>& linear = decodeTable8(Encoding::Linear);
    const uint8_t* p = rgba8_.get() + 4 * (size_t(height8_ - 1 - y) * size_t(width8_) + size_t(x));
    return {colour[p[0]], colour[p[1]], colour[p[2]], linear[p[3]]};
}

Image TexelImage::toImage() const {
    if (!rgba8_) return floats_;
    Image image(width8_, height8_);
    for (int y = 0; y < height8_; ++y)
        for (int x = 0; x < width8_; ++x) image.at(x, y) = texel(x, y);
    return image;
}

size_t TexelImage::memoryBytes() const {
    return rgba8_ ? size_t(width8_) * size_t(height8_) * 4
                  : floats_.pixels().size() * sizeof(Vec4f);
}

namespace {

// thresholds[b] is the linear value from which sRGB encoding rounds to byte b + 1. Encoding
// looks up the byte at the start of the value's bucket (the float's exponent and top 8
// mantissa bits) and steps past the threshold the value reaches. A bucket spans at most one
// threshold (the curve is flat enough at that resolution: at most 0.9 of a byte per bucket,
// checked when the table is built), so one branch-free step is exact; no pow, no search (the
// binary search it replaces cost ~60 ns a pixel in branch misses).
struct SrgbTable {
    static constexpr uint32_t kLowBits = 113u << 23;  // 2^-14: below it every value is byte 0
    static constexpr size_t kBuckets = 14 * 256;      // exponents 2^-14 .. 2^-1
    std::array<float, 256> thresholds;                // [255] = +∞: nothing rounds past 255
    std::array<uint8_t, kBuckets> start;
    SrgbTable() {
        for (int b = 0; b < 255; ++b) thresholds[b] = srgbToLinear((float(b) + 0.5f) / 255.0f);
        thresholds[255] = std::numeric_limits<float>::infinity();
        for (size_t k = 0; k < kBuckets; ++k) {
            const uint32_t bits = kLowBits + uint32_t(k << 15);
            float v;
            std::memcpy(&v, &bits, sizeof v);
            start[k] = uint8_t(std::upper_bound(thresholds.begin(), thresholds.end(), v) -
                               thresholds.begin());
        }
        for (size_t k = 0; k + 1 < kBuckets; ++k)
            if (start[k + 1] > start[k] + 1) std::abort();  // a bucket spans two thresholds
    }
    uint8_t encode(float v) const {
        if (!(v > 0)) return 0;  // NaN and negatives map to 0
        if (v >= 1) return 255;
        uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        if (bits < kLowBits) return 0;  // thresholds[0] ≈ 1.5e-4 > 2^-14
        unsigned b = start[(bits - kLowBits) >> 15];
        b += v >= thresholds[b];
        return uint8_t(b);
    }
};

}  // namespace

std::vector<uint8_t> encode8(const Image& image, Encoding encoding) {
    std::vector<uint8_t> out(image.pixels().size() * 4);
    encode8(image.pixels().data(), image.pixels().size(), encoding, out.data());
    return out;
}

void encode8(const Vec4f* pixels, size_t count, Encoding encoding, uint8_t* out) {
    static const SrgbTable srgb;
    auto quantize = [](float v) {
        // NaN maps to 0, never to an arbitrary byte.
        if (!(v > 0)) return uint8_t(0);
        if (v >= 1) return uint8_t(255);
        return uint8_t(std::lround(v * 255.0f));
    };
    size_t i = 0;
    for (size_t k = 0; k < count; ++k) {
        const Vec4f& p = pixels[k];
        for (int c = 0; c < 3; ++c)
            out[i++] = encoding == Encoding::Srgb ? srgb.encode(p[c]) : quantize(p[c]);
        out[i++] = quantize(p.w);
    }
}

}  // namespace lucerna
