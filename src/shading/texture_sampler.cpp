// MipTexture's chain construction and the scalar references (see texture_sampler.h).
#include "shading/texture_sampler.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace lucerna::shading {

namespace {

// The 1D box-filter taps of output texel i when an axis of size n shrinks to max(1, ⌊n/2⌋).
struct Taps {
    int first = 0;
    int count = 1;
    double weight[3] = {1, 0, 0};
};

Taps downsampleTaps(int n, int i) {
    if (n == 1) return {0, 1, {1, 0, 0}};
    if (n % 2 == 0) return {2 * i, 2, {0.5, 0.5, 0}};
    // n = 2m + 1 → m outputs, each covering 2 + 1/m input texels: weights are the overlaps.
    const int m = n / 2;
    const double inv = 1.0 / double(n);
    return {2 * i, 3, {double(m - i) * inv, double(m) * inv, double(i + 1) * inv}};
}

}  // namespace

MipTexture::MipTexture() : MipTexture(Image()) {}

int64_t MipTexture::layoutLevels(int width, int height) {
    int w = width, h = height;
    int64_t total = 0;
    while (true) {
        texture_detail::LevelInfo l;
        l.width = w;
        l.height = h;
        l.widthF = float(w);
        l.heightF = float(h);
        l.offset = int32_t(total);
        levels_.push_back(l);
        total += int64_t(w) * h;
        if (total > std::numeric_limits<int32_t>::max())
            fail("texture of {}×{} is too large to mipmap (more than 2^31 texels)", width, height);
        if (w == 1 && h == 1) break;
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
    }
    return total;
}

size_t MipTexture::chainBytes(int width, int height, bool eightBit) {
    int64_t total = 0, w = std::max(width, 1), h = std::max(height, 1);
    const int64_t level0 = w * h;
    while (true) {
        total += w * h;
        if (w == 1 && h == 1) break;
        w = std::max<int64_t>(1, w / 2);
        h = std::max<int64_t>(1, h / 2);
    }
    return size_t(eightBit ? total - level0 : total) * sizeof(Vec4f);
}

MipTexture::MipTexture(const Image& image) {
    // Level sizes and offsets first, so the texel array is allocated once.
    const int64_t total =
        layoutLevels(image.empty() ? 1 : image.width(), image.empty() ? 1 : image.height());
    texels_.resize(size_t(total));
    source_.floats = texels_.data();

    // Level 0: the one v flip of the sampler (image row 0 is the top, texel row 0 the bottom).
    const texture_detail::LevelInfo& base = levels_[0];
    for (int t = 0; t < base.height; ++t)
        for (int s = 0; s < base.width; ++s)
            texels_[size_t(t) * size_t(base.width) + size_t(s)] =
                image.empty() ? Vec4f{1, 1, 1, 1} : image.at(s, base.height - 1 - t);
    filterLevels();
}

MipTexture::MipTexture(const TexelImage& image) {
    if (!image.is8Bit() || image.empty()) {
        *this = MipTexture(image.floats());
        return;
    }
    // Level 0 is the image's 8-bit texels, already bottom row first; the rest are float.
    const int64_t total = layoutLevels(image.width(), image.height());
    const int64_t level0 = int64_t(image.width()) * image.height();
    rgba8_ = image.sharedRgba8();
    texels_.resize(size_t(total - level0));
    source_.rgba8 = rgba8_.get();
    source_.count8 = int32_t(level0);
    source_.colour = decodeTable8(image.colourEncoding()).data();
    source_.alpha = decodeTable8(Encoding::Linear).data();
    source_.floats = texels_.data();
    filterLevels();
}

