#include "core/image.h"

#include <algorithm>
#include <array>
#include <cmath>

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

namespace {

// kSrgbThresholds[b] is the linear value from which sRGB encoding rounds to byte b + 1, so
// encoding is a binary search (8 compares) instead of a pow per channel; exact to float
// precision of the thresholds.
struct SrgbTable {
    std::array<float, 255> thresholds;
    SrgbTable() {
        for (int b = 0; b < 255; ++b) thresholds[b] = srgbToLinear((float(b) + 0.5f) / 255.0f);
    }
    uint8_t encode(float v) const {
        if (!(v > 0)) return 0;  // NaN and negatives map to 0
        return uint8_t(std::upper_bound(thresholds.begin(), thresholds.end(), v) -
                       thresholds.begin());
    }
};

}  // namespace

std::vector<uint8_t> encode8(const Image& image, Encoding encoding) {
    static const SrgbTable srgb;
    std::vector<uint8_t> out(image.pixels().size() * 4);
    auto quantize = [](float v) {
        // NaN maps to 0, never to an arbitrary byte.
        if (!(v > 0)) return uint8_t(0);
        if (v >= 1) return uint8_t(255);
        return uint8_t(std::lround(v * 255.0f));
    };
    size_t i = 0;
    for (const Vec4f& p : image.pixels()) {
        for (int c = 0; c < 3; ++c)
            out[i++] = encoding == Encoding::Srgb ? srgb.encode(p[c]) : quantize(p[c]);
        out[i++] = quantize(p.w);
    }
    return out;
}

}  // namespace lucerna
