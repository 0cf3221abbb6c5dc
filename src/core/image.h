// A linear float RGBA image, row 0 at the top. Encoding to 8 bits (sRGB or linear) happens here;
// writing files is src/io's business.
#pragma once

#include <cstdint>
#include <vector>

#include "core/aligned.h"
#include "core/enum_names.h"
#include "math/vec.h"

namespace lucerna {

class Image {
public:
    Image() = default;
    Image(int width, int height, Vec4f fill = {0, 0, 0, 1});

    int width() const { return width_; }
    int height() const { return height_; }
    bool empty() const { return width_ == 0 || height_ == 0; }

    Vec4f& at(int x, int y) { return pixels_[size_t(y) * width_ + x]; }
    const Vec4f& at(int x, int y) const { return pixels_[size_t(y) * width_ + x]; }
    const AlignedVector<Vec4f>& pixels() const { return pixels_; }
    AlignedVector<Vec4f>& pixels() { return pixels_; }

    // True when every channel of every pixel is finite.
    bool allFinite() const;

private:
    int width_ = 0, height_ = 0;
    AlignedVector<Vec4f> pixels_;
};

enum class Encoding { Srgb, Linear };
inline constexpr EnumName<Encoding> kEncodingNames[] = {{Encoding::Srgb, "srgb"},
                                                        {Encoding::Linear, "linear"}};
constexpr EnumInfo<Encoding> enumInfo(Encoding) {
    return {"encoding", kEncodingNames};
}

// sRGB transfer function (IEC 61966-2-1) on one linear channel in [0, 1].
float linearToSrgb(float linear);
float srgbToLinear(float encoded);

// 8-bit RGBA, row-major from the top; values clamped to [0, 1] first, rounded to nearest.
std::vector<uint8_t> encode8(const Image& image, Encoding encoding);
// The same for `count` pixels into out[0 .. 4·count) (the viewer's texture rows).
void encode8(const Vec4f* pixels, size_t count, Encoding encoding, uint8_t* out);

}  // namespace lucerna
