// A linear float RGBA image, row 0 at the top. Encoding to 8 bits (sRGB or linear) happens here;
// writing files is src/io's business.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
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

// The linear value of each 8-bit code: float(b) / 255 (Linear), or srgbToLinear of that (Srgb).
// Decoders and the texture sampler read the same tables, so an 8-bit texel decoded at sampling
// equals the float the decoder would have stored, bit for bit.
const std::array<float, 256>& decodeTable8(Encoding encoding);

// A texture's texels: linear float RGBA (an Image), or 8-bit RGBA kept as the file had it, its
// colour channels decoded through decodeTable8(colour) and its alpha through the linear table
// when read (a quarter of the float's 16 bytes a texel). The 8-bit rows are stored BOTTOM row
// first, the texture sampler's texel order, so its level 0 shares them without a copy; texel(x,
// y) counts y from the top, like Image. The 8-bit texels are immutable and shared by copies.
class TexelImage {
public:
    TexelImage() = default;
    TexelImage(Image image) : floats_(std::move(image)) {}  // float texels; implicit on purpose
    // Takes `rgba` (4 · width · height bytes, bottom row first), decoded as `colour` says.
    static TexelImage fromRgba8(int width, int height, std::shared_ptr<const uint8_t> rgba,
                                Encoding colour);

    int width() const { return rgba8_ ? width8_ : floats_.width(); }
    int height() const { return rgba8_ ? height8_ : floats_.height(); }
    bool empty() const { return width() == 0 || height() == 0; }
    bool is8Bit() const { return bool(rgba8_); }
    Encoding colourEncoding() const { return encoding8_; }
    // 8-bit texels, bottom row first (null for float texels).
    const uint8_t* rgba8() const { return rgba8_.get(); }
    const std::shared_ptr<const uint8_t>& sharedRgba8() const { return rgba8_; }
    // Float texels, row 0 at the top (empty for 8-bit texels).
    const Image& floats() const { return floats_; }
    Image& floats() { return floats_; }

    // The linear RGBA value of texel (x, y), y from the top, whichever the storage.
    Vec4f texel(int x, int y) const;
    // All texels as linear float RGBA (the values texel() returns).
    Image toImage() const;
    // Bytes the texels hold.
    size_t memoryBytes() const;

private:
    Image floats_;
    std::shared_ptr<const uint8_t> rgba8_;
    int width8_ = 0, height8_ = 0;
    Encoding encoding8_ = Encoding::Linear;
};

// 8-bit RGBA, row-major from the top; values clamped to [0, 1] first, rounded to nearest.
std::vector<uint8_t> encode8(const Image& image, Encoding encoding);
// The same for `count` pixels into out[0 .. 4·count) (the viewer's texture rows).
void encode8(const Vec4f* pixels, size_t count, Encoding encoding, uint8_t* out);

}  // namespace lucerna