void MipTexture::filterLevels() {
    // Each further level from the previous one by the separable box filter, in double.
    for (size_t k = 1; k < levels_.size(); ++k) {
        const texture_detail::LevelInfo& src = levels_[k - 1];
        const texture_detail::LevelInfo& dst = levels_[k];
        Vec4f* out = texels_.data() + (dst.offset - source_.count8);
        for (int t = 0; t < dst.height; ++t) {
            const Taps ty = downsampleTaps(src.height, t);
            for (int s = 0; s < dst.width; ++s) {
                const Taps tx = downsampleTaps(src.width, s);
                double acc[4] = {0, 0, 0, 0};
                for (int j = 0; j < ty.count; ++j)
                    for (int i = 0; i < tx.count; ++i) {
                        const double wgt = ty.weight[j] * tx.weight[i];
                        const Vec4f c = texture_detail::fetch(
                            source_, src.offset + (ty.first + j) * src.width + tx.first + i);
                        for (int ch = 0; ch < 4; ++ch) acc[ch] += wgt * double(c[ch]);
                    }
                out[size_t(t) * size_t(dst.width) + size_t(s)] =
                    Vec4f(float(acc[0]), float(acc[1]), float(acc[2]), float(acc[3]));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// References (OpenGL 4.6 §8.14.2): u' = u·w; nearest i = ⌊u'⌋; linear i0 = ⌊u' − ½⌋, i1 = i0 + 1,
// α = frac(u' − ½); REPEAT takes i mod w, CLAMP_TO_EDGE clamps i to [0, w − 1].
namespace {

int wrapIndex(int64_t i, int n, TextureWrap wrap) {
    if (wrap == TextureWrap::Repeat) return int(((i % n) + n) % n);
    return int(std::clamp<int64_t>(i, 0, n - 1));
}

Vec4f mix(Vec4f a, Vec4f b, double t) {
    Vec4f r;
    for (int c = 0; c < 4; ++c) r[c] = float(double(a[c]) * (1.0 - t) + double(b[c]) * t);
    return r;
}

}  // namespace

Vec4f referenceNearest(const MipTexture& texture, int level, float u, float v, TextureWrap wrap) {
    level = std::clamp(level, 0, texture.levels() - 1);
    const int w = texture.width(level), h = texture.height(level);
    const auto s = int64_t(std::floor(double(u) * w)), t = int64_t(std::floor(double(v) * h));
    return texture.texel(level, wrapIndex(s, w, wrap), wrapIndex(t, h, wrap));
}

Vec4f referenceBilinear(const MipTexture& texture, int level, float u, float v, TextureWrap wrap) {
    level = std::clamp(level, 0, texture.levels() - 1);
    const int w = texture.width(level), h = texture.height(level);
    const double x = double(u) * w - 0.5, y = double(v) * h - 0.5;
    const double x0 = std::floor(x), y0 = std::floor(y);
    const double alpha = x - x0, beta = y - y0;
    const int i0 = wrapIndex(int64_t(x0), w, wrap), i1 = wrapIndex(int64_t(x0) + 1, w, wrap);
    const int j0 = wrapIndex(int64_t(y0), h, wrap), j1 = wrapIndex(int64_t(y0) + 1, h, wrap);
    const Vec4f bottom = mix(texture.texel(level, i0, j0), texture.texel(level, i1, j0), alpha);
    const Vec4f top = mix(texture.texel(level, i0, j1), texture.texel(level, i1, j1), alpha);
    return mix(bottom, top, beta);
}

double referenceLod(const MipTexture& texture, float dudx, float dvdx, float dudy, float dvdy) {
    const double w = texture.width(0), h = texture.height(0);
    const double rho = std::max(std::hypot(dudx * w, dvdx * h), std::hypot(dudy * w, dvdy * h));
    if (!(rho > 1.0)) return 0.0;
    return std::min(std::log2(rho), double(texture.levels() - 1));
}

Vec4f referenceTrilinear(const MipTexture& texture, float u, float v, float dudx, float dvdx,
                         float dudy, float dvdy, TextureWrap wrap) {
    const double lambda = referenceLod(texture, dudx, dvdx, dudy, dvdy);
    const int d1 = int(std::floor(lambda));
    const int d2 = std::min(d1 + 1, texture.levels() - 1);
    return mix(referenceBilinear(texture, d1, u, v, wrap),
               referenceBilinear(texture, d2, u, v, wrap), lambda - d1);
}

}  // namespace lucerna::shading
